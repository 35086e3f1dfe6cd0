// ctest-labels: slow
/* The evaluator's fast path against the slow path kept as options, on 30
 * designs along a real optimiser path (NLopt COBYLA on the corner time of
 * objectives/corner-time.yaml, sub-problem 0, from its start design): the
 * fast path (the corner-speed scan from its friction estimate, the speed
 * limit's root only as precise as the corner time needs, the tabulated
 * four-bar and cached path constants, the straight-run reduced frame) and
 * the slow one (ko_sim_options.slow_search and slow_rhs,
 * ko_kart_inputs.full_mesh) give the same corner time within 1e-5 s, the
 * same status, the slow path's limit (refined to the tolerance) inside the
 * fast path's root bracket, and the fast path runs at most 25 corners per
 * design on average.  The maneuver on a
 * 4 ms step (a test, not the benchmark) with the problem's search
 * tolerances (bench/bench_optimize measures the speed at 1 ms). */
#include <math.h>
#include <string.h>

#include <nlopt.h>

#include "kart/kart.h"
#include "kart_fixture.h"
#include "optim/optim.h"
#include "test_util.h"

enum { N_DESIGNS = 30 };

typedef struct paths {
  ko_evaluator *ev[2]; /* 0: fast, 1: slow */
  ko_eval_out out;
  int runs_col, lim_col, bracket_col;
  size_t n;
  double t[2][N_DESIGNS], runs[2][N_DESIGNS], lim[2][N_DESIGNS], bracket[2][N_DESIGNS];
  int status[2][N_DESIGNS];
} paths;

static double objective(unsigned n, const double *x, double *grad, void *data) {
  (void)n;
  (void)grad;
  paths *p = data;
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  double v = 1e3;
  for (int k = 0; k < 2; k++) {
    p->out.status = KO_OK;
    KO_CHECK_OK(p->ev[k]->ops->evaluate(p->ev[k]->self, 0, x, &p->out, &ctx), &ctx);
    if (p->n < N_DESIGNS) {
      p->t[k][p->n] = p->out.status == KO_OK ? p->out.objective : NAN;
      p->runs[k][p->n] = p->out.metrics[p->runs_col];
      p->lim[k][p->n] = p->out.metrics[p->lim_col];
      p->bracket[k][p->n] = p->out.metrics[p->bracket_col];
      p->status[k][p->n] = p->out.status;
    }
    if (k == 0 && p->out.status == KO_OK && isfinite(p->out.objective)) v = p->out.objective;
  }
  if (p->n < N_DESIGNS) p->n++;
  return v;
}

int main(void) {
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_problem *p = NULL;
  ko_frame *frame = NULL;
  ko_vehicle veh;
  static ko_maneuver man[KO_PROBLEM_MANEUVERS_MAX], slow[KO_PROBLEM_MANEUVERS_MAX];
  if (!ko_test_read_kart(&p, &frame, &veh, man, &ctx)) return ko_test_result();
  ko_maneuver def;
  ko_maneuver_default(&def, KO_MANEUVER_CORNER);
  for (size_t i = 0; i < p->n_maneuvers; i++) {
    man[i].speed_tol_m_per_s = 1e-5; /* the problem's maneuver file */
    man[i].speed_min_tol_m_per_s = def.speed_min_tol_m_per_s;
    slow[i] = man[i];
    slow[i].sim.slow_search = slow[i].sim.slow_rhs = 1;
  }
  paths ps = {0};
  for (int k = 0; k < 2; k++) {
    ko_kart_inputs in = {frame, &veh, k ? slow : man, p->n_maneuvers, k};
    KO_CHECK_OK(ko_kart_evaluator_create(p, &in, &ps.ev[k], &ctx), &ctx);
    if (!ps.ev[k]) return ko_test_result();
  }
  static double g[16], mets[256];
  ps.out.constraints = g;
  ps.out.metrics = mets;
  ps.runs_col = ps.lim_col = ps.bracket_col = -1;
  for (size_t i = 0; i < ps.ev[0]->n_metrics; i++) {
    const char *name = ps.ev[0]->metric_names[i];
    if (!strcmp(name, "corner_runs_count")) ps.runs_col = (int)i;
    if (!strcmp(name, "corner_speed_limit_m_per_s")) ps.lim_col = (int)i;
    if (!strcmp(name, "corner_speed_limit_bracket_m_per_s")) ps.bracket_col = (int)i;
  }
  KO_CHECK(ps.runs_col >= 0 && ps.lim_col >= 0 && ps.bracket_col >= 0);
  KO_CHECK(ps.ev[0]->n_metrics <= 256 && ps.ev[0]->n_constraints <= 16);
  if (ps.runs_col < 0 || ps.lim_col < 0 || ps.bracket_col < 0) return ko_test_result();

  double lb[8], ub[8], x[8], fx;
  for (size_t i = 0; i < p->n_vars; i++) {
    lb[i] = p->vars[i].lower;
    ub[i] = p->vars[i].upper;
    x[i] = p->vars[i].start;
  }
  nlopt_srand(1);
  nlopt_opt opt = nlopt_create(NLOPT_LN_COBYLA, (unsigned)p->n_vars);
  nlopt_set_lower_bounds(opt, lb);
  nlopt_set_upper_bounds(opt, ub);
  nlopt_set_min_objective(opt, objective, &ps);
  nlopt_set_maxeval(opt, N_DESIGNS);
  nlopt_set_xtol_rel(opt, 1e-12);
  nlopt_optimize(opt, x, &fx);
  nlopt_destroy(opt);

  double dmax = 0.0, wmax = 0.0, runs[2] = {0, 0};
  size_t n_finite = 0;
  KO_CHECK(ps.n == N_DESIGNS);
  for (size_t d = 0; d < ps.n; d++) {
    KO_CHECK(ps.status[0][d] == ps.status[1][d]);
    KO_CHECK(isfinite(ps.t[0][d]) == isfinite(ps.t[1][d]));
    if (isfinite(ps.t[0][d]) && isfinite(ps.t[1][d])) {
      KO_CHECK_CLOSE(ps.t[0][d], ps.t[1][d], 0, 1e-5);
      dmax = fmax(dmax, fabs(ps.t[0][d] - ps.t[1][d]));
      n_finite++;
      /* the slow path's limit, refined to tol, lies in the fast path's
       * bracket, which is at most one scan step */
      KO_CHECK(ps.bracket[1][d] <= man[0].speed_tol_m_per_s * (1 + 1e-9));
      KO_CHECK(ps.bracket[0][d] < man[0].speed_step_m_per_s);
      KO_CHECK_CLOSE(ps.lim[0][d], ps.lim[1][d], 0, ps.bracket[0][d]);
      wmax = fmax(wmax, ps.bracket[0][d]);
    }
    runs[0] += ps.runs[0][d];
    runs[1] += ps.runs[1][d];
  }
  printf("%zu designs, %zu with a corner time on both paths: max |fast - slow| %.3g s; "
         "corner runs per design %.2f fast, %.2f slow; the fast path's limit bracket at "
         "most %.3g m/s\n", ps.n, n_finite, dmax, runs[0] / (double)ps.n,
         runs[1] / (double)ps.n, wmax);
  KO_CHECK(n_finite >= N_DESIGNS / 2);
  /* measured 21.97 against 35.23 (32.23 with the root refined to tol and the
   * former check below the answer) */
  KO_CHECK(runs[0] <= 25.0 * (double)ps.n);
  KO_CHECK(runs[0] < runs[1]);
  for (int k = 0; k < 2; k++) ko_evaluator_destroy(&ps.ev[k]);
  ko_frame_destroy(&frame);
  ko_problem_destroy(&p);
  return ko_test_result();
}
