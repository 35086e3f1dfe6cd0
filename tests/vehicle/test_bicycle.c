/* The analytic bicycle reference against an independent RK4 integration of
 * the same linear ODE (step 1e-4 s), and its steady-state gain against the
 * closed form of the matrices' steady state (-A^-1 B). */
#include <math.h>

#include "test_util.h"
#include "vehicle/vehicle.h"

int main(void) {
  ko_bicycle bm = {.m_kg = 135, .Iz_kg_m2 = 11, .a_m = 0.625, .b_m = 0.47,
                   .Cf_N_per_rad = 9000, .Cr_N_per_rad = 14000, .u_m_per_s = 15};
  double A[2][2], B[2];
  ko_bicycle_matrices(&bm, A, B);
  double det = A[0][0] * A[1][1] - A[0][1] * A[1][0];
  double r_ss = -(-A[1][0] * B[0] + A[0][0] * B[1]) / det;
  KO_VALIDATE("vehicle", "bicycle steady yaw-rate gain u/(L + K u^2) vs -A^-1 B (1/s)",
              ko_bicycle_yaw_gain(&bm), r_ss, 1e-12, 0, "Genta 1997, ch. 5");

  const double amp = 0.5 * KO_DEG, period = 1.0, t0 = 0.2, dt = 1e-4;
  double x[2] = {0, 0}, t = 0, max_err_r = 0, max_err_ay = 0, max_r = 0;
  for (int k = 0; k < 30000; k++) {
    double tk = t;
    double r, ay;
    ko_bicycle_sine_response(&bm, amp, period, t0, &tk, 1, &r, &ay);
    double d = tk >= t0 ? amp * sin(2 * KO_PI * (tk - t0) / period) : 0;
    double ay_rk = A[0][0] * x[0] + A[0][1] * x[1] + B[0] * d + bm.u_m_per_s * x[1];
    max_err_r = fmax(max_err_r, fabs(r - x[1]));
    max_err_ay = fmax(max_err_ay, fabs(ay - ay_rk));
    max_r = fmax(max_r, fabs(x[1]));
    /* RK4 step of x' = A x + B delta(t) */
    double k1[2], k2[2], k3[2], k4[2], y[2];
    double ts[4] = {t, t + dt / 2, t + dt / 2, t + dt};
    double *ks[4] = {k1, k2, k3, k4};
    for (int s = 0; s < 4; s++) {
      double c = s == 0 ? 0 : (s == 3 ? dt : dt / 2);
      const double *kp = s ? ks[s - 1] : NULL;
      y[0] = x[0] + (kp ? c * kp[0] : 0);
      y[1] = x[1] + (kp ? c * kp[1] : 0);
      double ds = ts[s] >= t0 ? amp * sin(2 * KO_PI * (ts[s] - t0) / period) : 0;
      ks[s][0] = A[0][0] * y[0] + A[0][1] * y[1] + B[0] * ds;
      ks[s][1] = A[1][0] * y[0] + A[1][1] * y[1] + B[1] * ds;
    }
    for (int i = 0; i < 2; i++) x[i] += dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    t += dt;
  }
  /* the sine starts with a kink in delta' at t0; RK4 at 1e-4 s is far below 1e-6 relative */
  KO_CHECK(max_r > 0.05);
  KO_CHECK(max_err_r < 1e-6 * max_r);
  KO_CHECK(max_err_ay < 1e-6 * max_r * bm.u_m_per_s);

  /* from a vehicle: Table 1 geometry gives a = 0.625, b = 0.47 */
  ko_vehicle v;
  ko_vehicle_defaults(&v);
  ko_bicycle_from_vehicle(&v, 15, &bm);
  KO_CHECK(bm.Cf_N_per_rad > 0 && bm.Cr_N_per_rad > 0);
  KO_CHECK_CLOSE(bm.a_m + bm.b_m, ko_vehicle_wheelbase(&v), 1e-12, 0);
  return ko_test_result();
}
