/* Design tables in chains: each cell warm-started from the cell before it
 * along axis 1, the chains at once with their simulations pooled in the
 * vector lanes. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "spurdyn/simulate.h"
#include "spurdyn/sweep.h"

long spurdyn_table_chain_stride(const spurdyn_study_config *c, const spurdyn_plan *plan)
{
    const long n = spurdyn_plan_points(plan);
    if (!c->sweep.warm_start || !spurdyn_plan_is_factorial(plan))
        return n;
    long stride = 1;
    for (int a = 1; a < spurdyn_plan_axes(plan); a++)
        stride *= spurdyn_plan_axis_length(plan, a);
    return stride;
}

typedef struct chain_run {
    const spurdyn_plan_eval *ev;
    const unsigned char *skip;
    const double *known;
    spurdyn_point_done done;
    void *ctx;
    const volatile sig_atomic_t *stop;
    spurdyn_case_pool *pool;
    long npoints, stride;
} chain_run;

/* One cell from the record of the one before it (NULL: on its own). */
static spurdyn_status cell(const chain_run *r, long point, const double *previous, double *rec)
{
    spurdyn_study *s;
    spurdyn_status st = spurdyn_study_copy(r->ev->study, &s);
    if (st)
        return st;
    spurdyn_study_config cs;
    if (!(st = spurdyn_plan_apply(r->ev->plan, point, s, NULL)) &&
        !(st = spurdyn_study_resolve(s, &cs, NULL))) {
        cs.base.sim.stop = r->stop;
        st = spurdyn_point_optimise_from(&cs, previous, r->pool, rec, r->stop, NULL);
    }
    spurdyn_study_destroy(s);
    return st;
}

/* The cells of chain k in order; false when out of memory. */
static bool run_chain(const chain_run *r, long k)
{
    double *rec = malloc(sizeof(double) * 2 * SPURDYN_TABLE_RECORD);
    if (!rec)
        return false;
    double *prev = rec + SPURDYN_TABLE_RECORD;
    bool have_prev = false;
    for (long i = k; i < r->npoints; i += r->stride) {
        if (r->skip && r->skip[i]) { /* finished before: its record is the next one's start */
            have_prev = r->known != NULL;
            if (have_prev)
                memcpy(prev, r->known + (size_t)i * SPURDYN_TABLE_RECORD,
                       sizeof(double) * SPURDYN_TABLE_RECORD);
            continue;
        }
        if (r->stop && *r->stop)
            break;
        for (size_t q = 0; q < SPURDYN_TABLE_RECORD; q++)
            rec[q] = NAN;
        const spurdyn_status st = cell(r, i, have_prev ? prev : NULL, rec);
        if (r->stop && *r->stop)
            break; /* possibly cut short: not a result */
#pragma omp critical(spurdyn_points_done)
        r->done(r->ctx, i, rec, st);
        memcpy(prev, rec, sizeof(double) * SPURDYN_TABLE_RECORD);
        have_prev = st == SPURDYN_OK;
    }
    free(rec);
    return true;
}

/* Independent cells, as any plan's points: the evaluation's and the
 * caller's contexts apart. */
typedef struct cells_ctx {
    const spurdyn_plan_eval *ev;
    spurdyn_point_done done;
    void *ctx;
} cells_ctx;

static spurdyn_status cells_eval(void *ctx, long point, double *rec)
{
    return spurdyn_plan_eval_point((void *)((const cells_ctx *)ctx)->ev, point, rec);
}

static void cells_done(void *ctx, long point, const double *rec, spurdyn_status st)
{
    const cells_ctx *c = ctx;
    c->done(c->ctx, point, rec, st);
}

spurdyn_status spurdyn_table_run(const spurdyn_plan_eval *ev, const spurdyn_study_config *c,
                                 const unsigned char *skip, const double *known,
                                 spurdyn_point_done done, void *ctx, int threads,
                                 const volatile sig_atomic_t *stop)
{
    if (!ev || !c || !done || !ev->table)
        return SPURDYN_ERR_INVALID_ARG;
    const long npoints = spurdyn_plan_points(ev->plan);
    const long stride = spurdyn_table_chain_stride(c, ev->plan);
    if (stride >= npoints) { /* independent cells */
        cells_ctx cc = {.ev = ev, .done = done, .ctx = ctx};
        return spurdyn_points_run(npoints, skip, SPURDYN_TABLE_RECORD, cells_eval, cells_done, &cc,
                                  threads, stop);
    }
    const int workers = threads > 0 ? threads : omp_get_max_threads();
    const int lanes = c->base.lanes == 1  ? 1
                      : c->base.lanes > 1 ? c->base.lanes
                                          : spurdyn_batch_auto_lanes(64);
    chain_run r = {.ev = ev,
                   .skip = skip,
                   .known = known,
                   .done = done,
                   .ctx = ctx,
                   .stop = stop,
                   .npoints = npoints,
                   .stride = stride};
    spurdyn_status st = spurdyn_case_pool_create(lanes, workers, &r.pool);
    if (st)
        return st;
    /* enough searches at once to fill every batch the workers run */
    const long want = (long)lanes * workers;
    const int nthreads = (int)(stride < want ? stride : want);
    int nomem = 0;
#pragma omp parallel num_threads(nthreads)
    {
        spurdyn_case_pool_join(r.pool);
        /* nowait: a thread out of chains leaves the pool at once (the pool
         * waits for every caller that joined) */
#pragma omp for schedule(dynamic, 1) nowait
        for (long k = 0; k < stride; k++)
            if (!run_chain(&r, k)) {
#pragma omp atomic write
                nomem = 1;
            }
        spurdyn_case_pool_leave(r.pool);
    }
    spurdyn_case_pool_destroy(r.pool);
    return nomem ? SPURDYN_ERR_NOMEM : SPURDYN_OK;
}
