/* A pool of lanes shared by independent callers: their cases gathered into
 * batches, each run on the thread of a caller that waits. */
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "spurdyn/case.h"

typedef struct pool_request {
    int remaining;     /* cases not finished */
    spurdyn_status st; /* the first batch failure */
} pool_request;

typedef struct pool_item {
    spurdyn_case_run *run;
    pool_request *req;
} pool_item;

struct spurdyn_case_pool {
    pthread_mutex_t lock;
    pthread_cond_t changed;
    int lanes, workers;
    int clients, waiting, running;
    pool_item *queue; /* FIFO: head .. head + n - 1 */
    int head, n, cap;
};

spurdyn_status spurdyn_case_pool_create(int lanes, int workers, spurdyn_case_pool **out)
{
    *out = NULL;
    if (lanes < 1 || lanes > 128 || workers < 1)
        return SPURDYN_ERR_INVALID_ARG;
    spurdyn_case_pool *p = calloc(1, sizeof *p);
    if (!p)
        return SPURDYN_ERR_NOMEM;
    p->lanes = lanes;
    p->workers = workers;
    pthread_mutex_init(&p->lock, NULL);
    pthread_cond_init(&p->changed, NULL);
    *out = p;
    return SPURDYN_OK;
}

void spurdyn_case_pool_destroy(spurdyn_case_pool *p)
{
    if (!p)
        return;
    pthread_mutex_destroy(&p->lock);
    pthread_cond_destroy(&p->changed);
    free(p->queue);
    free(p);
}

void spurdyn_case_pool_join(spurdyn_case_pool *p)
{
    pthread_mutex_lock(&p->lock);
    p->clients++;
    pthread_mutex_unlock(&p->lock);
}

void spurdyn_case_pool_leave(spurdyn_case_pool *p)
{
    pthread_mutex_lock(&p->lock);
    p->clients--;
    pthread_cond_broadcast(&p->changed); /* the others may be all that wait now */
    pthread_mutex_unlock(&p->lock);
}

/* Appends a request's cases (with the lock held); false when out of memory. */
static bool enqueue(spurdyn_case_pool *p, spurdyn_case_run *runs, int n, pool_request *req)
{
    if (p->head > 0 && p->head + p->n + n > p->cap) { /* move the queue to the front */
        memmove(p->queue, p->queue + p->head, sizeof *p->queue * (size_t)p->n);
        p->head = 0;
    }
    if (p->head + p->n + n > p->cap) {
        const int cap = 2 * (p->n + n) + 16;
        pool_item *q = realloc(p->queue, sizeof *q * (size_t)cap);
        if (!q)
            return false;
        p->queue = q;
        p->cap = cap;
    }
    for (int i = 0; i < n; i++)
        p->queue[p->head + p->n++] = (pool_item){.run = &runs[i], .req = req};
    return true;
}

/* Runs the batch at the queue's head (taken with the lock held; the lock
 * released while it runs). */
static void run_batch(spurdyn_case_pool *p)
{
    const int k = p->n < p->lanes ? p->n : p->lanes;
    pool_item *items = malloc(sizeof *items * (size_t)k);
    spurdyn_case_run *runs = malloc(sizeof *runs * (size_t)k);
    if (!items || !runs) { /* fail the first request's cases only */
        free(items);
        free(runs);
        pool_item it = p->queue[p->head];
        p->head++, p->n--;
        it.req->st = SPURDYN_ERR_NOMEM;
        it.req->remaining--;
        return;
    }
    memcpy(items, p->queue + p->head, sizeof *items * (size_t)k);
    p->head += k;
    p->n -= k;
    p->running++;
    pthread_mutex_unlock(&p->lock);
    for (int i = 0; i < k; i++)
        runs[i] = *items[i].run;
    /* the lanes that pay for k cases (at most the pool's), or the scalar path */
    const spurdyn_status st = spurdyn_case_run_many(runs, k, p->lanes == 1 ? 1 : 0);
    for (int i = 0; i < k; i++)
        *items[i].run = runs[i];
    pthread_mutex_lock(&p->lock);
    p->running--;
    for (int i = 0; i < k; i++) {
        if (st && !items[i].req->st)
            items[i].req->st = st;
        items[i].req->remaining--;
    }
    free(items);
    free(runs);
}

spurdyn_status spurdyn_case_pool_run(spurdyn_case_pool *p, spurdyn_case_run *runs, int n)
{
    if (n < 0 || (n > 0 && !runs))
        return SPURDYN_ERR_INVALID_ARG;
    if (n == 0)
        return SPURDYN_OK;
    pool_request req = {.remaining = n};
    pthread_mutex_lock(&p->lock);
    if (!enqueue(p, runs, n, &req)) {
        pthread_mutex_unlock(&p->lock);
        return SPURDYN_ERR_NOMEM;
    }
    p->waiting++;
    while (req.remaining > 0) {
        const bool full = p->n >= p->lanes, nobody_else = p->waiting >= p->clients;
        if (p->n > 0 && p->running < p->workers && (full || nobody_else)) {
            run_batch(p);
            pthread_cond_broadcast(&p->changed);
        } else {
            pthread_cond_wait(&p->changed, &p->lock);
        }
    }
    p->waiting--;
    pthread_mutex_unlock(&p->lock);
    return req.st;
}
