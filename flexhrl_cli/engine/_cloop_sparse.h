/* Sparse θ in the compiled loop: engine/qfunction.py's LinearQ when its weights are a
 * defaultdict(float) (more weights than DENSE_LIMIT, e.g. a flat learner over every variable).
 *
 * The weights of such a subtask live in an open-addressing hash map from the weight's index
 * to its value, grown as weights appear.  The reference's defaultdict gains a key (0.0) each
 * time a missing weight is read, and the policy file lists every key, so the map does the
 * same: a read of a missing index inserts it.  Every index read for the first time or written
 * since the last write-back is remembered in order of its first touch; sparse_out() writes
 * those back into the Python dict (engine/compiled.py calls it through state_out after every
 * run), so the dict holds the same keys, in the same order, with the same values as the
 * reference's.  sparse_set() loads a dict into the map (a new policy, a reference episode).
 */
#ifndef FLEXHRL_CLOOP_SPARSE_H
#define FLEXHRL_CLOOP_SPARSE_H

#include "_cloop_core.h"

struct SparseQ {
    PyObject *dict;           /* the subtask's weights in Python (NULL: dense, L->w[m]) */
    i64 *keys;                /* weight indices, -1 for an empty slot */
    double *vals;
    unsigned char *touched;   /* read first or written since the last write-back */
    i64 cap, n;               /* slots (a power of two), weights held */
    i64 *order; i64 order_n, order_cap;   /* touched indices, first touch first */
};

static inline i64 sq_slot(i64 key, i64 cap) {
    unsigned long long h = (unsigned long long)key * 0x9E3779B97F4A7C15ULL;
    return (i64)((h ^ (h >> 29)) & (unsigned long long)(cap - 1));
}

static void sq_free(struct SparseQ *s) {
    Py_CLEAR(s->dict);
    PyMem_Free(s->keys);
    PyMem_Free(s->vals);
    PyMem_Free(s->touched);
    PyMem_Free(s->order);
    s->keys = s->order = NULL;
    s->vals = NULL;
    s->touched = NULL;
    s->cap = s->n = s->order_n = s->order_cap = 0;
}

static int sq_alloc(struct SparseQ *s, i64 cap) {
    s->keys = (i64 *)PyMem_Malloc((size_t)cap * sizeof(i64));
    s->vals = (double *)PyMem_Calloc((size_t)cap, sizeof(double));
    s->touched = (unsigned char *)PyMem_Calloc((size_t)cap, 1);
    if (!s->keys || !s->vals || !s->touched)
        return -1;
    memset(s->keys, 0xff, (size_t)cap * sizeof(i64));
    s->cap = cap;
    s->n = 0;
    return 0;
}

/* the map at twice its size: every weight (and its touched mark) in its new slot */
static int sq_grow(struct SparseQ *s) {
    struct SparseQ old = *s;
    if (sq_alloc(s, old.cap * 2) < 0) {
        PyMem_Free(s->keys);
        PyMem_Free(s->vals);
        PyMem_Free(s->touched);
        s->keys = old.keys; s->vals = old.vals; s->touched = old.touched;
        s->cap = old.cap; s->n = old.n;
        return -1;
    }
    for (i64 i = 0; i < old.cap; i++)
        if (old.keys[i] >= 0) {
            i64 j = sq_slot(old.keys[i], s->cap);
            while (s->keys[j] >= 0)
                j = (j + 1) & (s->cap - 1);
            s->keys[j] = old.keys[i];
            s->vals[j] = old.vals[i];
            s->touched[j] = old.touched[i];
            s->n++;
        }
    PyMem_Free(old.keys);
    PyMem_Free(old.vals);
    PyMem_Free(old.touched);
    return 0;
}

static int sq_touch(struct SparseQ *s, i64 j) {
    if (s->touched[j])
        return 0;
    if (s->order_n == s->order_cap) {
        i64 cap = s->order_cap ? 2 * s->order_cap : 1024;
        i64 *order = (i64 *)PyMem_Realloc(s->order, (size_t)cap * sizeof(i64));
        if (order == NULL)
            return -1;
        s->order = order;
        s->order_cap = cap;
    }
    s->order[s->order_n++] = s->keys[j];
    s->touched[j] = 1;
    return 0;
}

/* the slot of weight `key`, inserted as 0.0 when missing (a defaultdict's read); -1: no memory
   (L->err set) */
static i64 sq_find(Loop *L, struct SparseQ *s, i64 key) {
    i64 j = sq_slot(key, s->cap);
    while (s->keys[j] >= 0) {
        if (s->keys[j] == key)
            return j;
        j = (j + 1) & (s->cap - 1);
    }
    if (2 * (s->n + 1) > s->cap) {
        if (sq_grow(s) < 0)
            goto oom;
        return sq_find(L, s, key);
    }
    s->keys[j] = key;
    s->vals[j] = 0.0;
    s->n++;
    if (sq_touch(s, j) < 0)
        goto oom;
    return j;
oom:
    if (!L->err)
        PyErr_NoMemory();
    L->err = 1;
    return -1;
}

static inline double sq_get(Loop *L, struct SparseQ *s, i64 key) {
    i64 j = sq_find(L, s, key);
    return j < 0 ? 0.0 : s->vals[j];
}

static inline void sq_add(Loop *L, struct SparseQ *s, i64 key, double step) {
    i64 j = sq_find(L, s, key);
    if (j < 0)
        return;
    s->vals[j] += step;
    if (sq_touch(s, j) < 0) {
        if (!L->err)
            PyErr_NoMemory();
        L->err = 1;
    }
}

/* q_greedy, q_best and q_update of _cloop_learner.h over the map: the same reads in the same
   order as LinearQ's over its defaultdict */
static i64 sq_greedy(Loop *L, int m, const i64 *offs, const i64 *ch, int n) {
    struct SparseQ *s = &L->sparse[m];
    i64 nt = L->task[TASK_W * m + T_NTMPL], best = ch[0];
    double best_q = -1e300;
    for (int i = 0; i < n; i++) {
        double q = 0.0;
        for (i64 k = 0; k < nt; k++)
            q += sq_get(L, s, offs[k] + ch[i]);
        if (q > best_q) {
            best = ch[i];
            best_q = q;
        }
    }
    return best;
}

static double sq_best(Loop *L, int m, const i64 *offs, const i64 *ch, int n) {
    struct SparseQ *s = &L->sparse[m];
    const i64 *t = L->task + TASK_W * m;
    double best = -1e300;
    for (int i = 0; i < n; i++) {
        double q = 0.0;
        for (i64 k = 0; k < t[T_NTMPL]; k++)
            q += sq_get(L, s, offs[k] + ch[i]);
        if (q > best)
            best = q;
    }
    return best + (t[T_BIAS] ? sq_get(L, s, 0) : 0.0);
}

static void sq_update(Loop *L, int m, const i64 *offs, i64 a, double target) {
    struct SparseQ *s = &L->sparse[m];
    const i64 *t = L->task + TASK_W * m;
    i64 nt = t[T_NTMPL];
    double q = t[T_BIAS] ? sq_get(L, s, 0) : 0.0;
    for (i64 k = 0; k < nt; k++)
        q += sq_get(L, s, offs[k] + a);
    double step = L->alpha * (target - q) / (double)(nt + (t[T_BIAS] ? 1 : 0));
    for (i64 k = 0; k < nt; k++)
        sq_add(L, s, offs[k] + a, step);
    if (t[T_BIAS])
        sq_add(L, s, 0, step);
}

/* subtask m's weights are the dict `dict` ({index: value}): loaded into a fresh map */
static int sparse_set(Loop *L, int m, PyObject *dict) {
    if (L->sparse == NULL) {
        L->sparse = (struct SparseQ *)PyMem_Calloc(L->n_tasks, sizeof(struct SparseQ));
        if (L->sparse == NULL) {
            PyErr_NoMemory();
            return -1;
        }
    }
    i64 size = L->task[TASK_W * m + T_WSIZE], cap = 1024;
    while (cap < 2 * (PyDict_GET_SIZE(dict) + 1))
        cap *= 2;
    struct SparseQ fresh = {0};
    if (sq_alloc(&fresh, cap) < 0) {
        sq_free(&fresh);
        PyErr_NoMemory();
        return -1;
    }
    Py_ssize_t pos = 0;
    PyObject *k, *v;
    while (PyDict_Next(dict, &pos, &k, &v)) {
        i64 key = PyLong_AsLongLong(k);
        double x = PyFloat_AsDouble(v);
        if (PyErr_Occurred() || key < 0 || key >= size) {
            sq_free(&fresh);
            if (!PyErr_Occurred())
                PyErr_SetString(PyExc_ValueError, "a weight index outside the subtask's");
            return -1;
        }
        i64 j = sq_slot(key, fresh.cap);
        while (fresh.keys[j] >= 0)
            j = (j + 1) & (fresh.cap - 1);
        fresh.keys[j] = key;
        fresh.vals[j] = x;
        fresh.n++;
    }
    fresh.dict = Py_NewRef(dict);
    sq_free(&L->sparse[m]);
    L->sparse[m] = fresh;
    L->w[m] = NULL;
    return 0;
}

/* what the runs since the last call read first or wrote, into each sparse subtask's dict */
static int sparse_out(Loop *L) {
    if (L->sparse == NULL)
        return 0;
    for (int m = 0; m < L->n_tasks; m++) {
        struct SparseQ *s = &L->sparse[m];
        if (s->dict == NULL)
            continue;
        for (i64 i = 0; i < s->order_n; i++) {
            i64 key = s->order[i], j = sq_slot(key, s->cap);
            while (s->keys[j] != key)
                j = (j + 1) & (s->cap - 1);
            PyObject *k = PyLong_FromLongLong(key), *v = PyFloat_FromDouble(s->vals[j]);
            int bad = k == NULL || v == NULL || PyDict_SetItem(s->dict, k, v) < 0;
            Py_XDECREF(k);
            Py_XDECREF(v);
            if (bad)
                return -1;
            s->touched[j] = 0;
        }
        s->order_n = 0;
    }
    return 0;
}

static void sparse_free(Loop *L) {
    if (L->sparse)
        for (int m = 0; m < L->n_tasks; m++)
            sq_free(&L->sparse[m]);
    PyMem_Free(L->sparse);
    L->sparse = NULL;
}

#endif
