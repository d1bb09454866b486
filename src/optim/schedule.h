/* The order in which the optimiser's runs may start (internal to
 * src/optim; tests/test_optim.c checks the rules).
 *
 * A search (one condition, one relief type and shape) is a global run and
 * up to four local polishes: from the global best, from the classic rule,
 * and from the optima of the other two conditions (warm starts, by
 * condition). Each run depends only on its start, so the runs of all the
 * searches of a call are jobs for the threads: the polish from the global
 * best waits for its global run, a warm start for the searches of its
 * condition to end when the call searches that condition first, and the
 * worse of both's runs for the same runs of the searches before it (they
 * retrace them: see optim_jobs_ready). The rest start at once. */
#ifndef SPURDYN_OPTIM_SCHEDULE_H
#define SPURDYN_OPTIM_SCHEDULE_H

#include <stdbool.h>

enum { RUN_GLOBAL, RUN_FROM_GLOBAL, RUN_CLASSIC, RUN_WARM, NRUNS = RUN_WARM + 2 };
enum { MAX_SEARCHES = 3 * 3 * 2 }; /* conditions x relief types x shapes */

typedef struct optim_jobs {
    int nconds;
    int cond[3];  /* the conditions (0 healthy, 1 pitted, 2 worse of both) in the call's order */
    int ns;       /* searches */
    int first[4]; /* the searches of call position i: first[i] .. first[i + 1] - 1 */
    int cond_of[MAX_SEARCHES], kind_of[MAX_SEARCHES]; /* each search's condition, relief kind */
    bool started[MAX_SEARCHES][NRUNS], done[MAX_SEARCHES][NRUNS];
    bool cond_done[3]; /* (by call position) */
    int jobs_left[3];
} optim_jobs;

/* No searches yet for the nconds conditions cond[] (call order). */
void optim_jobs_init(optim_jobs *j, int nconds, const int *cond);

/* Adds a search of call position i (positions in order) for relief kind
 * (type and shape as one number): it is search j->ns - 1. */
void optim_jobs_add(optim_jobs *j, int i, int kind);

/* Condition w's position in the call if the call searches it before
 * condition c, else -1. */
int optim_jobs_searched_before(const optim_jobs *j, int w, int c);

/* The condition whose optimum warm-start run k of a search of condition
 * cond starts from (the other two, in order), and the inverse. */
int optim_jobs_warm_source(int cond, int k);
int optim_jobs_warm_run(int cond, int w);

/* Whether run k of search q may start. */
bool optim_jobs_ready(const optim_jobs *j, int q, int k);

/* Takes the first run that may start (global runs first, then each
 * search's polishes in order) into *q, *k: 1, or 0 if none is ready, -1 if
 * none is left. *first: the search's first run. */
int optim_jobs_take(optim_jobs *j, int *q, int *k, bool *first);

/* Run k of search q has ended: the call position whose searches have all
 * ended with it, or -1. */
int optim_jobs_finish(optim_jobs *j, int q, int k);

#endif
