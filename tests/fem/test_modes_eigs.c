/* The shift-invert Lanczos eigen-solver (ko_eigs_solve) on matrices built by
 * hand: an Euler-Bernoulli beam (Hermite cubic elements, consistent mass),
 * free-free and cantilever, against the analytic frequencies
 * omega_n = (beta_n L)^2 sqrt(EI / (rho A L^4)) (Blevins, Formulas for
 * Natural Frequency and Mode Shape, table 8-1), with convergence under mesh
 * refinement; mass orthonormality; ARPACK against LAPACKE_dsygvd; a positive
 * shift inside the spectrum; a shift on an eigenvalue; bad options; solves
 * from several threads at once (ARPACK is not re-entrant: serialised). */
#include <lapacke.h>
#include <math.h>
#include <pthread.h>
#include <string.h>

#include "fem/fem.h"
#include "test_util.h"

/* Planar beam of ne elements, DOFs (w, theta) per node; DOFs of node 0 are
 * removed when clamped.  Returns K and M (upper triangle, stype 1). */
static void beam(cholmod_common *cm, int ne, double L, double EI, double rhoA, int clamped,
                 cholmod_sparse **K, cholmod_sparse **M) {
  int nd = 2 * (ne + 1), off = clamped ? 2 : 0, n = nd - off;
  cholmod_triplet *tk = cholmod_allocate_triplet(n, n, 16 * ne, 1, CHOLMOD_REAL, cm);
  cholmod_triplet *tm = cholmod_allocate_triplet(n, n, 16 * ne, 1, CHOLMOD_REAL, cm);
  double l = L / ne, kf = EI / (l * l * l), mf = rhoA * l / 420;
  double ke[4][4] = {{12, 6 * l, -12, 6 * l},
                     {6 * l, 4 * l * l, -6 * l, 2 * l * l},
                     {-12, -6 * l, 12, -6 * l},
                     {6 * l, 2 * l * l, -6 * l, 4 * l * l}};
  double me[4][4] = {{156, 22 * l, 54, -13 * l},
                     {22 * l, 4 * l * l, 13 * l, -3 * l * l},
                     {54, 13 * l, 156, -22 * l},
                     {-13 * l, -3 * l * l, -22 * l, 4 * l * l}};
  for (int e = 0; e < ne; e++)
    for (int a = 0; a < 4; a++)
      for (int b = a; b < 4; b++) {
        int i = 2 * e + a - off, j = 2 * e + b - off;
        if (i < 0 || j < 0) continue;
        int r = i < j ? i : j, c = i < j ? j : i;
        size_t q = tk->nnz++;
        ((int *)tk->i)[q] = r;
        ((int *)tk->j)[q] = c;
        ((double *)tk->x)[q] = kf * ke[a][b];
        q = tm->nnz++;
        ((int *)tm->i)[q] = r;
        ((int *)tm->j)[q] = c;
        ((double *)tm->x)[q] = mf * me[a][b];
      }
  *K = cholmod_triplet_to_sparse(tk, 0, cm);
  *M = cholmod_triplet_to_sparse(tm, 0, cm);
  cholmod_free_triplet(&tk, cm);
  cholmod_free_triplet(&tm, cm);
}

/* Dense copy (full symmetric, column-major) of an upper-stored matrix. */
static double *dense_sym(const cholmod_sparse *A) {
  size_t n = A->nrow;
  double *D = calloc(n * n, sizeof *D);
  const int *p = A->p, *i = A->i;
  const double *x = A->x;
  for (size_t j = 0; j < n; j++)
    for (int q = p[j]; q < p[j + 1]; q++) {
      D[j * n + (size_t)i[q]] = x[q];
      D[(size_t)i[q] * n + j] = x[q];
    }
  return D;
}

/* Returns phi_a^T M phi_b. */
static double m_inner(const cholmod_sparse *M, const double *a, const double *b) {
  double *D = dense_sym(M);
  size_t n = M->nrow;
  double s = 0;
  for (size_t j = 0; j < n; j++)
    for (size_t i = 0; i < n; i++) s += a[i] * D[j * n + i] * b[j];
  free(D);
  return s;
}

static const double E = 206e9, rho = 7850, od = 0.032, t = 0.002, L = 2.0;

static void section(double *EI, double *rhoA) {
  double ro = od / 2, ri = ro - t;
  *EI = E * KO_PI * (pow(ro, 4) - pow(ri, 4)) / 4;
  *rhoA = rho * KO_PI * (ro * ro - ri * ri);
}

static double analytic_hz(double betaL, double EI, double rhoA) {
  return betaL * betaL * sqrt(EI / (rhoA * pow(L, 4))) / (2 * KO_PI);
}

static void test_beam(cholmod_common *cm, int clamped) {
  double EI, rhoA;
  section(&EI, &rhoA);
  const double ff[2] = {4.7300407449, 7.8532046241}, cl[2] = {1.8751040687, 4.6940911330};
  const double *bl = clamped ? cl : ff;
  int nrig = clamped ? 0 : 2;
  double prev_err[2] = {INFINITY, INFINITY};
  int meshes[4] = {2, 4, 8, 16};
  for (int mi = 0; mi < 4; mi++) {
    cholmod_sparse *K, *M;
    beam(cm, meshes[mi], L, EI, rhoA, clamped, &K, &M);
    ko_ctx ctx;
    ko_ctx_init(&ctx);
    ko_eigs_options o = {0};
    o.count = (size_t)nrig + 2;
    ko_eigs *e = NULL;
    KO_CHECK_OK(ko_eigs_solve(K, M, &o, &e, cm, &ctx), &ctx);
    if (e) {
      KO_CHECK(e->n == o.count);
      for (int r = 0; r < nrig; r++) KO_CHECK(fabs(ko_eigs_hz(e->lambda[r])) < 1e-3);
      for (int k = 0; k < 2; k++) {
        double f = ko_eigs_hz(e->lambda[nrig + k]), fa = analytic_hz(bl[k], EI, rhoA);
        double err = fabs(f - fa) / fa;
        fprintf(stderr, "%s ne=%2d mode %d: %.6f Hz analytic %.6f Hz, error %.2e\n",
                clamped ? "cantilever" : "free-free", meshes[mi], k + 1, f, fa, err);
        KO_CHECK(err < prev_err[k] || err < 1e-9); /* convergence */
        prev_err[k] = err;
        if (meshes[mi] >= 8) KO_CHECK_CLOSE(f, fa, 5e-3, 0);
        if (meshes[mi] >= 16) {
          static const char *const q[2][2] = {
              {"free-free beam first bending frequency, 16 elements (Hz)",
               "free-free beam second bending frequency, 16 elements (Hz)"},
              {"cantilever first bending frequency, 16 elements (Hz)",
               "cantilever second bending frequency, 16 elements (Hz)"}};
          KO_VALIDATE("fem", q[clamped][k], f, fa, 1e-4, 0,
                      "Euler-Bernoulli beta_n L (Blevins 1979)");
        }
      }
      /* mass orthonormality */
      for (size_t a = 0; a < e->n; a++)
        for (size_t b = 0; b < e->n; b++)
          KO_CHECK_CLOSE(m_inner(M, e->phi + a * e->n_dof, e->phi + b * e->n_dof),
                         a == b ? 1.0 : 0.0, 0, 1e-8);
      KO_CHECK(e->max_residual < 1e-12);
    }
    ko_eigs_destroy(&e);
    KO_CHECK(e == NULL);
    cholmod_free_sparse(&K, cm);
    cholmod_free_sparse(&M, cm);
  }
}

/* ARPACK against the dense generalized solve on the same model. */
static void test_dense(cholmod_common *cm) {
  double EI, rhoA;
  section(&EI, &rhoA);
  cholmod_sparse *K, *M;
  beam(cm, 12, L, EI, rhoA, 1, &K, &M);
  int n = (int)K->nrow;
  double *A = dense_sym(K), *B = dense_sym(M), *w = calloc((size_t)n, sizeof *w);
  int info = LAPACKE_dsygvd(LAPACK_COL_MAJOR, 1, 'V', 'U', n, A, n, B, n, w);
  KO_CHECK(info == 0);
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_eigs_options o = {0};
  o.count = 10;
  ko_eigs *e = NULL;
  KO_CHECK_OK(ko_eigs_solve(K, M, &o, &e, cm, &ctx), &ctx);
  if (e && e->n == 10)
    for (int k = 0; k < 10; k++) {
      if (k == 0)
        KO_VALIDATE("fem", "cantilever 12 elements, ARPACK 1st eigenvalue (rad^2/s^2)",
                    e->lambda[k], w[k], 1e-8, 0, "LAPACK dsygvd");
      else if (k == 9)
        KO_VALIDATE("fem", "cantilever 12 elements, ARPACK 10th eigenvalue (rad^2/s^2)",
                    e->lambda[k], w[k], 1e-8, 0, "LAPACK dsygvd");
      else
        KO_CHECK_CLOSE(e->lambda[k], w[k], 1e-8, 0);
      /* same shape up to sign (dsygvd vectors are also M-normalised) */
      double c = m_inner(M, e->phi + (size_t)k * e->n_dof, A + (size_t)k * (size_t)n);
      if (k == 0)
        KO_VALIDATE("fem", "cantilever 12 elements, abs(phi_ARPACK^T M phi_dsygvd), 1st mode",
                    fabs(c), 1.0, 1e-7, 0, "LAPACK dsygvd");
      else
        KO_CHECK_CLOSE(fabs(c), 1.0, 1e-7, 0);
    }
  ko_eigs_destroy(&e);

  /* max_hz without a count: every mode up to 2 kHz, nothing above. */
  ko_eigs_options o2 = {0};
  o2.max_hz = 2000;
  KO_CHECK_OK(ko_eigs_solve(K, M, &o2, &e, cm, &ctx), &ctx);
  int want = 0;
  while (want < n && ko_eigs_hz(w[want]) <= 2000) want++;
  if (e) {
    KO_CHECK(e->n == (size_t)want);
    for (size_t k = 0; k < e->n; k++) KO_CHECK_CLOSE(e->lambda[k], w[k], 1e-8, 0);
  }
  ko_eigs_destroy(&e);

  /* A positive shift inside the spectrum (indefinite K - sigma M, LDL'):
   * the pairs nearest 500 Hz. */
  ko_eigs_options o3 = {0};
  o3.count = 3;
  o3.shift_hz = -500;
  KO_CHECK_OK(ko_eigs_solve(K, M, &o3, &e, cm, &ctx), &ctx);
  if (e && e->n == 3) {
    double s = pow(2 * KO_PI * 500, 2);
    /* the three dense eigenvalues nearest s */
    int used[64] = {0};
    for (int k = 0; k < 3; k++) {
      int best = -1;
      for (int j = 0; j < n; j++)
        if (!used[j] && (best < 0 || fabs(w[j] - s) < fabs(w[best] - s))) best = j;
      used[best] = 1;
    }
    int k = 0;
    for (int j = 0; j < n; j++)
      if (used[j]) {
        KO_CHECK_CLOSE(e->lambda[k], w[j], 1e-8, 0);
        k++;
      }
  }
  ko_eigs_destroy(&e);

  /* A shift exactly on an eigenvalue: singular, a clear solver error. */
  ko_eigs_options o4 = {0};
  o4.count = 2;
  o4.shift_hz = -ko_eigs_hz(w[0]);
  ko_ctx_init(&ctx);
  ko_status st = ko_eigs_solve(K, M, &o4, &e, cm, &ctx);
  /* Round-off may leave a tiny pivot instead of an exact zero; then the
   * eigenpair nearest the shift is still found accurately. */
  if (st) {
    KO_CHECK(st == KO_ERR_SOLVER || st == KO_ERR_NOT_CONVERGED);
    KO_CHECK(e == NULL);
  } else {
    KO_CHECK_CLOSE(e->lambda[0], w[0], 1e-6, 0);
  }
  ko_eigs_destroy(&e);

  /* Bad options; too few iterations is KO_ERR_NOT_CONVERGED. */
  ko_eigs_options o5 = {0};
  o5.max_hz = -1;
  ko_ctx_init(&ctx);
  KO_CHECK(ko_eigs_solve(K, M, &o5, &e, cm, &ctx) == KO_ERR_INPUT && e == NULL);
  ko_eigs_options o6 = {0};
  o6.count = 8;
  o6.maxiter = 1;
  o6.ncv = 9;
  ko_ctx_init(&ctx);
  st = ko_eigs_solve(K, M, &o6, &e, cm, &ctx);
  KO_CHECK(st == KO_ERR_NOT_CONVERGED && e == NULL);
  KO_CHECK(strstr(ctx.message, "converged") != NULL);
  /* Allocation failure is reported, never a crash or a leak. */
  for (long k = 1; k < 12; k++) {
    ko_ctx_init(&ctx);
    ctx.fail_alloc_after = k;
    st = ko_eigs_solve(K, M, &o, &e, cm, &ctx);
    KO_CHECK(st == KO_OK || st == KO_ERR_NOMEM);
    ko_eigs_destroy(&e);
  }
  free(A);
  free(B);
  free(w);
  cholmod_free_sparse(&K, cm);
  cholmod_free_sparse(&M, cm);
}

typedef struct {
  int ne;
  double f[4];
  ko_status st;
} thread_job;

static void *thread_solve(void *arg) {
  thread_job *job = arg;
  cholmod_common cm;
  cholmod_start(&cm);
  double EI, rhoA;
  section(&EI, &rhoA);
  cholmod_sparse *K, *M;
  beam(&cm, job->ne, L, EI, rhoA, 0, &K, &M);
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_eigs_options o = {0};
  o.count = 4;
  ko_eigs *e = NULL;
  job->st = ko_eigs_solve(K, M, &o, &e, &cm, &ctx);
  for (int k = 0; k < 4 && e && e->n == 4; k++) job->f[k] = ko_eigs_hz(e->lambda[k]);
  ko_eigs_destroy(&e);
  cholmod_free_sparse(&K, &cm);
  cholmod_free_sparse(&M, &cm);
  cholmod_finish(&cm);
  return NULL;
}

static void test_threads(void) {
  enum { NT = 4 };
  thread_job serial = {40, {0}, KO_OK}, jobs[NT];
  pthread_t th[NT];
  thread_solve(&serial);
  KO_CHECK(serial.st == KO_OK);
  for (int i = 0; i < NT; i++) {
    jobs[i] = (thread_job){40, {0}, KO_OK};
    KO_CHECK(pthread_create(&th[i], NULL, thread_solve, &jobs[i]) == 0);
  }
  for (int i = 0; i < NT; i++) {
    pthread_join(th[i], NULL);
    KO_CHECK(jobs[i].st == KO_OK);
    for (int k = 2; k < 4; k++) KO_CHECK_CLOSE(jobs[i].f[k], serial.f[k], 1e-12, 0);
  }
}

int main(void) {
  test_threads();
  cholmod_common cm;
  cholmod_start(&cm);
  test_beam(&cm, 0);
  test_beam(&cm, 1);
  test_dense(&cm);
  cholmod_free_work(&cm); /* Common's own workspace is not a leak */
  KO_CHECK(cm.malloc_count == 0);
  cholmod_finish(&cm);
  return ko_test_result();
}
