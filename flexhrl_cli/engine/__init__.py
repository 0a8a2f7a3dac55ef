"""The generic engine: knowledge base, subtask stack, linear Q and the (Flex)HSMQ learner.

Nothing here knows a domain, prints or reads files; ``world`` builds what it runs.
"""

from .hierarchy import CONTINUE, GOAL, TERMINAL, Environment, Hierarchy, Task
from .learner import Episode, FlexHSMQ, StateSpace
from .qfunction import LinearQ, linear_td_update, smdp_target, td_error
from .randomness import RandomStream
from .stack import SubtaskStack

__all__ = ["CONTINUE", "GOAL", "TERMINAL", "Environment", "Episode", "FlexHSMQ", "Hierarchy",
           "LinearQ", "RandomStream", "StateSpace", "SubtaskStack", "Task", "linear_td_update",
           "smdp_target", "td_error"]
