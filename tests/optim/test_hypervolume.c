/* Hypervolume in 2 and 3 objectives against exact hand-computed values,
 * inclusion-exclusion on small random sets, and the analytic values of the
 * ZDT1 (2/3), ZDT2 (1/3) and DTLZ2 (1 - pi/6) fronts.  For the sampled
 * fronts the tolerance is the sampling error bound itself: the samples lie on
 * the front, so their hypervolume is a lower bound of the exact one, and the
 * "lower corner" of every sampling cell (the componentwise minimum of the
 * front over the cell, attained at the cell's corners because each objective
 * is monotone in the parameters) dominates the whole cell, so their
 * hypervolume is an upper bound.  The test asserts lower <= exact <= upper
 * and that upper - lower is as small as the sampling step predicts. */
#include <math.h>
#include <stdlib.h>

#include "optim/pareto.h"
#include "test_util.h"

static double hv(const double *f, size_t n, int m, const double *ref) {
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  double v = NAN;
  KO_CHECK_OK(ko_hypervolume(f, n, m, ref, &v, &ctx), &ctx);
  return v;
}

static void hand_cases(void) {
  const double r2[2] = {4, 4};
  const double a[] = {1, 3, 2, 2, 3, 1};
  KO_CHECK_CLOSE(hv(a, 3, 2, r2), 6.0, 0, 1e-15);
  /* plus a dominated point, a duplicate, a point beyond ref, a NaN */
  const double b[] = {3, 1, 2.5, 2.5, 1, 3, 2, 2, 5, 0, 2, 2, NAN, 0, 0, 4};
  KO_VALIDATE("optim",
              "2-D hypervolume of a staircase with dominated, duplicate, outside and NaN points "
              "(abs. tol. 1e-15)",
              hv(b, 8, 2, r2), 6.0, 0, 1e-15, "hand calculation");
  KO_CHECK_CLOSE(hv(b, 0, 2, r2), 0.0, 0, 0);
  const double r3a[3] = {1, 2, 3};
  const double c[] = {0, 0, 0};
  KO_CHECK_CLOSE(hv(c, 1, 3, r3a), 6.0, 0, 1e-15);
  const double r3[3] = {2, 2, 2};
  const double d[] = {0, 0, 1, 1, 1, 0};
  KO_CHECK_CLOSE(hv(d, 2, 3, r3), 5.0, 0, 1e-15); /* 4 + 2 - 1 */
  const double e[] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  KO_VALIDATE("optim",
              "3-D hypervolume of three unit points, reference (2, 2, 2) (abs. tol. 1e-15)",
              hv(e, 3, 3, r3),
              7.0, 0, 1e-15, "inclusion-exclusion 12 - 6 + 1"); /* 12 - 6 + 1 */
  /* all at one height: area times (r3 - z) */
  const double g[] = {1, 3, 0.5, 2, 2, 0.5, 3, 1, 0.5};
  const double r3g[3] = {4, 4, 2};
  KO_CHECK_CLOSE(hv(g, 3, 3, r3g), 6.0 * 1.5, 0, 1e-14);
  /* bad dimension and reference */
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  double v;
  KO_CHECK(ko_hypervolume(a, 3, 4, r2, &v, &ctx) == KO_ERR_INPUT);
  ko_ctx_init(&ctx);
  const double rn[2] = {NAN, 1};
  KO_CHECK(ko_hypervolume(a, 3, 2, rn, &v, &ctx) == KO_ERR_INPUT);
}

/* Exact hypervolume by inclusion-exclusion over all subsets: the union of
 * boxes [f_i, ref] has measure sum over non-empty S of (-1)^(|S|+1)
 * prod_j (ref_j - max_{i in S} f_ij). */
static double hv_incl_excl(const double *f, size_t n, int m, const double *ref) {
  double total = 0;
  for (unsigned s = 1; s < (1u << n); s++) {
    double vol = 1;
    int bits = 0;
    for (int j = 0; j < m; j++) {
      double mx = -INFINITY;
      for (size_t i = 0; i < n; i++)
        if (s & (1u << i) && f[i * m + j] > mx) mx = f[i * m + j];
      vol *= ref[j] > mx ? ref[j] - mx : 0;
    }
    for (size_t i = 0; i < n; i++) bits += (s >> i) & 1u;
    total += (bits % 2 ? 1 : -1) * vol;
  }
  return total;
}

static void random_cases(void) {
  srand(7);
  const double ref[3] = {1, 1, 1};
  for (int trial = 0; trial < 200; trial++) {
    int m = 2 + trial % 2;
    size_t n = 1 + (size_t)(rand() % 10);
    double f[30];
    for (size_t i = 0; i < n * (size_t)m; i++) {
      /* coarse grid values so that ties and equal coordinates occur */
      f[i] = (double)(rand() % 8) / 8.0;
    }
    KO_CHECK_CLOSE(hv(f, n, m, ref), hv_incl_excl(f, n, m, ref), 1e-12, 1e-14);
  }
}

static void zdt(int which, size_t N) {
  /* f1 = i/N, f2 = 1 - sqrt(f1) (ZDT1) or 1 - f1^2 (ZDT2) */
  double *lo = malloc(sizeof(double) * 2 * (N + 1));
  double *up = malloc(sizeof(double) * 2 * N);
  for (size_t i = 0; i <= N; i++) {
    double x = (double)i / (double)N;
    lo[2 * i] = x;
    lo[2 * i + 1] = which == 1 ? 1 - sqrt(x) : 1 - x * x;
  }
  for (size_t i = 0; i < N; i++) { /* cell [x_i, x_i+1]: min f1 at x_i, min f2 at x_i+1 */
    up[2 * i] = lo[2 * i];
    up[2 * i + 1] = lo[2 * i + 3];
  }
  const double ref[2] = {1, 1};
  double exact = which == 1 ? 2.0 / 3.0 : 1.0 / 3.0;
  double hlo = hv(lo, N + 1, 2, ref), hup = hv(up, N, 2, ref);
  KO_CHECK(hlo <= exact + 1e-15);
  KO_CHECK(hup >= exact - 1e-15);
  /* the bound: sum over cells of dx * df2 <= (1/N) * (f2(0) - f2(1)) = 1/N */
  KO_CHECK(hup - hlo <= (1.0 + 1e-9) / (double)N);
  if (N >= 100000) {
    char q[160];
    snprintf(q, sizeof q,
             "ZDT%d front hypervolume, %zu samples (tolerance: upper - lower bound %.1e)", which,
             N + 1, hup - hlo);
    KO_VALIDATE("optim", q, hlo, exact, 0, hup - hlo,
                which == 1 ? "Zitzler, Deb & Thiele 2000: ZDT1 HV 2/3"
                           : "Zitzler, Deb & Thiele 2000: ZDT2 HV 1/3");
  } else {
    KO_CHECK_CLOSE(hlo, exact, 0, hup - hlo);
  }
  fprintf(stderr, "ZDT%d N=%zu: HV %.10f (exact %.10f, bound %.2e)\n", which, N, hlo,
          exact, hup - hlo);
  free(lo);
  free(up);
}

static void dtlz2(size_t K) {
  /* f = (cos t cos p, cos t sin p, sin t), t, p in [0, pi/2], K x K cells */
  size_t np = (K + 1) * (K + 1);
  double *lo = malloc(sizeof(double) * 3 * np);
  double *up = malloc(sizeof(double) * 3 * K * K);
  double h = (KO_PI / 2) / (double)K;
  for (size_t a = 0; a <= K; a++)
    for (size_t b = 0; b <= K; b++) {
      double t = h * (double)a, p = h * (double)b;
      double *q = lo + 3 * (a * (K + 1) + b);
      q[0] = cos(t) * cos(p);
      q[1] = cos(t) * sin(p);
      q[2] = sin(t);
    }
  for (size_t a = 0; a < K; a++)
    for (size_t b = 0; b < K; b++) {
      double t0 = h * (double)a, t1 = h * (double)(a + 1);
      double p0 = h * (double)b, p1 = h * (double)(b + 1);
      double *q = up + 3 * (a * K + b);
      q[0] = cos(t1) * cos(p1); /* f1 decreases in t and p */
      q[1] = cos(t1) * sin(p0); /* f2 decreases in t, increases in p */
      q[2] = sin(t0);           /* f3 increases in t */
    }
  const double ref[3] = {1, 1, 1};
  double exact = 1 - KO_PI / 6;
  double t0 = ko_seconds();
  double hlo = hv(lo, np, 3, ref);
  double dt = ko_seconds() - t0;
  double hup = hv(up, K * K, 3, ref);
  KO_CHECK(hlo <= exact + 1e-12);
  KO_CHECK(hup >= exact - 1e-12);
  /* error of first order in the step: the cell's box gap is O(h) in every
   * coordinate over a surface of area pi/2, so upper - lower <= 3 h */
  KO_CHECK(hup - hlo <= 3 * h);
  if (K >= 1000) {
    char q[160];
    snprintf(q, sizeof q,
             "DTLZ2 3-objective front hypervolume, %zu samples (tolerance: upper - lower bound "
             "%.1e)",
             np, hup - hlo);
    KO_VALIDATE("optim", q, hlo, exact, 0, hup - hlo, "Deb et al. 2002: DTLZ2 HV 1 - pi/6");
  } else {
    KO_CHECK_CLOSE(hlo, exact, 0, hup - hlo);
  }
  fprintf(stderr, "DTLZ2 K=%zu (%zu points, %.3f s): HV %.8f (exact %.8f, bound %.2e)\n",
          K, np, dt, hlo, exact, hup - hlo);
  free(lo);
  free(up);
}

int main(void) {
  hand_cases();
  random_cases();
  zdt(1, 1000);
  zdt(1, 100000);
  zdt(2, 1000);
  zdt(2, 100000);
  dtlz2(50);
  dtlz2(200);
  dtlz2(1000);
  return ko_test_result();
}
