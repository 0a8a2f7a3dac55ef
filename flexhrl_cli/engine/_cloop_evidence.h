/* world/learnt.py's Evidence.least in C: the fewest corpus rows behind any target's parent
 * configuration at one step.  Integer arithmetic only, so it answers as the Python does; the
 * compiled learner gives its learnt world this one (LearntWorld.replace_evidence).
 *
 * Evidence(sources, first, counts, starts): per table t, its parents are the rows
 * sources[first[t]:first[t+1]] of (kind, index, stride) and its counts
 * counts[starts[t]:starts[t+1]].
 */
#ifndef FLEXHRL_CLOOP_EVIDENCE_H
#define FLEXHRL_CLOOP_EVIDENCE_H

#include "_cloop_core.h"

typedef struct {
    PyObject_HEAD
    PyObject *objs[4];
    const i64 *sources, *first, *counts, *starts;
    Py_ssize_t n_tables;
} Evidence;

static int get_array(PyObject *obj, Py_ssize_t itemsize, int writable, void **data,
                     Py_ssize_t *n);

static void evidence_dealloc(Evidence *E) {
    for (int i = 0; i < 4; i++)
        Py_XDECREF(E->objs[i]);
    Py_TYPE(E)->tp_free((PyObject *)E);
}

static int evidence_init(Evidence *E, PyObject *args, PyObject *kw) {
    PyObject *objs[4];
    void *data[4];
    Py_ssize_t n[4];
    if (!PyArg_ParseTuple(args, "OOOO", &objs[0], &objs[1], &objs[2], &objs[3]))
        return -1;
    for (int i = 0; i < 4; i++) {
        if (get_array(objs[i], 8, 0, &data[i], &n[i]) < 0)
            return -1;
        Py_XSETREF(E->objs[i], Py_NewRef(objs[i]));
    }
    E->sources = data[0];
    E->first = data[1];
    E->counts = data[2];
    E->starts = data[3];
    E->n_tables = n[1] - 1;
    if (n[1] < 1 || n[3] != n[1] || E->first[E->n_tables] * 3 > n[0] ||
        E->starts[E->n_tables] > n[2]) {
        PyErr_SetString(PyExc_ValueError, "evidence tables of inconsistent sizes");
        return -1;
    }
    return 0;
}

static int item(PyObject *seq, i64 i, i64 *out) {
    if (i < 0 || i >= PySequence_Fast_GET_SIZE(seq)) {
        PyErr_SetString(PyExc_IndexError, "a knowledge-base index out of range");
        return -1;
    }
    *out = PyLong_AsLongLong(PySequence_Fast_GET_ITEM(seq, i));
    return *out == -1 && PyErr_Occurred() ? -1 : 0;
}

/* least(before, after, a, h, m) */
static PyObject *evidence_least(Evidence *E, PyObject *args) {
    PyObject *before_obj, *after_obj, *before = NULL, *after = NULL, *result = NULL;
    long long a, h, m;
    if (!PyArg_ParseTuple(args, "OOLLL", &before_obj, &after_obj, &a, &h, &m))
        return NULL;
    before = PySequence_Fast(before_obj, "a knowledge base is a sequence");
    after = before ? PySequence_Fast(after_obj, "a knowledge base is a sequence") : NULL;
    if (after == NULL)
        goto done;
    i64 least = -1;
    int any = 0;
    for (Py_ssize_t t = 0; t < E->n_tables; t++) {
        i64 r = 0, v;
        for (i64 s = E->first[t]; s < E->first[t + 1]; s++) {
            const i64 *src = E->sources + 3 * s;
            if (src[0] == 0) {
                if (item(before, src[1], &v) < 0)
                    goto done;
            } else if (src[0] == 1) {
                v = a;
            } else if (src[0] == 2) {
                v = h;
            } else if (src[0] == 3) {
                v = m;
            } else if (item(after, src[1], &v) < 0) {
                goto done;
            }
            r += v * src[2];
        }
        i64 n = E->starts[t + 1] - E->starts[t];
        if (r < 0)  /* Python's negative index counts from the end */
            r += n;
        if (r < 0 || r >= n) {
            PyErr_SetString(PyExc_IndexError, "list index out of range");
            goto done;
        }
        i64 c = E->counts[E->starts[t] + r];
        if (!any || c < least) {
            least = c;
            any = 1;
        }
    }
    result = any ? PyLong_FromLongLong(least) : PyLong_FromLongLong(1LL << 62);
done:
    Py_XDECREF(before);
    Py_XDECREF(after);
    return result;
}

static PyMethodDef evidence_methods[] = {
    {"least", (PyCFunction)evidence_least, METH_VARARGS, "Evidence.least (world/learnt.py)."},
    {NULL, NULL, 0, NULL}
};

static PyTypeObject EvidenceType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "flexhrl_cli.engine._cloop.Evidence",
    .tp_basicsize = sizeof(Evidence),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "world/learnt.py's Evidence with least() in C.",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)evidence_init,
    .tp_dealloc = (destructor)evidence_dealloc,
    .tp_methods = evidence_methods,
};

#endif
