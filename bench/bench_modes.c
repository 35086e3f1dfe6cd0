/* Benchmark of the free-free modal analysis (DESIGN.md 3.4):
 *  1. ko_modes_compute for the first 20 elastic modes (+ 6 rigid-body) of the
 *     reference frame and of 4x and 32x finer meshes (element_length_scale
 *     1, 1/4, 1/32): assembly + LDL' + ARPACK + expansion + classification;
 *  2. on the reference mesh, the eigen-solve alone: ARPACK shift-invert
 *     (ko_eigs_solve) against the dense LAPACK generalized solvers on the
 *     same K and M (dsygvd, all pairs; dsygvx, the lowest 26), with the
 *     ratio and the largest relative eigenvalue difference.
 * Median of several runs.  Usage: bench_modes [FRAME.yaml] [runs] */
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fem/fem.h"
#include "io/io.h"

#include "bench_util.h"

static int fail(const char *what, const ko_ctx *ctx) {
  char buf[2048];
  ko_ctx_format(ctx, buf, sizeof buf);
  fprintf(stderr, "bench_modes: %s: %s\n", what, buf);
  return 1;
}

/* Dense full symmetric copy (column-major) of an upper-stored CHOLMOD matrix. */
static double *dense_full(const cholmod_sparse *A, cholmod_common *cm) {
  cholmod_sparse *U = cholmod_copy((cholmod_sparse *)A, 0, 1, cm);
  cholmod_dense *D = cholmod_sparse_to_dense(U, cm);
  size_t n = A->nrow;
  double *out = malloc(n * n * sizeof *out);
  if (out && D) memcpy(out, D->x, n * n * sizeof *out);
  cholmod_free_dense(&D, cm);
  cholmod_free_sparse(&U, cm);
  return out;
}

int main(int argc, char **argv) {
  char def[4096];
  snprintf(def, sizeof def, "%s/frames/paper-kart.yaml", KO_SOURCE_DIR);
  const char *path = argc > 1 ? argv[1] : def;
  int runs = argc > 2 ? atoi(argv[2]) : 5;
  if (runs < 1) runs = 1;
  const double scales[3] = {1.0, 0.25, 1.0 / 32};
  const char *labels[3] = {"reference", "4x finer", "32x finer"};
  double t_ref = 0;
  printf("bench_modes: %s, first 20 elastic modes (+6 rigid), median of %d runs\n", path, runs);
  printf("%-10s %8s %8s %12s %10s %10s %10s\n", "mesh", "nodes", "DOFs", "modes (s)", "ratio",
         "f7 (Hz)", "f26 (Hz)");
  for (int s = 0; s < 3; s++) {
    ko_ctx ctx;
    ko_ctx_init(&ctx);
    ko_io_frame_options fo = {scales[s]};
    ko_frame *f = NULL;
    if (ko_io_read_frame_opts(path, &fo, &f, &ctx)) return fail("reading the frame", &ctx);
    int nr = s == 2 ? (runs < 3 ? runs : 3) : runs;
    double t[16];
    if (nr > 16) nr = 16;
    ko_modes *m = NULL;
    for (int r = 0; r < nr; r++) {
      ko_modes_destroy(&m);
      ko_modes_options mo = {0};
      mo.eigs.count = 20;
      double t0 = ko_seconds();
      if (ko_modes_compute(f, &mo, &m, &ctx)) return fail("modes", &ctx);
      t[r] = ko_seconds() - t0;
    }
    double tm = ko_bench_median(t, nr);
    if (s == 0) t_ref = tm;
    printf("%-10s %8zu %8zu %12.4f %10.2f %10.3f %10.3f\n", labels[s], f->n_nodes, m->n_free, tm,
           tm / t_ref, m->f_Hz[m->n_rigid], m->f_Hz[m->n - 1]);
    ko_modes_destroy(&m);
    ko_frame_destroy(&f);
  }

  /* ARPACK against dense LAPACK on the reference model */
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_frame *f = NULL;
  if (ko_io_read_frame(path, &f, &ctx)) return fail("reading the frame", &ctx);
  ko_fem_options fo = {0};
  fo.mass = 1;
  fo.bare = 1;
  ko_fem *fem = NULL;
  if (ko_fem_create(f, &fo, &fem, &ctx) || ko_fem_assemble(fem, f, &ctx))
    return fail("assembly", &ctx);
  const cholmod_sparse *K = ko_fem_stiffness(fem), *M = ko_fem_mass(fem);
  cholmod_common *cm = ko_fem_cholmod(fem);
  int n = (int)K->nrow, nev = 26;
  double ta[16], td[16], tx[16];
  ko_eigs *e = NULL;
  for (int r = 0; r < runs && r < 16; r++) {
    ko_eigs_destroy(&e);
    ko_eigs_options eo = {0};
    eo.count = (size_t)nev;
    double t0 = ko_seconds();
    if (ko_eigs_solve(K, M, &eo, &e, cm, &ctx)) return fail("ARPACK", &ctx);
    ta[r] = ko_seconds() - t0;
  }
  double *Kd = dense_full(K, cm), *Md = dense_full(M, cm);
  double *A = malloc((size_t)n * n * sizeof *A), *B = malloc((size_t)n * n * sizeof *B);
  double *w = malloc((size_t)n * sizeof *w), *wx = malloc((size_t)n * sizeof *wx);
  double *Z = malloc((size_t)n * nev * sizeof *Z);
  lapack_int *ifail = malloc((size_t)n * sizeof *ifail);
  if (!Kd || !Md || !A || !B || !w || !wx || !Z || !ifail) {
    fprintf(stderr, "bench_modes: out of memory for the dense matrices (n = %d)\n", n);
    return 1;
  }
  int druns = runs < 3 ? runs : 3;
  for (int r = 0; r < druns; r++) {
    memcpy(A, Kd, (size_t)n * n * sizeof *A);
    memcpy(B, Md, (size_t)n * n * sizeof *B);
    double t0 = ko_seconds();
    if (LAPACKE_dsygvd(LAPACK_COL_MAJOR, 1, 'V', 'U', n, A, n, B, n, w)) {
      fprintf(stderr, "bench_modes: dsygvd failed\n");
      return 1;
    }
    td[r] = ko_seconds() - t0;
    memcpy(A, Kd, (size_t)n * n * sizeof *A);
    memcpy(B, Md, (size_t)n * n * sizeof *B);
    lapack_int found = 0;
    t0 = ko_seconds();
    if (LAPACKE_dsygvx(LAPACK_COL_MAJOR, 1, 'V', 'I', 'U', n, A, n, B, n, 0, 0, 1, nev, 0,
                       &found, wx, Z, n, ifail) || found != nev) {
      fprintf(stderr, "bench_modes: dsygvx failed\n");
      return 1;
    }
    tx[r] = ko_seconds() - t0;
  }
  double dmax = 0, scale = w[n - 1];
  for (int k = 0; k < nev; k++) {
    double d = fabs(e->lambda[k] - w[k]);
    dmax = fmax(dmax, k < 6 ? d / scale : d / w[k]); /* rigid: relative to the largest */
  }
  double mta = ko_bench_median(ta, runs < 16 ? runs : 16), mtd = ko_bench_median(td, druns), mtx = ko_bench_median(tx, druns);
  printf("\nreference model, %d DOFs, lowest %d eigenpairs (6 rigid + 20 elastic):\n", n, nev);
  printf("  ARPACK shift-invert + CHOLMOD LDL' %10.4f s  (%d OP applications)\n", mta, e->n_op);
  printf("  LAPACK dsygvd (dense, all pairs)   %10.4f s  ratio dense/ARPACK %.1f\n", mtd,
         mtd / mta);
  printf("  LAPACK dsygvx (dense, lowest %d)   %10.4f s  ratio dense/ARPACK %.1f\n", nev, mtx,
         mtx / mta);
  printf("  largest relative eigenvalue difference ARPACK vs dsygvd: %.2e\n", dmax);
  free(Kd);
  free(Md);
  free(A);
  free(B);
  free(w);
  free(wx);
  free(Z);
  free(ifail);
  ko_eigs_destroy(&e);
  ko_fem_destroy(&fem);
  ko_frame_destroy(&f);
  return 0;
}
