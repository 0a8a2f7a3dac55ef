"""Domain specs: YAML loading, validation with file:line and key paths, the typed Domain."""

from .loader import FORMAT_VERSION, load_domain
from .model import Domain

__all__ = ["Domain", "FORMAT_VERSION", "load_domain"]
