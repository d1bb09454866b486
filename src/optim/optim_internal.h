/* Internal to src/optim: the optimiser's state, the search runs and the
 * functions the files of the module share. */
#ifndef SPURDYN_OPTIM_INTERNAL_H
#define SPURDYN_OPTIM_INTERNAL_H

#include <nlopt.h>
#include <stdbool.h>
#include <stddef.h>

#include "schedule.h"
#include "spurdyn/optim.h"

#define CACHE_SIZE 8192
#define PENALTY    1e12 /* the value of an infeasible design to the searches */

typedef struct cache_entry {
    bool used;
    double key[SPURDYN_NVARS + 3];
    spurdyn_eval value;
} cache_entry;

struct spurdyn_optimizer {
    spurdyn_case base;
    spurdyn_optim_params p;
    spurdyn_design base_design;
    spurdyn_design classic;  /* long linear tip relief = single-pair deflection at design load */
    spurdyn_design found[3]; /* the best design of each condition searched so far */
    bool have_found[3];
    double x_sum;
    cache_entry *cache;
    long evaluations; /* distinct evaluations (cache misses) */
    long hist_n, hist_cap;
    double *hist_obj, *hist_best;
    spurdyn_design *hist_design; /* each evaluation's design */
    int *hist_cond;              /* and its search's condition */
    long progress_n;             /* evaluations reported so far */
    double cond_best[3]; /* the best feasible objective of each condition's current search */
    bool twins;          /* the searches under way include the worse of both */
    spurdyn_progress_fn progress;
    void *progress_ctx;
    double t_start;
    volatile int stop;       /* set by spurdyn_optimizer_request_stop */
    spurdyn_case_pool *pool; /* where the simulations run, or NULL: on the threads */
};

/* Monotonic wall time [s]. */
double optim_now(void);

/* ---- evaluation (evaluate.c) ---------------------------------------------- */

/* An evaluation that could not be made. */
spurdyn_eval optim_out_of_memory(void);
/* spurdyn_optimizer_evaluate_many with design e healthy or pitted as
 * pitted[e] says. */
void optim_evaluate_mixed(spurdyn_optimizer *o, const spurdyn_design *d, const bool *pitted, int m,
                          spurdyn_eval *out);

/* ---- searches (search.c) -------------------------------------------------- */

enum { MIRRORS = 3 }; /* DIRECT pairs' second points evaluated ahead, at most */

/* Why evaluations were infeasible or failed: reasons told apart by their
 * words (numbers dropped), the first of each kept as the example. */
enum { TALLY_KINDS = 4 };
typedef struct reason_tally {
    int n;
    long count[TALLY_KINDS];
    char key[TALLY_KINDS][64], example[TALLY_KINDS][SPURDYN_MESSAGE_MAX];
} reason_tally;

void optim_tally_add(reason_tally *t, const char *reason, long count);
/* The tally in words, most frequent first. */
void optim_tally_text(const reason_tally *t, long failed, long evals, char *out, size_t size);

/* One NLopt run of a search (its global stage, or one local polish from
 * one start), or the Ipopt run of form (b): what its evaluations found.
 * The runs of the searches may run at once on the threads; their
 * objectives are merged into the history in the sequential order after. */
typedef struct search_run {
    struct search_ctx *s;
    nlopt_opt running;
    double *obj;         /* objectives in evaluation order, NaN where infeasible */
    spurdyn_design *des; /* the designs evaluated, in the same order */
    long n, cap;
    spurdyn_design best;
    spurdyn_eval best_eval;
    bool have_best, ran;
    long evals, unconverged, failed;
    reason_tally why; /* of the failed evaluations */
    char status[96];
    bool speculate; /* a DIRECT run: its pairs' second points evaluated with the first */
    double *pts;    /* the points it asked for (unit coordinates), pcap at most */
    long npts, pcap;
    double mirror[MIRRORS * SPURDYN_NVARS]; /* the second points last evaluated ahead */
    int nmirrors;
} search_run;

/* The runs of one search are in their sequential order (schedule.h): the
 * global stage, the polish from its best, from the classic rule, and from
 * the optima of the other two conditions. */
typedef struct search_ctx {
    spurdyn_optimizer *o;
    spurdyn_design d; /* the design being varied (type, shape, fixed values) */
    int cond;         /* 0 healthy, 1 pitted, 2 worse of both */
    int n, idx[SPURDYN_NVARS];
    double deadline;
    search_run run[NRUNS];
} search_ctx;

/* The design at unit coordinates u of the search's variables. */
void optim_to_design(const search_ctx *s, const double *u, spurdyn_design *d);
/* Appends the runs' logs to the history in order. */
void optim_merge_history(spurdyn_optimizer *o, const search_ctx *searches, int ns);
/* Whether (v, x) comes before the run's best (ties to the smaller design). */
bool optim_better(double v, const spurdyn_design *x, bool have, const spurdyn_eval *best_eval,
                  const spurdyn_design *best);
/* The condition's evaluations of designs d[0 .. m-1], evaluated together. */
void optim_condition_evals(const search_ctx *s, const spurdyn_design *d, int m, spurdyn_eval *ev);
/* The same, counted in the run, with the searches' values (a penalty where
 * infeasible). */
void optim_condition_values(search_run *r, const spurdyn_design *d, int m, spurdyn_eval *ev,
                            double *value);
double optim_condition_value(search_run *r, const spurdyn_design *d, spurdyn_eval *ev);

/* ---- backends --------------------------------------------------------------- */

/* NLopt (nlopt.c): the global stage, or a local polish from start (unit
 * coordinates) with the initial step. */
void optim_run_global(search_run *r, spurdyn_global_alg alg, int maxeval);
void optim_run_local(search_run *r, spurdyn_local_alg alg, int maxeval, const double *start,
                     double step);
/* Ipopt on form (b) (form_b.c). */
void optim_run_form_b(search_run *r);

#endif
