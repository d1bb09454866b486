/* The points' runner: points in parallel, or in groups for the lanes. */
#include "spurdyn/sweep.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>

spurdyn_status spurdyn_points_run(long npoints, const unsigned char *skip, size_t record_len,
                                  spurdyn_point_eval eval, spurdyn_point_done done, void *ctx,
                                  int threads, const volatile sig_atomic_t *stop)
{
    if (npoints < 0 || record_len == 0 || !eval || !done)
        return SPURDYN_ERR_INVALID_ARG;
    int nomem = 0;
#pragma omp parallel num_threads(threads > 0 ? threads : omp_get_max_threads())
    {
        double *rec = malloc(sizeof(double) * record_len);
        if (!rec) {
#pragma omp atomic write
            nomem = 1;
        }
#pragma omp for schedule(dynamic, 1)
        for (long i = 0; i < npoints; i++) {
            if ((skip && skip[i]) || !rec || (stop && *stop))
                continue;
            for (size_t k = 0; k < record_len; k++)
                rec[k] = NAN;
            spurdyn_status st = eval(ctx, i, rec);
            if (stop && *stop)
                continue; /* possibly cut short: not a result */
#pragma omp critical(spurdyn_points_done)
            done(ctx, i, rec, st);
        }
        free(rec);
    }
    return nomem ? SPURDYN_ERR_NOMEM : SPURDYN_OK;
}

spurdyn_status spurdyn_points_run_grouped(long npoints, const unsigned char *skip,
                                          size_t record_len, int group,
                                          spurdyn_points_eval_group eval, spurdyn_point_done done,
                                          void *ctx, int threads, const volatile sig_atomic_t *stop)
{
    if (npoints < 0 || record_len == 0 || group < 1 || !eval || !done)
        return SPURDYN_ERR_INVALID_ARG;
    long *todo = malloc(sizeof *todo * (size_t)(npoints > 0 ? npoints : 1));
    if (!todo)
        return SPURDYN_ERR_NOMEM;
    long ntodo = 0;
    for (long i = 0; i < npoints; i++)
        if (!skip || !skip[i])
            todo[ntodo++] = i;
    /* at least two groups per thread, so that the threads share the work */
    const int nthreads = threads > 0 ? threads : omp_get_max_threads();
    if (group > ntodo / (2 * nthreads))
        group = ntodo / (2 * nthreads) > 1 ? (int)(ntodo / (2 * nthreads)) : 1;
    const long ngroups = (ntodo + group - 1) / group;
    int nomem = 0;
#pragma omp parallel num_threads(nthreads)
    {
        double *buf = malloc(sizeof(double) * record_len * (size_t)group);
        double **recs = malloc(sizeof *recs * (size_t)group);
        spurdyn_status *st = malloc(sizeof *st * (size_t)group);
        if (!buf || !recs || !st) {
#pragma omp atomic write
            nomem = 1;
        }
#pragma omp for schedule(dynamic, 1)
        for (long gi = 0; gi < ngroups; gi++) {
            if (!buf || !recs || !st || (stop && *stop))
                continue;
            const long *pts = todo + gi * group;
            const int n = (int)(gi + 1 < ngroups ? group : ntodo - gi * group);
            for (int k = 0; k < n; k++) {
                recs[k] = buf + (size_t)k * record_len;
                for (size_t q = 0; q < record_len; q++)
                    recs[k][q] = NAN;
            }
            eval(ctx, pts, n, recs, st);
            if (stop && *stop)
                continue; /* possibly cut short: not results */
#pragma omp critical(spurdyn_points_done)
            for (int k = 0; k < n; k++)
                done(ctx, pts[k], recs[k], st[k]);
        }
        free(buf);
        free(recs);
        free(st);
    }
    free(todo);
    return nomem ? SPURDYN_ERR_NOMEM : SPURDYN_OK;
}

long spurdyn_points_failed(const int *status, long npoints)
{
    long failed = 0;
    for (long i = 0; status && i < npoints; i++)
        failed += status[i] != SPURDYN_OK && status[i] != SPURDYN_POINT_NOT_RUN;
    return failed;
}

const char *spurdyn_point_status_word(int status)
{
    switch (status) {
    case SPURDYN_OK:
        return "ok";
    case SPURDYN_ERR_GEOMETRY:
        return "infeasible_geometry";
    case SPURDYN_ERR_NUMERIC:
        return "numerical_failure";
    case SPURDYN_ERR_RANGE:
        return "out_of_range";
    case SPURDYN_ERR_UNSUPPORTED:
        return "unsupported";
    case SPURDYN_POINT_NOT_RUN:
        return "not_run";
    default:
        return "failed";
    }
}
