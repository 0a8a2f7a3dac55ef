/* The learnt world's fitted parts in C (world/learnt.py, usersim.py, stateuser.py,
 * recognition.py, change.py): the user's draw and evidence, recognition, T (JointSampler: its
 * entries kept per (a, h, inputs), asked of Python's JointSampler.lookup once each; the
 * network's ancestral draw) and the evidence of T's and G's parent configurations.
 *
 * Learnt(LI, LD, miss) reads the tables engine/compiled_learnt.py packs (its SCALARS, SECTIONS
 * and FLOAT_SECTIONS, in this order).  Every draw takes the stream's next float where the
 * reference calls u(), and every bisect is bisect_right, so a run is the reference's, byte for
 * byte.  _cloop_learnt_step.h puts the parts together into LearntWorld's step.
 */
#ifndef FLEXHRL_CLOOP_LEARNT_H
#define FLEXHRL_CLOOP_LEARNT_H

#include "_cloop_world.h"

enum {
    LS_N_SYS, LS_N_ACTS, LS_MIN_SUPPORT, LS_HAS_G, LS_UNRESP_ID, LS_N_IN, LS_N_CHANGES,
    LS_TNET_N, LS_GNET_N, LS_TEV_N, LS_GEV_N, LS_HAS_TEV, LS_HAS_GEV, LS_HAS_TNET, LS_N_VARS,
    LS_N_TASKS, LS_N_LEVELS, LS_N_KINDS, LS_N_KEV, LS_N_EVENTS, LS_KEEP_ACT,
    LS_KEEP_CHOICE, LS_INSIST_DECLARED, LS_INIT_EVENTS,
    LO_DONLY, LO_KEEP, LO_WHERE, LO_CEV, LO_SOFF, LO_SEV, LO_KWHERE, LO_KCROW, LO_KSOFF,
    LO_KSROW, LO_UROW, LO_REC, LO_RECOTH, LO_PERSON, LO_PAIRS, LO_INPUT, LO_INSTRIDE, LO_CHG,
    LO_CHGDATA, LO_TNET, LO_GNET,
    LO_SRC, LO_TEV, LO_GEV, LO_COUNTS, LO_BKIX, LO_BK, LO_AEFF, LO_EEFF, LO_EFFACT,
    LO_REL, LO_RELDATA, LO_MIXLEV, LO_MIXKEY, LO_MIXK, LO_INIT, LO_ESAY, LO_SAYS, LO_LOUD,
    LO_FEV, LO_PURE,
    LD_RATE, LD_ROWS, LD_MIXLAM, LD_MIXP, LD_KCUM, LD_KEV,
    L_LEN
};
#define NET_W 6  /* n_sources, first source, n_states, first row (in rows), n_rows, write */
#define EV_W 4   /* n_sources, first source, n_counts, first count */
#define ENTRY_CAP (1LL << 22)  /* outcomes kept over all of T's entries */
#define MAX_LEVELS 8           /* of T's model (world/change.py's LEVELS) */
#define KEPT_QUIET (-2)  /* a quiet declared step's kept act (models.support.keep_choice) */

typedef struct {
    PyObject_HEAD
    PyObject *objs[2], *miss;
    const i64 *I; const double *D;
    const i64 *s[L_LEN];  /* the int sections, by LO_* (the others unused) */
    const double *rate, *rows, *mixlam, *mixp;
    /* the kinds of person (compiled_user.py): cumulative weights, per kind the events' p */
    const double *kcum, *kev;
    /* T's model per level: context key -> its entry in mixkey (open addressing, -1 empty) */
    i64 *lkeys[MAX_LEVELS], *lval[MAX_LEVELS], lcap[MAX_LEVELS];
    double *acc; unsigned char *touched; i64 *klist;  /* scratch of one mixture */
    /* LearntWorld's own state (kind: this dialogue's kind of person, drawn at reset; kept:
       the initiative act a declared step keeps, models.support.keep_act, -1 none) */
    i64 kind, memory, last_a, last_h, steps, off, kept;
    int declared, fresh;
    /* T's entries: key -> (first outcome, n) in cum/outs */
    i64 *mkeys, *mval, mcap, mn;
    double *cum; i64 *outs, pool_n, pool_cap, keep_cap;
    i64 *before, *drawn;
} Learnt;

#define LW_OF(obj) ((Learnt *)(obj))
#define LW(L) LW_OF((L)->learnt)
#define SEC(W, k) ((W)->s[k])

static int get_array(PyObject *obj, Py_ssize_t itemsize, int writable, void **data,
                     Py_ssize_t *n);

static void learnt_dealloc(Learnt *W) {
    Py_XDECREF(W->objs[0]);
    Py_XDECREF(W->objs[1]);
    Py_XDECREF(W->miss);
    PyMem_Free(W->mkeys);
    PyMem_Free(W->mval);
    PyMem_Free(W->cum);
    PyMem_Free(W->outs);
    PyMem_Free(W->before);
    PyMem_Free(W->drawn);
    for (int l = 0; l < MAX_LEVELS; l++) {
        PyMem_Free(W->lkeys[l]);
        PyMem_Free(W->lval[l]);
    }
    PyMem_Free(W->acc);
    PyMem_Free(W->touched);
    PyMem_Free(W->klist);
    Py_TYPE(W)->tp_free((PyObject *)W);
}

static int map_init(Learnt *W, i64 cap) {
    PyMem_Free(W->mkeys);
    PyMem_Free(W->mval);
    W->mkeys = (i64 *)PyMem_Malloc(sizeof(i64) * cap);
    W->mval = (i64 *)PyMem_Malloc(sizeof(i64) * 2 * cap);
    if (W->mkeys == NULL || W->mval == NULL)
        return -1;
    for (i64 i = 0; i < cap; i++)
        W->mkeys[i] = -1;
    W->mcap = cap;
    W->mn = 0;
    return 0;
}

static int levels_init(Learnt *W);

/* Learnt(LI, LD, miss[, keep]): keep, the outcomes kept over T's entries (ENTRY_CAP) */
static int learnt_init(Learnt *W, PyObject *args, PyObject *kw) {
    PyObject *objs[2], *miss;
    void *data[2];
    Py_ssize_t n[2];
    long long keep = ENTRY_CAP;
    if (!PyArg_ParseTuple(args, "OOO|L", &objs[0], &objs[1], &miss, &keep))
        return -1;
    W->keep_cap = keep < 0 ? 0 : keep;
    for (int i = 0; i < 2; i++) {
        if (get_array(objs[i], 8, 0, &data[i], &n[i]) < 0)
            return -1;
        Py_XSETREF(W->objs[i], Py_NewRef(objs[i]));
    }
    Py_XSETREF(W->miss, Py_NewRef(miss));
    W->I = (const i64 *)data[0];
    W->D = (const double *)data[1];
    if (n[0] < L_LEN) {
        PyErr_SetString(PyExc_ValueError, "the learnt world's tables lack their header");
        return -1;
    }
    for (int k = LO_DONLY; k < LD_RATE; k++) {  /* every int section */
        if (W->I[k] < L_LEN || W->I[k] > n[0]) {
            PyErr_SetString(PyExc_ValueError, "a section outside the learnt world's tables");
            return -1;
        }
        W->s[k] = W->I + W->I[k];
    }
    W->rate = W->D + W->I[LD_RATE];
    W->rows = W->D + W->I[LD_ROWS];
    W->mixlam = W->D + W->I[LD_MIXLAM];
    W->mixp = W->D + W->I[LD_MIXP];
    W->kcum = W->D + W->I[LD_KCUM];
    W->kev = W->D + W->I[LD_KEV];
    i64 kinds = W->I[LS_N_KINDS], kev = W->I[LS_N_KEV];
    if (kinds < 1 || (kev != 0 && kev != kinds) || W->I[LS_N_EVENTS] < 0
            || W->I[LD_KCUM] + (kinds > 1 ? kinds : 0) > n[1]
            || W->I[LD_KEV] + kev * W->I[LS_N_EVENTS] > n[1]) {
        PyErr_SetString(PyExc_ValueError, "the kinds of person outside the learnt world's tables");
        return -1;
    }
    W->kind = 0;
    W->kept = -1;
    i64 nets = W->I[LS_TNET_N] > W->I[LS_GNET_N] ? W->I[LS_TNET_N] : W->I[LS_GNET_N];
    PyMem_Free(W->before);
    PyMem_Free(W->drawn);
    W->before = (i64 *)PyMem_Calloc(W->I[LS_N_VARS] + 1, sizeof(i64));
    W->drawn = (i64 *)PyMem_Calloc(nets + 1, sizeof(i64));
    if (W->before == NULL || W->drawn == NULL || map_init(W, 1024) < 0) {
        PyErr_NoMemory();
        return -1;
    }
    W->pool_n = 0;
    return levels_init(W);
}

/* bisect_right(row[0:n], x), then the last index for a draw past the end */
static inline i64 bisect_clamp(const double *row, i64 n, double x) {
    i64 lo = 0, hi = n;
    while (lo < hi) {
        i64 mid = (lo + hi) / 2;
        if (x < row[mid])
            hi = mid;
        else
            lo = mid + 1;
    }
    return lo < n ? lo : n - 1;
}

/* -- the user: ContextUser / StateUser / WittenBellBigram / LatentUser .evidence and .draw */
/* the support's evidence: the pooled model's, whatever this dialogue's kind */
static inline i64 user_evidence(const Loop *L, const Learnt *W, i64 a) {
    i64 where = SEC(W, LO_WHERE)[a];
    if (where >= 0)
        return SEC(W, LO_SEV)[SEC(W, LO_SOFF)[a] + L->kb[where]];
    return SEC(W, LO_CEV)[a * W->I[LS_N_ACTS] + W->memory];
}

/* one draw from this dialogue's kind's row after `a` (its state variable's or memory's) */
static inline i64 user_draw(Loop *L, const Learnt *W, i64 a) {
    i64 b = W->kind * W->I[LS_N_SYS] + a, where = SEC(W, LO_KWHERE)[b];
    i64 k = where >= 0 ? SEC(W, LO_KSROW)[SEC(W, LO_KSOFF)[b] + L->kb[where]]
                       : SEC(W, LO_KCROW)[b * W->I[LS_N_ACTS] + W->memory];
    const double *row = W->rows + SEC(W, LO_UROW)[k];
    return bisect_clamp(row, W->I[LS_N_ACTS], draw(L));
}

/* -- Recognition.hear: the recognised act (its confidence is drawn and not kept) */
static inline i64 hear(Loop *L, const Learnt *W, i64 act) {
    if (act == 0)
        return 0;
    double rate = W->rate[act], r = draw(L);
    if (!(r >= rate)) {
        i64 n = SEC(W, LO_REC)[2 * act + 1];
        if (n) {
            i64 k = (i64)(r / rate * (double)n);
            act = SEC(W, LO_RECOTH)[SEC(W, LO_REC)[2 * act] + (k < n ? k : n - 1)];
        }
    }
    draw(L);  /* BetaConfidence.sample: one draw */
    return act;
}

static void index_error(Loop *L) {
    PyErr_SetString(PyExc_IndexError, "list index out of range");
    L->err = 1;
}

/* the row of a parent configuration: Σ value·stride over sources (kind 0 kb `before`, 1 a,
   2 h, 3 m, 4 `after`: the KB after, or the values drawn earlier in this step) */
static inline i64 config(const Learnt *W, i64 first, i64 n, const i64 *before,
                         const i64 *after, i64 a, i64 h, i64 m) {
    i64 r = 0;
    for (const i64 *src = SEC(W, LO_SRC) + 3 * first, *end = src + 3 * n; src < end; src += 3) {
        i64 k = src[0], i = src[1];
        r += (k == 0 ? before[i] : k == 1 ? a : k == 2 ? h : k == 3 ? m : after[i]) * src[2];
    }
    return r;
}

/* Evidence.least; -1 with L->err on an index out of range */
static i64 least(Loop *L, int which, const i64 *before, const i64 *after, i64 a, i64 h, i64 m) {
    const Learnt *W = LW(L);
    const i64 *t = SEC(W, which == 0 ? LO_TEV : LO_GEV);
    i64 n = W->I[which == 0 ? LS_TEV_N : LS_GEV_N], out = -1;
    for (i64 k = 0; k < n; k++, t += EV_W) {
        i64 r = config(W, t[1], t[0], before, after, a, h, m);
        if (r < 0)
            r += t[2];
        if (r < 0 || r >= t[2]) {
            index_error(L);
            return -1;
        }
        i64 c = SEC(W, LO_COUNTS)[t[3] + r];
        if (out < 0 || c < out)
            out = c;
    }
    return out < 0 ? (1LL << 62) : out;
}

/* NetworkSampler.draw into W->drawn; 0, or -1 with L->err */
static int net_draw(Loop *L, int which, i64 a, i64 h, i64 m) {
    Learnt *W = LW(L);
    const i64 *t = SEC(W, which == 0 ? LO_TNET : LO_GNET);
    i64 n = W->I[which == 0 ? LS_TNET_N : LS_GNET_N];
    for (i64 k = 0; k < n; k++, t += NET_W) {
        i64 r = config(W, t[1], t[0], L->kb, W->drawn, a, h, m);
        if (r < 0)
            r += t[4];
        if (r < 0 || r >= t[4]) {
            index_error(L);
            return -1;
        }
        W->drawn[k] = bisect_clamp(W->rows + t[3] + r * t[2], t[2], draw(L));
    }
    return 0;
}

#include "_cloop_mixture.h"
#include "_cloop_joint.h"

#endif
