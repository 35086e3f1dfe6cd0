/* The corner-speed search (ko_speed_search_run, docs/dynamics.md 5) on
 * margin functions with known roots: a linear margin (the root and its
 * linear interpolation exact), a smooth nonlinear one (Brent to the
 * tolerance), a margin that dips below zero at a lower speed and recovers
 * (the lowest sign change from below is the answer, a dip between two scan
 * speeds is not seen), a margin positive over the whole bracket, one
 * negative at the low end, and a failing callback; a scan started from an
 * estimate above the low end (upwards from a feasible start, downwards from
 * an infeasible one) ends in the same final bracket, bit for bit, as the
 * scan from the low end; a caller's test of the bracket ends Brent's method
 * at the first bracket it accepts, which holds the root. */
#include <math.h>
#include <string.h>

#include "test_util.h"
#include "vehicle/vehicle.h"

typedef struct margin_case {
  double root;           /* the last sign change, margin > 0 below */
  double dip_lo, dip_hi; /* margin < 0 in (dip_lo, dip_hi) as well, if dip_hi > dip_lo */
  int cubic;             /* margin root - v + 0.3 (root - v)^3 instead of linear */
  size_t calls;
  double last_v;
} margin_case;

static ko_status margin(double v, double *out, void *arg) {
  margin_case *c = arg;
  c->calls++;
  c->last_v = v;
  double d = c->root - v;
  double mg = c->cubic ? d + 0.3 * d * d * d : d;
  /* a dip: the parabola (v - lo)(v - hi), negative between its roots */
  if (c->dip_hi > c->dip_lo) mg = fmin(mg, (v - c->dip_lo) * (v - c->dip_hi));
  *out = mg;
  return KO_OK;
}

/* A caller's test of the root bracket: accepts one whose feasible end is
 * above 12.2 m/s (arg: the margin_case, whose calls so far are recorded). */
static size_t enough_calls_at;
static int enough_coarse(double v_in, double v_out, void *arg) {
  const margin_case *c = arg;
  KO_CHECK(v_in < v_out); /* the feasible end first: below this root */
  enough_calls_at = c->calls;
  return v_in > 12.2;
}

static ko_status failing(double v, double *out, void *arg) {
  (void)out;
  ko_ctx *ctx = arg;
  return ko_fail(ctx, KO_ERR_NUMERIC, "no margin at %g m/s", v);
}

static void check_root(margin_case *c, const ko_speed_search *p, double want,
                       double root_atol) {
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_speed_result r;
  KO_CHECK_OK(ko_speed_search_run(p, margin, c, &r, &ctx), &ctx);
  /* the feasible end is below the root, the other end above, within tol */
  KO_CHECK(r.v_m_per_s <= want && r.v_out_m_per_s >= want);
  KO_CHECK(r.v_out_m_per_s - r.v_m_per_s <= p->tol_m_per_s * (1 + 1e-9));
  KO_CHECK(r.width_m_per_s == r.v_out_m_per_s - r.v_m_per_s);
  KO_CHECK_CLOSE(r.root_m_per_s, want, 0, root_atol);
  KO_CHECK(!r.at_bracket);
  KO_CHECK(r.n_evals == c->calls); /* each speed evaluated once */
}

int main(void) {
  const ko_speed_search p = {5.0, 16.0, 1.0, 1e-5, 0.0, NULL};
  /* linear: the interpolated root is exact */
  margin_case lin = {.root = 12.2345678};
  check_root(&lin, &p, lin.root, 1e-12);
  /* 8 scan speeds, then Brent: superlinear on a smooth margin */
  KO_CHECK(lin.calls <= 8 + 6);
  /* nonlinear, and a finer tolerance */
  margin_case cub = {.root = 12.2345678, .cubic = 1};
  ko_speed_search fine = p;
  fine.tol_m_per_s = 1e-8;
  check_root(&cub, &fine, cub.root, 1e-8);
  /* a dip (a spin at 8.3-9.6 m/s, recovered above) wider than the scan
   * step: the search stops at its lower edge, the lowest sign change */
  margin_case dip = {.root = 12.2345678, .dip_lo = 8.3, .dip_hi = 9.6};
  check_root(&dip, &p, dip.dip_lo, 1e-5);
  /* a dip between two scan speeds (9.2-9.8, scanned at 9 and 10) is not seen */
  margin_case narrow = {.root = 12.2345678, .dip_lo = 9.2, .dip_hi = 9.8};
  check_root(&narrow, &p, narrow.root, 1e-5);
  /* positive over the bracket: the high end, flagged */
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_speed_result r;
  margin_case high = {.root = 30.0};
  KO_CHECK_OK(ko_speed_search_run(&p, margin, &high, &r, &ctx), &ctx);
  KO_CHECK(r.at_bracket && r.v_m_per_s == 16.0 && r.root_m_per_s == 16.0);
  KO_CHECK(high.calls == 12 && high.last_v == 16.0); /* 5, 6, ..., 15, 16 */
  /* a step that does not divide the bracket ends on its high end */
  ko_speed_search odd = p;
  odd.step_m_per_s = 3.0;
  margin_case high2 = {.root = 30.0};
  KO_CHECK_OK(ko_speed_search_run(&odd, margin, &high2, &r, &ctx), &ctx);
  KO_CHECK(high2.calls == 5 && high2.last_v == 16.0); /* 5, 8, 11, 14, 16 */
  /* no scan step: the bracket's two ends */
  ko_speed_search two = p;
  two.step_m_per_s = 0;
  margin_case lin2 = {.root = 12.2345678};
  check_root(&lin2, &two, lin2.root, 1e-12);
  /* negative at the low end: infeasible, at the low end */
  margin_case low = {.root = 4.0};
  ko_ctx_init(&ctx);
  KO_CHECK(ko_speed_search_run(&p, margin, &low, &r, &ctx) == KO_ERR_INFEASIBLE);
  KO_CHECK(r.v_m_per_s == 5.0 && low.calls == 1);
  /* a failing callback ends the search with its status and message */
  ko_ctx_init(&ctx);
  KO_CHECK(ko_speed_search_run(&p, failing, &ctx, &r, &ctx) == KO_ERR_NUMERIC);
  KO_CHECK(strstr(ctx.message, "no margin at 5") != NULL);
  /* a scan started from an estimate: above the root (13.7: from 13 down to
   * 12; past the high end: from 16 down), below it (10.5: from 10 up to 13)
   * and on a scan speed (12), the same final bracket as from the low end,
   * with fewer scan speeds */
  margin_case ref = {.root = 12.2345678, .cubic = 1};
  ko_speed_result r0, r1;
  KO_CHECK_OK(ko_speed_search_run(&p, margin, &ref, &r0, &ctx), &ctx);
  const double starts[] = {13.7, 10.5, 12.0, 30.0};
  /* scan speeds not run: 5-11, 5-9, 5-11, and 5-11 less 14-16 from the
   * high end down */
  const size_t saved[] = {7, 5, 7, 4};
  for (int i = 0; i < 4; i++) {
    ko_speed_search est = p;
    est.start_m_per_s = starts[i];
    margin_case c = {.root = 12.2345678, .cubic = 1};
    KO_CHECK_OK(ko_speed_search_run(&est, margin, &c, &r1, &ctx), &ctx);
    KO_CHECK(r1.v_m_per_s == r0.v_m_per_s && r1.v_out_m_per_s == r0.v_out_m_per_s);
    KO_CHECK(r1.root_m_per_s == r0.root_m_per_s);
    KO_CHECK(c.calls + saved[i] == ref.calls);
  }
  /* a caller's test: the search stops at the first bracket it accepts,
   * wider than tol, which holds the root, after fewer evaluations than the
   * search to tol */
  {
    ko_speed_search coarse = p;
    coarse.enough = enough_coarse;
    margin_case c = {.root = 12.2345678, .cubic = 1};
    ko_speed_result rc;
    KO_CHECK_OK(ko_speed_search_run(&coarse, margin, &c, &rc, &ctx), &ctx);
    KO_CHECK(rc.v_m_per_s > 12.2 && rc.width_m_per_s > p.tol_m_per_s);
    KO_CHECK(rc.v_m_per_s < c.root && rc.v_out_m_per_s > c.root);
    KO_CHECK(rc.n_evals == enough_calls_at && rc.n_evals < ref.calls);
    KO_CHECK_CLOSE(rc.root_m_per_s, c.root, 0, rc.width_m_per_s);
  }
  /* from an infeasible start down to an infeasible low end: infeasible */
  margin_case low2 = {.root = 4.0};
  ko_speed_search est = p;
  est.start_m_per_s = 9.5;
  ko_ctx_init(&ctx);
  KO_CHECK(ko_speed_search_run(&est, margin, &low2, &r, &ctx) == KO_ERR_INFEASIBLE);
  KO_CHECK(r.v_m_per_s == 5.0 && low2.calls == 5); /* 9, 8, 7, 6, 5 */
  /* a bad bracket is an input error */
  ko_speed_search bad = p;
  bad.hi_m_per_s = 4.0;
  ko_ctx_init(&ctx);
  KO_CHECK(ko_speed_search_run(&bad, margin, &lin, &r, &ctx) == KO_ERR_INPUT);
  return ko_test_result();
}
