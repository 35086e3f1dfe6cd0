/* kartopt fem: natural modes.  The generalized symmetric eigenproblem
 * K phi = omega^2 M phi by shift-invert Lanczos (ARPACK dsaupd/dseupd, mode
 * 3) on one CHOLMOD LDL' factorisation of K - sigma M, and the modal
 * analysis of a frame: rigid-body modes apart, elastic modes classified from
 * their shapes (docs/modes.md, DESIGN.md 3.4). */
#include "fem/fem.h"

#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <arpack/arpack.h>

/* ---- CHOLMOD calls for int or long index matrices ------------------------ */

typedef struct {
  cholmod_common *cm;
  int is_long;
} chm;

static cholmod_sparse *chm_add(chm *c, cholmod_sparse *A, cholmod_sparse *B, double *alpha,
                               double *beta) {
  return c->is_long ? cholmod_l_add(A, B, alpha, beta, 1, 1, c->cm)
                    : cholmod_add(A, B, alpha, beta, 1, 1, c->cm);
}
static cholmod_factor *chm_analyze(chm *c, cholmod_sparse *A) {
  return c->is_long ? cholmod_l_analyze(A, c->cm) : cholmod_analyze(A, c->cm);
}
static int chm_factorize(chm *c, cholmod_sparse *A, cholmod_factor *L) {
  return c->is_long ? cholmod_l_factorize(A, L, c->cm) : cholmod_factorize(A, L, c->cm);
}
static int chm_solve2(chm *c, cholmod_factor *L, cholmod_dense *B, cholmod_dense **X,
                      cholmod_dense **Y, cholmod_dense **E) {
  return c->is_long ? cholmod_l_solve2(CHOLMOD_A, L, B, NULL, X, NULL, Y, E, c->cm)
                    : cholmod_solve2(CHOLMOD_A, L, B, NULL, X, NULL, Y, E, c->cm);
}
static int chm_sdmult(chm *c, cholmod_sparse *A, cholmod_dense *X, cholmod_dense *Y) {
  double one[2] = {1, 0}, zero[2] = {0, 0};
  return c->is_long ? cholmod_l_sdmult(A, 0, one, zero, X, Y, c->cm)
                    : cholmod_sdmult(A, 0, one, zero, X, Y, c->cm);
}
static double chm_norm1(chm *c, cholmod_sparse *A) {
  return c->is_long ? cholmod_l_norm_sparse(A, 1, c->cm) : cholmod_norm_sparse(A, 1, c->cm);
}
static void chm_free_sparse(chm *c, cholmod_sparse **A) {
  if (!*A) return;
  if (c->is_long) cholmod_l_free_sparse(A, c->cm);
  else cholmod_free_sparse(A, c->cm);
}
static void chm_free_factor(chm *c, cholmod_factor **L) {
  if (!*L) return;
  if (c->is_long) cholmod_l_free_factor(L, c->cm);
  else cholmod_free_factor(L, c->cm);
}
static void chm_free_dense(chm *c, cholmod_dense **X) {
  if (!*X) return;
  if (c->is_long) cholmod_l_free_dense(X, c->cm);
  else cholmod_free_dense(X, c->cm);
}

/* A cholmod_dense view of n doubles at x (no allocation). */
static void dense_view(cholmod_dense *d, double *x, size_t n) {
  memset(d, 0, sizeof *d);
  d->nrow = n;
  d->ncol = 1;
  d->nzmax = n;
  d->d = n;
  d->x = x;
  d->xtype = CHOLMOD_REAL;
  d->dtype = CHOLMOD_DOUBLE;
}

/* ---- the shift-invert operator ------------------------------------------ */

typedef struct {
  chm c;
  size_t n;
  cholmod_sparse *K, *M; /* borrowed */
  cholmod_sparse *A;     /* K - sigma M */
  cholmod_factor *L;
  cholmod_dense *X, *Y, *E; /* cholmod_solve2 workspace */
  double *tmp;
  int n_op;
} shift_invert;

/* y = M x. */
static ko_status op_mass(shift_invert *s, const double *x, double *y, ko_ctx *ctx) {
  cholmod_dense dx, dy;
  dense_view(&dx, (double *)x, s->n);
  dense_view(&dy, y, s->n);
  if (!chm_sdmult(&s->c, s->M, &dx, &dy))
    return ko_fail(ctx, KO_ERR_SOLVER, "CHOLMOD sdmult failed (status %d)", s->c.cm->status);
  return KO_OK;
}

/* y = (K - sigma M)^-1 b. */
static ko_status op_solve(shift_invert *s, const double *b, double *y, ko_ctx *ctx) {
  cholmod_dense db;
  dense_view(&db, (double *)b, s->n);
  if (!chm_solve2(&s->c, s->L, &db, &s->X, &s->Y, &s->E))
    return ko_fail(ctx, KO_ERR_SOLVER, "CHOLMOD solve failed (status %d)", s->c.cm->status);
  memcpy(y, s->X->x, s->n * sizeof *y);
  s->n_op++;
  return KO_OK;
}

static void shift_invert_free(shift_invert *s) {
  chm_free_dense(&s->c, &s->X);
  chm_free_dense(&s->c, &s->Y);
  chm_free_dense(&s->c, &s->E);
  chm_free_factor(&s->c, &s->L);
  chm_free_sparse(&s->c, &s->A);
  ko_free(s->tmp);
  s->tmp = NULL;
}

/* Forms A = K - sigma M and factorises it LDL' (simplicial: an LDL' of an
 * indefinite matrix needs no supernodal LL'). */
static ko_status shift_invert_init(shift_invert *s, const cholmod_sparse *K,
                                   const cholmod_sparse *M, double sigma,
                                   cholmod_common *cm, ko_ctx *ctx) {
  memset(s, 0, sizeof *s);
  s->c.cm = cm;
  s->c.is_long = K->itype == CHOLMOD_LONG;
  s->n = K->nrow;
  s->K = (cholmod_sparse *)K;
  s->M = (cholmod_sparse *)M;
  s->tmp = ko_calloc(ctx, s->n, sizeof *s->tmp);
  if (!s->tmp) return ctx->status;
  double alpha[2] = {1, 0}, beta[2] = {-sigma, 0};
  s->A = chm_add(&s->c, s->K, s->M, alpha, beta);
  if (!s->A)
    return ko_fail(ctx, cm->status == CHOLMOD_OUT_OF_MEMORY ? KO_ERR_NOMEM : KO_ERR_SOLVER,
                   "CHOLMOD could not form K - sigma M (status %d)", cm->status);
  int old_super = cm->supernodal, old_final_ll = cm->final_ll;
  cm->supernodal = CHOLMOD_SIMPLICIAL;
  cm->final_ll = 0;
  ko_status st = KO_OK;
  s->L = chm_analyze(&s->c, s->A);
  if (!s->L) {
    st = ko_fail(ctx, KO_ERR_SOLVER, "CHOLMOD analysis of K - sigma M failed (status %d)",
                 cm->status);
  } else if (!chm_factorize(&s->c, s->A, s->L) || cm->status != CHOLMOD_OK ||
             s->L->minor < s->n) {
    size_t minor = s->L->minor, dof = minor;
    if (minor < s->n && s->L->Perm)
      dof = s->c.is_long ? (size_t)((SuiteSparse_long *)s->L->Perm)[minor]
                         : (size_t)((int *)s->L->Perm)[minor];
    st = ko_fail(ctx, KO_ERR_SOLVER,
                 "K - sigma M is singular at reduced DOF %zu (sigma = %g rad^2/s^2 is an "
                 "eigenvalue, or K/M is not finite; CHOLMOD status %d)",
                 dof, sigma, cm->status);
  }
  cm->supernodal = old_super;
  cm->final_ll = old_final_ll;
  return st;
}

/* ---- the Lanczos iteration ----------------------------------------------- */

void ko_eigs_destroy(ko_eigs **e) {
  if (!e || !*e) return;
  ko_free((*e)->lambda);
  ko_free((*e)->phi);
  ko_free(*e);
  *e = NULL;
}

double ko_eigs_hz(double lambda) {
  double f = sqrt(fabs(lambda)) / (2 * KO_PI);
  return lambda < 0 ? -f : f;
}

static const char *arpack_saupd_text(int info) {
  switch (info) {
  case 1: return "maximum number of iterations reached";
  case 3: return "no shifts could be applied; increase ncv";
  case -1: return "n must be positive";
  case -2: return "nev must be positive";
  case -3: return "ncv must satisfy nev < ncv <= n";
  case -4: return "maxiter must be positive";
  case -5: return "bad 'which'";
  case -6: return "bad 'bmat'";
  case -7: return "workl too short";
  case -8: return "error from the tridiagonal eigen-solve (LAPACK dsteqr)";
  case -9: return "starting vector is zero";
  case -10: return "bad mode";
  case -11: return "mode and bmat disagree";
  case -13: return "nev and which disagree";
  case -9999: return "could not build an Arnoldi factorisation";
  default: return "ARPACK error";
  }
}

/* ARPACK keeps its iteration state in Fortran SAVE variables between
 * reverse-communication calls, so it is not re-entrant: one Lanczos run at a
 * time per process (the optimiser runs sub-problems in threads).  The only
 * static state of this module, and it guards a library, not our data. */
static pthread_mutex_t arpack_lock = PTHREAD_MUTEX_INITIALIZER;

/* One ARPACK run for nev eigenpairs with operator s; writes nconv pairs
 * (unsorted) into lambda[nev], z[n*nev]. */
static ko_status lanczos_run_locked(shift_invert *s, size_t nev, size_t ncv, double tol,
                             int maxiter, double sigma, double *lambda, double *z,
                             size_t *nconv, int *restarts, ko_ctx *ctx) {
  size_t n = s->n;
  a_int ido = 0, info = 1, an = (a_int)n, anev = (a_int)nev, ancv = (a_int)ncv;
  a_int iparam[11] = {0}, ipntr[14] = {0};
  a_int lworkl = ancv * (ancv + 8);
  double *resid = ko_calloc(ctx, n, sizeof *resid);
  double *v = ko_calloc(ctx, n * ncv, sizeof *v);
  double *workd = ko_calloc(ctx, 3 * n, sizeof *workd);
  double *workl = ko_calloc(ctx, (size_t)lworkl, sizeof *workl);
  a_int *select = ko_calloc(ctx, ncv, sizeof *select);
  ko_status st = KO_OK;
  if (!resid || !v || !workd || !workl || !select) {
    st = ctx->status;
    goto done;
  }
  /* A deterministic starting vector (info = 1): results do not depend on
   * ARPACK's internal random state, so runs are reproducible. */
  uint64_t r = 0x9e3779b97f4a7c15ull;
  for (size_t i = 0; i < n; i++) {
    r = r * 6364136223846793005ull + 1442695040888963407ull;
    resid[i] = (double)(r >> 11) / 9007199254740992.0 - 0.5;
  }
  iparam[0] = 1;       /* exact shifts */
  iparam[2] = maxiter; /* restarts */
  iparam[6] = 3;       /* shift-invert, B = M */
  for (;;) {
    dsaupd_c(&ido, "G", an, "LM", anev, tol, resid, ancv, v, an, iparam, ipntr, workd, workl,
             lworkl, &info);
    if (ido == -1) { /* y = OP x = A^-1 M x */
      double *x = workd + ipntr[0] - 1, *y = workd + ipntr[1] - 1;
      if ((st = op_mass(s, x, s->tmp, ctx))) goto done;
      if ((st = op_solve(s, s->tmp, y, ctx))) goto done;
    } else if (ido == 1) { /* y = A^-1 (M x), M x given */
      double *bx = workd + ipntr[2] - 1, *y = workd + ipntr[1] - 1;
      if ((st = op_solve(s, bx, y, ctx))) goto done;
    } else if (ido == 2) { /* y = M x */
      double *x = workd + ipntr[0] - 1, *y = workd + ipntr[1] - 1;
      if ((st = op_mass(s, x, y, ctx))) goto done;
    } else {
      break;
    }
  }
  *restarts = iparam[2];
  if (info == 1) {
    st = ko_fail(ctx, KO_ERR_NOT_CONVERGED,
                 "ARPACK: %s (%d restarts): %d of %zu eigenpairs converged to tol %g",
                 arpack_saupd_text(info), maxiter, (int)iparam[4], nev, tol);
    goto done;
  }
  if (info != 0) {
    st = ko_fail(ctx, KO_ERR_SOLVER, "ARPACK dsaupd: %s (info %d, n %zu, nev %zu, ncv %zu)",
                 arpack_saupd_text(info), (int)info, n, nev, ncv);
    goto done;
  }
  dseupd_c(1, "A", select, lambda, z, an, sigma, "G", an, "LM", anev, tol, resid, ancv, v, an,
           iparam, ipntr, workd, workl, lworkl, &info);
  if (info != 0) {
    st = ko_fail(ctx, KO_ERR_SOLVER, "ARPACK dseupd failed (info %d)", (int)info);
    goto done;
  }
  *nconv = (size_t)iparam[4];
  if (*nconv < nev)
    st = ko_fail(ctx, KO_ERR_NOT_CONVERGED, "ARPACK: only %zu of %zu eigenpairs converged",
                 *nconv, nev);
done:
  ko_free(resid);
  ko_free(v);
  ko_free(workd);
  ko_free(workl);
  ko_free(select);
  return st;
}

static ko_status lanczos_run(shift_invert *s, size_t nev, size_t ncv, double tol,
                             int maxiter, double sigma, double *lambda, double *z,
                             size_t *nconv, int *restarts, ko_ctx *ctx) {
  pthread_mutex_lock(&arpack_lock);
  ko_status st = lanczos_run_locked(s, nev, ncv, tol, maxiter, sigma, lambda, z, nconv,
                                    restarts, ctx);
  pthread_mutex_unlock(&arpack_lock);
  return st;
}

typedef struct {
  double lambda;
  size_t col;
} eig_order;

static int cmp_eig(const void *a, const void *b) {
  double x = ((const eig_order *)a)->lambda, y = ((const eig_order *)b)->lambda;
  return (x > y) - (x < y);
}

static double dot(const double *a, const double *b, size_t n) {
  double s = 0;
  for (size_t i = 0; i < n; i++) s += a[i] * b[i];
  return s;
}

/* Sorts pairs ascending, normalises phi^T M phi = 1, fixes signs (largest
 * component positive) and measures the residuals.  Fills e. */
static ko_status finish_pairs(shift_invert *s, const double *lambda, const double *z,
                              size_t nconv, ko_eigs *e, ko_ctx *ctx) {
  size_t n = s->n;
  eig_order *ord = ko_calloc(ctx, nconv ? nconv : 1, sizeof *ord);
  double *kx = ko_calloc(ctx, n, sizeof *kx), *mx = ko_calloc(ctx, n, sizeof *mx);
  ko_status st = KO_OK;
  if (!ord || !kx || !mx) {
    st = ctx->status;
    goto done;
  }
  for (size_t k = 0; k < nconv; k++) ord[k] = (eig_order){lambda[k], k};
  qsort(ord, nconv, sizeof *ord, cmp_eig);
  e->lambda = ko_calloc(ctx, nconv ? nconv : 1, sizeof *e->lambda);
  e->phi = ko_calloc(ctx, n * (nconv ? nconv : 1), sizeof *e->phi);
  if (!e->lambda || !e->phi) {
    st = ctx->status;
    goto done;
  }
  e->n = nconv;
  e->n_dof = n;
  e->max_residual = 0;
  double knorm = chm_norm1(&s->c, s->K), mnorm = chm_norm1(&s->c, s->M);
  if (!(knorm > 0) || !(mnorm > 0)) {
    st = ko_fail(ctx, KO_ERR_NUMERIC, "K or M has a zero or non-finite norm");
    goto done;
  }
  for (size_t k = 0; k < nconv; k++) {
    double *p = e->phi + k * n;
    memcpy(p, z + ord[k].col * n, n * sizeof *p);
    e->lambda[k] = ord[k].lambda;
    if ((st = op_mass(s, p, mx, ctx))) goto done;
    double mm = dot(p, mx, n);
    if (!(mm > 0) || !isfinite(mm)) {
      st = ko_fail(ctx, KO_ERR_NUMERIC, "eigenvector %zu has non-positive modal mass %g", k, mm);
      goto done;
    }
    double scale = 1 / sqrt(mm);
    size_t imax = 0;
    for (size_t i = 0; i < n; i++)
      if (fabs(p[i]) > fabs(p[imax])) imax = i;
    if (p[imax] < 0) scale = -scale;
    for (size_t i = 0; i < n; i++) {
      p[i] *= scale;
      mx[i] *= scale;
    }
    cholmod_dense dx, dy;
    dense_view(&dx, p, n);
    dense_view(&dy, kx, n);
    if (!chm_sdmult(&s->c, s->K, &dx, &dy)) {
      st = ko_fail(ctx, KO_ERR_SOLVER, "CHOLMOD sdmult failed");
      goto done;
    }
    /* backward error |K phi - lambda M phi| / ((|K|_1 + |lambda| |M|_1) |phi|) */
    double rr = 0, pp = 0;
    for (size_t i = 0; i < n; i++) {
      double ri = kx[i] - e->lambda[k] * mx[i];
      rr += ri * ri;
      pp += p[i] * p[i];
    }
    double res = sqrt(rr) / ((knorm + fabs(e->lambda[k]) * mnorm) * sqrt(pp));
    if (!isfinite(res)) {
      st = ko_fail(ctx, KO_ERR_NUMERIC, "eigenpair %zu is not finite", k);
      goto done;
    }
    if (res > e->max_residual) e->max_residual = res;
  }
  if (e->max_residual > 1e-8)
    st = ko_fail(ctx, KO_ERR_NOT_CONVERGED,
                 "eigenpairs not accurate: backward error %.3g exceeds 1e-8",
                 e->max_residual);
done:
  ko_free(ord);
  ko_free(kx);
  ko_free(mx);
  return st;
}

ko_status ko_eigs_solve(const cholmod_sparse *K, const cholmod_sparse *M,
                        const ko_eigs_options *opt, ko_eigs **out, cholmod_common *cm,
                        ko_ctx *ctx) {
  *out = NULL;
  ko_eigs_options o = {0};
  if (opt) o = *opt;
  if (!K || !M || !cm) return ko_fail(ctx, KO_ERR_INTERNAL, "ko_eigs_solve: missing K, M or cm");
  size_t n = K->nrow;
  if (K->ncol != n || M->nrow != n || M->ncol != n || K->stype != M->stype || K->stype == 0 ||
      K->itype != M->itype || K->xtype != CHOLMOD_REAL || M->xtype != CHOLMOD_REAL)
    return ko_fail(ctx, KO_ERR_INTERNAL,
                   "ko_eigs_solve: K and M must be square, symmetric (same stype), real, "
                   "same size and index type");
  if (n < 2) return ko_fail(ctx, KO_ERR_INPUT, "eigenproblem of order %zu: need at least 2 DOFs", n);
  if (!(o.max_hz >= 0) || !isfinite(o.max_hz) || !isfinite(o.shift_hz) || !(o.tol >= 0) ||
      o.maxiter < 0)
    return ko_fail(ctx, KO_ERR_INPUT, "eigen-solver options out of range");
  if (o.tol == 0) o.tol = 1e-12;
  if (o.maxiter == 0) o.maxiter = 1000;
  double shift = o.shift_hz == 0 ? 1.0 : o.shift_hz;
  double w_s = 2 * KO_PI * fabs(shift);
  double sigma = shift > 0 ? -w_s * w_s : w_s * w_s;
  double lambda_max = o.max_hz > 0 ? pow(2 * KO_PI * o.max_hz, 2) : INFINITY;
  size_t cap = n - 1; /* ARPACK needs nev < n */
  size_t nev = o.count ? o.count : 20;
  if (nev > cap) nev = cap;

  ko_eigs *e = ko_calloc(ctx, 1, sizeof *e);
  if (!e) return ctx->status;
  e->sigma = sigma;
  shift_invert s;
  double *lambda = NULL, *z = NULL;
  ko_status st = shift_invert_init(&s, K, M, sigma, cm, ctx);
  int old_super = cm->supernodal, old_final_ll = cm->final_ll;
  while (st == KO_OK) {
    size_t ncv = o.ncv ? o.ncv : (2 * nev + 1 > nev + 20 ? 2 * nev + 1 : nev + 20);
    if (ncv > n) ncv = n;
    if (ncv <= nev) {
      if (nev + 1 > n) nev = n - 1;
      ncv = nev + 1;
    }
    ko_free(lambda);
    ko_free(z);
    lambda = ko_calloc(ctx, nev, sizeof *lambda);
    z = ko_calloc(ctx, n * nev, sizeof *z);
    if (!lambda || !z) {
      st = ctx->status;
      break;
    }
    size_t nconv = 0;
    st = lanczos_run(&s, nev, ncv, o.tol, o.maxiter, sigma, lambda, z, &nconv, &e->n_restarts,
                     ctx);
    if (st) break;
    double top = -INFINITY;
    for (size_t k = 0; k < nconv; k++) top = fmax(top, lambda[k]);
    /* Up to max_hz without a count: grow nev until a mode above it is found. */
    if (o.max_hz > 0 && !o.count && top <= lambda_max && nev < cap) {
      nev = 2 * nev > cap ? cap : 2 * nev;
      continue;
    }
    ko_free(e->lambda);
    ko_free(e->phi);
    st = finish_pairs(&s, lambda, z, nconv, e, ctx);
    break;
  }
  cm->supernodal = old_super;
  cm->final_ll = old_final_ll;
  e->n_op = s.n_op;
  shift_invert_free(&s);
  ko_free(lambda);
  ko_free(z);
  if (st == KO_OK && o.max_hz > 0) {
    size_t keep = 0;
    while (keep < e->n && e->lambda[keep] <= lambda_max) keep++;
    e->n = keep;
  }
  if (st) {
    ko_eigs_destroy(&e);
    return st;
  }
  *out = e;
  return KO_OK;
}

/* ---- modal analysis of a frame ------------------------------------------ */

const char *ko_mode_type_name(ko_mode_type t) {
  switch (t) {
  case KO_MODE_RIGID: return "rigid";
  case KO_MODE_BENDING: return "bending";
  case KO_MODE_TWISTING: return "twisting";
  case KO_MODE_INPLANE: return "in-plane";
  }
  return "unknown";
}

double ko_modes_nth_Hz(const ko_modes *m, ko_mode_type t, size_t nth) {
  for (size_t k = m->n_rigid; k < m->n; k++)
    if (m->type[k] == t && --nth == 0) return m->f_Hz[k];
  return NAN;
}

void ko_modes_destroy(ko_modes **m) {
  if (!m || !*m) return;
  ko_free((*m)->lambda);
  ko_free((*m)->f_Hz);
  ko_free((*m)->type);
  ko_free((*m)->z_share);
  ko_free((*m)->symmetry);
  ko_free((*m)->group_energy);
  ko_free((*m)->phi);
  ko_free(*m);
  *m = NULL;
}

/* Lumped nodal mass weights (kg) for the classification: half of each
 * present element's tube mass rho A L to each end node, plus the lumped
 * masses that are part of the model. */
static ko_status node_weights(const ko_frame *f, int with_body, double *w, ko_ctx *ctx) {
  for (size_t i = 0; i < f->n_nodes; i++) w[i] = 0;
  for (size_t e = 0; e < f->n_elements; e++) {
    double m;
    ko_status st = ko_element_tube_mass(f, e, &m, ctx);
    if (st) return st;
    w[f->elements[e].n1] += 0.5 * m;
    w[f->elements[e].n2] += 0.5 * m;
  }
  for (size_t k = 0; k < f->n_masses; k++)
    if (with_body || f->masses[k].bare) w[f->masses[k].node] += f->masses[k].m_kg;
  return KO_OK;
}

typedef struct {
  double x;
  size_t node;
} node_key;

static int cmp_node_key(const void *a, const void *b) {
  double x = ((const node_key *)a)->x, y = ((const node_key *)b)->x;
  return (x > y) - (x < y);
}

/* mirror[i] = the node nearest the reflection of node i in the plane
 * y = yc (within tol), or SIZE_MAX.  Nodes sorted by x so the search is a
 * window, not all pairs. */
static ko_status mirror_nodes(const ko_frame *f, double yc, double tol, size_t *mirror,
                              ko_ctx *ctx) {
  size_t n = f->n_nodes;
  node_key *keys = ko_calloc(ctx, n, sizeof *keys);
  if (!keys) return ctx->status;
  for (size_t i = 0; i < n; i++) keys[i] = (node_key){f->xyz[i][0], i};
  qsort(keys, n, sizeof *keys, cmp_node_key);
  for (size_t i = 0; i < n; i++) {
    const double *p = f->xyz[i];
    double q[3] = {p[0], 2 * yc - p[1], p[2]};
    size_t lo = 0, hi = n;
    while (lo < hi) { /* first key with x >= q.x - tol */
      size_t mid = (lo + hi) / 2;
      if (keys[mid].x < q[0] - tol) lo = mid + 1;
      else hi = mid;
    }
    double best = tol;
    mirror[i] = SIZE_MAX;
    for (size_t k = lo; k < n && keys[k].x <= q[0] + tol; k++) {
      double d[3];
      ko_vec3_sub(f->xyz[keys[k].node], q, d);
      double dist = ko_vec3_norm(d);
      if (dist <= best) {
        best = dist;
        mirror[i] = keys[k].node;
      }
    }
  }
  ko_free(keys);
  return KO_OK;
}

/* Classification (docs/modes.md): z_share = sum m_i uz_i^2 / sum m_i |u_i|^2;
 * symmetry = sum m_i uz_i uz_i' / sqrt(sum m_i uz_i^2 sum m_i uz_i'^2) over
 * the nodes i with a mirror node i' (a weighted correlation, in [-1, 1]). */
static ko_status classify(const ko_frame *f, ko_modes *m, int with_body, ko_ctx *ctx) {
  size_t nn = f->n_nodes;
  double *w = ko_calloc(ctx, nn ? nn : 1, sizeof *w);
  size_t *mirror = ko_calloc(ctx, nn ? nn : 1, sizeof *mirror);
  ko_status st = KO_OK;
  if (!w || !mirror) {
    st = ctx->status;
    goto done;
  }
  if ((st = node_weights(f, with_body, w, ctx))) goto done;
  double wsum = 0, yc = 0, len = 0;
  for (size_t i = 0; i < nn; i++) {
    wsum += w[i];
    yc += w[i] * f->xyz[i][1];
  }
  yc = wsum > 0 ? yc / wsum : 0;
  for (size_t e = 0; e < f->n_elements; e++) len += ko_element_length(f, e);
  double tol = f->n_elements ? 0.5 * len / (double)f->n_elements : 1e-3;
  if ((st = mirror_nodes(f, yc, tol, mirror, ctx))) goto done;
  for (size_t k = 0; k < m->n; k++) {
    const double *p = m->phi + k * 6 * nn;
    double ez = 0, exy = 0, szz = 0, sz2 = 0, sm2 = 0;
    for (size_t i = 0; i < nn; i++) {
      const double *u = p + 6 * i;
      ez += w[i] * u[2] * u[2];
      exy += w[i] * (u[0] * u[0] + u[1] * u[1]);
      if (mirror[i] != SIZE_MAX) {
        double um = p[6 * mirror[i] + 2];
        szz += w[i] * u[2] * um;
        sz2 += w[i] * u[2] * u[2];
        sm2 += w[i] * um * um;
      }
    }
    m->z_share[k] = ez + exy > 0 ? ez / (ez + exy) : 0;
    m->symmetry[k] = sz2 > 0 && sm2 > 0 ? szz / sqrt(sz2 * sm2) : 0;
    if (k < m->n_rigid) m->type[k] = KO_MODE_RIGID;
    else if (m->z_share[k] < 0.5) m->type[k] = KO_MODE_INPLANE;
    else m->type[k] = m->symmetry[k] >= 0 ? KO_MODE_BENDING : KO_MODE_TWISTING;
  }
done:
  ko_free(w);
  ko_free(mirror);
  return st;
}

/* Modal strain energy per tube group: E_kg = sum_{e in g} u_e^T K_e u_e / 2
 * with u_e the element's 12 global DOFs of mode k (sum over groups =
 * lambda_k / 2 for a mass-normalised shape).  Element matrices computed once
 * per element, not per mode. */
static ko_status group_energies(const ko_frame *f, ko_modes *m, int lumped, ko_ctx *ctx) {
  size_t ng = f->n_groups, nn = f->n_nodes;
  m->n_groups = ng;
  m->group_energy = ko_calloc(ctx, (m->n ? m->n : 1) * (ng ? ng : 1), sizeof *m->group_energy);
  if (!m->group_energy) return ctx->status;
  double K[144], u[12], ku;
  for (size_t e = 0; e < f->n_elements; e++) {
    const ko_element *el = &f->elements[e];
    if (!f->groups[el->group].present) continue;
    ko_status st = ko_element_matrices(f, e, lumped, K, NULL, ctx);
    if (st) return st;
    for (size_t k = 0; k < m->n; k++) {
      const double *p = m->phi + k * 6 * nn;
      for (int d = 0; d < 6; d++) {
        u[d] = p[6 * (size_t)el->n1 + (size_t)d];
        u[6 + d] = p[6 * (size_t)el->n2 + (size_t)d];
      }
      double en = 0;
      for (int i = 0; i < 12; i++) {
        ku = 0;
        for (int j = 0; j < 12; j++) ku += K[12 * i + j] * u[j];
        en += u[i] * ku;
      }
      m->group_energy[k * ng + (size_t)el->group] += 0.5 * en;
    }
  }
  return KO_OK;
}

ko_status ko_modes_compute(const ko_frame *f, const ko_modes_options *opt, ko_modes **out,
                           ko_ctx *ctx) {
  *out = NULL;
  ko_modes_options o = {0};
  if (opt) o = *opt;
  if (o.rigid_hz == 0) o.rigid_hz = 1.0;
  if (!(o.rigid_hz > 0) || !isfinite(o.rigid_hz))
    return ko_fail(ctx, KO_ERR_INPUT, "rigid-body threshold must be positive");
  if (!o.eigs.count && !(o.eigs.max_hz > 0)) o.eigs.count = 20;
  double t0 = ko_seconds();
  ko_fem_options fo = {0};
  fo.supports = o.supports;
  fo.n_supports = o.n_supports;
  fo.mass = 1;
  fo.lumped = o.lumped;
  fo.bare = !o.with_body;
  ko_fem *fem = NULL;
  ko_eigs *e = NULL;
  ko_modes *m = NULL;
  ko_status st = ko_fem_create(f, &fo, &fem, ctx);
  if (!st) st = ko_fem_assemble(fem, f, ctx);
  if (st) goto fail;
  size_t expect_rigid = o.n_supports ? 0 : 6;
  ko_eigs_options eo = o.eigs;
  if (eo.count) eo.count += expect_rigid;
  for (int attempt = 0; attempt < 2; attempt++) {
    ko_eigs_destroy(&e);
    st = ko_eigs_solve(ko_fem_stiffness(fem), ko_fem_mass(fem), &eo, &e, ko_fem_cholmod(fem),
                       ctx);
    if (st) goto fail;
    size_t nr = 0;
    while (nr < e->n && fabs(ko_eigs_hz(e->lambda[nr])) < o.rigid_hz) nr++;
    /* More rigid-body modes than expected (a mechanism): ask for more so the
     * elastic count is still met. */
    if (!o.eigs.count || nr <= expect_rigid || attempt) break;
    eo.count = o.eigs.count + nr;
  }
  m = ko_calloc(ctx, 1, sizeof *m);
  if (!m) goto fail_status;
  size_t n = e->n, nn = f->n_nodes;
  m->n = n;
  m->n_nodes = nn;
  m->n_free = e->n_dof;
  m->max_residual = e->max_residual;
  m->lambda = ko_calloc(ctx, n ? n : 1, sizeof *m->lambda);
  m->f_Hz = ko_calloc(ctx, n ? n : 1, sizeof *m->f_Hz);
  m->type = ko_calloc(ctx, n ? n : 1, sizeof *m->type);
  m->z_share = ko_calloc(ctx, n ? n : 1, sizeof *m->z_share);
  m->symmetry = ko_calloc(ctx, n ? n : 1, sizeof *m->symmetry);
  m->phi = ko_calloc(ctx, 6 * nn * (n ? n : 1), sizeof *m->phi);
  if (!m->lambda || !m->f_Hz || !m->type || !m->z_share || !m->symmetry || !m->phi)
    goto fail_status;
  for (size_t k = 0; k < n; k++) {
    m->lambda[k] = e->lambda[k];
    m->f_Hz[k] = ko_eigs_hz(e->lambda[k]);
    if (fabs(m->f_Hz[k]) < o.rigid_hz) m->n_rigid = k + 1;
    ko_fem_expand(fem, e->phi + k * e->n_dof, m->phi + k * 6 * nn);
  }
  if ((st = classify(f, m, o.with_body, ctx))) goto fail;
  if ((st = group_energies(f, m, o.lumped, ctx))) goto fail;
  m->seconds = ko_seconds() - t0;
  ko_eigs_destroy(&e);
  ko_fem_destroy(&fem);
  *out = m;
  return KO_OK;
fail_status:
  st = ctx->status;
fail:
  ko_modes_destroy(&m);
  ko_eigs_destroy(&e);
  ko_fem_destroy(&fem);
  return st;
}
