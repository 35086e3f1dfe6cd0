/* Analytic multi-objective test problems behind the evaluator interface
 * (ZDT1, ZDT2: Zitzler, Deb and Thiele, Evol. Comput. 8(2) 2000; DTLZ2: Deb,
 * Thiele, Laumanns and Zitzler 2002), so the epsilon-constraint sweep, the
 * thread pool and the MPI split are checked against fronts known in closed
 * form through the same code that sweeps frames. */
#include "optim/pareto.h"

#include <math.h>
#include <string.h>
#include <time.h>

typedef enum { P_ZDT1 = 0, P_ZDT2 = 1, P_DTLZ2 = 2 } pkind;

typedef struct mo_problem {
  pkind kind;
  size_t n;
  double delay_s; /* artificial cost per evaluation (kill/resume tests) */
} mo_problem;

static const char *const mo_metrics[] = {"f1", "f2", "f3"};

static ko_status mo_evaluate(void *self, size_t sub, const double *x, ko_eval_out *out,
                             ko_ctx *ctx) {
  mo_problem *a = self;
  (void)sub;
  (void)ctx;
  if (a->delay_s > 0) {
    struct timespec ts;
    ts.tv_sec = (time_t)a->delay_s;
    ts.tv_nsec = (long)((a->delay_s - (double)ts.tv_sec) * 1e9);
    nanosleep(&ts, NULL);
  }
  double f[3] = {0, 0, 0};
  if (a->kind == P_DTLZ2) {
    double g = 0;
    for (size_t i = 2; i < a->n; i++) g += (x[i] - 0.5) * (x[i] - 0.5);
    double t = x[0] * KO_PI / 2, q = x[1] * KO_PI / 2;
    f[0] = (1 + g) * cos(t) * cos(q);
    f[1] = (1 + g) * cos(t) * sin(q);
    f[2] = (1 + g) * sin(t);
  } else {
    double s = 0;
    for (size_t i = 1; i < a->n; i++) s += x[i];
    double g = 1 + 9 * s / (double)(a->n - 1);
    f[0] = x[0];
    double r = f[0] / g;
    f[1] = a->kind == P_ZDT1 ? g * (1 - sqrt(r > 0 ? r : 0)) : g * (1 - r * r);
  }
  int m = a->kind == P_DTLZ2 ? 3 : 2;
  for (int j = 0; j < m; j++) out->metrics[j] = f[j];
  out->objective = f[0];
  out->status = KO_OK;
  return KO_OK;
}

static void mo_destroy(void *self) { ko_free(self); }

static const ko_evaluator_ops mo_ops = {"pareto-analytic", mo_evaluate, mo_destroy};

int ko_pareto_analytic_known(const char *function) {
  return !strcmp(function, "zdt1") || !strcmp(function, "zdt2") || !strcmp(function, "dtlz2");
}

ko_status ko_pareto_analytic_evaluator_create(const ko_problem *p, ko_evaluator **out,
                                              ko_ctx *ctx) {
  *out = NULL;
  pkind kind;
  if (!strcmp(p->function, "zdt1"))
    kind = P_ZDT1;
  else if (!strcmp(p->function, "zdt2"))
    kind = P_ZDT2;
  else if (!strcmp(p->function, "dtlz2"))
    kind = P_DTLZ2;
  else
    return ko_fail(ctx, KO_ERR_INPUT, "unknown multi-objective test function '%s' (zdt1, "
                   "zdt2, dtlz2)", p->function);
  size_t need = kind == P_DTLZ2 ? 3 : 2;
  if (p->n_vars < need)
    return ko_fail(ctx, KO_ERR_INPUT, "%s needs at least %zu design variables, not %zu",
                   p->function, need, p->n_vars);
  mo_problem *a = ko_calloc(ctx, 1, sizeof *a);
  ko_evaluator *ev = ko_calloc(ctx, 1, sizeof *ev);
  if (!a || !ev) {
    ko_free(a);
    ko_free(ev);
    return ctx->status;
  }
  a->kind = kind;
  a->n = p->n_vars;
  a->delay_s = p->delay_s;
  ev->ops = &mo_ops;
  ev->self = a;
  ev->n_constraints = 0;
  ev->constraint_names = NULL;
  ev->n_metrics = kind == P_DTLZ2 ? 3 : 2;
  ev->metric_names = mo_metrics;
  *out = ev;
  return KO_OK;
}
