/* The simulation workspace and the time loop: fixed-step RK4 (or Euler) of
 * the equations of motion in eom.c, the maneuver's commands, metrics and
 * history, the run's status from accepted states only (rollover, spin), and
 * the closed-loop corner's continuous edge margin, whose root in the corner
 * speed ko_speed_search_run finds, with the corner's speed switches located
 * inside the step and its entry straight shared by the runs of a search
 * (DESIGN.md 3.8-3.9; docs/dynamics.md 4-5). */
#include <math.h>
#include <string.h>

#include "vehicle/dyn_impl.h"

static ko_status check_vehicle(const ko_vehicle *v, ko_ctx *ctx) {
  if (!(v->mass_kg > 0) || !(v->Iz_kg_m2 > 0))
    return ko_fail(ctx, KO_ERR_INPUT, "vehicle: mass (%g kg) and yaw inertia (%g kg m^2) "
                                      "must be positive", v->mass_kg, v->Iz_kg_m2);
  if (!(v->tire[0].radius_m > 0) || !(v->tire[1].radius_m > 0))
    return ko_fail(ctx, KO_ERR_INPUT, "vehicle: tire radii must be positive");
  if (!(v->axle_inertia_kg_m2 > 0) && !v->paper_mode)
    return ko_fail(ctx, KO_ERR_INPUT, "vehicle: rear axle inertia must be positive "
                                      "(or use paper mode)");
  return KO_OK;
}

static void build_steer_table(ko_sim *s) {
  const ko_steering *st = &s->veh.steering;
  s->has_linkage = 0;
  s->sw_max_rad = st->max_wheel_rad;
  if (!(st->max_wheel_rad > 0)) return;
  for (size_t i = 0; i < KO_STEER_TABLE_N; i++) {
    double sw = -st->max_wheel_rad + 2.0 * st->max_wheel_rad * (double)i /
                                         (double)(KO_STEER_TABLE_N - 1);
    double w[2];
    ko_ctx c;
    ko_ctx_init(&c);
    if (ko_steering_wheel_angles(st, sw, w, &c) != KO_OK) return;
    s->tab_sw[i] = sw;
    s->tab_mean[i] = 0.5 * (w[0] + w[1]);
    if (i > 0 && !(s->tab_mean[i] > s->tab_mean[i - 1])) return;
  }
  s->has_linkage = 1;
}

ko_status ko_sim_create(const ko_vehicle *v, const ko_hub_compliance *chassis, ko_sim **out,
                        ko_ctx *ctx) {
  *out = NULL;
  ko_status st = check_vehicle(v, ctx);
  if (st) return st;
  ko_sim *s = ko_calloc(ctx, 1, sizeof *s);
  if (!s) return KO_ERR_NOMEM;
  s->veh = *v;
  s->chassis = *chassis;
  double xf = 0, xr = 0;
  for (int i = 0; i < 4; i++) {
    s->pos[i][0] = v->hub_xy_m[i][0] - v->cg_xy_m[0];
    s->pos[i][1] = v->hub_xy_m[i][1] - v->cg_xy_m[1];
  }
  xf = 0.5 * (s->pos[0][0] + s->pos[1][0]);
  xr = 0.5 * (s->pos[2][0] + s->pos[3][0]);
  s->wheelbase_m = xf - xr;
  s->max_track_m = fmax(fabs(s->pos[0][1] - s->pos[1][1]), fabs(s->pos[2][1] - s->pos[3][1]));
  if (!(s->wheelbase_m > 0)) {
    ko_free(s);
    return ko_fail(ctx, KO_ERR_INPUT, "vehicle: the front hubs must be ahead of the rear "
                                      "hubs (wheelbase %g m)", xf - xr);
  }
  for (int i = 0; i < 4; i++) s->k_tire[i] = ko_tire_radial_stiffness(&v->tire[i < 2 ? 0 : 1], 0);
  s->k_speed_m_per_s = 0;
  st = ko_load_transfer_create(&s->veh, &s->chassis, s->k_tire, &s->lt, ctx);
  if (st) {
    ko_free(s);
    return st;
  }
  ko_ctx_init(&s->scratch_lt);
  ko_ctx_init(&s->scratch_stage);
  build_steer_table(s);
  if (s->has_linkage) {
    st = ko_fourbar_table_create(&s->veh.steering, &s->fourbar, ctx);
    if (st) {
      ko_sim_destroy(&s);
      return st;
    }
  }
  *out = s;
  return KO_OK;
}

void ko_sim_destroy(ko_sim **sim) {
  if (!sim || !*sim) return;
  ko_load_transfer_destroy(&(*sim)->lt);
  ko_fourbar_table_destroy(&(*sim)->fourbar);
  ko_free((*sim)->entry.snap);
  ko_free(*sim);
  *sim = NULL;
}

ko_status ko_sim_set_chassis(ko_sim *s, const ko_hub_compliance *chassis, ko_ctx *ctx) {
  ko_load_transfer *lt = NULL;
  ko_status st = ko_load_transfer_create(&s->veh, chassis, s->k_tire, &lt, ctx);
  if (st) return st;
  ko_load_transfer_destroy(&s->lt);
  s->lt = lt;
  s->chassis = *chassis;
  s->has_elastic = 0;
  s->chassis_gen++;
  return KO_OK;
}

/* Tire radial stiffness at speed v (speed stiffening), rebuilt when it
 * changed by more than 0.1 m/s since the last update. */
static ko_status update_tires(ko_sim *s, const ko_sim_options *o, double v, int force,
                              ko_ctx *ctx) {
  if (!o->speed_stiffening) v = 0.0;
  v = fabs(v);
  if (!force && fabs(v - s->k_speed_m_per_s) <= 0.1) return KO_OK;
  double k[4];
  int same = 1;
  for (int i = 0; i < 4; i++) {
    k[i] = ko_tire_radial_stiffness(&s->veh.tire[i < 2 ? 0 : 1], v);
    if (k[i] != s->k_tire[i]) same = 0;
  }
  s->k_speed_m_per_s = v;
  if (same) return KO_OK;
  memcpy(s->k_tire, k, sizeof k);
  return ko_load_transfer_set_tires(s->lt, k, ctx);
}

static int finite_state(const double *x) {
  for (int i = 0; i < KO_NSTATE; i++)
    if (!isfinite(x[i])) return 0;
  return 1;
}

static ko_status check_maneuver(const ko_maneuver *m, ko_ctx *ctx) {
  if (!(m->sim.dt_s > 0) || !(m->duration_s > 0))
    return ko_fail(ctx, KO_ERR_INPUT, "maneuver '%s': step (%g s) and duration (%g s) must "
                                      "be positive", m->name, m->sim.dt_s, m->duration_s);
  if (m->duration_s / m->sim.dt_s > KO_MANEUVER_MAX_STEPS)
    return ko_fail(ctx, KO_ERR_INPUT, "maneuver '%s': %g s at %g ms steps is more than the %g "
                   "steps a run may take (docs/limits.md)", m->name, m->duration_s,
                   m->sim.dt_s * 1e3, KO_MANEUVER_MAX_STEPS);
  if ((m->kind == KO_MANEUVER_CORNER || m->kind == KO_MANEUVER_CIRCLE) &&
      !(m->path.radius_m > 0))
    return ko_fail(ctx, KO_ERR_INPUT, "maneuver '%s': radius must be positive", m->name);
  if (m->kind == KO_MANEUVER_SINE && !(m->sine_period_s > 0))
    return ko_fail(ctx, KO_ERR_INPUT, "maneuver '%s': sine period must be positive", m->name);
  return KO_OK;
}

/* One trial stage of RK4 at state xs and time t, its loop started from a
 * (updated).  A rollover of a trial state is no status of the run (the run
 * stops only on a converged, accepted state): its derivative is used as it
 * is.  Other failures go to ctx. */
static ko_status trial_stage(ko_sim *s, const ko_maneuver *m, const ko_sim_options *opt,
                             int paper, double vc, double t, const double *xs, double a[2],
                             double *k, size_t *n_iter, size_t *n_eval, ko_ctx *ctx) {
  ko_command cmd;
  ko_track_pos tp;
  ko_eval ev;
  ko_ctx *local = &s->scratch_stage;
  ko_ctx_clear(local);
  ko_man_command(s, m, vc, t, xs, &cmd, &tp);
  ko_status st = ko_dyn_eval(s, opt, paper, xs, &cmd, a, k, &ev, local);
  *n_iter += (size_t)ev.iterations;
  (*n_eval)++;
  if (st == KO_ERR_ROLLOVER) return KO_OK;
  if (st) return ko_fail(ctx, st, "%s", local->message);
  return KO_OK;
}

/* What the stages of one RK4 step share: the run's inputs, the loop's
 * starting accelerations (a_guess, updated by each stage; stages 2 and 4
 * start from the first stage's accelerations a1 extrapolated with the
 * last step's jerk), the lagged accelerations, and the counters. */
typedef struct rk4_run {
  ko_sim *s;
  const ko_maneuver *m;
  const ko_sim_options *opt;
  int paper;
  double vc;
  double *a_guess;
  const double *a1, *jerk, *a_lag;
  size_t *n_iter, *n_eval;
} rk4_run;

/* xout = x + h (k1 + 2 k2 + 2 k3 + k4) / 6 from time t, with k1 = f(x)
 * given. */
static ko_status rk4_step(const rk4_run *r, double t, double h, const double *x,
                          const double *k1, double *xout, ko_ctx *ctx) {
  double xs[KO_NSTATE], k2[KO_NSTATE], k3[KO_NSTATE], k4[KO_NSTATE], lag_copy[2];
  double *a_stage = r->opt->lag ? lag_copy : r->a_guess;
  ko_status st;
  for (int i = 0; i < KO_NSTATE; i++) xs[i] = x[i] + 0.5 * h * k1[i];
  r->a_guess[0] = r->a1[0] + 0.5 * h * r->jerk[0];
  r->a_guess[1] = r->a1[1] + 0.5 * h * r->jerk[1];
  memcpy(lag_copy, r->a_lag, sizeof lag_copy);
  st = trial_stage(r->s, r->m, r->opt, r->paper, r->vc, t + 0.5 * h, xs, a_stage, k2,
                   r->n_iter, r->n_eval, ctx);
  if (st) return st;
  for (int i = 0; i < KO_NSTATE; i++) xs[i] = x[i] + 0.5 * h * k2[i];
  memcpy(lag_copy, r->a_lag, sizeof lag_copy);
  st = trial_stage(r->s, r->m, r->opt, r->paper, r->vc, t + 0.5 * h, xs, a_stage, k3,
                   r->n_iter, r->n_eval, ctx);
  if (st) return st;
  for (int i = 0; i < KO_NSTATE; i++) xs[i] = x[i] + h * k3[i];
  r->a_guess[0] = r->a1[0] + h * r->jerk[0];
  r->a_guess[1] = r->a1[1] + h * r->jerk[1];
  memcpy(lag_copy, r->a_lag, sizeof lag_copy);
  st = trial_stage(r->s, r->m, r->opt, r->paper, r->vc, t + h, xs, a_stage, k4, r->n_iter,
                   r->n_eval, ctx);
  if (st) return st;
  for (int i = 0; i < KO_NSTATE; i++)
    xout[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  return KO_OK;
}

static double cg_station(const ko_sim *s, const double *x) {
  double xy[2] = {x[KO_S_X], x[KO_S_Y]}, st, off;
  ko_path_geom_project(&s->path, xy, &st, &off);
  return st;
}

/* One RK4 step of the closed-loop corner from (t, x, k1 = f(x)) to t + dt
 * with event location (docs/dynamics.md 4.1): the speed strategy's branch
 * is locked at the one of the step's start, and when the step's end lies
 * past the branch's end station s_e, the time tau where the CG reaches s_e
 * is found by regula falsi (Illinois) on station(RK4(x, tau)) - s_e, the
 * step is split there and finished on the next branch. */
static ko_status rk4_step_events(rk4_run *r, double t, double dt, double *x, const double *k1,
                                 double station0, ko_ctx *ctx) {
  ko_sim *s = r->s;
  double xa[KO_NSTATE], kx[KO_NSTATE], xn[KO_NSTATE], xc[KO_NSTATE], a1[2];
  const double *k = k1;
  int mode = ko_man_speed_mode(r->m, r->vc, station0);
  double tau0 = 0.0, st0 = station0;
  memcpy(xa, x, sizeof xa);
  ko_status st = KO_OK;
  for (int split = 0; split < 4; split++) {
    s->speed_mode = mode;
    double h = dt - tau0;
    st = rk4_step(r, t + tau0, h, xa, k, xn, ctx);
    if (st) break;
    int next;
    double se = ko_man_speed_switch(r->m, r->vc, mode, &next), st1 = cg_station(s, xn);
    if (!(st1 > se) || !(st0 <= se) || !(h > 1e-9 * dt)) break;
    /* the switch lies inside (t + tau0, t + dt]: find it */
    double ta = 0.0, fa = st0 - se, tb = h, fb = st1 - se, tc = h;
    int side = 0;
    memcpy(xc, xn, sizeof xc);
    for (int it = 0; it < 8 && fabs(fb - fa) > 0; it++) {
      tc = tb - fb * (tb - ta) / (fb - fa);
      st = rk4_step(r, t + tau0, tc, xa, k, xc, ctx);
      if (st) break;
      double fc = cg_station(s, xc) - se;
      if (fabs(fc) <= 1e-12) break;
      if ((fc > 0) == (fb > 0)) {
        tb = tc;
        fb = fc;
        if (side == 1) fa *= 0.5;
        side = 1;
      } else {
        ta = tc;
        fa = fc;
        if (side == -1) fb *= 0.5;
        side = -1;
      }
    }
    if (st) break;
    /* accept the part up to the switch and go on with the next branch */
    memcpy(xa, xc, sizeof xa);
    tau0 += tc;
    st0 = se;
    mode = next;
    s->speed_mode = mode;
    st = trial_stage(s, r->m, r->opt, r->paper, r->vc, t + tau0, xa,
                     r->opt->lag ? (double[2]){r->a_lag[0], r->a_lag[1]} : r->a_guess, kx,
                     r->n_iter, r->n_eval, ctx);
    if (st) break;
    a1[0] = r->a_guess[0];
    a1[1] = r->a_guess[1];
    r->a1 = a1;
    k = kx;
  }
  s->speed_mode = KO_SPEED_FROM_STATION;
  if (!st) memcpy(x, xn, sizeof xn);
  return st;
}

/* The edge margin of one sample (docs/dynamics.md 5): the smaller of the
 * CG's distance to the usable track edge, half - |offset|, and the sideslip
 * margin (max_sideslip - |beta|) scaled to metres by the wheelbase (an angle
 * error d beta swings the axles about L d beta across the path). */
static double sample_margin(const ko_sim *s, const ko_maneuver *m, double half,
                            const double *x, const ko_track_pos *tp) {
  double beta = x[KO_S_VX] > 0 ? fabs(atan(x[KO_S_VY] / x[KO_S_VX])) : 0.5 * KO_PI;
  return fmin(half - fabs(tp->offset_m), s->wheelbase_m * (m->max_sideslip_rad - beta));
}

/* The shared corner entry (docs/dynamics.md 4.2).  A step is the same in
 * every run of maneuver m whose reference speed holds hold_m_per_s from its
 * start to its end, i.e. that ends at or before the run's braking point
 * (the event location locks the branch for the whole step). */
static int entry_key_match(const ko_sim *s, const ko_maneuver *m, double hold) {
  ko_maneuver key = *m;
  key.corner_speed_m_per_s = 0.0;
  return s->entry.n > 0 && s->entry.hold_m_per_s == hold &&
         s->entry.chassis_gen == s->chassis_gen && memcmp(&key, &s->entry.key, sizeof key) == 0;
}

static void entry_reset(ko_sim *s, const ko_maneuver *m, double hold) {
  s->entry.key = *m;
  s->entry.key.corner_speed_m_per_s = 0.0;
  s->entry.hold_m_per_s = hold;
  s->entry.chassis_gen = s->chassis_gen;
  s->entry.n = 0;
}

/* Saves the loop state at the top of step rs->n (station station_m). */
static void entry_save(ko_sim *s, const ko_run_state *rs, const ko_metrics *met,
                       double station_m) {
  ko_entry_cache *e = &s->entry;
  if (e->n == e->cap) {
    ko_ctx tmp;
    ko_ctx_init(&tmp);
    void *q = e->snap;
    size_t cap = e->cap ? 2 * e->cap : 64;
    if (ko_grow(&tmp, &q, e->cap, cap, sizeof *e->snap)) return; /* no cache, same answers */
    e->snap = q;
    e->cap = cap;
  }
  ko_entry_snap *sn = &e->snap[e->n++];
  sn->rs = *rs;
  sn->met = *met;
  sn->station_m = station_m;
  sn->loop_rate = s->loop_rate;
  sn->el_guess = s->el_guess;
  sn->k_speed_m_per_s = s->k_speed_m_per_s;
  memcpy(sn->k_tire, s->k_tire, sizeof sn->k_tire);
}

/* Restores the latest snapshot at or before the braking station s_b, if
 * any: 1 when restored. */
static int entry_restore(ko_sim *s, double s_b, ko_run_state *rs, ko_metrics *met,
                         ko_ctx *ctx) {
  const ko_entry_cache *e = &s->entry;
  size_t j = e->n;
  while (j > 0 && !(e->snap[j - 1].station_m <= s_b)) j--;
  if (j == 0) return 0;
  const ko_entry_snap *sn = &e->snap[j - 1];
  if (memcmp(sn->k_tire, s->k_tire, sizeof sn->k_tire) != 0) {
    if (ko_load_transfer_set_tires(s->lt, sn->k_tire, ctx) != KO_OK) return 0;
    memcpy(s->k_tire, sn->k_tire, sizeof s->k_tire);
  }
  s->k_speed_m_per_s = sn->k_speed_m_per_s;
  s->loop_rate = sn->loop_rate;
  s->el_guess = sn->el_guess;
  *rs = sn->rs;
  *met = sn->met;
  return 1;
}

/* The exit gate's station along a corner's path (m): the file's, else 5 m
 * before the path's end. */
static double exit_gate_m(const ko_maneuver *m) {
  return m->gate_out_m > 0 ? m->gate_out_m : ko_corner_path_length(&m->path) - 5.0;
}

/* One run.  vc: corner speed (closed loop).  stop_below_bound: end the run
 * once its edge margin is below -KO_MARGIN_STOP_M (search probes). */
static ko_status run_once(ko_sim *s, const ko_maneuver *m, double vc, int stop_below_bound,
                          ko_metrics *met, ko_history *hist, ko_ctx *ctx) {
  ko_sim_options opt = m->sim;
  const int paper = opt.paper_mode < 0 ? s->veh.paper_mode : opt.paper_mode;
  const double dt = opt.dt_s, rw = s->veh.tire[1].radius_m;
  ko_run_state rs;
  memset(&rs, 0, sizeof rs);
  ko_met_begin(met, &rs.acc, m);
  ko_path_geom_init(&s->path, &m->path);
  s->speed_mode = KO_SPEED_FROM_STATION;
  ko_status st = check_maneuver(m, ctx);
  if (st) {
    met->status = st;
    return st;
  }
  double k1[KO_NSTATE];
  rs.x[KO_S_VX] = m->speed0_m_per_s;
  rs.x[KO_S_OMEGA] = m->speed0_m_per_s / rw;
  /* rs.a_guess starts each fixed-point loop; stages 2 and 4 start from the
   * first stage's accelerations extrapolated with the last step's rs.jerk */
  const size_t N = (size_t)ceil(m->duration_s / dt - 1e-9);
  const int closed = m->kind == KO_MANEUVER_CORNER;
  double margin = m->edge_margin_m >= 0 ? m->edge_margin_m : 0.5 * s->max_track_m;
  double half = 0.5 * m->path.track_width_m - margin;
  double s_in = m->gate_in_m;
  double s_out = exit_gate_m(m);
  double t_out = NAN;
  rs.t_in = NAN;
  rs.prev_station = -INFINITY;
  rs.edge = rs.prev_margin = INFINITY; /* min margin before this sample */
  ko_command cmd;
  ko_track_pos tp;
  ko_eval ev;
  st = update_tires(s, &opt, rs.x[KO_S_VX], 1, ctx);
  s->loop_rate = 0.5; /* until measured: stop when the last change is within tol */
  memset(&s->el_guess, 0, sizeof s->el_guess); /* the elastic loop's first guess */
  /* the shared entry: resume from the latest saved state before this run's
   * braking point, and save further states up to it */
  const int share = closed && !hist && !st && opt.event_location &&
                    opt.integrator == KO_INTEGRATOR_RK4;
  const double hold = fmax(m->speed0_m_per_s, vc);
  int next_mode;
  const double s_b = ko_man_speed_switch(m, vc, KO_SPEED_HOLD, &next_mode);
  int saving = share;
  if (share) {
    if (!entry_key_match(s, m, hold)) entry_reset(s, m, hold);
    else if (entry_restore(s, s_b, &rs, met, ctx))
      saving = s->entry.snap[s->entry.n - 1].rs.n == rs.n;
  }
  for (; !st; rs.n++) {
    const double t = (double)rs.n * dt;
    if (saving && rs.n % KO_ENTRY_EVERY == 0 &&
        (s->entry.n == 0 || s->entry.snap[s->entry.n - 1].rs.n < rs.n)) {
      double st_now = cg_station(s, rs.x);
      if (st_now <= s_b) entry_save(s, &rs, met, st_now);
      else saving = 0;
    }
    st = update_tires(s, &opt, rs.x[KO_S_VX], 0, ctx);
    if (st) break;
    ko_man_command(s, m, vc, t, rs.x, &cmd, &tp);
    double lag_copy[2] = {rs.a_lag[0], rs.a_lag[1]};
    st = ko_dyn_eval(s, &opt, paper, rs.x, &cmd, opt.lag ? lag_copy : rs.a_guess, k1, &ev, ctx);
    rs.n_iter += (size_t)ev.iterations;
    rs.n_eval++;
    if (st && st != KO_ERR_ROLLOVER) break;
    int phase = ko_man_phase_of(m, t, &tp);
    ko_met_sample(met, &rs.acc, m, phase, t, (st || rs.n >= N) ? 0.0 : dt, rs.x, &ev, &tp);
    if (hist) {
      ko_status hs = ko_hist_append(hist, t, rs.x, &cmd, &ev, &tp, ctx);
      if (hs) {
        st = hs;
        break;
      }
    }
    if (st) break; /* rollover */
    rs.a_lag[0] = ev.ax;
    rs.a_lag[1] = ev.ay;
    if (rs.have_prev) {
      rs.jerk[0] = (ev.ax - rs.a1_prev[0]) / dt;
      rs.jerk[1] = (ev.ay - rs.a1_prev[1]) / dt;
    }
    rs.a1_prev[0] = ev.ax;
    rs.a1_prev[1] = ev.ay;
    rs.have_prev = 1;
    if (closed) {
      /* the margin counts the samples before the exit gate and, at the
       * crossing, the margin interpolated to the gate, so that it does not
       * jump when the crossing moves from one step to the next */
      double mg = sample_margin(s, m, half, rs.x, &tp);
      if (rs.prev_station < s_in && tp.station_m >= s_in && isfinite(rs.prev_station))
        rs.t_in = t - dt * (tp.station_m - s_in) / (tp.station_m - rs.prev_station);
      if (rs.prev_station < s_out && tp.station_m >= s_out && isfinite(rs.prev_station)) {
        double f = (s_out - rs.prev_station) / (tp.station_m - rs.prev_station);
        t_out = t - dt * (1.0 - f);
        rs.edge = fmin(rs.edge, rs.prev_margin + f * (mg - rs.prev_margin));
        break;
      }
      rs.edge = fmin(rs.edge, mg);
      rs.prev_margin = mg;
      rs.prev_station = tp.station_m;
      if (stop_below_bound && rs.edge < -KO_MARGIN_STOP_M) break;
    }
    if ((m->kind == KO_MANEUVER_TABLE || m->kind == KO_MANEUVER_SINE) &&
        met->max_sideslip_rad > m->max_sideslip_rad) {
      st = ko_fail(ctx, KO_ERR_SPIN, "maneuver '%s': the kart spins at t = %.3f s (body slip "
                   "angle %.2f deg, past the %.2f deg limit)", m->name, t,
                   met->max_sideslip_rad / KO_DEG, m->max_sideslip_rad / KO_DEG);
      break;
    }
    if (m->kind == KO_MANEUVER_CIRCLE && (fabs(tp.offset_m) > m->circle_max_offset_m ||
                                          met->max_sideslip_rad > m->max_sideslip_rad))
      break; /* off the circle, or spinning: the limit is behind */
    if (rs.n >= N) break;
    if (opt.integrator == KO_INTEGRATOR_EULER) {
      for (int i = 0; i < KO_NSTATE; i++) rs.x[i] += dt * k1[i];
    } else {
      rk4_run r = {.s = s, .m = m, .opt = &opt, .paper = paper, .vc = vc,
                   .a_guess = rs.a_guess, .a1 = rs.a1_prev, .jerk = rs.jerk,
                   .a_lag = rs.a_lag, .n_iter = &rs.n_iter, .n_eval = &rs.n_eval};
      if (closed && opt.event_location)
        st = rk4_step_events(&r, t, dt, rs.x, k1, tp.station_m, ctx);
      else
        st = rk4_step(&r, t, dt, rs.x, k1, rs.x, ctx);
      if (st) break;
    }
    if (!finite_state(rs.x)) {
      st = ko_fail(ctx, KO_ERR_NUMERIC, "maneuver '%s': non-finite state at t = %g s",
                   m->name, t + dt);
      break;
    }
  }
  if (st == KO_ERR_ROLLOVER)
    ko_fail(ctx, st, "maneuver '%s': the kart rolls over at t = %.3f s (two wheels or fewer "
                     "on the ground)", m->name, met->t_end_s);
  met->n_steps = rs.n;
  met->status = st;
  if (closed) {
    met->corner_time_s = (isfinite(rs.t_in) && isfinite(t_out)) ? t_out - rs.t_in : NAN;
    /* not at the exit gate in time: the distance still to go */
    if (!isfinite(t_out) && st == KO_OK)
      rs.edge = fmin(rs.edge, (isfinite(rs.prev_station) ? rs.prev_station : 0.0) - s_out);
    if (st) rs.edge = -KO_MARGIN_STOP_M; /* rollover, or a failed step */
    met->edge_margin_m = fmax(rs.edge, -KO_MARGIN_STOP_M);
    met->inside_track = st == KO_OK && isfinite(t_out) && rs.edge >= 0;
  }
  /* a corner that ends at its time limit short of the exit gate */
  met->time_limit_reached = closed && st == KO_OK && !isfinite(t_out) && rs.n >= N;
  ko_met_end(met, &rs.acc, m);
  met->mean_loop_iterations = rs.n_eval ? (double)rs.n_iter / (double)rs.n_eval : 0.0;
  return st;
}

ko_status ko_sim_run_corner_at(ko_sim *s, const ko_maneuver *m, double vc, ko_metrics *met,
                               ko_history *hist, ko_ctx *ctx) {
  ko_status st = run_once(s, m, vc, 0, met, hist, ctx);
  met->corner_speed_m_per_s = vc;
  met->corner_speed_limit_m_per_s = NAN;
  met->n_runs = 1;
  return st;
}

/* The corner runs of a speed search: each probe's metrics are kept, so that
 * the answer, the feasible end of the final bracket, needs no second run. */
/* Root searches at most: the first, and each one below a spin that the
 * time minimisation met under the limit. */
#define KO_SPEED_PASSES_MAX 4

typedef struct search_probe {
  double v_m_per_s;
  ko_metrics met;
} search_probe;

typedef struct corner_search {
  ko_sim *s;
  const ko_maneuver *m;
  ko_metrics *met;      /* the last probe's metrics (the caller's *met) */
  ko_history *hist;     /* the last probe's history, or NULL */
  ko_ctx *ctx;          /* the caller's: a probe's failure */
  search_probe *probes; /* every probe, in order (owned) */
  size_t n, cap;
} corner_search;

static const search_probe *probe_at(const corner_search *cs, double v);

/* One probe: the corner at speed v, stopped below the margin bound; a speed
 * already run returns its kept metrics. */
static ko_status corner_margin(double v, double *margin_m, void *arg) {
  corner_search *cs = arg;
  const search_probe *kept = probe_at(cs, v);
  if (kept) {
    *cs->met = kept->met;
    *margin_m = kept->met.edge_margin_m;
    return KO_OK;
  }
  if (cs->n == cs->cap) {
    void *q = cs->probes;
    size_t cap = cs->cap ? 2 * cs->cap : 32;
    ko_status st = ko_grow(cs->ctx, &q, cs->cap, cap, sizeof *cs->probes);
    if (st) return st;
    cs->probes = q;
    cs->cap = cap;
  }
  ko_ctx local;
  ko_ctx_init(&local);
  if (cs->hist) cs->hist->n_rows = 0;
  ko_status st = run_once(cs->s, cs->m, v, 1, cs->met, cs->hist, &local);
  if (st && st != KO_ERR_ROLLOVER)
    return ko_fail(cs->ctx, st, "corner speed %.3f m/s: %s", v, local.message);
  cs->probes[cs->n].v_m_per_s = v;
  cs->probes[cs->n++].met = *cs->met;
  *margin_m = cs->met->edge_margin_m;
  return KO_OK;
}

static const search_probe *probe_at(const corner_search *cs, double v) {
  for (size_t i = cs->n; i-- > 0;)
    if (cs->probes[i].v_m_per_s == v) return &cs->probes[i];
  return NULL;
}

/* A probe that stayed inside the limits and crossed both gates. */
static int feasible(const ko_metrics *met) {
  return met->status == KO_OK && met->inside_track && met->edge_margin_m > 0 &&
         isfinite(met->corner_time_s);
}

/* One probe of the time minimisation: its corner time, NaN when infeasible. */
static ko_status corner_time_at(double v, double *time_s, void *arg) {
  corner_search *cs = arg;
  double margin;
  ko_status st = corner_margin(v, &margin, arg);
  if (st) return st;
  *time_s = feasible(cs->met) ? cs->met->corner_time_s : NAN;
  return KO_OK;
}

/* Whether the root bracket [v_in, v_out] of the speed limit is as precise as
 * the corner time needs (docs/dynamics.md 5): a feasible probe below v_in is
 * faster than the run at v_in and than the run at v_out (so than the time
 * interpolated to the root between them).  The smallest known time is then
 * a probe below v_in, and the time minimisation starts from the bracket and
 * values a narrower root bracket would give it, so long as T does not fall
 * again between v_in and the limit. */
static int root_enough(double v_in, double v_out, void *arg) {
  const corner_search *cs = arg;
  const search_probe *in = probe_at(cs, v_in), *out = probe_at(cs, v_out);
  if (!in || !feasible(&in->met)) return 0;
  double best = INFINITY;
  for (size_t i = 0; i < cs->n; i++)
    if (cs->probes[i].v_m_per_s < v_in && feasible(&cs->probes[i].met))
      best = fmin(best, cs->probes[i].met.corner_time_s);
  return best < in->met.corner_time_s &&
         (!out || !isfinite(out->met.corner_time_s) || best < out->met.corner_time_s);
}

/* The friction estimate of the corner speed limit (docs/dynamics.md 5): the
 * speed at which the arc's centripetal force m v^2 / R equals the sum of
 * the four tires' peak lateral forces (slip angles 0.25-30 deg at 0.25 deg,
 * no longitudinal slip) at their static loads, the axle loads shared equally
 * between the axle's two wheels.  A point mass on the centre line: the load
 * transfer lowers the sum (a tire's peak force grows less than its load),
 * the sideslip limit may bind first.  Read from the vehicle data alone, so
 * that it is the same in every run of a candidate and on a resumed run. */
static double friction_speed(const ko_sim *s, const ko_maneuver *m) {
  const double xf = 0.5 * (s->pos[0][0] + s->pos[1][0]);
  const double xr = 0.5 * (s->pos[2][0] + s->pos[3][0]);
  const double W = s->veh.mass_kg * KO_G_M_PER_S2;
  double F = 0.0;
  for (int i = 0; i < KO_NWHEELS; i++) {
    const double Fz = 0.5 * W * (i < 2 ? -xr : xf) / (xf - xr);
    double peak = 0.0, fx, fy;
    for (int k = 1; k <= 120; k++) {
      ko_tire_forces(&s->veh.tire[i < 2 ? 0 : 1], Fz, 0.25 * k * KO_DEG, 0.0, &fx, &fy);
      peak = fmax(peak, fabs(fy));
    }
    F += peak;
  }
  const double v = sqrt(F * m->path.radius_m / s->veh.mass_kg);
  return isfinite(v) ? v : 0.0;
}

/* The time-optimal corner speed below the limit (docs/dynamics.md 5): the
 * known values are the feasible probes below the limit v_lim, in speed
 * order, and the limit itself with the time t_lim; Brent's minimiser refines
 * around the smallest.  *best: the probe at the answer (NULL: the limit). */
static ko_status time_optimal(corner_search *cs, double v_lim, double t_lim, double tol,
                              ko_speed_min_result *r, const search_probe **best) {
  *best = NULL;
  void *va = NULL, *ta = NULL;
  ko_status st = ko_grow(cs->ctx, &va, 0, cs->n + 1, sizeof(double));
  if (!st) st = ko_grow(cs->ctx, &ta, 0, cs->n + 1, sizeof(double));
  double *v = va, *t = ta;
  size_t n = 0;
  for (size_t i = 0; !st && i < cs->n; i++) {
    const search_probe *p = &cs->probes[i];
    if (!(p->v_m_per_s < v_lim) || !feasible(&p->met)) continue;
    size_t j = n++; /* insertion in speed order */
    for (; j > 0 && v[j - 1] > p->v_m_per_s; j--) {
      v[j] = v[j - 1];
      t[j] = t[j - 1];
    }
    v[j] = p->v_m_per_s;
    t[j] = p->met.corner_time_s;
  }
  if (!st) {
    v[n] = v_lim;
    t[n++] = t_lim;
    const ko_speed_min p = {v, t, n, tol};
    st = ko_speed_min_run(&p, corner_time_at, cs, r, cs->ctx);
  }
  ko_free(v);
  ko_free(t);
  if (!st && !r->at_limit && !(*best = probe_at(cs, r->v_m_per_s)))
    st = ko_fail(cs->ctx, KO_ERR_NUMERIC, "the time-optimal corner speed %.7g m/s was not "
                 "simulated", r->v_m_per_s);
  return st;
}

/* Probes the scan step below the answer v at spacing step / 4 wherever the
 * known probes leave a wider gap, from v down to v - step (not below lo),
 * and stops at the first that leaves the limits: a spin there means the
 * answer lies in a feasible window above it (docs/dynamics.md 5).  With
 * to_end, a stretch down to v - step no longer than step / 4 needs no probe
 * (without, the last probe may lie up to step / 4 below v - step). */
static ko_status check_below(corner_search *cs, double v, double step, double lo, int to_end) {
  const double h = 0.25 * step, end = fmax(v - step, lo);
  while (v > end && !(to_end && v - end <= h)) {
    double below = -INFINITY;
    const search_probe *pb = NULL;
    for (size_t i = 0; i < cs->n; i++)
      if (cs->probes[i].v_m_per_s < v && cs->probes[i].v_m_per_s > below) {
        below = cs->probes[i].v_m_per_s;
        pb = &cs->probes[i];
      }
    if (pb && !(pb->met.edge_margin_m > 0)) return KO_OK;
    if (v - below <= h) {
      v = below;
      continue;
    }
    double margin;
    v -= h;
    ko_status st = corner_margin(v, &margin, cs);
    if (st || !(margin > 0)) return st;
  }
  return KO_OK;
}

ko_status ko_sim_run(ko_sim *s, const ko_maneuver *m, ko_metrics *met, ko_history *hist,
                     ko_ctx *ctx) {
  if (m->kind != KO_MANEUVER_CORNER) {
    ko_status st = run_once(s, m, 0.0, 0, met, hist, ctx);
    met->n_runs = 1;
    return st;
  }
  if (m->corner_speed_m_per_s > 0)
    return ko_sim_run_corner_at(s, m, m->corner_speed_m_per_s, met, hist, ctx);
  const ko_bracket_fn enough = m->sim.slow_search ? NULL : root_enough;
  const ko_speed_search p = {m->speed_lo_m_per_s, m->speed_hi_m_per_s, m->speed_step_m_per_s,
                             m->speed_tol_m_per_s,
                             m->sim.slow_search ? 0.0 : friction_speed(s, m), enough};
  if (!(p.lo_m_per_s > 0) || !(p.hi_m_per_s > p.lo_m_per_s) || !(p.tol_m_per_s > 0) ||
      !(m->speed_min_tol_m_per_s > 0))
    return met->status = ko_fail(ctx, KO_ERR_INPUT, "maneuver '%s': the corner-speed bracket "
                                 "must be 0 < low < high and the tolerances positive", m->name);
  corner_search cs = {.s = s, .m = m, .met = met, .hist = hist, .ctx = ctx};
  ko_speed_result r;
  ko_speed_min_result tr = {0};
  ko_status st = ko_speed_search_run(&p, corner_margin, &cs, &r, ctx);
  double t_root = NAN, v_ans = NAN;
  int at_limit = 1;
  /* the limit is the lowest sign change any probe has seen: a probe of the
   * time minimisation below the limit that left the limits (a spin between
   * two scan speeds) starts the root search again in the bracket below it */
  for (int pass = 0; !st && pass < KO_SPEED_PASSES_MAX; pass++) {
    /* the corner time at the limit interpolated to the root between the
     * final bracket's ends (both within tol of it) */
    const search_probe *ok = probe_at(&cs, r.v_m_per_s), *out = probe_at(&cs, r.v_out_m_per_s);
    if (!ok) {
      st = ko_fail(ctx, KO_ERR_NUMERIC, "maneuver '%s': the search's answer %.7g m/s was not "
                   "simulated", m->name, r.v_m_per_s);
      break;
    }
    t_root = ok->met.corner_time_s;
    if (out && isfinite(out->met.corner_time_s))
      t_root += r.root_weight * (out->met.corner_time_s - t_root);
    v_ans = r.v_m_per_s;
    at_limit = 1;
    if (!isfinite(t_root)) break; /* no corner time at the limit: nothing to minimise */
    const search_probe *best = NULL;
    st = time_optimal(&cs, r.root_m_per_s, t_root, m->speed_min_tol_m_per_s, &tr, &best);
    /* the time rising from the lowest probe, above the low end (the scan
     * started higher): the scan step below it, while it stays inside */
    const double step = p.step_m_per_s > 0 ? p.step_m_per_s : p.hi_m_per_s - p.lo_m_per_s;
    while (!st && tr.at_low && tr.v_m_per_s > p.lo_m_per_s) {
      double mg;
      st = corner_margin(fmax(tr.v_m_per_s - step, p.lo_m_per_s), &mg, &cs);
      if (st || !feasible(cs.met)) break;
      st = time_optimal(&cs, r.root_m_per_s, t_root, m->speed_min_tol_m_per_s, &tr, &best);
    }
    if (st) break;
    if (best) {
      v_ans = best->v_m_per_s;
      at_limit = 0;
    }
    st = check_below(&cs, v_ans, m->speed_step_m_per_s, m->speed_lo_m_per_s,
                     !m->sim.slow_search);
    if (st) break;
    double v_bad = INFINITY, v_ok = -INFINITY;
    for (size_t i = 0; i < cs.n; i++)
      if (cs.probes[i].v_m_per_s < r.root_m_per_s && !(cs.probes[i].met.edge_margin_m > 0))
        v_bad = fmin(v_bad, cs.probes[i].v_m_per_s);
    if (!isfinite(v_bad)) break;
    for (size_t i = 0; i < cs.n; i++)
      if (cs.probes[i].v_m_per_s < v_bad && cs.probes[i].met.edge_margin_m > 0)
        v_ok = fmax(v_ok, cs.probes[i].v_m_per_s);
    /* no feasible probe below the spin (the scan started above it): the
     * scan speeds below it, downwards */
    if (!(v_bad > p.lo_m_per_s)) {
      st = KO_ERR_INFEASIBLE;
      r.v_m_per_s = p.lo_m_per_s;
      break;
    }
    const ko_speed_search below =
        isfinite(v_ok) ? (ko_speed_search){v_ok, v_bad, 0.0, p.tol_m_per_s, 0.0, enough}
                       : (ko_speed_search){p.lo_m_per_s, v_bad, p.step_m_per_s, p.tol_m_per_s,
                                           v_bad, enough};
    st = ko_speed_search_run(&below, corner_margin, &cs, &r, ctx);
  }
  size_t extra = 0; /* the history's run */
  const search_probe *crawl = probe_at(&cs, m->speed_lo_m_per_s);
  if (!st) {
    /* the answer's kept metrics (the limit: the bracket's feasible end);
     * for a history, one more run unless it was the last probe */
    const search_probe *ans = probe_at(&cs, v_ans);
    if (ans != &cs.probes[cs.n - 1]) {
      *met = ans->met;
      if (hist) {
        hist->n_rows = 0;
        st = run_once(s, m, ans->v_m_per_s, 0, met, hist, ctx);
        extra = 1;
      }
    }
  } else if (st == KO_ERR_INFEASIBLE && crawl && crawl->met.time_limit_reached) {
    /* the lowest speed crawls: its run ended at the time limit, short of
     * the exit gate; this says so in place of the search's margin message */
    ko_ctx_clear(ctx);
    ko_fail(ctx, st, "maneuver '%s': at the lowest corner speed %.3g m/s the kart does not "
                     "reach the exit gate (%g m along the path) within the time limit of %g s "
                     "(time_limit_s, at most %g s): it stopped after %zu steps",
            m->name, m->speed_lo_m_per_s, exit_gate_m(m), m->duration_s,
            KO_MANEUVER_MAX_TIME_S, crawl->met.n_steps);
  } else if (st == KO_ERR_INFEASIBLE) {
    ko_fail(ctx, st, "maneuver '%s': the kart does not stay inside the track even at the "
                     "lowest corner speed %.2f m/s", m->name, m->speed_lo_m_per_s);
  }
  ko_free(cs.probes);
  met->n_runs = cs.n + extra;
  met->corner_speed_limit_m_per_s = st == KO_ERR_INFEASIBLE ? r.v_m_per_s : r.root_m_per_s;
  met->corner_speed_limit_bracket_m_per_s = st ? NAN : r.width_m_per_s;
  met->corner_speed_m_per_s = at_limit ? met->corner_speed_limit_m_per_s : tr.v_m_per_s;
  if (!st) met->corner_time_s = at_limit ? t_root : tr.t_s;
  met->corner_speed_at_bracket = r.at_bracket;
  met->corner_speed_at_limit = !st && at_limit;
  if (st) met->status = st;
  return st;
}
