/*
 * Status codes and diagnostics shared by every spurdyn module.
 *
 * Every fallible library function returns a spurdyn_status: SPURDYN_OK (0) on
 * success, a negative code on failure. The library never prints, aborts or
 * exits; where a caller needs to know *which* input was wrong, functions fill
 * a spurdyn_diagnostic.
 */
#ifndef SPURDYN_STATUS_H
#define SPURDYN_STATUS_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* X-macro list: code, value, one-sentence message. Expanded once into the
 * enum and once into the message table so they cannot drift apart. */
#define SPURDYN_STATUS_LIST(X)                                                                     \
    X(SPURDYN_OK, 0, "success")                                                                    \
    X(SPURDYN_ERR_INVALID_ARG, -1, "invalid argument")                                             \
    X(SPURDYN_ERR_NOMEM, -2, "out of memory")                                                      \
    X(SPURDYN_ERR_PARSE, -3, "study text could not be parsed")                                     \
    X(SPURDYN_ERR_UNKNOWN_KEY, -4, "unknown section or key")                                       \
    X(SPURDYN_ERR_RANGE, -5, "value out of its allowed range")                                     \
    X(SPURDYN_ERR_GEOMETRY, -6, "gear geometry is not feasible")                                   \
    X(SPURDYN_ERR_NUMERIC, -7, "numerical failure")                                                \
    X(SPURDYN_ERR_IO, -8, "input/output failure")                                                  \
    X(SPURDYN_ERR_UNSUPPORTED, -9, "combination of options not supported")                         \
    X(SPURDYN_ERR_INTERRUPTED, -10, "stopped on request")

typedef enum spurdyn_status {
#define SPURDYN_STATUS_ENUM(name, value, msg) name = value,
    SPURDYN_STATUS_LIST(SPURDYN_STATUS_ENUM)
#undef SPURDYN_STATUS_ENUM
} spurdyn_status;

/* Static strings: never free them. Unknown codes give "unknown status". */
const char *spurdyn_status_name(spurdyn_status status);
const char *spurdyn_status_message(spurdyn_status status);

/* The longest sentence spurdyn gives for why something failed, with its
 * terminating zero: a diagnostic's message and every result's reason have
 * this size, so one is copied into another whole. */
#define SPURDYN_MESSAGE_MAX 320

/* Where and why an input was rejected. line is 0 when the input did not come
 * from a text line (a --set override, a parameter struct). key is
 * "section.key" or a parameter name, or a comma-separated list of the keys
 * that together caused it ("gear.z1,gear.x1"); message is a complete
 * sentence that names the offending value and the allowed range. */
typedef struct spurdyn_diagnostic {
    int line;
    char key[160];
    char message[SPURDYN_MESSAGE_MAX];
} spurdyn_diagnostic;

/* Clears a diagnostic (NULL is accepted and ignored). */
void spurdyn_diagnostic_clear(spurdyn_diagnostic *diag);

/* Fills diag (if non-NULL) printf-style and returns status, so a validator can
 * write `return spurdyn_diagnostic_set(diag, SPURDYN_ERR_RANGE, "gear.z1", ...)`. */
spurdyn_status spurdyn_diagnostic_set(spurdyn_diagnostic *diag, spurdyn_status status,
                                      const char *key, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* How far a long run has come: what a progress callback is handed after
 * each unit of work (a value of a continuation sweep, an evaluation of a
 * search). */
typedef struct spurdyn_progress {
    long done;        /* units finished */
    long total;       /* units in all; 0 where not known beforehand (a search) */
    double elapsed_s; /* since the run started [s] */
    double best;      /* a search's best feasible objective so far; NAN: none, or no search */
    int condition;    /* a search's condition of the unit: 0 healthy, 1 pitted, 2 robust */
} spurdyn_progress;

/* Called after each unit of work, on the thread that did it; a non-zero
 * return stops the run (a sweep ends with the values it has, a search with
 * its best so far, marked interrupted). */
typedef int (*spurdyn_progress_fn)(void *ctx, const spurdyn_progress *p);

#ifdef __cplusplus
}
#endif
#endif
