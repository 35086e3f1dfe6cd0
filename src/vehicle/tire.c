/* Tires (DESIGN.md 3.5): radial stiffness from an inflation-pressure table
 * with speed stiffening, and the lateral/longitudinal contact forces of two
 * models behind one small operations table: the paper's bilinear saturating
 * model with a friction ellipse, and Pacejka's Magic Formula (Tyre and
 * Vehicle Dynamics, 3rd ed. 2012, sec. 4.3.2) with load sensitivity and the
 * combined-slip weighting functions G_xa, G_yk.  Equations in docs/vehicle.md. */
/* The tires of the four wheels are evaluated together, lane by lane in
 * loops with no branch and no call (the elementary functions of
 * core/elementary.h are inlined), which GCC vectorises.  GCC if-converts
 * the selects of such a loop only without trapping-math, and vectorises
 * sqrt only without math-errno: neither flag changes a value (the first
 * concerns floating-point exception flags, the second errno), unlike
 * -ffast-math, which is not used. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-trapping-math", "no-math-errno")
#endif
#include <math.h>
#include <string.h>

#include "core/elementary.h"
#include "vehicle/vehicle.h"

enum { LANES = 4 }; /* the most tires evaluated together: the four wheels */

void ko_tire_defaults(ko_tire *t, int rear) {
  memset(t, 0, sizeof *t);
  t->model = KO_TIRE_MAGIC;
  t->radius_m = 0.139;
  t->n_table = 1;
  t->table_pressure_Pa[0] = 0.8 * KO_BAR;
  t->table_k_N_per_m[0] = rear ? 61.3e3 : 64.5e3;
  t->pressure_Pa = 0.8 * KO_BAR;
  t->speed_stiffening_s_per_m = 0.0;
  /* Bilinear: the Magic Formula's cornering stiffness per unit load near the
   * static load (~330 N: about 40 /rad) and its peak friction pDy1 = 1.5, so
   * alpha_sat = 1.5 / 40 rad; load saturation at Fz0' = 896 N. */
  t->bl_cornering_per_rad = 40.0;
  t->bl_alpha_sat_rad = 1.5 / 40.0;
  t->bl_fz_sat_N = 896.0;
  t->bl_mu_x = 0.9;
  t->bl_slip_stiffness = 20.0;
  /* Lot & Dal Bianco 2016 (DESIGN.md 5) */
  t->Fz0_N = 560.0;
  t->lambda_Fz0 = 1.6;
  t->pCy1 = rear ? 2.3 : 2.13;
  t->pDy1 = 1.5;
  t->pEy1 = rear ? 0.9 : 0.8;
  t->pKy1 = rear ? 37.6 : 34.1;
  t->pKy2 = 1.6;
  t->pKy4 = 2.0;
  t->pCx1 = 2.3;
  t->pDx1 = 0.9;
  t->pEx1 = 0.95;
  t->pKx1 = 20.0;
  t->pKx2 = 1.0;
  t->pKx3 = -0.5;
  t->rBx1 = 14.0;
  t->rCx1 = 1.0;
  t->rBy1 = 12.0;
  t->rCy1 = 0.6;
}

/* k(p, v) = k_table(p) (1 + c |v|); the table is interpolated linearly and
 * held constant beyond its ends. */
double ko_tire_radial_stiffness(const ko_tire *t, double vx_m_per_s) {
  size_t n = t->n_table;
  double p = t->pressure_Pa, k;
  if (n == 0) return 0.0;
  if (n == 1 || p <= t->table_pressure_Pa[0]) {
    k = t->table_k_N_per_m[0];
  } else if (p >= t->table_pressure_Pa[n - 1]) {
    k = t->table_k_N_per_m[n - 1];
  } else {
    size_t i = 1;
    while (i < n - 1 && t->table_pressure_Pa[i] < p) i++;
    double p0 = t->table_pressure_Pa[i - 1], p1 = t->table_pressure_Pa[i];
    double u = (p - p0) / (p1 - p0);
    k = t->table_k_N_per_m[i - 1] + u * (t->table_k_N_per_m[i] - t->table_k_N_per_m[i - 1]);
  }
  return k * (1.0 + t->speed_stiffening_s_per_m * fabs(vx_m_per_s));
}

/* ---- bilinear (paper Fig. 6) with a friction ellipse ---------------------
 * Fz_eff = min(Fz, Fz_sat)
 * Fy = -c_alpha Fz_eff clamp(alpha, +-alpha_sat)
 * Fx =  Fz_eff clamp(C_kappa kappa, +-mu_x)
 * if (Fx/Fx_max)^2 + (Fy/Fy_max)^2 > 1 both are scaled onto the ellipse,
 * Fx_max = mu_x Fz_eff, Fy_max = c_alpha alpha_sat Fz_eff. */
static void bilinear_one(const ko_tire *t, double Fz, double alpha, double kappa,
                         double gamma, double *Fx, double *Fy) {
  (void)gamma; /* the paper's model has no camber term */
  double fz = Fz < t->bl_fz_sat_N ? Fz : t->bl_fz_sat_N;
  double a = alpha, as = t->bl_alpha_sat_rad;
  if (a > as) a = as;
  if (a < -as) a = -as;
  double fy = -t->bl_cornering_per_rad * fz * a;
  double sx = t->bl_slip_stiffness * kappa, mx = t->bl_mu_x;
  if (sx > mx) sx = mx;
  if (sx < -mx) sx = -mx;
  double fx = fz * sx;
  double fymax = t->bl_cornering_per_rad * as * fz, fxmax = mx * fz;
  double e = 0.0;
  if (fxmax > 0) e += (fx / fxmax) * (fx / fxmax);
  if (fymax > 0) e += (fy / fymax) * (fy / fymax);
  if (e > 1.0) {
    double r = sqrt(e);
    fx /= r;
    fy /= r;
  }
  *Fx = fx;
  *Fy = fy;
}

static void bilinear_forces(const ko_tire *t, int n, const double *Fz, const double *alpha,
                            const double *kappa, const double *gamma, double *Fx, double *Fy) {
  for (int i = 0; i < n; i++) bilinear_one(t, Fz[i], alpha[i], kappa[i], gamma[i], &Fx[i], &Fy[i]);
}

/* ---- Magic Formula (Pacejka 2012, eqs. 4.E1-4.E67 without the
 * non-camber shifts and turn slip; the coefficients Lot & Dal Bianco 2016
 * give; the camber terms and pDy2 in the form of Pacejka 2006, eqs.
 * 4.E19-4.E30, zero by default) ---------------------------------------------
 * Fz0' = lambda_Fz0 Fz0, dfz = (Fz - Fz0')/Fz0', g = gamma (rad)
 * lateral, in Pacejka's slip angle alpha_P = -a (a the code's slip angle):
 *           SHy = pHy3 g, alpha_y = alpha_P + SHy,
 *           Dy = (pDy1 + pDy2 dfz)(1 - pDy3 g^2) Fz, Cy = pCy1,
 *           Ky = pKy1 Fz0' sin(pKy4 atan(Fz/(pKy2 Fz0'))) (1 - pKy3 |g|),
 *           By = Ky/(Cy Dy), Ey = pEy1 (1 - (pEy3 + pEy4 g) sgn(alpha_y)),
 *           SVy = Fz (pVy3 + pVy4 dfz) g,
 *           Fy0 = Dy sin(Cy atan(By alpha_y - Ey (By alpha_y - atan(By alpha_y)))) + SVy
 *           (g = 0: Fy0 = -Dy sin(Cy atan(By a - ...)), a > 0 gives Fy < 0)
 * longit.:  Dx = pDx1 Fz, Cx = pCx1, Kx = Fz (pKx1 + pKx2 dfz) exp(pKx3 dfz),
 *           Bx = Kx/(Cx Dx), Ex = pEx1,
 *           Fx0 = Dx sin(Cx atan(Bx k - Ex (Bx k - atan(Bx k))))
 * combined: G_xa = cos(rCx1 atan(rBx1 a)), G_yk = cos(rCy1 atan(rBy1 k)),
 *           Fx = G_xa Fx0, Fy = G_yk Fy0. */
/* D sin(C atan(B s - E (B s - atan(B s)))) on n lanes, one elementary
 * function over all the lanes at a time, so that the lanes' chains of
 * dependent operations overlap. */
KO_ELEM_INLINE void mf_curve(int n, const double *B, const double *C, const double *D,
                             const double *E, const double *s, double *out) {
  double bs[2 * LANES], at[2 * LANES];
  for (int i = 0; i < n; i++) bs[i] = B[i] * s[i];
  for (int i = 0; i < n; i++) at[i] = ko_atan(bs[i]);
  for (int i = 0; i < n; i++) at[i] = ko_atan(bs[i] - E[i] * (bs[i] - at[i]));
  for (int i = 0; i < n; i++) out[i] = D[i] * ko_sin(C[i] * at[i]);
}

/* The parameters of the lateral equations lane by lane (each lane may be
 * another tire), so that the lanes' loop reads them as arrays. */
typedef struct {
  double fz0[LANES]; /* Fz0' = lambda_Fz0 Fz0, N */
  double pHy3[LANES], pDy1[LANES], pDy2[LANES], pDy3[LANES], pCy1[LANES], pKy1[LANES];
  double pKy2[LANES], pKy3[LANES], pKy4[LANES], pEy1[LANES], pEy3[LANES], pEy4[LANES];
  double pVy3[LANES], pVy4[LANES];
} mf_lanes;

static void mf_lanes_set(mf_lanes *p, int i, const ko_tire *t) {
  p->fz0[i] = t->lambda_Fz0 * t->Fz0_N;
  p->pHy3[i] = t->pHy3;
  p->pDy1[i] = t->pDy1;
  p->pDy2[i] = t->pDy2;
  p->pDy3[i] = t->pDy3;
  p->pCy1[i] = t->pCy1;
  p->pKy1[i] = t->pKy1;
  p->pKy2[i] = t->pKy2;
  p->pKy3[i] = t->pKy3;
  p->pKy4[i] = t->pKy4;
  p->pEy1[i] = t->pEy1;
  p->pEy3[i] = t->pEy3;
  p->pEy4[i] = t->pEy4;
  p->pVy3[i] = t->pVy3;
  p->pVy4[i] = t->pVy4;
}

/* sin(c atan(u)) and cos(c atan(u)) on n lanes, with the algebraic forms
 * of the coefficients the Lot 2016 set uses: sin(2 atan u) = 2u / (1 + u^2),
 * cos(atan u) = 1 / sqrt(1 + u^2) (the same values to rounding, two and one
 * transcendental calls fewer).  sin_c_atan takes c per lane and evaluates
 * the general form only where a lane needs it; cos_c_atan one c for all. */
KO_ELEM_INLINE void sin_c_atan(int n, const double *c, const double *u, double *out) {
  int algebraic = 1;
  for (int i = 0; i < n; i++) algebraic &= c[i] == 2.0;
  if (algebraic) {
    for (int i = 0; i < n; i++) out[i] = 2.0 * u[i] / (1.0 + u[i] * u[i]);
    return;
  }
  for (int i = 0; i < n; i++) {
    double a = 2.0 * u[i] / (1.0 + u[i] * u[i]), g = ko_sin(c[i] * ko_atan(u[i]));
    out[i] = c[i] == 2.0 ? a : g;
  }
}
KO_ELEM_INLINE void cos_c_atan(int n, double c, const double *u, double *out) {
  if (c == 1.0)
    for (int i = 0; i < n; i++) out[i] = 1.0 / sqrt(1.0 + u[i] * u[i]);
  else
    for (int i = 0; i < n; i++) out[i] = ko_cos(c * ko_atan(u[i]));
}

/* The Magic Formula on n_axles (<= 2) x per_axle lanes (n <= LANES), lane i the
 * tire axle[i / per_axle].  Every lane computes every term (a lane whose
 * inputs are invalid is discarded by the caller); the conditions of the
 * equations are selects.  The curves D sin(C atan(.)) of the lateral
 * forces and of the longitudinal forces of the axles where a wheel slips
 * are evaluated together (mf_curve on up to 2 n lanes).  No longitudinal
 * slip on an axle (the front tires, the paper mode): F_x0 = D sin(0) = 0
 * and G_yk = cos(0) = 1 exactly, so those terms are skipped, and selected
 * away on a lane that does not slip. */
KO_ELEM_INLINE void magic_lanes(const ko_tire *const *axle, int n_axles, int per_axle,
                                const double *Fz, const double *alpha, const double *kappa,
                                const double *gamma, double *Fx, double *Fy) {
  const int n = n_axles * per_axle;
  mf_lanes p;
  double dfz[LANES], u[LANES], sk[LANES], svy[LANES], fy0[LANES];
  double cB[2 * LANES], cC[2 * LANES], cD[2 * LANES], cE[2 * LANES], cS[2 * LANES];
  double cv[2 * LANES], gxa[LANES], gyk[LANES];
  double ok[2 * LANES]; /* 1 where the curve of the lane applies, else 0 */
  int first[2];
  for (int i = 0; i < n; i++) mf_lanes_set(&p, i, axle[i / per_axle]);
  for (int i = 0; i < n; i++) {
    double fz0 = p.fz0[i], d = (Fz[i] - fz0) / fz0;
    dfz[i] = fz0 > 0 ? d : 0.0;
    u[i] = Fz[i] / (p.pKy2[i] * fz0);
  }
  sin_c_atan(n, p.pKy4, u, sk);
  /* lateral: lanes 0 .. n-1 of the curves */
  for (int i = 0; i < n; i++) {
    double g = gamma[i], ay = p.pHy3[i] * g - alpha[i], Cy = p.pCy1[i];
    double Dy = (p.pDy1[i] + p.pDy2[i] * dfz[i]) * (1.0 - p.pDy3[i] * g * g) * Fz[i];
    /* where pKy2 Fz0' <= 0 the equations set K_y = 0, so F_y0 = 0: ky_pos */
    double Ky = p.pKy1[i] * p.fz0[i] * sk[i] * (1.0 - p.pKy3[i] * fabs(g));
    int ky_pos = p.pKy2[i] * p.fz0[i] > 0;
    double sg = ay > 0 ? 1.0 : ay < 0 ? -1.0 : 0.0;
    double Ey = p.pEy1[i] * (1.0 - (p.pEy3[i] + p.pEy4[i] * g) * sg);
    Ey = Ey > 1.0 ? 1.0 : Ey; /* Pacejka 2012: E <= 1 */
    cB[i] = Ky / (Cy * Dy);
    cC[i] = Cy;
    cD[i] = Dy;
    cE[i] = Ey;
    cS[i] = ay;
    svy[i] = Fz[i] * (p.pVy3[i] + p.pVy4[i] * dfz[i]) * g;
    ok[i] = ky_pos & (Dy > 0) & (Cy != 0) & (Ky != 0) ? 1.0 : 0.0;
  }
  /* longitudinal: per_axle more curve lanes for each axle that slips */
  int m = n;
  for (int a = 0; a < n_axles; a++) {
    const ko_tire *t = axle[a];
    const double *fz = Fz + a * per_axle, *df = dfz + a * per_axle, *k = kappa + a * per_axle;
    int slips = 0;
    for (int j = 0; j < per_axle; j++) slips |= k[j] != 0.0;
    first[a] = slips ? m : -1;
    if (!slips) continue;
    double ek[LANES], ua[LANES], uk[LANES];
    for (int j = 0; j < per_axle; j++) {
      ek[j] = ko_exp(t->pKx3 * df[j]);
      ua[j] = t->rBx1 * alpha[a * per_axle + j];
      uk[j] = t->rBy1 * k[j];
    }
    cos_c_atan(per_axle, t->rCx1, ua, gxa + a * per_axle);
    cos_c_atan(per_axle, t->rCy1, uk, gyk + a * per_axle);
    const double Cx = t->pCx1;
    for (int j = 0; j < per_axle; j++) {
      double Dx = t->pDx1 * fz[j];
      double Kx = fz[j] * (t->pKx1 + t->pKx2 * df[j]) * ek[j];
      cB[m + j] = Kx / (Cx * Dx);
      cC[m + j] = Cx;
      cD[m + j] = Dx;
      cE[m + j] = t->pEx1;
      cS[m + j] = k[j];
      ok[m + j] = (Dx > 0) & (Cx != 0) & (Kx != 0) ? 1.0 : 0.0;
    }
    m += per_axle;
  }
  mf_curve(m, cB, cC, cD, cE, cS, cv);
  for (int i = 0; i < n; i++) fy0[i] = ok[i] != 0.0 ? cv[i] + svy[i] : 0.0;
  for (int a = 0; a < n_axles; a++) {
    const int i0 = a * per_axle, c0 = first[a];
    if (c0 < 0) {
      for (int j = 0; j < per_axle; j++) {
        Fx[i0 + j] = 0.0;
        Fy[i0 + j] = fy0[i0 + j];
      }
      continue;
    }
    for (int j = 0; j < per_axle; j++) {
      double fx0 = ok[c0 + j] != 0.0 ? cv[c0 + j] : 0.0;
      int slip = kappa[i0 + j] != 0.0;
      Fx[i0 + j] = slip ? gxa[i0 + j] * fx0 : 0.0;
      Fy[i0 + j] = slip ? gyk[i0 + j] * fy0[i0 + j] : fy0[i0 + j];
    }
  }
}

/* The Magic Formula on n <= 2 lanes of one tire t. */
static void magic_forces(const ko_tire *t, int n, const double *Fz, const double *alpha,
                         const double *kappa, const double *gamma, double *Fx, double *Fy) {
  magic_lanes(&t, 1, n, Fz, alpha, kappa, gamma, Fx, Fy);
}

/* Largest |Fx| of the bilinear tire at slip angle alpha: with the slip
 * ratio saturated, Fx = Fx_max and Fy = u Fy_max (u = |alpha|/alpha_sat
 * clamped to 1) are scaled onto the ellipse by sqrt(1 + u^2), so the peak is
 * mu_x Fz_eff / sqrt(1 + u^2) (Fx grows with the slip ratio up to there). */
static double bilinear_peak_fx(const ko_tire *t, double Fz, double alpha) {
  double fz = Fz < t->bl_fz_sat_N ? Fz : t->bl_fz_sat_N;
  double a = fabs(alpha), as = t->bl_alpha_sat_rad;
  double u = as > 0 ? (a < as ? a / as : 1.0) : 0.0;
  return t->bl_mu_x * fz / sqrt(1.0 + u * u);
}

/* Largest |Fx| of the Magic Formula at slip angle alpha over the slip
 * ratio: G_xa(alpha) D_x p, the peak of D sin(C atan(.)), p = 1 when
 * C_x >= 1 (C atan(.) reaches pi/2), else sin(C_x pi/2). */
static double magic_peak_fx(const ko_tire *t, double Fz, double alpha) {
  double Cx = t->pCx1, Dx = t->pDx1 * Fz;
  double peak = Cx >= 1.0 ? 1.0 : ko_sin(0.5 * KO_PI * fabs(Cx));
  const double u = t->rBx1 * alpha;
  double g;
  cos_c_atan(1, t->rCx1, &u, &g);
  return fabs(g * Dx * peak);
}

typedef void (*tire_force_fn)(const ko_tire *, int, const double *, const double *,
                              const double *, const double *, double *, double *);
typedef double (*tire_peak_fn)(const ko_tire *, double, double);
static const struct {
  tire_force_fn forces; /* the forces of n <= LANES lanes of one tire */
  tire_peak_fn peak_fx;
} tire_models[] = {
    [KO_TIRE_BILINEAR] = {bilinear_forces, bilinear_peak_fx},
    [KO_TIRE_MAGIC] = {magic_forces, magic_peak_fx},
};
enum { N_MODELS = sizeof tire_models / sizeof tire_models[0] };

double ko_tire_peak_fx(const ko_tire *t, double Fz_N, double slip_angle_rad) {
  if (!(Fz_N > 0) || !isfinite(Fz_N) || !isfinite(slip_angle_rad) ||
      (unsigned)t->model >= N_MODELS)
    return 0.0;
  double f = tire_models[t->model].peak_fx(t, Fz_N, slip_angle_rad);
  return isfinite(f) ? f : 0.0;
}

/* The forces of n lanes of one tire t through its model (0 for a model
 * out of range). */
static void model_forces(const ko_tire *t, int n, const double *Fz, const double *alpha,
                         const double *kappa, const double *gamma, double *Fx, double *Fy) {
  if ((unsigned)t->model < N_MODELS) {
    tire_models[t->model].forces(t, n, Fz, alpha, kappa, gamma, Fx, Fy);
    return;
  }
  for (int i = 0; i < n; i++) Fx[i] = Fy[i] = 0.0;
}

/* Zero where a lane's load is not positive, an input is not finite, or a
 * force came out so. */
KO_ELEM_INLINE void guard(int n, const double *Fz, const double *alpha, const double *kappa,
                          const double *gamma, double *Fx, double *Fy) {
  for (int i = 0; i < n; i++) {
    int ok = (Fz[i] > 0) & (isfinite(Fz[i]) != 0) & (isfinite(alpha[i]) != 0) &
             (isfinite(kappa[i]) != 0) & (isfinite(gamma[i]) != 0);
    Fx[i] = ok & (isfinite(Fx[i]) != 0) ? Fx[i] : 0.0;
    Fy[i] = ok & (isfinite(Fy[i]) != 0) ? Fy[i] : 0.0;
  }
}

void ko_tire_forces_four(const ko_tire *front, const ko_tire *rear, const double Fz_N[4],
                         const double slip_angle_rad[4], const double slip_ratio[4],
                         const double camber_rad[4], double Fx_N[4], double Fy_N[4]) {
  if (front->model == KO_TIRE_MAGIC && rear->model == KO_TIRE_MAGIC) {
    const ko_tire *axle[2] = {front, rear};
    magic_lanes(axle, 2, 2, Fz_N, slip_angle_rad, slip_ratio, camber_rad, Fx_N, Fy_N);
  } else {
    model_forces(front, 2, Fz_N, slip_angle_rad, slip_ratio, camber_rad, Fx_N, Fy_N);
    model_forces(rear, 2, Fz_N + 2, slip_angle_rad + 2, slip_ratio + 2, camber_rad + 2,
                 Fx_N + 2, Fy_N + 2);
  }
  guard(4, Fz_N, slip_angle_rad, slip_ratio, camber_rad, Fx_N, Fy_N);
}

void ko_tire_forces_camber(const ko_tire *t, double Fz_N, double slip_angle_rad,
                           double slip_ratio, double camber_rad, double *Fx_N, double *Fy_N) {
  model_forces(t, 1, &Fz_N, &slip_angle_rad, &slip_ratio, &camber_rad, Fx_N, Fy_N);
  guard(1, &Fz_N, &slip_angle_rad, &slip_ratio, &camber_rad, Fx_N, Fy_N);
}

void ko_tire_forces(const ko_tire *t, double Fz_N, double slip_angle_rad, double slip_ratio,
                    double *Fx_N, double *Fy_N) {
  ko_tire_forces_camber(t, Fz_N, slip_angle_rad, slip_ratio, 0.0, Fx_N, Fy_N);
}
