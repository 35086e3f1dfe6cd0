/* Thread pool for independent sub-problems (epsilon values, presence
 * combinations, multistart seeds).  Workers take the next unstarted task
 * index under a mutex; each task has its own ko_ctx and writes only its own
 * result slot, so the outcome is the same for 1 or N threads once the caller
 * merges the slots in task order.  One BLAS thread per worker: OpenBLAS's
 * own threads would otherwise oversubscribe the cores (N workers x N BLAS
 * threads); CHOLMOD state lives in each task's own ko_fem workspace. */
#include "optim/pareto.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

/* In libopenblas (cblas.h declares it only in some versions). */
void openblas_set_num_threads(int num_threads);

typedef struct pool {
  size_t n_tasks, next;
  ko_parallel_task_fn fn;
  void *user;
  const ko_parallel_options *opt;
  ko_status *status;  /* n_tasks */
  ko_ctx *ctxs;       /* n_tasks */
  int failed;
  pthread_mutex_t lock;
} pool;

typedef struct worker_arg {
  pool *p;
  int worker;
} worker_arg;

static void *worker_main(void *arg) {
  worker_arg *w = arg;
  pool *p = w->p;
  for (;;) {
    pthread_mutex_lock(&p->lock);
    int stop = (p->opt->stop_on_error && p->failed) || (p->opt->cancel && *p->opt->cancel);
    size_t task = p->next;
    if (!stop && task < p->n_tasks) p->next++;
    pthread_mutex_unlock(&p->lock);
    if (stop || task >= p->n_tasks) break;
    ko_status s = p->fn(task, w->worker, p->user, &p->ctxs[task]);
    if (s == KO_OK && p->ctxs[task].status != KO_OK) s = p->ctxs[task].status;
    if (s != KO_OK && p->ctxs[task].status == KO_OK)
      ko_fail(&p->ctxs[task], s, "sub-problem %zu failed", task);
    pthread_mutex_lock(&p->lock);
    p->status[task] = s;
    if (s != KO_OK) p->failed = 1;
    pthread_mutex_unlock(&p->lock);
  }
  return NULL;
}

ko_status ko_parallel_run(size_t n_tasks, ko_parallel_task_fn fn, void *user,
                          const ko_parallel_options *opt, ko_status *status,
                          ko_ctx *ctx) {
  ko_parallel_options def = {1, 0, 0, NULL};
  if (!opt) opt = &def;
  int nt = opt->n_threads > 0 ? opt->n_threads : 1;
  if ((size_t)nt > n_tasks) nt = n_tasks ? (int)n_tasks : 1;
  if (opt->set_blas_single) openblas_set_num_threads(1);
  pool p = {0};
  p.n_tasks = n_tasks;
  p.fn = fn;
  p.user = user;
  p.opt = opt;
  p.status = ko_calloc(ctx, n_tasks ? n_tasks : 1, sizeof *p.status);
  p.ctxs = ko_calloc(ctx, n_tasks ? n_tasks : 1, sizeof *p.ctxs);
  pthread_t *th = ko_calloc(ctx, (size_t)nt, sizeof *th);
  worker_arg *args = ko_calloc(ctx, (size_t)nt, sizeof *args);
  if (!p.status || !p.ctxs || !th || !args) {
    ko_free(p.status);
    ko_free(p.ctxs);
    ko_free(th);
    ko_free(args);
    return KO_ERR_NOMEM;
  }
  for (size_t i = 0; i < n_tasks; i++) {
    ko_ctx_init(&p.ctxs[i]);
    p.status[i] = KO_ERR_INTERRUPTED;
  }
  pthread_mutex_init(&p.lock, NULL);
  int started = 0;
  if (nt == 1) {
    args[0].p = &p;
    args[0].worker = 0;
    worker_main(&args[0]);
  } else {
    for (int i = 0; i < nt; i++) {
      args[i].p = &p;
      args[i].worker = i;
      if (pthread_create(&th[i], NULL, worker_main, &args[i]) != 0) break;
      started++;
    }
    if (started == 0) { /* no thread could start: run on this one */
      args[0].worker = 0;
      worker_main(&args[0]);
    }
    for (int i = 0; i < started; i++) pthread_join(th[i], NULL);
  }
  pthread_mutex_destroy(&p.lock);
  ko_status rc = KO_OK;
  for (size_t i = 0; i < n_tasks; i++) {
    if (status) status[i] = p.status[i];
    if (rc == KO_OK && p.status[i] != KO_OK) {
      if (p.status[i] == KO_ERR_INTERRUPTED && p.ctxs[i].status == KO_OK) {
        rc = ko_fail(ctx, KO_ERR_INTERRUPTED, "sub-problem %zu did not run", i);
      } else {
        rc = p.status[i];
        const ko_ctx *c = &p.ctxs[i];
        ko_fail_at(ctx, rc, c->file[0] ? c->file : NULL, c->line, c->column,
                   c->key[0] ? c->key : NULL, "sub-problem %zu: %s", i, c->message);
      }
    }
  }
  ko_free(p.status);
  ko_free(p.ctxs);
  ko_free(th);
  ko_free(args);
  return rc;
}
