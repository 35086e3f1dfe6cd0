/* Thread pool: results identical for 1, 2 and 4 threads (each task writes
 * its own slot, merged in task order); every task runs exactly once; the
 * failure of the lowest-numbered failed task is the one reported, with its
 * file/line/key; stop-on-error and the cancel flag leave tasks not run. */
#include <cblas.h>
#include <math.h>
#include <string.h>

#include "optim/pareto.h"
#include "test_util.h"

enum { NT = 37, LEN = 2000 };

typedef struct job {
  double out[NT];
  int runs[NT];
  int fail_a, fail_b;
  volatile int *cancel_after_first;
} job;

static ko_status task(size_t k, int worker, void *user, ko_ctx *ctx) {
  job *j = user;
  (void)worker;
  j->runs[k]++;
  if ((int)k == j->fail_a || (int)k == j->fail_b)
    return ko_fail_at(ctx, KO_ERR_INPUT, "p.yaml", (int)k, 3, "epsilon", "task %zu bad", k);
  if (j->cancel_after_first) *j->cancel_after_first = 1;
  /* some BLAS work with a task-dependent answer */
  double x[LEN], y[LEN];
  for (int i = 0; i < LEN; i++) {
    x[i] = sin((double)(i + 1) * (double)(k + 1));
    y[i] = 1.0 / (double)(i + 1 + (int)k);
  }
  j->out[k] = cblas_ddot(LEN, x, 1, y, 1);
  return KO_OK;
}

static ko_status run(int threads, job *j, ko_status *st, ko_ctx *ctx, int stop, volatile int *cancel) {
  ko_parallel_options opt = {threads, 1, stop, cancel};
  return ko_parallel_run(NT, task, j, &opt, st, ctx);
}

int main(void) {
  ko_ctx ctx;
  ko_status st[NT];
  job ref = {{0}, {0}, -1, -1, NULL};
  ko_ctx_init(&ctx);
  KO_CHECK_OK(run(1, &ref, st, &ctx, 0, NULL), &ctx);
  for (int k = 0; k < NT; k++) KO_CHECK(ref.runs[k] == 1 && st[k] == KO_OK);
  /* an independent value of one slot */
  double want = 0;
  for (int i = 0; i < LEN; i++) want += sin((double)(i + 1) * 6.0) / (double)(i + 1 + 5);
  KO_CHECK_CLOSE(ref.out[5], want, 1e-12, 1e-15);
  int counts[3] = {2, 4, 64};
  for (int c = 0; c < 3; c++) {
    job j = {{0}, {0}, -1, -1, NULL};
    ko_ctx_init(&ctx);
    KO_CHECK_OK(run(counts[c], &j, st, &ctx, 0, NULL), &ctx);
    KO_CHECK(!memcmp(j.out, ref.out, sizeof ref.out));
    for (int k = 0; k < NT; k++) KO_CHECK(j.runs[k] == 1);
  }
  /* failures: the lowest task's error, with its location */
  for (int threads = 1; threads <= 4; threads *= 2) {
    job j = {{0}, {0}, 9, 3, NULL};
    ko_ctx_init(&ctx);
    ko_status rc = run(threads, &j, st, &ctx, 0, NULL);
    KO_CHECK(rc == KO_ERR_INPUT);
    KO_CHECK(strstr(ctx.message, "sub-problem 3") && strstr(ctx.message, "task 3 bad"));
    KO_CHECK(!strcmp(ctx.file, "p.yaml") && ctx.line == 3 && !strcmp(ctx.key, "epsilon"));
    KO_CHECK(st[3] == KO_ERR_INPUT && st[9] == KO_ERR_INPUT && st[4] == KO_OK);
    for (int k = 0; k < NT; k++) KO_CHECK(j.runs[k] == 1);
  }
  /* stop on error, one thread: nothing after the failed task runs */
  {
    job j = {{0}, {0}, 3, -1, NULL};
    ko_ctx_init(&ctx);
    KO_CHECK(run(1, &j, st, &ctx, 1, NULL) == KO_ERR_INPUT);
    KO_CHECK(j.runs[2] == 1 && j.runs[4] == 0 && st[4] == KO_ERR_INTERRUPTED);
  }
  /* cancel flag raised by the first task: the rest never start */
  {
    volatile int cancel = 0;
    job j = {{0}, {0}, -1, -1, &cancel};
    ko_ctx_init(&ctx);
    KO_CHECK(run(1, &j, st, &ctx, 0, &cancel) == KO_ERR_INTERRUPTED);
    KO_CHECK(st[0] == KO_OK && st[1] == KO_ERR_INTERRUPTED && j.runs[NT - 1] == 0);
  }
  /* zero tasks is fine */
  ko_ctx_init(&ctx);
  KO_CHECK_OK(ko_parallel_run(0, task, &ref, NULL, NULL, &ctx), &ctx);
  return ko_test_result();
}
