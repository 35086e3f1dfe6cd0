/* The in-house elementary functions (src/core/elementary.h) against the C
 * library's long-double atanl, sinl, cosl and expl (64-bit significands,
 * 11 bits beyond a double): the largest error in units in the last place
 * of the double result, over dense samples of the ranges the tire model
 * sees and random samples of each function's whole domain; the special
 * values; and a vectorised loop against the scalar code, bit for bit. */
#include <float.h>
#include <stdint.h>
#include <string.h>

#include "core/elementary.h"
#include "test_util.h"

/* As in src/vehicle/tire.c: without trapping-math GCC if-converts the
 * functions' selects and vectorises a loop over them (the values are the
 * same: the flag only concerns floating-point exceptions).  The same loop
 * is kept scalar by a function attribute, to compare bit for bit. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-trapping-math", "no-math-errno")
#define KO_SCALAR_LOOP __attribute__((noinline, optimize("no-tree-vectorize", "no-tree-slp-vectorize")))
#else
#define KO_SCALAR_LOOP
#endif

/* Error of got in ulps of the double nearest the reference ref. */
static double ulp_error(double got, long double ref) {
  if (isnan(got) || isnan(ref)) return isnan(got) && isnan(ref) ? 0.0 : INFINITY;
  if (isinf(ref) || isinf(got)) return (long double)got == ref ? 0.0 : INFINITY;
  int e;
  frexpl(ref, &e); /* |ref| = m 2^e, m in [0.5, 1) */
  int ulp_exp = e - 53 < -1074 ? -1074 : e - 53;
  return (double)(fabsl((long double)got - ref) / ldexpl(1.0L, ulp_exp));
}

/* xorshift64*: random doubles with the same sequence on every machine */
static uint64_t rng_state = 0x9e3779b97f4a7c15u;
static uint64_t rng_next(void) {
  rng_state ^= rng_state >> 12;
  rng_state ^= rng_state << 25;
  rng_state ^= rng_state >> 27;
  return rng_state * 0x2545f4914f6cdd1du;
}
/* uniform in [lo, hi] */
static double rng_uniform(double lo, double hi) {
  return lo + (hi - lo) * ((double)(rng_next() >> 11) * 0x1p-53);
}
/* a finite double with a uniformly random bit pattern (every binade alike) */
static double rng_any_finite(void) {
  for (;;) {
    uint64_t u = rng_next();
    double d;
    memcpy(&d, &u, sizeof d);
    if (isfinite(d)) return d;
  }
}

typedef double (*fn_d)(double);
typedef long double (*fn_ld)(long double);
static double sin1(double x) { return ko_sin(x); }
static double cos1(double x) { return ko_cos(x); }

/* Largest ulp error of f against ref over n evenly spaced points of [a, b]
 * and n uniformly random ones; where = the argument of the largest. */
static double max_error_range(fn_d f, fn_ld ref, double a, double b, int n, double *where) {
  double emax = 0.0;
  for (int i = 0; i < 2 * n; i++) {
    double x = i < n ? a + (b - a) * ((double)i / (double)(n - 1)) : rng_uniform(a, b);
    double e = ulp_error(f(x), ref((long double)x));
    if (e > emax) {
      emax = e;
      *where = x;
    }
  }
  return emax;
}

static void loop_vector(const double *restrict x, double *restrict out, int n) {
  for (int i = 0; i < n; i++) {
    double s, c;
    ko_sincos(0.5 * x[i], &s, &c);
    out[i] = ko_atan(x[i]) + s * c + ko_exp(0.25 * x[i]);
  }
}
KO_SCALAR_LOOP static void loop_scalar(const double *restrict x, double *restrict out, int n) {
  for (int i = 0; i < n; i++) {
    double s, c;
    ko_sincos(0.5 * x[i], &s, &c);
    out[i] = ko_atan(x[i]) + s * c + ko_exp(0.25 * x[i]);
  }
}

static int same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

int main(void) {
  double where = 0.0, e;
  const int n = 400000;

  /* The ranges: atan over the tire model's arguments (slip angles, B s of
   * the Magic Formula: |x| up to about 100); sin, cos over C atan(.) of the
   * Magic Formula (|C| pi/2 < 8 for C < 5) and the steer angles, then the
   * reduction's whole range; exp over exp(pKx3 dfz) (|dfz| of a few), then
   * the whole finite range including the subnormal results.  The bound is
   * the measured largest error rounded up to a whole ulp. */
  const struct {
    const char *name;
    fn_d f;
    fn_ld ref;
    double a, b;
    int n;
    double bound_ulp;
  } ranges[] = {
      {"atan [-100, 100]", ko_atan, atanl, -100.0, 100.0, n, 1.0},
      {"sin [-8, 8]", sin1, sinl, -8.0, 8.0, n, 2.0},
      {"cos [-8, 8]", cos1, cosl, -8.0, 8.0, n, 2.0},
      {"sin [-2^28, 2^28]", sin1, sinl, -KO_ELEM_TRIG_MAX, KO_ELEM_TRIG_MAX, n / 4, 3.0},
      {"cos [-2^28, 2^28]", cos1, cosl, -KO_ELEM_TRIG_MAX, KO_ELEM_TRIG_MAX, n / 4, 3.0},
      {"exp [-10, 10]", ko_exp, expl, -10.0, 10.0, n, 2.0},
      {"exp [-745, 709.78]", ko_exp, expl, -745.0, 709.78, n, 2.0},
  };
  for (size_t r = 0; r < sizeof ranges / sizeof ranges[0]; r++) {
    e = max_error_range(ranges[r].f, ranges[r].ref, ranges[r].a, ranges[r].b, ranges[r].n, &where);
    printf("%s: max %.3f ulp at %.17g\n", ranges[r].name, e, where);
    KO_CHECK(e <= ranges[r].bound_ulp);
  }
  /* atan over the whole double range: random bit patterns, every binade */
  double ea = 0.0;
  for (int i = 0; i < 2 * n; i++) {
    double x = rng_any_finite(), ei = ulp_error(ko_atan(x), atanl((long double)x));
    if (ei > ea) {
      ea = ei;
      where = x;
    }
  }
  printf("atan, random bit patterns: max %.3f ulp at %.17g\n", ea, where);
  KO_CHECK(ea <= 1.0);
  /* sin, cos near their zeros: the doubles around k pi/2, k = 1..64 */
  double ez = 0.0;
  for (int k = 1; k <= 64; k++) {
    double x = (double)k * 1.57079632679489661923;
    for (int j = 0; j < 8; j++) x = nextafter(x, 0.0);
    for (int j = -8; j <= 8; j++, x = nextafter(x, INFINITY)) {
      double es = ulp_error(ko_sin(x), sinl((long double)x));
      double ec = ulp_error(ko_cos(x), cosl((long double)x));
      ez = fmax(ez, fmax(es, ec));
    }
  }
  printf("sin, cos next to k pi/2, k <= 64: max %.3f ulp\n", ez);
  KO_CHECK(ez <= 1.0);

  /* special values */
  const double tiny = 0x1p-1074, big = DBL_MAX;
  KO_CHECK(same_bits(ko_atan(0.0), 0.0) && same_bits(ko_atan(-0.0), -0.0));
  KO_CHECK(ko_atan(INFINITY) == KO_ELEM_PIO2 && ko_atan(-INFINITY) == -KO_ELEM_PIO2);
  KO_CHECK(ko_atan(big) == KO_ELEM_PIO2 && ko_atan(-big) == -KO_ELEM_PIO2);
  KO_CHECK(ko_atan(tiny) == tiny && ko_atan(-1e-300) == -1e-300 && isnan(ko_atan(NAN)));
  KO_CHECK(ko_atan(1.0) == KO_ELEM_PIO4 && ko_atan(-1.0) == -KO_ELEM_PIO4);
  KO_CHECK(same_bits(ko_sin(0.0), 0.0) && same_bits(ko_sin(-0.0), -0.0));
  KO_CHECK(ko_cos(0.0) == 1.0 && ko_cos(-0.0) == 1.0);
  KO_CHECK(ko_sin(tiny) == tiny && ko_sin(-1e-300) == -1e-300 && ko_cos(1e-300) == 1.0);
  KO_CHECK(isnan(ko_sin(INFINITY)) && isnan(ko_cos(-INFINITY)) && isnan(ko_sin(NAN)));
  KO_CHECK(isnan(ko_sin(1e300)) && isnan(ko_cos(2.0 * KO_ELEM_TRIG_MAX)));
  KO_CHECK(ko_exp(0.0) == 1.0 && ko_exp(-0.0) == 1.0 && ko_exp(tiny) == 1.0);
  KO_CHECK(ko_exp(INFINITY) == INFINITY && ko_exp(710.0) == INFINITY && ko_exp(big) == INFINITY);
  KO_CHECK(same_bits(ko_exp(-INFINITY), 0.0) && same_bits(ko_exp(-746.0), 0.0) &&
           ko_exp(-big) == 0.0 && isnan(ko_exp(NAN)));
  KO_CHECK(ko_exp(-745.0) == tiny * 1.0 || ko_exp(-745.0) == 2.0 * tiny);
  KO_CHECK(ulp_error(ko_exp(1.0), expl(1.0L)) <= 2.0);

  /* vectorised against scalar, bit for bit, over the tire ranges and the
   * special values */
  enum { NV = 4096 };
  static double xs[NV], ov[NV], os[NV];
  const double special[] = {0.0, -0.0, INFINITY, -INFINITY, NAN, tiny, -tiny, big, -big,
                            0.66, 2.41421356237309504880, 1.0, -1.0};
  const int nsp = (int)(sizeof special / sizeof special[0]);
  for (int i = 0; i < NV; i++) xs[i] = i < nsp ? special[i] : rng_uniform(-40.0, 40.0);
  loop_vector(xs, ov, NV);
  loop_scalar(xs, os, NV);
  int differ = 0;
  for (int i = 0; i < NV; i++) differ += !same_bits(ov[i], os[i]) && !(isnan(ov[i]) && isnan(os[i]));
  printf("vector against scalar loop: %d of %d differ\n", differ, NV);
  KO_CHECK(differ == 0);
  return ko_test_result();
}
