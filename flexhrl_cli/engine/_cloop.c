/* flexhrl_cli.engine._cloop: the training loop of engine/learner.py compiled, for
 * engine/compiled.py.  The pure-Python engine is the reference: for the same seed this gives
 * byte-identical episodes, θ and state spaces (tests/engine/test_compiled_equal.py).
 *
 * Build without fast-math and with -ffp-contract=off: every floating-point operation must be
 * the one Python does, in the same order.
 */
#include "_cloop_learner.h"
#include "_cloop_evidence.h"
#include "_cloop_learnt_step.h"

/* a C-contiguous buffer of `itemsize` bytes per item ("q" int64, "d" float64, "B" uint8) */
static int get_array(PyObject *obj, Py_ssize_t itemsize, int writable, void **data,
                     Py_ssize_t *n) {
    Py_buffer view;
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, &view, flags) < 0)
        return -1;
    if (view.itemsize != itemsize || view.ndim > 1) {
        PyBuffer_Release(&view);
        PyErr_SetString(PyExc_TypeError, "a flat array of the expected item size is needed");
        return -1;
    }
    *data = view.buf;
    *n = view.len / itemsize;
    PyBuffer_Release(&view);  /* the caller keeps a reference to obj */
    return 0;
}

static void loop_dealloc(Loop *L) {
    for (int i = 0; i < 3; i++)
        Py_XDECREF(L->objs[i]);
    Py_XDECREF(L->weights);
    Py_XDECREF(L->buf_obj);
    Py_XDECREF(L->world);
    Py_XDECREF(L->kb_list);
    Py_XDECREF(L->learnt);
    for (int i = 0; i < 6; i++)
        Py_XDECREF(L->calls[i]);
    if (L->unseen && L->sw)
        for (int m = 0; m < L->n_tasks; m++) {
            PyMem_Free(L->unseen[m].keys);
            PyMem_Free(L->sw[m].keys);
        }
    PyMem_Free(L->unseen);
    PyMem_Free(L->sw);
    PyMem_Free(L->w);
    sparse_free(L);
    PyMem_Free(L->kb);
    PyMem_Free(L->stack);
    PyMem_Free(L->frames);
    PyMem_Free(L->log);
    Py_TYPE(L)->tp_free((PyObject *)L);
}

static int set_weights(Loop *L, int m, PyObject *arr) {
    void *data;
    Py_ssize_t n;
    if (PyDict_Check(arr))  /* sparse θ: {index: value} (_cloop_sparse.h) */
        return sparse_set(L, m, arr) < 0 ? -1 : PyList_SetItem(L->weights, m, Py_NewRef(arr));
    if (get_array(arr, 8, 1, &data, &n) < 0)
        return -1;
    if (n != L->task[TASK_W * m + T_WSIZE]) {
        PyErr_SetString(PyExc_ValueError, "weights of the wrong size");
        return -1;
    }
    if (PyList_SetItem(L->weights, m, Py_NewRef(arr)) < 0)
        return -1;
    L->w[m] = (double *)data;
    if (L->sparse)
        sq_free(&L->sparse[m]);
    return 0;
}

/* Loop(I, D, B, weights, gamma, alpha) */
static int loop_init(Loop *L, PyObject *args, PyObject *kw) {
    PyObject *objs[3], *weights;
    void *data[3];
    Py_ssize_t n[3];
    double gamma, alpha;
    if (!PyArg_ParseTuple(args, "OOOO!dd", &objs[0], &objs[1], &objs[2], &PyList_Type,
                          &weights, &gamma, &alpha))
        return -1;
    Py_ssize_t sizes[3] = {8, 8, 1};
    for (int i = 0; i < 3; i++) {
        if (get_array(objs[i], sizes[i], 0, &data[i], &n[i]) < 0)
            return -1;
        Py_XSETREF(L->objs[i], Py_NewRef(objs[i]));
    }
    L->I = (const i64 *)data[0];
    L->D = (const double *)data[1];
    L->B = (const unsigned char *)data[2];
    if (n[0] < H_LEN) {
        PyErr_SetString(PyExc_ValueError, "the tables lack their header");
        return -1;
    }
    const i64 *I = L->I;
    L->pred = I + I[S_PRED]; L->pvar = I + I[S_PVAR]; L->eff = I + I[S_EFF];
    L->actions = I + I[S_ACTIONS]; L->event_ix = I + I[S_EVENT_IX]; L->event = I + I[S_EVENT];
    L->rule_ix = I + I[S_RULE_IX]; L->rule = I + I[S_RULE]; L->focus_slot = I + I[S_FOCUS];
    L->task = I + I[S_TASK]; L->act = I + I[S_ACT]; L->tmpl = I + I[S_TMPL];
    L->tvar = I + I[S_TVAR]; L->svar = I + I[S_SVAR]; L->init = I + I[S_INIT];
    L->rrule = I + I[S_RRULE]; L->rpos = I + I[S_RPOS]; L->radix = I + I[S_RADIX];
    L->d_eff = L->D + I[SD_EFF]; L->d_event = L->D + I[SD_EVENT]; L->d_rule = L->D + I[SD_RULE];
    L->d_task = L->D + I[SD_TASK]; L->d_rrule = L->D + I[SD_RRULE];
    L->n_vars = (int)I[H_N_VARS];
    L->n_tasks = (int)I[H_N_TASKS];
    L->max_actions = (int)I[H_MAX_ACTIONS];
    L->max_templates = (int)I[H_MAX_TEMPLATES];
    L->flexible = (int)I[H_FLEXIBLE];
    L->max_steps = I[H_MAX_STEPS];
    L->max_decisions = 10 * L->max_steps;
    L->block = I[H_BLOCK];
    L->gamma = gamma;
    L->alpha = alpha;
    if (PyList_GET_SIZE(weights) != L->n_tasks || L->n_tasks < 1) {
        PyErr_SetString(PyExc_ValueError, "one weight array per subtask is needed");
        return -1;
    }
    L->kb = (i64 *)PyMem_Calloc(L->n_vars + 1, sizeof(i64));
    L->stack = (i64 *)PyMem_Calloc(L->n_tasks, sizeof(i64));
    L->frames = (i64 *)PyMem_Calloc((size_t)L->n_tasks * (4 * L->max_actions +
                                    2 * L->max_templates) + 1, sizeof(i64));
    L->w = (double **)PyMem_Calloc(L->n_tasks, sizeof(double *));
    L->unseen = (KeySet *)PyMem_Calloc(L->n_tasks, sizeof(KeySet));
    L->sw = (KeySet *)PyMem_Calloc(L->n_tasks, sizeof(KeySet));
    if (!L->kb || !L->stack || !L->frames || !L->w || !L->unseen || !L->sw) {
        PyErr_NoMemory();
        return -1;
    }
    for (int m = 0; m < L->n_tasks; m++)
        if (set_init(&L->unseen[m], 64) < 0 || set_init(&L->sw[m], 64) < 0) {
            PyErr_NoMemory();
            return -1;
        }
    Py_XSETREF(L->weights, PyList_New(L->n_tasks));
    if (L->weights == NULL)
        return -1;
    for (int m = 0; m < L->n_tasks; m++) {
        PyList_SET_ITEM(L->weights, m, Py_NewRef(Py_None));
        if (set_weights(L, m, PyList_GET_ITEM(weights, m)) < 0)
            return -1;
    }
    return 0;
}

static PyObject *py_set_weights(Loop *L, PyObject *args) {
    int m;
    PyObject *arr;
    if (!PyArg_ParseTuple(args, "iO", &m, &arr))
        return NULL;
    if (m < 0 || m >= L->n_tasks)
        return PyErr_Format(PyExc_IndexError, "no subtask %d", m);
    if (set_weights(L, m, arr) < 0)
        return NULL;
    Py_RETURN_NONE;
}

/* set_states(m, unseen keys, switch keys): the sets of subtask m, from Python's */
static PyObject *py_set_states(Loop *L, PyObject *args) {
    int m;
    PyObject *objs[2];
    if (!PyArg_ParseTuple(args, "iOO", &m, &objs[0], &objs[1]))
        return NULL;
    if (m < 0 || m >= L->n_tasks)
        return PyErr_Format(PyExc_IndexError, "no subtask %d", m);
    KeySet *sets[2] = {&L->unseen[m], &L->sw[m]};
    for (int k = 0; k < 2; k++) {
        void *data;
        Py_ssize_t n;
        if (get_array(objs[k], 8, 0, &data, &n) < 0)
            return NULL;
        KeySet fresh;
        if (set_init(&fresh, 64) < 0)
            return PyErr_NoMemory();
        for (Py_ssize_t i = 0; i < n; i++)
            if (((i64 *)data)[i] < 0 || set_add(&fresh, ((i64 *)data)[i]) < 0) {
                PyMem_Free(fresh.keys);
                return PyErr_Format(PyExc_ValueError, "a negative state key or no memory");
            }
        PyMem_Free(sets[k]->keys);
        *sets[k] = fresh;
    }
    Py_RETURN_NONE;
}

/* set_world(world, kb list): the world's methods run in Python, on that list */
static PyObject *py_set_world(Loop *L, PyObject *args) {
    static const char *names[6] = {"reset", "execute", "react", "focus", "on_focus", "success"};
    PyObject *world, *kb_list, *calls[6];
    if (!PyArg_ParseTuple(args, "OO!", &world, &PyList_Type, &kb_list))
        return NULL;
    if (PyList_GET_SIZE(kb_list) != L->n_vars)
        return PyErr_Format(PyExc_ValueError, "a knowledge base of %d values", L->n_vars);
    for (int i = 0; i < 6; i++) {
        calls[i] = PyObject_GetAttrString(world, names[i]);
        if (calls[i] == NULL) {
            for (int j = 0; j < i; j++)
                Py_DECREF(calls[j]);
            return NULL;
        }
    }
    for (int i = 0; i < 6; i++)
        Py_XSETREF(L->calls[i], calls[i]);
    Py_XSETREF(L->world, Py_NewRef(world));
    Py_XSETREF(L->kb_list, Py_NewRef(kb_list));
    Py_RETURN_NONE;
}

/* set_learnt(Learnt or None): a learnt world's step in C (_cloop_learnt_step.h) */
static PyObject *py_set_learnt(Loop *L, PyObject *arg) {
    if (arg != Py_None && !PyObject_TypeCheck(arg, &LearntType))
        return PyErr_Format(PyExc_TypeError, "a _cloop.Learnt or None");
    if (arg != Py_None && (LW_OF(arg)->I[LS_N_VARS] != L->n_vars ||
                           LW_OF(arg)->I[LS_N_TASKS] != L->n_tasks))
        return PyErr_Format(PyExc_ValueError, "a learnt world of another shape");
    Py_XSETREF(L->learnt, arg == Py_None ? NULL : Py_NewRef(arg));
    Py_RETURN_NONE;
}

/* draw(): the next uniform float of the stream, for a world in Python (during a run only) */
static PyObject *py_draw(Loop *L, PyObject *unused) {
    if (L->rng == NULL)
        return PyErr_Format(PyExc_RuntimeError, "the compiled loop's stream is not running");
    double x = draw(L);
    if (L->err)
        return NULL;
    return PyFloat_FromDouble(x);
}

/* the end of a run: the stream and the world's u are released */
static void run_end(Loop *L) {
    Py_CLEAR(L->rng);
    Py_CLEAR(L->u_obj);
}

/* the stream's state in: (rng, block array or None, position) */
static int stream_in(Loop *L, PyObject *rng, PyObject *buf, Py_ssize_t pos) {
    Py_XSETREF(L->rng, Py_NewRef(rng));
    if (L->world) {
        Py_XSETREF(L->u_obj, PyObject_GetAttrString((PyObject *)L, "draw"));
        if (L->u_obj == NULL)
            return -1;
    }
    Py_CLEAR(L->buf_obj);
    L->buf = NULL;
    L->buf_n = 0;
    L->pos = 0;
    L->err = 0;
    L->log_n = 0;
    if (buf != Py_None) {
        void *data;
        Py_ssize_t n;
        if (get_array(buf, 8, 0, &data, &n) < 0)
            return -1;
        L->buf_obj = Py_NewRef(buf);
        L->buf = (const double *)data;
        L->buf_n = n;
        L->pos = pos < 0 ? 0 : pos;
    }
    return 0;
}

/* what changed besides θ: (block, position, decisions, options, kb, log of new states) */
static PyObject *state_out(Loop *L) {
    if (sparse_out(L) < 0)  /* sparse θ into its dicts */
        return NULL;
    PyObject *kb = PyList_New(L->n_vars), *log = PyList_New(L->log_n);
    if (kb == NULL || log == NULL) {
        Py_XDECREF(kb);
        Py_XDECREF(log);
        return NULL;
    }
    for (int i = 0; i < L->n_vars; i++)
        PyList_SET_ITEM(kb, i, PyLong_FromLongLong(L->kb[i]));
    for (i64 i = 0; i < L->log_n; i++)
        PyList_SET_ITEM(log, i, PyLong_FromLongLong(L->log[i]));
    PyObject *buf = L->buf_obj ? L->buf_obj : Py_None;
    return Py_BuildValue("(OnLLNN)", buf, (Py_ssize_t)L->pos, L->decisions, L->options, kb,
                         log);
}

/* state(): state_out of the last run, e.g. after it raised (a world in Python failed) */
static PyObject *py_state(Loop *L, PyObject *unused) { return state_out(L); }

/* run(epsilon, learn, rng, block, position, decisions, options)
   -> ((reward, steps, success, case1, case2, discounted return, end), state_out) */
static PyObject *py_run(Loop *L, PyObject *args) {
    double eps;
    int learn;
    PyObject *rng, *buf;
    Py_ssize_t pos;
    long long decisions, options;
    if (!PyArg_ParseTuple(args, "dpOOnLL", &eps, &learn, &rng, &buf, &pos, &decisions,
                          &options))
        return NULL;
    if (stream_in(L, rng, buf, pos) < 0) {
        run_end(L);
        return NULL;
    }
    L->decisions = decisions;
    L->options = options;
    if (run_episode(L, eps, learn) < 0) {
        run_end(L);
        return NULL;
    }
    EpisodeOut *e = &L->ep;
    run_end(L);
    return Py_BuildValue("((dLiLLdi)N)", e->reward, e->steps, e->success, e->case1, e->case2,
                         e->discounted_return, e->end, state_out(L));
}

/* run_many(epsilons, learn, rng, block, position, decisions, options, floats, ints)
   floats: (n, 2) float64 rows (reward, discounted return); ints: (n, 9) int64 rows (steps,
   success, case1, case2, end, state-actions, unseen, outside state-actions, switch
   state-actions after the episode).  -> state_out */
static PyObject *py_run_many(Loop *L, PyObject *args) {
    PyObject *eps_obj, *rng, *buf, *fobj, *iobj;
    int learn;
    Py_ssize_t pos, n_eps, nf, ni;
    long long decisions, options;
    void *eps_data, *fdata, *idata;
    if (!PyArg_ParseTuple(args, "OpOOnLLOO", &eps_obj, &learn, &rng, &buf, &pos, &decisions,
                          &options, &fobj, &iobj))
        return NULL;
    if (get_array(eps_obj, 8, 0, &eps_data, &n_eps) < 0 ||
        get_array(fobj, 8, 1, &fdata, &nf) < 0 || get_array(iobj, 8, 1, &idata, &ni) < 0)
        return NULL;
    if (nf < 2 * n_eps || ni < 9 * n_eps)
        return PyErr_Format(PyExc_ValueError, "output arrays too small");
    if (stream_in(L, rng, buf, pos) < 0) {
        run_end(L);
        return NULL;
    }
    L->decisions = decisions;
    L->options = options;
    double *f = (double *)fdata;
    i64 *out = (i64 *)idata;
    for (Py_ssize_t k = 0; k < n_eps; k++) {
        if ((k && PyErr_CheckSignals() < 0) || run_episode(L, ((double *)eps_data)[k], learn) < 0) {
            run_end(L);
            return NULL;
        }
        i64 sa = 0, unseen = 0, outside = 0, sw = 0;
        for (int m = 0; m < L->n_tasks; m++) {
            const i64 *t = L->task + TASK_W * m;
            sa += (t[T_SIZE0] + (L->flexible ? L->unseen[m].n : 0)) * t[T_NA];
            unseen += L->unseen[m].n;
            outside += L->unseen[m].n * t[T_NA];
            sw += L->sw[m].n * t[T_NA];
        }
        EpisodeOut *e = &L->ep;
        f[2 * k] = e->reward;
        f[2 * k + 1] = e->discounted_return;
        i64 row[9] = {e->steps, e->success, e->case1, e->case2, e->end, sa, unseen, outside, sw};
        memcpy(out + 9 * k, row, sizeof(row));
    }
    run_end(L);
    return state_out(L);
}

static PyMethodDef loop_methods[] = {
    {"run", (PyCFunction)py_run, METH_VARARGS, "One episode (see _cloop.c)."},
    {"run_many", (PyCFunction)py_run_many, METH_VARARGS, "Episodes in a row (see _cloop.c)."},
    {"set_weights", (PyCFunction)py_set_weights, METH_VARARGS, "θ of subtask m (float64)."},
    {"set_states", (PyCFunction)py_set_states, METH_VARARGS, "Unseen and switch keys of m."},
    {"set_world", (PyCFunction)py_set_world, METH_VARARGS, "A world whose methods are called."},
    {"set_learnt", (PyCFunction)py_set_learnt, METH_O, "A learnt world's step in C."},
    {"draw", (PyCFunction)py_draw, METH_NOARGS, "The stream's next float (during a run)."},
    {"state", (PyCFunction)py_state, METH_NOARGS, "What the last run changed besides θ."},
    {NULL, NULL, 0, NULL}
};

static PyTypeObject LoopType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "flexhrl_cli.engine._cloop.Loop",
    .tp_basicsize = sizeof(Loop),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "The compiled (Flex)HSMQ loop over packed tables (engine/compiled.py).",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)loop_init,
    .tp_dealloc = (destructor)loop_dealloc,
    .tp_methods = loop_methods,
};

static struct PyModuleDef cloop_module = {
    PyModuleDef_HEAD_INIT, "_cloop", "The compiled training loop (engine/compiled.py).", -1,
    NULL, NULL, NULL, NULL, NULL
};

PyMODINIT_FUNC PyInit__cloop(void) {
    if (PyType_Ready(&LoopType) < 0 || PyType_Ready(&EvidenceType) < 0 ||
        PyType_Ready(&LearntType) < 0)
        return NULL;
    PyObject *mod = PyModule_Create(&cloop_module);
    if (mod == NULL)
        return NULL;
    if (PyModule_AddObjectRef(mod, "Loop", (PyObject *)&LoopType) < 0 ||
        PyModule_AddObjectRef(mod, "Evidence", (PyObject *)&EvidenceType) < 0 ||
        PyModule_AddObjectRef(mod, "Learnt", (PyObject *)&LearntType) < 0 ||
        PyModule_AddIntConstant(mod, "HEADER", H_LEN) < 0 ||
        PyModule_AddIntConstant(mod, "LEARNT_HEADER", L_LEN) < 0 ||
        PyModule_AddIntConstant(mod, "TASK_W", TASK_W) < 0) {
        Py_DECREF(mod);
        return NULL;
    }
    return mod;
}
