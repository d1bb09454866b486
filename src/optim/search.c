/* The searches' bookkeeping: reasons tallied, a run's evaluations of its
 * condition, its best, the merged history, DIRECT's pairs. */
#include "optim_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void optim_tally_add(reason_tally *t, const char *reason, long count)
{
    char key[64];
    size_t k = 0;
    for (const char *c = reason; *c && k + 1 < sizeof key; c++)
        if (!strchr("0123456789.+-", *c))
            key[k++] = *c;
    key[k] = '\0';
    for (int i = 0; i < t->n; i++)
        if (!strcmp(t->key[i], key)) {
            t->count[i] += count;
            return;
        }
    if (t->n == TALLY_KINDS)
        return;
    snprintf(t->key[t->n], sizeof t->key[0], "%s", key);
    snprintf(t->example[t->n], sizeof t->example[0], "%s", reason[0] ? reason : "no reason given");
    t->count[t->n++] = count;
}

void optim_tally_text(const reason_tally *t, long failed, long evals, char *out, size_t size)
{
    size_t u =
        (size_t)snprintf(out, size, "%ld of %ld evaluations infeasible or failed", failed, evals);
    bool used[TALLY_KINDS] = {false};
    for (int q = 0; q < t->n && u < size; q++) {
        int best = -1;
        for (int i = 0; i < t->n; i++)
            if (!used[i] && (best < 0 || t->count[i] > t->count[best]))
                best = i;
        used[best] = true;
        u += (size_t)snprintf(out + u, size - u, "%s %s (%ld)", q ? ";" : ":", t->example[best],
                              t->count[best]);
    }
}

void optim_to_design(const search_ctx *s, const double *u, spurdyn_design *d)
{
    *d = s->d;
    const spurdyn_optim_params *p = &s->o->p;
    for (int i = 0; i < s->n; i++) {
        int v = s->idx[i];
        double t = fmin(fmax(u[i], 0.0), 1.0);
        d->x[v] = p->lower[v] + t * (p->upper[v] - p->lower[v]);
    }
    /* the design is always the gear itself: x2 follows x1 when the centre
     * distance is held */
    if (p->hold_centre_distance)
        d->x[SPURDYN_VAR_X2] = s->o->x_sum - d->x[SPURDYN_VAR_X1];
}

/* Appends an evaluation to the run's log and reports progress. */
static void record(search_run *r, const spurdyn_design *d, double value, bool feasible)
{
    spurdyn_optimizer *o = r->s->o;
    const int c = r->s->cond;
#pragma omp critical(spurdyn_history)
    {
        if (r->n == r->cap) {
            long cap = r->cap ? 2 * r->cap : 256;
            double *a = realloc(r->obj, sizeof(double) * (size_t)cap);
            if (a)
                r->obj = a;
            spurdyn_design *b = realloc(r->des, sizeof *b * (size_t)cap);
            if (b)
                r->des = b;
            if (a && b)
                r->cap = cap;
        }
        if (r->n < r->cap) {
            r->des[r->n] = *d;
            r->obj[r->n++] = feasible ? value : (double)NAN;
        }
        if (feasible && value < o->cond_best[c])
            o->cond_best[c] = value;
        o->progress_n++;
        const spurdyn_progress pr = {.done = o->progress_n,
                                     .elapsed_s = optim_now() - o->t_start,
                                     .best = o->cond_best[c],
                                     .condition = c};
        if (o->progress && o->progress(o->progress_ctx, &pr))
            spurdyn_optimizer_request_stop(o);
    }
}

/* Appends the runs' logs to the history in order; the best so far starts
 * afresh with each condition, as each search's progress does. */
void optim_merge_history(spurdyn_optimizer *o, const search_ctx *searches, int ns)
{
    double best = INFINITY;
    for (int q = 0; q < ns; q++) {
        if (q > 0 && searches[q].cond != searches[q - 1].cond)
            best = INFINITY;
        for (int k = 0; k < NRUNS; k++) {
            const search_run *r = &searches[q].run[k];
            for (long i = 0; i < r->n; i++) {
                if (o->hist_n == o->hist_cap) {
                    long cap = 2 * o->hist_cap;
                    double *a = realloc(o->hist_obj, sizeof(double) * (size_t)cap);
                    if (a)
                        o->hist_obj = a;
                    double *b = realloc(o->hist_best, sizeof(double) * (size_t)cap);
                    if (b)
                        o->hist_best = b;
                    spurdyn_design *d = realloc(o->hist_design, sizeof *d * (size_t)cap);
                    if (d)
                        o->hist_design = d;
                    int *c = realloc(o->hist_cond, sizeof *c * (size_t)cap);
                    if (c)
                        o->hist_cond = c;
                    if (!a || !b || !d || !c)
                        return;
                    o->hist_cap = cap;
                }
                const double v = r->obj[i];
                if (!isnan(v) && v < best)
                    best = v;
                o->hist_design[o->hist_n] = r->des[i];
                o->hist_cond[o->hist_n] = searches[q].cond;
                o->hist_obj[o->hist_n] = v;
                o->hist_best[o->hist_n++] = best;
            }
        }
    }
}

/* Whether (v, x) comes before the run's best: the smaller objective, ties
 * to the smaller design vector, so that neither the order in which threads
 * finish nor the order of the runs can change the answer. */
bool optim_better(double v, const spurdyn_design *x, bool have, const spurdyn_eval *best_eval,
                  const spurdyn_design *best)
{
    return !have || v < best_eval->objective ||
           (v == best_eval->objective && memcmp(x->x, best->x, sizeof x->x) < 0);
}

/* The condition's objectives of designs d[0 .. m-1] (m <= 128), evaluated
 * together; infeasible designs get a penalty that grows with the distance
 * from the base design, so that the search still moves. */
void optim_condition_evals(const search_ctx *s, const spurdyn_design *d, int m, spurdyn_eval *ev)
{
    /* design e healthy (slot e) and pitted (slot m + e), simulated together
     * (in lanes) where both are wanted: the worse of both needs both, and
     * a pitted search's designs are, when the call also runs the worse of
     * both, mostly those that search evaluates later (its values are the
     * pitted ones wherever pitting is the worse); a twin no search asks
     * for costs a lane */
    const bool twins = s->cond == 2 || (s->cond == 1 && s->o->twins);
    const int nd = twins ? 2 * m : m;
    spurdyn_design *dd = malloc(sizeof *dd * (size_t)nd);
    bool *pitted = malloc(sizeof *pitted * (size_t)nd);
    spurdyn_eval *both = malloc(sizeof *both * (size_t)nd);
    if (!dd || !pitted || !both) {
        for (int e = 0; e < m; e++)
            ev[e] = optim_out_of_memory();
        goto out;
    }
    for (int e = 0; e < nd; e++) {
        dd[e] = d[e % m];
        pitted[e] = (e < m) == (s->cond == 1);
    }
    optim_evaluate_mixed(s->o, dd, pitted, nd, both);
    for (int e = 0; e < m; e++) {
        ev[e] = both[e];
        if (s->cond != 2)
            continue;
        /* the worse of both: the pitted one where the healthy is feasible */
        const spurdyn_eval *pit = &both[m + e];
        if (ev[e].feasible && (!pit->feasible || pit->objective > ev[e].objective))
            ev[e] = *pit;
    }
out:
    free(dd);
    free(pitted);
    free(both);
}

void optim_condition_values(search_run *r, const spurdyn_design *d, int m, spurdyn_eval *ev,
                            double *value)
{
    search_ctx *s = r->s;
    optim_condition_evals(s, d, m, ev);
    for (int e = 0; e < m; e++) {
        record(r, &d[e], ev[e].objective, ev[e].feasible && isfinite(ev[e].objective));
#pragma omp critical(spurdyn_search)
        {
            r->evals++;
            if (ev[e].feasible && !ev[e].converged)
                r->unconverged++;
            if (!ev[e].feasible || !isfinite(ev[e].objective)) {
                r->failed++;
                optim_tally_add(&r->why, ev[e].reason, 1);
            }
            if (ev[e].feasible && isfinite(ev[e].objective) &&
                optim_better(ev[e].objective, &d[e], r->have_best, &r->best_eval, &r->best)) {
                r->best = d[e];
                r->best_eval = ev[e];
                r->have_best = true;
            }
        }
        value[e] = !ev[e].feasible || !isfinite(ev[e].objective) ? PENALTY : ev[e].objective;
    }
}

double optim_condition_value(search_run *r, const spurdyn_design *d, spurdyn_eval *ev)
{
    double v;
    optim_condition_values(r, d, 1, ev, &v);
    return v;
}
