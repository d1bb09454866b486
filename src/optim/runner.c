/* The searches of a call: every run a job on the threads, started in the
 * order schedule.h allows, each condition's result when its runs end. */
#include "optim_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#ifdef _OPENMP
#include <omp.h>
#endif

/* ---- the searches ------------------------------------------------------------
 * The runs of all requested searches are jobs on the threads, started in
 * the order schedule.h allows. Every evaluation is deterministic and the
 * cache answers with the same bits, so each run, each best and the merged
 * history are those of the sequential order. */

typedef struct search_plan {
    spurdyn_optimizer *o;
    optim_jobs jobs;
    search_ctx s[MAX_SEARCHES]; /* jobs.ns of them */
    spurdyn_design warm[3];     /* found[] when the call began */
    bool have_warm[3];
} search_plan;

/* The search's best over its runs (the smallest objective, ties to the
 * smaller design vector: the running best of the sequential order). */
static bool search_best(const search_ctx *s, spurdyn_design *d, spurdyn_eval *ev)
{
    bool have = false;
    for (int k = 0; k < NRUNS; k++) {
        const search_run *r = &s->run[k];
        if (r->have_best && optim_better(r->best_eval.objective, &r->best, have, ev, d)) {
            *d = r->best;
            *ev = r->best_eval;
            have = true;
        }
    }
    return have;
}

/* The warm start from condition w for search q, if any (its optimum found
 * by this call, if the call searches w before q's condition, else found[w]
 * as it was when the call began). */
static bool warm_start(const search_plan *pl, int q, int w, spurdyn_design *d)
{
    const search_ctx *s = &pl->s[q];
    const spurdyn_optimizer *o = pl->o;
    if (w == s->cond)
        return false;
    const bool now_found = optim_jobs_searched_before(&pl->jobs, w, s->cond) >= 0;
    const bool have = now_found ? o->have_found[w] : pl->have_warm[w];
    const spurdyn_design *f = now_found ? &o->found[w] : &pl->warm[w];
    if (!have || f->type != s->d.type || f->shape != s->d.shape)
        return false;
    *d = *f;
    return true;
}

/* Runs job (q, k). */
static void run_job(search_plan *pl, int q, int k)
{
    search_ctx *s = &pl->s[q];
    search_run *r = &s->run[k];
    spurdyn_optimizer *o = pl->o;
    const spurdyn_optim_params *p = &o->p;
    if (spurdyn_optimizer_stopped(o))
        return;
    if (k == RUN_GLOBAL) {
        if (p->form == SPURDYN_FORM_MAX_TOLERANCE) {
            r->ran = true;
            optim_run_form_b(r);
        } else if (p->global != SPURDYN_GLOBAL_NONE && p->global_evaluations > 0) {
            r->ran = true;
            if (p->global == SPURDYN_GLOBAL_DIRECT_L && p->direct_pairs) {
                r->pcap = p->global_evaluations;
                r->pts = malloc(sizeof(double) * (size_t)r->pcap * (size_t)s->n);
                r->speculate = r->pts != NULL;
            }
            optim_run_global(r, p->global, p->global_evaluations);
            free(r->pts);
            r->pts = NULL;
            r->speculate = false;
        }
        return;
    }
    if (p->form == SPURDYN_FORM_MAX_TOLERANCE || p->local == SPURDYN_LOCAL_NONE ||
        p->local_evaluations <= 0)
        return;
    spurdyn_design from = s->d;
    const search_run *g = &s->run[RUN_GLOBAL];
    if (k == RUN_FROM_GLOBAL && g->have_best)
        from = g->best;
    if (k >= RUN_WARM) {
        if (!warm_start(pl, q, optim_jobs_warm_source(s->cond, k), &from))
            return;
    }
    double start[SPURDYN_NVARS];
    for (int i = 0; i < s->n; i++) {
        int v = s->idx[i];
        double x = from.x[v];
        if (k == RUN_FROM_GLOBAL && !g->have_best)
            x = 0.5 * (p->lower[v] + p->upper[v]);
        if (k == RUN_CLASSIC)
            x = (v == SPURDYN_VAR_AMOUNT || v == SPURDYN_VAR_LENGTH) ? o->classic.x[v] : s->d.x[v];
        x = fmin(fmax(x, p->lower[v]), p->upper[v]);
        start[i] = (x - p->lower[v]) / (p->upper[v] - p->lower[v]);
    }
    r->ran = true;
    optim_run_local(r, p->local, p->local_evaluations, start, 0.05);
}

/* Search q of the plan for condition position i, relief type and shape. */
static void add_search(search_plan *pl, int i, int type, int shape)
{
    spurdyn_optimizer *o = pl->o;
    const spurdyn_optim_params *p = &o->p;
    search_ctx *s = &pl->s[pl->jobs.ns];
    optim_jobs_add(&pl->jobs, i, 2 * type + shape);
    s->o = o;
    s->cond = pl->jobs.cond[i];
    s->d = o->base_design;
    s->d.type = (spurdyn_relief_type)type;
    s->d.shape = (spurdyn_relief_shape)shape;
    for (int v = 0; v < SPURDYN_NVARS; v++)
        if (p->vary[v] && !(v == SPURDYN_VAR_X2 && p->hold_centre_distance))
            s->idx[s->n++] = v;
    for (int k = 0; k < NRUNS; k++)
        s->run[k].s = s;
}

/* The unit coordinates of design d in search s's variables. */
static void unit_of(const search_ctx *s, const spurdyn_design *d, double *u)
{
    const spurdyn_optim_params *p = &s->o->p;
    for (int i = 0; i < s->n; i++) {
        const int v = s->idx[i];
        const double x = fmin(fmax(d->x[v], p->lower[v]), p->upper[v]);
        u[i] = (x - p->lower[v]) / (p->upper[v] - p->lower[v]);
    }
}

/* Condition i's result once its searches are done: the best over them
 * (the first on a tie), their counts and the status of the best one's
 * global run and first polish. */
static spurdyn_status finish_condition(search_plan *pl, int i, spurdyn_optim_result *out)
{
    spurdyn_optimizer *o = pl->o;
    memset(out, 0, sizeof *out);
    out->eval.objective = INFINITY;
    bool found = false;
    char status[96] = "no search ran";
    reason_tally why = {0};
    for (int q = pl->jobs.first[i]; q < pl->jobs.first[i + 1]; q++) {
        const search_ctx *s = &pl->s[q];
        char st[96] = "";
        for (int k = RUN_GLOBAL; k <= RUN_FROM_GLOBAL; k++)
            if (s->run[k].ran)
                snprintf(st + strlen(st), sizeof st - strlen(st), "%s%.40s", st[0] ? " + " : "",
                         s->run[k].status);
        for (int k = 0; k < NRUNS; k++) {
            out->evaluations += s->run[k].evals;
            out->unconverged += s->run[k].unconverged;
            out->failed += s->run[k].failed;
            for (int w = 0; w < s->run[k].why.n; w++)
                optim_tally_add(&why, s->run[k].why.example[w], s->run[k].why.count[w]);
        }
        spurdyn_design d;
        spurdyn_eval ev;
        if (search_best(s, &d, &ev) && (!found || ev.objective < out->eval.objective)) {
            out->design = d;
            out->eval = ev;
            snprintf(status, sizeof status, "%s", st);
            found = true;
        } else if (!found) {
            snprintf(status, sizeof status, "%s", st);
        }
    }
    if (spurdyn_optimizer_stopped(o))
        snprintf(status, sizeof status, "interrupted");
    const int c = pl->jobs.cond[i];
    if (found) {
        o->found[c] = out->design;
        o->have_found[c] = true;
    }
    snprintf(out->status, sizeof out->status, "%s%.70s",
             found ? "" : "no feasible design: ", status);
    if (out->failed)
        optim_tally_text(&why, out->failed, out->evaluations, out->reasons, sizeof out->reasons);
    return found ? SPURDYN_OK : SPURDYN_ERR_NUMERIC;
}

static void free_plan(search_plan *pl)
{
    for (int q = 0; q < pl->jobs.ns; q++)
        for (int k = 0; k < NRUNS; k++)
            free(pl->s[q].run[k].obj), free(pl->s[q].run[k].des);
    free(pl);
}

spurdyn_status spurdyn_optimizer_run_many(spurdyn_optimizer *o, int n, const int *cond,
                                          spurdyn_optim_result *out, spurdyn_status *status)
{
    if (!o || !out || !status || !cond || n < 1 || n > 3)
        return SPURDYN_ERR_INVALID_ARG;
    for (int i = 0; i < n; i++) {
        if (cond[i] < 0 || cond[i] > 2)
            return SPURDYN_ERR_INVALID_ARG;
        for (int j = 0; j < i; j++)
            if (cond[j] == cond[i])
                return SPURDYN_ERR_INVALID_ARG;
    }
    const spurdyn_optim_params *p = &o->p;
    search_plan *pl = calloc(1, sizeof *pl);
    if (!pl)
        return SPURDYN_ERR_NOMEM;
    pl->o = o;
    optim_jobs_init(&pl->jobs, n, cond);
    for (int w = 0; w < 3; w++) {
        pl->warm[w] = o->found[w];
        pl->have_warm[w] = o->have_found[w];
        o->cond_best[w] = INFINITY; /* the progress reports each search's own best */
    }
    o->progress_n = o->hist_n;
    o->twins = false;
    for (int i = 0; i < n; i++)
        o->twins = o->twins || cond[i] == 2;
    for (int i = 0; i < n; i++)
        for (int type = SPURDYN_RELIEF_TIP; type <= SPURDYN_RELIEF_TIP_ROOT; type++)
            for (int shape = SPURDYN_RELIEF_LINEAR; shape <= SPURDYN_RELIEF_PARABOLIC; shape++)
                if ((p->types & (1u << type)) && (p->shapes & (1u << shape)))
                    add_search(pl, i, type, shape);
    /* form (b)'s gradients use the threads themselves: its searches go in turn */
    int threads = p->threads > 0 ? p->threads : 1;
#ifdef _OPENMP
    if (p->threads <= 0)
        threads = omp_get_max_threads();
#endif
    if (p->form == SPURDYN_FORM_MAX_TOLERANCE)
        threads = 1;
    for (int i = 0; i < n; i++)
        if (pl->jobs.jobs_left[i] == 0) {
            status[i] = finish_condition(pl, i, &out[i]);
            pl->jobs.cond_done[i] = true;
        }
#pragma omp parallel num_threads(threads) if (threads > 1)
    for (;;) {
        int q = 0, k = 0, got;
        bool first = false;
#pragma omp critical(spurdyn_jobs)
        {
            got = optim_jobs_take(&pl->jobs, &q, &k, &first);
            if (got > 0 && first && p->max_seconds > 0) /* the cap counts from its start */
                pl->s[q].deadline = optim_now() + p->max_seconds;
        }
        if (got < 0)
            break;
        if (got == 0) {
            nanosleep(&(struct timespec){.tv_nsec = 200000}, NULL); /* a job under way */
            continue;
        }
        run_job(pl, q, k);
#pragma omp critical(spurdyn_jobs)
        {
            const int i = optim_jobs_finish(&pl->jobs, q, k);
            if (i >= 0)
                status[i] = finish_condition(pl, i, &out[i]);
        }
    }
    optim_merge_history(o, pl->s, pl->jobs.ns);
    free_plan(pl);
    return SPURDYN_OK;
}

spurdyn_status spurdyn_optimizer_run_warm(spurdyn_optimizer *o, int condition,
                                          const spurdyn_design *starts, int n, int check,
                                          spurdyn_optim_result *out, bool *full)
{
    *full = false;
    if (!o || !out || !starts || condition < 0 || condition > 2 || n < 1 || n > 4 || check < 0)
        return SPURDYN_ERR_INVALID_ARG;
    const spurdyn_optim_params *p = &o->p;
    if (p->form != SPURDYN_FORM_MINIMISE || p->local == SPURDYN_LOCAL_NONE) {
        *full = true; /* nothing to polish with: the full search */
        return spurdyn_optimizer_run(o, condition, out);
    }
    search_plan *pl = calloc(1, sizeof *pl);
    if (!pl)
        return SPURDYN_ERR_NOMEM;
    pl->o = o;
    optim_jobs_init(&pl->jobs, 1, &condition);
    o->cond_best[condition] = INFINITY;
    o->progress_n = o->hist_n;
    o->twins = condition == 2;
    /* a search per start (its relief kind), its polish from the start */
    for (int k = 0; k < n; k++) {
        add_search(pl, 0, starts[k].type, starts[k].shape);
        search_ctx *s = &pl->s[pl->jobs.ns - 1];
        double u[SPURDYN_NVARS];
        unit_of(s, &starts[k], u);
        if (p->max_seconds > 0)
            s->deadline = optim_now() + p->max_seconds;
        s->run[RUN_FROM_GLOBAL].ran = true;
        optim_run_local(&s->run[RUN_FROM_GLOBAL], p->local, p->local_evaluations, u,
                        0.05); /* a search's first step: a tenth of it kept a start on a bound */
        ;
    }
    /* the basin check: the first evaluations of the global stage, and a
     * polish from their best */
    search_ctx *first = &pl->s[0];
    if (check > 0 && p->global != SPURDYN_GLOBAL_NONE) {
        first->run[RUN_GLOBAL].ran = true;
        optim_run_global(&first->run[RUN_GLOBAL], p->global, check);
        if (first->run[RUN_GLOBAL].have_best) {
            double u[SPURDYN_NVARS];
            unit_of(first, &first->run[RUN_GLOBAL].best, u);
            first->run[RUN_CLASSIC].ran = true;
            optim_run_local(&first->run[RUN_CLASSIC], p->local, p->local_evaluations, u, 0.05);
        }
    }
    spurdyn_optim_result warm;
    const spurdyn_status wst = finish_condition(pl, 0, &warm);
    double polished = INFINITY; /* the starts' basins' best */
    for (int q = 0; q < pl->jobs.ns; q++) {
        const search_run *r = &pl->s[q].run[RUN_FROM_GLOBAL];
        if (r->have_best)
            polished = fmin(polished, r->best_eval.objective);
    }
    const search_run *g = &first->run[RUN_GLOBAL], *gp = &first->run[RUN_CLASSIC];
    const double checked = fmin(g->have_best ? g->best_eval.objective : HUGE_VAL,
                                gp->have_best ? gp->best_eval.objective : HUGE_VAL);
    /* better by more than the polishes' own tolerance (1e-3 of the objective) */
    const bool other_basin = checked < polished * (1.0 - 1e-3);
    optim_merge_history(o, pl->s, pl->jobs.ns);
    free_plan(pl);
    if (!other_basin || spurdyn_optimizer_stopped(o)) {
        *out = warm;
        return wst;
    }
    *full = true;
    spurdyn_optim_result cold;
    const spurdyn_status cst = spurdyn_optimizer_run(o, condition, &cold);
    const bool warm_better = !wst && (cst || warm.eval.objective < cold.eval.objective);
    *out = warm_better ? warm : cold;
    out->evaluations = warm.evaluations + cold.evaluations;
    out->unconverged = warm.unconverged + cold.unconverged;
    out->failed = warm.failed + cold.failed;
    if (warm_better) {
        o->found[condition] = warm.design;
        o->have_found[condition] = true;
    }
    return warm_better ? wst : cst;
}

spurdyn_status spurdyn_optimizer_run(spurdyn_optimizer *o, int condition, spurdyn_optim_result *out)
{
    if (!o || !out || condition < 0 || condition > 2)
        return SPURDYN_ERR_INVALID_ARG;
    spurdyn_status st;
    spurdyn_status rc = spurdyn_optimizer_run_many(o, 1, &condition, out, &st);
    return rc ? rc : st;
}
