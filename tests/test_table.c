/* Design tables that use their neighbours: a search warm-started in the
 * basin of the cold optimum ends there; a start in a worse basin is caught
 * by the basin check and the global stage finds the better one; searches
 * sharing a pool of lanes have the histories they have alone; a table in
 * chains reports what its cells give one by one. */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "design.h"
#include "spurdyn/optim.h"
#include "spurdyn/sweep.h"
#include "tap.h"

/* Tip-relief amount and length, linear, healthy, as the design tables. */
#define TABLE_SEARCH                                                                               \
    "optimise.vary_amount=true", "optimise.amount_max_um=40", "optimise.vary_length=true",         \
        "optimise.length_min_mm=1", "optimise.relief_types=tip", "optimise.relief_shapes=linear",  \
        "optimise.global_evaluations=120", "optimise.local_evaluations=60",                        \
        "optimise.pitted=false"

static double relative(double a, double b)
{
    return fabs(a - b) / fabs(b);
}

/* Case A at 100 N m, 1500 rpm, the amount of a long tip relief the one
 * variable: a single valley (the RMS against the amount falls to one
 * minimum and rises again, as tests/test_optim.c's brute force shows for
 * case B). The cold search's optimum, then a warm search from 1 um beside
 * it: the polish ends at the optimum (within the local algorithm's
 * tolerance: 1e-3 of the objective, 0.2 um) and the basin check finds
 * nothing better. */
static void same_basin(void)
{
    spurdyn_study_config c =
        design_config((const char *const[]){TABLE_SEARCH, "optimise.vary_length=false", NULL});
    spurdyn_optimizer *o;
    if (!ok(!spurdyn_optimizer_create(&c.base, &c.optim, &o, NULL), "an optimizer for case A"))
        return;
    spurdyn_optim_result cold, warm;
    const spurdyn_status cst = spurdyn_optimizer_run(o, 0, &cold);
    spurdyn_optimizer_destroy(o);
    spurdyn_design start = cold.design;
    start.x[SPURDYN_VAR_AMOUNT] += 1e-6;
    spurdyn_optimizer_create(&c.base, &c.optim, &o, NULL);
    bool full = true;
    const spurdyn_status wst = spurdyn_optimizer_run_warm(o, 0, &start, 1, 30, &warm, &full);
    spurdyn_optimizer_destroy(o);
    ok(!cst && !wst && !full && relative(warm.eval.objective, cold.eval.objective) < 1e-3 &&
           fabs(warm.design.x[SPURDYN_VAR_AMOUNT] - cold.design.x[SPURDYN_VAR_AMOUNT]) < 0.2e-6,
       "warm-started in the cold optimum's basin: the same optimum (%.6g vs %.6g m/s^2, %.3f vs "
       "%.3f um) without the global stage, %ld evaluations against %ld",
       warm.eval.objective, cold.eval.objective, warm.design.x[SPURDYN_VAR_AMOUNT] * 1e6,
       cold.design.x[SPURDYN_VAR_AMOUNT] * 1e6, warm.evaluations, cold.evaluations);
}

/* The gear family's cell z1 = 25, m = 2.5 mm (studies/table-gear-family.ini):
 * its best design is 12.7 um over 4.9 mm (5.48 m/s^2); a second valley's
 * bottom is 15.59 um over 4.22 mm (5.62 m/s^2), where this cell's search
 * ended when the steady state was the transient's, near its neighbour
 * z1 = 20's optimum (17.1 um over 3.94 mm). A table cell starts from its
 * neighbour's optimum and from its own classic rule (12.73 um over
 * 4.89 mm, the single-pair deflection: in the better valley), and the
 * result is the cold search's. A start in no valley at all (38 um over
 * 1.2 mm, alone) is caught by the basin check: the global stage runs and
 * finds the cold search's optimum too. */
static void other_basin(void)
{
    spurdyn_study_config c = design_config((const char *const[]){
        TABLE_SEARCH, "optimise.length_max_mm=7", "gear.z1=25", "gear.module_mm=2.5", NULL});
    spurdyn_optimizer *o;
    if (!ok(!spurdyn_optimizer_create(&c.base, &c.optim, &o, NULL), "an optimizer for z1 25"))
        return;
    spurdyn_optim_result cold, warm, far;
    const spurdyn_status cst = spurdyn_optimizer_run(o, 0, &cold);
    spurdyn_design starts[2], baseline;
    spurdyn_optimizer_references(o, &baseline, &starts[1]);
    spurdyn_optimizer_destroy(o);
    starts[0] = cold.design; /* the other valley's bottom */
    starts[0].x[SPURDYN_VAR_AMOUNT] = 15.59e-6;
    starts[0].x[SPURDYN_VAR_LENGTH] = 4.222e-3;
    spurdyn_optimizer_create(&c.base, &c.optim, &o, NULL);
    bool full = true;
    spurdyn_status wst = spurdyn_optimizer_run_warm(o, 0, starts, 2, 30, &warm, &full);
    spurdyn_optimizer_destroy(o);
    ok(!cst && !wst && !full && relative(warm.eval.objective, cold.eval.objective) < 1e-3 &&
           cold.design.x[SPURDYN_VAR_AMOUNT] < 14e-6,
       "from the neighbour's valley (15.59 um over 4.22 mm) and the classic rule (%.2f um): the "
       "better valley (%.3f um, %.6g m/s^2; cold %.3f um, %.6g) without the global stage",
       starts[1].x[SPURDYN_VAR_AMOUNT] * 1e6, warm.design.x[SPURDYN_VAR_AMOUNT] * 1e6,
       warm.eval.objective, cold.design.x[SPURDYN_VAR_AMOUNT] * 1e6, cold.eval.objective);
    spurdyn_design nowhere = cold.design;
    nowhere.x[SPURDYN_VAR_AMOUNT] = 38e-6;
    nowhere.x[SPURDYN_VAR_LENGTH] = 1.2e-3;
    spurdyn_optimizer_create(&c.base, &c.optim, &o, NULL);
    full = false;
    wst = spurdyn_optimizer_run_warm(o, 0, &nowhere, 1, 30, &far, &full);
    spurdyn_optimizer_destroy(o);
    ok(!wst && full && far.eval.objective <= cold.eval.objective * (1 + 1e-3),
       "from 38 um over 1.2 mm alone: the basin check runs the global stage (%s), %.6g m/s^2 "
       "(cold %.6g)",
       full ? "it ran" : "it did not", far.eval.objective, cold.eval.objective);
}

/* ---- a pool of lanes shared by searches on threads ------------------------ */

enum { SEARCHES = 6 };

typedef struct pooled {
    spurdyn_study_config c;
    spurdyn_case_pool *pool;
    long n;
    double *history;
    spurdyn_optim_result r;
} pooled;

static void *search(void *arg)
{
    pooled *p = arg;
    spurdyn_optimizer *o;
    if (spurdyn_optimizer_create(&p->c.base, &p->c.optim, &o, NULL))
        return NULL;
    if (p->pool) {
        spurdyn_case_pool_join(p->pool);
        spurdyn_optimizer_set_pool(o, p->pool);
    }
    spurdyn_optimizer_run(o, 0, &p->r);
    if (p->pool)
        spurdyn_case_pool_leave(p->pool);
    const double *obj, *best;
    p->n = spurdyn_optimizer_history(o, &obj, &best);
    p->history = malloc(sizeof(double) * (size_t)(p->n ? p->n : 1));
    if (p->history)
        memcpy(p->history, obj, sizeof(double) * (size_t)p->n);
    spurdyn_optimizer_destroy(o);
    return NULL;
}

/* Six searches (torques 40 .. 240 N m) on their own threads, their
 * simulations in one pool of 8 lanes run by 2 workers, against each
 * search alone without a pool: every history and optimum bit for bit. */
static void pool_histories(void)
{
    pooled alone[SEARCHES], shared[SEARCHES];
    spurdyn_case_pool *pool;
    if (!ok(!spurdyn_case_pool_create(8, 2, &pool), "a pool of 8 lanes, 2 workers"))
        return;
    pthread_t th[SEARCHES];
    for (int i = 0; i < SEARCHES; i++) {
        char torque[64];
        snprintf(torque, sizeof torque, "operation.torque_Nm=%d", 40 * (i + 1));
        const char *const sets[] = {"optimise.vary_amount=true",
                                    "optimise.amount_max_um=40",
                                    "optimise.relief_types=tip",
                                    "optimise.relief_shapes=linear",
                                    "optimise.global_evaluations=24",
                                    "optimise.local_evaluations=12",
                                    "optimise.pitted=false",
                                    "optimise.threads=1",
                                    torque,
                                    NULL};
        alone[i] = (pooled){.c = design_config(sets)};
        shared[i] = (pooled){.c = alone[i].c, .pool = pool};
        search(&alone[i]);
    }
    for (int i = 0; i < SEARCHES; i++)
        pthread_create(&th[i], NULL, search, &shared[i]);
    for (int i = 0; i < SEARCHES; i++)
        pthread_join(th[i], NULL);
    spurdyn_case_pool_destroy(pool);
    int same = 0;
    long evaluations = 0;
    for (int i = 0; i < SEARCHES; i++) {
        evaluations += alone[i].n;
        same += alone[i].n > 0 && alone[i].n == shared[i].n && alone[i].history &&
                shared[i].history &&
                !memcmp(alone[i].history, shared[i].history, sizeof(double) * (size_t)alone[i].n) &&
                !memcmp(&alone[i].r.design, &shared[i].r.design, sizeof alone[i].r.design);
        free(alone[i].history);
        free(shared[i].history);
    }
    ok(same == SEARCHES,
       "%d searches sharing a pool of lanes: the histories (%ld evaluations) and optima of each "
       "alone, bit for bit (%d of %d)",
       SEARCHES, evaluations, same, SEARCHES);
}

/* ---- a table in chains ------------------------------------------------------ */

typedef struct collected {
    double *rec;
    int *status;
} collected;

static void collect(void *ctx, long point, const double *rec, spurdyn_status st)
{
    collected *c = ctx;
    memcpy(c->rec + (size_t)point * SPURDYN_TABLE_RECORD, rec,
           sizeof(double) * SPURDYN_TABLE_RECORD);
    c->status[point] = st;
}

/* A 3 x 2 torque x speed table in chains along torque: each cell's record
 * is what spurdyn_point_optimise_from gives for that cell from the record
 * of the cell before it (the first of a chain from none), on 1 thread and
 * on 2 (the pool's batches) alike. */
static void chains(void)
{
    spurdyn_study *s;
    spurdyn_study_create(&s);
    const char *const sets[] = {"study.kind=table",
                                "sweep.axis1=operation.torque_Nm",
                                "sweep.values1=50,100,150",
                                "sweep.axis2=operation.speed_rpm",
                                "sweep.values2=1500,3000",
                                "optimise.vary_amount=true",
                                "optimise.amount_max_um=40",
                                "optimise.relief_types=tip",
                                "optimise.relief_shapes=linear",
                                "optimise.global_evaluations=24",
                                "optimise.local_evaluations=12",
                                "optimise.pitted=false",
                                NULL};
    for (int i = 0; sets[i]; i++)
        spurdyn_study_assign(s, sets[i], NULL);
    spurdyn_study_config c;
    spurdyn_plan *plan;
    if (!ok(!spurdyn_study_resolve(s, &c, NULL) && !spurdyn_plan_create(s, &plan, NULL),
            "a 3 x 2 table study")) {
        spurdyn_study_destroy(s);
        return;
    }
    const long n = spurdyn_plan_points(plan), stride = spurdyn_table_chain_stride(&c, plan);
    spurdyn_plan_eval ev = {.study = s, .plan = plan, .table = true};
    double *want = calloc((size_t)n * SPURDYN_TABLE_RECORD, sizeof(double));
    double *got[2] = {calloc((size_t)n * SPURDYN_TABLE_RECORD, sizeof(double)),
                      calloc((size_t)n * SPURDYN_TABLE_RECORD, sizeof(double))};
    int status[2][6];
    for (long i = 0; i < n; i++) { /* one by one, in chain order */
        spurdyn_study *cs;
        spurdyn_study_copy(s, &cs);
        spurdyn_plan_apply(plan, i, cs, NULL);
        spurdyn_study_config cc;
        spurdyn_study_resolve(cs, &cc, NULL);
        for (size_t q = 0; q < SPURDYN_TABLE_RECORD; q++)
            want[(size_t)i * SPURDYN_TABLE_RECORD + q] = NAN;
        spurdyn_point_optimise_from(
            &cc, i >= stride ? want + (size_t)(i - stride) * SPURDYN_TABLE_RECORD : NULL, NULL,
            want + (size_t)i * SPURDYN_TABLE_RECORD, NULL, NULL);
        spurdyn_study_destroy(cs);
    }
    for (int t = 0; t < 2; t++) {
        collected col = {got[t], status[t]};
        spurdyn_table_run(&ev, &c, NULL, NULL, collect, &col, t + 1, NULL);
    }
    bool same = true;
    for (long i = 0; i < n * SPURDYN_TABLE_RECORD; i++)
        for (int t = 0; t < 2; t++)
            same = same && (want[i] == got[t][i] || (isnan(want[i]) && isnan(got[t][i])));
    ok(stride == 2 && same,
       "a 3 x 2 table in chains along torque (stride %ld): every record equals the cells' one by "
       "one, on 1 and 2 threads",
       stride);
    free(want);
    free(got[0]);
    free(got[1]);
    spurdyn_plan_destroy(plan);
    spurdyn_study_destroy(s);
}

int main(void)
{
    same_basin();
    other_basin();
    pool_histories();
    chains();
    return done_testing();
}
