/* The C side of the Python package: study handles, and runs of the library
 * on a worker thread with the interpreter lock released, so that other
 * Python threads run meanwhile and Ctrl-C (KeyboardInterrupt) stops a run
 * within a polling interval. The package `spurdyn` (python/spurdyn/) is
 * the interface users see; this module is its engine. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
/* NumPy's API table casts object to function pointers, which ISO C does
 * not define and every platform NumPy runs on does */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include <numpy/arrayobject.h>
#pragma GCC diagnostic pop
#include <jansson.h>
#include <math.h>
#include <omp.h>
#include <pthread.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "spurdyn/case.h"
#include "spurdyn/output.h"
#include "spurdyn/study.h"
#include "spurdyn/sweep.h"

static PyObject *study_error; /* spurdyn.StudyError */

/* Raises StudyError(message) with the diagnostic's key and line. */
static PyObject *raise_study_error(spurdyn_status st, const spurdyn_diagnostic *diag)
{
    spurdyn_diagnostic named = *diag; /* the study's keys for the modules' parameters */
    spurdyn_study_name_keys(NULL, &named);
    const spurdyn_diagnostic *d = &named;
    const char *msg = d->message[0] ? d->message : spurdyn_status_message(st);
    PyObject *e = PyObject_CallFunction(study_error, "s", msg);
    if (!e)
        return NULL;
    PyObject *key = PyUnicode_FromString(d->key), *line = PyLong_FromLong(d->line),
             *status = PyUnicode_FromString(spurdyn_status_name(st));
    if (key && line && status && !PyObject_SetAttrString(e, "key", key) &&
        !PyObject_SetAttrString(e, "line", line) && !PyObject_SetAttrString(e, "status", status))
        PyErr_SetObject(study_error, e);
    Py_XDECREF(key);
    Py_XDECREF(line);
    Py_XDECREF(status);
    Py_DECREF(e);
    return NULL;
}

/* ---- studies ------------------------------------------------------------ */

typedef struct {
    PyObject_HEAD spurdyn_study *s;
    PyObject *measured; /* a capsule owning errors.measured_file's curves, or NULL */
    PyObject *fe;       /* a capsule owning mesh.model = fe's stiffness table, or NULL */
} StudyObject;

static PyTypeObject StudyType;

static PyObject *study_new(PyTypeObject *type, PyObject *args, PyObject *kw)
{
    (void)args;
    (void)kw;
    StudyObject *self = (StudyObject *)type->tp_alloc(type, 0);
    if (self && spurdyn_study_create(&self->s)) {
        Py_DECREF(self);
        return PyErr_NoMemory();
    }
    return (PyObject *)self;
}

static void study_dealloc(StudyObject *self)
{
    spurdyn_study_destroy(self->s);
    Py_XDECREF(self->measured);
    Py_XDECREF(self->fe);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyObject *study_parse(StudyObject *self, PyObject *args)
{
    const char *text;
    Py_ssize_t len;
    if (!PyArg_ParseTuple(args, "s#", &text, &len))
        return NULL;
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    spurdyn_status st = spurdyn_study_parse(self->s, text, (size_t)len, &d);
    if (st)
        return raise_study_error(st, &d);
    Py_RETURN_NONE;
}

static PyObject *study_set(StudyObject *self, PyObject *args)
{
    const char *key, *value;
    if (!PyArg_ParseTuple(args, "ss", &key, &value))
        return NULL;
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    spurdyn_status st = spurdyn_study_set(self->s, key, value, 0, &d);
    if (st)
        return raise_study_error(st, &d);
    Py_RETURN_NONE;
}

static PyObject *study_get(StudyObject *self, PyObject *args)
{
    const char *key;
    if (!PyArg_ParseTuple(args, "s", &key))
        return NULL;
    if (spurdyn_study_key_find(key) < 0) {
        spurdyn_diagnostic d;
        spurdyn_diagnostic_set(&d, SPURDYN_ERR_UNKNOWN_KEY, key, "'%s' is not a study key", key);
        d.line = 0;
        return raise_study_error(SPURDYN_ERR_UNKNOWN_KEY, &d);
    }
    char buf[SPURDYN_LIST_MAX + 1];
    return PyUnicode_FromString(spurdyn_study_value_text(self->s, key, buf, sizeof buf));
}

static void measured_free(PyObject *capsule)
{
    spurdyn_measured_profiles_free(PyCapsule_GetPointer(capsule, "spurdyn.measured"));
}

/* set_measured(csv_text): the curves of errors.measured_file, parsed and
 * given to the study (kept as long as the study or a copy of it). */
static PyObject *study_set_measured(StudyObject *self, PyObject *args)
{
    const char *text;
    if (!PyArg_ParseTuple(args, "s", &text))
        return NULL;
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    spurdyn_measured_profiles *m = NULL;
    spurdyn_status st = spurdyn_measured_profiles_parse(text, &m, &d);
    if (st)
        return raise_study_error(st, &d);
    PyObject *cap = PyCapsule_New(m, "spurdyn.measured", measured_free);
    if (!cap) {
        spurdyn_measured_profiles_free(m);
        return NULL;
    }
    Py_XDECREF(self->measured);
    self->measured = cap;
    spurdyn_study_set_measured(self->s, m);
    Py_RETURN_NONE;
}

static void fe_free(PyObject *capsule)
{
    spurdyn_fe_stiffness_free(PyCapsule_GetPointer(capsule, "spurdyn.fe"));
}

/* set_fe_stiffness(csv_text): mesh.model = fe's table, parsed and given to
 * the study (kept as long as the study or a copy of it). */
static PyObject *study_set_fe_stiffness(StudyObject *self, PyObject *args)
{
    const char *text;
    if (!PyArg_ParseTuple(args, "s", &text))
        return NULL;
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    spurdyn_fe_stiffness *f = NULL;
    spurdyn_status st = spurdyn_fe_stiffness_parse(text, &f, &d);
    if (st)
        return raise_study_error(st, &d);
    PyObject *cap = PyCapsule_New(f, "spurdyn.fe", fe_free);
    if (!cap) {
        spurdyn_fe_stiffness_free(f);
        return NULL;
    }
    Py_XDECREF(self->fe);
    self->fe = cap;
    spurdyn_study_set_fe_stiffness(self->s, f);
    Py_RETURN_NONE;
}

/* path(key, folder): a path key's file or folder, relative to the study
 * file's folder as spurdyn_study_path says (folder may be None). */
static PyObject *study_path(StudyObject *self, PyObject *args)
{
    const char *key, *folder;
    if (!PyArg_ParseTuple(args, "sz", &key, &folder))
        return NULL;
    char out[4096];
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    spurdyn_status st = spurdyn_study_path(self->s, key, folder, out, sizeof out, &d);
    if (st)
        return raise_study_error(st, &d);
    return PyUnicode_FromString(out);
}

/* geometry_hash(): the hash that names the geometry's fe table. */
static PyObject *study_geometry_hash(StudyObject *self, PyObject *unused)
{
    (void)unused;
    char hash[SPURDYN_GEOMETRY_HASH_LEN];
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    spurdyn_status st = spurdyn_study_geometry_hash(self->s, hash, &d);
    if (st)
        return raise_study_error(st, &d);
    return PyUnicode_FromString(hash);
}

static PyObject *study_dump(StudyObject *self, PyObject *unused)
{
    (void)unused;
    char *text = spurdyn_study_dump(self->s);
    if (!text)
        return PyErr_NoMemory();
    PyObject *r = PyUnicode_FromString(text);
    free(text);
    return r;
}

static PyObject *study_copy(StudyObject *self, PyObject *unused)
{
    (void)unused;
    StudyObject *c = (StudyObject *)StudyType.tp_alloc(&StudyType, 0);
    if (c && spurdyn_study_copy(self->s, &c->s)) {
        Py_DECREF(c);
        return PyErr_NoMemory();
    }
    if (c) {
        Py_XINCREF(self->measured);
        c->measured = self->measured;
        Py_XINCREF(self->fe);
        c->fe = self->fe;
    }
    return (PyObject *)c;
}

static PyMethodDef study_methods[] = {
    {"parse", (PyCFunction)study_parse, METH_VARARGS, "parse(text): read a study's INI text"},
    {"set", (PyCFunction)study_set, METH_VARARGS, "set(key, value): one key, as text"},
    {"get", (PyCFunction)study_get, METH_VARARGS, "get(key): a key's value, as text"},
    {"dump", (PyCFunction)study_dump, METH_NOARGS, "dump(): the whole study as INI text"},
    {"copy", (PyCFunction)study_copy, METH_NOARGS, "copy(): an independent copy"},
    {"set_measured", (PyCFunction)study_set_measured, METH_VARARGS,
     "set_measured(csv_text): the curves of errors.measured_file"},
    {"set_fe_stiffness", (PyCFunction)study_set_fe_stiffness, METH_VARARGS,
     "set_fe_stiffness(csv_text): mesh.model = fe's stiffness table"},
    {"path", (PyCFunction)study_path, METH_VARARGS,
     "path(key, folder): a path key's file or folder, relative to the study file's folder"},
    {"geometry_hash", (PyCFunction)study_geometry_hash, METH_NOARGS,
     "geometry_hash(): the hash that names the geometry's fe table"},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject StudyType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "_spurdyn.Study",
    .tp_basicsize = sizeof(StudyObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "a study: every key with its value (case A's where not set)",
    .tp_new = study_new,
    .tp_dealloc = (destructor)study_dealloc,
    .tp_methods = study_methods,
};

/* The resolved configuration of a Study object, or NULL with StudyError. */
static int resolve(PyObject *obj, spurdyn_study_config *cfg)
{
    if (!PyObject_TypeCheck(obj, &StudyType)) {
        PyErr_SetString(PyExc_TypeError, "expected a _spurdyn.Study");
        return -1;
    }
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    spurdyn_status st = spurdyn_study_resolve(((StudyObject *)obj)->s, cfg, &d);
    if (st) {
        raise_study_error(st, &d);
        return -1;
    }
    return 0;
}

/* ---- runs on a worker thread -------------------------------------------- */

/* A Python progress callback and the last progress of a run: written on
 * the run's threads (progress_store), read at the polls. */
typedef struct py_progress {
    PyObject *fn; /* progress(done, total, elapsed_s), or NULL */
    volatile long done, total, reported;
    volatile double elapsed;
    volatile sig_atomic_t *stop; /* the run's stop flag: the library's progress returns it */
} py_progress;

/* The optional progress argument: None or a callable. */
static int progress_arg(PyObject *arg, py_progress *p)
{
    p->reported = -1;
    if (arg == Py_None)
        return 0;
    if (!PyCallable_Check(arg)) {
        PyErr_SetString(PyExc_TypeError, "progress must be callable");
        return -1;
    }
    p->fn = arg;
    return 0;
}

/* A spurdyn_progress_fn keeping the library's progress for the polls. */
static int progress_store(void *ctx, const spurdyn_progress *pr)
{
    py_progress *p = ctx;
    p->total = pr->total;
    p->elapsed = pr->elapsed_s;
    p->done = pr->done;
    return p->stop && *p->stop;
}

typedef struct worker {
    void (*fn)(struct worker *w);
    void *ctx;
    py_progress *progress;      /* called at the polls when given */
    volatile sig_atomic_t stop; /* raised by Ctrl-C: the library's runs poll it */
    pthread_mutex_t lock;
    pthread_cond_t done_cv;
    int done;
} worker;

/* The Python progress callback, with the interpreter lock, when the
 * progress moved: a true return asks the run to stop; -1 with the
 * callback's exception set stops it too. */
static int progress_poll(worker *w)
{
    py_progress *p = w->progress;
    const long done = p ? p->done : 0;
    if (!p || !p->fn || done == p->reported)
        return 0;
    p->reported = done;
    PyObject *r = PyObject_CallFunction(p->fn, "lld", done, (long)p->total, p->elapsed);
    if (!r)
        return -1;
    const int stop = PyObject_IsTrue(r);
    Py_DECREF(r);
    if (stop < 0)
        return -1;
    if (stop)
        w->stop = 1;
    return 0;
}

/* The threads runs go to. A thread is kept once started and takes the next
 * run when idle: a run on a new thread each time was measured 10 % slower
 * (its allocator arena and caches start cold for every run). Concurrent
 * runs (from several Python threads) start more threads. */
typedef struct runner {
    pthread_mutex_t lock;
    pthread_cond_t cv;
    worker *job; /* the run to do, NULL while idle */
    struct runner *next;
} runner;

static pthread_mutex_t idle_lock = PTHREAD_MUTEX_INITIALIZER;
static runner *idle; /* threads waiting for a run */

static void *runner_main(void *arg)
{
    runner *r = arg;
    pthread_mutex_lock(&r->lock);
    for (;;) {
        while (!r->job)
            pthread_cond_wait(&r->cv, &r->lock);
        worker *w = r->job;
        pthread_mutex_unlock(&r->lock);
        w->fn(w);
        pthread_mutex_lock(&r->lock);
        r->job = NULL;
        pthread_mutex_lock(&idle_lock);
        r->next = idle;
        idle = r;
        pthread_mutex_unlock(&idle_lock);
        pthread_mutex_lock(&w->lock); /* the caller may free w once it sees done */
        w->done = 1;
        pthread_cond_signal(&w->done_cv);
        pthread_mutex_unlock(&w->lock);
    }
    return NULL;
}

/* A forked child has none of the parent's threads: it starts its own. */
static void runners_forget(void)
{
    pthread_mutex_init(&idle_lock, NULL);
    idle = NULL;
}

/* Hands w to an idle thread, or to a new one; -1 when none can start. */
static int dispatch(worker *w)
{
    pthread_mutex_lock(&idle_lock);
    runner *r = idle;
    if (r)
        idle = r->next;
    pthread_mutex_unlock(&idle_lock);
    if (!r) {
        pthread_t th;
        pthread_attr_t attr;
        r = calloc(1, sizeof *r);
        if (!r || pthread_attr_init(&attr)) {
            free(r);
            return -1;
        }
        pthread_mutex_init(&r->lock, NULL);
        pthread_cond_init(&r->cv, NULL);
        pthread_attr_setdetachstate(&attr, PTHREAD_CREATE_DETACHED);
        const int failed = pthread_create(&th, &attr, runner_main, r);
        pthread_attr_destroy(&attr);
        if (failed) {
            pthread_mutex_destroy(&r->lock);
            pthread_cond_destroy(&r->cv);
            free(r);
            return -1;
        }
    }
    pthread_mutex_lock(&r->lock);
    r->job = w;
    pthread_cond_signal(&r->cv);
    pthread_mutex_unlock(&r->lock);
    return 0;
}

/* ---- runs on the calling thread ------------------------------------------ */

/* A run without a progress callback needs no Python while it runs: it runs
 * on the calling thread with the interpreter lock released (handing it to
 * another thread and back was measured to cost a tenth of a short
 * simulation). On Python's main thread SIGINT and SIGTERM then go to a
 * handler of the run's own, which raises the run's stop flag; after the run
 * the signal is raised again under Python's handlers, so that Python acts
 * on it as always (KeyboardInterrupt for Ctrl-C). Signals reach Python code
 * on the main thread only, so elsewhere a run needs no handler. */
static unsigned long main_thread;        /* PyThread_get_thread_ident of the main thread */
static volatile sig_atomic_t *run_stop;  /* the inline run's stop flag */
static volatile sig_atomic_t run_signal; /* the signal that came during it, or 0 */

static void on_signal(int sig)
{
    run_signal = sig;
    if (run_stop)
        *run_stop = 1;
}

static int run_inline(worker *w)
{
    const bool main = PyThread_get_thread_ident() == main_thread;
    struct sigaction ours = {.sa_handler = on_signal}, old_int, old_term;
    sigemptyset(&ours.sa_mask);
    bool caught = false;
    if (main) {
        run_signal = 0;
        run_stop = &w->stop;
        sigaction(SIGINT, NULL, &old_int);
        sigaction(SIGTERM, NULL, &old_term);
        /* a signal Python ignores stays ignored */
        caught = old_int.sa_handler != SIG_IGN && old_term.sa_handler != SIG_IGN;
        if (caught) {
            sigaction(SIGINT, &ours, NULL);
            sigaction(SIGTERM, &ours, NULL);
        }
    }
    Py_BEGIN_ALLOW_THREADS;
    w->fn(w);
    Py_END_ALLOW_THREADS;
    if (!caught)
        return 0;
    sigaction(SIGINT, &old_int, NULL);
    sigaction(SIGTERM, &old_term, NULL);
    run_stop = NULL;
    if (!run_signal)
        return 0;
    raise(run_signal); /* now to Python's handler */
    return PyErr_CheckSignals() < 0 ? -1 : 0;
}

/* Runs w->fn with the interpreter lock released: on the calling thread
 * when it has no progress to report (run_inline), else on a thread of its
 * own while this one checks for signals and calls the progress every
 * 20 ms; a signal's exception (KeyboardInterrupt) or a progress callback's
 * true raises w->stop, waits for the run to end and returns -1 (the
 * callback: 0 with w->stop set). */
static int run_released(worker *w)
{
    w->done = 0;
    w->stop = 0;
    if (w->progress)
        w->progress->stop = &w->stop;
    if (!w->progress || !w->progress->fn)
        return run_inline(w);
    pthread_mutex_init(&w->lock, NULL);
    pthread_cond_init(&w->done_cv, NULL);
    if (dispatch(w)) {
        pthread_mutex_destroy(&w->lock);
        pthread_cond_destroy(&w->done_cv);
        PyErr_SetString(PyExc_RuntimeError, "cannot start a thread for the run");
        return -1;
    }
    int interrupted = 0;
    for (;;) {
        int finished;
        Py_BEGIN_ALLOW_THREADS;
        struct timespec until;
        clock_gettime(CLOCK_REALTIME, &until);
        until.tv_nsec += 20 * 1000000L;
        if (until.tv_nsec >= 1000000000L) {
            until.tv_sec++;
            until.tv_nsec -= 1000000000L;
        }
        pthread_mutex_lock(&w->lock);
        if (!w->done)
            pthread_cond_timedwait(&w->done_cv, &w->lock, &until);
        finished = w->done;
        pthread_mutex_unlock(&w->lock);
        Py_END_ALLOW_THREADS;
        if (finished)
            break;
        if (interrupted || w->stop)
            continue; /* stopping: wait for the run to end */
        if (PyErr_CheckSignals() < 0 || progress_poll(w) < 0) {
            interrupted = 1;
            w->stop = 1;
        }
    }
    pthread_mutex_destroy(&w->lock);
    pthread_cond_destroy(&w->done_cv);
    return interrupted ? -1 : 0;
}

/* ---- simulate ------------------------------------------------------------ */

typedef struct sim_job {
    spurdyn_study_config cfg;
    spurdyn_sim_record rec;
    bool record;
    spurdyn_sim_result r;
    spurdyn_diagnostic why;
    spurdyn_status st;
} sim_job;

static void sim_run(worker *w)
{
    sim_job *j = w->ctx;
    j->cfg.base.sim.stop = &w->stop;
    j->st = spurdyn_case_simulate(&j->cfg.base, &j->r, j->record ? &j->rec : NULL, &j->why);
}

/* A NumPy array over n values of a record array, owning it through
 * owner (a capsule that frees the record). (NumPy's API calls cast table
 * entries to function pointers: see the include above.) */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
static PyObject *record_array(void *data, npy_intp n, int type, PyObject *owner)
{
    PyObject *a = PyArray_SimpleNewFromData(1, &n, type, data);
    if (!a)
        return NULL;
    PyArray_CLEARFLAGS((PyArrayObject *)a, NPY_ARRAY_WRITEABLE);
    Py_INCREF(owner);
    if (PyArray_SetBaseObject((PyArrayObject *)a, owner) < 0) {
        Py_DECREF(a);
        return NULL;
    }
    return a;
}
#pragma GCC diagnostic pop

static void record_free(PyObject *capsule)
{
    spurdyn_sim_record *r = PyCapsule_GetPointer(capsule, "spurdyn.record");
    spurdyn_sim_record_free(r);
    free(r);
}

/* The record's arrays (SI units) as a dict, without copying them. */
static PyObject *record_dict(spurdyn_sim_record *rec)
{
    spurdyn_sim_record *owned = malloc(sizeof *owned);
    if (!owned)
        return PyErr_NoMemory();
    *owned = *rec;
    memset(rec, 0, sizeof *rec); /* the capsule owns the arrays now */
    PyObject *cap = PyCapsule_New(owned, "spurdyn.record", record_free);
    if (!cap) {
        spurdyn_sim_record_free(owned);
        free(owned);
        return NULL;
    }
    const npy_intp n = (npy_intp)owned->n;
    struct {
        const char *name;
        void *data;
        int type;
    } cols[] = {{"t_s", owned->t, NPY_DOUBLE},
                {"accel_pinion_m_s2", owned->accel1, NPY_DOUBLE},
                {"accel_gear_m_s2", owned->accel2, NPY_DOUBLE},
                {"dte_m", owned->dte, NPY_DOUBLE},
                {"dte_rate_m_s", owned->dte_rate, NPY_DOUBLE},
                {"force_N", owned->force, NPY_DOUBLE},
                {"contact_pairs", owned->contact, NPY_INT}};
    PyObject *d = PyDict_New();
    for (size_t i = 0; d && i < sizeof cols / sizeof cols[0]; i++) {
        PyObject *a = record_array(cols[i].data, n, cols[i].type, cap);
        if (!a || PyDict_SetItemString(d, cols[i].name, a) < 0)
            Py_CLEAR(d);
        Py_XDECREF(a);
    }
    Py_DECREF(cap);
    return d;
}
#pragma GCC diagnostic pop

/* A jansson value as Python objects: objects as dicts (in their order),
 * arrays as lists, reals as floats (the same doubles the JSON text's 17
 * digits give back), integers, strings, booleans and null. */
static PyObject *py_of_json(const json_t *j)
{
    switch (json_typeof(j)) {
    case JSON_OBJECT: {
        PyObject *d = PyDict_New();
        const char *key;
        json_t *v;
        json_object_foreach((json_t *)j, key, v)
        {
            PyObject *pv = d ? py_of_json(v) : NULL;
            if (!pv || PyDict_SetItemString(d, key, pv) < 0)
                Py_CLEAR(d);
            Py_XDECREF(pv);
            if (!d)
                break;
        }
        return d;
    }
    case JSON_ARRAY: {
        PyObject *l = PyList_New((Py_ssize_t)json_array_size(j));
        for (size_t i = 0; l && i < json_array_size(j); i++) {
            PyObject *pv = py_of_json(json_array_get(j, i));
            if (!pv)
                Py_CLEAR(l);
            else
                PyList_SET_ITEM(l, (Py_ssize_t)i, pv);
        }
        return l;
    }
    case JSON_STRING:
        return PyUnicode_FromStringAndSize(json_string_value(j), (Py_ssize_t)json_string_length(j));
    case JSON_INTEGER:
        return PyLong_FromLongLong(json_integer_value(j));
    case JSON_REAL:
        return PyFloat_FromDouble(json_real_value(j));
    case JSON_TRUE:
        Py_RETURN_TRUE;
    case JSON_FALSE:
        Py_RETURN_FALSE;
    default:
        Py_RETURN_NONE;
    }
}

/* The run's outcome: (summary as a dict, record dict or None), or NULL with
 * the error (a failed run raises RuntimeError with the reason). */
static PyObject *sim_outcome(sim_job *j)
{
    if (j->st == SPURDYN_ERR_GEOMETRY || j->st == SPURDYN_ERR_RANGE)
        return raise_study_error(j->st, &j->why);
    if (j->st == SPURDYN_ERR_INTERRUPTED) { /* a signal whose Python handler did not raise */
        PyErr_SetString(PyExc_KeyboardInterrupt, "the run was stopped by a signal");
        return NULL;
    }
    if (j->st) {
        PyErr_Format(PyExc_RuntimeError, "the simulation failed: %s",
                     j->why.message[0] ? j->why.message : spurdyn_status_message(j->st));
        return NULL;
    }
    json_t *report = spurdyn_simulate_report(&j->cfg.base, &j->r);
    if (!report)
        return PyErr_NoMemory();
    PyObject *summary = py_of_json(report);
    json_decref(report);
    PyObject *rec = j->record ? record_dict(&j->rec) : (Py_INCREF(Py_None), Py_None);
    if (!summary || !rec) {
        Py_XDECREF(summary);
        Py_XDECREF(rec);
        return NULL;
    }
    return Py_BuildValue("(NN)", summary, rec);
}

static PyObject *py_simulate(PyObject *mod, PyObject *args)
{
    (void)mod;
    PyObject *study;
    int record = 0;
    if (!PyArg_ParseTuple(args, "O|p", &study, &record))
        return NULL;
    sim_job *j = calloc(1, sizeof *j);
    if (!j)
        return PyErr_NoMemory();
    j->record = record;
    PyObject *out = NULL;
    if (!resolve(study, &j->cfg)) {
        worker w = {.fn = sim_run, .ctx = j};
        if (!run_released(&w))
            out = sim_outcome(j);
    }
    spurdyn_sim_record_free(&j->rec);
    free(j);
    return out;
}

/* ---- mesh ------------------------------------------------------------------ */

typedef struct mesh_job {
    spurdyn_study_config cfg;
    spurdyn_case_model cm;
    spurdyn_case_statics s;
    spurdyn_diagnostic why;
    spurdyn_status st;
} mesh_job;

static void mesh_run(worker *w)
{
    mesh_job *j = w->ctx;
    j->st = spurdyn_case_build(&j->cfg.base, NULL, NULL, &j->cm, &j->why);
    if (!j->st)
        j->st =
            spurdyn_case_statics_compute(&j->cfg.base, &j->cm, j->cfg.ste_points, &j->s, &j->why);
}

/* A new float64 NumPy array of the given shape holding a copy of data. */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
static PyObject *array_copy(const double *data, int nd, const npy_intp *dims)
{
    PyObject *a = PyArray_SimpleNew(nd, (npy_intp *)dims, NPY_DOUBLE);
    if (a)
        memcpy(PyArray_DATA((PyArrayObject *)a), data,
               sizeof(double) * (size_t)PyArray_SIZE((PyArrayObject *)a));
    return a;
}
#pragma GCC diagnostic pop

static PyObject *py_mesh(PyObject *mod, PyObject *args)
{
    (void)mod;
    PyObject *study;
    if (!PyArg_ParseTuple(args, "O", &study))
        return NULL;
    mesh_job *j = calloc(1, sizeof *j);
    if (!j)
        return PyErr_NoMemory();
    PyObject *out = NULL;
    if (!resolve(study, &j->cfg)) {
        worker w = {.fn = mesh_run, .ctx = j};
        if (!run_released(&w)) {
            if (j->st == SPURDYN_ERR_NOMEM)
                PyErr_NoMemory();
            else if (j->st)
                raise_study_error(j->st, &j->why);
            else {
                char *text = spurdyn_mesh_report_json(&j->cfg.base, &j->cm, &j->s);
                const npy_intp n[2] = {j->s.points, j->s.pairs};
                const npy_intp nrev = (npy_intp)j->cfg.base.gear.teeth[0] * j->s.points;
                PyObject *summary = text ? PyUnicode_FromString(text) : PyErr_NoMemory();
                PyObject *ste = array_copy(j->s.ste, 1, n), *k = array_copy(j->s.pair_k, 2, n);
                PyObject *rev = j->s.ste_revolution ? array_copy(j->s.ste_revolution, 1, &nrev)
                                                    : (Py_INCREF(Py_None), Py_None);
                free(text);
                if (summary && ste && k && rev)
                    out = Py_BuildValue("(N{sNsNsN})", summary, "ste_m", ste,
                                        "pair_stiffness_N_per_m", k, "ste_revolution_m", rev);
                else {
                    Py_XDECREF(summary);
                    Py_XDECREF(ste);
                    Py_XDECREF(k);
                    Py_XDECREF(rev);
                }
            }
        }
    }
    spurdyn_case_statics_free(&j->s);
    spurdyn_case_model_free(&j->cm);
    free(j);
    return out;
}

/* ---- modes ------------------------------------------------------------------ */

static PyObject *py_modes(PyObject *mod, PyObject *args)
{
    (void)mod;
    PyObject *study;
    if (!PyArg_ParseTuple(args, "O", &study))
        return NULL;
    mesh_job *j = calloc(1, sizeof *j); /* the build of mesh's job; no statics */
    if (!j)
        return PyErr_NoMemory();
    PyObject *out = NULL;
    spurdyn_modes md;
    if (!resolve(study, &j->cfg)) {
        Py_BEGIN_ALLOW_THREADS; /* a build and a 6 x 6 eigenproblem: short */
        j->st = spurdyn_case_build(&j->cfg.base, NULL, NULL, &j->cm, &j->why);
        if (!j->st && spurdyn_model_modes(j->cm.model, &md))
            j->st = SPURDYN_ERR_NUMERIC;
        Py_END_ALLOW_THREADS;
        if (j->st == SPURDYN_ERR_NUMERIC)
            PyErr_SetString(PyExc_RuntimeError, "the eigen-solution failed");
        else if (j->st)
            raise_study_error(j->st, &j->why);
        else {
            char *text = spurdyn_modes_report_json(&j->cfg.base, j->cm.model, &md);
            const npy_intp nf = md.n, ns[2] = {md.n, 6};
            PyObject *summary = text ? PyUnicode_FromString(text) : PyErr_NoMemory();
            PyObject *f = array_copy(md.frequency_hz, 1, &nf);
            PyObject *sh = array_copy(&md.shape[0][0], 2, ns);
            free(text);
            if (summary && f && sh)
                out = Py_BuildValue("(N{sNsN})", summary, "frequency_hz", f, "shape", sh);
            else {
                Py_XDECREF(summary);
                Py_XDECREF(f);
                Py_XDECREF(sh);
            }
        }
    }
    spurdyn_case_model_free(&j->cm);
    free(j);
    return out;
}

/* ---- tolerance ---------------------------------------------------------------- */

typedef struct tol_job {
    spurdyn_study_config cfg;
    spurdyn_mc_stats stats[2][SPURDYN_TOLERANCE_MAX_LEVELS];
    spurdyn_case_model cm;
    spurdyn_diagnostic why;
    spurdyn_status st;
    py_progress progress;
} tol_job;

static void tol_run(worker *w)
{
    tol_job *j = w->ctx;
    /* the pinion's geometry gives the tolerance classes */
    j->st = spurdyn_case_build(&j->cfg.base, NULL, NULL, &j->cm, &j->why);
    if (j->st)
        return;
    const spurdyn_tolerance_config *t = &j->cfg.tolerance;
    j->cfg.base.sim.stop = &w->stop;
    spurdyn_mc_stats stats[2 * SPURDYN_TOLERANCE_MAX_LEVELS];
    j->st = spurdyn_tolerance_mc(&j->cfg.base, t->levels, t->nlevels, t->pitted, t->draws,
                                 t->quantile, t->threads, stats, progress_store, &j->progress);
    for (int c = 0; !j->st && c < (t->pitted ? 2 : 1); c++)
        for (int l = 0; l < t->nlevels; l++)
            j->stats[c][l] = stats[c * t->nlevels + l];
}

static PyObject *py_tolerance(PyObject *mod, PyObject *args)
{
    (void)mod;
    PyObject *study, *progress = Py_None;
    if (!PyArg_ParseTuple(args, "O|O", &study, &progress))
        return NULL;
    tol_job *j = calloc(1, sizeof *j);
    if (!j)
        return PyErr_NoMemory();
    PyObject *out = NULL;
    if (!progress_arg(progress, &j->progress) && !resolve(study, &j->cfg)) {
        const spurdyn_tolerance_config *t = &j->cfg.tolerance;
        worker w = {.fn = tol_run, .ctx = j, .progress = &j->progress};
        if (!run_released(&w)) {
            if (j->st == SPURDYN_ERR_NOMEM)
                PyErr_NoMemory();
            else if (j->st == SPURDYN_ERR_INTERRUPTED)
                PyErr_SetString(PyExc_KeyboardInterrupt, "the tolerance study was stopped");
            else if (j->st)
                raise_study_error(j->st, &j->why);
            else {
                spurdyn_tolerance_report rep = {
                    .base = &j->cfg.base, .cfg = t, .geometry = &j->cm.geometry};
                memcpy(rep.stats, j->stats, sizeof rep.stats);
                char *text = spurdyn_tolerance_report_json(&rep);
                out = text ? PyUnicode_FromString(text) : PyErr_NoMemory();
                free(text);
                if (out && progress_poll(&w) < 0) /* the last progress: all done */
                    Py_CLEAR(out);
            }
        }
    }
    spurdyn_case_model_free(&j->cm);
    free(j);
    return out;
}

static void owned_free(PyObject *capsule)
{
    free(PyCapsule_GetPointer(capsule, "spurdyn.array"));
}

/* A float64 NumPy array of the given shape over data (malloc'd), which it
 * then owns: no copy. On failure data is freed. */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
static PyObject *owned_array(double *data, int nd, const npy_intp *dims)
{
    PyObject *cap = data ? PyCapsule_New(data, "spurdyn.array", owned_free) : NULL;
    if (!cap) {
        free(data);
        return data ? NULL : PyErr_NoMemory();
    }
    PyObject *a = PyArray_SimpleNewFromData(nd, (npy_intp *)dims, NPY_DOUBLE, data);
    if (!a) {
        Py_DECREF(cap);
        return NULL;
    }
    if (PyArray_SetBaseObject((PyArrayObject *)a, cap) < 0) { /* takes cap even when failing */
        Py_DECREF(a);
        return NULL;
    }
    return a;
}
#pragma GCC diagnostic pop

/* ---- sweeps and design tables ---------------------------------------------- */

typedef struct sweep_job {
    spurdyn_plan_eval eval; /* first: the runner hands the job to the evaluation as its ctx */
    spurdyn_study_config cfg;
    spurdyn_plan *plan;
    size_t record_len;
    double *records;
    int *status;
    long npoints;
    spurdyn_status st;
    py_progress progress;
    double t0; /* the run's start (omp_get_wtime) */
} sweep_job;

/* A finished point (the runner calls it one at a time). */
static void sweep_done(void *ctx, long point, const double *rec, spurdyn_status st)
{
    sweep_job *j = ctx;
    memcpy(j->records + (size_t)point * j->record_len, rec, sizeof(double) * j->record_len);
    j->status[point] = (int)st;
    j->progress.elapsed = omp_get_wtime() - j->t0;
    j->progress.done = j->progress.done + 1;
}

static void sweep_run(worker *w)
{
    sweep_job *j = w->ctx;
    j->eval.stop = &w->stop;
    j->t0 = omp_get_wtime();
    j->st = j->eval.table ? spurdyn_table_run(&j->eval, &j->cfg, NULL, NULL, sweep_done, j,
                                              j->cfg.sweep.threads, &w->stop)
                          : spurdyn_points_run_grouped(j->npoints, NULL, j->record_len, 16,
                                                       spurdyn_plan_eval_group, sweep_done, j,
                                                       j->cfg.sweep.threads, &w->stop);
}

/* A 2-D view (rows x n, rows record_len apart) into the block cap owns. */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
static PyObject *rows_view(PyObject *cap, double *first, npy_intp rows, npy_intp n,
                           size_t record_len)
{
    npy_intp dims[2] = {rows, n},
             strides[2] = {(npy_intp)(sizeof(double) * record_len), (npy_intp)sizeof(double)};
    PyObject *a = PyArray_New(&PyArray_Type, 2, dims, NPY_DOUBLE, strides, first, 0,
                              NPY_ARRAY_ALIGNED | NPY_ARRAY_WRITEABLE, NULL);
    if (!a)
        return NULL;
    Py_INCREF(cap);
    if (PyArray_SetBaseObject((PyArrayObject *)a, cap) < 0) {
        Py_DECREF(a);
        return NULL;
    }
    return a;
}

/* A sweep's spectra and traces as arrays over its points (views into its
 * records, which they own from now on), or None when it has neither. */
static PyObject *sweep_arrays(sweep_job *j)
{
    const spurdyn_point_layout *l = &j->eval.layout;
    if (j->eval.table || (!l->spectra && !l->traces))
        Py_RETURN_NONE;
    double *records = j->records;
    PyObject *cap = PyCapsule_New(records, "spurdyn.array", owned_free);
    if (!cap)
        return NULL;
    j->records = NULL; /* the capsule owns them */
    const npy_intp np = j->npoints, nf = (npy_intp)l->nfreq, nt = (npy_intp)l->ntrace;
    const int spm = j->cfg.base.sim.steps_per_mesh;
    PyObject *d = PyDict_New();
    if (d && l->spectra) {
        const npy_intp dims[2] = {np, nf};
        PyObject *psd = rows_view(cap, records + SPURDYN_M_COUNT, np, nf, j->record_len);
        PyObject *f = PyArray_SimpleNew(2, (npy_intp *)dims, NPY_DOUBLE);
        if (f) { /* bin k at k fs / segment, fs = steps_per_mesh f_m of the point */
            double *fv = PyArray_DATA((PyArrayObject *)f);
            const double seg = 2.0 * (double)(nf - 1);
            for (npy_intp i = 0; i < np; i++)
                for (npy_intp k = 0; k < nf; k++)
                    fv[i * nf + k] =
                        (double)k * (spm * records[(size_t)i * j->record_len + SPURDYN_M_FM]) / seg;
        }
        if (!psd || !f || PyDict_SetItemString(d, "psd_accel_pinion_m2_s4_per_hz", psd) < 0 ||
            PyDict_SetItemString(d, "frequency_hz", f) < 0)
            Py_CLEAR(d);
        Py_XDECREF(psd);
        Py_XDECREF(f);
    }
    if (d && l->traces) {
        PyObject *acc = rows_view(cap, records + SPURDYN_M_COUNT + l->nfreq, np, nt, j->record_len);
        PyObject *t = PyArray_SimpleNew(1, (npy_intp *)&nt, NPY_DOUBLE);
        if (t) /* mesh periods from the largest |acceleration| of each point's record */
            for (npy_intp k = 0; k < nt; k++)
                ((double *)PyArray_DATA((PyArrayObject *)t))[k] =
                    ((double)k - (double)(nt / 2)) / spm;
        if (!acc || !t || PyDict_SetItemString(d, "accel_pinion_m_s2", acc) < 0 ||
            PyDict_SetItemString(d, "time_mesh_periods", t) < 0)
            Py_CLEAR(d);
        Py_XDECREF(acc);
        Py_XDECREF(t);
    }
    Py_DECREF(cap);
    return d;
}
#pragma GCC diagnostic pop

static PyObject *py_sweep(PyObject *mod, PyObject *args)
{
    (void)mod;
    PyObject *study, *progress = Py_None;
    int table = 0;
    if (!PyArg_ParseTuple(args, "O|pO", &study, &table, &progress))
        return NULL;
    sweep_job *j = calloc(1, sizeof *j);
    if (!j)
        return PyErr_NoMemory();
    PyObject *out = NULL;
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    if (progress_arg(progress, &j->progress) || resolve(study, &j->cfg))
        goto done;
    const spurdyn_study *s = ((StudyObject *)study)->s;
    spurdyn_status st = spurdyn_plan_create(s, &j->plan, &d);
    if (st) {
        raise_study_error(st, &d);
        goto done;
    }
    j->eval = (spurdyn_plan_eval){.study = s, .plan = j->plan, .table = table};
    spurdyn_point_layout_of(&j->cfg, !table && j->cfg.sweep.spectra, !table && j->cfg.sweep.traces,
                            &j->eval.layout);
    j->npoints = spurdyn_plan_points(j->plan);
    j->record_len = table ? SPURDYN_TABLE_RECORD : j->eval.layout.length;
    j->records = malloc(sizeof(double) * j->record_len * (size_t)(j->npoints ? j->npoints : 1));
    j->status = malloc(sizeof(int) * (size_t)(j->npoints ? j->npoints : 1));
    if (!j->records || !j->status) {
        PyErr_NoMemory();
        goto done;
    }
    for (long i = 0; i < j->npoints; i++)
        j->status[i] = SPURDYN_POINT_NOT_RUN;
    for (size_t i = 0; i < j->record_len * (size_t)j->npoints; i++)
        j->records[i] = (double)NAN; /* a point not run has no values */
    j->progress.total = j->npoints;
    worker w = {.fn = sweep_run, .ctx = j, .progress = &j->progress};
    if (run_released(&w))
        goto done;
    if (j->st) {
        PyErr_SetString(PyExc_MemoryError, spurdyn_status_message(j->st));
        goto done;
    }
    if (w.stop) { /* a progress callback asked to stop */
        PyErr_SetString(PyExc_KeyboardInterrupt, "the sweep was stopped");
        goto done;
    }
    if (progress_poll(&w) < 0) /* the last progress: all done */
        goto done;
    spurdyn_points_report rep = {.cfg = &j->cfg,
                                 .plan = j->plan,
                                 .npoints = j->npoints,
                                 .record_len = j->record_len,
                                 .records = j->records,
                                 .status = j->status,
                                 .table = table,
                                 .layout = &j->eval.layout};
    char *text = spurdyn_points_report_json(&rep);
    PyObject *summary = text ? PyUnicode_FromString(text) : PyErr_NoMemory();
    free(text);
    PyObject *arrays = summary ? sweep_arrays(j) : NULL;
    out = summary && arrays ? Py_BuildValue("(NN)", summary, arrays) : NULL;
    if (!out) {
        Py_XDECREF(summary);
        Py_XDECREF(arrays);
    }
done:
    spurdyn_plan_destroy(j->plan);
    free(j->records);
    free(j->status);
    free(j);
    return out;
}

/* ---- spectrum ------------------------------------------------------------ */

typedef struct spectrum_job {
    spurdyn_study_config cfg;
    spurdyn_case_model cm;
    spurdyn_spectrum_analysis a;
    spurdyn_diagnostic why;
    spurdyn_status st;
} spectrum_job;

static void spectrum_run(worker *w)
{
    spectrum_job *j = w->ctx;
    j->st = spurdyn_case_build(&j->cfg.base, NULL, NULL, &j->cm, &j->why);
    j->cfg.base.sim.stop = &w->stop;
    if (!j->st)
        j->st = spurdyn_spectrum_analyse(&j->cfg, &j->cm, &j->a, &j->why);
}

static PyObject *py_spectrum(PyObject *mod, PyObject *args)
{
    (void)mod;
    PyObject *study;
    if (!PyArg_ParseTuple(args, "O", &study))
        return NULL;
    spectrum_job *j = calloc(1, sizeof *j);
    if (!j)
        return PyErr_NoMemory();
    PyObject *out = NULL;
    if (!resolve(study, &j->cfg)) {
        worker w = {.fn = spectrum_run, .ctx = j};
        if (run_released(&w))
            ;
        else if (j->st == SPURDYN_ERR_NOMEM)
            PyErr_NoMemory();
        else if (j->st == SPURDYN_ERR_GEOMETRY || j->st == SPURDYN_ERR_RANGE)
            raise_study_error(j->st, &j->why);
        else if (j->st)
            PyErr_Format(PyExc_RuntimeError, "the simulation failed: %s",
                         j->why.message[0] ? j->why.message : spurdyn_status_message(j->st));
        else {
            spurdyn_spectrum_analysis *a = &j->a;
            char *text = spurdyn_spectrum_report_json(&j->cfg.base, a);
            PyObject *summary = text ? PyUnicode_FromString(text) : PyErr_NoMemory();
            free(text);
            const npy_intp nb = (npy_intp)a->bins, ns[2] = {a->nharmonics, 2 * a->sidebands + 1};
            PyObject *f = owned_array(a->frequency_hz, 1, &nb);
            PyObject *psd = owned_array(a->psd, 1, &nb);
            PyObject *sb = owned_array(a->sideband_amplitude, 2, ns);
            a->frequency_hz = a->psd = a->sideband_amplitude = NULL; /* the arrays own them */
            PyObject *rec = record_dict(&a->record);
            if (summary && f && psd && sb && rec)
                out = Py_BuildValue("(N{sNsNsNsN})", summary, "freq_hz", f,
                                    "psd_accel_pinion_m2_s4_per_hz", psd, "sideband_amplitude_m_s2",
                                    sb, "window", rec);
            else {
                Py_XDECREF(summary);
                Py_XDECREF(f);
                Py_XDECREF(psd);
                Py_XDECREF(sb);
                Py_XDECREF(rec);
            }
        }
    }
    spurdyn_spectrum_analysis_free(&j->a);
    spurdyn_case_model_free(&j->cm);
    free(j);
    return out;
}

/* ---- optimise ------------------------------------------------------------- */

typedef struct optimise_job {
    spurdyn_study_config cfg;
    spurdyn_optimizer *o;
    spurdyn_optim_outcome outcome;
    spurdyn_diagnostic why;
    spurdyn_status st;
    py_progress progress;
} optimise_job;

static void optimise_run(worker *w)
{
    optimise_job *j = w->ctx;
    j->st = spurdyn_optimizer_create(&j->cfg.base, &j->cfg.optim, &j->o, &j->why);
    if (j->st)
        return;
    spurdyn_optimizer_set_progress(j->o, progress_store, &j->progress);
    j->st = spurdyn_optimizer_optimise(j->o, &j->outcome);
}

static PyObject *py_optimise(PyObject *mod, PyObject *args)
{
    (void)mod;
    PyObject *study, *progress = Py_None;
    if (!PyArg_ParseTuple(args, "O|O", &study, &progress))
        return NULL;
    optimise_job *j = calloc(1, sizeof *j);
    if (!j)
        return PyErr_NoMemory();
    PyObject *out = NULL;
    if (!progress_arg(progress, &j->progress) && !resolve(study, &j->cfg)) {
        worker w = {.fn = optimise_run, .ctx = j, .progress = &j->progress};
        if (run_released(&w))
            ;
        else if (j->st == SPURDYN_ERR_NOMEM)
            PyErr_NoMemory();
        else if (j->st)
            raise_study_error(j->st, &j->why);
        else if (w.stop) /* a progress callback asked to stop */
            PyErr_SetString(PyExc_KeyboardInterrupt, "the optimisation was stopped");
        else if (progress_poll(&w) >= 0) { /* the last progress */
            const spurdyn_optimise_report rep = {.base = &j->cfg.base,
                                                 .params = &j->cfg.optim,
                                                 .outcome = &j->outcome,
                                                 .iso1328_class = j->cfg.iso1328_class};
            char *text = spurdyn_optimise_report_json(&rep);
            PyObject *summary = text ? PyUnicode_FromString(text) : PyErr_NoMemory();
            free(text);
            const npy_intp n = j->outcome.history;
            PyObject *obj = array_copy(j->outcome.history_objective, 1, &n);
            PyObject *best = array_copy(j->outcome.history_best, 1, &n);
            if (summary && obj && best)
                out = Py_BuildValue("(N{sNsN})", summary, "objective", obj, "best_so_far", best);
            else {
                Py_XDECREF(summary);
                Py_XDECREF(obj);
                Py_XDECREF(best);
            }
        }
    }
    spurdyn_optimizer_destroy(j->o);
    free(j);
    return out;
}

/* ---- simulate_many: the lanes and the threads ---------------------------- */

typedef struct many_job {
    int n, lanes, threads;
    spurdyn_study_config *cfg;
    spurdyn_case_run *runs;
} many_job;

static void many_run(worker *w)
{
    many_job *m = w->ctx;
    for (int i = 0; i < m->n; i++)
        m->cfg[i].base.sim.stop = &w->stop;
    /* designs per batch: each thread's lanes take a group at a time, two
     * groups per thread at least; the designs of a group with one gear
     * share its stiffness table (0.3 ms to build for case A, about as long
     * as a design's steady state in the lanes), so groups are as large as
     * that allows (16 .. 128) */
    const int threads = m->threads > 0 ? m->threads : 2;
    int group = (m->n + 2 * threads - 1) / (2 * threads);
    group = group < 16 ? 16 : group > 128 ? 128 : group;
    const int groups = (m->n + group - 1) / group;
#pragma omp parallel for schedule(dynamic) num_threads(threads)
    for (int g = 0; g < groups; g++) {
        const int k = g * group, n = m->n - k < group ? m->n - k : group;
        spurdyn_case_run_many(m->runs + k, n, m->lanes);
    }
}

static PyObject *py_simulate_many(PyObject *mod, PyObject *args)
{
    (void)mod;
    PyObject *seq;
    int lanes = 0, threads = 0;
    if (!PyArg_ParseTuple(args, "O|ii", &seq, &lanes, &threads))
        return NULL;
    PyObject *fast = PySequence_Fast(seq, "simulate_many takes a sequence of studies");
    if (!fast)
        return NULL;
    const Py_ssize_t n = PySequence_Fast_GET_SIZE(fast);
    many_job m = {.n = (int)n, .lanes = lanes, .threads = threads};
    m.cfg = calloc((size_t)(n ? n : 1), sizeof *m.cfg);
    m.runs = calloc((size_t)(n ? n : 1), sizeof *m.runs);
    PyObject *out = NULL;
    if (!m.cfg || !m.runs) {
        PyErr_NoMemory();
        goto done;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        if (resolve(PySequence_Fast_GET_ITEM(fast, i), &m.cfg[i]))
            goto done;
        m.runs[i].c = &m.cfg[i].base;
    }
    worker w = {.fn = many_run, .ctx = &m};
    if (run_released(&w))
        goto done;
    out = PyList_New(n);
    for (Py_ssize_t i = 0; out && i < n; i++) {
        sim_job j = {
            .cfg = m.cfg[i], .r = m.runs[i].result, .why = m.runs[i].why, .st = m.runs[i].status};
        PyObject *o = sim_outcome(&j);
        if (!o) {
            Py_CLEAR(out);
            break;
        }
        PyList_SET_ITEM(out, i, o);
    }
done:
    free(m.cfg);
    free(m.runs);
    Py_DECREF(fast);
    return out;
}

static PyMethodDef module_methods[] = {
    {"simulate", py_simulate, METH_VARARGS,
     "simulate(study, record=False): (summary dict, record arrays or None)"},
    {"mesh", py_mesh, METH_VARARGS,
     "mesh(study): (summary JSON text, {ste_m, pair_stiffness_N_per_m, ste_revolution_m})"},
    {"modes", py_modes, METH_VARARGS, "modes(study): (summary JSON text, {frequency_hz, shape})"},
    {"tolerance", py_tolerance, METH_VARARGS,
     "tolerance(study, progress=None): the tolerance study's JSON text"},
    {"sweep", py_sweep, METH_VARARGS,
     "sweep(study, table=False, progress=None): the sweep's or design table's JSON text"},
    {"spectrum", py_spectrum, METH_VARARGS,
     "spectrum(study): (summary JSON text, {freq_hz, psd_accel_pinion_m2_s4_per_hz, "
     "sideband_amplitude_m_s2, window})"},
    {"optimise", py_optimise, METH_VARARGS,
     "optimise(study, progress=None): (summary JSON text, {objective, best_so_far})"},
    {"simulate_many", py_simulate_many, METH_VARARGS,
     "simulate_many(studies, lanes=0, threads=0): [(summary dict, None), ...]"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module_def = {PyModuleDef_HEAD_INIT, .m_name = "_spurdyn",
                                        .m_doc = "the engine of the spurdyn package", .m_size = -1,
                                        .m_methods = module_methods};

PyMODINIT_FUNC PyInit__spurdyn(void);
PyMODINIT_FUNC PyInit__spurdyn(void)
{
    import_array();
    PyObject *threading = PyImport_ImportModule("threading");
    PyObject *mt = threading ? PyObject_CallMethod(threading, "main_thread", NULL) : NULL;
    PyObject *ident = mt ? PyObject_GetAttrString(mt, "ident") : NULL;
    main_thread = ident ? PyLong_AsUnsignedLong(ident) : 0;
    Py_XDECREF(ident);
    Py_XDECREF(mt);
    Py_XDECREF(threading);
    if (PyErr_Occurred())
        return NULL;
    if (pthread_atfork(NULL, NULL, runners_forget))
        return PyErr_NoMemory();
    if (PyType_Ready(&StudyType) < 0)
        return NULL;
    PyObject *m = PyModule_Create(&module_def);
    if (!m)
        return NULL;
    study_error = PyErr_NewExceptionWithDoc(
        "spurdyn.StudyError",
        "A study value, file or combination spurdyn refuses: .key names the study key(s), "
        ".line the line of the study text (0 when not from a line), the message the value "
        "and the allowed range.",
        PyExc_ValueError, NULL);
    Py_INCREF(&StudyType);
    if (!study_error || PyModule_AddObject(m, "Study", (PyObject *)&StudyType) < 0 ||
        PyModule_AddObject(m, "StudyError", study_error) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
