/* Elementary functions for the kernels that evaluate several tires at once:
 * atan, sin and cos of one argument, exp.  Plain C11 arithmetic on doubles
 * (range reduction, then the rational and polynomial approximations of the
 * Cephes library, S. L. Moshier, "Methods and Programs for Mathematical
 * Functions", 1989, files atan.c, sin.c and exp.c), no libm call, so that:
 *  - the results are the same on every machine that evaluates doubles in
 *    double precision (x86-64's SSE, AArch64), whatever its C library:
 *    every operation is a correctly rounded +, -, *, / in an order the
 *    source fixes, and -ffp-contract=off keeps GCC from fusing them;
 *  - a loop over them has no branch and no call: GCC vectorises it (the
 *    choices are selects of values computed on every path), and a vector
 *    lane rounds as the scalar code does, so vectorised and scalar builds
 *    agree bit for bit.
 * The functions are static inline and always inlined, so that the
 * caller's loop sees their bodies.  Accuracy against long-double references, measured by
 * tests/core/test_elementary.c, is in docs/numerics.md. */
#ifndef KO_CORE_ELEMENTARY_H
#define KO_CORE_ELEMENTARY_H

#include <math.h> /* fabs, copysign, isgreater: single instructions, not calls */
#include <stdint.h>
#include <string.h>

/* always inlined where the compiler allows it: a call in a loop would stop
 * its vectorisation */
#if defined(__GNUC__)
#define KO_ELEM_INLINE static inline __attribute__((always_inline))
#else
#define KO_ELEM_INLINE static inline
#endif

#define KO_ELEM_PIO2 1.57079632679489661923 /* pi/2 rounded */
#define KO_ELEM_PIO4 0.785398163397448309616 /* pi/4 rounded */
#define KO_ELEM_ROUND 0x1.8p52 /* (v + 1.5 2^52) - 1.5 2^52 rounds v to an integer */
/* ko_sincos reduces arguments up to this magnitude; beyond it returns NaN */
#define KO_ELEM_TRIG_MAX 0x1p28

/* atan(x), x any double.  Cephes atan.c: |x| > tan(3 pi/8) maps to pi/2 +
 * atan(-1/|x|), |x| > 0.66 to pi/4 + atan((|x| - 1)/(|x| + 1)), the rest
 * stays; then atan(t) = t + t z P(z)/Q(z), z = t^2, P of degree 4 and Q of
 * degree 5, and the rounding of pi/2 (6.1e-17) added back before pi/2 or
 * pi/4.  atan(+-0) = +-0, atan(+-inf) = +-pi/2, NaN gives NaN. */
KO_ELEM_INLINE double ko_atan(double x) {
  const double ax = fabs(x);
  const int mid = isgreater(ax, 0.66), big = isgreater(ax, 2.41421356237309504880);
  const double num = big ? -1.0 : mid ? ax - 1.0 : ax;
  const double den = big ? ax : mid ? ax + 1.0 : 1.0;
  const double base = big ? KO_ELEM_PIO2 : mid ? KO_ELEM_PIO4 : 0.0;
  const double more = big ? 6.123233995736765886130e-17 : mid ? 3.061616997868382943065e-17 : 0.0;
  const double t = num / den, z = t * t;
  const double p = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z -
                     7.500855792314704667340e1) * z - 1.228866684490136173410e2) * z -
                   6.485021904942025371773e1;
  const double q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z +
                     4.328810604912902668951e2) * z + 4.853903996359136964868e2) * z +
                   1.945506571482613964425e2;
  const double y = base + ((t * (z * p / q) + t) + more);
  return copysign(y, x);
}

/* sin(x) and cos(x) together, |x| <= KO_ELEM_TRIG_MAX (2^28); NaN beyond
 * and for inf or NaN.  Reduction: n = nearest integer to |x| 2/pi, r = |x|
 * - n pi/2 with pi/2 in four parts (three of 25 bits, so that n times each
 * is exact for n < 2^28, and a 53-bit tail: pi/2 to 2.3e-41), |r| <=
 * pi/4; sin r = r + r z S(z), cos r = 1 - z/2 + z^2 C(z), z = r^2, the
 * degree-5 polynomials of Cephes sin.c; the quadrant n mod 4 picks and
 * signs them; sin(-x) = -sin(x), so sin(-0) = -0. */
KO_ELEM_INLINE void ko_sincos(double x, double *sin_x, double *cos_x) {
  const double ax = fabs(x);
  const double n = (ax * 0.63661977236758134308 + KO_ELEM_ROUND) - KO_ELEM_ROUND;
  /* n mod 4 in 0..3: n - 4 floor(n/4), floor(n/4) = round(n/4 - 3/8) */
  const double quad = n - 4.0 * (((0.25 * n - 0.375) + KO_ELEM_ROUND) - KO_ELEM_ROUND);
  const double r = (((ax - n * 0x1.921fb5p+0) - n * 0x1.110b46p-26) - n * 0x1.1a6263p-54) -
                   n * 0x1.8a2e03707344ap-81;
  const double z = r * r;
  const double sr = r + r * (z * (((((1.58962301576546568060e-10 * z -
                                      2.50507477628578072866e-8) * z +
                                     2.75573136213857245213e-6) * z -
                                    1.98412698295895385996e-4) * z +
                                   8.33333333332211858878e-3) * z -
                                  1.66666666666666307295e-1));
  const double cr = (1.0 - 0.5 * z) + z * z * (((((-1.13585365213876817300e-11 * z +
                                                  2.08757008419747316778e-9) * z -
                                                 2.75573141792967388112e-7) * z +
                                                2.48015872888517045348e-5) * z -
                                               1.38888888888730564116e-3) * z +
                                              4.16666666666665929218e-2);
  const int odd = (quad == 1.0) | (quad == 3.0);
  const int sneg = isgreaterequal(quad, 2.0), cneg = (quad == 1.0) | (quad == 2.0);
  const double s = odd ? cr : sr, c = odd ? sr : cr;
  const double s_ax = sneg ? -s : s;
  const int ok = islessequal(ax, KO_ELEM_TRIG_MAX);
  *sin_x = ok ? copysign(1.0, x) * s_ax : NAN;
  *cos_x = ok ? (cneg ? -c : c) : NAN;
}

KO_ELEM_INLINE double ko_sin(double x) {
  double s, c;
  ko_sincos(x, &s, &c);
  return s;
}

KO_ELEM_INLINE double ko_cos(double x) {
  double s, c;
  ko_sincos(x, &s, &c);
  return c;
}

/* 2^k for an integer k in [-1022, 1023] held in a double: its bits. */
KO_ELEM_INLINE double ko_elem_pow2(double k) {
  const double b = k + KO_ELEM_ROUND;
  uint64_t u;
  memcpy(&u, &b, sizeof u);
  u = (u - UINT64_C(0x4338000000000000) + 1023u) << 52;
  double p;
  memcpy(&p, &u, sizeof p);
  return p;
}

/* exp(x), x any double.  Cephes exp.c: n = nearest integer to x/ln 2, r = x
 * - n ln 2 (ln 2 in two parts, n C1 exact), exp(r) = 1 + 2 r P(r^2) /
 * (Q(r^2) - r P(r^2)), P of degree 2 and Q of degree 3 in r^2; then the
 * scaling by 2^n as two exact powers of two, 2^floor(n/2) 2^(n - floor(n/2)),
 * so that a result below the smallest normal is rounded once (Cephes
 * returns 0 there).  exp(x) = inf above 709.78, 0 below -745.14, NaN for
 * NaN. */
KO_ELEM_INLINE double ko_exp(double x) {
  const int in = islessequal(x, 709.8) & isgreaterequal(x, -745.2);
  const double xc = in ? x : 0.0;
  const double n = (xc * 1.4426950408889634073599 + KO_ELEM_ROUND) - KO_ELEM_ROUND;
  const double r = (xc - n * 6.93145751953125e-1) - n * 1.42860682030941723212e-6;
  const double rr = r * r;
  const double px = r * ((1.26177193074810590878e-4 * rr + 3.02994407707441961300e-2) * rr +
                         9.99999999999999999910e-1);
  const double qx = ((3.00198505138664455042e-6 * rr + 2.52448340349684104192e-3) * rr +
                     2.27265548208155028766e-1) * rr + 2.00000000000000000009e0;
  const double er = 1.0 + 2.0 * (px / (qx - px));
  const double na = ((0.5 * n - 0.25) + KO_ELEM_ROUND) - KO_ELEM_ROUND; /* floor(n/2) */
  const double y = (er * ko_elem_pow2(na)) * ko_elem_pow2(n - na);
  return in ? y : isgreater(x, 0.0) ? INFINITY : isless(x, 0.0) ? 0.0 : x;
}

#endif
