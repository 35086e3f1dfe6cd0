/* Steering kinematics (DESIGN.md 3.6): the planar four-bar of each side
 * (paper eq. 13) from the steering-wheel angle to the wheel angle, solved in
 * closed form, and the hub height change from turning each wheel about its
 * kingpin axis tilted by caster and kingpin inclination (Rodrigues'
 * rotation).  Equations in docs/vehicle.md. */
#include <math.h>
#include <string.h>

#include "vehicle/vehicle.h"

static void rot2(const double v[2], double ang, double out[2]) {
  double c = cos(ang), s = sin(ang);
  double x = c * v[0] - s * v[1], y = s * v[0] + c * v[1];
  out[0] = x;
  out[1] = y;
}

/* Four-bar closure of one side, in closed form.  The column arm A-C turns by
 * theta about A; the steering arm B-D turns by phi about the kingpin B; the
 * tie rod C-D keeps its length L.  With a = C(theta) - B and d0 = D0 - B:
 *   |a - R(phi) d0|^2 = L^2  <=>  P cos(phi) + Q sin(phi) = K,
 *   P = a.d0, Q = a_y d0_x - a_x d0_y, K = (|a|^2 + |d0|^2 - L^2)/2,
 * so phi = psi + sigma acos(K/rho), psi = atan2(Q, P), rho = hypot(P, Q).
 * The branch sigma is the one that gives phi = 0 at theta = 0 (the assembly
 * as drawn), kept for every theta.  Returns 0, or -1 if it cannot close. */
static int close_side(const ko_steering *s, int side, double theta, double *phi) {
  const double *A = s->column_xy_m, *B = s->kingpin_xy_m[side];
  const double *C0 = s->inner_xy_m[side], *D0 = s->outer_xy_m[side];
  double ac0[2] = {C0[0] - A[0], C0[1] - A[1]};
  double d0[2] = {D0[0] - B[0], D0[1] - B[1]};
  double L2 = (C0[0] - D0[0]) * (C0[0] - D0[0]) + (C0[1] - D0[1]) * (C0[1] - D0[1]);
  double d02 = d0[0] * d0[0] + d0[1] * d0[1];
  if (!(L2 > 0) || !(d02 > 0)) return -1;
  double sol[2][2]; /* [theta 0 | theta][branch -|+] */
  double thetas[2] = {0.0, theta};
  for (int k = 0; k < 2; k++) {
    double c[2];
    rot2(ac0, thetas[k], c);
    double a[2] = {A[0] + c[0] - B[0], A[1] + c[1] - B[1]};
    double P = a[0] * d0[0] + a[1] * d0[1];
    double Q = a[1] * d0[0] - a[0] * d0[1];
    double K = 0.5 * (a[0] * a[0] + a[1] * a[1] + d02 - L2);
    double rho = hypot(P, Q);
    if (!(rho > 0)) return -1;
    double r = K / rho;
    if (r > 1.0 + 1e-12 || r < -1.0 - 1e-12 || !isfinite(r)) return -1;
    if (r > 1.0) r = 1.0;
    if (r < -1.0) r = -1.0;
    double psi = atan2(Q, P), beta = acos(r);
    sol[k][0] = psi - beta;
    sol[k][1] = psi + beta;
  }
  /* branch through phi = 0 at theta = 0 */
  double e0 = fabs(remainder(sol[0][0], 2 * KO_PI));
  double e1 = fabs(remainder(sol[0][1], 2 * KO_PI));
  double p = theta == 0 ? 0.0 /* the assembly as drawn, without round-off */
                        : remainder(e0 <= e1 ? sol[1][0] : sol[1][1], 2 * KO_PI);
  if (!isfinite(p)) return -1;
  *phi = p;
  return 0;
}

ko_status ko_steering_wheel_angles(const ko_steering *s, double steering_wheel_rad,
                                   double wheel_rad[2], ko_ctx *ctx) {
  if (!isfinite(steering_wheel_rad))
    return ko_fail(ctx, KO_ERR_INPUT, "steering-wheel angle is not finite");
  for (int side = 0; side < 2; side++) {
    double phi;
    if (close_side(s, side, steering_wheel_rad, &phi) != 0) {
      wheel_rad[0] = wheel_rad[1] = 0.0;
      return ko_fail(ctx, KO_ERR_INPUT,
                     "the %s steering linkage cannot close at a steering-wheel angle of "
                     "%.3g deg (tie rod too short or too long for the arms)",
                     side == 0 ? "left" : "right", steering_wheel_rad / KO_DEG);
    }
    wheel_rad[side] = phi;
  }
  return KO_OK;
}

/* Kingpin axis (unit, pointing up) of side (0 left, 1 right): top tilted back
 * by the caster angle (side view) and toward the kart's centre by the kingpin
 * inclination (front view): u ~ (-tan(caster), -sy tan(kpi), 1), sy = +1
 * left, -1 right. */
static void kingpin_axis(const ko_steering *s, int side, double u[3]) {
  double sy = side == 0 ? 1.0 : -1.0;
  u[0] = -tan(s->caster_rad);
  u[1] = -sy * tan(s->kpi_rad);
  u[2] = 1.0;
  ko_vec3_normalize(u);
}

/* The spindle r0 = (0, sy l, 0) runs horizontally outward from the kingpin
 * axis to the hub centre at zero steer.  Turning by delta about u
 * (Rodrigues): r = r0 cos d + (u x r0) sin d + u (u.r0)(1 - cos d), so
 *   dz = (u x r0)_z sin d + u_z (u.r0) (1 - cos d)
 *      = -sy l u_x' sin d - l |u_y'| u_z (1 - cos d)   (u' the unit axis),
 * to first order -sy l sin(caster) sin(delta): the inner wheel goes down. */
void ko_steering_hub_heights(const ko_steering *s, const double wheel_rad[2],
                             double dz_m[2]) {
  for (int side = 0; side < 2; side++) {
    double sy = side == 0 ? 1.0 : -1.0;
    double u[3], r0[3] = {0.0, sy * s->spindle_m, 0.0}, ur[3];
    kingpin_axis(s, side, u);
    ko_vec3_cross(u, r0, ur);
    double d = wheel_rad[side];
    dz_m[side] = ur[2] * sin(d) + u[2] * ko_vec3_dot(u, r0) * (1.0 - cos(d));
  }
}

double ko_steering_ackermann_percent(const ko_steering *s, double wheelbase_m,
                                     const double wheel_rad[2]) {
  double w = fabs(s->kingpin_xy_m[0][1] - s->kingpin_xy_m[1][1]);
  double l = wheel_rad[0], r = wheel_rad[1];
  /* left turn: left wheel inner */
  double din = l, dout = r;
  if (l + r < 0) { din = -r; dout = -l; }
  if (!(wheelbase_m > 0) || fabs(dout) < 1e-9) return 0.0;
  double cot_ack = 1.0 / tan(dout) - w / wheelbase_m;
  double din_ack = atan2(1.0, cot_ack);
  double ideal = din_ack - dout;
  if (fabs(ideal) < 1e-12) return 0.0;
  return 100.0 * (din - dout) / ideal;
}

/* Reference linkage (see vehicle.h); the numbers are a design choice,
 * explained in docs/vehicle.md. */
static const double REF_SPINDLE_M = 0.17;
static const double REF_CASTER_DEG = 20.0;
static const double REF_KPI_DEG = 12.0;
static const double REF_ARM_M = 0.09;        /* kingpin B to outer joint D */
static const double REF_COLUMN_BACK_M = 0.015; /* column pivot A behind the front axle */
static const double REF_PLATE_BACK_M = 0.075; /* inner joints C behind A */
static const double REF_PLATE_HALF_M = 0.012; /* C either side of A */

void ko_steering_reference(ko_steering *s, const double hub_fl_xy_m[2],
                           const double hub_fr_xy_m[2], double rear_axle_x_m) {
  memset(s, 0, sizeof *s);
  double xf = 0.5 * (hub_fl_xy_m[0] + hub_fr_xy_m[0]);
  double yc = 0.5 * (hub_fl_xy_m[1] + hub_fr_xy_m[1]);
  s->spindle_m = REF_SPINDLE_M;
  s->caster_rad = REF_CASTER_DEG * KO_DEG;
  s->kpi_rad = REF_KPI_DEG * KO_DEG;
  s->max_wheel_rad = 45.0 * KO_DEG; /* the linkage locks near 50 deg */
  s->column_xy_m[0] = xf - REF_COLUMN_BACK_M;
  s->column_xy_m[1] = yc;
  const double *hub[2] = {hub_fl_xy_m, hub_fr_xy_m};
  for (int side = 0; side < 2; side++) {
    double sy = side == 0 ? 1.0 : -1.0;
    double *B = s->kingpin_xy_m[side];
    B[0] = hub[side][0];
    B[1] = hub[side][1] - sy * REF_SPINDLE_M;
    /* steering arm aimed at the rear axle centre (Jeantaud) */
    double dx = rear_axle_x_m - B[0], dy = yc - B[1], n = hypot(dx, dy);
    if (!(n > 0)) { dx = -1.0; dy = 0.0; n = 1.0; }
    s->outer_xy_m[side][0] = B[0] + REF_ARM_M * dx / n;
    s->outer_xy_m[side][1] = B[1] + REF_ARM_M * dy / n;
    s->inner_xy_m[side][0] = s->column_xy_m[0] - REF_PLATE_BACK_M;
    s->inner_xy_m[side][1] = yc + sy * REF_PLATE_HALF_M;
  }
}
