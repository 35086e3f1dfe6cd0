/* kartopt simulate FRAME MANEUVER [--out DIR] [--json]: condenses the frame
 * to its hub compliance, reads the kart's set-up from the frame file (or the
 * file of --vehicle) and the maneuver file, runs the handling simulation
 * and writes DIR/history.csv (data-logger style: names row, units row),
 * DIR/metrics.json and plots
 * (lateral acceleration, yaw rate, wheel loads with lift marked, trajectory).
 * A rollover still writes the metrics (status "rollover") and exits 1. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "io/io.h"
#include "kart/kart.h"
#include "vehicle/vehicle.h"

const char ko_cmd_simulate_summary[] = "simulate a maneuver: time histories, metrics, plots";

/* History columns as written: channel, name, unit, scale from SI. */
typedef struct out_col {
  int ch;
  const char *name, *unit;
  double scale;
} out_col;

static const out_col cols[] = {
    {KO_H_T, "t", "s", 1},           {KO_H_X, "x", "m", 1},
    {KO_H_Y, "y", "m", 1},           {KO_H_YAW, "yaw", "deg", 1 / KO_DEG},
    {KO_H_VX, "vx", "m/s", 1},       {KO_H_VY, "vy", "m/s", 1},
    {KO_H_R, "yaw_rate", "deg/s", 1 / KO_DEG},
    {KO_H_AX, "ax", "m/s^2", 1},     {KO_H_AY, "ay", "m/s^2", 1},
    {KO_H_STEER, "steer", "deg", 1 / KO_DEG},
    {KO_H_STEER_SW, "steering_wheel", "deg", 1 / KO_DEG},
    {KO_H_VREF, "v_target", "m/s", 1}, {KO_H_OMEGA, "axle_speed", "rad/s", 1},
    {KO_H_FZ1, "Fz1", "N", 1},       {KO_H_FZ2, "Fz2", "N", 1},
    {KO_H_FZ3, "Fz3", "N", 1},       {KO_H_FZ4, "Fz4", "N", 1},
    {KO_H_FY1, "Fy1", "N", 1},       {KO_H_FY2, "Fy2", "N", 1},
    {KO_H_FY3, "Fy3", "N", 1},       {KO_H_FY4, "Fy4", "N", 1},
    {KO_H_FX3, "Fx3", "N", 1},       {KO_H_FX4, "Fx4", "N", 1},
    {KO_H_GAP1, "lift1", "mm", 1e3}, {KO_H_GAP2, "lift2", "mm", 1e3},
    {KO_H_GAP3, "lift3", "mm", 1e3}, {KO_H_GAP4, "lift4", "mm", 1e3},
    {KO_H_STATION, "station", "m", 1}, {KO_H_OFFSET, "offset", "m", 1},
};
enum { NCOLS = sizeof cols / sizeof cols[0] };

static const char *role_name(ko_phase_role r) {
  switch (r) {
  case KO_PHASE_BRAKING: return "braking";
  case KO_PHASE_CORNERING: return "cornering";
  case KO_PHASE_ACCELERATION: return "acceleration";
  default: return "other";
  }
}

static json_t *num(double v) { return isfinite(v) ? json_real(v) : json_null(); }

static json_t *metrics_json(const ko_metrics *m, const ko_maneuver *man, const char *frame,
                            const ko_hub_compliance *hc) {
  static const char *const kinds[] = {"sine", "table", "corner", "circle"};
  json_t *o = json_object();
  json_object_set_new(o, "frame", json_string(frame));
  json_object_set_new(o, "maneuver", json_string(man->name));
  json_object_set_new(o, "kind", json_string(kinds[man->kind]));
  json_object_set_new(o, "status", json_string(ko_status_token(m->status)));
  json_object_set_new(o, "t_end_s", num(m->t_end_s));
  json_object_set_new(o, "steps", json_integer((json_int_t)m->n_steps));
  json_object_set_new(o, "peak_lateral_accel_g", num(m->peak_lateral_accel_g));
  json_object_set_new(o, "peak_yaw_rate_deg_per_s", num(m->peak_yaw_rate_rad_per_s / KO_DEG));
  json_object_set_new(o, "inner_rear_lift_time_s", num(m->inner_rear_lift_time_s));
  json_object_set_new(o, "inner_rear_max_lift_mm", num(m->inner_rear_max_lift_m * 1e3));
  json_object_set_new(o, "inner_rear_min_load_N", num(m->inner_rear_min_load_N));
  json_object_set_new(o, "lift_time_not_cornering_s", num(m->lift_time_not_cornering_s));
  json_t *ml = json_array();
  for (int i = 0; i < KO_NWHEELS; i++) json_array_append_new(ml, num(m->min_load_N[i]));
  json_object_set_new(o, "min_loads_N", ml);
  if (man->kind == KO_MANEUVER_CORNER) {
    json_object_set_new(o, "corner_time_s", num(m->corner_time_s));
    json_object_set_new(o, "corner_speed_m_per_s", num(m->corner_speed_m_per_s));
    json_object_set_new(o, "corner_speed_at_bracket", json_boolean(m->corner_speed_at_bracket));
    json_object_set_new(o, "corner_speed_limit_m_per_s", num(m->corner_speed_limit_m_per_s));
    json_object_set_new(o, "corner_speed_limit_bracket_m_per_s",
                        num(m->corner_speed_limit_bracket_m_per_s));
    json_object_set_new(o, "corner_speed_at_limit", json_boolean(m->corner_speed_at_limit));
    json_object_set_new(o, "edge_margin_m", num(m->edge_margin_m));
    json_object_set_new(o, "max_track_offset_m", num(m->max_track_offset_m));
    json_object_set_new(o, "inside_track", json_boolean(m->inside_track));
    json_object_set_new(o, "max_sideslip_deg", num(m->max_sideslip_rad / KO_DEG));
    json_object_set_new(o, "runs", json_integer((json_int_t)m->n_runs));
  } else {
    json_object_set_new(o, "corner_time_s", json_null());
  }
  if (man->kind == KO_MANEUVER_CIRCLE) {
    json_object_set_new(o, "understeer_gradient_deg_per_g",
                        num(m->understeer_gradient_rad_per_m_s2 / KO_DEG * KO_G_M_PER_S2));
    json_object_set_new(o, "max_lateral_accel_g", num(m->max_lateral_accel_g));
  }
  json_object_set_new(o, "mean_loop_iterations", num(m->mean_loop_iterations));
  json_t *ph = json_array();
  for (size_t i = 0; i < m->n_phases; i++) {
    const ko_phase_metrics *p = &m->phases[i];
    json_t *q = json_object(), *l = json_array();
    json_object_set_new(q, "name", json_string(p->name));
    json_object_set_new(q, "role", json_string(role_name(p->role)));
    json_object_set_new(q, "from_s", num(p->t0_s));
    json_object_set_new(q, "to_s", num(p->t1_s));
    json_object_set_new(q, "peak_lateral_accel_g", num(p->peak_lateral_accel_g));
    json_object_set_new(q, "lift_time_s", num(p->lift_time_s));
    json_object_set_new(q, "inner_rear_lift_time_s", num(p->inner_rear_lift_time_s));
    for (int w = 0; w < KO_NWHEELS; w++) json_array_append_new(l, num(p->min_load_N[w]));
    json_object_set_new(q, "min_loads_N", l);
    json_array_append_new(ph, q);
  }
  json_object_set_new(o, "phases", ph);
  json_object_set_new(o, "torsional_stiffness_Nmm_per_deg",
                      num(hc->torsional_stiffness_Nmm_per_deg));
  return o;
}

static ko_status write_csv(const char *path, const ko_history *h, ko_ctx *ctx) {
  const char *names[NCOLS], *units[NCOLS];
  double *d = ko_calloc(ctx, h->n_rows ? h->n_rows * NCOLS : 1, sizeof *d);
  if (!d) return ctx->status;
  for (size_t c = 0; c < NCOLS; c++) {
    names[c] = cols[c].name;
    units[c] = cols[c].unit;
    for (size_t r = 0; r < h->n_rows; r++)
      d[r * NCOLS + c] = h->data[r * KO_H_NCOLS + cols[c].ch] * cols[c].scale + 0.0; /* no -0 */
  }
  ko_status st = ko_csv_write(path, names, units, NCOLS, d, h->n_rows, ctx);
  ko_free(d);
  return st;
}

static ko_status write_plots(const char *dir, const ko_history *h, const ko_maneuver *man,
                             ko_ctx *ctx) {
  char path[4200];
  ko_status st = KO_OK;
  size_t n = h->n_rows;
  double *t = ko_history_column(h, KO_H_T, 1, ctx), *ay = ko_history_column(h, KO_H_AY, 1 / KO_G_M_PER_S2, ctx),
         *r = ko_history_column(h, KO_H_R, 1 / KO_DEG, ctx), *x = ko_history_column(h, KO_H_X, 1, ctx),
         *y = ko_history_column(h, KO_H_Y, 1, ctx);
  double *fz[4] = {ko_history_column(h, KO_H_FZ1, 1, ctx), ko_history_column(h, KO_H_FZ2, 1, ctx),
                   ko_history_column(h, KO_H_FZ3, 1, ctx), ko_history_column(h, KO_H_FZ4, 1, ctx)};
  ko_plot_span *spans = ko_calloc(ctx, n / 2 + 2, sizeof *spans);
  double *edge = NULL;
  if (!t || !ay || !r || !x || !y || !fz[0] || !fz[1] || !fz[2] || !fz[3] || !spans) {
    st = ctx->status;
    goto done;
  }
  {
    ko_plot_series s = {"a_y", t, ay, n, KO_PLOT_LINE};
    ko_plot p = {.title = "Lateral acceleration", .xlabel = "t (s)", .ylabel = "a_y (g)",
                 .series = &s, .n_series = 1};
    snprintf(path, sizeof path, "%s/lateral_accel.png", dir);
    if ((st = ko_plot_write_png(path, &p, 1, 1, 1, ctx))) goto done;
  }
  {
    ko_plot_series s = {"r", t, r, n, KO_PLOT_LINE};
    ko_plot p = {.title = "Yaw rate", .xlabel = "t (s)", .ylabel = "r (deg/s)", .series = &s,
                 .n_series = 1};
    snprintf(path, sizeof path, "%s/yaw_rate.png", dir);
    if ((st = ko_plot_write_png(path, &p, 1, 1, 1, ctx))) goto done;
  }
  {
    /* spans where any rear wheel is off the ground */
    size_t ns = 0;
    int off = 0;
    for (size_t i = 0; i < n; i++) {
      int now = h->data[i * KO_H_NCOLS + KO_H_GAP3] > 0 || h->data[i * KO_H_NCOLS + KO_H_GAP4] > 0 ||
                h->data[i * KO_H_NCOLS + KO_H_GAP1] > 0 || h->data[i * KO_H_NCOLS + KO_H_GAP2] > 0;
      if (now && !off) spans[ns].x0 = t[i];
      if (!now && off) spans[ns++].x1 = t[i];
      off = now;
    }
    if (off) spans[ns++].x1 = t[n - 1];
    ko_plot_series s[4] = {{"Fz1 FL", t, fz[0], n, KO_PLOT_LINE},
                           {"Fz2 FR", t, fz[1], n, KO_PLOT_LINE},
                           {"Fz3 RL", t, fz[2], n, KO_PLOT_LINE},
                           {"Fz4 RR", t, fz[3], n, KO_PLOT_LINE}};
    ko_plot p = {.title = "Wheel loads (shaded: a wheel lifted)", .xlabel = "t (s)",
                 .ylabel = "F_z (N)", .series = s, .n_series = 4, .spans = spans,
                 .n_spans = ns};
    snprintf(path, sizeof path, "%s/wheel_loads.png", dir);
    if ((st = ko_plot_write_png(path, &p, 1, 1, 1, ctx))) goto done;
  }
  {
    ko_plot_series s[3] = {{"CG path", x, y, n, KO_PLOT_LINE}};
    size_t ns = 1;
    if (man->kind == KO_MANEUVER_CORNER) {
      size_t m = 400;
      edge = ko_calloc(ctx, 4 * m, sizeof *edge);
      if (!edge) {
        st = ctx->status;
        goto done;
      }
      double len = ko_corner_path_length(&man->path), hw = 0.5 * man->path.track_width_m;
      for (size_t i = 0; i < m; i++) {
        double sxy[2], hd, s0 = len * (double)i / (double)(m - 1);
        ko_corner_path_point(&man->path, s0, sxy, &hd);
        edge[i] = sxy[0] - hw * sin(hd);
        edge[m + i] = sxy[1] + hw * cos(hd);
        edge[2 * m + i] = sxy[0] + hw * sin(hd);
        edge[3 * m + i] = sxy[1] - hw * cos(hd);
      }
      s[1] = (ko_plot_series){"track edge", edge, edge + m, m, KO_PLOT_LINE};
      s[2] = (ko_plot_series){NULL, edge + 2 * m, edge + 3 * m, m, KO_PLOT_LINE};
      ns = 3;
    }
    ko_plot p = {.title = "Trajectory", .xlabel = "x (m)", .ylabel = "y (m)", .equal_axes = 1,
                 .series = s, .n_series = ns};
    snprintf(path, sizeof path, "%s/trajectory.png", dir);
    st = ko_plot_write_png(path, &p, 1, 1, 1, ctx);
  }
done:
  ko_free(t); ko_free(ay); ko_free(r); ko_free(x); ko_free(y);
  for (int i = 0; i < 4; i++) ko_free(fz[i]);
  ko_free(spans);
  ko_free(edge);
  return st;
}

int ko_cmd_simulate(int argc, char **argv) {
  const char *out_dir = NULL, *vpath = NULL;
  int as_json = 0, no_plots = 0, paper = -1, lag = -1;
  double dt_ms = 0;
  static const char *const on_off[] = {"off", "on", NULL};
  static const char *const load_modes[] = {"iterate", "lag", NULL};
  const ko_cli_option opts[] = {
      {.name = "out", .kind = KO_CLI_STRING, .target = &out_dir, .arg = "DIR",
       .help = "output folder (default results/simulate/FRAME-MANEUVER)", .need = "a folder"},
      {.name = "json", .kind = KO_CLI_FLAG, .target = &as_json,
       .help = "one JSON object (the metrics) on stdout"},
      {.name = "no-plots", .kind = KO_CLI_FLAG, .target = &no_plots,
       .help = "skip the PNG plots"},
      {.name = "dt-ms", .kind = KO_CLI_DOUBLE, .target = &dt_ms, .arg = "X",
       .help = "override the maneuver's time step", .min = 0, .max = 50, .min_open = 1,
       .need = "a step in (0, 50] ms"},
      {.name = "paper-mode", .kind = KO_CLI_CHOICE, .target = &paper, .arg = "on|off",
       .help = "on: rear tires lateral only, speed by an equivalent force",
       .choices = on_off, .need = "on or off"},
      {.name = "loads", .kind = KO_CLI_CHOICE, .target = &lag, .arg = "iterate|lag",
       .help = "iterate (default) or lag the load-transfer loop by a step",
       .choices = load_modes, .need = "iterate or lag"},
      KO_CLI_OPT_VEHICLE(&vpath),
  };
  const ko_cli_arg args[] = {
      {"FRAME", "frame file (.yaml with a vehicle: block, or .bdf with --vehicle)"},
      {"MANEUVER", "maneuver file (objectives/maneuvers/*.yaml)"}};
  const ko_cli_command cmd = {.name = "simulate", .summary = ko_cmd_simulate_summary,
                              .args = args, .n_args = 2, .min_pos = 2, .max_pos = 2,
                              .missing_pos = "a frame file and a maneuver file are needed",
                              .extra_pos = "one frame and one maneuver file only",
                              .opts = opts, .n_opts = KO_CLI_COUNT(opts)};
  const char *pos[2];
  size_t n_pos;
  int go = ko_cli_parse(&cmd, argc, argv, pos, &n_pos);
  if (go != KO_CLI_GO) return go;
  const char *frame_path = pos[0], *man_path = pos[1];
  int plots = !no_plots;

  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_frame *frame = NULL;
  ko_sim *sim = NULL;
  ko_history hist = {0};
  ko_maneuver man;
  ko_vehicle veh;
  ko_hub_compliance hc;
  ko_metrics met;
  int rc = 0;
  if (ko_io_read_maneuver(man_path, &man, &ctx) || ko_cli_load_frame(frame_path, &frame, &ctx) ||
      ko_io_read_vehicle(vpath ? vpath : frame_path, frame, &veh, &ctx) ||
      ko_fem_condense(frame, &hc, &ctx) ||
      ko_sim_create(&veh, &hc, &sim, &ctx) ||
      ko_kart_set_elastic(sim, &veh, NULL, frame, &ctx)) {
    rc = ko_cli_fail("simulate", &ctx);
    goto done;
  }
  if (dt_ms > 0) man.sim.dt_s = dt_ms * 1e-3;
  if (paper >= 0) man.sim.paper_mode = paper;
  if (lag >= 0) man.sim.lag = lag;
  char fname[KO_NAME_MAX * 2], dir[4096];
  ko_io_file_stem(frame_path, fname, sizeof fname);
  if (out_dir)
    snprintf(dir, sizeof dir, "%s", out_dir);
  else
    snprintf(dir, sizeof dir, "results/simulate/%s-%s", fname, man.name);
  if (ko_io_mkdirs(dir)) {
    ko_fail_at(&ctx, KO_ERR_IO, dir, 0, 0, NULL, "cannot create the output folder");
    rc = ko_cli_fail("simulate", &ctx);
    goto done;
  }
  double t0 = ko_seconds();
  ko_status run = ko_sim_run(sim, &man, &met, &hist, &ctx);
  double cpu = ko_seconds() - t0;
  ko_ctx wctx;
  ko_ctx_init(&wctx);
  char path[4200];
  snprintf(path, sizeof path, "%s/history.csv", dir);
  ko_status ws = write_csv(path, &hist, &wctx);
  json_t *mj = metrics_json(&met, &man, fname, &hc);
  json_object_set_new(mj, "compute_s", json_real(cpu));
  if (run) json_object_set_new(mj, "message", json_string(ctx.message));
  snprintf(path, sizeof path, "%s/metrics.json", dir);
  if (!ws) ws = ko_io_write_json(path, mj, JSON_INDENT(2) | JSON_REAL_PRECISION(17), &wctx);
  if (!ws && plots && hist.n_rows > 1) ws = write_plots(dir, &hist, &man, &wctx);
  if (ws) {
    json_decref(mj);
    rc = ko_cli_fail("simulate", &wctx);
    goto done;
  }
  if (as_json) {
    json_object_set_new(mj, "out_dir", json_string(dir));
    if (ko_cli_print_json(mj)) rc = 1;
  } else {
    json_decref(mj);
    printf("maneuver %s on %s: %s (%.2f s simulated, %zu steps, %.3f s compute)\n", man.name,
           fname, ko_status_token(met.status), met.t_end_s, met.n_steps, cpu);
    printf("  peak lateral acceleration %.3f g, peak yaw rate %.1f deg/s\n",
           met.peak_lateral_accel_g, met.peak_yaw_rate_rad_per_s / KO_DEG);
    printf("  inner rear wheel in cornering: lifted %.3f s, max lift %.2f mm, min load %.1f N\n",
           met.inner_rear_lift_time_s, met.inner_rear_max_lift_m * 1e3, met.inner_rear_min_load_N);
    for (size_t i = 0; i < met.n_phases; i++)
      printf("  phase %-13s %6.2f-%6.2f s  peak a_y %.3f g  any wheel lifted %.3f s\n",
             met.phases[i].name, met.phases[i].t0_s, met.phases[i].t1_s,
             met.phases[i].peak_lateral_accel_g, met.phases[i].lift_time_s);
    if (man.kind == KO_MANEUVER_CORNER)
      printf("  corner speed %.5f m/s%s, corner time %.4f s, max offset %.2f m, edge margin "
             "%.4f m (%zu runs)\n", met.corner_speed_m_per_s,
             met.corner_speed_at_bracket ? " (bracket top)" : "", met.corner_time_s,
             met.max_track_offset_m, met.edge_margin_m, met.n_runs);
    if (man.kind == KO_MANEUVER_CORNER && isfinite(met.corner_speed_limit_m_per_s))
      printf("  corner speed limit %.5f m/s (the edge margin's root, in a bracket of %.2g "
             "m/s)%s\n", met.corner_speed_limit_m_per_s, met.corner_speed_limit_bracket_m_per_s,
             met.corner_speed_at_limit ? ": the time still falls there" : "");
    if (man.kind == KO_MANEUVER_CIRCLE)
      printf("  understeer gradient %.3f deg/g, max lateral acceleration %.3f g\n",
             met.understeer_gradient_rad_per_m_s2 / KO_DEG * KO_G_M_PER_S2,
             met.max_lateral_accel_g);
    printf("  wrote %s/history.csv, metrics.json%s\n", dir, plots ? " and plots" : "");
  }
  if (run) rc = ko_cli_fail("simulate", &ctx);
done:
  ko_history_free(&hist);
  ko_sim_destroy(&sim);
  ko_frame_destroy(&frame);
  return rc;
}
