/* T of the learnt world in C: JointSampler.step (world/change.py).
 *
 * A context's entry (cumulative probabilities and, per outcome, a change of the model, the
 * network or nothing) is a function of (a, h, the inputs' values) alone: the first time a
 * context occurs the loop computes it (_cloop_mixture.h) or, for a model the tables cannot say,
 * asks Python's JointSampler.lookup (engine/compiled_learnt.py's miss), and keeps it under one
 * key: the inputs' mixed-radix code with h and a.
 * Included by _cloop_learnt.h.
 */
#ifndef FLEXHRL_CLOOP_JOINT_H
#define FLEXHRL_CLOOP_JOINT_H

enum { OUT_NETWORK = -1, OUT_NOTHING = -2 };

static inline i64 map_slot(const Learnt *W, i64 key) {
    unsigned long long h = (unsigned long long)key * 0x9E3779B97F4A7C15ULL;
    i64 i = (i64)(h >> 20) & (W->mcap - 1);
    while (W->mkeys[i] != -1 && W->mkeys[i] != key)
        i = (i + 1) & (W->mcap - 1);
    return i;
}

static int map_put(Learnt *W, i64 key, i64 first, i64 n) {
    if (2 * (W->mn + 1) > W->mcap) {
        i64 *keys = W->mkeys, *vals = W->mval, cap = W->mcap, count = W->mn;
        W->mkeys = W->mval = NULL;
        if (map_init(W, 2 * cap) < 0) {
            PyMem_Free(keys);
            PyMem_Free(vals);
            return -1;
        }
        for (i64 j = 0; j < cap; j++)
            if (keys[j] != -1) {
                i64 s = map_slot(W, keys[j]);
                W->mkeys[s] = keys[j];
                W->mval[2 * s] = vals[2 * j];
                W->mval[2 * s + 1] = vals[2 * j + 1];
            }
        W->mn = count;
        PyMem_Free(keys);
        PyMem_Free(vals);
    }
    i64 s = map_slot(W, key);
    W->mkeys[s] = key;
    W->mval[2 * s] = first;
    W->mval[2 * s + 1] = n;
    W->mn++;
    return 0;
}

static int pool_room(Learnt *W, i64 n) {
    if (W->pool_n + n <= W->pool_cap)
        return 0;
    i64 cap = W->pool_cap ? W->pool_cap : 4096;
    while (cap < W->pool_n + n)
        cap *= 2;
    double *cum = (double *)PyMem_Realloc(W->cum, sizeof(double) * cap);
    if (cum == NULL)
        return -1;
    W->cum = cum;
    i64 *outs = (i64 *)PyMem_Realloc(W->outs, sizeof(i64) * cap);
    if (outs == NULL)
        return -1;
    W->outs = outs;
    W->pool_cap = cap;
    return 0;
}

/* the entry Python gives for (a, h) at the current KB, appended to the pool; its first
   outcome, or -1 with L->err */
static i64 entry_miss(Loop *L, Learnt *W, i64 a, i64 h, i64 *n_out) {
    PyObject *kb = PyList_New(L->n_vars), *res = NULL, *cum = NULL, *outs = NULL;
    i64 first = -1;
    if (kb == NULL)
        goto done;
    for (int i = 0; i < L->n_vars; i++) {
        PyObject *v = PyLong_FromLongLong(L->kb[i]);
        if (v == NULL)
            goto done;
        PyList_SET_ITEM(kb, i, v);
    }
    res = PyObject_CallFunction(W->miss, "OLL", kb, a, h);
    if (res == NULL)
        goto done;
    if (!PyTuple_Check(res) || PyTuple_GET_SIZE(res) != 2) {
        PyErr_SetString(PyExc_TypeError, "T's entry is a pair");
        goto done;
    }
    cum = PySequence_Fast(PyTuple_GET_ITEM(res, 0), "cumulative probabilities");
    outs = cum ? PySequence_Fast(PyTuple_GET_ITEM(res, 1), "outcomes") : NULL;
    if (outs == NULL)
        goto done;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(cum);
    if (n < 1 || PySequence_Fast_GET_SIZE(outs) != n) {
        PyErr_SetString(PyExc_ValueError, "T's entry of inconsistent sizes");
        goto done;
    }
    if (pool_room(W, n) < 0) {
        PyErr_NoMemory();
        goto done;
    }
    for (Py_ssize_t k = 0; k < n; k++) {
        double x = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(cum, k));
        i64 o = PyLong_AsLongLong(PySequence_Fast_GET_ITEM(outs, k));
        if (PyErr_Occurred())
            goto done;
        if (o < OUT_NOTHING || o >= W->I[LS_N_CHANGES] ||
            (o == OUT_NETWORK && !W->I[LS_HAS_TNET])) {
            PyErr_SetString(PyExc_ValueError, "T's entry names no outcome");
            goto done;
        }
        W->cum[W->pool_n + k] = x;
        W->outs[W->pool_n + k] = o;
    }
    first = W->pool_n;
    *n_out = n;
done:
    Py_XDECREF(kb);
    Py_XDECREF(res);
    Py_XDECREF(cum);
    Py_XDECREF(outs);
    if (first < 0)
        L->err = 1;
    return first;
}

/* JointSampler.step(kb, a, h, 0, u); 0, or -1 with L->err */
static int t_step(Loop *L, i64 a, i64 h) {
    Learnt *W = LW(L);
    const i64 *input = SEC(W, LO_INPUT), *stride = SEC(W, LO_INSTRIDE);
    i64 code = 0, first, n;
    for (i64 j = 0; j < W->I[LS_N_IN]; j++)
        code += L->kb[input[j]] * stride[j];
    i64 key = (code * W->I[LS_N_ACTS] + h) * W->I[LS_N_SYS] + a;
    i64 slot = map_slot(W, key), kept = 1;
    if (W->mkeys[slot] == key) {
        first = W->mval[2 * slot];
        n = W->mval[2 * slot + 1];
    } else {
        first = W->I[LS_N_LEVELS] ? mixture_entry(L, W, a, h, &n) : entry_miss(L, W, a, h, &n);
        if (first < 0)
            return -1;
        kept = W->pool_n + n <= W->keep_cap;
        if (kept) {
            W->pool_n += n;
            if (map_put(W, key, first, n) < 0) {
                PyErr_NoMemory();
                L->err = 1;
                return -1;
            }
        }
    }
    i64 k = bisect_clamp(W->cum + first, n, draw(L));
    i64 out = W->outs[first + k];
    (void)kept;  /* an entry not kept is used once, from the pool's free end */
    if (out == OUT_NETWORK) {
        if (net_draw(L, 0, a, h, 0) < 0)
            return -1;
        const i64 *t = SEC(W, LO_TNET);
        for (i64 j = 0; j < W->I[LS_TNET_N]; j++)
            L->kb[t[NET_W * j + 5]] = W->drawn[j];
        return 0;
    }
    if (out == OUT_NOTHING)
        return 0;
    const i64 *c = SEC(W, LO_CHGDATA) + SEC(W, LO_CHG)[out];
    for (i64 q = 0; q < c[0]; q++)
        L->kb[c[1 + 2 * q]] = c[2 + 2 * q];
    c += 1 + 2 * c[0];
    for (i64 q = 0; q < c[0]; q++) {
        const i64 *s = c + 1 + 3 * q;
        i64 v = L->kb[s[0]] + s[1];
        L->kb[s[0]] = v < 0 ? 0 : v > s[2] ? s[2] : v;
    }
    return 0;
}

#endif
