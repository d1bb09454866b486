/* Running the points of a sweep, table or Monte Carlo: in parallel, with a
 * journal of finished points beside the output so that a killed run
 * resumes without recomputing them, and (built with MPI) across ranks. */
#ifndef SPURDYN_CLI_JOURNAL_H
#define SPURDYN_CLI_JOURNAL_H

#include <stdbool.h>
#include <stddef.h>

#include "common.h"
#include "spurdyn/sweep.h"

typedef struct cli_points {
    const char *what;        /* "sweep", "table", "tolerance": progress and journal header */
    long npoints;            /* points of the run */
    size_t record_len;       /* values per point */
    spurdyn_point_eval eval; /* thread-safe; unused when eval_group is set */
    /* or groups of up to `group` points at once (lane-batched evaluation) */
    spurdyn_points_eval_group eval_group;
    int group;
    void *ctx;
    int threads; /* 0: OpenMP default */
    /* or a design table's cells in chains (ctx: its spurdyn_plan_eval) */
    const spurdyn_study_config *table;
    /* results, filled by cli_points_run: npoints x record_len, a status per point */
    double *records;
    int *status;
    long resumed, computed; /* points read from the journal / computed by this run */
} cli_points;

/* Evaluates every point not already in the journal `<out_dir>/run.journal`
 * (none when out_dir is NULL), appending each finished point to it, and
 * prints progress on stderr unless quiet. The journal belongs to one study:
 * its first line holds a hash of the study's dump (thread counts left out);
 * a journal of another study is an input error. Returns EXIT_OK when every
 * point is done, EXIT_INTERRUPTED after SIGINT/SIGTERM (finished points are
 * in the journal), or an error exit code with a message. With MPI, ranks
 * share the points, and only rank 0 returns EXIT_OK with every record (the
 * others return EXIT_OK with *is_root false and should stop quietly). */
int cli_points_run(const cli_options *opt, const spurdyn_study *study, const char *out_dir,
                   cli_points *p, bool *is_root);

/* Removes the journal after the outputs are committed. */
void cli_points_finish(const char *out_dir);

/* The journal's path for an output folder. */
void cli_journal_path(const char *out_dir, char *buf, size_t size);

/* MPI: rank and size (0 and 1 without MPI); init/finalise wrap MPI's. */
int cli_mpi_init(int *argc, char ***argv);
void cli_mpi_finalize(void);
int cli_mpi_rank(void);
int cli_mpi_size(void);

#endif
