/* The closed-loop corner's speed search on the reference kart
 * (frames/paper-kart.yaml, objectives/maneuvers/corner.yaml): the speed
 * limit, the root of the continuous edge margin, against a fine bisection on
 * feasibility (1e-6 m/s), to the search tolerance, and the margin changes
 * sign there; the corner time, the shortest over the feasible speeds, against
 * a scan of T(v) below the limit (coarse over 0.1 m/s, fine around the
 * answer), to 1e-5 s; and the corner time is a smooth function of the hub
 * compliance (21 scales from 1/4 to 4: no step larger than three times
 * either of its neighbours), and the same within 1e-5 s from the scan that
 * starts at the bracket's low end and refines the limit to the tolerance
 * (ko_sim_options.slow_search), whose limit lies in the default search's
 * coarser bracket. */
// ctest-labels: slow
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "io/io.h"
#include "test_util.h"
#include "vehicle/vehicle.h"

static int inside_at(ko_sim *sim, const ko_maneuver *m, double v, double *margin) {
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_metrics met;
  ko_sim_run_corner_at(sim, m, v, &met, NULL, &ctx);
  *margin = met.edge_margin_m;
  return met.inside_track;
}

/* The corner time at v; +inf where the run leaves the limits. */
static double time_at(ko_sim *sim, const ko_maneuver *m, double v) {
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_metrics met;
  ko_sim_run_corner_at(sim, m, v, &met, NULL, &ctx);
  return met.inside_track && met.edge_margin_m > 0 ? met.corner_time_s : INFINITY;
}

/* No scanned speed below the limit beats the answer by more than 1e-5 s. */
static void check_scan(ko_sim *sim, const ko_maneuver *m, const ko_metrics *met, double lo,
                       double hi, double step) {
  double best = INFINITY, v_best = NAN;
  for (double v = lo; v < hi; v += step) {
    double t = time_at(sim, m, v);
    if (t < best) best = t, v_best = v;
  }
  fprintf(stderr, "scan %.5f-%.5f m/s step %g: best %.7f s at %.6f m/s; answer %.7f s at "
          "%.6f m/s\n", lo, hi, step, best, v_best, met->corner_time_s,
          met->corner_speed_m_per_s);
  KO_CHECK(met->corner_time_s <= best + 1e-5);
}

static void test_against_bisection(ko_sim *sim, const ko_maneuver *m) {
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_metrics met;
  ko_history h = {0};
  KO_CHECK_OK(ko_sim_run(sim, m, &met, &h, &ctx), &ctx);
  /* fine bisection on feasibility, from the scan step that holds the root */
  double lo = m->speed_lo_m_per_s, hi, mg, v_lim = met.corner_speed_limit_m_per_s;
  while (lo + m->speed_step_m_per_s < v_lim) lo += m->speed_step_m_per_s;
  hi = lo + m->speed_step_m_per_s;
  KO_CHECK(inside_at(sim, m, lo, &mg) && !inside_at(sim, m, hi, &mg));
  while (hi - lo > 1e-6) {
    double mid = 0.5 * (lo + hi);
    if (inside_at(sim, m, mid, &mg)) lo = mid; else hi = mid;
  }
  /* the scan from low (slow_search) refines the root to tol; the default
   * search stops at the first bracket whose feasible end is slower than a
   * feasible probe below it, and the fine root lies in that bracket */
  ko_maneuver ms = *m;
  ms.sim.slow_search = 1;
  ko_metrics mets;
  KO_CHECK_OK(ko_sim_run(sim, &ms, &mets, NULL, &ctx), &ctx);
  const double w = met.corner_speed_limit_bracket_m_per_s, v_fine = mets.corner_speed_limit_m_per_s;
  fprintf(stderr, "limit %.7f m/s in a bracket of %.3g m/s (from low: %.7f m/s, %.3g m/s), "
          "bisection %.7f m/s; time-optimal %.7f m/s, %.7f s (%zu runs; from low %zu)\n", v_lim,
          w, v_fine, mets.corner_speed_limit_bracket_m_per_s, 0.5 * (lo + hi),
          met.corner_speed_m_per_s, met.corner_time_s, met.n_runs, mets.n_runs);
  KO_CHECK(w > m->speed_tol_m_per_s && w < m->speed_step_m_per_s);
  KO_CHECK(mets.corner_speed_limit_bracket_m_per_s <= m->speed_tol_m_per_s * (1 + 1e-9));
  KO_CHECK_CLOSE(v_fine, 0.5 * (lo + hi), 0, m->speed_tol_m_per_s + 1e-6);
  KO_CHECK_CLOSE(v_lim, v_fine, 0, w);
  KO_CHECK(mets.corner_time_s == met.corner_time_s && met.n_runs < mets.n_runs);
  /* the margin changes sign across the limit */
  double m_lo, m_hi;
  inside_at(sim, m, v_fine - 2 * m->speed_tol_m_per_s, &m_lo);
  inside_at(sim, m, v_fine + 2 * m->speed_tol_m_per_s, &m_hi);
  KO_CHECK(m_lo > 0 && m_hi < 0);
  /* the reported run is the time-optimal one, inside the limits, and its
   * time is the scan's shortest to 1e-5 s */
  KO_CHECK(met.inside_track && met.edge_margin_m > 0 && met.corner_speed_m_per_s <= v_lim);
  KO_CHECK(!met.corner_speed_at_limit);
  check_scan(sim, m, &met, v_lim - 0.1, v_lim, 2e-3);
  check_scan(sim, m, &met, met.corner_speed_m_per_s - 2e-4,
             fmin(met.corner_speed_m_per_s + 2e-4, v_lim), 1e-5);
  /* the history is the answer's run: every sample inside, gate reached */
  KO_CHECK(h.n_rows > 100);
  double last_station = h.data[(h.n_rows - 1) * KO_H_NCOLS + KO_H_STATION];
  KO_CHECK(last_station >= m->gate_out_m);
  ko_history_free(&h);
}

static void test_smooth_in_compliance(ko_sim *sim, const ko_maneuver *m0,
                                      const ko_hub_compliance *hc0) {
  ko_maneuver m = *m0;
  m.sim.dt_s = 4e-3; /* the smoke problems' step: smoothness, not accuracy */
  double T[21];
  for (int i = 0; i < 21; i++) {
    double sc = pow(4.0, (i - 10) / 10.0);
    ko_hub_compliance hc = *hc0;
    for (int a = 0; a < 4; a++)
      for (int b = 0; b < 4; b++) hc.C_m_per_N[a][b] *= sc;
    ko_ctx ctx;
    ko_ctx_init(&ctx);
    KO_CHECK_OK(ko_sim_set_chassis(sim, &hc, &ctx), &ctx);
    ko_metrics met;
    KO_CHECK_OK(ko_sim_run(sim, &m, &met, NULL, &ctx), &ctx);
    T[i] = met.corner_time_s;
    /* the scan from low (slow_search): the same corner time, also where a
     * feasible window above a spin sends the search back below it */
    ko_maneuver ms = m;
    ms.sim.slow_search = 1;
    ko_metrics mets;
    KO_CHECK_OK(ko_sim_run(sim, &ms, &mets, NULL, &ctx), &ctx);
    KO_CHECK_CLOSE(T[i], mets.corner_time_s, 0, 1e-5);
    KO_CHECK_CLOSE(met.corner_speed_limit_m_per_s, mets.corner_speed_limit_m_per_s, 0,
                   met.corner_speed_limit_bracket_m_per_s);
    fprintf(stderr, "compliance x %.4f: %.7f m/s (limit %.7f), %.7f s, %zu runs (from low: "
            "%.7f s, %zu runs)\n", sc, met.corner_speed_m_per_s, met.corner_speed_limit_m_per_s,
            T[i], met.n_runs, mets.corner_time_s, mets.n_runs);
  }
  /* no step larger than three times either neighbouring step (a single
   * jump of the limit, as to a feasible window above a spin, fails this) */
  for (int i = 1; i < 19; i++) {
    double d = fabs(T[i + 1] - T[i]);
    double nb = fmin(fabs(T[i] - T[i - 1]), fabs(T[i + 2] - T[i + 1]));
    KO_CHECK(isfinite(d) && d <= 3.0 * nb);
  }
}

int main(void) {
  char frame_path[1024], man_path[1024];
  ko_test_path("frames/paper-kart.yaml", frame_path, sizeof frame_path);
  ko_test_path("objectives/maneuvers/corner.yaml", man_path, sizeof man_path);
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_frame *f = NULL;
  ko_vehicle veh;
  ko_hub_compliance hc;
  ko_sim *sim = NULL;
  ko_maneuver m;
  KO_CHECK_OK(ko_io_read_maneuver(man_path, &m, &ctx), &ctx);
  KO_CHECK_OK(ko_io_read_frame(frame_path, &f, &ctx), &ctx);
  if (f) KO_CHECK_OK(ko_io_read_vehicle(frame_path, f, &veh, &ctx), &ctx);
  if (f) KO_CHECK_OK(ko_fem_condense(f, &hc, &ctx), &ctx);
  if (!ctx.status) KO_CHECK_OK(ko_sim_create(&veh, &hc, &sim, &ctx), &ctx);
  if (sim) {
    test_against_bisection(sim, &m);
    test_smooth_in_compliance(sim, &m, &hc);
  }
  ko_sim_destroy(&sim);
  ko_frame_destroy(&f);
  return ko_test_result();
}
