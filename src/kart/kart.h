/* kartopt kart: the coupled model between the kernels (fem, vehicle) and
 * the drivers (optim) and the command line.  A kart is a frame, its vehicle
 * data and one or more maneuvers; this module reads one (through src/io),
 * evaluates a candidate design (condensation, static load cases, maneuver
 * simulations; docs/optimisation.md), runs the parametric study of several
 * frames (compare, paper), and holds the one metric table (name, unit,
 * sense, extractor) that optimize, pareto, compare and the CLI's labels read
 * (docs/architecture.md).  Nothing here prints or exits. */
#ifndef KO_KART_H
#define KO_KART_H

#include <jansson.h>
#include <math.h>
#include <signal.h>

#include "fem/fem.h"
#include "optim/optim.h"
#include "vehicle/vehicle.h"

/* ===== The metric table ====================================================
 * One row per metric of a kart evaluation: XX(ID, name, column, unit, sense,
 * extractor).  name is what problem files, `pareto --objectives` and the
 * CLI say ("corner_time"); column the run database's metric name, in SI with
 * its unit in the name ("corner_time_s"); unit the label printed beside the
 * value; sense +1 minimise, -1 maximise, 0 not an objective; the extractor an
 * expression of r (a const ko_kart_sample *).  Adding a metric is one row
 * here (docs/architecture.md); the evaluator, the objective names, the
 * senses and the unit labels follow from it. */
/* Quasi-static metrics of a candidate (ko_kart_quasi_static,
 * src/kart/quasi_static.c; docs/optimisation.md 2). */
typedef struct ko_kart_quasi {
  double steer_sw_rad;            /* steering-wheel angle of the lift onsets: the mean
                                   * |angle| of the first maneuver's cornering phase */
  double lift_onset_m_per_s2[2];  /* |a_y| at which the inner rear's load reaches
                                   * zero, [0] left turn, [1] right turn; NaN without
                                   * a cornering phase */
  double brake_ax_m_per_s2;       /* braking deceleration (< 0) of the margin */
  double drive_ax_m_per_s2;       /* drive-limited acceleration (> 0) of the margin */
  double wheels_down_margin[2];   /* smallest four-wheel load / (m g / 4), straight
                                   * ahead, [0] braking, [1] accelerating; < 0 lifted */
} ko_kart_quasi;

/* Quasi-static metrics of vehicle v on chassis hc for maneuver man, whose
 * run gave met (NULL: no lift onsets unless man names the steer): the lift
 * onset of each turn (ko_load_transfer_lift_onset) at +-man->lift_onset_sw_rad
 * when set, else +-met->cornering_steer_sw_rad, through
 * the steering as the simulation turns it, and the wheels-down margins at
 * the braking deceleration (a corner's brake_decel, at most the brake
 * limit; other kinds the brake limit) and at the drive limit
 * (ko_load_transfer_straight_limit).  Fails as ko_load_transfer_create. */
ko_status ko_kart_quasi_static(const ko_vehicle *v, const ko_hub_compliance *hc,
                               const ko_maneuver *man, const ko_metrics *met,
                               ko_kart_quasi *out, ko_ctx *ctx);

typedef struct ko_kart_sample {
  const ko_metrics *met;        /* the first maneuver's metrics; NULL before the
                                 * simulation (its metrics read NaN) */
  const ko_hub_compliance *hc;  /* hub compliance of the candidate */
  double frame_mass_kg;         /* frame mass (groups present) */
  const ko_kart_quasi *qs;      /* quasi-static metrics; NULL: they read NaN */
  const ko_maneuver *man;       /* [n_man] every maneuver of the problem ... */
  const ko_metrics *all;        /* ... and its metrics; NULL before the simulation */
  size_t n_man;
} ko_kart_sample;

#define KO_KART_SIM(r, field) ((r)->met ? (r)->met->field : NAN)
#define KO_KART_QS(r, expr) ((r)->qs ? (r)->qs->expr : NAN)

/* Sum of the corner times of every corner maneuver of r (a circuit's time,
 * s); NaN without one or before the simulation. */
double ko_kart_circuit_time(const ko_kart_sample *r);
/* Mean of the maximum steady-state lateral accelerations (m/s^2) of every
 * circle maneuver of r (one circle: its own); NaN without one. */
double ko_kart_steady_lateral_accel(const ko_kart_sample *r);

#define KO_KART_METRIC_LIST(XX)                                                             \
  XX(CORNER_TIME, "corner_time", "corner_time_s", "s", +1, KO_KART_SIM(r, corner_time_s))   \
  XX(CORNER_SPEED, "corner_speed", "corner_speed_m_per_s", "m/s", 0,                        \
     KO_KART_SIM(r, corner_speed_m_per_s))                                                  \
  XX(CORNER_SPEED_LIMIT, "corner_speed_limit", "corner_speed_limit_m_per_s", "m/s", 0,      \
     KO_KART_SIM(r, corner_speed_limit_m_per_s))                                            \
  XX(CORNER_SPEED_LIMIT_BRACKET, "corner_speed_limit_bracket",                              \
     "corner_speed_limit_bracket_m_per_s", "m/s", 0,                                        \
     KO_KART_SIM(r, corner_speed_limit_bracket_m_per_s))                                    \
  XX(CORNER_RUNS, "corner_runs", "corner_runs_count", "runs", 0,                            \
     (r->met ? (double)r->met->n_runs : NAN))                                               \
  XX(INNER_REAR_LIFT, "inner_rear_lift", "inner_rear_lift_time_s", "s", -1,                 \
     KO_KART_SIM(r, inner_rear_lift_time_s))                                                \
  XX(INNER_REAR_MAX_LIFT, "inner_rear_max_lift", "inner_rear_max_lift_m", "m", 0,           \
     KO_KART_SIM(r, inner_rear_max_lift_m))                                                 \
  XX(INNER_REAR_MIN_LOAD, "inner_rear_min_load", "inner_rear_min_load_N", "N", 0,           \
     KO_KART_SIM(r, inner_rear_min_load_N))                                                 \
  XX(PEAK_LATERAL_ACCEL, "peak_lateral_accel", "peak_lateral_accel_m_per_s2", "m/s^2", -1,  \
     KO_KART_SIM(r, peak_lateral_accel_g) * KO_G_M_PER_S2)                                  \
  XX(LIFT_NOT_CORNERING, "lift_time_not_cornering", "lift_time_not_cornering_s", "s", 0,    \
     KO_KART_SIM(r, lift_time_not_cornering_s))                                             \
  XX(FRAME_MASS, "frame_mass", "frame_mass_kg", "kg", +1, r->frame_mass_kg)                 \
  XX(TORSIONAL_STIFFNESS, "torsional_stiffness", "torsional_stiffness_Nmm_per_deg",         \
     "N mm/deg", 0,                                                                         \
     r->hc->torsional_stiffness_Nmm_per_deg)                                                \
  XX(TWIST_STIFFNESS, "twist_stiffness", "twist_stiffness_N_per_m", "N/m", 0,               \
     r->hc->twist_stiffness_N_per_m)                                                        \
  XX(C11, "C11", "C11_m_per_N", "m/N", 0, r->hc->C_m_per_N[0][0])                           \
  XX(C12, "C12", "C12_m_per_N", "m/N", 0, r->hc->C_m_per_N[0][1])                           \
  XX(C13, "C13", "C13_m_per_N", "m/N", 0, r->hc->C_m_per_N[0][2])                           \
  XX(C14, "C14", "C14_m_per_N", "m/N", 0, r->hc->C_m_per_N[0][3])                           \
  XX(C22, "C22", "C22_m_per_N", "m/N", 0, r->hc->C_m_per_N[1][1])                           \
  XX(C23, "C23", "C23_m_per_N", "m/N", 0, r->hc->C_m_per_N[1][2])                           \
  XX(C24, "C24", "C24_m_per_N", "m/N", 0, r->hc->C_m_per_N[1][3])                           \
  XX(C33, "C33", "C33_m_per_N", "m/N", 0, r->hc->C_m_per_N[2][2])                           \
  XX(C34, "C34", "C34_m_per_N", "m/N", 0, r->hc->C_m_per_N[2][3])                           \
  XX(C44, "C44", "C44_m_per_N", "m/N", 0, r->hc->C_m_per_N[3][3])                           \
  XX(LIFT_ONSET, "lift_onset", "lift_onset_m_per_s2", "m/s^2", +1,                          \
     KO_KART_QS(r, lift_onset_m_per_s2[0]) > KO_KART_QS(r, lift_onset_m_per_s2[1])          \
         ? KO_KART_QS(r, lift_onset_m_per_s2[0])                                            \
         : KO_KART_QS(r, lift_onset_m_per_s2[1]))                                           \
  XX(LIFT_ONSET_LEFT, "lift_onset_left", "lift_onset_left_m_per_s2", "m/s^2", 0,            \
     KO_KART_QS(r, lift_onset_m_per_s2[0]))                                                 \
  XX(LIFT_ONSET_RIGHT, "lift_onset_right", "lift_onset_right_m_per_s2", "m/s^2", 0,         \
     KO_KART_QS(r, lift_onset_m_per_s2[1]))                                                 \
  XX(WHEELS_DOWN_BRAKING, "wheels_down_braking", "wheels_down_braking_per_quarter_mg",      \
     "m g/4", -1, KO_KART_QS(r, wheels_down_margin[0]))                                     \
  XX(WHEELS_DOWN_ACCEL, "wheels_down_accel", "wheels_down_accel_per_quarter_mg", "m g/4",   \
     -1, KO_KART_QS(r, wheels_down_margin[1]))                                              \
  XX(STEADY_LATERAL_ACCEL, "steady_state_lateral_accel",                                    \
     "steady_state_lateral_accel_m_per_s2", "m/s^2", -1, ko_kart_steady_lateral_accel(r))   \
  XX(CIRCUIT_TIME, "circuit_time", "circuit_time_s", "s", +1, ko_kart_circuit_time(r))

typedef enum {
#define KO_KART_METRIC_ENUM(id, name, column, unit, sense, expr) KO_KART_M_##id,
  KO_KART_METRIC_LIST(KO_KART_METRIC_ENUM)
#undef KO_KART_METRIC_ENUM
  KO_KART_N_METRICS
} ko_kart_metric;

typedef struct ko_kart_metric_info {
  const char *name;   /* "corner_time" */
  const char *column; /* "corner_time_s": the evaluator's metric name */
  const char *unit;   /* "s": the label printed beside a value */
  int sense;          /* +1 minimise, -1 maximise, 0 not an objective */
  double (*extract)(const ko_kart_sample *r); /* SI value, in column's unit */
} ko_kart_metric_info;

/* Row m of the table, or NULL when m is out of range. */
const ko_kart_metric_info *ko_kart_metric_get(int m);
/* Row whose name or column is name (exact), or -1. */
int ko_kart_metric_find(const char *name);
/* Unit label of a metric, objective or column name; "-" when unknown (an
 * analytic f1, a per-load-case stress column). */
const char *ko_kart_metric_unit(const char *name);
/* Sense of a metric name or column: the table's for an objective, else +1. */
int ko_kart_metric_sense(const char *name);
/* Every metric of sample r into out[KO_KART_N_METRICS], in table order. */
void ko_kart_metrics_extract(const ko_kart_sample *r, double *out);

/* Resolves the objectives of kart problem p against the table: each name
 * must be an objective row (sense != 0), else KO_ERR_INPUT at the name's
 * file position with the list of objective names; fills metric_index and
 * the sense (the table's, unless the file set one); checks an objective is
 * not listed twice.  No-op for analytic models. */
ko_status ko_kart_resolve_objectives(ko_problem *p, ko_ctx *ctx);
/* ko_io_read_problem followed by ko_kart_resolve_objectives and
 * ko_kart_setup_starts: the reader every command and benchmark uses.
 * Caller owns *out. */
ko_status ko_kart_read_problem(const char *path, ko_problem **out, ko_ctx *ctx);

/* ===== Set-up variables (src/kart/setup.c, docs/problem-format.md) ========
 * The set-up quantities a problem may vary beside the tube sizes, each a
 * value a designer reads off the kart (ride height: the rise from the kart
 * as drawn, which is where a ride height is measured from), turned into an offset
 * of what the frame and its vehicle block hold: XX(ID, name, geometry,
 * what).  geometry 1: the candidate's frame is re-read with key points moved
 * (ko_io_read_frame_moved) and re-meshed and re-condensed; 0: only the
 * vehicle data change.  One home for the geometry: the frame's points; the
 * set-up variable moves them. */
#define KO_KART_SETUP_LIST(XX)                                                        \
  XX(FRONT_TRACK, "front_track_mm", 1, "front hub centres apart (y): hub_fl, hub_fr "  \
                                       "move out by half the change each")             \
  XX(REAR_TRACK, "rear_track_mm", 1, "rear hub centres apart (y): hub_rl, hub_rr move " \
                                     "out by half the change each (the axle longer)")  \
  XX(CASTER, "caster_deg", 1, "caster of both kingpin axes: each top point moved fore " \
                              "or aft at its height about the bottom point")           \
  XX(KPI, "kingpin_inclination_deg", 1, "inclination of both kingpin axes: each top "   \
                                        "point moved in or out at its height")         \
  XX(SEAT_X, "seat_x_mm", 1, "x of the driver body's reference point (the mass it "     \
                             "carries moves with it; the CG by m_body/m of the change)") \
  XX(RIDE_HEIGHT, "ride_height_mm", 0, "chassis raised above the wheel centres, 0 as "  \
                                       "drawn: the CG height changes by as much")      \
  XX(FRONT_PRESSURE, "front_tire_pressure_bar", 0, "front inflation pressure: the "     \
                                                   "radial stiffness from the table")  \
  XX(REAR_PRESSURE, "rear_tire_pressure_bar", 0, "rear inflation pressure: the radial " \
                                                 "stiffness from the table")

typedef enum {
#define KO_XX(id, name, geometry, what) KO_SETUP_##id,
  KO_KART_SETUP_LIST(KO_XX)
#undef KO_XX
  KO_KART_N_SETUP
} ko_kart_setup_id;

/* Name of a set-up row ("rear_track_mm"), NULL out of range; 1 when the
 * row moves frame points (its geometry column). */
const char *ko_kart_setup_name(int id);
int ko_kart_setup_geometric(int id);

/* The set-up variables of a problem resolved against the base frame and
 * vehicle data.  A plain value: no resources. */
typedef struct ko_kart_setup {
  size_t n;                       /* set-up variables in the problem */
  size_t var[KO_KART_N_SETUP];    /* problem variable index of each */
  int id[KO_KART_N_SETUP];        /* its row of KO_KART_SETUP_LIST */
  double base[KO_KART_N_SETUP];   /* the base frame's value (SI), 0 for ride height */
  int geometry;                   /* 1: some variable moves frame points */
  /* the base frame's points the geometry step moves from (m) */
  double hub_m[KO_NWHEELS][3];
  char hub_point[KO_NWHEELS][KO_NAME_MAX];
  double kingpin_m[2][2][3];      /* [side][0 bottom, 1 top] */
  char body_point[KO_NAME_MAX];   /* the driver body's reference point, "" none */
  double body_m[3];
  double body_mass_kg;            /* lumped mass at that point */
} ko_kart_setup;

/* Resolves the set-up variables of p (kind KO_VAR_SETUP) against the base
 * frame and its vehicle data: an unknown name is KO_ERR_INPUT at the
 * variable's position with the list of names; bounds are checked (with
 * p->regulations: a track within [2/3 of the wheelbase, 1400 mm], DESIGN.md
 * 5; always: a pressure inside a tire table of two entries or more, angles
 * within +-45 deg, a CG height above the ground and between the axles, a
 * YAML frame for the geometry step).  out->n 0 when p has none. */
ko_status ko_kart_setup_resolve(const ko_problem *p, const ko_frame *base,
                                const ko_vehicle *veh, ko_kart_setup *out, ko_ctx *ctx);
/* The frame of design x: p's frame file re-read with the key points the
 * geometry variables move (ko_io_read_frame_moved).  Caller owns *out. */
ko_status ko_kart_setup_frame(const ko_kart_setup *s, const ko_problem *p, const double *x,
                              ko_frame **out, ko_ctx *ctx);
/* Applies the vehicle part of design x to veh, the vehicle data read with
 * the candidate's frame: pressures, the CG height (ride height) and the CG x
 * (seat: body_mass_kg / veh->mass_kg of the seat's change). */
void ko_kart_setup_vehicle(const ko_kart_setup *s, const double *x, ko_vehicle *veh);
/* Sets the start of every set-up variable the file gave none to its base
 * value (the kart as drawn), reading p's frame and vehicle data once;
 * no-op without set-up variables. */
ko_status ko_kart_setup_starts(ko_problem *p, ko_ctx *ctx);
/* Writes design x of sub-problem sub as best.yaml: ko_io_write_design, and
 * for set-up variables the keys a user would paste back (the moved points
 * under overrides.points, the vehicle's cg and tire pressures; the frame
 * and vehicle data read once to place them). */
ko_status ko_kart_write_design(const char *path, const ko_problem *p, size_t sub,
                               const double *x, const char *comment, ko_ctx *ctx);

/* ===== Reading a kart and evaluating candidates =========================== */

/* Reads the frame (YAML or BDF; caller destroys *frame), the vehicle data
 * and the p->n_maneuvers maneuvers (man[KO_PROBLEM_MANEUVERS_MAX]) a kart problem names, with its
 * maneuver_settings applied. */
ko_status ko_kart_read_inputs(const ko_problem *p, ko_frame **frame, ko_vehicle *veh,
                              ko_maneuver *man, ko_ctx *ctx);
/* The vehicle data of problem p on frame (its hubs and kingpin points): the
 * problem's `vehicle` file, else the frame file's block. */
ko_status ko_kart_read_vehicle(const ko_problem *p, const ko_frame *frame, ko_vehicle *veh,
                               ko_ctx *ctx);

/* Puts design x[p->n_vars] (SI) of sub-problem sub on frame f: the
 * switches' presences, and each variable's dimension on its group and on
 * every group that inherits that dimension from it through `parent`
 * (ko_group.inherit) unless a nearer group on the chain has a variable of
 * that dimension itself (docs/problem-format.md, Variables).  Groups f does
 * not have are left alone (the evaluator checks them when it is made). */
void ko_kart_apply_design(const ko_problem *p, size_t sub, const double *x, ko_frame *f);

/* The kart evaluator (src/kart/kart_eval.c, docs/optimisation.md): the
 * inputs borrowed (copied where kept).  Checks the groups the variables and
 * switches name (unknown group, not a tube, not optional: KO_ERR_INPUT at
 * the variable's file position), the load cases of stress constraints and
 * that corner_time has a corner maneuver first (circuit_time: any corner;
 * steady_state_lateral_accel: a circle).  p (objectives resolved,
 * ko_kart_resolve_objectives) must outlive the evaluator.  Metrics: the
 * table's columns in table order, then max_von_mises_Pa:CASE per stress
 * constraint, then per maneuver in order max_lateral_accel_m_per_s2:NAME
 * for each circle and, with two corners or more, corner_time_s:NAME for
 * each corner.  Constraint values, all g <= 0 when met: frame_mass
 * (m - max)/max; stress:CASE (sigma_vM,max - max)/max;
 * torsional_stiffness_min/max (K_min - K)/K_min, (K - K_max)/K_max;
 * wheels_down:PHASE (t_lift - t_allow)/T_phase when a wheel lifted, else
 * -t_allow/T_phase - (min wheel load)/(m g/4), continuous at lift-off
 * (quasi_static: -(smallest four-wheel load)/(m g/4) at the braking or
 * drive limit, ko_kart_quasi_static); no_rollover -1 (a rollover fails the
 * candidate). */
typedef struct ko_kart_inputs {
  const ko_frame *frame;        /* the base frame */
  const ko_vehicle *vehicle;    /* its vehicle data */
  const ko_maneuver *maneuvers; /* [n_maneuvers]; the first gives the objective */
  size_t n_maneuvers;
  int full_mesh;                /* 1: condense and solve the stress cases on the user's mesh
                                   (the reference path); 0: on its straight-run reduction
                                   (ko_frame_reduce, exact, docs/optimisation.md 1) */
} ko_kart_inputs;
ko_status ko_kart_evaluator_create(const ko_problem *p, const ko_kart_inputs *in,
                                   ko_evaluator **out, ko_ctx *ctx);

/* The evaluator problem p asks for (evaluator.c): the kart model, its frame,
 * vehicle data and maneuvers read by ko_kart_read_inputs, or the analytic
 * single- or multi-objective test functions (nlopt_tutorial, rosenbrock,
 * sphere; zdt1, zdt2, dtlz2).  Caller owns *ev (ko_evaluator_destroy).
 * Usable as a ko_evaluator_factory. */
ko_status ko_problem_evaluator_create(const ko_problem *p, ko_evaluator **ev, ko_ctx *ctx);

/* Wall time per stage summed over the evaluations (benchmarks). */
typedef struct ko_kart_timing {
  long long n_evals;    /* evaluator calls */
  long long n_symbolic; /* condenser (pattern + symbolic analysis) builds */
  double condense_s;    /* assembly + factorisation + four solves (+ symbolic builds) */
  double static_s;      /* static load cases of stress constraints */
  double simulate_s;    /* maneuver simulations */
} ko_kart_timing;
ko_status ko_kart_evaluator_timing(const ko_evaluator *ev, ko_kart_timing *out, ko_ctx *ctx);

/* ===== Parameter studies (kartopt study; src/kart/study.c) ===============
 * Dakota's multidimensional and centred parameter studies on a problem's
 * evaluator: per sub-problem (presence combination of the switches), the
 * start point once, then either each design variable in turn over its
 * bounds at n_axis evenly spaced points, x_k = lower + (upper - lower)
 * k/(n_axis-1), the others held at their start values, or a grid of two
 * variables (n_axis x n_axis, the rest at their start values).  Values are
 * continuous, not snapped to the catalogue.  Every evaluation is a row of
 * the run database under a run of its own (ko_rundb_begin_study; seq as
 * below, phase "study"); a study with the same settings resumes, its stored
 * points answered from the database.
 *
 * Point layout: point (sub, local) is at index sub * n_per_sub + local;
 * local 0 is the start point; one-at-a-time local = 1 + v n_axis + k,
 * grid local = 1 + a n_axis + b (a along grid[0], b along grid[1]).  The
 * database row's seq is local. */
typedef struct ko_study_options {
  long n_axis;       /* points per variable (>= 2) */
  int grid[2];       /* variable indices of a grid; grid[0] < 0: one at a time */
  int n_threads;     /* points in parallel (one evaluator per thread); <= 0: 1 */
  ko_rundb *db;      /* borrowed; NULL: no database */
  volatile sig_atomic_t *stop; /* set (Ctrl-C) to stop after the running points */
  /* called under a lock after each point in order: done of total, cached of them */
  void (*progress)(void *user, size_t done, size_t total, size_t cached);
  void *progress_user;
} ko_study_options;

typedef struct ko_study_result {
  size_t n_vars, n_metrics, n_constraints, n_subs, n_axis, n_per_sub, n_points;
  int grid[2];           /* as in the options */
  long long run_id;      /* run row, -1 without a database */
  int resumed;
  size_t n_done;         /* points evaluated or answered (all unless stopped) */
  size_t n_cached, n_failed;
  int interrupted;
  double *x;             /* [n_points][n_vars], SI */
  double *objective;     /* [n_points], NAN when failed */
  double *constraints;   /* [n_points][n_constraints] */
  double *metrics;       /* [n_points][n_metrics], SI, NAN when absent */
  int *feasible;         /* [n_points] */
  ko_status *status;     /* [n_points]; KO_ERR_INTERRUPTED: not run */
} ko_study_result;

/* Runs the study of p through ev (borrowed; more evaluators are made with
 * ko_problem_evaluator_create for extra threads).  The outcome does not
 * depend on n_threads.  A failed candidate is a result (its status), not an
 * error; bad options, a database or a fatal evaluator error are.  Fills *out
 * (free with ko_study_result_free) also on an interruption. */
ko_status ko_study_run(const ko_problem *p, const ko_evaluator *ev, const ko_study_options *opt,
                       ko_study_result *out, ko_ctx *ctx);
void ko_study_result_free(ko_study_result *r);
/* Index of a one-at-a-time point (variable v, position k) and of a grid
 * point (a, b) of sub-problem sub. */
size_t ko_study_axis_index(const ko_study_result *r, size_t sub, size_t v, size_t k);
size_t ko_study_grid_index(const ko_study_result *r, size_t sub, size_t a, size_t b);

/* The smoothness check of a sampled curve y[0..n): the spread max - min of
 * its finite values, the largest step |y[k+1] - y[k]| and its ratio to the
 * larger neighbouring step (|y[k] - y[k-1]|, |y[k+2] - y[k+1]|, those that
 * exist); steps within 1e-9 of the curve's largest |y| count as zero, so a
 * constant curve is smooth and a lone jump between flat parts is not.
 * An isolated point (a spike) has two large steps of opposite sign, which
 * that ratio does not see: spike_at is the interior point whose smaller step
 * exceeds KO_STUDY_ROUGH_RATIO times the larger step outside the pair.
 * rough = ratio > KO_STUDY_ROUGH_RATIO or a spike.  A step next to a failed
 * point is not compared. */
#define KO_STUDY_ROUGH_RATIO 3.0
typedef struct ko_study_smooth {
  double min, max, spread; /* NAN when no value is finite */
  size_t n_failed;         /* non-finite values */
  double step_max;         /* largest step */
  size_t step_at;          /* between y[step_at] and y[step_at + 1] */
  double step_ratio;       /* step_max / larger neighbour; 0 flat; HUGE_VAL flat neighbours */
  size_t spike_at;         /* the isolated point, (size_t)-1 none */
  double spike_ratio;      /* its smaller step / larger step outside */
  int rough;
} ko_study_smooth;
void ko_study_smoothness(const double *y, size_t n, ko_study_smooth *out);

/* The study as one JSON object: settings, counts, the start point's
 * metrics per sub-problem, and per metric its unit, its overall spread and
 * each curve's check (sub-problem, variable or grid line, min, max, spread,
 * largest step ratio, rough), and the list of rough curves (new
 * reference). */
json_t *ko_study_json(const ko_problem *p, const ko_evaluator *ev, const ko_study_result *r);
/* Writes DIR/study.json, per metric DIR/<column>.csv and DIR/<column>.png
 * (one curve per variable and sub-problem against the position in its
 * bounds; a grid: against the first variable, one curve per value of the
 * second) and, one at a time, per variable DIR/var_<name>.png (a panel per
 * objective metric of the table, every metric for models without one,
 * against the variable in its file unit).  ':' in a column becomes '_'. */
ko_status ko_study_write(const char *dir, const ko_problem *p, const ko_evaluator *ev,
                         const ko_study_result *r, ko_ctx *ctx);

/* ===== The parametric study (compare, paper) ===============================
 * The parametric study of several frames on one maneuver (paper, "Road
 * dynamic simulation"): per frame the stiffness (condensation), the first
 * bending and twisting modes of the bare frame, the frame mass and the
 * maneuver's metrics; written as a table (CSV, JSON, Markdown) and overlaid
 * plots.  Used by `kartopt compare` and `kartopt paper`. */
typedef struct ko_compare_row {
  char label[KO_NAME_MAX]; /* file name without directory and extension */
  char path[1024];
  ko_hub_compliance hc;
  double bench_KT_Nmm_per_deg; /* static bench test (case bench-left), NAN without one */
  double frame_mass_kg;
  double bending_Hz;  /* first out-of-plane bending mode, NAN if none found */
  double twisting_Hz; /* first twisting mode, NAN if none found */
  ko_metrics met;     /* met.status: how the maneuver ended */
  double metric[KO_KART_N_METRICS]; /* the metric table's values of this frame */
  ko_history hist;
} ko_compare_row;

typedef struct ko_compare_options {
  double dt_ms;     /* > 0: override the maneuver's time step */
  int plots;        /* write the PNG plots */
  size_t n_modes;   /* elastic modes searched for bending/twisting (0: 12) */
  /* reads a frame file (the CLI's loader shows a BDF's notes); NULL:
   * ko_kart_read_frame */
  ko_status (*load_frame)(const char *path, ko_frame **out, ko_ctx *ctx);
  /* YAML file whose vehicle: block every frame uses (a Nastran deck has
   * none); NULL: each frame file's own block */
  const char *vehicle_path;
} ko_compare_options;

/* Analyses each frame in turn.  A maneuver that ends early (rollover) is
 * recorded in its row, not an error; bad input and FEM failures are.  rows
 * has n entries; free them with ko_compare_rows_free. */
ko_status ko_compare_run(const char *const *frame_paths, size_t n, const ko_maneuver *man,
                         const ko_compare_options *opt, ko_compare_row *rows, ko_ctx *ctx);
void ko_compare_rows_free(ko_compare_row *rows, size_t n);

/* The table as a JSON object {maneuver, rows: [...]} (new reference). */
json_t *ko_compare_json(const ko_compare_row *rows, size_t n, const ko_maneuver *man);
/* Writes DIR/compare.csv, compare.json, compare.md and (opt->plots) the
 * overlaid plots lateral_accel.png, inner_rear_load.png, trajectory.png. */
ko_status ko_compare_write(const char *dir, const ko_compare_row *rows, size_t n,
                           const ko_maneuver *man, const ko_compare_options *opt, ko_ctx *ctx);

/* Index of the inner rear wheel for a run: ko_inner_rear_wheel of the mean
 * a_y over the cornering phase. */
int ko_compare_inner_rear(const ko_history *h, const ko_maneuver *man);

/* ===== The paper's analyses (kartopt paper) ===============================
 * src/kart/paper.c: the static bench test, the free-free modes, the sine
 * validation against the linear bicycle model and the findings of the
 * parametric study (paper Table 2, "Dynamic loading test", Figs. 17-20). */

/* One bench case (paper Table 2, eq. 14): vertical displacement at the
 * loaded and the opposite measured point, and K_T = F b^2 / dy. */
typedef struct ko_paper_bench_side {
  double loaded_dz_mm, opposite_dz_mm;
  double KT_Nmm_per_deg;
} ko_paper_bench_side;
/* Solves torsion case name of f (it needs a torsion node and two measured
 * points, else KO_ERR_INPUT). */
ko_status ko_paper_bench(const ko_frame *f, const char *name, ko_paper_bench_side *out,
                         ko_ctx *ctx);

/* First bending, first and second twisting mode of the free-free frame,
 * and the number of elastic modes up to 350 Hz (the paper counts 37). */
typedef struct ko_paper_modes_summary {
  double bending_Hz, twisting_Hz, twisting2_Hz; /* NAN when not found */
  size_t n_to_350;
} ko_paper_modes_summary;
ko_status ko_paper_modes(const ko_frame *f, ko_paper_modes_summary *out, ko_ctx *ctx);

/* One sine amplitude: kartopt's full model (rear axle without differential,
 * longitudinal slip) and its paper mode (rear tires lateral only, as the
 * paper's model and the bicycle model) beside the linear bicycle model.
 * Series are on the full run's time grid; peaks in deg/s and g, rms
 * differences against the bicycle model.  Owns its arrays
 * (ko_paper_sine_free). */
typedef struct ko_paper_sine {
  double amp_sw_deg, amp_wheel_deg;
  double peak_r[3], peak_ay[3]; /* [0] full, [1] paper mode, [2] bicycle */
  double rms_r[2], rms_ay[2];   /* full and paper mode against the bicycle */
  size_t n;
  double *t, *r[3], *ay[3];
} ko_paper_sine;
/* The sine maneuver base with its amplitude times scale (and the time step
 * dt_ms when > 0) on vehicle veh with hub compliance C. */
ko_status ko_paper_sine_run(const ko_vehicle *veh, const ko_hub_compliance *C,
                            const ko_maneuver *base, double scale, double dt_ms,
                            ko_paper_sine *out, ko_ctx *ctx);
/* DIR/sine_validation.png: yaw rate and lateral acceleration of both runs. */
ko_status ko_paper_sine_plot(const char *dir, const ko_paper_sine s[2], ko_ctx *ctx);
void ko_paper_sine_free(ko_paper_sine *s);

/* A finding on peak lateral accelerations is decided only when the gap
 * exceeds this much (g): below it the configurations are indistinguishable
 * at the simulation's resolution. */
#define KO_PAPER_FINDING_MARGIN_G 0.005

typedef enum {
  KO_PAPER_FINDING_NO = 0,
  KO_PAPER_FINDING_YES = 1,
  KO_PAPER_FINDING_TIE = 2
} ko_paper_finding;

typedef struct ko_paper_findings {
  ko_paper_finding lift_only_stiff; /* 1: only configs 1 and 2 lift the inner rear */
  ko_paper_finding stiff_higher_ay; /* 2: configs 1 and 2 reach the higher peak a_y */
  ko_paper_finding lowest_is_3;     /* 3: the lowest peak a_y is config 3's */
} ko_paper_findings;
/* The paper's three findings on the rows of configurations 1-4. */
ko_paper_findings ko_paper_check_findings(const ko_compare_row r[4]);

/* ===== The designer's report (report.c, docs/report.md) ================== */
enum { KO_REPORT_MAX_VARS = 256 };
/* Writes the report of run run_id (-1: the newest) of the run database at
 * db_path as one self-contained HTML page at html_path; for a kart run
 * also the frame files report-start.yaml and report-best.yaml beside it
 * (the start design, evaluation 0, and the best feasible design), drawn
 * on the page.  A problem file that cannot be read any more leaves a note
 * on the page instead of the frames. */
ko_status ko_kart_report_write(const char *db_path, long long run_id, const char *html_path,
                               ko_ctx *ctx);

/* Reads a frame file: Nastran bulk data for .bdf/.dat, else YAML. */
ko_status ko_kart_read_frame(const char *path, ko_frame **out, ko_ctx *ctx);

/* The elastic chassis of the current candidate (src/kart/elastic.c,
 * docs/vehicle.md 3.5): when veh->chassis is KO_CHASSIS_ELASTIC, the full
 * hub compliance of frame f by c (ko_condenser_run_full; NULL: a condenser
 * of its own, created and destroyed here) handed to sim (ko_sim_set_elastic,
 * after ko_sim_create or ko_sim_set_chassis); nothing when vertical.  Fails
 * as ko_condenser_create, ko_condenser_run_full and ko_sim_set_elastic. */
ko_status ko_kart_set_elastic(ko_sim *sim, const ko_vehicle *veh, ko_condenser *c,
                              const ko_frame *f, ko_ctx *ctx);

#endif
