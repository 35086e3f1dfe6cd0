/* The corner-speed search on a continuous margin function (DESIGN.md 3.9;
 * docs/dynamics.md 5): a scan on the grid low + k step from the scan speed
 * at or below an estimate of the root, up or down to the first sign change
 * it meets, then Brent's method (GSL's gsl_root_fsolver_brent;
 * Brent 1973, Algorithms for Minimization without Derivatives, ch. 4) in
 * that step to the tolerance, or to the bracket a caller's test accepts
 * (the corner search: one whose feasible end is already slower than a
 * feasible speed below it); and the minimum of the corner time over the
 * feasible speeds below that root, by Brent's minimiser (GSL's
 * gsl_min_fminimizer_brent; Brent 1973, ch. 5) in a bracket taken from the
 * speeds already evaluated.  Knows nothing of karts: margin and time are
 * callbacks. */
#include <math.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_min.h>
#include <gsl/gsl_roots.h>

#include "vehicle/vehicle.h"

/* Every speed evaluated and its margin: GSL evaluates the bracket's ends
 * again when it starts, and the answer is read from the final bracket. */
typedef struct search_state {
  ko_margin_fn fn;
  void *arg;
  ko_ctx *ctx;
  ko_status st; /* first failure of the callback */
  double *v, *margin; /* evaluated speeds (m/s) and margins (m), n of cap */
  size_t n, cap;
} search_state;

static int find(const search_state *s, double v, double *margin) {
  for (size_t i = s->n; i-- > 0;)
    if (s->v[i] == v) {
      *margin = s->margin[i];
      return 1;
    }
  return 0;
}

/* The margin at v, for GSL: always finite; a failure sets s->st and reads
 * as -1.  GSL reports errors through a process-wide handler that aborts by
 * default, and this module leaves that global alone: it hands GSL only a
 * bracket whose ends differ in sign and finite values, so the handler is
 * reached only if GSL's own allocation of the solver fails. */
static double eval(double v, void *p) {
  search_state *s = p;
  double mg;
  if (find(s, v, &mg)) return mg;
  if (s->st) return -1.0;
  if (s->n == s->cap) {
    size_t cap = s->cap ? 2 * s->cap : 32;
    void *a = s->v, *b = s->margin;
    if ((s->st = ko_grow(s->ctx, &a, s->cap, cap, sizeof(double)))) return -1.0;
    s->v = a;
    if ((s->st = ko_grow(s->ctx, &b, s->cap, cap, sizeof(double)))) return -1.0;
    s->margin = b;
    s->cap = cap;
  }
  if ((s->st = s->fn(v, &mg, s->arg))) return -1.0;
  if (!isfinite(mg)) {
    s->st = ko_fail(s->ctx, KO_ERR_NUMERIC, "the margin at %.6g m/s is not finite", v);
    return -1.0;
  }
  s->v[s->n] = v;
  s->margin[s->n++] = mg;
  return mg;
}

/* Brent's method in [*a, *b] (ends of opposite sign) until the bracket is
 * narrower than tol or enough(), when not NULL, accepts it (called with the
 * end whose margin is positive first); returns the final bracket. */
static ko_status brent(search_state *s, double *a, double *b, double tol,
                       ko_bracket_fn enough) {
  gsl_root_fsolver *solver = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  if (!solver) return ko_fail(s->ctx, KO_ERR_NOMEM, "out of memory for the root solver");
  gsl_function F = {eval, s};
  int gs = gsl_root_fsolver_set(solver, &F, *a, *b);
  for (int it = 0; gs == GSL_SUCCESS && !s->st && it < 200; it++) {
    gs = gsl_root_fsolver_iterate(solver);
    *a = gsl_root_fsolver_x_lower(solver);
    *b = gsl_root_fsolver_x_upper(solver);
    if (gs != GSL_SUCCESS || s->st) break;
    if (gsl_root_test_interval(*a, *b, tol, 0.0) == GSL_SUCCESS) break;
    double ma = 0.0, mb = 0.0;
    if (enough && find(s, *a, &ma) && find(s, *b, &mb) &&
        (ma > 0 ? enough(*a, *b, s->arg) : enough(*b, *a, s->arg)))
      break;
  }
  gsl_root_fsolver_free(solver);
  if (s->st) return s->st;
  if (gs != GSL_SUCCESS)
    return ko_fail(s->ctx, KO_ERR_NUMERIC, "the root solver failed: %s", gsl_strerror(gs));
  return KO_OK;
}

/* The scan speed after v: v + step, the last clipped to hi. */
static double scan_next(double v, double step, double hi) {
  return hi - (v + step) < 1e-9 * hi ? hi : v + step;
}

/* The j-th scan speed lo + j step, accumulated step by step as the upward
 * scan reaches it, so that a scan started above lo meets the same speeds,
 * bit for bit, as one started at lo. */
static double scan_speed(const ko_speed_search *p, double step, size_t j) {
  double v = p->lo_m_per_s;
  for (size_t i = 0; i < j && v < p->hi_m_per_s; i++) v = scan_next(v, step, p->hi_m_per_s);
  return v;
}

static ko_status search(search_state *s, const ko_speed_search *p, ko_speed_result *r) {
  const double lo = p->lo_m_per_s, hi = p->hi_m_per_s;
  const double step = p->step_m_per_s > 0 ? p->step_m_per_s : hi - lo;
  size_t j = 0; /* the scan speed at or below the start, v */
  double v = lo;
  while (v < hi && scan_next(v, step, hi) <= p->start_m_per_s) {
    v = scan_next(v, step, hi);
    j++;
  }
  double v_prev = v, mv = eval(v, s);
  if (s->st) return s->st;
  /* downwards from a start whose margin is not positive, to the first
   * scan speed that is: the bracket is that speed and the one above it */
  double v_out = v;
  while (!(mv > 0) && j > 0) {
    v_out = v;
    v = scan_speed(p, step, --j);
    mv = eval(v, s);
    if (s->st) return s->st;
  }
  if (!(mv > 0)) {
    r->v_m_per_s = v;
    return ko_fail(s->ctx, KO_ERR_INFEASIBLE, "the margin is %.4g m, not positive, even at "
                   "the lowest speed %.2f m/s", mv, v);
  }
  if (v_out > v) {
    v_prev = v;
    v = v_out;
  } else {
    while (mv > 0 && v < hi) {
      v_prev = v;
      v = scan_next(v, step, hi);
      mv = eval(v, s);
      if (s->st) return s->st;
    }
    if (mv > 0) {
      r->v_m_per_s = r->root_m_per_s = hi;
      r->at_bracket = 1;
      return KO_OK;
    }
  }
  double a = v_prev, b = v, ma = 0, mb = 0;
  ko_status st = brent(s, &a, &b, p->tol_m_per_s, p->enough);
  if (st) return st;
  find(s, a, &ma);
  find(s, b, &mb);
  if (!(ma > 0)) {
    double t = a, mt = ma;
    a = b;
    ma = mb;
    b = t;
    mb = mt;
  }
  r->v_m_per_s = a;
  r->v_out_m_per_s = b;
  r->width_m_per_s = fabs(b - a);
  r->root_weight = fmin(fmax(ma / (ma - mb), 0.0), 1.0); /* ma > 0 >= mb */
  r->root_m_per_s = a + r->root_weight * (b - a);
  return KO_OK;
}

ko_status ko_speed_search_run(const ko_speed_search *p, ko_margin_fn fn, void *arg,
                              ko_speed_result *r, ko_ctx *ctx) {
  r->v_m_per_s = r->v_out_m_per_s = r->root_m_per_s = NAN;
  r->root_weight = r->width_m_per_s = 0.0;
  r->at_bracket = 0;
  r->n_evals = 0;
  if (!(p->lo_m_per_s > 0) || !(p->hi_m_per_s > p->lo_m_per_s) || !(p->tol_m_per_s > 0))
    return ko_fail(ctx, KO_ERR_INPUT, "the speed search needs 0 < low (%g) < high (%g) and a "
                   "positive tolerance (%g)", p->lo_m_per_s, p->hi_m_per_s, p->tol_m_per_s);
  search_state s = {.fn = fn, .arg = arg, .ctx = ctx};
  ko_status st = search(&s, p, r);
  r->n_evals = s.n;
  ko_free(s.v);
  ko_free(s.margin);
  return st;
}

/* ----- The time-optimal speed below the limit ----- */

/* Every speed the minimiser evaluated and its value, so that no speed is
 * run twice (GSL asks again for the point it settles on). */
typedef struct min_state {
  ko_time_fn fn;
  void *arg;
  ko_ctx *ctx;
  ko_status st;    /* first failure of the callback */
  double penalty;  /* the value of a speed the callback reports infeasible */
  double v[KO_SPEED_MIN_MAX_EVALS], t[KO_SPEED_MIN_MAX_EVALS];
  size_t n;
} min_state;

/* T(v) for GSL: always finite.  An infeasible speed (callback's value not
 * finite) reads as the penalty, above every value of the bracket, so that
 * the minimiser moves away from it; a failure sets s->st. */
static double min_eval(double v, void *p) {
  min_state *s = p;
  for (size_t i = 0; i < s->n; i++)
    if (s->v[i] == v) return s->t[i];
  if (s->st) return s->penalty;
  if (s->n == KO_SPEED_MIN_MAX_EVALS) {
    s->st = ko_fail(s->ctx, KO_ERR_NUMERIC, "the time minimiser made %d evaluations without "
                    "converging", KO_SPEED_MIN_MAX_EVALS);
    return s->penalty;
  }
  double t;
  if ((s->st = s->fn(v, &t, s->arg))) return s->penalty;
  if (!isfinite(t)) t = s->penalty;
  s->v[s->n] = v;
  s->t[s->n++] = t;
  return t;
}

ko_status ko_speed_min_run(const ko_speed_min *p, ko_time_fn fn, void *arg,
                           ko_speed_min_result *r, ko_ctx *ctx) {
  r->v_m_per_s = r->t_s = NAN;
  r->at_limit = r->at_low = 0;
  r->n_evals = 0;
  if (p->n < 1 || !(p->tol_m_per_s > 0))
    return ko_fail(ctx, KO_ERR_INPUT, "the time minimiser needs at least one known speed "
                   "(%zu) and a positive tolerance (%g)", p->n, p->tol_m_per_s);
  size_t k = 0; /* the first smallest known time */
  for (size_t i = 0; i < p->n; i++) {
    if (!isfinite(p->t_s[i]) || (i > 0 && !(p->v_m_per_s[i] > p->v_m_per_s[i - 1])))
      return ko_fail(ctx, KO_ERR_INPUT, "the time minimiser's known speeds must increase and "
                     "their times be finite (point %zu)", i);
    if (p->t_s[i] < p->t_s[k]) k = i;
  }
  r->v_m_per_s = p->v_m_per_s[k];
  r->t_s = p->t_s[k];
  if (k == p->n - 1) { /* still falling at the limit: the boundary */
    r->at_limit = 1;
    return KO_OK;
  }
  if (k == 0) { /* rising from the low end */
    r->at_low = 1;
    return KO_OK;
  }
  const double a = p->v_m_per_s[k - 1], b = p->v_m_per_s[k + 1];
  const double fa = p->t_s[k - 1], fb = p->t_s[k + 1];
  if (!(fb > r->t_s)) return KO_OK; /* a flat step: no interior minimum to refine */
  min_state s = {.fn = fn, .arg = arg, .ctx = ctx, .penalty = fmax(fa, fb) + 1.0};
  gsl_min_fminimizer *m = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
  if (!m) return ko_fail(ctx, KO_ERR_NOMEM, "out of memory for the time minimiser");
  gsl_function F = {min_eval, &s};
  /* f(x) < f(a) and f(x) < f(b) hold (k is the first smallest value and
   * fb > f(x)), so GSL's check of the bracket cannot fail */
  int gs = gsl_min_fminimizer_set_with_values(m, &F, r->v_m_per_s, r->t_s, a, fa, b, fb);
  while (gs == GSL_SUCCESS && !s.st &&
         gsl_min_test_interval(gsl_min_fminimizer_x_lower(m), gsl_min_fminimizer_x_upper(m),
                               p->tol_m_per_s, 0.0) != GSL_SUCCESS)
    gs = gsl_min_fminimizer_iterate(m);
  gsl_min_fminimizer_free(m);
  r->n_evals = s.n;
  if (s.st) return s.st;
  if (gs != GSL_SUCCESS)
    return ko_fail(ctx, KO_ERR_NUMERIC, "the time minimiser failed: %s", gsl_strerror(gs));
  for (size_t i = 0; i < s.n; i++) /* the best speed evaluated */
    if (s.t[i] < r->t_s) {
      r->v_m_per_s = s.v[i];
      r->t_s = s.t[i];
    }
  return KO_OK;
}
