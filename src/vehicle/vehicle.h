/* kartopt vehicle: tires, steering kinematics, elastic load transfer, the
 * planar equations of motion, maneuvers and their metrics (DESIGN.md
 * 3.5-3.9).  Pure kernels: structs and arrays in, numbers out; no files, no
 * printing.  SI units; axes x forward, y left, z up; wheels KO_FL, KO_FR,
 * KO_RL, KO_RR from core/core.h.  A positive steer angle turns left.
 *
 * This header is the contract between the quasi-static part (tires,
 * steering, load transfer: tire.c, steering.c, load_transfer.c) and the
 * dynamic part (eom.c, maneuver.c, simulate.c, metrics.c). */
#ifndef KO_VEHICLE_H
#define KO_VEHICLE_H

#include <stddef.h>

#include "core/core.h"

/* ===== Tires (DESIGN.md 3.5) ============================================ */
typedef enum { KO_TIRE_BILINEAR = 0, KO_TIRE_MAGIC = 1 } ko_tire_model;

enum { KO_TIRE_TABLE_MAX = 16 };

typedef struct ko_tire {
  ko_tire_model model;
  double radius_m;
  /* radial stiffness against inflation pressure (linear interpolation) */
  double table_pressure_Pa[KO_TIRE_TABLE_MAX];
  double table_k_N_per_m[KO_TIRE_TABLE_MAX];
  size_t n_table;
  double pressure_Pa;            /* inflation pressure in use */
  double speed_stiffening_s_per_m; /* k(v) = k0 (1 + c v) */
  /* bilinear (paper Fig. 6): Fy = -c_alpha * min(Fz, Fz_sat) * clamp(alpha, +-alpha_sat) */
  double bl_cornering_per_rad;   /* N of Fy per N of Fz per rad */
  double bl_alpha_sat_rad;
  double bl_fz_sat_N;
  double bl_mu_x;                /* longitudinal friction for the ellipse */
  double bl_slip_stiffness;      /* N of Fx per N of Fz per unit slip ratio */
  /* Magic Formula (Pacejka 2012, Lot & Dal Bianco 2016 coefficients) */
  double Fz0_N, lambda_Fz0;
  double pCy1, pDy1, pEy1, pKy1, pKy2, pKy4;
  /* load-sensitive peak friction mu_y = (pDy1 + pDy2 dfz)(1 - pDy3 gamma^2);
   * camber terms of the lateral force (Pacejka 2006, eqs. 4.E19-4.E30, in
   * the adapted ISO axes): curvature (1 - (pEy3 + pEy4 gamma) sgn alpha_y),
   * cornering stiffness (1 - pKy3 |gamma|), horizontal shift pHy3 gamma,
   * camber thrust F_z (pVy3 + pVy4 dfz) gamma.  All 0 by default (Lot 2016
   * measured none; docs/vehicle.md 1.4). */
  double pDy2, pDy3, pEy3, pEy4, pKy3, pHy3, pVy3, pVy4;
  double pCx1, pDx1, pEx1, pKx1, pKx2, pKx3;
  double rBx1, rCx1, rBy1, rCy1;
} ko_tire;

/* Radial stiffness (N/m) at the tire's pressure and forward speed vx. */
double ko_tire_radial_stiffness(const ko_tire *t, double vx_m_per_s);
/* Combined-slip forces in the wheel frame.  slip_angle_rad = atan(v_lat/|v_long|)
 * of the contact patch; Fy opposes it (alpha > 0 gives Fy < 0).  slip_ratio =
 * (omega r - v_long)/|v_long| (> 0 driving gives Fx > 0).  Fz <= 0 gives zero
 * forces.  Never NaN for finite inputs. */
void ko_tire_forces(const ko_tire *t, double Fz_N, double slip_angle_rad, double slip_ratio,
                    double *Fx_N, double *Fy_N);
/* As ko_tire_forces with the wheel's camber (inclination) angle camber_rad:
 * the rotation of the wheel plane about the body's +x axis (top toward -y
 * positive), Pacejka's gamma.  The Magic Formula applies its camber terms
 * (docs/vehicle.md 1.4); the bilinear model has none (camber ignored).
 * camber_rad = 0 gives ko_tire_forces exactly. */
void ko_tire_forces_camber(const ko_tire *t, double Fz_N, double slip_angle_rad,
                           double slip_ratio, double camber_rad, double *Fx_N, double *Fy_N);
/* ko_tire_forces_camber of the four wheels in one pass (wheel order FL,
 * FR, RL, RR; front the tire of wheels 0 and 1, rear of 2 and 3): the two
 * tires of an axle are evaluated together, in loops the compiler
 * vectorises, with the same values as four ko_tire_forces_camber calls,
 * bit for bit. */
void ko_tire_forces_four(const ko_tire *front, const ko_tire *rear, const double Fz_N[4],
                         const double slip_angle_rad[4], const double slip_ratio[4],
                         const double camber_rad[4], double Fx_N[4], double Fy_N[4]);
/* The largest longitudinal force (N, >= 0) the tire can transmit at load
 * Fz_N and slip angle slip_angle_rad, over all slip ratios (Magic Formula:
 * G_xa(alpha) D_x; bilinear: mu_x Fz / sqrt(1 + (alpha/alpha_sat)^2), its
 * ellipse scaling with the slip ratio saturated).
 * Fz <= 0 or non-finite input gives 0. */
double ko_tire_peak_fx(const ko_tire *t, double Fz_N, double slip_angle_rad);
/* Defaults of DESIGN.md section 5 (Lot & Dal Bianco 2016): Magic Formula
 * model, radius 0.139 m, radial stiffness 64.5 N/mm front / 61.3 N/mm rear
 * (one-entry table at 0.8 bar), no speed stiffening; bilinear parameters
 * matched to the Magic Formula near the static load (docs/vehicle.md).
 * rear: 0 front tire, 1 rear tire. */
void ko_tire_defaults(ko_tire *t, int rear);

/* ===== Steering (DESIGN.md 3.6, paper eq. 13) ============================ */
/* The kingpin axis of one front wheel and the geometry derived from it (all in
 * chassis coordinates, m and rad; docs/vehicle.md 2.2).  Filled by
 * ko_steering_set_kingpin from two points on the axis, the wheel centre and
 * the loaded radius; the derived angles and lengths are outputs, never
 * inputs. */
typedef struct ko_kingpin {
  double bottom_m[3]; /* lower kingpin point, on the axis */
  double u[3];        /* unit axis from bottom to top (u_z > 0) */
  double centre_m[3]; /* wheel centre (hub point) at zero steer */
  double radius_m;    /* loaded radius: the contact point lies this far below the centre */
  double caster_rad;  /* side view: top toward the rear positive, atan(-u_x / u_z) */
  double kpi_rad;     /* front view: top toward the kart's centre positive */
  double spindle_m;   /* wheel centre outboard of the axis, at the centre's height */
  double spindle_lead_m; /* wheel centre ahead of the axis, at the centre's height */
  double scrub_m;     /* ground offset: contact point outboard of the axis's ground point */
  double trail_m;     /* mechanical trail: the axis's ground point ahead of the contact point */
} ko_kingpin;

typedef struct ko_steering {
  /* Planar four-bar per side (top view, chassis x-y, m), index 0 left 1 right:
   * column pivot A, tie-rod inner joint C (on the column arm, at zero steer),
   * tie-rod outer joint D (on the steering arm, at zero steer), kingpin B
   * (where the kingpin axis crosses the wheel centre's height). */
  double column_xy_m[2];
  double inner_xy_m[2][2];
  double outer_xy_m[2][2];
  double kingpin_xy_m[2][2];
  ko_kingpin kingpin[2]; /* kingpin axis of each front wheel, [0] left [1] right */
  double max_wheel_rad;  /* limit of the steering-wheel angle range */
} ko_steering;

/* Wheel angles (rad, [0] left, [1] right) for a steering-wheel angle, by the
 * closure of each four-bar.  KO_ERR_INPUT if the linkage cannot close. */
ko_status ko_steering_wheel_angles(const ko_steering *s, double steering_wheel_rad,
                                   double wheel_rad[2], ko_ctx *ctx);
/* The four-bar map tabulated once per vehicle (docs/vehicle.md 2.4): the
 * wheel angles at nodes spaced about KO_FOURBAR_STEP_RAD over the
 * steering-wheel range [-max_wheel_rad, max_wheel_rad], with their slopes
 * dphi/dtheta from the implicit derivative of the closure, interpolated by
 * cubic Hermite (error at most h^4/384 max|d4 phi/d theta4|).  An interval
 * whose interpolant differs from the closure by more than KO_FOURBAR_TOL_RAD
 * at its midpoint or quarter points (near the closure limit, where the slope
 * grows without bound) is evaluated by the closure itself. */
#define KO_FOURBAR_STEP_RAD (0.05 * KO_DEG)
#define KO_FOURBAR_TOL_RAD 1e-10
typedef struct ko_fourbar_table ko_fourbar_table;
/* KO_ERR_INPUT if s->max_wheel_rad is not positive or the linkage does not
 * close on the range; KO_ERR_NOMEM.  Copies s.  *out NULL on failure. */
ko_status ko_fourbar_table_create(const ko_steering *s, ko_fourbar_table **out, ko_ctx *ctx);
void ko_fourbar_table_destroy(ko_fourbar_table **t);
/* Wheel angles (rad, [0] left, [1] right) at a steering-wheel angle (clamped
 * to the range): ko_steering_wheel_angles within KO_FOURBAR_TOL_RAD. */
void ko_fourbar_table_eval(const ko_fourbar_table *t, double steering_wheel_rad,
                           double wheel_rad[2]);
/* Intervals (of how many, *n_out when not NULL) evaluated by the closure. */
size_t ko_fourbar_table_exact_intervals(const ko_fourbar_table *t, size_t *n_out);
/* The kingpin axis of side (0 left, 1 right) through bottom_m and top_m, the
 * wheel centre centre_m and the loaded radius radius_m (m): fills
 * s->kingpin[side] with the derived caster, kingpin inclination, spindle
 * length, scrub radius and mechanical trail (docs/vehicle.md 2.2) and sets
 * the four-bar's kingpin B to the axis at the centre's height.  The ground is
 * the plane radius_m below the centre; the wheel stands upright with its spin
 * axis along y at zero steer.  KO_ERR_INPUT if the top point is not above the
 * bottom one, the axis leans more than 60 deg from the vertical, or the
 * radius is not positive. */
ko_status ko_steering_set_kingpin(ko_steering *s, int side, const double bottom_m[3],
                                  const double top_m[3], const double centre_m[3],
                                  double radius_m, ko_ctx *ctx);
/* Vertical kingpin axes through both four-bar kingpins B (no caster, no
 * inclination; the linkage and the wheel centres unchanged): turning a wheel
 * moves no contact point up or down, no jacking. */
void ko_steering_upright(ko_steering *s);
/* Vertical motion of each front contact point relative to the chassis (m, [0]
 * FL, [1] FR; down negative) from turning each wheel by wheel_rad about its
 * kingpin axis: the wheel centre and the spin axis turned by Rodrigues'
 * rotation, the contact point the lowest point of the wheel's loaded-radius
 * circle (docs/vehicle.md 2.2).  This is s_i of DESIGN.md 3.7. */
void ko_steering_hub_heights(const ko_steering *s, const double wheel_rad[2],
                             double dz_m[2]);
/* The same from the wheel angles' cosines and sines (the equations of
 * motion have them already), the same numbers. */
void ko_steering_hub_heights_cs(const ko_steering *s, const double cos_w[2],
                                const double sin_w[2], double dz_m[2]);
/* The largest steering-wheel angle (rad, at most limit_rad) up to which both
 * four-bars close in both directions, to 1e-6 rad; 0 if the linkage does
 * not close at a small angle. */
double ko_steering_closure_limit(const ko_steering *s, double limit_rad);
/* The reference column pivot (chassis x-y, m): 15 mm behind the centre of the
 * front hubs (docs/vehicle.md 2.3). */
void ko_steering_reference_column(const double hub_fl_xy_m[2], const double hub_fr_xy_m[2],
                                  double column_xy_m[2]);
/* The reference four-bar (docs/vehicle.md 2.3) on the kingpins B already set
 * (ko_steering_set_kingpin) and the column pivot column_xy_m (m): steering
 * arms 90 mm long aimed from each B at the rear axle centre (rear_axle_x_m,
 * Jeantaud), tie-rod inner joints 75 mm behind the column pivot and 12 mm
 * either side of it. */
void ko_steering_reference_linkage(ko_steering *s, const double column_xy_m[2],
                                   double rear_axle_x_m);
/* The reference front end (docs/vehicle.md 2.3, docs/paper-kart.md) on the
 * given front hub centres (chassis x-y, m) at the height of the loaded radius
 * 0.139 m: kingpin axes with caster 17 deg and inclination 12 deg crossing
 * the hub height 90 mm inboard of the hubs, rearward steering arms aimed at
 * the rear axle centre (rear_axle_x_m), column plate 15 mm behind the front
 * axle; steering-wheel range the linkage's closure limit, at most 45 deg. */
void ko_steering_reference(ko_steering *s, const double hub_fl_xy_m[2],
                           const double hub_fr_xy_m[2], double rear_axle_x_m);
/* The reference front end with its own kingpin geometry: axes crossing the
 * hub height spindle_m (m) inboard of the hubs, caster caster_rad and
 * inclination kpi_rad; the rest as ko_steering_reference.  To first order
 * the front jacking is spindle_m sin(caster_rad) per rad of steer
 * (DESIGN.md 3.6). */
void ko_steering_reference_geometry(ko_steering *s, const double hub_fl_xy_m[2],
                                    const double hub_fr_xy_m[2], double rear_axle_x_m,
                                    double spindle_m, double caster_rad, double kpi_rad);
/* Ackermann percentage of a pair of wheel angles: 100 (delta_in - delta_out) /
 * (delta_in,Ackermann(delta_out) - delta_out), with cot(delta_out) -
 * cot(delta_in,Ack) = kingpin track / wheelbase.  0 for straight ahead. */
double ko_steering_ackermann_percent(const ko_steering *s, double wheelbase_m,
                                     const double wheel_rad[2]);

/* ===== The vehicle ======================================================== */
/* How the frame's compliance enters the handling model (docs/vehicle.md 3.5):
 * vertical, the 4x4 hub compliance of the load transfer only (DESIGN.md
 * 3.7); elastic, also the tire forces' lateral, longitudinal and moment
 * loads through the full hub compliance, whose hub camber and toe feed the
 * tires. */
typedef enum { KO_CHASSIS_VERTICAL = 0, KO_CHASSIS_ELASTIC = 1 } ko_chassis_model;

typedef struct ko_vehicle {
  double mass_kg;        /* kart plus driver */
  double Iz_kg_m2;       /* yaw inertia about the CG */
  double cg_xy_m[2];     /* CG in chassis coordinates */
  double cg_height_m;    /* above the ground */
  double hub_xy_m[KO_NWHEELS][2]; /* hub centres in chassis coordinates (from the frame) */
  ko_tire tire[2];       /* [0] front, [1] rear */
  ko_steering steering;
  double axle_inertia_kg_m2; /* rear axle with wheels, about its axis */
  double drive_torque_max_N_m; /* at the axle */
  double brake_torque_max_N_m; /* at the axle */
  double engine_power_W;       /* 0: torque limit only */
  double CdA_m2;               /* 0: no drag */
  double air_density_kg_per_m3;
  double rolling_resistance;   /* coefficient, 0: none */
  int paper_mode;              /* 1: no rear longitudinal slip (paper) */
  ko_chassis_model chassis;    /* how the frame's compliance enters (default vertical) */
} ko_vehicle;

/* The paper's Table 1 kart with the Lot 2016 set-up (DESIGN.md 5): origin at
 * the front axle centre, front hubs at x 0, y +-0.48 m, rear hubs at x
 * -1.095 m, y +-0.58 m, CG 0.625 m behind the front axle, 0.246 m high, 135
 * kg, Iz 11 kg m^2; Magic Formula tires; the reference steering linkage; rear
 * axle 0.2 kg m^2, brake 200 N m, engine 20.1 kW with 8.15 gear ratio (drive
 * torque limit 250 N m at the axle), no drag (CdA 0.7 m^2 only when set),
 * no rolling resistance, paper_mode 0. */
void ko_vehicle_defaults(ko_vehicle *v);
/* Mean front hub x minus mean rear hub x (m). */
double ko_vehicle_wheelbase(const ko_vehicle *v);

/* ===== Elastic load transfer (DESIGN.md 3.7) ============================ */
typedef struct ko_wheel_loads {
  double Fz_N[KO_NWHEELS];
  double gap_m[KO_NWHEELS]; /* lift height of a wheel off the ground, 0 in contact */
  /* rigid motion of the mass body from the unloaded state (DESIGN.md 3.7):
   * heave up, pitch about +y (nose down > 0), roll about +x (left up > 0) */
  double heave_m, pitch_rad, roll_rad;
  unsigned contact;         /* bit i set: wheel i on the ground */
} ko_wheel_loads;

/* Workspace with the per-contact-set matrices of one candidate (chassis
 * compliance C_ch, tire stiffnesses, geometry).  Copies what it needs.
 * Fails: KO_ERR_INPUT (non-positive mass or stiffness, C_ch not finite and
 * symmetric, hubs that cannot carry the body), KO_ERR_NOT_SPD (C_ch + C_t
 * not positive definite), KO_ERR_NOMEM; *out NULL.  Equations and cost in
 * docs/vehicle.md 3. */
typedef struct ko_load_transfer ko_load_transfer;
ko_status ko_load_transfer_create(
    // input:
    const ko_vehicle *v,               // mass, CG, hub positions
    const ko_hub_compliance *chassis,  // C_ch = chassis->C_m_per_N (m/N); zeros: rigid
    const double k_tire_N_per_m[4],    // radial tire stiffness per wheel, > 0
    // output:
    ko_load_transfer **out,            // free with ko_load_transfer_destroy
    ko_ctx *ctx);
void ko_load_transfer_destroy(ko_load_transfer **lt);
/* Changes the tire stiffnesses (speed stiffening) and rebuilds the matrices. */
ko_status ko_load_transfer_set_tires(ko_load_transfer *lt, const double k_tire_N_per_m[4],
                                     ko_ctx *ctx);
/* Loads for body-frame CG accelerations ax, ay (m/s^2) and hub height changes
 * s_m (steering jacking, [4], rear zero; NULL: none).  Two or fewer wheels on
 * the ground is KO_ERR_ROLLOVER (out still filled with the last contact set's
 * solution); non-finite input is KO_ERR_NUMERIC.  A few dozen flops (about
 * 0.2 us) when all four wheels or the first set of three carry the kart. */
ko_status ko_load_transfer_solve(ko_load_transfer *lt, double ax, double ay,
                                 const double s_m[4], ko_wheel_loads *out, ko_ctx *ctx);

/* Loads of the four-wheel contact set (DESIGN.md 3.7) for accelerations ax,
 * ay (m/s^2) and hub heights s_m ([4]; NULL: none), not clamped: a wheel
 * that would lift carries a negative load, so the loads are affine in (ax,
 * ay, s) and continuous through lift-off.  KO_ERR_NUMERIC on non-finite
 * input. */
ko_status ko_load_transfer_four_wheel(const ko_load_transfer *lt, double ax, double ay,
                                      const double s_m[4], double F_N[4], ko_ctx *ctx);

/* Where the inner rear wheel of a steady turn leaves the ground. */
typedef struct ko_lift_onset {
  int inner;                 /* KO_RL turning left, KO_RR turning right */
  double ay_m_per_s2;        /* signed a_y (> 0 left) at which the inner rear's load
                              * reaches zero on four wheels; +-INFINITY when that
                              * load does not fall in this turn; a value of the
                              * other sign: lifted already at a_y = 0 */
  int first_wheel;           /* the wheel whose load reaches zero first in this turn
                              * (-1: none falls) */
  double first_ay_m_per_s2;  /* and its a_y */
} ko_lift_onset;
/* Lift onset in closed form (docs/vehicle.md 3.4): for fixed hub heights
 * s_m (the steer's jacking, [4], NULL none) and longitudinal acceleration
 * ax, the four-wheel loads are affine in a_y (DESIGN.md 3.7), so the a_y at
 * which the inner rear's load reaches zero is one division.  turn > 0 a left
 * turn (a_y > 0), else a right turn.  Exact for the solver
 * ko_load_transfer_solve: below the onset all four wheels carry the kart. */
ko_status ko_load_transfer_lift_onset(const ko_load_transfer *lt, double ax,
                                      const double s_m[4], int turn, ko_lift_onset *out,
                                      ko_ctx *ctx);
/* The straight-ahead longitudinal acceleration limit (m/s^2) of the rear
 * axle (docs/vehicle.md 3.4): drive 1, the drive torque limit or the rear
 * tires' grip (ko_tire_peak_fx at zero slip angle, at the rear loads the
 * acceleration itself gives), whichever is lower, over m (> 0); drive 0 the
 * same with the brake torque (< 0).  The engine power limit is not applied
 * (it binds only above P / F_x, about 30 m/s on the reference kart). */
ko_status ko_load_transfer_straight_limit(const ko_load_transfer *lt, const ko_vehicle *v,
                                          int drive, double *ax_m_per_s2, ko_ctx *ctx);

/* ===== Elastic chassis: the full hub compliance (docs/vehicle.md 3.5) =====
 * Per hub, five generalised DOFs in this order: vertical z, lateral y and
 * longitudinal x translation, camber (rotation about x) and toe (rotation
 * about z), on the clamped mass body of DESIGN.md 3.3 (the order of fem's
 * ko_condenser_run_full).  Index of DOF d of wheel w: KO_EL_NDOF w + d. */
enum { KO_EL_Z = 0, KO_EL_Y = 1, KO_EL_X = 2, KO_EL_CAMBER = 3, KO_EL_TOE = 4, KO_EL_NDOF = 5 };
enum { KO_EL_N = KO_EL_NDOF * KO_NWHEELS };
typedef struct ko_elastic_chassis {
  /* C[i][j]: DOF i under the unit force (N) or moment (N m) on DOF j; m/N,
   * m/(N m), rad/N, rad/(N m); symmetric */
  double C[KO_EL_N][KO_EL_N];
} ko_elastic_chassis;
/* What the tire forces do to the hubs through the full compliance. */
typedef struct ko_hub_deflection {
  double dz_m[KO_NWHEELS];       /* vertical hub motion from the non-vertical loads only
                                  * (the vertical loads' part is the load transfer's) */
  double camber_rad[KO_NWHEELS]; /* hub rotation about +x, all loads */
  double toe_rad[KO_NWHEELS];    /* hub rotation about +z (left > 0), all loads */
} ko_hub_deflection;
/* Generalised hub loads G (ko_elastic_chassis order) of the contact forces:
 * wheel i's vertical load Fz_N[i] and body-frame horizontal forces
 * Fx_N[i], Fy_N[i] act at the contact point radius_m[i] below the hub
 * centre, so the hub carries (F_x, F_y, F_z) and the moment about x
 * M_x = r F_y; M_y = -r F_x turns the wheel about its spin axis (bearing,
 * drive line) and M_z = 0 (no self-aligning moment modelled). */
void ko_elastic_hub_loads(const double Fz_N[4], const double Fx_N[4], const double Fy_N[4],
                          const double radius_m[4], double G[KO_EL_N]);
/* The hub deflections C G (docs/vehicle.md 3.5). */
void ko_elastic_deflect(const ko_elastic_chassis *el, const double G[KO_EL_N],
                        ko_hub_deflection *out);
/* The elastic coupling of the algebraic loop converges when no hub
 * deflection (m or rad) changes by more than this between iterations. */
#define KO_ELASTIC_TOL 1e-9

/* ===== Equations of motion, maneuvers, metrics (DESIGN.md 3.8-3.9) ========
 * Implemented in eom.c, maneuver.c, simulate.c and metrics.c; the
 * equations, the integrator, the driver model and every metric are written
 * out with their sources in docs/dynamics.md.
 *
 * Use (one workspace per candidate, many runs):
 *   ko_sim *sim;  ko_sim_create(&veh, &hc, &sim, ctx);         // hc from ko_fem_condense
 *   ko_metrics m; ko_sim_run(sim, &maneuver, &m, NULL, ctx);   // no history
 *   ko_sim_set_chassis(sim, &next_hc, ctx);                    // next candidate
 *   ko_sim_destroy(&sim);
 * (compiled and checked in tests/vehicle/test_example.c)
 * ko_sim_run returns KO_OK when the maneuver ran to its end; KO_ERR_ROLLOVER
 * (two wheels or fewer on the ground at the converged loads of an accepted
 * step), KO_ERR_SPIN (open loop: body slip angle past max_sideslip_rad),
 * KO_ERR_NUMERIC (a non-finite state) or
 * KO_ERR_NOT_CONVERGED (algebraic loop, with the elastic chassis its hub
 * deflections too) stop the run; KO_ERR_INPUT when the vehicle's chassis
 * is elastic and ko_sim_set_elastic was not called for this chassis, or
 * with lag 1: the metrics then hold
 * what was reached and metrics.status that code, and ctx the message. */

typedef enum { KO_INTEGRATOR_RK4 = 0, KO_INTEGRATOR_EULER = 1 } ko_integrator;
/* How the steering command reaches the front wheels. */
typedef enum {
  KO_STEER_LINKAGE = 0,  /* the four-bar of each side (ko_steering_wheel_angles) */
  KO_STEER_PARALLEL = 1, /* both wheels at the same angle (no Ackermann) */
} ko_steer_model;
/* What a prescribed steer angle is. */
typedef enum {
  KO_STEER_AT_WHEEL = 0,          /* mean front road-wheel angle */
  KO_STEER_AT_STEERING_WHEEL = 1, /* steering-wheel angle (parallel: ratio 1) */
} ko_steer_input;

typedef struct ko_sim_options {
  double dt_s;              /* fixed step (default 1e-3) */
  ko_integrator integrator; /* default RK4 */
  int lag;                  /* 1: loads from the previous step's accelerations */
  double loop_tol_m_per_s2; /* fixed-point tolerance on a_x, a_y (default 1e-5) */
  int loop_max_iter;        /* default 50 */
  int paper_mode;           /* -1: as the vehicle says; 0 or 1: override */
  double speed_gain_per_s;  /* speed control F = m k (v_ref - v_x) (default 4) */
  ko_steer_model steer_model;
  int speed_stiffening;     /* 1: tire radial stiffness follows the speed */
  double min_speed_m_per_s; /* floor of the slip denominators (default 1) */
  double slip_limit;        /* driver's brake/throttle modulation: axle torque
                             * faded out between 0.5 and 1 times this slip
                             * ratio of the rear wheels in contact, weighted
                             * by their loads (default 0.08; 0: off) */
  int event_location;       /* 1 (default): the closed-loop corner's speed
                             * switches located inside the step (RK4) */
  int slow_rhs;             /* 1: the four-bar by its closure and the path's
                             * constants at every call (the reference the
                             * tabulated default is checked against) */
  int slow_search;          /* 1: the corner-speed scan from the bracket's
                             * low end instead of from the friction estimate
                             * (the reference the default is checked
                             * against; docs/dynamics.md 5) */
} ko_sim_options;
void ko_sim_options_default(ko_sim_options *o);

/* ----- Maneuvers (objectives/maneuvers/NAME.yaml, ko_io_read_maneuver) ----- */
typedef enum {
  KO_MANEUVER_SINE = 0,   /* sine steer at constant target speed */
  KO_MANEUVER_TABLE = 1,  /* prescribed steer and speed tables, named phases */
  KO_MANEUVER_CORNER = 2, /* closed loop: path, driver, fastest corner speed */
  KO_MANEUVER_CIRCLE = 3, /* constant radius, slowly rising speed */
} ko_maneuver_kind;

typedef enum {
  KO_PHASE_OTHER = 0, KO_PHASE_BRAKING = 1, KO_PHASE_CORNERING = 2,
  KO_PHASE_ACCELERATION = 3,
} ko_phase_role;

enum { KO_MANEUVER_TABLE_MAX = 256, KO_MANEUVER_PHASES_MAX = 8 };
/* The longest a maneuver may simulate (s): its duration, table end or a
 * corner's time limit.  A kart's maneuver lasts seconds and a lap a minute
 * or two; the bound keeps a run that crawls (a corner's exit gate out of
 * reach at a low speed) to minutes of computing (docs/limits.md). */
#define KO_MANEUVER_MAX_TIME_S 600.0
/* The most time steps one run may take (its duration over its step, the
 * step as the maneuver file or an override such as --dt-ms sets it). */
#define KO_MANEUVER_MAX_STEPS 1e7

typedef struct ko_phase {
  char name[KO_NAME_MAX];
  ko_phase_role role;
  double t0_s, t1_s; /* time window (table maneuvers) */
} ko_phase;

/* Corner path (closed loop): entry straight along +x from the origin, an arc
 * of radius R through angle (> 0 turns left), an exit straight. */
typedef struct ko_corner_path {
  double entry_m, radius_m, angle_rad, exit_m, track_width_m;
} ko_corner_path;

typedef struct ko_maneuver {
  char name[KO_NAME_MAX];
  ko_maneuver_kind kind;
  ko_steer_input steer_input;
  ko_sim_options sim;
  double duration_s;     /* open loop: end time; closed loop: time limit */
  double speed0_m_per_s; /* initial speed (sine: also the target) */
  /* sine: steer = A sin(2 pi (t - t0)/T) for t >= t0 (n_cycles > 0: then 0) */
  double sine_amplitude_rad, sine_period_s, sine_start_s;
  double sine_cycles;
  /* table: piecewise-linear steer(t) and speed(t) */
  size_t n_table;
  double table_t_s[KO_MANEUVER_TABLE_MAX];
  double table_steer_rad[KO_MANEUVER_TABLE_MAX];
  double table_speed_m_per_s[KO_MANEUVER_TABLE_MAX];
  ko_phase phases[KO_MANEUVER_PHASES_MAX];
  size_t n_phases;
  /* corner (closed loop) and circle */
  ko_corner_path path;
  double preview_time_s, preview_min_m; /* pure-pursuit look-ahead max(min, T v) */
  double max_steer_rad;                 /* driver's road-wheel angle limit */
  double brake_decel_m_per_s2;          /* speed strategy: planned braking */
  double exit_speed_m_per_s;            /* target on the exit straight */
  /* corner-speed search (docs/dynamics.md 5): scan from lo upwards in steps
   * of speed_step to the first speed whose edge margin is <= 0 (at most hi),
   * then Brent's method on the margin to speed_tol; the corner time's
   * minimum below that root by Brent's minimiser to speed_min_tol */
  double speed_lo_m_per_s, speed_hi_m_per_s, speed_step_m_per_s, speed_tol_m_per_s;
  double speed_min_tol_m_per_s;
  double corner_speed_m_per_s;          /* > 0: run at this corner speed, no search */
  double gate_in_m, gate_out_m;         /* gate stations along the path */
  double edge_margin_m;                 /* CG to track edge; < 0: half the widest track */
  double max_sideslip_rad;              /* |atan(v_y/v_x)| above this: a spin (every
                                         * kind; open loop: status KO_ERR_SPIN) */
  double lift_onset_sw_rad;             /* > 0: steering-wheel angle of the quasi-static
                                         * lift onset (src/kart); 0: the cornering
                                         * phase's mean |angle| of the run */
  /* circle: radius path.radius_m, target speed speed0 + ramp t up to speed_end */
  double ramp_m_per_s3, speed_end_m_per_s;
  double fit_ay_lo_m_per_s2, fit_ay_hi_m_per_s2; /* understeer fit range */
  double fit_from_s;                    /* fit samples after this (start transient) */
  double circle_max_offset_m;           /* the kart has left the circle */
} ko_maneuver;
/* Defaults of every field for kind (the reader starts from these). */
void ko_maneuver_default(ko_maneuver *m, ko_maneuver_kind kind);
/* Number of phases the run reports and their names/roles in
 * out[KO_MANEUVER_PHASES_MAX] (table: the file's phases; corner: entry,
 * cornering, exit; sine, circle: one). */
size_t ko_man_phases(const ko_maneuver *m, ko_phase *out);

/* ----- Metrics and time histories ----- */
typedef struct ko_phase_metrics {
  char name[KO_NAME_MAX];
  ko_phase_role role;
  double t0_s, t1_s;           /* first and last sample in the phase */
  double peak_lateral_accel_g;
  double min_load_N[KO_NWHEELS];
  double lift_time_s;          /* time with any wheel off the ground */
  double inner_rear_lift_time_s;
} ko_phase_metrics;

typedef struct ko_metrics {
  ko_status status;
  double t_end_s;
  size_t n_steps;
  double peak_lateral_accel_g;      /* max |a_y| / g over the run */
  double peak_yaw_rate_rad_per_s;   /* max |r| */
  /* inner rear wheel (RL turning left, RR turning right, by the sign of a_y)
   * during the cornering phase(s) (sine, circle: the whole run) */
  double inner_rear_lift_time_s;
  double inner_rear_max_lift_m;
  double inner_rear_min_load_N;     /* NaN when the run has no cornering sample */
  double min_load_N[KO_NWHEELS];    /* over the run */
  double lift_time_not_cornering_s; /* any wheel off in braking/acceleration/other */
  /* closed-loop corner */
  double corner_time_s;             /* entry gate to exit gate, at corner_speed: the
                                     * shortest over the feasible speeds */
  double corner_speed_m_per_s;      /* the time-optimal corner speed (search) */
  double corner_speed_limit_m_per_s; /* the root of the edge margin in the speed
                                      * (the feasibility limit) */
  double corner_speed_limit_bracket_m_per_s; /* width of the speed bracket that
                                      * holds the limit: below the search's
                                      * tolerance when the corner time needs it
                                      * (docs/dynamics.md 5), wider otherwise */
  int corner_speed_at_bracket;      /* 1: the bracket's upper end stayed inside */
  int corner_speed_at_limit;        /* 1: the time still falls at the limit, so the
                                     * time-optimal speed is the limit */
  double edge_margin_m;             /* min over the run of the margin to the limit
                                     * (docs/dynamics.md 5), >= -KO_MARGIN_STOP_M */
  double max_track_offset_m;        /* max |CG offset| from the centre line */
  double max_sideslip_rad;          /* max |atan(v_y / v_x)| (v_x <= 0: pi/2) */
  int time_limit_reached;           /* corner: the run ended at its time limit
                                     * (duration_s) before the exit gate */
  int inside_track;                 /* 1: edge_margin_m >= 0 (offset <= half width
                                     * - margin, sideslip <= max_sideslip, exit gate
                                     * reached), no rollover */
  size_t n_runs;                    /* simulations made (root search and time
                                     * minimisation, each speed once) */
  /* circle */
  double understeer_gradient_rad_per_m_s2; /* d(delta - L/rho)/d a_y (fit) */
  double max_lateral_accel_g;              /* circle: held on the circle */
  /* cornering phase(s): time-weighted means of |steering-wheel angle| and of
   * |mean front road-wheel angle| (rad); NaN without a cornering sample */
  double cornering_steer_sw_rad;
  double cornering_steer_rad;
  /* algebraic loop: load-transfer solves per evaluation of the equations */
  double mean_loop_iterations;
  size_t n_phases;
  ko_phase_metrics phases[KO_MANEUVER_PHASES_MAX];
} ko_metrics;

/* History channels (columns), SI units as in ko_history_units. */
enum {
  KO_H_T, KO_H_X, KO_H_Y, KO_H_YAW, KO_H_VX, KO_H_VY, KO_H_R, KO_H_AX, KO_H_AY,
  KO_H_STEER, KO_H_STEER_SW, KO_H_VREF, KO_H_OMEGA,
  KO_H_FZ1, KO_H_FZ2, KO_H_FZ3, KO_H_FZ4,
  KO_H_FY1, KO_H_FY2, KO_H_FY3, KO_H_FY4,
  KO_H_FX3, KO_H_FX4,
  KO_H_GAP1, KO_H_GAP2, KO_H_GAP3, KO_H_GAP4,
  KO_H_STATION, KO_H_OFFSET,
  KO_H_NCOLS
};
extern const char *const ko_history_names[KO_H_NCOLS];
extern const char *const ko_history_units[KO_H_NCOLS];

/* One row per step, row-major data[row * KO_H_NCOLS + col]; Fy in the wheel
 * frame, Fx3/Fx4 the rear tires' longitudinal forces (paper mode: the
 * equivalent control force, half per wheel). */
typedef struct ko_history {
  double *data;
  size_t n_rows, cap_rows;
} ko_history;
void ko_history_free(ko_history *h); /* frees data, zeroes the struct */
/* Channel ch of h times scale, in a new array of n_rows entries (caller
 * frees with ko_free); NULL and KO_ERR_NOMEM in ctx when out of memory. */
double *ko_history_column(const ko_history *h, int ch, double scale, ko_ctx *ctx);

/* The inner rear wheel for a lateral acceleration a_y (m/s^2, body frame,
 * y left): KO_RL turning left (a_y >= 0), KO_RR turning right. */
int ko_inner_rear_wheel(double ay_m_per_s2);

/* ----- Speed search on a continuous margin (speed_search.c) ----- */
/* margin(v) in metres at speed v (m/s), > 0 feasible; a failure returns its
 * status (with ctx filled by the callback) and ends the search. */
typedef ko_status (*ko_margin_fn)(double v_m_per_s, double *margin_m, void *arg);
/* enough(v_in, v_out, arg) after each of Brent's steps, with the bracket's
 * feasible end v_in (margin > 0) and its other end v_out (m/s) and the arg
 * of the search: 1 when the root is as precise as the caller needs, which
 * ends the search at that bracket, wider than tol. */
typedef int (*ko_bracket_fn)(double v_in_m_per_s, double v_out_m_per_s, void *arg);
typedef struct ko_speed_search {
  double lo_m_per_s, hi_m_per_s; /* bracket: margin(lo) must be > 0 */
  double step_m_per_s;           /* scan step; <= 0: the whole bracket */
  double tol_m_per_s;            /* width of the final bracket */
  double start_m_per_s;          /* estimate of the root: the scan starts at the
                                  * scan speed at or below it (<= lo: at lo) */
  ko_bracket_fn enough;          /* NULL: Brent's method to tol */
} ko_speed_search;
typedef struct ko_speed_result {
  double v_m_per_s;      /* the feasible end (margin > 0) of the final bracket */
  double v_out_m_per_s;  /* its other end (margin <= 0); NaN when at_bracket */
  double root_m_per_s;   /* the margin's zero, linear between the two ends
                          * (= v when at_bracket) */
  double root_weight;    /* (root - v) / (v_out - v) in [0, 1]: interpolates
                          * any quantity of the two end runs to the root */
  double width_m_per_s;  /* |v_out - v|: below tol, unless enough() ended the
                          * search (0 when at_bracket) */
  int at_bracket;        /* 1: margin(hi) > 0, v = hi */
  size_t n_evals;        /* margin evaluations (each speed once) */
} ko_speed_result;
/* A root from below of margin(v) in [lo, hi] (docs/dynamics.md 5) on the
 * scan speeds lo, lo + step, ... (the last clipped to hi): from the scan
 * speed v_s at or below start, upwards until a margin is <= 0 when
 * margin(v_s) > 0, else downwards until one is > 0; then Brent's method
 * (GSL) in that step until the bracket is narrower than tol, or until
 * enough() says the bracket suffices.  With start <=
 * lo, or no sign change below v_s, that is the lowest root at the scan's
 * resolution; a root pair closer than a step, with the margin positive at
 * both scan speeds, is not seen.  KO_ERR_INFEASIBLE when the margin is <= 0
 * down to lo (r->v = lo). */
ko_status ko_speed_search_run(const ko_speed_search *p, ko_margin_fn margin, void *arg,
                              ko_speed_result *r, ko_ctx *ctx);

/* The smallest of T(v) over [v_0, v_{n-1}] (docs/dynamics.md 5), given n
 * known values t_i = T(v_i) at increasing speeds: the first smallest t_k;
 * k = n - 1 is the answer at the upper end (at_limit), k = 0 at the lower
 * end (at_low); otherwise (v_{k-1}, v_k, v_{k+1}) brackets a minimum that
 * Brent's minimiser (GSL) narrows until the bracket is narrower than tol.
 * time(v) reports T(v), or a non-finite value where v is infeasible (read as
 * worse than the bracket's ends).  Assumes T unimodal between the known
 * points next to the smallest.  KO_ERR_INPUT on no points, speeds not
 * increasing, a non-finite known time or tol <= 0; KO_ERR_NUMERIC past
 * KO_SPEED_MIN_MAX_EVALS evaluations; a failure of time() ends it. */
typedef ko_status (*ko_time_fn)(double v_m_per_s, double *time_s, void *arg);
#define KO_SPEED_MIN_MAX_EVALS 200
typedef struct ko_speed_min {
  const double *v_m_per_s, *t_s; /* n known speeds (increasing) and their values */
  size_t n;
  double tol_m_per_s;            /* width of the final bracket */
} ko_speed_min;
typedef struct ko_speed_min_result {
  double v_m_per_s, t_s; /* the best speed evaluated and its value */
  int at_limit, at_low;  /* 1: the answer is the upper (lower) known end */
  size_t n_evals;        /* new evaluations of time(v) (each speed once) */
} ko_speed_min_result;
ko_status ko_speed_min_run(const ko_speed_min *p, ko_time_fn time, void *arg,
                           ko_speed_min_result *r, ko_ctx *ctx);

/* ----- The simulation workspace ----- */
typedef struct ko_sim ko_sim;
/* A search probe stops once its edge margin is below -KO_MARGIN_STOP_M (m),
 * and every corner run reports its margin clamped there: the clamped margin
 * of a stopped run equals that of a run to the exit gate. */
#define KO_MARGIN_STOP_M 1.0
/* Copies v and the chassis, builds the load-transfer workspace and the
 * steering tables.  Owns everything it holds.  Fails as
 * ko_load_transfer_create, and KO_ERR_INPUT on non-positive mass, yaw or
 * axle inertia or tire radius, or front hubs not ahead of the rear; *out
 * NULL. */
ko_status ko_sim_create(
    // input:
    const ko_vehicle *v,               // copied
    const ko_hub_compliance *chassis,  // copied; only C_m_per_N (m/N) is read
    // output:
    ko_sim **out,                      // free with ko_sim_destroy
    ko_ctx *ctx);
void ko_sim_destroy(ko_sim **sim);
/* A new chassis compliance for the next candidate (rebuilds the load
 * transfer).  Fails as ko_load_transfer_create; sim then keeps its chassis. */
ko_status ko_sim_set_chassis(
    // input/output:
    ko_sim *sim,
    // input:
    const ko_hub_compliance *chassis,  // copied; only C_m_per_N (m/N) is read
    ko_ctx *ctx);
/* The full hub compliance of the elastic chassis (the vehicle's chassis
 * KO_CHASSIS_ELASTIC) for the current candidate, copied; call after
 * ko_sim_create or ko_sim_set_chassis, which forget it (a new candidate
 * needs its own).  Its vertical block is the load transfer's business: the
 * loop uses only its other entries.  KO_ERR_INPUT when not finite or not
 * symmetric (to 1e-8 relative to the largest entry of its row and column). */
ko_status ko_sim_set_elastic(ko_sim *sim, const ko_elastic_chassis *el, ko_ctx *ctx);
/* Runs maneuver m and fills *met.  Closed loop: the speed limit (the edge
 * margin's lowest root, ko_speed_search_run) and the time-optimal corner
 * speed below it (ko_speed_min_run), docs/dynamics.md 5.  hist, when not
 * NULL, receives the time history of the run at the time-optimal corner
 * speed; the caller frees it with ko_history_free. */
ko_status ko_sim_run(ko_sim *sim, const ko_maneuver *m, ko_metrics *met, ko_history *hist,
                     ko_ctx *ctx);
/* Runs a closed-loop corner at one given corner speed (no search) to the
 * exit gate or the time limit; met->edge_margin_m is its edge margin. */
ko_status ko_sim_run_corner_at(ko_sim *sim, const ko_maneuver *m, double corner_speed_m_per_s,
                               ko_metrics *met, ko_history *hist, ko_ctx *ctx);
/* Corner path geometry: centre-line point and heading at station s (m), and
 * the station and signed lateral offset (m, > 0 left of the path) of (x, y). */
void ko_corner_path_point(const ko_corner_path *p, double s_m, double xy_m[2],
                          double *heading_rad);
void ko_corner_path_project(const ko_corner_path *p, const double xy_m[2], double *s_m,
                            double *offset_m);
double ko_corner_path_length(const ko_corner_path *p);

/* ===== Linear bicycle model: the analytic reference (paper Fig. 17) ======
 * In bicycle.c: a single-track model at constant speed u with
 * linear tires (Genta, Motor Vehicle Dynamics, 1997, ch. 5; Milliken &
 * Milliken 1995, ch. 5): states x = (v_y, r),
 *   m (v_y' + u r) = F_yf + F_yr,   I_z r' = a F_yf - b F_yr,
 *   F_yf = C_f (delta - (v_y + a r)/u),   F_yr = -C_r (v_y - b r)/u,
 * so x' = A x + B delta.  a, b: CG to front and rear axle (m); C_f, C_r:
 * axle cornering stiffnesses (N/rad). */
typedef struct ko_bicycle {
  double m_kg, Iz_kg_m2, a_m, b_m, Cf_N_per_rad, Cr_N_per_rad, u_m_per_s;
} ko_bicycle;

/* The bicycle model of vehicle v at speed u: static axle loads from the CG
 * position, axle cornering stiffness -dF_y/dalpha at zero slip of each tire
 * model at its static load (central difference on ko_tire_forces, 1e-5 rad). */
void ko_bicycle_from_vehicle(const ko_vehicle *v, double u_m_per_s, ko_bicycle *out);
void ko_bicycle_matrices(const ko_bicycle *bm, double A[2][2], double B[2]);
/* Steady-state yaw-rate gain r/delta (1/s): u / (L + K u^2), K the
 * understeer coefficient m (b C_r - a C_f) / (L C_f C_r). */
double ko_bicycle_yaw_gain(const ko_bicycle *bm);
/* Exact response to delta(t) = amp sin(2 pi (t - t0)/period) for t >= t0 (0
 * before), from rest: forced part Im[(i w I - A)^-1 B amp e^{i w (t - t0)}]
 * plus the free part e^{A (t - t0)} x_h0 cancelling it at t0 (2x2 matrix
 * exponential in closed form).  Writes yaw rate r (rad/s) and lateral
 * acceleration a_y = v_y' + u r (m/s^2) at the n times t. */
void ko_bicycle_sine_response(const ko_bicycle *bm, double amp_rad, double period_s,
                              double t0_s, const double *t_s, size_t n, double *r_out,
                              double *ay_out);

#endif
