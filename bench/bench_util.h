/* Helpers shared by the benchmark programs. */
#ifndef KO_BENCH_UTIL_H
#define KO_BENCH_UTIL_H

#include <stdlib.h>

static inline int ko_bench_cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Median of v[0..n) (sorts v in place); the mean of the middle two for even n. */
static inline double ko_bench_median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, ko_bench_cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

#endif
