/* T's mixture of a context in C: ChangeModel._mixture and JointSampler._compile
 * (world/change.py), for the entry of a context the first time it occurs.
 *
 * Per level (LEVELS: exact, relevant, act_heard, act_state, act) a map from the context's key
 * to its λ and its changes' shares, as Python computed them (engine/compiled_learnt.py's
 * _mixture packs ChangeModel._rows).  The sums are Python's, in its order: per level, for each
 * change of the row, out[k] + weight·p; then, over the changes in ascending order, the running
 * total.  Included by _cloop_learnt.h.
 */
#ifndef FLEXHRL_CLOOP_MIXTURE_H
#define FLEXHRL_CLOOP_MIXTURE_H

static inline i64 level_slot(const Learnt *W, int l, i64 key) {
    unsigned long long h = (unsigned long long)key * 0x9E3779B97F4A7C15ULL;
    i64 i = (i64)(h >> 20) & (W->lcap[l] - 1);
    while (W->lkeys[l][i] != -1 && W->lkeys[l][i] != key)
        i = (i + 1) & (W->lcap[l] - 1);
    return i;
}

static int levels_init(Learnt *W) {
    i64 nl = W->I[LS_N_LEVELS], nc = W->I[LS_N_CHANGES];
    if (nl < 0 || nl > MAX_LEVELS) {
        PyErr_SetString(PyExc_ValueError, "T's model has too many levels");
        return -1;
    }
    const i64 *lev = SEC(W, LO_MIXLEV), *mk = SEC(W, LO_MIXKEY);
    for (int l = 0; l < nl; l++) {
        i64 first = lev[4 * l + 2], n = lev[4 * l + 3], cap = 16;
        while (cap < 2 * n + 2)
            cap *= 2;
        PyMem_Free(W->lkeys[l]);
        PyMem_Free(W->lval[l]);
        W->lkeys[l] = (i64 *)PyMem_Malloc(sizeof(i64) * cap);
        W->lval[l] = (i64 *)PyMem_Malloc(sizeof(i64) * cap);
        if (W->lkeys[l] == NULL || W->lval[l] == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        W->lcap[l] = cap;
        for (i64 i = 0; i < cap; i++)
            W->lkeys[l][i] = -1;
        for (i64 e = first; e < first + n; e++) {
            i64 key = mk[3 * e];
            if (key < 0) {
                PyErr_SetString(PyExc_ValueError, "a negative context key");
                return -1;
            }
            i64 s = level_slot(W, l, key);
            if (W->lkeys[l][s] == -1) {
                W->lkeys[l][s] = key;
                W->lval[l][s] = e;
            }
        }
    }
    PyMem_Free(W->acc);
    PyMem_Free(W->touched);
    PyMem_Free(W->klist);
    W->acc = (double *)PyMem_Calloc(nc + 1, sizeof(double));
    W->touched = (unsigned char *)PyMem_Calloc(nc + 1, 1);
    W->klist = (i64 *)PyMem_Calloc(nc + 1, sizeof(i64));
    if (W->acc == NULL || W->touched == NULL || W->klist == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    return 0;
}

static int pool_room(Learnt *W, i64 n);

/* the entry of (a, h) at the current KB, appended to the pool; its first outcome, or -1 */
static i64 mixture_entry(Loop *L, Learnt *W, i64 a, i64 h, i64 *n_out) {
    const i64 *lev = SEC(W, LO_MIXLEV), *mk = SEC(W, LO_MIXKEY), *mixk = SEC(W, LO_MIXK);
    const i64 *rel = SEC(W, LO_REL) + 2 * a, *rd = SEC(W, LO_RELDATA) + 2 * rel[0];
    const i64 *input = SEC(W, LO_INPUT), *stride = SEC(W, LO_INSTRIDE);
    i64 nk = 0, full = 0, part = 0, na = W->I[LS_N_ACTS], ns = W->I[LS_N_SYS];
    for (i64 j = 0; j < W->I[LS_N_IN]; j++)
        full += L->kb[input[j]] * stride[j];
    for (i64 q = 0; q < rel[1]; q++)
        part += L->kb[rd[2 * q]] * rd[2 * q + 1];
    double left = 1.0;
    for (int l = 0; l < W->I[LS_N_LEVELS]; l++) {
        i64 which = lev[4 * l + 1], code = which == 0 ? full : which == 1 ? part : 0;
        i64 key = (code * (na + 1) + (lev[4 * l] ? h + 1 : 0)) * ns + a;
        i64 s = level_slot(W, l, key);
        if (W->lkeys[l][s] != key)
            continue;
        i64 e = W->lval[l][s];
        double lam = W->mixlam[e], weight = left * lam;
        for (i64 q = mk[3 * e + 1]; q < mk[3 * e + 1] + mk[3 * e + 2]; q++) {
            i64 k = mixk[q];
            if (!W->touched[k]) {
                W->touched[k] = 1;
                W->acc[k] = 0.0;
                W->klist[nk++] = k;
            }
            W->acc[k] = W->acc[k] + weight * W->mixp[q];
        }
        left *= 1.0 - lam;
    }
    for (i64 i = 1; i < nk; i++) {  /* sorted(mixture) */
        i64 k = W->klist[i], j = i;
        for (; j > 0 && W->klist[j - 1] > k; j--)
            W->klist[j] = W->klist[j - 1];
        W->klist[j] = k;
    }
    i64 n = nk + ((left > 0 || nk == 0) ? 1 : 0);
    if (pool_room(W, n) < 0) {
        for (i64 i = 0; i < nk; i++)
            W->touched[W->klist[i]] = 0;
        PyErr_NoMemory();
        L->err = 1;
        return -1;
    }
    double *cum = W->cum + W->pool_n, acc = 0.0;
    i64 *outs = W->outs + W->pool_n;
    for (i64 i = 0; i < nk; i++) {
        i64 k = W->klist[i];
        acc += W->acc[k];
        cum[i] = acc;
        outs[i] = k;
        W->touched[k] = 0;
    }
    if (n > nk) {  /* the probability left to the network (or to nothing) */
        cum[nk] = 1.0;
        outs[nk] = W->I[LS_HAS_TNET] ? -1 : -2;
    }
    cum[n - 1] = 1.0;
    *n_out = n;
    return W->pool_n;
}

#endif
