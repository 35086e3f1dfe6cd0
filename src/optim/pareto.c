/* Non-dominated archive, filtering of weakly dominated points and the knee
 * point of a front (minimisation; see optim/pareto.h). */
#include "optim/pareto.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct ko_pareto_archive {
  int m;
  double rtol, atol;
  double *f;  /* n * m, sorted lexicographically by (f1, f2, f3, id) */
  long *id;
  size_t n, cap;
};

static int leq_tol(double a, double b, double rtol, double atol) {
  double s = fabs(a) > fabs(b) ? fabs(a) : fabs(b);
  return a <= b + atol + rtol * s;
}

int ko_pareto_weakly_dominates(const double *a, const double *b, int m, double rtol,
                               double atol) {
  for (int j = 0; j < m; j++)
    if (!leq_tol(a[j], b[j], rtol, atol)) return 0;
  return 1;
}

int ko_pareto_dominates(const double *a, const double *b, int m) {
  int strict = 0;
  for (int j = 0; j < m; j++) {
    if (a[j] > b[j]) return 0;
    if (a[j] < b[j]) strict = 1;
  }
  return strict;
}

static int finite_point(const double *f, int m) {
  for (int j = 0; j < m; j++)
    if (!isfinite(f[j])) return 0;
  return 1;
}

static ko_status check_dim(int m, ko_ctx *ctx) {
  if (m < 2 || m > KO_PARETO_MAX_OBJ)
    return ko_fail(ctx, KO_ERR_INPUT, "a front needs 2 or 3 objectives, not %d", m);
  return KO_OK;
}

ko_status ko_pareto_archive_create(int m, double rtol, double atol,
                                   ko_pareto_archive **out, ko_ctx *ctx) {
  *out = NULL;
  if (check_dim(m, ctx)) return ctx->status;
  if (!(rtol >= 0) || !(atol >= 0))
    return ko_fail(ctx, KO_ERR_INPUT, "archive tolerances must be >= 0");
  ko_pareto_archive *a = ko_calloc(ctx, 1, sizeof *a);
  if (!a) return KO_ERR_NOMEM;
  a->m = m;
  a->rtol = rtol;
  a->atol = atol;
  *out = a;
  return KO_OK;
}

void ko_pareto_archive_destroy(ko_pareto_archive **pa) {
  if (!pa || !*pa) return;
  ko_free((*pa)->f);
  ko_free((*pa)->id);
  ko_free(*pa);
  *pa = NULL;
}

/* lexicographic order of (f, id) */
static int lex_less(const double *a, long ida, const double *b, long idb, int m) {
  for (int j = 0; j < m; j++) {
    if (a[j] < b[j]) return 1;
    if (a[j] > b[j]) return 0;
  }
  return ida < idb;
}

ko_status ko_pareto_archive_insert(ko_pareto_archive *a, const double *f, long id,
                                   int *accepted, ko_ctx *ctx) {
  if (accepted) *accepted = 0;
  const int m = a->m;
  if (!finite_point(f, m)) return KO_OK;
  for (size_t i = 0; i < a->n; i++)
    if (ko_pareto_weakly_dominates(a->f + i * m, f, m, a->rtol, a->atol)) return KO_OK;
  /* evict what the newcomer weakly dominates (compact in place) */
  size_t w = 0;
  for (size_t i = 0; i < a->n; i++) {
    if (ko_pareto_weakly_dominates(f, a->f + i * m, m, a->rtol, a->atol)) continue;
    if (w != i) {
      memmove(a->f + w * m, a->f + i * m, sizeof(double) * (size_t)m);
      a->id[w] = a->id[i];
    }
    w++;
  }
  a->n = w;
  if (a->n == a->cap) {
    size_t nc = a->cap ? 2 * a->cap : 16;
    if (ko_grow(ctx, (void **)&a->f, a->cap * (size_t)m, nc * (size_t)m, sizeof(double)))
      return ctx->status;
    if (ko_grow(ctx, (void **)&a->id, a->cap, nc, sizeof(long))) return ctx->status;
    a->cap = nc;
  }
  size_t pos = a->n;
  while (pos > 0 && lex_less(f, id, a->f + (pos - 1) * m, a->id[pos - 1], m)) pos--;
  memmove(a->f + (pos + 1) * m, a->f + pos * m, sizeof(double) * (size_t)m * (a->n - pos));
  memmove(a->id + pos + 1, a->id + pos, sizeof(long) * (a->n - pos));
  memcpy(a->f + pos * m, f, sizeof(double) * (size_t)m);
  a->id[pos] = id;
  a->n++;
  if (accepted) *accepted = 1;
  return KO_OK;
}

size_t ko_pareto_archive_size(const ko_pareto_archive *a) { return a ? a->n : 0; }
int ko_pareto_archive_dim(const ko_pareto_archive *a) { return a->m; }
const double *ko_pareto_archive_point(const ko_pareto_archive *a, size_t i) {
  return a->f + i * (size_t)a->m;
}
long ko_pareto_archive_id(const ko_pareto_archive *a, size_t i) { return a->id[i]; }

ko_status ko_pareto_archive_hypervolume(const ko_pareto_archive *a, const double *ref,
                                        double *hv, ko_ctx *ctx) {
  return ko_hypervolume(a->f, a->n, a->m, ref, hv, ctx);
}

static int cmp_size(const void *x, const void *y) {
  size_t a = *(const size_t *)x, b = *(const size_t *)y;
  return (a > b) - (a < b);
}

ko_status ko_pareto_filter(const double *f, size_t n, int m, double rtol, double atol,
                           size_t *keep, size_t *n_keep, ko_ctx *ctx) {
  *n_keep = 0;
  ko_pareto_archive *a = NULL;
  if (ko_pareto_archive_create(m, rtol, atol, &a, ctx)) return ctx->status;
  for (size_t i = 0; i < n; i++)
    if (ko_pareto_archive_insert(a, f + i * (size_t)m, (long)i, NULL, ctx)) {
      ko_pareto_archive_destroy(&a);
      return ctx->status;
    }
  for (size_t i = 0; i < a->n; i++) keep[i] = (size_t)a->id[i];
  *n_keep = a->n;
  qsort(keep, *n_keep, sizeof *keep, cmp_size);
  ko_pareto_archive_destroy(&a);
  return KO_OK;
}

ko_status ko_pareto_knee(const double *f, size_t n, int m, size_t *knee, ko_ctx *ctx) {
  *knee = (size_t)-1;
  if (check_dim(m, ctx)) return ctx->status;
  double lo[KO_PARETO_MAX_OBJ], hi[KO_PARETO_MAX_OBJ];
  for (int j = 0; j < m; j++) {
    lo[j] = INFINITY;
    hi[j] = -INFINITY;
  }
  for (size_t i = 0; i < n; i++) {
    if (!finite_point(f + i * m, m)) continue;
    for (int j = 0; j < m; j++) {
      double v = f[i * m + j];
      if (v < lo[j]) lo[j] = v;
      if (v > hi[j]) hi[j] = v;
    }
  }
  double best = INFINITY;
  for (size_t i = 0; i < n; i++) {
    if (!finite_point(f + i * m, m)) continue;
    double d2 = 0;
    for (int j = 0; j < m; j++) {
      double r = hi[j] - lo[j];
      if (!(r > 0)) continue;
      double u = (f[i * m + j] - lo[j]) / r;
      d2 += u * u;
    }
    if (d2 < best) {
      best = d2;
      *knee = i;
    }
  }
  return KO_OK;
}
