/* Hypervolume indicator in 2 and 3 objectives (minimisation): the measure
 * of the region dominated by a point set and bounded by a reference point.
 * 2-D: staircase sweep.  3-D: dimension sweep over f3 with a 2-D staircase
 * (the HSO slicing of While, Hingston, Barone and Huband, IEEE TEC 10(1)
 * 2006, in the dimension-sweep form of Fonseca, Paquete and Lopez-Ibanez,
 * CEC 2006). */
#include "optim/pareto.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct hv_pt {
  double f[3];
} hv_pt;

static int cmp_f1(const void *x, const void *y) {
  const hv_pt *a = x, *b = y;
  if (a->f[0] != b->f[0]) return a->f[0] < b->f[0] ? -1 : 1;
  if (a->f[1] != b->f[1]) return a->f[1] < b->f[1] ? -1 : 1;
  return 0;
}

static int cmp_f3(const void *x, const void *y) {
  const hv_pt *a = x, *b = y;
  if (a->f[2] != b->f[2]) return a->f[2] < b->f[2] ? -1 : 1;
  return cmp_f1(x, y);
}

/* Area dominated by sorted points p (by f1) bounded by (r1, r2). */
static double hv2_sorted(const hv_pt *p, size_t n, double r1, double r2) {
  double hv = 0, cur = r2;
  for (size_t i = 0; i < n; i++) {
    if (p[i].f[1] < cur) {
      hv += (r1 - p[i].f[0]) * (cur - p[i].f[1]);
      cur = p[i].f[1];
    }
  }
  return hv;
}

/* 2-D staircase: non-dominated points with f1 increasing, f2 decreasing. */
typedef struct stair {
  double *x, *y;
  size_t n;
} stair;

/* Inserts (x, y) unless dominated; removes what it dominates.  The
 * staircase has capacity for every point, so no allocation here. */
static void stair_insert(stair *s, double x, double y) {
  /* first index with s->x[i] > x */
  size_t lo = 0, hi = s->n;
  while (lo < hi) {
    size_t mid = (lo + hi) / 2;
    if (s->x[mid] <= x) lo = mid + 1;
    else hi = mid;
  }
  /* the point before (x' <= x) has the smallest y among x' <= x */
  if (lo > 0 && s->y[lo - 1] <= y) return;
  /* points from lo on with y >= y are dominated; they are contiguous */
  size_t end = lo;
  while (end < s->n && s->y[end] >= y) end++;
  /* also a point with the same x just before lo and larger y is dominated */
  size_t start = lo;
  while (start > 0 && s->x[start - 1] == x && s->y[start - 1] >= y) start--;
  size_t tail = s->n - end;
  memmove(s->x + start + 1, s->x + end, tail * sizeof(double));
  memmove(s->y + start + 1, s->y + end, tail * sizeof(double));
  s->x[start] = x;
  s->y[start] = y;
  s->n = start + 1 + tail;
}

static double stair_area(const stair *s, double r1, double r2) {
  double a = 0;
  for (size_t i = 0; i < s->n; i++) {
    double xn = i + 1 < s->n ? s->x[i + 1] : r1;
    a += (xn - s->x[i]) * (r2 - s->y[i]);
  }
  return a;
}

ko_status ko_hypervolume(const double *f, size_t n, int m, const double *ref, double *hv,
                         ko_ctx *ctx) {
  *hv = 0;
  if (m != 2 && m != 3)
    return ko_fail(ctx, KO_ERR_INPUT, "hypervolume needs 2 or 3 objectives, not %d", m);
  for (int j = 0; j < m; j++)
    if (!isfinite(ref[j]))
      return ko_fail(ctx, KO_ERR_INPUT, "hypervolume reference point is not finite");
  hv_pt *p = ko_calloc(ctx, n ? n : 1, sizeof *p);
  if (!p) return KO_ERR_NOMEM;
  size_t k = 0;
  for (size_t i = 0; i < n; i++) {
    int ok = 1;
    for (int j = 0; j < m; j++) {
      double v = f[i * (size_t)m + j];
      if (!isfinite(v) || !(v < ref[j])) ok = 0;
    }
    if (!ok) continue;
    for (int j = 0; j < m; j++) p[k].f[j] = f[i * (size_t)m + j];
    k++;
  }
  if (m == 2) {
    qsort(p, k, sizeof *p, cmp_f1);
    *hv = hv2_sorted(p, k, ref[0], ref[1]);
    ko_free(p);
    return KO_OK;
  }
  qsort(p, k, sizeof *p, cmp_f3);
  stair s = {ko_calloc(ctx, k ? k : 1, sizeof(double)), ko_calloc(ctx, k ? k : 1, sizeof(double)), 0};
  if (!s.x || !s.y) {
    ko_free(s.x);
    ko_free(s.y);
    ko_free(p);
    return KO_ERR_NOMEM;
  }
  double vol = 0;
  for (size_t i = 0; i < k; i++) {
    stair_insert(&s, p[i].f[0], p[i].f[1]);
    double znext = i + 1 < k ? p[i + 1].f[2] : ref[2];
    if (znext > p[i].f[2]) vol += stair_area(&s, ref[0], ref[1]) * (znext - p[i].f[2]);
  }
  *hv = vol;
  ko_free(s.x);
  ko_free(s.y);
  ko_free(p);
  return KO_OK;
}
