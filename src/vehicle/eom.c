/* Planar 3-DOF equations of motion of the kart with the rear axle's spin
 * (DESIGN.md 3.8, paper eq. 1), the steering command to the front wheels,
 * and the algebraic loop between accelerations and elastic load transfer.
 * Equations and sources: docs/dynamics.md sections 1-3. */
/* ko_atan's selects are if-converted, and its loop vectorised, only
 * without trapping-math, a flag that changes no value (src/vehicle/tire.c) */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-trapping-math")
#endif
#include <math.h>
#include <string.h>

#include "core/elementary.h"
#include "vehicle/dyn_impl.h"

void ko_sim_options_default(ko_sim_options *o) {
  memset(o, 0, sizeof *o);
  o->dt_s = 1e-3;
  o->integrator = KO_INTEGRATOR_RK4;
  o->lag = 0;
  o->loop_tol_m_per_s2 = 1e-5;
  o->loop_max_iter = 50;
  o->paper_mode = -1;
  o->speed_gain_per_s = 4.0;
  o->steer_model = KO_STEER_LINKAGE;
  o->speed_stiffening = 1;
  o->min_speed_m_per_s = 1.0;
  o->slip_limit = 0.08;
  o->event_location = 1;
}

/* Smooth sign, |x| >> x0: sign(x); keeps RK4 smooth through zero. */
static double smooth_sign(double x, double x0) { return x / sqrt(x * x + x0 * x0); }

/* Modulation factor of the driver (docs/dynamics.md 2): 1 for |kappa| up to
 * half the limit, falling linearly to 0 at the limit, on the side where the
 * torque pushes the slip (sign +1 driving, -1 braking). */
double ko_dyn_slip_fade(double kappa, double limit, double sign) {
  if (!(limit > 0)) return 1.0;
  double k = sign * kappa, f = (limit - k) / (0.5 * limit);
  return f >= 1.0 ? 1.0 : f <= 0.0 ? 0.0 : f;
}

double ko_dyn_rear_slip(const ko_wheel_loads *l, const double kappa[4]) {
  double w = 0.0, wk = 0.0;
  for (int i = 2; i < KO_NWHEELS; i++) {
    double Fz = l->Fz_N[i] > 0 ? l->Fz_N[i] : 0.0;
    w += Fz;
    wk += Fz * kappa[i];
  }
  return w > 0 ? wk / w : 0.0;
}

/* Axle torque of the full model (docs/dynamics.md 2): T = F_ctrl r_w within
 * the drive torque and the engine power (T omega <= P), or the brake torque
 * against the spin, times the driver's fade on the rear slip kappa_w. */
static double axle_torque(const ko_vehicle *v, const ko_sim_options *opt, double F_ctrl,
                          double om, double kappa_w, double *fade) {
  const double rw = v->tire[1].radius_m, vmin = opt->min_speed_m_per_s;
  double T = F_ctrl * rw;
  if (T > 0) {
    T = fmin(T, v->drive_torque_max_N_m);
    if (v->engine_power_W > 0) T = fmin(T, v->engine_power_W / fmax(om, vmin / rw));
    *fade = ko_dyn_slip_fade(kappa_w, opt->slip_limit, 1.0);
    return T * *fade;
  }
  double Tb = fmin(-T, v->brake_torque_max_N_m);
  *fade = ko_dyn_slip_fade(kappa_w, opt->slip_limit, -1.0);
  return -Tb * *fade * smooth_sign(om, 0.1);
}

/* Steering-wheel angle whose mean front wheel angle is mean_rad, by linear
 * interpolation in the table built by ko_sim_create (clamped to its range).
 * The table increases strictly, so the interval lo with m[lo] <= mean <
 * m[lo + 1] is unique: it is found by a walk from the node where a linear
 * table would have it (the mean angle is nearly linear in the steering-wheel
 * angle, so the walk is a step or two), the same interval as a bisection. */
static double table_invert(const ko_sim *s, double mean_rad) {
  const double *m = s->tab_mean;
  size_t n = KO_STEER_TABLE_N;
  if (mean_rad <= m[0]) return s->tab_sw[0];
  if (mean_rad >= m[n - 1]) return s->tab_sw[n - 1];
  double u = (mean_rad - m[0]) / (m[n - 1] - m[0]) * (double)(n - 1);
  size_t lo = u < (double)(n - 2) ? (size_t)u : n - 2;
  while (m[lo] > mean_rad) lo--;
  while (m[lo + 1] <= mean_rad) lo++;
  size_t hi = lo + 1;
  double f = (mean_rad - m[lo]) / (m[hi] - m[lo]);
  return s->tab_sw[lo] + f * (s->tab_sw[hi] - s->tab_sw[lo]);
}

ko_status ko_dyn_steer(const ko_sim *s, const ko_sim_options *opt, const ko_command *cmd,
                       double wheel_rad[2], double *sw_rad, ko_ctx *ctx) {
  if (opt->steer_model == KO_STEER_PARALLEL || !s->has_linkage) {
    wheel_rad[0] = wheel_rad[1] = cmd->steer_rad;
    *sw_rad = cmd->steer_rad;
    return KO_OK;
  }
  double sw = cmd->steer_input == KO_STEER_AT_WHEEL ? table_invert(s, cmd->steer_rad)
                                                   : cmd->steer_rad;
  if (sw > s->sw_max_rad) sw = s->sw_max_rad;
  if (sw < -s->sw_max_rad) sw = -s->sw_max_rad;
  *sw_rad = sw;
  if (!opt->slow_rhs && s->fourbar) {
    ko_fourbar_table_eval(s->fourbar, sw, wheel_rad);
    return KO_OK;
  }
  return ko_steering_wheel_angles(&s->veh.steering, sw, wheel_rad, ctx);
}

/* Contact-patch kinematics: velocity of hub i, v_G + r e_z x p_i, in the
 * wheel frame rotated by the wheel's heading, its steer angle (fronts) plus
 * the elastic chassis' toe toe_rad[i]; slip angle, slip ratio and the
 * heading's cosine and sine.  cs_steer, sn_steer are the steer angles'
 * cosines and sines, the heading's own where the toe is 0. */
static void contact_kinematics(const ko_sim *s, double vmin, int paper, const double *x,
                               const double wheel_rad[2], const double cs_steer[4],
                               const double sn_steer[4], const double toe_rad[4],
                               double alpha[4], double kappa[4], double cs[4], double sn[4],
                               double vlong[4]) {
  const double vx = x[KO_S_VX], vy = x[KO_S_VY], r = x[KO_S_R], om = x[KO_S_OMEGA];
  const double rw = s->veh.tire[1].radius_m;
  double tan_alpha[4];
  for (int i = 0; i < KO_NWHEELS; i++) {
    /* a rear wheel without toe: cos 0 = 1, sin 0 = 0 exactly */
    double h = (i < 2 ? wheel_rad[i] : 0.0) + toe_rad[i];
    if (h == 0.0) {
      cs[i] = 1.0;
      sn[i] = 0.0;
    } else if (toe_rad[i] == 0.0) {
      cs[i] = cs_steer[i];
      sn[i] = sn_steer[i];
    } else {
      cs[i] = cos(h);
      sn[i] = sin(h);
    }
    double vpx = vx - r * s->pos[i][1], vpy = vy + r * s->pos[i][0];
    double vl = cs[i] * vpx + sn[i] * vpy, vt = -sn[i] * vpx + cs[i] * vpy;
    double den = fmax(fabs(vl), vmin);
    vlong[i] = vl;
    tan_alpha[i] = vt / den;
    kappa[i] = (i >= 2 && !paper) ? (om * rw - vl) / den : 0.0;
  }
  /* the four slip angles in one loop the compiler vectorises */
  for (int i = 0; i < KO_NWHEELS; i++) alpha[i] = ko_atan(tan_alpha[i]);
}

/* The elastic chassis' hub deflections (docs/vehicle.md 3.5) under this
 * iterate's contact forces (ev's loads, body-frame forces Fxb, Fyb) into
 * *dn; returns the largest change (m or rad) from those the iterate used. */
static double elastic_update(const ko_sim *s, const ko_eval *ev, const double Fxb[4],
                             const double Fyb[4], ko_hub_deflection *dn) {
  const double r[4] = {s->veh.tire[0].radius_m, s->veh.tire[0].radius_m,
                       s->veh.tire[1].radius_m, s->veh.tire[1].radius_m};
  double G[KO_EL_N];
  ko_elastic_hub_loads(ev->loads.Fz_N, Fxb, Fyb, r, G);
  ko_elastic_deflect(&s->el, G, dn);
  double e = 0.0;
  for (int i = 0; i < KO_NWHEELS; i++) {
    e = fmax(e, fabs(dn->dz_m[i] - ev->defl.dz_m[i]));
    e = fmax(e, fabs(dn->camber_rad[i] - ev->defl.camber_rad[i]));
    e = fmax(e, fabs(dn->toe_rad[i] - ev->defl.toe_rad[i]));
  }
  return e;
}

/* d += w (dn - d), entry by entry. */
static void elastic_relax(ko_hub_deflection *d, const ko_hub_deflection *dn, double w) {
  for (int i = 0; i < KO_NWHEELS; i++) {
    d->dz_m[i] += w * (dn->dz_m[i] - d->dz_m[i]);
    d->camber_rad[i] += w * (dn->camber_rad[i] - d->camber_rad[i]);
    d->toe_rad[i] += w * (dn->toe_rad[i] - d->toe_rad[i]);
  }
}

ko_status ko_dyn_eval(ko_sim *s, const ko_sim_options *opt, int paper, const double *x,
                      const ko_command *cmd, double a_guess[2], double *dx, ko_eval *ev,
                      ko_ctx *ctx) {
  const ko_vehicle *v = &s->veh;
  memset(ev, 0, sizeof *ev);
  ko_status st = ko_dyn_steer(s, opt, cmd, ev->wheel_rad, &ev->steer_sw_rad, ctx);
  if (st) return st;
  /* the front wheels' cosines and sines, for the hub heights and the
   * contact-patch kinematics; the rear wheels do not steer: cos 0 = 1,
   * sin 0 = 0 exactly */
  const double cs_steer[4] = {cos(ev->wheel_rad[0]), cos(ev->wheel_rad[1]), 1.0, 1.0};
  const double sn_steer[4] = {sin(ev->wheel_rad[0]), sin(ev->wheel_rad[1]), 0.0, 0.0};
  double dz[2];
  ko_steering_hub_heights_cs(&v->steering, cs_steer, sn_steer, dz);
  ev->s_m[0] = dz[0];
  ev->s_m[1] = dz[1];

  const double vx = x[KO_S_VX], vy = x[KO_S_VY], r = x[KO_S_R], om = x[KO_S_OMEGA];
  const double m = v->mass_kg, rw = v->tire[1].radius_m;
  const double vmin = opt->min_speed_m_per_s;

  const int elastic = v->chassis == KO_CHASSIS_ELASTIC;
  if (elastic && !s->has_elastic)
    return ko_fail(ctx, KO_ERR_INPUT, "the elastic chassis needs the frame's full hub "
                                      "compliance (ko_sim_set_elastic)");
  if (elastic && opt->lag)
    return ko_fail(ctx, KO_ERR_INPUT, "the elastic chassis resolves its coupling in the "
                                      "algebraic loop: it cannot run with lag 1");
  /* the elastic chassis starts from the last evaluation's deflections */
  double s_eff[4], el_err = 0.0;
  if (elastic) ev->defl = s->el_guess;
  for (int i = 0; i < KO_NWHEELS; i++) s_eff[i] = ev->s_m[i] + ev->defl.dz_m[i];
  /* cs, sn: the wheels' headings, steer plus the elastic toe */
  double alpha[4], kappa[4], cs[4], sn[4], vlong[4];
  contact_kinematics(s, vmin, paper, x, ev->wheel_rad, cs_steer, sn_steer, ev->defl.toe_rad,
                     alpha, kappa, cs, sn, vlong);

  /* Proportional speed control (paper): an equivalent force m k (v_ref - v_x).
   * Full model: an axle torque, limited and faded after the loop (it moves
   * only the axle spin, not this instant's forces).  Paper mode: the force
   * itself within the drive, power and brake limits over r_w, and within the
   * friction the rear tires have at their loads (inside the loop). */
  const double F_cmd = m * opt->speed_gain_per_s * (cmd->v_ref_m_per_s - vx);
  double F_paper = 0.0, F_ctrl = 0.0;
  if (paper) {
    double Fmax = v->drive_torque_max_N_m / rw, Fmin = -v->brake_torque_max_N_m / rw;
    if (v->engine_power_W > 0) Fmax = fmin(Fmax, v->engine_power_W / fmax(vx, vmin));
    F_paper = fmin(fmax(F_cmd, Fmin), Fmax);
  }
  const double F_drag = -0.5 * v->air_density_kg_per_m3 * v->CdA_m2 * vx * fabs(vx);

  double ax = a_guess[0], ay = a_guess[1], err_prev = 0;
  double sumFx = 0, sumFy = 0, Mz = 0, Fxb[4] = {0}, Fyb[4] = {0};
  const int maxit = opt->lag ? 1 : (opt->loop_max_iter > 0 ? opt->loop_max_iter : 1);
  /* A trial iterate may put two wheels or fewer down; the loop goes on with
   * that set's loads (a negative load makes no force), and the status is
   * that of the converged accelerations' loads. */
  ko_status lt_st = KO_OK;
  ko_ctx *lt_ctx = &s->scratch_lt;
  ko_ctx_clear(lt_ctx);
  int it;
  for (it = 1;; it++) {
    if (lt_st) ko_ctx_clear(lt_ctx);
    lt_st = ko_load_transfer_solve(s->lt, ax, ay, s_eff, &ev->loads, lt_ctx);
    if (lt_st && lt_st != KO_ERR_ROLLOVER) {
      ev->ax = ax;
      ev->ay = ay;
      ev->iterations = it;
      return ko_fail(ctx, lt_st, "%s", lt_ctx->message);
    }
    if (paper) {
      double avail = 0.0;
      for (int i = 2; i < KO_NWHEELS; i++)
        avail += ko_tire_peak_fx(&v->tire[1], ev->loads.Fz_N[i], alpha[i]);
      F_ctrl = fmin(fmax(F_paper, -avail), avail);
    }
    sumFx = F_ctrl + F_drag;
    sumFy = 0;
    Mz = 0;
    for (int i = 0; i < KO_NWHEELS; i++)
      ev->camber_rad[i] = ev->loads.roll_rad + ev->defl.camber_rad[i];
    double fx4[4], fy4[4];
    ko_tire_forces_four(&v->tire[0], &v->tire[1], ev->loads.Fz_N, alpha, kappa, ev->camber_rad,
                        fx4, fy4);
    for (int i = 0; i < KO_NWHEELS; i++) {
      double Fz = ev->loads.Fz_N[i], fx = fx4[i], fy = fy4[i];
      if (Fz > 0 && v->rolling_resistance > 0)
        fx -= v->rolling_resistance * Fz * smooth_sign(vlong[i], 0.1);
      ev->Fx[i] = fx;
      ev->Fy[i] = fy;
      double bx = cs[i] * fx - sn[i] * fy, by = sn[i] * fx + cs[i] * fy;
      Fxb[i] = bx;
      Fyb[i] = by;
      sumFx += bx;
      sumFy += by;
      Mz += s->pos[i][0] * by - s->pos[i][1] * bx;
    }
    if (paper) { /* the equivalent force, shown half on each rear tire */
      ev->Fx[2] += 0.5 * F_ctrl;
      ev->Fx[3] += 0.5 * F_ctrl;
      Fxb[2] += 0.5 * F_ctrl;
      Fxb[3] += 0.5 * F_ctrl;
    }
    ko_hub_deflection dn;
    if (elastic) el_err = elastic_update(s, ev, Fxb, Fyb, &dn);
    double axn = sumFx / m, ayn = sumFy / m;
    double err = fabs(axn - ax) + fabs(ayn - ay);
    if (!isfinite(err)) {
      ev->iterations = it;
      return ko_fail(ctx, KO_ERR_NUMERIC, "non-finite forces in the algebraic loop "
                                          "(a_x %g, a_y %g m/s^2)", axn, ayn);
    }
    /* The map contracts by about rho per iteration, so the error left in
     * the new accelerations is about rho/(1 - rho) times the last change:
     * stop when that is within the tolerance.  rho is estimated from the
     * ratio of successive changes, averaged over the run. */
    if (it > 1 && err_prev > 0) {
      double ratio = fmin(fmax(err / err_prev, 0.05), 0.9);
      s->loop_rate = 0.8 * s->loop_rate + 0.2 * ratio;
    }
    err_prev = err;
    double rho = fmin(fmax(s->loop_rate, 0.05), 0.9);
    if (opt->lag || (err * rho / (1.0 - rho) <= opt->loop_tol_m_per_s2 &&
                     el_err <= KO_ELASTIC_TOL))
      break;
    if (it >= maxit) {
      ev->iterations = it;
      return ko_fail(ctx, KO_ERR_NOT_CONVERGED,
                     "the algebraic loop between accelerations%s and wheel loads did not "
                     "converge in %d iterations (change %g m/s^2%s%.3g)",
                     elastic ? ", hub deflections" : "", it, err,
                     elastic ? ", hub deflection " : "", elastic ? el_err : 0.0);
    }
    /* plain substitution, then under-relaxed (contact-set switching) */
    double w = it < 10 ? 1.0 : 0.5;
    ax += w * (axn - ax);
    ay += w * (ayn - ay);
    if (elastic) {
      elastic_relax(&ev->defl, &dn, w);
      for (int i = 0; i < KO_NWHEELS; i++) s_eff[i] = ev->s_m[i] + ev->defl.dz_m[i];
      contact_kinematics(s, vmin, paper, x, ev->wheel_rad, cs_steer, sn_steer,
                         ev->defl.toe_rad, alpha, kappa, cs, sn, vlong);
    }
  }
  ev->iterations = it;
  if (elastic) s->el_guess = ev->defl;
  ev->ax = sumFx / m;
  ev->ay = sumFy / m;
  if (!opt->lag) {
    a_guess[0] = ev->ax;
    a_guess[1] = ev->ay;
  }

  /* The driver's fade acts on the load-weighted slip of the rear wheels in
   * contact at the converged loads (each wheel's slip from its own rolling
   * speed; a lifted wheel weighs nothing). */
  double T;
  ev->rear_slip = paper ? 0.0 : ko_dyn_rear_slip(&ev->loads, kappa);
  ev->fade = 1.0;
  if (paper)
    T = F_ctrl * rw;
  else
    T = axle_torque(v, opt, F_cmd, om, ev->rear_slip, &ev->fade);
  ev->torque_N_m = T;

  const double psi = x[KO_S_YAW];
  dx[KO_S_X] = vx * cos(psi) - vy * sin(psi);
  dx[KO_S_Y] = vx * sin(psi) + vy * cos(psi);
  dx[KO_S_YAW] = r;
  dx[KO_S_VX] = ev->ax + r * vy;
  dx[KO_S_VY] = ev->ay - r * vx;
  dx[KO_S_R] = Mz / v->Iz_kg_m2;
  dx[KO_S_OMEGA] = paper ? dx[KO_S_VX] / rw
                         : (T - rw * (ev->Fx[2] + ev->Fx[3])) / v->axle_inertia_kg_m2;
  if (lt_st == KO_ERR_ROLLOVER) return ko_fail(ctx, lt_st, "%s", lt_ctx->message);
  return KO_OK;
}
