/* The build probe: the smallest extension that proves the optional build worked.
 *
 * setup.py builds it with the compiled engine's flags; flexhrl_cli.engine.engines imports it
 * to say whether a C build happened at all, apart from whether the compiled loop imports.
 * It computes nothing the learners use.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

static PyObject *
compiler(PyObject *self, PyObject *unused)
{
#ifdef __VERSION__
    return PyUnicode_FromString(__VERSION__);
#else
    return PyUnicode_FromString("unknown");
#endif
}

static PyMethodDef probe_methods[] = {
    {"compiler", compiler, METH_NOARGS, "The C compiler's version string this was built with."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef probe_module = {
    PyModuleDef_HEAD_INIT, "_cloop_probe", "The optional build's probe.", -1, probe_methods,
};

PyMODINIT_FUNC
PyInit__cloop_probe(void)
{
    return PyModule_Create(&probe_module);
}
