/* The order in which the optimiser's runs may start (schedule.h). */
#include "schedule.h"

#include <string.h>

void optim_jobs_init(optim_jobs *j, int nconds, const int *cond)
{
    memset(j, 0, sizeof *j);
    j->nconds = nconds;
    for (int i = 0; i < nconds; i++)
        j->cond[i] = cond[i];
}

void optim_jobs_add(optim_jobs *j, int i, int kind)
{
    const int q = j->ns++;
    j->cond_of[q] = j->cond[i];
    j->kind_of[q] = kind;
    for (int p = i + 1; p <= j->nconds; p++)
        j->first[p] = j->ns;
    j->jobs_left[i] += NRUNS;
}

int optim_jobs_searched_before(const optim_jobs *j, int w, int c)
{
    for (int i = 0; i < j->nconds && j->cond[i] != c; i++)
        if (j->cond[i] == w)
            return i;
    return -1;
}

int optim_jobs_warm_source(int cond, int k)
{
    return k - RUN_WARM + (k - RUN_WARM >= cond);
}

int optim_jobs_warm_run(int cond, int w)
{
    return RUN_WARM + w - (w > cond);
}

bool optim_jobs_ready(const optim_jobs *j, int q, int k)
{
    const int cond = j->cond_of[q];
    if (k == RUN_FROM_GLOBAL && !j->done[q][RUN_GLOBAL])
        return false;
    if (k >= RUN_WARM) {
        const int i = optim_jobs_searched_before(j, optim_jobs_warm_source(cond, k), cond);
        if (i >= 0 && !j->cond_done[i])
            return false;
    }
    /* The worse of both takes, design by design, the healthy or the pitted
     * value, so its runs tend to retrace those of the other two searches
     * from the same start; run after them, it reads their simulations from
     * the cache instead of repeating them on the other thread at the same
     * time. (A matter of speed only: every run gives the same either way.)
     * Only searches before it in the call: they never wait for it. */
    if (cond == 2)
        for (int r = 0; r < q; r++) {
            if (j->cond_of[r] == 2 || j->kind_of[r] != j->kind_of[q])
                continue;
            int kr = k;
            if (k >= RUN_WARM) {
                const int w = optim_jobs_warm_source(cond, k);
                if (w == j->cond_of[r])
                    continue; /* the other search has no run from its own optimum */
                kr = optim_jobs_warm_run(j->cond_of[r], w);
            }
            if (!j->done[r][kr])
                return false;
        }
    return true;
}

int optim_jobs_take(optim_jobs *j, int *q_out, int *k_out, bool *first)
{
    bool left = false;
    for (int pass = 0; pass < 2; pass++)
        for (int q = 0; q < j->ns; q++)
            for (int k = pass ? RUN_FROM_GLOBAL : RUN_GLOBAL; k < (pass ? NRUNS : 1); k++) {
                if (j->started[q][k])
                    continue;
                left = true;
                if (!optim_jobs_ready(j, q, k))
                    continue;
                *first = true;
                for (int r = 0; r < NRUNS; r++)
                    *first = *first && !j->started[q][r];
                j->started[q][k] = true;
                *q_out = q;
                *k_out = k;
                return 1;
            }
    return left ? 0 : -1;
}

int optim_jobs_finish(optim_jobs *j, int q, int k)
{
    j->done[q][k] = true;
    int i = 0;
    while (q >= j->first[i + 1])
        i++;
    if (--j->jobs_left[i] > 0)
        return -1;
    j->cond_done[i] = true;
    return i;
}
