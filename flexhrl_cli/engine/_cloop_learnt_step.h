/* LearntWorld's step in C (world/learnt.py: execute, _declare, _remember, react, focus,
 * reset), on the learnt world's tables (_cloop_learnt.h) and its declared world's (the support's
 * declared steps: _cloop_world.h's tables).  The compiled loop never prints a dialogue (a
 * traced episode runs the reference), so `said` is None throughout: what _remember reads of
 * the acts said is each declared effect's user act, packed per effect (0: none kept).
 */
#ifndef FLEXHRL_CLOOP_LEARNT_STEP_H
#define FLEXHRL_CLOOP_LEARNT_STEP_H

#include "_cloop_learnt.h"

/* run_effects with the user's memory following the acts its effects say (`acts` per effect) */
static void said_effects(Loop *L, i64 first, i64 n, const i64 *acts) {
    const i64 *e = L->eff + first;
    for (i64 k = 0; k < n; k++) {
        if (pred(L, e[1])) {
            apply_effect(L, e);
            if (acts[k] > 0)
                LW(L)->memory = acts[k];
        }
        e += e[0];
    }
}

/* DeclaredWorld.execute (said None) */
static void tables_execute(Loop *L, i64 action) {
    if (L->I[H_UNRESP] >= 0 && pred(L, L->I[H_UNRESP]))
        return;
    const i64 *a = L->actions + ACTIONS_W * action;
    run_effects(L, a[0], a[1]);
}

/* LearntWorld._declare: the declared world's effects of `action` */
static void lw_declare(Loop *L, i64 action) {
    Learnt *W = LW(L);
    W->off++;
    W->declared = W->fresh = 1;
    if (L->I[H_UNRESP] >= 0 && pred(L, L->I[H_UNRESP])) {
        if (W->I[LS_UNRESP_ID] > 0)
            W->memory = W->I[LS_UNRESP_ID];
        return;
    }
    const i64 *a = L->actions + ACTIONS_W * action;
    said_effects(L, a[0], a[1], SEC(W, LO_EFFACT) + SEC(W, LO_AEFF)[action]);
}

static void lw_execute(Loop *L, i64 action) {
    Learnt *W = LW(L);
    i64 least_ = W->I[LS_MIN_SUPPORT];
    W->steps++;
    W->declared = 0;
    W->kept = -1;
    if (!least_ && SEC(W, LO_DONLY)[action]) {
        W->off++;
        tables_execute(L, action);
        return;
    }
    if (SEC(W, LO_DONLY)[action] || (least_ && user_evidence(L, W, action) < least_)) {
        lw_declare(L, action);
        return;
    }
    i64 act = user_draw(L, W, action);
    i64 heard = hear(L, W, act);
    int check = least_ && W->I[LS_HAS_TEV];
    if (check)
        memcpy(W->before, L->kb, sizeof(i64) * L->n_vars);
    if (t_step(L, action, heard) < 0)
        return;
    if (check) {
        i64 c = least(L, 0, W->before, L->kb, action, heard, 0);
        if (c < 0)
            return;
        if (c < least_) {
            memcpy(L->kb, W->before, sizeof(i64) * L->n_vars);
            /* models.support.insist_declared: a person insisting here is never quiet */
            int loud = SEC(W, LO_LOUD)[act] || (W->I[LS_INSIST_DECLARED]
                       && L->I[H_UNRESP] >= 0 && pred(L, L->I[H_UNRESP]));
            lw_declare(L, action);
            if (W->I[LS_KEEP_ACT] && SEC(W, LO_INIT)[act])
                W->kept = act;  /* ... whose person's event says the act drawn */
            else if (W->I[LS_KEEP_CHOICE] && !loud)
                W->kept = KEPT_QUIET;  /* ... in which the person takes no initiative */
            return;
        }
    }
    const i64 *person = SEC(W, LO_PERSON) + 2 * act, *pairs = SEC(W, LO_PAIRS);
    for (i64 q = 0; q < person[1]; q++)
        L->kb[pairs[2 * (person[0] + q)]] = pairs[2 * (person[0] + q) + 1];
    if (SEC(W, LO_KEEP)[act])
        W->memory = act;
    W->last_a = action;
    W->last_h = heard;
    W->fresh = 1;
}

/* does packed event k say user act j (one of its effects' acts, whatever their `when`)? */
static inline int event_says(const Learnt *W, i64 k, i64 j) {
    const i64 *ix = SEC(W, LO_ESAY), *says = SEC(W, LO_SAYS);
    for (i64 q = ix[k]; q < ix[k + 1]; q++)
        if (says[q] == j)
            return 1;
    return 0;
}

/* LearntWorld._react_kept: the kept act's first event whose `when` holds fires for certain,
   the other events that say an act do not, those that say none run at their rates.  0 (and
   nothing drawn): no event of task m says it, the declared events run as declared. */
static int lw_react_kept(Loop *L, i64 m, const double *p) {
    Learnt *W = LW(L);
    i64 kept = W->kept, found = 0;
    W->kept = -1;
    for (i64 k = L->event_ix[m]; k < L->event_ix[m + 1] && !found && kept >= 0; k++)
        found = pred(L, L->event[EVENT_W * k]) && event_says(W, k, kept);
    if (!found && !W->I[LS_KEEP_CHOICE])
        return 0;
    if (!found)
        kept = -1;  /* models.support.keep_choice: no event that says an act fires */
    const i64 *ix = SEC(W, LO_ESAY);
    for (i64 k = L->event_ix[m]; k < L->event_ix[m + 1]; k++) {
        const i64 *ev = L->event + EVENT_W * k;
        if (!pred(L, ev[0]))
            continue;  /* each `when` judged when its turn comes, as declared */
        if (kept >= 0 && event_says(W, k, kept)) {
            said_effects(L, ev[1], ev[2], SEC(W, LO_EFFACT) + SEC(W, LO_EEFF)[k]);
            kept = -1;  /* fired once */
        } else if (ix[k] == ix[k + 1] && draw(L) < p[k]) {
            said_effects(L, ev[1], ev[2], SEC(W, LO_EFFACT) + SEC(W, LO_EEFF)[k]);
        }
    }
    return 1;
}

/* LearntWorld._react_initiative (models.initiative: events): after a step on the support the
   bookkeeping events and those that say pure initiative acts (fev), in declared order, at the
   rates `p`; the last pure act said (pure, per effect) is the act G is asked with */
static void lw_react_initiative(Loop *L, i64 m, const double *p) {
    Learnt *W = LW(L);
    const i64 *fev = SEC(W, LO_FEV), *eeff = SEC(W, LO_EEFF);
    for (i64 k = L->event_ix[m]; k < L->event_ix[m + 1]; k++) {
        const i64 *ev = L->event + EVENT_W * k;
        if (!fev[k] || !pred(L, ev[0]) || !(draw(L) < p[k]))
            continue;
        const i64 *e = L->eff + ev[1], *acts = SEC(W, LO_EFFACT) + eeff[k];
        const i64 *pure = SEC(W, LO_PURE) + eeff[k];
        for (i64 q = 0; q < ev[2]; q++) {
            if (pred(L, e[1])) {
                apply_effect(L, e);
                if (acts[q] > 0)
                    W->memory = acts[q];
                if (pure[q] > 0)
                    W->last_h = pure[q];
            }
            e += e[0];
        }
    }
}

static void lw_react(Loop *L, i64 m) {
    Learnt *W = LW(L);
    /* the YAML's events, at the rates of this dialogue's kind where they are fitted per kind */
    const double *p = W->I[LS_N_KEV] ? W->kev + W->kind * W->I[LS_N_EVENTS] : L->d_event;
    if (!W->declared && W->I[LS_INIT_EVENTS]) {
        lw_react_initiative(L, m, p);
        return;
    }
    if (!W->declared) {  /* the declared person's bookkeeping */
        const i64 *ix = SEC(W, LO_BKIX), *bk = SEC(W, LO_BK);
        for (i64 j = ix[m]; j < ix[m + 1]; j++) {
            const i64 *ev = L->event + EVENT_W * bk[j];
            if (pred(L, ev[0]) && draw(L) < L->d_event[bk[j]])
                run_effects(L, ev[1], ev[2]);
        }
        return;
    }
    if ((W->kept >= 0 || W->kept == KEPT_QUIET) && lw_react_kept(L, m, p))
        return;
    for (i64 k = L->event_ix[m]; k < L->event_ix[m + 1]; k++) {
        const i64 *ev = L->event + EVENT_W * k;
        if (pred(L, ev[0]) && draw(L) < p[k])
            said_effects(L, ev[1], ev[2], SEC(W, LO_EFFACT) + SEC(W, LO_EEFF)[k]);
    }
}

static int lw_focus(Loop *L, int m) {
    Learnt *W = LW(L);
    if (!W->I[LS_HAS_G])
        return tables_focus(L, m);
    if (!W->fresh)
        return m;
    W->fresh = 0;
    if (W->declared)
        return tables_focus(L, m);
    i64 min = W->I[LS_MIN_SUPPORT];
    if (min && W->I[LS_HAS_GEV]) {
        i64 c = least(L, 1, L->kb, L->kb, W->last_a, W->last_h, m);
        if (c < 0)
            return m;
        if (c < min) {
            W->off++;
            return tables_focus(L, m);
        }
    }
    if (net_draw(L, 1, W->last_a, W->last_h, m) < 0)
        return m;
    if (W->I[LS_GNET_N] < 1 || W->drawn[0] < 0 || W->drawn[0] >= L->n_tasks) {
        PyErr_SetString(PyExc_RuntimeError, "G named no subtask");
        L->err = 1;
        return m;
    }
    return (int)W->drawn[0];
}

/* after DeclaredWorld.reset: LearntWorld.reset's kind of person (LatentUser.start: one u(),
   none when there is one kind), memory and flags */
static void lw_reset(Loop *L) {
    Learnt *W = LW(L);
    if (W->I[LS_N_KINDS] > 1)
        W->kind = bisect_clamp(W->kcum, W->I[LS_N_KINDS], draw(L));
    else
        W->kind = 0;
    W->memory = 0;
    W->declared = W->fresh = 0;
    W->kept = -1;
}

/* state() -> (steps, off, memory, declared, fresh, last a, last h, kind, kept act or -1) */
static PyObject *learnt_state(Learnt *W, PyObject *unused) {
    return Py_BuildValue("(LLLiiLLLL)", W->steps, W->off, W->memory, W->declared, W->fresh,
                         W->last_a, W->last_h, W->kind, W->kept);
}

static PyObject *learnt_set_state(Learnt *W, PyObject *args) {
    long long v[9];
    if (!PyArg_ParseTuple(args, "(LLLLLLLLL)", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6],
                          &v[7], &v[8]))
        return NULL;
    if (v[8] < KEPT_QUIET || v[8] >= W->I[LS_N_ACTS])
        return PyErr_Format(PyExc_ValueError, "no user act %lld kept", v[8]);
    if (v[2] < 0 || v[2] >= W->I[LS_N_ACTS])
        return PyErr_Format(PyExc_ValueError, "no user act %lld", v[2]);
    if (v[7] < 0 || v[7] >= W->I[LS_N_KINDS])
        return PyErr_Format(PyExc_ValueError, "no kind of person %lld", v[7]);
    W->steps = v[0];
    W->off = v[1];
    W->memory = v[2];
    W->declared = v[3] != 0;
    W->fresh = v[4] != 0;
    W->last_a = v[5];
    W->last_h = v[6];
    W->kind = v[7];
    W->kept = v[8];
    Py_RETURN_NONE;
}

static PyObject *learnt_kept(Learnt *W, PyObject *unused) {
    return Py_BuildValue("(LL)", W->mn, W->pool_n);
}

static PyMethodDef learnt_methods[] = {
    {"state", (PyCFunction)learnt_state, METH_NOARGS, "The world's state (see the header)."},
    {"set_state", (PyCFunction)learnt_set_state, METH_VARARGS, "The world's state, in."},
    {"kept", (PyCFunction)learnt_kept, METH_NOARGS, "T's entries kept, their outcomes."},
    {NULL, NULL, 0, NULL}
};

static PyTypeObject LearntType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "flexhrl_cli.engine._cloop.Learnt",
    .tp_basicsize = sizeof(Learnt),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "The learnt world's step in C (engine/compiled_learnt.py).",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)learnt_init,
    .tp_dealloc = (destructor)learnt_dealloc,
    .tp_methods = learnt_methods,
};

#endif
