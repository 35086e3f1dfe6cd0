/* kartopt vehicle: tires, steering kinematics, elastic load transfer, the
 * planar equations of motion, maneuvers and their metrics (DESIGN.md
 * 3.5-3.9).  Pure kernels: structs and arrays in, numbers out; no files, no
 * printing.  SI units; axes x forward, y left, z up; wheels KO_FL, KO_FR,
 * KO_RL, KO_RR from fem/fem.h.  A positive steer angle turns left.
 *
 * This header is the contract between the quasi-static part (tires,
 * steering, load transfer: tire.c, steering.c, load_transfer.c) and the
 * dynamic part (eom.c, maneuver.c, simulate.c, metrics.c).  Extend it
 * additively. */
#ifndef KO_VEHICLE_H
#define KO_VEHICLE_H

#include <stddef.h>

#include "core/core.h"
#include "fem/fem.h"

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
/* Defaults of DESIGN.md section 5 (Lot & Dal Bianco 2016): Magic Formula
 * model, radius 0.139 m, radial stiffness 64.5 N/mm front / 61.3 N/mm rear
 * (one-entry table at 0.8 bar), no speed stiffening; bilinear parameters
 * matched to the Magic Formula near the static load (docs/vehicle.md).
 * rear: 0 front tire, 1 rear tire. */
void ko_tire_defaults(ko_tire *t, int rear);

/* ===== Steering (DESIGN.md 3.6, paper eq. 13) ============================ */
typedef struct ko_steering {
  /* Planar four-bar per side (top view, chassis x-y, m), index 0 left 1 right:
   * column pivot A, tie-rod inner joint C (on the column arm, at zero steer),
   * tie-rod outer joint D (on the steering arm, at zero steer), kingpin B. */
  double column_xy_m[2];
  double inner_xy_m[2][2];
  double outer_xy_m[2][2];
  double kingpin_xy_m[2][2];
  double caster_rad;  /* kingpin axis tilted back (top toward the rear) */
  double kpi_rad;     /* kingpin inclination (top toward the kart's centre) */
  double spindle_m;   /* hub centre's lateral offset from the kingpin axis */
  double max_wheel_rad; /* limit of the steering-wheel angle range */
} ko_steering;

/* Wheel angles (rad, [0] left, [1] right) for a steering-wheel angle, by the
 * closure of each four-bar.  KO_ERR_INPUT if the linkage cannot close. */
ko_status ko_steering_wheel_angles(const ko_steering *s, double steering_wheel_rad,
                                   double wheel_rad[2], ko_ctx *ctx);
/* Hub height change relative to the chassis (m, [0] FL, [1] FR) from turning
 * each wheel about its kingpin axis by wheel_rad (rotation matrices). */
void ko_steering_hub_heights(const ko_steering *s, const double wheel_rad[2],
                             double dz_m[2]);
/* The reference linkage (docs/vehicle.md) placed on the given front hub
 * centres (chassis x-y, m): kingpins 0.17 m inboard of the hubs, caster 20
 * deg, kingpin inclination 12 deg, rearward steering arms aimed at the rear
 * axle centre (rear_axle_x_m), column plate behind the front axle; about
 * 1:1.2 steering ratio and near-Ackermann. */
void ko_steering_reference(ko_steering *s, const double hub_fl_xy_m[2],
                           const double hub_fr_xy_m[2], double rear_axle_x_m);
/* Ackermann percentage of a pair of wheel angles: 100 (delta_in - delta_out) /
 * (delta_in,Ackermann(delta_out) - delta_out), with cot(delta_out) -
 * cot(delta_in,Ack) = kingpin track / wheelbase.  0 for straight ahead. */
double ko_steering_ackermann_percent(const ko_steering *s, double wheelbase_m,
                                     const double wheel_rad[2]);

/* ===== The vehicle ======================================================== */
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
  double heave_m, pitch_rad, roll_rad;
  unsigned contact;         /* bit i set: wheel i on the ground */
} ko_wheel_loads;

/* Workspace with the per-contact-set matrices of one candidate (chassis
 * compliance C_ch, tire stiffnesses, geometry). */
typedef struct ko_load_transfer ko_load_transfer;
ko_status ko_load_transfer_create(const ko_vehicle *v, const double C_ch_m_per_N[4][4],
                                  const double k_tire_N_per_m[4], ko_load_transfer **out,
                                  ko_ctx *ctx);
void ko_load_transfer_destroy(ko_load_transfer **lt);
/* Changes the tire stiffnesses (speed stiffening) and rebuilds the matrices. */
ko_status ko_load_transfer_set_tires(ko_load_transfer *lt, const double k_tire_N_per_m[4],
                                     ko_ctx *ctx);
/* Loads for body-frame CG accelerations ax, ay (m/s^2) and hub height changes
 * s_m (steering jacking, [4], rear zero).  Two or fewer wheels on the ground
 * is KO_ERR_ROLLOVER (out still filled with the last contact set's solution). */
ko_status ko_load_transfer_solve(ko_load_transfer *lt, double ax, double ay,
                                 const double s_m[4], ko_wheel_loads *out, ko_ctx *ctx);

#endif
