/* The linear bicycle model and its exact sine-steer response: the analytic
 * reference of the handling-model validation (paper Fig. 17). */
#include <complex.h>
#include <math.h>

#include "vehicle/vehicle.h"

/* Cornering stiffness -dFy/dalpha (N/rad) of tire t at load Fz. */
static double cornering_stiffness(const ko_tire *t, double Fz) {
  const double h = 1e-5;
  double fx, fp, fm;
  ko_tire_forces(t, Fz, h, 0, &fx, &fp);
  ko_tire_forces(t, Fz, -h, 0, &fx, &fm);
  return -(fp - fm) / (2 * h);
}

void ko_bicycle_from_vehicle(const ko_vehicle *v, double u, ko_bicycle *out) {
  double xf = 0.5 * (v->hub_xy_m[KO_FL][0] + v->hub_xy_m[KO_FR][0]);
  double xr = 0.5 * (v->hub_xy_m[KO_RL][0] + v->hub_xy_m[KO_RR][0]);
  double L = xf - xr, a = xf - v->cg_xy_m[0], b = v->cg_xy_m[0] - xr;
  double W = v->mass_kg * KO_G_M_PER_S2;
  double Fzf = 0.5 * W * b / L, Fzr = 0.5 * W * a / L; /* per wheel */
  out->m_kg = v->mass_kg;
  out->Iz_kg_m2 = v->Iz_kg_m2;
  out->a_m = a;
  out->b_m = b;
  out->Cf_N_per_rad = 2 * cornering_stiffness(&v->tire[0], Fzf);
  out->Cr_N_per_rad = 2 * cornering_stiffness(&v->tire[1], Fzr);
  out->u_m_per_s = u;
}

void ko_bicycle_matrices(const ko_bicycle *p, double A[2][2], double B[2]) {
  double m = p->m_kg, Iz = p->Iz_kg_m2, a = p->a_m, b = p->b_m, u = p->u_m_per_s;
  double Cf = p->Cf_N_per_rad, Cr = p->Cr_N_per_rad;
  A[0][0] = -(Cf + Cr) / (m * u);
  A[0][1] = -(a * Cf - b * Cr) / (m * u) - u;
  A[1][0] = -(a * Cf - b * Cr) / (Iz * u);
  A[1][1] = -(a * a * Cf + b * b * Cr) / (Iz * u);
  B[0] = Cf / m;
  B[1] = a * Cf / Iz;
}

double ko_bicycle_yaw_gain(const ko_bicycle *p) {
  double L = p->a_m + p->b_m, u = p->u_m_per_s;
  double K = p->m_kg * (p->b_m * p->Cr_N_per_rad - p->a_m * p->Cf_N_per_rad) /
             (L * p->Cf_N_per_rad * p->Cr_N_per_rad);
  return u / (L + K * u * u);
}

/* e^{A tau} of a 2x2 matrix (Cayley-Hamilton on its eigenvalues). */
static void expm2(double A[2][2], double tau, double E[2][2]) {
  double s = 0.5 * (A[0][0] + A[1][1]);
  double det = A[0][0] * A[1][1] - A[0][1] * A[1][0];
  double disc = s * s - det;
  double c0, c1; /* e^{A tau} = c0 I + c1 (A - s I) */
  double es = exp(s * tau);
  if (disc < 0) {
    double q = sqrt(-disc);
    c0 = es * cos(q * tau);
    c1 = es * sin(q * tau) / q;
  } else if (disc > 0) {
    double q = sqrt(disc);
    c0 = es * cosh(q * tau);
    c1 = es * sinh(q * tau) / q;
  } else {
    c0 = es;
    c1 = es * tau;
  }
  E[0][0] = c0 + c1 * (A[0][0] - s);
  E[0][1] = c1 * A[0][1];
  E[1][0] = c1 * A[1][0];
  E[1][1] = c0 + c1 * (A[1][1] - s);
}

void ko_bicycle_sine_response(const ko_bicycle *p, double amp, double period, double t0,
                              const double *t, size_t n, double *r_out, double *ay_out) {
  double A[2][2], B[2];
  ko_bicycle_matrices(p, A, B);
  double w = 2 * KO_PI / period;
  /* X = (i w I - A)^-1 B amp, by the 2x2 inverse */
  double complex m00 = I * w - A[0][0], m01 = -A[0][1], m10 = -A[1][0], m11 = I * w - A[1][1];
  double complex det = m00 * m11 - m01 * m10;
  double complex X0 = (m11 * B[0] - m01 * B[1]) * amp / det;
  double complex X1 = (-m10 * B[0] + m00 * B[1]) * amp / det;
  double h0[2] = {-cimag(X0), -cimag(X1)}; /* free part cancels the forced one at t0 */
  for (size_t k = 0; k < n; k++) {
    double tau = t[k] - t0, x[2] = {0, 0}, delta = 0;
    if (tau >= 0) {
      double complex e = cexp(I * w * tau);
      double E[2][2];
      expm2(A, tau, E);
      x[0] = cimag(X0 * e) + E[0][0] * h0[0] + E[0][1] * h0[1];
      x[1] = cimag(X1 * e) + E[1][0] * h0[0] + E[1][1] * h0[1];
      delta = amp * sin(w * tau);
    }
    double xdot0 = A[0][0] * x[0] + A[0][1] * x[1] + B[0] * delta;
    if (r_out) r_out[k] = x[1];
    if (ay_out) ay_out[k] = xdot0 + p->u_m_per_s * x[1];
  }
}
