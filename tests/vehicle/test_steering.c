/* Steering: the four-bar closure against an independent construction (the
 * intersection of two circles, followed continuously from the assembly as
 * drawn), the hub height against the rotation built from rotation matrices
 * (T Rz(delta) T^T with T = Ry(-caster) Rx(.)), the first-order jacking, the
 * Ackermann percentage and the reference linkage's ratio. */
#include <math.h>
#include <string.h>

#include "test_util.h"
#include "vehicle/vehicle.h"

/* The intersection of circle (B, rb) and circle (C, rc) nearest to prev. */
static int circles(const double B[2], double rb, const double C[2], double rc,
                   const double prev[2], double out[2]) {
  double dx = C[0] - B[0], dy = C[1] - B[1], d = hypot(dx, dy);
  if (d > rb + rc || d < fabs(rb - rc)) return -1;
  double a = (rb * rb - rc * rc + d * d) / (2 * d), h = sqrt(fmax(rb * rb - a * a, 0));
  double mx = B[0] + a * dx / d, my = B[1] + a * dy / d;
  double p1[2] = {mx + h * dy / d, my - h * dx / d}, p2[2] = {mx - h * dy / d, my + h * dx / d};
  double e1 = hypot(p1[0] - prev[0], p1[1] - prev[1]), e2 = hypot(p2[0] - prev[0], p2[1] - prev[1]);
  memcpy(out, e1 <= e2 ? p1 : p2, 2 * sizeof(double));
  return 0;
}

static void test_fourbar(void) {
  ko_steering s;
  double fl[2] = {0.02, 0.47}, fr[2] = {0.0, -0.49};
  ko_steering_reference(&s, fl, fr, -1.05);
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  for (int side = 0; side < 2; side++) {
    const double *A = s.column_xy_m, *B = s.kingpin_xy_m[side];
    const double *C0 = s.inner_xy_m[side], *D0 = s.outer_xy_m[side];
    double rb = hypot(D0[0] - B[0], D0[1] - B[1]), L = hypot(D0[0] - C0[0], D0[1] - C0[1]);
    for (int dir = -1; dir <= 1; dir += 2) {
      double D[2] = {D0[0], D0[1]};
      for (int step = 1; step <= 400; step++) {
        double th = dir * step * 0.1 * KO_DEG; /* to 40 deg */
        double c = cos(th), sn = sin(th);
        double C[2] = {A[0] + c * (C0[0] - A[0]) - sn * (C0[1] - A[1]),
                       A[1] + sn * (C0[0] - A[0]) + c * (C0[1] - A[1])};
        double Dn[2] = {D[0], D[1]};
        KO_CHECK(circles(B, rb, C, L, D, Dn) == 0);
        memcpy(D, Dn, sizeof D);
        if (step % 25) continue;
        double want = atan2((D0[0] - B[0]) * (D[1] - B[1]) - (D0[1] - B[1]) * (D[0] - B[0]),
                            (D0[0] - B[0]) * (D[0] - B[0]) + (D0[1] - B[1]) * (D[1] - B[1]));
        double w[2];
        KO_CHECK_OK(ko_steering_wheel_angles(&s, th, w, &ctx), &ctx);
        if (side == 0 && dir == 1 && step == 400)
          KO_VALIDATE("vehicle", "four-bar left wheel angle at 40 deg of steering column (rad)",
                      w[side], want, 1e-9, 1e-12, "independent circle intersection");
        else
          KO_CHECK_CLOSE(w[side], want, 1e-9, 1e-12);
      }
    }
  }
  /* straight ahead is straight */
  double w[2];
  KO_CHECK_OK(ko_steering_wheel_angles(&s, 0.0, w, &ctx), &ctx);
  KO_CHECK_CLOSE(w[0], 0.0, 0, 1e-14);
  KO_CHECK_CLOSE(w[1], 0.0, 0, 1e-14);
  /* a linkage that cannot close: KO_ERR_INPUT, not NaN */
  ko_ctx_clear(&ctx);
  KO_CHECK(ko_steering_wheel_angles(&s, 80 * KO_DEG, w, &ctx) == KO_ERR_INPUT);
  KO_CHECK(ctx.status == KO_ERR_INPUT && strstr(ctx.message, "cannot close"));
  ko_ctx_clear(&ctx);
  KO_CHECK(ko_steering_wheel_angles(&s, NAN, w, &ctx) == KO_ERR_INPUT);
}

static void test_reference(void) {
  ko_steering s;
  double fl[2] = {0.0, 0.48}, fr[2] = {0.0, -0.48};
  ko_steering_reference(&s, fl, fr, -1.095);
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  double w[2], wm[2];
  for (double sw = 5; sw <= 30; sw += 5) {
    KO_CHECK_OK(ko_steering_wheel_angles(&s, sw * KO_DEG, w, &ctx), &ctx);
    KO_CHECK_OK(ko_steering_wheel_angles(&s, -sw * KO_DEG, wm, &ctx), &ctx);
    /* mirror symmetry of a symmetric linkage */
    KO_CHECK_CLOSE(wm[0], -w[1], 1e-12, 1e-15);
    KO_CHECK_CLOSE(wm[1], -w[0], 1e-12, 1e-15);
    /* both wheels turn left, the inner one more */
    KO_CHECK(w[0] > w[1] && w[1] > 0);
    double ratio = sw * KO_DEG / (0.5 * (w[0] + w[1]));
    KO_CHECK(ratio > 1.0 && ratio < 1.3);
    double ack = ko_steering_ackermann_percent(&s, 1.095, w);
    KO_CHECK(ack > 80 && ack < 120);
    KO_CHECK_CLOSE(ko_steering_ackermann_percent(&s, 1.095, wm), ack, 1e-9, 0);
  }
  /* the Ackermann percentage of an exact Ackermann pair and of parallel steer */
  double L = 1.0, trk = fabs(s.kingpin_xy_m[0][1] - s.kingpin_xy_m[1][1]);
  double dout = 0.2, din = atan(1.0 / (1.0 / tan(dout) - trk / L));
  double pair[2] = {din, dout};
  KO_VALIDATE("vehicle", "Ackermann percentage of an exact Ackermann pair (%)",
              ko_steering_ackermann_percent(&s, L, pair), 100.0, 1e-12, 0,
              "Ackermann geometry cot(d_out) - cot(d_in) = track/L");
  double par[2] = {-0.2, -0.2};
  KO_CHECK_CLOSE(ko_steering_ackermann_percent(&s, L, par), 0.0, 0, 1e-12);
  /* Lot & Dal Bianco 2016: front jacking about 0.058 m per rad */
  double d[2] = {1e-6, 1e-6}, dz[2];
  ko_steering_hub_heights(&s, d, dz);
  KO_VALIDATE("vehicle", "reference linkage front jacking per rad of wheel steer (m/rad)",
              -dz[0] / 1e-6, 0.058, 0.05, 0, "Lot & Dal Bianco 2016");
  KO_CHECK_CLOSE(dz[1] / 1e-6, 0.058, 0.05, 0);
}

/* Rotation matrices: Rx, Ry, Rz (right-handed, active). */
static void mat_rot(int axis, double a, double R[3][3]) {
  double c = cos(a), s = sin(a);
  memset(R, 0, 9 * sizeof(double));
  int i = (axis + 1) % 3, j = (axis + 2) % 3;
  R[axis][axis] = 1;
  R[i][i] = c; R[i][j] = -s; R[j][i] = s; R[j][j] = c;
}
static void mat_mul(double A[3][3], double B[3][3], double out[3][3]) {
  double t[3][3];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      t[i][j] = 0;
      for (int k = 0; k < 3; k++) t[i][j] += A[i][k] * B[k][j];
    }
  memcpy(out, t, sizeof t);
}

static void test_hub_heights(void) {
  ko_steering s;
  memset(&s, 0, sizeof s);
  const double casters[] = {0.0, 14 * KO_DEG, 20 * KO_DEG};
  const double kpis[] = {0.0, 8 * KO_DEG, 12 * KO_DEG};
  for (int ic = 0; ic < 3; ic++)
    for (int ik = 0; ik < 3; ik++) {
      s.caster_rad = casters[ic];
      s.kpi_rad = kpis[ik];
      s.spindle_m = 0.15;
      for (double d = -0.6; d <= 0.6; d += 0.1) {
        double wr[2] = {d, -0.7 * d}, dz[2];
        ko_steering_hub_heights(&s, wr, dz);
        for (int side = 0; side < 2; side++) {
          double sy = side ? -1 : 1;
          /* T takes z to the kingpin axis: Ry(-caster) Rx(sy atan(tan(kpi) cos(caster))) */
          double Rx[3][3], Ry[3][3], Rz[3][3], T[3][3], Tt[3][3], M[3][3];
          mat_rot(0, sy * atan(tan(s.kpi_rad) * cos(s.caster_rad)), Rx);
          mat_rot(1, -s.caster_rad, Ry);
          mat_mul(Ry, Rx, T);
          for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) Tt[i][j] = T[j][i];
          mat_rot(2, wr[side], Rz);
          mat_mul(T, Rz, M);
          mat_mul(M, Tt, M);
          double r0[3] = {0, sy * 0.15, 0};
          double z = M[2][0] * r0[0] + M[2][1] * r0[1] + M[2][2] * r0[2];
          if (ic == 1 && ik == 1 && side == 0 && fabs(d - 0.3) < 1e-9)
            KO_VALIDATE("vehicle",
                        "left hub height change, caster 14 deg, KPI 8 deg, 0.3 rad steer (m)",
                        dz[side], z, 1e-12, 1e-15, "rotation matrices T Rz(delta) T^T");
          else
            KO_CHECK_CLOSE(dz[side], z, 1e-12, 1e-15);
        }
        if (s.kpi_rad == 0) { /* exactly -l sin(caster) sin(delta), left */
          if (ic == 1 && fabs(d - 0.3) < 1e-9)
            KO_VALIDATE("vehicle", "left hub height change, caster 14 deg, no KPI, 0.3 rad steer (m)",
                        dz[0], -0.15 * sin(s.caster_rad) * sin(d), 1e-12, 1e-15,
                        "closed form -l sin(caster) sin(delta)");
          else
            KO_CHECK_CLOSE(dz[0], -0.15 * sin(s.caster_rad) * sin(d), 1e-12, 1e-15);
        }
      }
    }
  /* a left turn: inner (left) wheel down, outer up */
  s.caster_rad = 18 * KO_DEG;
  s.kpi_rad = 10 * KO_DEG;
  double wr[2] = {0.3, 0.25}, dz[2];
  ko_steering_hub_heights(&s, wr, dz);
  KO_CHECK(dz[0] < 0 && dz[1] > 0);
}

int main(void) {
  test_fourbar();
  test_reference();
  test_hub_heights();
  return ko_test_result();
}
