/* Analytic test problems behind the same evaluation interface as the kart,
 * so that the driver code that optimises frames is checked against known
 * optima (tests/optim) and the run database, resume and kill handling can be
 * exercised in seconds (tests/cli/optimize_*.sh). */
#include "optim/optim.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

typedef enum { F_TUTORIAL = 0, F_ROSENBROCK = 1, F_SPHERE = 2 } fn_kind;

typedef struct analytic {
  fn_kind fn;
  size_t n;
  double delay_s;
  double fail_above;
} analytic;

static const char *const tutorial_cons[] = {"cubic_a2_b0", "cubic_a-1_b1"};
static const char *const metric_names[] = {"f", "sub"};

/* NLopt tutorial: min sqrt(x2) s.t. x2 >= (a x1 + b)^3, written g = (a x1 +
 * b)^3 - x2 <= 0, for (a, b) = (2, 0) and (-1, 1).  Optimum sqrt(8/27) =
 * 0.544331054 at (1/3, 8/27) (NLopt tutorial). */
static ko_status evaluate(void *self, size_t sub, const double *x, ko_eval_out *out,
                          ko_ctx *ctx) {
  analytic *a = self;
  (void)ctx;
  if (a->delay_s > 0) {
    struct timespec ts;
    ts.tv_sec = (time_t)a->delay_s;
    ts.tv_nsec = (long)((a->delay_s - (double)ts.tv_sec) * 1e9);
    nanosleep(&ts, NULL);
  }
  if (x[0] > a->fail_above) {
    out->status = KO_ERR_MECHANISM;
    snprintf(out->message, sizeof out->message, "x[0] = %g is in the failing region (> %g)",
             x[0], a->fail_above);
    return KO_OK;
  }
  double f = 0;
  switch (a->fn) {
  case F_TUTORIAL:
    f = sqrt(x[1] > 0 ? x[1] : 0);
    out->constraints[0] = pow(2 * x[0] + 0, 3) - x[1];
    out->constraints[1] = pow(-1 * x[0] + 1, 3) - x[1];
    break;
  case F_ROSENBROCK:
    for (size_t i = 0; i + 1 < a->n; i++)
      f += (1 - x[i]) * (1 - x[i]) + 100 * (x[i + 1] - x[i] * x[i]) * (x[i + 1] - x[i] * x[i]);
    break;
  case F_SPHERE:
    for (size_t i = 0; i < a->n; i++) f += (x[i] - 0.3) * (x[i] - 0.3);
    break;
  }
  out->objective = f;
  out->metrics[0] = f;
  out->metrics[1] = (double)sub;
  out->status = KO_OK;
  return KO_OK;
}

static void destroy(void *self) { ko_free(self); }

static const ko_evaluator_ops ops = {"analytic", evaluate, destroy};

ko_status ko_analytic_evaluator_create(const ko_problem *p, ko_evaluator **out, ko_ctx *ctx) {
  *out = NULL;
  fn_kind fn;
  if (!strcmp(p->function, "nlopt_tutorial"))
    fn = F_TUTORIAL;
  else if (!strcmp(p->function, "rosenbrock"))
    fn = F_ROSENBROCK;
  else if (!strcmp(p->function, "sphere"))
    fn = F_SPHERE;
  else
    return ko_fail(ctx, KO_ERR_INPUT, "unknown analytic function '%s' (nlopt_tutorial, "
                   "rosenbrock, sphere)", p->function);
  if (fn == F_TUTORIAL && p->n_vars != 2)
    return ko_fail(ctx, KO_ERR_INPUT, "nlopt_tutorial takes 2 variables, the problem has %zu",
                   p->n_vars);
  if (fn == F_ROSENBROCK && p->n_vars < 2)
    return ko_fail(ctx, KO_ERR_INPUT, "rosenbrock takes at least 2 variables");
  analytic *a = ko_calloc(ctx, 1, sizeof *a);
  ko_evaluator *ev = ko_calloc(ctx, 1, sizeof *ev);
  if (!a || !ev) {
    ko_free(a);
    ko_free(ev);
    return ctx->status;
  }
  a->fn = fn;
  a->n = p->n_vars;
  a->delay_s = p->delay_s;
  a->fail_above = p->fail_above;
  ev->ops = &ops;
  ev->self = a;
  ev->n_constraints = fn == F_TUTORIAL ? 2 : 0;
  ev->constraint_names = tutorial_cons;
  ev->n_metrics = 2;
  ev->metric_names = metric_names;
  *out = ev;
  return KO_OK;
}
