/* The declared world in C: the random stream, state sets, conditions, effects, events and G.
 *
 * Each function mirrors one of world/declared.py or world/compile.py, drawing the same uniform
 * floats in the same order.  Conditions are truth tables over their own variables (compiled.py
 * fills them by calling the generated Python predicates), so they agree with them by
 * construction.
 */
#ifndef FLEXHRL_CLOOP_WORLD_H
#define FLEXHRL_CLOOP_WORLD_H

#include "_cloop_core.h"

/* -- the random stream: engine.randomness.RandomStream, a block of rng.random(block) at a time */
static int refill(Loop *L) {
    PyObject *a = PyObject_CallMethod(L->rng, "random", "n", (Py_ssize_t)L->block);
    Py_buffer view;
    if (a == NULL)
        return -1;
    if (PyObject_GetBuffer(a, &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) {
        Py_DECREF(a);
        return -1;
    }
    if (view.itemsize != 8 || view.format == NULL || strcmp(view.format, "d") != 0) {
        PyBuffer_Release(&view);
        Py_DECREF(a);
        PyErr_SetString(PyExc_TypeError, "rng.random() did not return float64");
        return -1;
    }
    Py_XDECREF(L->buf_obj);
    L->buf_obj = a;  /* keeps the data alive */
    L->buf = (const double *)view.buf;
    L->buf_n = view.len / 8;
    L->pos = 0;
    PyBuffer_Release(&view);
    return L->buf_n > 0 ? 0 : -1;
}

static inline double draw(Loop *L) {
    if (L->pos >= L->buf_n) {
        if (L->err || refill(L) < 0) {
            L->err = 1;
            return 0.5;  /* the episode is abandoned; the exception is raised */
        }
    }
    return L->buf[L->pos++];
}

/* int(u() * n): an index into n choices */
static inline i64 draw_index(Loop *L, i64 n) {
    i64 k = (i64)(draw(L) * (double)n);
    return k < n ? k : n - 1;  /* never reached for u < 1; keeps memory safe */
}

/* -- sets of state keys (StateSpace.unseen, .switch) */
static int set_init(KeySet *s, i64 cap) {
    s->keys = (i64 *)PyMem_Malloc(sizeof(i64) * cap);
    if (s->keys == NULL)
        return -1;
    for (i64 i = 0; i < cap; i++)
        s->keys[i] = -1;
    s->cap = cap;
    s->n = 0;
    return 0;
}

static inline i64 set_slot(const KeySet *s, i64 key) {
    unsigned long long h = (unsigned long long)key * 0x9E3779B97F4A7C15ULL;
    i64 i = (i64)(h >> 20) & (s->cap - 1);
    while (s->keys[i] != -1 && s->keys[i] != key)
        i = (i + 1) & (s->cap - 1);
    return i;
}

static inline int set_has(const KeySet *s, i64 key) { return s->keys[set_slot(s, key)] == key; }

static int set_add(KeySet *s, i64 key) {  /* 1 added, 0 present, -1 no memory */
    i64 i = set_slot(s, key);
    if (s->keys[i] == key)
        return 0;
    if (2 * (s->n + 1) > s->cap) {
        KeySet bigger;
        if (set_init(&bigger, 2 * s->cap) < 0)
            return -1;
        for (i64 j = 0; j < s->cap; j++)
            if (s->keys[j] != -1)
                bigger.keys[set_slot(&bigger, s->keys[j])] = s->keys[j];
        bigger.n = s->n;
        PyMem_Free(s->keys);
        *s = bigger;
        i = set_slot(s, key);
    }
    s->keys[i] = key;
    s->n++;
    return 1;
}

static int log_add(Loop *L, i64 m, i64 key, i64 kind) {
    if (L->log_n + 3 > L->log_cap) {
        i64 cap = L->log_cap ? 2 * L->log_cap : 3 * 256;
        i64 *grown = (i64 *)PyMem_Realloc(L->log, sizeof(i64) * cap);
        if (grown == NULL)
            return -1;
        L->log = grown;
        L->log_cap = cap;
    }
    L->log[L->log_n++] = m;
    L->log[L->log_n++] = key;
    L->log[L->log_n++] = kind;
    return 0;
}

/* -- conditions: the value of predicate p (-1: absent, always true) in the knowledge base */
static inline int pred(const Loop *L, i64 p) {
    if (p < 0)
        return 1;
    const i64 *row = L->pred + PRED_W * p;
    const i64 *v = L->pvar + VAR_W * row[1];
    i64 idx = 0;
    for (i64 k = 0; k < row[0]; k++)
        idx += L->kb[v[VAR_W * k]] * v[VAR_W * k + 1];
    return L->B[row[2] + idx];
}

/* -- effects (compile.py's closures), each record [length, when, kind, ...] */
static void apply_effect(Loop *L, const i64 *e) {
    i64 *kb = L->kb;
    const i64 *p = e + 3;
    switch (e[2]) {
    case E_SET:
        for (i64 q = 0; q < p[0]; q++)
            kb[p[1 + 2 * q]] = p[2 + 2 * q];
        break;
    case E_UNIFORM: {  /* per draw: var, n, choices */
        const i64 *d = p + 1;
        for (i64 q = 0; q < p[0]; q++) {
            kb[d[0]] = d[2 + draw_index(L, d[1])];
            d += 2 + d[1];
        }
        break;
    }
    case E_CHOOSE: case E_BETA: {  /* var, n, first bound in D, values; the first x < bound */
        double x = draw(L);
        i64 n = p[1];
        const double *bound = L->d_eff + p[2];
        i64 q = 0;
        while (q < n && !(x < bound[q]))
            q++;
        if (q < n)
            kb[p[0]] = p[3 + q];
        else if (e[2] == E_BETA)  /* bisect_right past the end: the last bin */
            kb[p[0]] = p[3 + n - 1];
        break;
    }
    case E_COPY: {  /* target, key, p in D, ncorrect, correct..., then per c+1: (offset, n) */
        i64 t = p[0], c = p[4 + kb[p[1]]];
        double prob = L->d_eff[p[2]];
        if (c >= 0 && (prob >= 1.0 || draw(L) < prob)) {
            kb[t] = c;
        } else {
            const i64 *slot = p + 4 + p[3] + 2 * (c + 1);
            kb[t] = e[slot[0] + draw_index(L, slot[1])];
        }
        break;
    }
    case E_MOVE: {  /* target, p in D, ncells, aim per cell, then per cell: (offset, n) */
        i64 t = p[0], c = kb[t], cells = p[2];
        double prob = L->d_eff[p[1]];
        if (prob >= 1.0 || draw(L) < prob) {
            kb[t] = p[3 + c];
        } else {
            const i64 *slot = p + 3 + cells + 2 * c;
            kb[t] = e[slot[0] + draw_index(L, slot[1])];
        }
        break;
    }
    }
}

static void run_effects(Loop *L, i64 first, i64 n) {
    const i64 *e = L->eff + first;
    for (i64 k = 0; k < n; k++) {
        if (pred(L, e[1]))
            apply_effect(L, e);
        e += e[0];
    }
}

/* -- a world in Python: call its method, then read the knowledge base back */
enum { W_RESET, W_EXECUTE, W_REACT, W_FOCUS, W_ON_FOCUS, W_SUCCESS };

static int kb_pull(Loop *L) {
    PyObject *list = L->kb_list;
    if (!PyList_Check(list) || PyList_GET_SIZE(list) != L->n_vars) {
        PyErr_SetString(PyExc_RuntimeError, "the world changed the knowledge base's length");
        return -1;
    }
    for (int i = 0; i < L->n_vars; i++) {
        i64 v = PyLong_AsLongLong(PyList_GET_ITEM(list, i));
        if (v == -1 && PyErr_Occurred())
            return -1;
        if (v < 0 || v >= L->radix[i]) {  /* the tables would be read out of bounds */
            PyErr_Format(PyExc_ValueError, "the world wrote value %lld of variable %d, which "
                         "has %lld values", v, i, L->radix[i]);
            return -1;
        }
        L->kb[i] = v;
    }
    return 0;
}

/* world.<method>(first, kb, u, None) with the arguments its signature takes; -1 on error */
static i64 world_call(Loop *L, int which, i64 first) {
    PyObject *args[4] = {NULL, L->kb_list, L->u_obj, Py_None}, *res;
    size_t n;
    if (L->err)
        return -1;
    if (which == W_RESET || which == W_SUCCESS) {  /* reset(kb, u), success(kb) */
        res = PyObject_Vectorcall(L->calls[which], args + 1, which == W_RESET ? 2 : 1, NULL);
    } else {
        args[0] = PyLong_FromLongLong(first);
        if (args[0] == NULL) {
            L->err = 1;
            return -1;
        }
        /* execute(a, kb, u, said), react(m, kb, u, said), focus(m, kb, u), on_focus(m, kb) */
        n = which == W_ON_FOCUS ? 2 : which == W_FOCUS ? 3 : 4;
        res = PyObject_Vectorcall(L->calls[which], args, n, NULL);
        Py_DECREF(args[0]);
    }
    i64 out = 0;
    if (res != NULL && (which == W_FOCUS || which == W_SUCCESS)) {
        out = which == W_FOCUS ? PyLong_AsLongLong(res) : PyObject_IsTrue(res);
        if (out == -1 && PyErr_Occurred()) {
            Py_CLEAR(res);
        }
    }
    if (res == NULL || kb_pull(L) < 0) {
        Py_XDECREF(res);
        L->err = 1;
        return -1;
    }
    Py_DECREF(res);
    return out;
}

/* -- a learnt world's step in C (_cloop_learnt_step.h), where L->learnt is set */
static void lw_execute(Loop *L, i64 action);
static void lw_react(Loop *L, i64 m);
static int lw_focus(Loop *L, int m);
static void lw_reset(Loop *L);

/* -- DeclaredWorld */
static void env_execute(Loop *L, i64 action) {
    if (L->learnt) {
        lw_execute(L, action);
        return;
    }
    if (L->world) {
        world_call(L, W_EXECUTE, action);
        return;
    }
    if (L->I[H_UNRESP] >= 0 && pred(L, L->I[H_UNRESP]))
        return;  /* the user does not respond: the act changes nothing */
    const i64 *a = L->actions + ACTIONS_W * action;
    run_effects(L, a[0], a[1]);
}

static void env_react(Loop *L, i64 m) {
    if (L->learnt) {
        lw_react(L, m);
        return;
    }
    if (L->world) {
        world_call(L, W_REACT, m);
        return;
    }
    for (i64 k = L->event_ix[m]; k < L->event_ix[m + 1]; k++) {
        const i64 *ev = L->event + EVENT_W * k;
        if (pred(L, ev[0]) && draw(L) < L->d_event[k])
            run_effects(L, ev[1], ev[2]);
    }
}

/* DeclaredWorld.focus: the first declared G rule that fires (the learnt world's declared
   steps ask it too) */
static int tables_focus(Loop *L, int m) {
    for (i64 k = L->rule_ix[m]; k < L->rule_ix[m + 1]; k++) {
        const i64 *r = L->rule + RULE_W * k;
        double prob = L->d_rule[k];
        if (r[1] != m && pred(L, r[0]) && (prob >= 1.0 || draw(L) < prob))
            return (int)r[1];
    }
    return m;
}

static int env_focus(Loop *L, int m) {  /* G */
    if (L->learnt)
        return lw_focus(L, m);
    if (L->world) {
        i64 target = world_call(L, W_FOCUS, m);
        if (!L->err && (target < 0 || target >= L->n_tasks)) {
            PyErr_SetString(PyExc_RuntimeError, "G named no subtask");
            L->err = 1;
        }
        return L->err ? m : (int)target;
    }
    return tables_focus(L, m);
}

static inline void env_on_focus(Loop *L, int m) {
    if (L->world) {
        world_call(L, W_ON_FOCUS, m);
        return;
    }
    const i64 *slot = L->focus_slot + FOCUS_W * m;
    if (slot[0] >= 0)
        L->kb[slot[0]] = slot[1];
}

static int env_success(Loop *L) {
    if (L->world)
        return world_call(L, W_SUCCESS, 0) == 1;
    return L->I[H_SUCCESS] >= 0 ? pred(L, L->I[H_SUCCESS]) : 0;
}

#endif
