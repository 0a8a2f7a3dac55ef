/* (Flex)HSMQ-Learning in C: engine/learner.py's run_episode, _run, _loop and
 * _flexible_transition, engine/qfunction.py's LinearQ, one for one.
 *
 * The same floating-point operations in the same order (compile with -ffp-contract=off and
 * without fast-math): sums start from 0.0 as the Python does, γ^τ is pow() as Python's
 * float ** int is, greedy ties go to the first action in the subtask's order.
 */
#ifndef FLEXHRL_CLOOP_LEARNER_H
#define FLEXHRL_CLOOP_LEARNER_H

#include "_cloop_world.h"
#include "_cloop_sparse.h"

typedef struct { double total; i64 tau; int why; } RunOut;

static RunOut run_task(Loop *L, int m);

/* per stack depth: available, choices, next available, next choices (max_actions each), then
   offsets and next offsets (max_templates each) */
static inline i64 *frame(Loop *L, int depth) {
    return L->frames + (i64)depth * (4 * L->max_actions + 2 * L->max_templates);
}

/* FlexHSMQ._observe without the cache (what it caches is a function of the state) */
static int observe(Loop *L, int m, i64 *avail, i64 *offs, i64 *state, int *outside) {
    const i64 *t = L->task + TASK_W * m, *act = L->act + ACT_W * t[T_ACT];
    int n = 0;
    for (i64 a = 0; a < t[T_NA]; a++)
        if (pred(L, act[ACT_W * a + 2]))
            avail[n++] = a;
    for (i64 k = 0; k < t[T_NTMPL]; k++) {
        const i64 *tp = L->tmpl + TMPL_W * (t[T_TMPL] + k), *v = L->tvar + VAR_W * tp[1];
        i64 joint = 0;
        for (i64 j = 0; j < tp[0]; j++)
            joint += L->kb[v[VAR_W * j]] * v[VAR_W * j + 1];
        offs[k] = tp[2] + joint * t[T_NA];
    }
    i64 key = 0;
    const i64 *sv = L->svar + VAR_W * t[T_SVAR];
    for (i64 j = 0; j < t[T_NSVAR]; j++)
        key += L->kb[sv[VAR_W * j]] * sv[VAR_W * j + 1];
    *state = key;
    *outside = 0;
    if (t[T_NINIT] >= 0) {  /* S^m_0 given: binary search of its sorted keys */
        const i64 *keys = L->init + t[T_INIT];
        i64 lo = 0, hi = t[T_NINIT];
        while (lo < hi) {
            i64 mid = (lo + hi) / 2;
            if (keys[mid] < key)
                lo = mid + 1;
            else
                hi = mid;
        }
        *outside = !(lo < t[T_NINIT] && keys[lo] == key);
    }
    return n;
}

static int any_available(Loop *L, int c) {
    const i64 *t = L->task + TASK_W * c, *act = L->act + ACT_W * t[T_ACT];
    for (i64 a = 0; a < t[T_NA]; a++)
        if (pred(L, act[ACT_W * a + 2]))
            return 1;
    return 0;
}

static int can_act(Loop *L, int c) {  /* FlexHSMQ._can_act */
    const i64 *slot = L->focus_slot + FOCUS_W * c;
    if (slot[0] < 0 || L->kb[slot[0]] == slot[1])
        return any_available(L, c);
    i64 held = L->kb[slot[0]];
    L->kb[slot[0]] = slot[1];
    int r = any_available(L, c);
    L->kb[slot[0]] = held;
    return r;
}

static int choices_of(Loop *L, int m, const i64 *avail, int n, i64 *out) {  /* _choices */
    const i64 *act = L->act + ACT_W * L->task[TASK_W * m + T_ACT];
    int k = 0;
    for (int i = 0; i < n; i++) {
        i64 child = act[ACT_W * avail[i]];
        if (child < 0 || can_act(L, (int)child))
            out[k++] = avail[i];
    }
    return k;
}

static inline int outcome_of(const Loop *L, int m) {
    return pred(L, L->task[TASK_W * m + T_OUTCOME]);
}

/* -- LinearQ */
#define SPARSE(L, m) ((L)->sparse != NULL && (L)->sparse[m].dict != NULL)

static i64 q_greedy(Loop *L, int m, const i64 *offs, const i64 *ch, int n) {
    if (SPARSE(L, m))
        return sq_greedy(L, m, offs, ch, n);
    const double *w = L->w[m];
    i64 nt = L->task[TASK_W * m + T_NTMPL], best = ch[0];
    double best_q = -1e300;
    for (int i = 0; i < n; i++) {
        double q = 0.0;
        for (i64 k = 0; k < nt; k++)
            q += w[offs[k] + ch[i]];
        if (q > best_q) {
            best = ch[i];
            best_q = q;
        }
    }
    return best;
}

static double q_best(Loop *L, int m, const i64 *offs, const i64 *ch, int n) {
    if (SPARSE(L, m))
        return sq_best(L, m, offs, ch, n);
    const double *w = L->w[m];
    const i64 *t = L->task + TASK_W * m;
    double best = -1e300;
    for (int i = 0; i < n; i++) {
        double q = 0.0;
        for (i64 k = 0; k < t[T_NTMPL]; k++)
            q += w[offs[k] + ch[i]];
        if (q > best)
            best = q;
    }
    return best + (t[T_BIAS] ? w[0] : 0.0);
}

static void q_update(Loop *L, int m, const i64 *offs, i64 a, double target) {
    if (SPARSE(L, m))
        return sq_update(L, m, offs, a, target);
    double *w = L->w[m];
    const i64 *t = L->task + TASK_W * m;
    i64 nt = t[T_NTMPL];
    double q = t[T_BIAS] ? w[0] : 0.0;
    for (i64 k = 0; k < nt; k++)
        q += w[offs[k] + a];
    double step = L->alpha * (target - q) / (double)(nt + (t[T_BIAS] ? 1 : 0));
    for (i64 k = 0; k < nt; k++)
        w[offs[k] + a] += step;
    if (t[T_BIAS])
        w[0] += step;
}

/* task.reward (world.py's _reward): R^m of action a */
static double reward_of(const Loop *L, int m, i64 a, int same) {
    const i64 *t = L->task + TASK_W * m;
    const double *d = L->d_task + TASKD_W * m;
    double r = d[TD_STEP];
    if (t[T_HAS_TURN] && L->act[ACT_W * (t[T_ACT] + a) + 3])
        r += d[TD_TURN];
    if (t[T_HAS_SAME] && same)
        r += d[TD_SAME];
    for (i64 k = t[T_RRULE]; k < t[T_RRULE] + t[T_NRRULE]; k++) {
        const i64 *rr = L->rrule + RRULE_W * k;
        int hit = rr[2] < 0;
        for (i64 j = 0; j < rr[2] && !hit; j++)
            hit = L->rpos[rr[1] + j] == a;
        if (hit && pred(L, rr[0]))
            r += L->d_rrule[k];
    }
    return r;
}

/* -- the stack */
static inline int push(Loop *L, int m) {
    L->stack[L->stack_len++] = m;
    L->focus = L->stack_len - 1;
    return L->focus;
}

static inline void pop(Loop *L) {
    L->stack_len--;
    if (L->focus >= L->stack_len)
        L->focus = L->stack_len - 1;
}

static inline void announce(Loop *L, int m) {
    L->holder = m;
    env_on_focus(L, m);
}

/* _flexible_transition: returns the triggering action's r and τ in *r, *tau */
static void flexible_transition(Loop *L, int target, double *r, i64 *tau) {
    int depth = -1;
    for (int d = 0; d < L->stack_len; d++)
        if (L->stack[d] == target) {
            depth = d;
            break;
        }
    if (depth >= 0) {  /* case 1 */
        L->focus = depth;
        L->ep.case1++;
        announce(L, target);
        L->landing = target;
        L->landing_decision = L->decisions + 1;
        return;
    }
    L->ep.case2++;
    L->landing = target;
    L->landing_decision = L->decisions + 1;
    RunOut flex = run_task(L, target);
    if (L->err)
        return;
    *r += pow(L->gamma, (double)*tau) * flex.total;
    *tau += flex.tau;
    if (flex.why != END_INTERRUPTED) {
        L->focus = 0;
        announce(L, 0);
        L->landing = 0;
        L->landing_decision = L->decisions + 1;
    }
}

/* _loop: lines 4-29 of Algorithm 1 for m at stack depth `depth` */
static int loop_task(Loop *L, int m, int depth, double *total_out, double *pseudo_out,
                     i64 *tau_out, int *outcome_out) {
    const i64 *t = L->task + TASK_W * m, *act = L->act + ACT_W * t[T_ACT];
    const double *d = L->d_task + TASKD_W * m;
    double pseudo_of[3] = {0.0, d[TD_TERMINAL], d[TD_GOAL]};  /* by outcome */
    i64 *fr = frame(L, depth), ma = L->max_actions;
    i64 *avail = fr, *choices = fr + ma, *nxt_avail = fr + 2 * ma, *nxt_choices = fr + 3 * ma;
    i64 *offs = fr + 4 * ma, *nxt_offs = offs + L->max_templates;
    int composite = (int)t[T_COMPOSITE], outside, nxt_outside, n_nxt, nxt_outcome;
    double total = 0.0, with_pseudo = 0.0, discount = 1.0;
    i64 tau_total = 0, state, nxt_state;
    /* _look */
    int n_avail = observe(L, m, avail, offs, &state, &outside);
    int outcome = outcome_of(L, m), n_choices = 0;
    if (outcome == CONTINUE)
        n_choices = composite ? choices_of(L, m, avail, n_avail, choices) : n_avail;
    if (!composite && outcome == CONTINUE)
        memcpy(choices, avail, sizeof(i64) * n_avail);
    while (L->focus >= depth && outcome == CONTINUE && L->steps < L->max_steps && n_choices
           && L->decisions_left > 0 && !L->err) {
        i64 a;
        L->decisions_left--;
        if (L->learn) {
            L->decisions++;
            L->options += n_choices;
            if (outside && !set_has(&L->unseen[m], state)) {
                if (set_add(&L->unseen[m], state) < 0 || log_add(L, m, state, 0) < 0)
                    return -1;
                if (L->landing == m && L->decisions == L->landing_decision)
                    if (set_add(&L->sw[m], state) < 0 || log_add(L, m, state, 1) < 0)
                        return -1;
            }
        }
        if (n_choices == 1)  /* line 5: ε-greedy over the choices */
            a = choices[0];
        else if (L->epsilon > 0.0 && draw(L) < L->epsilon)
            a = choices[draw_index(L, n_choices)];
        else
            a = q_greedy(L, m, offs, choices, n_choices);
        i64 child = act[ACT_W * a];
        double r = 0.0;
        i64 tau = 1;
        if (child >= 0) {  /* lines 18-20: the child's discounted total */
            RunOut sub = run_task(L, (int)child);
            if (sub.why < 0)
                return -1;
            r = sub.total;
            tau = sub.tau;
            if (L->focus == depth && L->holder != m)
                announce(L, m);
        } else {  /* line 7 */
            env_execute(L, act[ACT_W * a + 1]);
            L->steps++;
            if (!L->err)
                env_react(L, m);
        }
        if (L->err)  /* a world in Python raised: stop here, as the reference does */
            return -1;
        n_nxt = observe(L, m, nxt_avail, nxt_offs, &nxt_state, &nxt_outside);
        nxt_outcome = outcome_of(L, m);
        double own = reward_of(L, m, a, nxt_state == state);  /* line 16 */
        L->ep.reward += own;
        r += own;
        if (L->flexible && L->focus == depth) {  /* line 8 */
            int target = env_focus(L, m);
            if (L->err)
                return -1;
            if (target != m) {  /* lines 9-14 */
                flexible_transition(L, target, &r, &tau);
                if (L->err)
                    return -1;
                n_nxt = observe(L, m, nxt_avail, nxt_offs, &nxt_state, &nxt_outside);
                nxt_outcome = outcome_of(L, m);
            }
        }
        double pseudo = pseudo_of[nxt_outcome];
        total += discount * r;  /* line 22 */
        with_pseudo += discount * (r + pseudo);
        discount *= tau == 1 ? L->gamma : pow(L->gamma, (double)tau);  /* line 23 */
        tau_total += tau;
        int n_nxt_choices = 0;
        if (nxt_outcome == CONTINUE) {
            if (composite)
                n_nxt_choices = choices_of(L, m, nxt_avail, n_nxt, nxt_choices);
            else {
                memcpy(nxt_choices, nxt_avail, sizeof(i64) * n_nxt);
                n_nxt_choices = n_nxt;
            }
        }
        if (L->learn) {  /* line 25, equation (7) */
            double future = n_nxt_choices ? q_best(L, m, nxt_offs, nxt_choices, n_nxt_choices)
                                          : 0.0;
            q_update(L, m, offs, a, (r + pseudo) + pow(L->gamma, (double)tau) * future);
        }
        memcpy(offs, nxt_offs, sizeof(i64) * t[T_NTMPL]);
        memcpy(choices, nxt_choices, sizeof(i64) * n_nxt_choices);
        state = nxt_state;
        outside = nxt_outside;
        outcome = nxt_outcome;
        n_choices = n_nxt_choices;
    }
    *total_out = total;
    *pseudo_out = with_pseudo;
    *tau_out = tau_total;
    *outcome_out = outcome;
    return n_choices;
}

/* _run: FLEXHSMQ(K, S) for subtask m; why < 0 on an error */
static RunOut run_task(Loop *L, int m) {
    RunOut out = {0.0, 0, -1};
    double with_pseudo;
    int outcome;
    if (L->stack_len >= L->n_tasks) {
        PyErr_SetString(PyExc_RuntimeError, "the subtask stack is deeper than the hierarchy");
        L->err = 1;
        return out;
    }
    int depth = push(L, m);
    announce(L, m);
    if (L->err)
        return out;
    int n_choices = loop_task(L, m, depth, &out.total, &with_pseudo, &out.tau, &outcome);
    if (n_choices < 0 || L->err) {
        L->err = 1;
        out.why = -1;
        return out;
    }
    if (L->focus < depth)  /* _end_reason */
        out.why = END_INTERRUPTED;
    else if (outcome != CONTINUE)
        out.why = outcome == GOAL ? END_GOAL : END_TERMINAL;
    else if (L->steps >= L->max_steps)
        out.why = END_STEP_LIMIT;
    else if (!n_choices)
        out.why = END_NO_ACTION;
    else
        out.why = END_DECISION_LIMIT;
    pop(L);
    if (depth == 0) {  /* _end_episode */
        const double *d = L->d_task + TASKD_W * m;
        L->ep.end = out.why;
        L->ep.discounted_return = with_pseudo;
        if (outcome == GOAL)
            L->ep.reward += d[TD_GOAL];
        else if (outcome == TERMINAL)
            L->ep.reward += d[TD_TERMINAL];
    }
    return out;
}

/* run_episode; 0, or -1 with a Python exception set */
static int run_episode(Loop *L, double epsilon, int learn) {
    L->epsilon = epsilon;
    L->learn = learn;
    for (int i = 0; i < L->n_vars; i++)
        L->kb[i] = 0;
    if (L->world) {  /* env.reset, on the zeroed list */
        for (int i = 0; i < L->n_vars; i++)
            if (PyList_SetItem(L->kb_list, i, PyLong_FromLong(0)) < 0)
                return -1;
        if (world_call(L, W_RESET, 0) < 0)
            return -1;
    } else {
        run_effects(L, L->I[H_START_OFF], L->I[H_START_N]);
        if (L->learnt)
            lw_reset(L);
    }
    L->stack_len = 0;
    L->focus = -1;
    L->steps = 0;
    L->decisions_left = L->max_decisions;
    L->holder = -1;
    L->landing = -1;
    memset(&L->ep, 0, sizeof(L->ep));
    L->ep.reward = 0.0;
    L->ep.discounted_return = 0.0;
    RunOut root = run_task(L, 0);
    if (L->err || root.why < 0) {
        if (!PyErr_Occurred())
            PyErr_SetString(PyExc_RuntimeError, "the compiled loop failed");
        return -1;
    }
    L->ep.steps = L->steps;
    L->ep.success = env_success(L);
    return L->err ? -1 : 0;
}

#endif
