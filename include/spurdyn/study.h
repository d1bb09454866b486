/*
 * Study files: INI text (read with libinih) whose keys carry engineering
 * units in their names (gear.module_mm, operation.torque_Nm, ...), plus
 * `section.key=value` overrides, strict validation and a lossless dump.
 *
 * A study holds every key's value exactly as written, in the key's unit;
 * spurdyn_study_resolve() converts them to the SI parameter structs of the
 * modules. The library works on text: the CLI reads and writes the files.
 */
#ifndef SPURDYN_STUDY_H
#define SPURDYN_STUDY_H

#include <stdbool.h>
#include <stddef.h>

#include "spurdyn/case.h"
#include "spurdyn/contact.h"
#include "spurdyn/geometry.h"
#include "spurdyn/mesh.h"
#include "spurdyn/model.h"
#include "spurdyn/nonlinear.h"
#include "spurdyn/optim.h"
#include "spurdyn/simulate.h"
#include "spurdyn/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum spurdyn_key_kind {
    SPURDYN_KEY_INT,
    SPURDYN_KEY_REAL,
    SPURDYN_KEY_CHOICE,
    SPURDYN_KEY_BOOL,
    SPURDYN_KEY_TEXT,
    SPURDYN_KEY_REAL_OR_CHOICE, /* a number in range, or one of the choices */
    SPURDYN_KEY_LIST,           /* up to 150 characters: words, numbers, ',', ':' and spaces */
    SPURDYN_KEY_PATH,           /* a file's path: up to 150 letters, digits, '-', '_', '.', '/' */
} spurdyn_key_kind;

/* One row of the key table: drives parsing, validation, --set, dumps and help. */
typedef struct spurdyn_key_info {
    const char *section;
    const char *name;
    spurdyn_key_kind kind;
    const char *unit;           /* "" when dimensionless */
    double min, max;            /* inclusive range of numbers */
    const char *default_text;   /* case A */
    const char *const *choices; /* NULL-terminated, for CHOICE / REAL_OR_CHOICE */
    const char *doc;
} spurdyn_key_info;

int spurdyn_study_key_count(void);
/* A key in words for figures and tables: its description up to the first
 * ':', ';' or " (" ("pinion speed"); the label adds the unit ("pinion speed
 * [rpm]"). Both write at most n bytes to buf and return buf. */
char *spurdyn_study_key_words(const spurdyn_key_info *k, char *buf, size_t n);
char *spurdyn_study_key_label(const spurdyn_key_info *k, char *buf, size_t n);
/* A key short, for legends: its section and name in words without the unit
 * suffix ("defect face width" for defect.face_width_mm). */
char *spurdyn_study_key_short(const spurdyn_key_info *k, char *buf, size_t n);
const spurdyn_key_info *spurdyn_study_key(int index);
/* Index of "section.key", or -1. */
int spurdyn_study_key_find(const char *dotted);
/* The key of a parameter the modules below the study name in their
 * diagnostics: "section.field" is the key without its unit suffix
 * (relief.amount for relief.amount_um, an SI field of the parameter
 * structs), or the key itself where it has none; -1 if none. */
int spurdyn_study_key_of_field(const char *field);
/* What a "section.key" that is not a study key may have meant. */
typedef enum spurdyn_key_advice {
    SPURDYN_ADVICE_NONE,    /* buf is "" */
    SPURDYN_ADVICE_RENAMED, /* buf: "OLD is now NEW: why" */
    SPURDYN_ADVICE_NEAREST  /* buf: "did you mean section.key?" */
} spurdyn_key_advice;
/* Writes the advice to buf (always terminated). The nearest key is the one
 * within a few edits (letters swapped, added, dropped or changed; case
 * ignored). */
spurdyn_key_advice spurdyn_study_key_advice(const char *dotted, char *buf, size_t size);
/* "did you mean WORD?" for a text near one of words (NULL-terminated), else
 * "". Returns buf. */
const char *spurdyn_study_word_advice(const char *const *words, const char *text, char *buf,
                                      size_t size);

#define SPURDYN_LIST_MAX 150 /* characters of a TEXT or LIST value */

/* A key's value list: items separated by commas, each a number or a word,
 * and ranges start:step:stop (stop included when the steps land on it);
 * with span, only the span lo .. hi of the numbers and lo:hi ranges is
 * kept (a Latin hypercube's axis). */
#define SPURDYN_VALUE_MAX 32 /* characters of one value */
typedef struct spurdyn_value_list {
    int n;
    char (*v)[SPURDYN_VALUE_MAX]; /* the values as text (none with span) */
    double lo, hi;                /* the numbers' span */
} spurdyn_value_list;

/* Expands list (at most max_values values from a range); an empty item, a
 * malformed range or a step that does not lead to its stop is an error
 * (diag->message; the caller names the key). */
spurdyn_status spurdyn_value_list_expand(const char *list, bool span, long max_values,
                                         spurdyn_value_list *out, spurdyn_diagnostic *diag);
void spurdyn_value_list_free(spurdyn_value_list *l);
/* The same as at most max numbers (a word is an error). */
spurdyn_status spurdyn_list_numbers(const char *list, double *values, int max, int *n,
                                    spurdyn_diagnostic *diag);

typedef struct spurdyn_study spurdyn_study;

/* A study with case A's values. */
spurdyn_status spurdyn_study_create(spurdyn_study **out);
void spurdyn_study_destroy(spurdyn_study *s);
spurdyn_status spurdyn_study_copy(const spurdyn_study *s, spurdyn_study **out);
/* The curves of errors.measured_file, read and parsed by the caller (a
 * library reads no file): borrowed, kept by copies of the study, and given
 * to every case resolved from it (errors.measured). */
void spurdyn_study_set_measured(spurdyn_study *s, const spurdyn_measured_profiles *m);
/* The stiffness table of mesh.model = fe, read and parsed by the caller:
 * borrowed like the measured curves (mesh.fe). */
void spurdyn_study_set_fe_stiffness(spurdyn_study *s, const spurdyn_fe_stiffness *f);
/* The geometry hash (spurdyn_mesh_geometry_hash) of the study's gear pair,
 * which names its mesh.model = fe table; resolved as with the energy model,
 * so no table needs to be loaded. Fails as spurdyn_study_resolve does. */
spurdyn_status spurdyn_study_geometry_hash(const spurdyn_study *s,
                                           char out[SPURDYN_GEOMETRY_HASH_LEN],
                                           spurdyn_diagnostic *diag);

/* Parses INI text of len bytes into s (on top of its current values). An
 * unknown section or key, a duplicate key, a malformed line, a NUL byte, a
 * line over 190 characters, an empty text, or a bad value is an error with
 * diag->line, diag->key and a message naming the allowed range. On error s
 * is left as it was. */
spurdyn_status spurdyn_study_parse(spurdyn_study *s, const char *text, size_t len,
                                   spurdyn_diagnostic *diag);

/* Sets "section.key" to value (text in the key's unit). line is recorded as
 * the key's origin (0 for a command-line override). Setting study.case
 * loads that case's values into every key not set explicitly. */
spurdyn_status spurdyn_study_set(spurdyn_study *s, const char *dotted, const char *value, int line,
                                 spurdyn_diagnostic *diag);

/* Parses "section.key=value" and sets it (line 0). */
spurdyn_status spurdyn_study_assign(spurdyn_study *s, const char *assignment,
                                    spurdyn_diagnostic *diag);

/* Current value of a key as text (the form a dump writes); NULL if unknown. */
const char *spurdyn_study_value_text(const spurdyn_study *s, const char *dotted, char *buf,
                                     size_t size);
/* Current value of a numeric key in its unit (NAN if not numeric / unknown). */
double spurdyn_study_value(const spurdyn_study *s, const char *dotted);
/* Fills diag printf-style for a key of the study, with the line it was set
 * on (s may be NULL), and returns st. */
spurdyn_status spurdyn_study_error(const spurdyn_study *s, spurdyn_diagnostic *diag,
                                   spurdyn_status st, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
/* Line the key was last set on (0: default or --set). */
int spurdyn_study_key_line(const spurdyn_study *s, const char *dotted);
/* A path key's file or folder (errors.measured_file, mesh.fe_cache):
 * relative to folder, the study file's, when the study text set the key
 * (not a default or an override) and it is relative; else as written.
 * mesh.fe_cache = user is the user's cache folder: $XDG_CACHE_HOME/spurdyn/fe,
 * else $HOME/.cache/spurdyn/fe. SPURDYN_ERR_RANGE (key, why) when neither
 * is set or the path does not fit in size. */
spurdyn_status spurdyn_study_path(const spurdyn_study *s, const char *dotted, const char *folder,
                                  char *out, size_t size, spurdyn_diagnostic *diag);
/* Rewrites diag's key (one name or a comma-separated list) from parameter
 * names to study keys, and locates a single key at its line in s (s may
 * be NULL; a diag already located keeps its line). */
void spurdyn_study_name_keys(const spurdyn_study *s, spurdyn_diagnostic *diag);

/* The whole study as INI text with every key, units and ranges in comments.
 * Parsing it into a fresh study and dumping again gives the same text.
 * Returns a malloc'd string (caller frees) or NULL on allocation failure. */
char *spurdyn_study_dump(const spurdyn_study *s);

/* A value in a key's unit in SI (rpm, mm, um, GPa, deg; other units are
 * SI already): the conversion every key's value takes when resolved. */
double spurdyn_study_to_si(const spurdyn_key_info *k, double value);
/* An SI value in the key's unit (the reports' design values). */
double spurdyn_study_from_si(const spurdyn_key_info *k, double si);

/* What [study] kind asks `spurdyn run` for (the order of its words). */
typedef enum spurdyn_study_kind {
    SPURDYN_KIND_SIMULATE,
    SPURDYN_KIND_SWEEP,
    SPURDYN_KIND_OPTIMISE,
    SPURDYN_KIND_TOLERANCE,
    SPURDYN_KIND_TABLE,
    SPURDYN_KIND_BIFURCATION,
} spurdyn_study_kind;

#define SPURDYN_TOLERANCE_MAX_LEVELS 64

/* [tolerance]: a Monte Carlo over per-tooth errors at each level. */
typedef struct spurdyn_tolerance_config {
    double levels[SPURDYN_TOLERANCE_MAX_LEVELS];    /* tolerances e [m], ascending */
    double levels_um[SPURDYN_TOLERANCE_MAX_LEVELS]; /* the same as given [um] */
    int nlevels;
    int draws;
    double quantile;
    double target_rms; /* ceiling of the quantile of the RMS [m/s^2]; NAN: none */
    bool pitted;       /* also with the study's defect */
    int threads;       /* 0: OpenMP's default */
} spurdyn_tolerance_config;

/* [bifurcation]: a continuation sweep of one parameter. */
typedef struct spurdyn_bifurcation_config {
    spurdyn_sweep_param param;
    const spurdyn_key_info *key; /* its study key (unit, range) */
    double from, to;             /* in the key's unit; NAN: not given */
    int steps, transient_periods, points;
    bool up, down; /* the directions swept */
} spurdyn_bifurcation_config;

/* [sweep]'s settings but its axes (spurdyn_plan_create reads those). */
typedef struct spurdyn_sweep_config {
    char plot_metrics[SPURDYN_LIST_MAX + 1]; /* metric names, or "none" */
    bool spectra, traces;
    int threads;     /* 0: OpenMP's default */
    bool warm_start; /* design tables: cells warm-started along axis 1 (spurdyn_table_run) */
} spurdyn_sweep_config;

/* Everything a study asks for, resolved: the case (physics, solver,
 * operating point) and each section's settings, in SI units. */
typedef struct spurdyn_study_config {
    spurdyn_study_kind kind;    /* [study] kind */
    spurdyn_case base;          /* the case every run starts from */
    spurdyn_optim_params optim; /* [optimise] */
    int ste_points;             /* mesh.ste_points_per_mesh: points per mesh cycle in STE outputs */
    int iso1328_class;          /* relief.iso1328_class: the K-chart's tolerance band */
    int signal_revolutions, signal_segment, signal_sidebands; /* [signal] */
    bool signal_segment_auto; /* signal.segment = auto (signal_segment then 2048) */
    spurdyn_tolerance_config tolerance;
    spurdyn_bifurcation_config bifurcation;
    spurdyn_sweep_config sweep;
} spurdyn_study_config;

/* Converts and validates every module's parameters; a failure names the
 * study key in diag->key (and diag->line when the key came from a line). */
spurdyn_status spurdyn_study_resolve(const spurdyn_study *s, spurdyn_study_config *out,
                                     spurdyn_diagnostic *diag);

#ifdef __cplusplus
}
#endif
#endif
