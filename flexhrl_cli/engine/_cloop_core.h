/* The compiled loop's state and the layout of the tables engine/compiled.py packs for it.
 *
 * Everything the loop reads comes in three flat arrays built by compiled.py: I (int64), D
 * (float64) and B (uint8, the truth tables of the conditions).  I begins with a header: scalars
 * and the offsets of the sections below.  The names and widths must match compiled.py's
 * (tests/engine/test_compiled_equal.py fails on any mismatch).
 */
#ifndef FLEXHRL_CLOOP_CORE_H
#define FLEXHRL_CLOOP_CORE_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

typedef long long i64;

/* header of I: scalars */
enum {
    H_N_VARS, H_N_TASKS, H_MAX_STEPS, H_FLEXIBLE, H_BLOCK, H_START_OFF, H_START_N, H_UNRESP,
    H_SUCCESS, H_MAX_ACTIONS, H_MAX_TEMPLATES,
    /* offsets of the sections of I */
    S_PRED, S_PVAR, S_EFF, S_ACTIONS, S_EVENT_IX, S_EVENT, S_RULE_IX, S_RULE, S_FOCUS, S_TASK,
    S_ACT, S_TMPL, S_TVAR, S_SVAR, S_INIT, S_RRULE, S_RPOS, S_RADIX,
    /* offsets of the sections of D */
    SD_GLOBAL, SD_EFF, SD_EVENT, SD_RULE, SD_TASK, SD_RRULE,
    H_LEN
};

/* widths of the rows of each section (I) */
#define PRED_W 3     /* nvars, first PVAR row, offset of the truth table in B */
#define VAR_W 2      /* PVAR, TVAR, SVAR rows: KB index, stride */
#define ACTIONS_W 2  /* per primitive action: first effect (in EFF), number of effects */
#define EVENT_W 3    /* when (predicate or -1), first effect, number of effects; D: probability */
#define RULE_W 2     /* when, target; D: probability */
#define FOCUS_W 2    /* KB index (-1: none), value */
#define ACT_W 4      /* child (-1), primitive (-1), guard predicate, a turn (0/1) */
#define TMPL_W 3     /* nvars, first TVAR row, first weight of the template */
#define RRULE_W 3    /* predicate, first RPOS, number of positions (-1: every action); D: value */
enum {
    T_NA, T_COMPOSITE, T_BIAS, T_NTMPL, T_TMPL, T_ACT, T_SVAR, T_NSVAR, T_INIT, T_NINIT,
    T_OUTCOME, T_RRULE, T_NRRULE, T_HAS_TURN, T_HAS_SAME, T_SIZE0, T_WSIZE, TASK_W
};
enum { TD_GOAL, TD_TERMINAL, TD_STEP, TD_TURN, TD_SAME, TASKD_W };

/* effect records in EFF: [length, when, kind, ...] (see _cloop_world.h) */
enum { E_SET, E_UNIFORM, E_CHOOSE, E_COPY, E_MOVE, E_BETA };

enum { CONTINUE = 0, TERMINAL = 1, GOAL = 2 };
/* why a subtask's loop ended; compiled.py maps them to engine.learner's labels */
enum { END_GOAL, END_TERMINAL, END_INTERRUPTED, END_NO_ACTION, END_STEP_LIMIT,
       END_DECISION_LIMIT };

typedef struct { i64 *keys; i64 cap, n; } KeySet;  /* open addressing, empty slot = -1 */

typedef struct {
    double reward, discounted_return;
    i64 steps, case1, case2;
    int success, end;
} EpisodeOut;

typedef struct {
    PyObject_HEAD
    PyObject *objs[3];          /* I, D, B arrays (kept alive) */
    PyObject *weights;          /* list of float64 arrays, one per task */
    const i64 *I; const double *D; const unsigned char *B;
    const i64 *pred, *pvar, *eff, *actions, *event_ix, *event, *rule_ix, *rule, *focus_slot,
        *task, *act, *tmpl, *tvar, *svar, *init, *rrule, *rpos, *radix;
    const double *d_eff, *d_event, *d_rule, *d_task, *d_rrule;
    double **w;
    struct SparseQ *sparse;      /* per subtask; NULL, or .dict NULL: dense (_cloop_sparse.h) */
    int n_vars, n_tasks, max_actions, max_templates, flexible;
    i64 max_steps, max_decisions, block;
    double gamma, alpha;
    i64 *kb;
    KeySet *unseen, *sw;
    i64 *log; i64 log_n, log_cap;   /* (task, key, 0 unseen | 1 switch) added this call */
    /* a world whose methods run in Python (NULL: the tables above): the object, its bound
       reset, execute, react, focus, on_focus and success, and the knowledge-base list they
       are given (the C knowledge base is read back from it after every call) */
    PyObject *world, *calls[6], *kb_list, *u_obj;
    PyObject *learnt;  /* a learnt world's step in C (_cloop_learnt.h's Learnt), or NULL */
    /* the random stream: the current block of rng.random(block) and the next position */
    PyObject *rng, *buf_obj; const double *buf; i64 buf_n, pos;
    int err;
    /* one episode */
    i64 *stack; int stack_len, focus;
    i64 *frames;                 /* scratch per stack depth */
    i64 steps, decisions_left, decisions, options, landing_decision;
    int holder, landing, learn;
    double epsilon;
    EpisodeOut ep;
} Loop;

#endif
