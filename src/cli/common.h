/* Shared CLI plumbing: options every sub-command takes, study loading and
 * error reporting. Only the CLI prints. */
#ifndef SPURDYN_CLI_COMMON_H
#define SPURDYN_CLI_COMMON_H

#include <stdbool.h>
#include <stdio.h>

#include "spurdyn/status.h"
#include "spurdyn/study.h"

/* Exit codes. */
/* 3: an optimisation found no feasible design (the outcome is still reported) */
enum {
    EXIT_OK = 0,
    EXIT_RUNTIME = 1,
    EXIT_INPUT = 2,
    EXIT_NO_FEASIBLE = 3,
    EXIT_INTERRUPTED = 130
};

/* SIGINT / SIGTERM: long runs poll this flag, stop, save what has finished
 * and exit with EXIT_INTERRUPTED. */
#include <signal.h>
extern volatile sig_atomic_t cli_interrupted;
void cli_install_signals(void);
const char *cli_signal_name(void);

#define CLI_MAX_SETS 256

typedef struct cli_options {
    const char *command;
    const char *study_path; /* NULL: built-in case A */
    int nsets;
    const char *sets[CLI_MAX_SETS];
    bool json;
    bool dump_study;
    bool quiet;
    const char *out_dir;
    char command_line[2048]; /* for the manifest */
} cli_options;

/* One extra option of a sub-command, for parsing and --help. */
typedef struct cli_extra_option {
    const char *name;   /* "--harris-points" */
    const char *arg;    /* "N", or NULL for a flag */
    const char *help;   /* with its unit */
    const char **value; /* receives the argument (or "1" for a flag) */
} cli_extra_option;

typedef struct cli_command {
    const char *name;
    const char *summary;
    const char *description;
    const cli_extra_option *extra; /* NULL-terminated by name, or NULL */
    int (*run)(const cli_options *opt, spurdyn_study *study);
} cli_command;

/* Parses argv (after the sub-command name). Returns -1 to continue, or an
 * exit code (help printed: 0; bad option: 2). */
int cli_parse(const cli_command *cmd, int argc, char **argv, cli_options *opt);

/* Loads the study file (or case A) and applies --set overrides. Returns
 * EXIT_OK or reports the error and returns EXIT_INPUT. */
int cli_load_study(const cli_options *opt, spurdyn_study **out);

/* A path key's file or folder, as spurdyn_study_path gives it for the
 * study file's folder; reports a failure (EXIT_INPUT). */
int cli_study_path(const cli_options *opt, const spurdyn_study *s, const char *key, char *out,
                   size_t size);

/* A whole regular file's text (NUL-terminated), or NULL with errno set, or
 * *why when it is not a regular file. */
char *cli_read_file(const char *path, size_t *len, const char **why);

/* mesh.model = fe: reads the geometry's stiffness table from mesh.fe_cache,
 * or computes and stores it there first, and gives it to the study
 * (fe_stiffness.c). EXIT_OK when the study does not ask for it. */
int cli_load_fe(const cli_options *opt, spurdyn_study *s);
/* The table's text and its file name, for --out folders; NULL without. */
const char *cli_fe_table(const char **name);

/* Prints "spurdyn: error: <origin>: <key>: <message>" where the origin is
 * the study file and line, or the --set override, that set diag->key. */
void cli_report(const cli_options *opt, const spurdyn_study *study, spurdyn_status st,
                const spurdyn_diagnostic *diag);

/* Resolves the study into SI parameters, reporting errors (EXIT_INPUT). */
int cli_resolve(const cli_options *opt, const spurdyn_study *study, spurdyn_study_config *cfg);

void cli_print_help(const cli_command *cmd, FILE *f);

/* The study resolved and its base case built (geometry checked, stiffness
 * table, contact, model). */
typedef struct cli_design {
    spurdyn_study_config cfg;
    spurdyn_case_model m;
} cli_design;

/* Resolves the study and builds the design; reports errors (file, line,
 * key) and returns the exit code. The geometry's design warnings and the
 * plausibility advisories go to stderr unless --quiet. */
int cli_design_build(const cli_options *opt, const spurdyn_study *study, cli_design *d);
void cli_design_free(cli_design *d);

/* Reports a library failure and maps it to an exit code: bad input 2,
 * numerical or memory failure 1. */
/* A single run stopped by SIGINT or SIGTERM: says so (nothing was written)
 * and returns EXIT_INTERRUPTED. */
int cli_stopped(const cli_options *opt);
int cli_fail(const cli_options *opt, const spurdyn_study *study, spurdyn_status st,
             const spurdyn_diagnostic *diag);

/* Progress of a long run on stderr: on a terminal one line redrawn in
 * place at most twice a second; otherwise (a log file, a batch job) a new
 * line at most every 10 s, so that logs stay readable. */
typedef struct cli_progress {
    bool quiet, tty, open; /* open: a redrawn line is on the terminal */
    double t0, last;       /* start and last line [s] */
} cli_progress;

void cli_progress_start(cli_progress *p, bool quiet);
/* Seconds since the start. */
double cli_progress_elapsed(const cli_progress *p);
/* The line (printf format, no newline) if it is due or final; done of
 * total (total 0: not known) adds the time left. */
void cli_progress_line(cli_progress *p, bool final, long done, long total, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
/* Ends a redrawn line before other output. */
void cli_progress_end(cli_progress *p);

/* Prints a report's text on stdout and frees it; EXIT_RUNTIME for none
 * (NULL: out of memory). */
int cli_print_text(char *text);

/* Prints a JSON object on stdout (and frees it); EXIT_RUNTIME if it cannot. */
struct json_t;
int cli_print_json(struct json_t *j);

/* Parses a number option (a --from value and the like); reports errors. */
int cli_number(const char *option, const char *text, double lo, double hi, double *out);

/* A command-line option that stands for a study key (--draws for
 * tolerance.draws): value NULL when the option was not given. */
typedef struct cli_flag_key {
    const char *flag, *value, *key;
} cli_flag_key;

/* Sets each given option's key in the study (after the study file and
 * --set; a bad value is reported with the option's name, EXIT_INPUT),
 * then builds the design as cli_design_build (d is freed on failure). */
int cli_design_with_flags(const cli_options *opt, spurdyn_study *study, const cli_flag_key *map,
                          cli_design *d);

/* Writes a command's outputs into --out, all or nothing: stage(out, ctx)
 * stages its files (returning non-zero when one failed), then study.ini and
 * manifest.json (command, study, version, and every file staged, in the
 * order written); the folder gets them all, or keeps what it had, with a
 * message. Returns the command's exit status. */
struct spurdyn_output;
typedef int (*cli_stage_fn)(struct spurdyn_output *out, const void *ctx);
int cli_write_outputs(const cli_options *opt, const spurdyn_study *study, cli_stage_fn stage,
                      const void *ctx);

#endif
