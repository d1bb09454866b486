/* The optimiser: creation, references, progress, stop and history. */
#include "optim_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

double optim_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

spurdyn_status spurdyn_optimizer_create(const spurdyn_case *base, const spurdyn_optim_params *p,
                                        spurdyn_optimizer **out, spurdyn_diagnostic *diag)
{
    *out = NULL;
    spurdyn_status st = spurdyn_optim_params_validate(p, diag);
    if (st)
        return st;
    if (base->mesh.model == SPURDYN_STIFFNESS_FE &&
        (p->vary[SPURDYN_VAR_X1] || p->vary[SPURDYN_VAR_X2]))
        return spurdyn_diagnostic_set(diag, SPURDYN_ERR_UNSUPPORTED,
                                      p->vary[SPURDYN_VAR_X1] ? "optimise.vary_x1"
                                                              : "optimise.vary_x2",
                                      "a shift changes the tooth bodies, and mesh.model = fe "
                                      "holds one geometry's finite-element stiffness: fix the "
                                      "shifts, or search them with the energy model");
    spurdyn_optimizer *o = calloc(1, sizeof *o);
    if (!o)
        return SPURDYN_ERR_NOMEM;
    o->base = *base;
    o->p = *p;
    o->cache = calloc(CACHE_SIZE, sizeof(cache_entry));
    o->hist_cap = 1024;
    o->hist_obj = malloc(sizeof(double) * (size_t)o->hist_cap);
    o->hist_best = malloc(sizeof(double) * (size_t)o->hist_cap);
    o->hist_design = malloc(sizeof *o->hist_design * (size_t)o->hist_cap);
    o->hist_cond = malloc(sizeof *o->hist_cond * (size_t)o->hist_cap);
    if (!o->cache || !o->hist_obj || !o->hist_best || !o->hist_design || !o->hist_cond) {
        spurdyn_optimizer_destroy(o);
        return SPURDYN_ERR_NOMEM;
    }
    spurdyn_design *d = &o->base_design;
    d->x[SPURDYN_VAR_X1] = base->gear.shift[0];
    d->x[SPURDYN_VAR_X2] = base->gear.shift[1];
    d->x[SPURDYN_VAR_AMOUNT] = base->relief.amount;
    d->x[SPURDYN_VAR_TOLERANCE] = base->errors.profile;
    d->type = base->relief.type == SPURDYN_RELIEF_NONE ? SPURDYN_RELIEF_TIP : base->relief.type;
    d->shape = base->relief.shape;
    /* the base relief length: given, or long/short resolved on the base geometry */
    spurdyn_geometry g;
    if (spurdyn_geometry_compute(&base->gear, &g, diag)) {
        spurdyn_optimizer_destroy(o);
        return SPURDYN_ERR_GEOMETRY;
    }
    d->x[SPURDYN_VAR_LENGTH] = spurdyn_relief_length(&base->relief, &g);
    o->x_sum = base->gear.shift[0] + base->gear.shift[1];
    /* The classic rule on the base geometry: a reference, and a second
     * start for the local polish (relief optima are narrow valleys that a
     * coarse global stage can miss). */
    o->classic = *d;
    o->classic.type = SPURDYN_RELIEF_TIP;
    o->classic.shape = SPURDYN_RELIEF_LINEAR;
    spurdyn_mesh_table *t = NULL;
    if (!spurdyn_mesh_table_create(&g, &base->mesh, &t, NULL)) {
        o->classic.x[SPURDYN_VAR_AMOUNT] = spurdyn_single_pair_deflection(t, base->torque);
        o->classic.x[SPURDYN_VAR_LENGTH] = (g.contact_ratio - 1.0) * g.base_pitch;
    }
    spurdyn_mesh_table_destroy(t);
    o->t_start = optim_now();
    *out = o;
    return SPURDYN_OK;
}

void spurdyn_optimizer_references(const spurdyn_optimizer *o, spurdyn_design *baseline,
                                  spurdyn_design *classic)
{
    if (baseline) {
        *baseline = o->classic;
        baseline->x[SPURDYN_VAR_AMOUNT] = 0.0;
    }
    if (classic)
        *classic = o->classic;
}

void spurdyn_optimizer_set_pool(spurdyn_optimizer *o, spurdyn_case_pool *pool)
{
    o->pool = pool;
}

void spurdyn_optimizer_destroy(spurdyn_optimizer *o)
{
    if (!o)
        return;
    free(o->cache);
    free(o->hist_obj);
    free(o->hist_best);
    free(o->hist_design);
    free(o->hist_cond);
    free(o);
}

void spurdyn_optimizer_set_progress(spurdyn_optimizer *o, spurdyn_progress_fn fn, void *ctx)
{
    o->progress = fn;
    o->progress_ctx = ctx;
}

void spurdyn_optimizer_request_stop(spurdyn_optimizer *o)
{
#pragma omp atomic write
    o->stop = 1;
}

bool spurdyn_optimizer_stopped(const spurdyn_optimizer *o)
{
    int v;
#pragma omp atomic read
    v = o->stop;
    return v != 0;
}

void spurdyn_optimizer_base_design(const spurdyn_optimizer *o, spurdyn_design *d)
{
    *d = o->base_design;
}

long spurdyn_optimizer_history(const spurdyn_optimizer *o, const double **objective,
                               const double **best)
{
    if (objective)
        *objective = o->hist_obj;
    if (best)
        *best = o->hist_best;
    return o->hist_n;
}

long spurdyn_optimizer_history_designs(const spurdyn_optimizer *o, const spurdyn_design **designs,
                                       const int **conditions)
{
    if (designs)
        *designs = o->hist_design;
    if (conditions)
        *conditions = o->hist_cond;
    return o->hist_n;
}
