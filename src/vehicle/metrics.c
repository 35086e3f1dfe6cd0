/* Metrics of a run (DESIGN.md 3.9; docs/dynamics.md 6) and the time-history
 * rows: peak lateral acceleration, inner-rear lift during cornering, wheel
 * loads per phase, understeer gradient on the circle. */
#include <math.h>
#include <string.h>

#include "vehicle/dyn_impl.h"

const char *const ko_history_names[KO_H_NCOLS] = {
    "t", "x", "y", "yaw", "vx", "vy", "r", "ax", "ay", "steer", "steer_sw", "v_ref",
    "omega", "Fz1", "Fz2", "Fz3", "Fz4", "Fy1", "Fy2", "Fy3", "Fy4", "Fx3", "Fx4",
    "gap1", "gap2", "gap3", "gap4", "station", "offset"};
const char *const ko_history_units[KO_H_NCOLS] = {
    "s", "m", "m", "rad", "m/s", "m/s", "rad/s", "m/s^2", "m/s^2", "rad", "rad", "m/s",
    "rad/s", "N", "N", "N", "N", "N", "N", "N", "N", "N", "N",
    "m", "m", "m", "m", "m", "m"};

void ko_history_free(ko_history *h) {
  if (!h) return;
  ko_free(h->data);
  memset(h, 0, sizeof *h);
}

double *ko_history_column(const ko_history *h, int ch, double scale, ko_ctx *ctx) {
  double *v = ko_calloc(ctx, h->n_rows ? h->n_rows : 1, sizeof *v);
  for (size_t r = 0; v && r < h->n_rows; r++) v[r] = h->data[r * KO_H_NCOLS + ch] * scale;
  return v;
}

ko_status ko_hist_append(ko_history *h, double t, const double *x, const ko_command *cmd,
                         const ko_eval *ev, const ko_track_pos *tp, ko_ctx *ctx) {
  if (h->n_rows == h->cap_rows) {
    size_t cap = h->cap_rows ? 2 * h->cap_rows : 1024;
    void *p = h->data;
    ko_status st = ko_grow(ctx, &p, h->cap_rows * KO_H_NCOLS, cap * KO_H_NCOLS, sizeof(double));
    if (st) return st;
    h->data = p;
    h->cap_rows = cap;
  }
  double *row = h->data + h->n_rows * KO_H_NCOLS;
  row[KO_H_T] = t;
  row[KO_H_X] = x[KO_S_X];
  row[KO_H_Y] = x[KO_S_Y];
  row[KO_H_YAW] = x[KO_S_YAW];
  row[KO_H_VX] = x[KO_S_VX];
  row[KO_H_VY] = x[KO_S_VY];
  row[KO_H_R] = x[KO_S_R];
  row[KO_H_AX] = ev->ax;
  row[KO_H_AY] = ev->ay;
  row[KO_H_STEER] = 0.5 * (ev->wheel_rad[0] + ev->wheel_rad[1]);
  row[KO_H_STEER_SW] = ev->steer_sw_rad;
  row[KO_H_VREF] = cmd->v_ref_m_per_s;
  row[KO_H_OMEGA] = x[KO_S_OMEGA];
  for (int i = 0; i < 4; i++) {
    row[KO_H_FZ1 + i] = ev->loads.Fz_N[i];
    row[KO_H_FY1 + i] = ev->Fy[i];
    row[KO_H_GAP1 + i] = ev->loads.gap_m[i];
  }
  row[KO_H_FX3] = ev->Fx[2];
  row[KO_H_FX4] = ev->Fx[3];
  row[KO_H_STATION] = tp->station_m;
  row[KO_H_OFFSET] = tp->offset_m;
  h->n_rows++;
  return KO_OK;
}

void ko_met_begin(ko_metrics *met, ko_met_acc *acc, const ko_maneuver *m) {
  memset(met, 0, sizeof *met);
  memset(acc, 0, sizeof *acc);
  ko_phase ph[KO_MANEUVER_PHASES_MAX];
  met->n_phases = ko_man_phases(m, ph);
  for (size_t i = 0; i < met->n_phases; i++) {
    memcpy(met->phases[i].name, ph[i].name, KO_NAME_MAX);
    met->phases[i].role = ph[i].role;
    met->phases[i].t0_s = -1.0; /* not reached yet */
    for (int w = 0; w < 4; w++) met->phases[i].min_load_N[w] = INFINITY;
  }
  for (int w = 0; w < 4; w++) met->min_load_N[w] = INFINITY;
  met->inner_rear_min_load_N = INFINITY;
  met->understeer_gradient_rad_per_m_s2 = NAN;
  met->corner_time_s = NAN;
  met->corner_speed_m_per_s = NAN;
  met->corner_speed_limit_m_per_s = NAN;
  met->corner_speed_limit_bracket_m_per_s = NAN;
  met->inside_track = 1;
}

void ko_met_sample(ko_metrics *met, ko_met_acc *acc, const ko_maneuver *m, int phase,
                   double t, double w, const double *x, const ko_eval *ev,
                   const ko_track_pos *tp) {
  double ayg = fabs(ev->ay) / KO_G_M_PER_S2;
  acc->iter_sum += ev->iterations;
  acc->n_eval++;
  met->t_end_s = t;
  if (ayg > met->peak_lateral_accel_g) met->peak_lateral_accel_g = ayg;
  if (fabs(x[KO_S_R]) > met->peak_yaw_rate_rad_per_s)
    met->peak_yaw_rate_rad_per_s = fabs(x[KO_S_R]);
  if (fabs(tp->offset_m) > met->max_track_offset_m) met->max_track_offset_m = fabs(tp->offset_m);
  double beta = x[KO_S_VX] > 0 ? fabs(atan(x[KO_S_VY] / x[KO_S_VX])) : 0.5 * KO_PI;
  if (beta > met->max_sideslip_rad) met->max_sideslip_rad = beta;
  int inner = ko_inner_rear_wheel(ev->ay);
  int inner_off = !(ev->loads.contact & (1u << inner));
  int any_off = (ev->loads.contact & 0xfu) != 0xfu;
  for (int i = 0; i < 4; i++)
    if (ev->loads.Fz_N[i] < met->min_load_N[i]) met->min_load_N[i] = ev->loads.Fz_N[i];
  ko_phase_role role = KO_PHASE_OTHER;
  if (phase >= 0 && (size_t)phase < met->n_phases) {
    ko_phase_metrics *p = &met->phases[phase];
    role = p->role;
    if (p->t0_s < 0) p->t0_s = t;
    p->t1_s = t;
    if (ayg > p->peak_lateral_accel_g) p->peak_lateral_accel_g = ayg;
    for (int i = 0; i < 4; i++)
      if (ev->loads.Fz_N[i] < p->min_load_N[i]) p->min_load_N[i] = ev->loads.Fz_N[i];
    if (any_off) p->lift_time_s += w;
    if (inner_off) p->inner_rear_lift_time_s += w;
  }
  if (role == KO_PHASE_CORNERING) {
    acc->steer_sw_sum += w * fabs(ev->steer_sw_rad);
    acc->steer_sum += w * fabs(0.5 * (ev->wheel_rad[0] + ev->wheel_rad[1]));
    acc->steer_w += w;
    if (inner_off) met->inner_rear_lift_time_s += w;
    if (ev->loads.gap_m[inner] > met->inner_rear_max_lift_m)
      met->inner_rear_max_lift_m = ev->loads.gap_m[inner];
    if (ev->loads.Fz_N[inner] < met->inner_rear_min_load_N)
      met->inner_rear_min_load_N = ev->loads.Fz_N[inner];
  } else if (any_off) {
    met->lift_time_not_cornering_s += w;
  }
  if (m->kind == KO_MANEUVER_CIRCLE) {
    double ay = fabs(ev->ay);
    if (fabs(tp->offset_m) <= m->circle_max_offset_m && met->max_sideslip_rad <= m->max_sideslip_rad &&
        ayg > met->max_lateral_accel_g)
      met->max_lateral_accel_g = ayg;
    if (t >= m->fit_from_s && ay >= m->fit_ay_lo_m_per_s2 && ay <= m->fit_ay_hi_m_per_s2) {
      double d = 0.5 * (ev->wheel_rad[0] + ev->wheel_rad[1]) - tp->kinematic_steer_rad;
      acc->sx += ay;
      acc->sy += d;
      acc->sxx += ay * ay;
      acc->sxy += ay * d;
      acc->nfit++;
    }
  }
}

void ko_met_end(ko_metrics *met, ko_met_acc *acc, const ko_maneuver *m) {
  for (int i = 0; i < 4; i++)
    if (!isfinite(met->min_load_N[i])) met->min_load_N[i] = 0.0;
  /* no cornering sample: no inner wheel to speak of */
  if (!isfinite(met->inner_rear_min_load_N)) met->inner_rear_min_load_N = NAN;
  for (size_t p = 0; p < met->n_phases; p++) {
    ko_phase_metrics *ph = &met->phases[p];
    for (int i = 0; i < 4; i++)
      if (!isfinite(ph->min_load_N[i])) ph->min_load_N[i] = 0.0;
    if (ph->t0_s < 0) ph->t0_s = ph->t1_s = 0.0;
  }
  met->cornering_steer_sw_rad = acc->steer_w > 0 ? acc->steer_sw_sum / acc->steer_w : NAN;
  met->cornering_steer_rad = acc->steer_w > 0 ? acc->steer_sum / acc->steer_w : NAN;
  met->mean_loop_iterations = acc->n_eval ? acc->iter_sum / (double)acc->n_eval : 0.0;
  if (m->kind == KO_MANEUVER_CIRCLE && acc->nfit >= 10) {
    double n = (double)acc->nfit, den = n * acc->sxx - acc->sx * acc->sx;
    if (den > 0) met->understeer_gradient_rad_per_m_s2 = (n * acc->sxy - acc->sx * acc->sy) / den;
  }
}

int ko_inner_rear_wheel(double ay_m_per_s2) { return ay_m_per_s2 >= 0 ? KO_RL : KO_RR; }
