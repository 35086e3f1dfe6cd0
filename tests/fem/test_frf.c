/* Harmonic response by modal superposition (ko_frf_modal):
 * - a single-DOF oscillator against its closed-form accelerance
 *   A = -w^2 / (k - m w^2 + i c w), c = 2 zeta sqrt(k m), peak 1/(2 zeta m);
 * - a free-free spring-mass chain (one rigid-body mode as a mass line) against
 *   the direct complex solve (K - w^2 M + i w C) X = F with the modal damping
 *   matrix C = M Phi diag(2 zeta w_k) Phi^T M (the damping that modal
 *   superposition assumes), with all modes from LAPACKE_dsygvd;
 * - reciprocity H_ij = H_ji of both;
 * - bad input. */
#include <complex.h>
#include <lapacke.h>
#include <math.h>
#include <string.h>

#include "fem/fem.h"
#include "test_util.h"

static void test_sdof(void) {
  const double m = 2.5, k = 4.0e5, zeta = 0.01;
  double wn = sqrt(k / m), fn = wn / (2 * KO_PI), c = 2 * zeta * sqrt(k * m);
  double phi = 1 / sqrt(m);
  enum { NF = 201 };
  double f[NF], re[NF], im[NF];
  for (int i = 0; i < NF; i++) f[i] = fn * 2.0 * i / (NF - 1);
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  KO_CHECK_OK(ko_frf_modal(1, &wn, &phi, &phi, zeta, f, NF, re, im, &ctx), &ctx);
  for (int i = 0; i < NF; i++) {
    double w = 2 * KO_PI * f[i];
    double complex a = -w * w / (k - m * w * w + I * c * w);
    if (i == 150) { /* 1.5 f_n */
      KO_VALIDATE("fem", "SDOF accelerance at 1.5 f_n, real part (1/kg)", re[i], creal(a), 1e-12,
                  1e-15, "closed form -w^2/(k - m w^2 + i c w)");
      KO_VALIDATE("fem", "SDOF accelerance at 1.5 f_n, imaginary part (1/kg)", im[i], cimag(a),
                  1e-12, 1e-15, "closed form -w^2/(k - m w^2 + i c w)");
    } else {
      KO_CHECK_CLOSE(re[i], creal(a), 1e-12, 1e-15);
      KO_CHECK_CLOSE(im[i], cimag(a), 1e-12, 1e-15);
    }
  }
  /* at resonance: |A| = 1/(2 zeta m), phase +90 deg (acceleration leads force
   * by 90 deg at resonance for this sign convention: A = i/(2 zeta m)) */
  KO_VALIDATE("fem", "SDOF accelerance magnitude at resonance (1/kg)", hypot(re[100], im[100]),
              1 / (2 * zeta * m), 1e-12, 0, "closed form 1/(2 zeta m)");
  KO_VALIDATE("fem",
              "SDOF accelerance phase at resonance (deg; abs. tol. 1e-9 deg)",
              atan2(im[100], re[100]) / KO_DEG,
              90.0, 0, 1e-9, "closed form");
  /* far above resonance: the mass line 1/m, phase 0 */
  double fh = 100 * fn, rh, ih;
  KO_CHECK_OK(ko_frf_modal(1, &wn, &phi, &phi, zeta, &fh, 1, &rh, &ih, &ctx), &ctx);
  KO_VALIDATE("fem", "SDOF accelerance at 100 f_n (1/kg)", rh, 1 / m, 1e-3, 0,
              "mass line 1/m");
}

/* Free-free chain of n masses joined by springs. */
static void test_chain(void) {
  enum { N = 4, NF = 60 };
  const double mass[N] = {1.0, 2.0, 1.5, 0.7}, kk[N - 1] = {3e5, 1e5, 2e5};
  const double zeta = 0.02;
  double K[N * N] = {0}, M[N * N] = {0};
  for (int i = 0; i < N; i++) M[i * N + i] = mass[i];
  for (int s = 0; s < N - 1; s++) {
    K[s * N + s] += kk[s];
    K[(s + 1) * N + s + 1] += kk[s];
    K[s * N + s + 1] -= kk[s];
    K[(s + 1) * N + s] -= kk[s];
  }
  double A[N * N], B[N * N], lam[N];
  memcpy(A, K, sizeof A);
  memcpy(B, M, sizeof B);
  KO_CHECK(LAPACKE_dsygvd(LAPACK_COL_MAJOR, 1, 'V', 'U', N, A, N, B, N, lam) == 0);
  double omega[N];
  for (int k = 0; k < N; k++) omega[k] = k == 0 ? 0.0 : sqrt(lam[k]);
  KO_CHECK(fabs(lam[0]) < 1e-6 * lam[1]); /* one rigid-body mode */
  /* modal damping matrix C = M Phi diag(2 zeta w_k) Phi^T M */
  double C[N * N] = {0};
  for (int k = 0; k < N; k++) {
    double mp[N];
    for (int i = 0; i < N; i++) mp[i] = mass[i] * A[k * N + i];
    for (int i = 0; i < N; i++)
      for (int j = 0; j < N; j++) C[j * N + i] += 2 * zeta * omega[k] * mp[i] * mp[j];
  }
  double f[NF];
  for (int i = 0; i < NF; i++) f[i] = 5.0 + 10.0 * i;
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  for (int r = 0; r < N; r++)
    for (int e = 0; e < N; e++) {
      double pr[N], pe[N], re[NF], im[NF], re2[NF], im2[NF];
      for (int k = 0; k < N; k++) {
        pr[k] = A[k * N + r];
        pe[k] = A[k * N + e];
      }
      KO_CHECK_OK(ko_frf_modal(N, omega, pr, pe, zeta, f, NF, re, im, &ctx), &ctx);
      KO_CHECK_OK(ko_frf_modal(N, omega, pe, pr, zeta, f, NF, re2, im2, &ctx), &ctx);
      for (int i = 0; i < NF; i++) {
        double w = 2 * KO_PI * f[i];
        lapack_complex_double D[N * N], x[N];
        lapack_int piv[N];
        for (int q = 0; q < N * N; q++) D[q] = K[q] - w * w * M[q] + I * w * C[q];
        for (int q = 0; q < N; q++) x[q] = q == e ? 1.0 : 0.0;
        KO_CHECK(LAPACKE_zgesv(LAPACK_COL_MAJOR, N, 1, D, N, piv, x, N) == 0);
        double complex a = -w * w * x[r];
        double scale = cabs(a);
        if (r == 0 && e == 3 && i == 10) { /* end to end at 105 Hz */
          KO_VALIDATE("fem",
                      "4-mass chain end-to-end accelerance at 105 Hz, real part "
                      "(1/kg; abs. tol. 1e-9 abs(H))",
                      re[i], creal(a), 0, 1e-9 * scale + 1e-14,
                      "direct complex solve (LAPACK zgesv)");
          KO_VALIDATE("fem", "4-mass chain accelerance at 105 Hz, Re H_14 vs Re H_41 (1/kg)",
                      re2[i], re[i], 1e-12, 1e-15, "reciprocity");
        } else {
          KO_CHECK_CLOSE(re[i], creal(a), 0, 1e-9 * scale + 1e-14);
          KO_CHECK_CLOSE(re2[i], re[i], 1e-12, 1e-15);
        }
        KO_CHECK_CLOSE(im[i], cimag(a), 0, 1e-9 * scale + 1e-14);
        /* reciprocity */
        KO_CHECK_CLOSE(im2[i], im[i], 1e-12, 1e-15);
      }
    }
}

static void test_bad_input(void) {
  double w = 100, p = 1, f = 10, nan_f = NAN, re, im;
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  KO_CHECK(ko_frf_modal(1, &w, &p, &p, -0.01, &f, 1, &re, &im, &ctx) == KO_ERR_INPUT);
  ko_ctx_init(&ctx);
  KO_CHECK(ko_frf_modal(1, &w, &p, &p, 0.01, &nan_f, 1, &re, &im, &ctx) == KO_ERR_INPUT);
  /* undamped at resonance: a clear error, not an infinity */
  double fr = w / (2 * KO_PI);
  ko_ctx_init(&ctx);
  KO_CHECK(ko_frf_modal(1, &w, &p, &p, 0.0, &fr, 1, &re, &im, &ctx) == KO_ERR_NUMERIC);
  KO_CHECK(strstr(ctx.message, "damping") != NULL);
}

int main(void) {
  test_sdof();
  test_chain();
  test_bad_input();
  return ko_test_result();
}
