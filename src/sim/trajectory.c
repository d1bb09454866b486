/* One trajectory of a model for tools that integrate it step by step. */
#include <stdlib.h>

#include "model/model_run.h"
#include "spurdyn/simulate.h"

struct spurdyn_trajectory {
    spurdyn_model_run run;
    int steps_per_mesh;
    double *cache; /* the grid cache, or NULL */
};

spurdyn_status spurdyn_trajectory_create(const spurdyn_model *m, const spurdyn_sim_settings *s,
                                         bool quadratures, spurdyn_trajectory **out)
{
    if (!m || !s || !out)
        return SPURDYN_ERR_INVALID_ARG;
    spurdyn_trajectory *tr = calloc(1, sizeof *tr);
    if (!tr)
        return SPURDYN_ERR_NOMEM;
    tr->steps_per_mesh = spurdyn_sim_steps_per_mesh(m, s);
    spurdyn_model_run_init(&tr->run, m, quadratures ? SPURDYN_AUX_RMS : 0, 0.0, 0, NULL);
    /* the grid cache where every fixed RK4 stage falls on the grid */
    if (s->solver.method == SPURDYN_SOLVER_RK4 && tr->steps_per_mesh <= SPURDYN_SIM_CACHE_STEPS) {
        tr->cache = malloc(sizeof(double) * spurdyn_model_cache_size(tr->steps_per_mesh));
        if (!tr->cache) {
            free(tr);
            return SPURDYN_ERR_NOMEM;
        }
        spurdyn_model_run_cache(&tr->run, tr->steps_per_mesh, tr->cache);
    }
    *out = tr;
    return SPURDYN_OK;
}

void spurdyn_trajectory_destroy(spurdyn_trajectory *tr)
{
    if (tr)
        free(tr->cache);
    free(tr);
}

size_t spurdyn_trajectory_dim(const spurdyn_trajectory *tr)
{
    return tr->run.dim;
}

int spurdyn_trajectory_steps_per_mesh(const spurdyn_trajectory *tr)
{
    return tr->steps_per_mesh;
}

void spurdyn_trajectory_start(spurdyn_trajectory *tr, double t)
{
    spurdyn_model_run_start(&tr->run, t);
}

void spurdyn_trajectory_system(spurdyn_trajectory *tr, spurdyn_ode_system *sys)
{
    spurdyn_model_system(&tr->run, sys);
}
