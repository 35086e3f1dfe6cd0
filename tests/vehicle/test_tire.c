/* Tires: the Magic Formula against its defining quantities evaluated
 * independently (peak D, cornering and slip stiffness B C D, combined-slip
 * weights), the peak longitudinal force against a slip-ratio sweep, the
 * bilinear model's saturation points and friction ellipse,
 * zero-load behaviour, odd symmetry, and the radial-stiffness table; the
 * four-tire pass against four single calls (bit for bit) and the Magic
 * Formula's equations evaluated here with the C library's functions. */
#include <math.h>
#include <string.h>

#include "test_util.h"
#include "vehicle/vehicle.h"

static double fy_of(const ko_tire *t, double fz, double a, double k) {
  double fx, fy;
  ko_tire_forces(t, fz, a, k, &fx, &fy);
  return fy;
}
static double fx_of(const ko_tire *t, double fz, double a, double k) {
  double fx, fy;
  ko_tire_forces(t, fz, a, k, &fx, &fy);
  return fx;
}

/* The front tire at 330 N goes into docs/validation.md, the other tire and
 * loads are checked only. */
#define KO_TIRE_CHECK(q, got, want, rtol, atol, src)                            \
  do {                                                                          \
    if (!rear && i == 1) KO_VALIDATE("vehicle", q, got, want, rtol, atol, src); \
    else KO_CHECK_CLOSE(got, want, rtol, atol);                                 \
  } while (0)

static void test_magic(void) {
  for (int rear = 0; rear < 2; rear++) {
    ko_tire t;
    ko_tire_defaults(&t, rear);
    KO_CHECK(t.model == KO_TIRE_MAGIC);
    const double fz0p = 1.6 * 560.0; /* Fz0' = lambda_Fz0 Fz0 */
    const double loads[] = {150.0, 330.0, 600.0, 900.0};
    for (size_t i = 0; i < sizeof loads / sizeof loads[0]; i++) {
      double fz = loads[i];
      /* cornering stiffness: dFy/dalpha at 0 = -Ky, Ky = pKy1 Fz0' sin(pKy4 atan(Fz/(pKy2 Fz0'))) */
      double Ky = (rear ? 37.6 : 34.1) * fz0p * sin(2.0 * atan(fz / (1.6 * fz0p)));
      double h = 1e-6;
      double dfy = (fy_of(&t, fz, h, 0) - fy_of(&t, fz, -h, 0)) / (2 * h);
      KO_TIRE_CHECK("Magic Formula front tire cornering stiffness at 330 N (N/rad)", dfy, -Ky, 1e-6,
                    0, "Pacejka 2012, K_ya = pKy1 Fz0' sin(pKy4 atan(Fz/(pKy2 Fz0')))");
      /* peak lateral force = Dy = pDy1 Fz (C > 1, so the curve has a peak) */
      double peak = 0, apeak = 0;
      for (double a = 0; a < 0.5; a += 1e-5) {
        double f = -fy_of(&t, fz, a, 0);
        if (f > peak) { peak = f; apeak = a; }
      }
      KO_TIRE_CHECK("Magic Formula front tire peak lateral force at 330 N (N)", peak, 1.5 * fz, 1e-7,
                    0, "Pacejka 2012, D_y = mu_y Fz");
      /* peak at C atan(B a - E (B a - atan(B a))) = pi/2 */
      double C = rear ? 2.3 : 2.13, E = rear ? 0.9 : 0.8, B = Ky / (C * 1.5 * fz);
      double x = B * apeak;
      KO_TIRE_CHECK("Magic Formula front tire C atan(B a - E (B a - atan B a)) at the peak (rad)",
                    C * atan(x - E * (x - atan(x))), KO_PI / 2, 1e-3, 0,
                    "Pacejka 2012, peak where the sine argument is pi/2");
      /* longitudinal slip stiffness Kx = Fz (pKx1 + pKx2 dfz) exp(pKx3 dfz) */
      double dfz = (fz - fz0p) / fz0p;
      double Kx = fz * (20.0 + 1.0 * dfz) * exp(-0.5 * dfz);
      double dfx = (fx_of(&t, fz, 0, h) - fx_of(&t, fz, 0, -h)) / (2 * h);
      KO_TIRE_CHECK("Magic Formula front tire slip stiffness at 330 N (N)", dfx, Kx, 1e-6, 0,
                    "Pacejka 2012, K_xk = Fz (pKx1 + pKx2 dfz) exp(pKx3 dfz)");
      /* peak longitudinal force Dx = pDx1 Fz */
      double pk = 0;
      for (double k = 0; k < 1.0; k += 1e-5) pk = fmax(pk, fx_of(&t, fz, 0, k));
      KO_TIRE_CHECK("Magic Formula front tire peak longitudinal force at 330 N (N)", pk, 0.9 * fz,
                    1e-7, 0, "Pacejka 2012, D_x = mu_x Fz");
      /* a point evaluated from the formula by hand: alpha = 3 deg */
      double a = 3 * KO_DEG, Ba = B * a;
      double want = -1.5 * fz * sin(C * atan(Ba - E * (Ba - atan(Ba))));
      KO_TIRE_CHECK("Magic Formula front tire Fy at 3 deg slip, 330 N (N)", fy_of(&t, fz, a, 0), want,
                    1e-12, 0, "Pacejka 2012 eq. 4.E19");
      /* combined slip weights G_yk = cos(rCy1 atan(rBy1 k)), G_xa = cos(rCx1 atan(rBx1 a)) */
      double k = 0.05;
      KO_TIRE_CHECK("Magic Formula front tire combined Fy at 3 deg and 5 % slip, 330 N (N)",
                    fy_of(&t, fz, a, k), want * cos(0.6 * atan(12.0 * k)), 1e-12, 0,
                    "Pacejka 2012, G_yk = cos(rCy1 atan(rBy1 k))");
      double fxk = fx_of(&t, fz, 0, k);
      KO_TIRE_CHECK("Magic Formula front tire combined Fx at 3 deg and 5 % slip, 330 N (N)",
                    fx_of(&t, fz, a, k), fxk * cos(1.0 * atan(14.0 * a)), 1e-12, 0,
                    "Pacejka 2012, G_xa = cos(rCx1 atan(rBx1 a))");
      /* odd symmetry */
      for (double s = -0.3; s <= 0.3; s += 0.05) {
        KO_CHECK_CLOSE(fy_of(&t, fz, -s, 0.02), -fy_of(&t, fz, s, 0.02), 1e-13, 1e-12);
        KO_CHECK_CLOSE(fx_of(&t, fz, 0.02, -s), -fx_of(&t, fz, 0.02, s), 1e-13, 1e-12);
      }
    }
  }
}
#undef KO_TIRE_CHECK

static void test_zero_load(void) {
  ko_tire t;
  for (int m = 0; m < 2; m++) {
    ko_tire_defaults(&t, 1);
    t.model = m ? KO_TIRE_MAGIC : KO_TIRE_BILINEAR;
    const double fz[] = {0.0, -10.0, 1e-300, 1e-12};
    for (size_t i = 0; i < 4; i++) {
      double fx = 1, fy = 1;
      ko_tire_forces(&t, fz[i], 0.2, 0.1, &fx, &fy);
      KO_CHECK(isfinite(fx) && isfinite(fy));
      KO_CHECK(fabs(fx) <= 2 * fmax(fz[i], 0) && fabs(fy) <= 2 * fmax(fz[i], 0));
    }
    double fx, fy;
    ko_tire_forces(&t, 0.0, 0.2, 0.1, &fx, &fy);
    KO_CHECK(fx == 0.0 && fy == 0.0);
    ko_tire_forces(&t, 300.0, NAN, 0.1, &fx, &fy);
    KO_CHECK(fx == 0.0 && fy == 0.0);
    ko_tire_forces(&t, 300.0, 1e6, -1e6, &fx, &fy);
    KO_CHECK(isfinite(fx) && isfinite(fy));
  }
}

static void test_bilinear(void) {
  ko_tire t;
  ko_tire_defaults(&t, 0);
  t.model = KO_TIRE_BILINEAR;
  t.bl_cornering_per_rad = 30.0;
  t.bl_alpha_sat_rad = 0.05;
  t.bl_fz_sat_N = 800.0;
  t.bl_mu_x = 1.0;
  t.bl_slip_stiffness = 20.0;
  /* linear region: Fy = -c Fz alpha */
  KO_CHECK_CLOSE(fy_of(&t, 400, 0.02, 0), -30.0 * 400 * 0.02, 1e-14, 0);
  /* slip-angle saturation: constant beyond alpha_sat, continuous at it */
  KO_CHECK_CLOSE(fy_of(&t, 400, 0.05, 0), -30.0 * 400 * 0.05, 1e-14, 0);
  KO_CHECK_CLOSE(fy_of(&t, 400, 0.2, 0), -30.0 * 400 * 0.05, 1e-14, 0);
  KO_CHECK_CLOSE(fy_of(&t, 400, -0.2, 0), 30.0 * 400 * 0.05, 1e-14, 0);
  /* load saturation: no more force beyond Fz_sat */
  KO_CHECK_CLOSE(fy_of(&t, 1200, 0.02, 0), -30.0 * 800 * 0.02, 1e-14, 0);
  KO_CHECK_CLOSE(fy_of(&t, 800, 0.02, 0), fy_of(&t, 1000, 0.02, 0), 1e-14, 0);
  /* longitudinal: Fx = Fz C_k kappa up to mu_x Fz */
  KO_CHECK_CLOSE(fx_of(&t, 400, 0, 0.02), 400 * 20.0 * 0.02, 1e-14, 0);
  KO_CHECK_CLOSE(fx_of(&t, 400, 0, 0.3), 400 * 1.0, 1e-14, 0);
  /* friction ellipse: both saturated gives a point on the ellipse */
  double fx, fy;
  ko_tire_forces(&t, 400, 0.1, 0.2, &fx, &fy);
  double fxm = 400.0, fym = 30.0 * 400 * 0.05;
  KO_VALIDATE("vehicle", "bilinear tire both saturated, (Fx/Fx_max)^2 + (Fy/Fy_max)^2",
              (fx / fxm) * (fx / fxm) + (fy / fym) * (fy / fym), 1.0, 1e-12, 0,
              "friction ellipse");
  KO_CHECK_CLOSE(fx / fy, 400.0 / -600.0, 1e-12, 0); /* direction kept */
  /* inside the ellipse: untouched */
  ko_tire_forces(&t, 400, 0.01, 0.01, &fx, &fy);
  KO_CHECK_CLOSE(fx, 400 * 20.0 * 0.01, 1e-14, 0);
  KO_CHECK_CLOSE(fy, -30.0 * 400 * 0.01, 1e-14, 0);
}

static void test_radial(void) {
  ko_tire t;
  ko_tire_defaults(&t, 0);
  KO_CHECK_CLOSE(ko_tire_radial_stiffness(&t, 0), 64.5e3, 1e-15, 0);
  ko_tire_defaults(&t, 1);
  KO_CHECK_CLOSE(ko_tire_radial_stiffness(&t, 10), 61.3e3, 1e-15, 0);
  t.n_table = 3;
  t.table_pressure_Pa[0] = 0.4e5; t.table_k_N_per_m[0] = 40e3;
  t.table_pressure_Pa[1] = 0.6e5; t.table_k_N_per_m[1] = 50e3;
  t.table_pressure_Pa[2] = 1.0e5; t.table_k_N_per_m[2] = 70e3;
  t.pressure_Pa = 0.5e5;
  KO_VALIDATE("vehicle", "tire radial stiffness between table pressures (N/m)",
              ko_tire_radial_stiffness(&t, 0), 45e3, 1e-14, 0, "linear interpolation by hand");
  t.pressure_Pa = 0.9e5;
  KO_CHECK_CLOSE(ko_tire_radial_stiffness(&t, 0), 65e3, 1e-14, 0);
  t.pressure_Pa = 0.6e5;
  KO_CHECK_CLOSE(ko_tire_radial_stiffness(&t, 0), 50e3, 1e-14, 0);
  t.pressure_Pa = 0.2e5; /* held at the ends */
  KO_CHECK_CLOSE(ko_tire_radial_stiffness(&t, 0), 40e3, 1e-14, 0);
  t.pressure_Pa = 1.5e5;
  KO_CHECK_CLOSE(ko_tire_radial_stiffness(&t, 0), 70e3, 1e-14, 0);
  t.speed_stiffening_s_per_m = 0.002; /* k (1 + c |v|) */
  KO_CHECK_CLOSE(ko_tire_radial_stiffness(&t, -20), 70e3 * 1.04, 1e-14, 0);
}

/* ko_tire_peak_fx against the largest |Fx| found by a fine sweep of the
 * slip ratio (both models, several loads and slip angles): the sweep's
 * maximum is at most the peak and within the sweep's resolution of it. */
static void test_peak_fx(void) {
  for (int model = 0; model < 2; model++) {
    ko_tire t;
    ko_tire_defaults(&t, 1);
    t.model = model ? KO_TIRE_MAGIC : KO_TIRE_BILINEAR;
    const double loads[3] = {150, 560, 1000}, alphas[3] = {0, 0.03, -0.08};
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) {
        double best = 0.0;
        for (int n = -40000; n <= 40000; n++)
          best = fmax(best, fabs(fx_of(&t, loads[i], alphas[j], 1e-5 * n)));
        double peak = ko_tire_peak_fx(&t, loads[i], alphas[j]);
        KO_CHECK(best <= peak * (1 + 1e-12));
        KO_CHECK_CLOSE(best, peak, 1e-6, 0);
      }
    KO_CHECK(ko_tire_peak_fx(&t, 0.0, 0.02) == 0.0);
    KO_CHECK(ko_tire_peak_fx(&t, -50.0, 0.02) == 0.0);
  }
}

/* Pacejka's equations (docs/vehicle.md 1.2, 1.4) written out with libm's
 * atan, sin, cos, exp and the general forms sin(c atan u), cos(c atan u). */
static void magic_libm(const ko_tire *t, double Fz, double a, double k, double g, double *Fx,
                       double *Fy) {
  double fz0 = t->lambda_Fz0 * t->Fz0_N, dfz = (Fz - fz0) / fz0;
  double ay = t->pHy3 * g - a;
  double Dy = (t->pDy1 + t->pDy2 * dfz) * (1.0 - t->pDy3 * g * g) * Fz, Cy = t->pCy1;
  double Ky = t->pKy1 * fz0 * sin(t->pKy4 * atan(Fz / (t->pKy2 * fz0))) * (1.0 - t->pKy3 * fabs(g));
  double Ey = fmin(t->pEy1 * (1.0 - (t->pEy3 + t->pEy4 * g) * (ay > 0 ? 1.0 : -1.0)), 1.0);
  double By = Ky / (Cy * Dy), x = By * ay;
  double fy0 = Dy * sin(Cy * atan(x - Ey * (x - atan(x)))) + Fz * (t->pVy3 + t->pVy4 * dfz) * g;
  double Dx = t->pDx1 * Fz, Cx = t->pCx1;
  double Kx = Fz * (t->pKx1 + t->pKx2 * dfz) * exp(t->pKx3 * dfz), Bx = Kx / (Cx * Dx);
  double fx0 = Dx * sin(Cx * atan(Bx * k - t->pEx1 * (Bx * k - atan(Bx * k))));
  *Fx = cos(t->rCx1 * atan(t->rBx1 * a)) * fx0;
  *Fy = cos(t->rCy1 * atan(t->rBy1 * k)) * fy0;
}

static int same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

static void test_four(void) {
  ko_tire tf, tr;
  ko_tire_defaults(&tf, 0);
  ko_tire_defaults(&tr, 1);
  /* camber terms on the rear tire (zero by default), so that every term
   * of the lateral equations is exercised */
  tr.pHy3 = 0.05;
  tr.pDy2 = -0.1;
  tr.pDy3 = 0.5;
  tr.pKy3 = 0.2;
  tr.pEy3 = 0.1;
  tr.pEy4 = 0.3;
  tr.pVy3 = 0.02;
  tr.pVy4 = -0.01;
  int differ = 0, far = 0, n = 0;
  for (int c = 0; c < 600; c++) {
    double Fz[4], a[4], k[4], g[4], fx[4], fy[4];
    for (int i = 0; i < 4; i++) {
      int j = 4 * c + i;
      Fz[i] = 50.0 + 7.3 * (j % 157);
      a[i] = -0.3 + 0.6 * ((j * 37) % 101) / 100.0;
      k[i] = i < 2 ? 0.0 : -0.2 + 0.4 * ((j * 53) % 89) / 88.0;
      g[i] = -0.05 + 0.1 * ((j * 11) % 13) / 12.0;
    }
    if (c % 7 == 0) k[3] = 0.0;      /* one rear lane without slip */
    if (c % 11 == 0) Fz[1] = -10.0;  /* a lifted wheel */
    if (c % 13 == 0) a[2] = NAN;     /* an invalid input on one lane */
    ko_tire_forces_four(&tf, &tr, Fz, a, k, g, fx, fy);
    for (int i = 0; i < 4; i++) {
      const ko_tire *t = i < 2 ? &tf : &tr;
      double fx1, fy1, fxl, fyl;
      ko_tire_forces_camber(t, Fz[i], a[i], k[i], g[i], &fx1, &fy1);
      differ += !same_bits(fx[i], fx1) || !same_bits(fy[i], fy1);
      if (Fz[i] > 0 && isfinite(a[i])) {
        magic_libm(t, Fz[i], a[i], k[i], g[i], &fxl, &fyl);
        far += !ko_close(fx[i], fxl, 1e-12, 1e-10) || !ko_close(fy[i], fyl, 1e-12, 1e-10);
        n++;
      } else {
        far += fx[i] != 0.0 || fy[i] != 0.0;
      }
    }
  }
  printf("four-tire pass: %d lanes differ from single calls, %d of %d off the libm equations\n",
         differ, far, n);
  KO_CHECK(differ == 0);
  KO_CHECK(far == 0);
  /* the bilinear model through the same pass */
  tf.model = tr.model = KO_TIRE_BILINEAR;
  double Fz[4] = {300, 320, 340, 360}, a[4] = {0.01, 0.05, -0.02, 0.1},
         k[4] = {0, 0, 0.01, 0.2}, g[4] = {0, 0, 0, 0}, fx[4], fy[4];
  ko_tire_forces_four(&tf, &tr, Fz, a, k, g, fx, fy);
  for (int i = 0; i < 4; i++) {
    double fx1, fy1;
    ko_tire_forces(i < 2 ? &tf : &tr, Fz[i], a[i], k[i], &fx1, &fy1);
    KO_CHECK(same_bits(fx[i], fx1) && same_bits(fy[i], fy1));
  }
}

int main(void) {
  test_four();
  test_magic();
  test_peak_fx();
  test_zero_load();
  test_bilinear();
  test_radial();
  return ko_test_result();
}
