/* bench_fem [FRAME]: times assembly, numeric factorisation and solve of the
 * bench-test case on the reference frame at element-length scales 1, 1/2,
 * 1/4, 1/8 and 1/32 (median of several runs), fits the growth exponent
 * (d log t / d log DOFs), and times the hub condensation per call with the
 * symbolic analysis reused (ko_condenser_run) and rebuilt every call
 * (ko_fem_condense), with their ratio.  Not a test: it prints figures. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fem/fem.h"
#include "io/io.h"

#include "bench_util.h"

/* least-squares slope of log y against log x */
static double slope(const double *x, const double *y, int n) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int i = 0; i < n; i++) {
    double lx = log(x[i]), ly = log(y[i]);
    sx += lx; sy += ly; sxx += lx * lx; sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

static int fail(const char *what, const ko_ctx *ctx) {
  char buf[2048];
  ko_ctx_format(ctx, buf, sizeof buf);
  fprintf(stderr, "bench_fem: %s: %s\n", what, buf);
  return 1;
}

int main(int argc, char **argv) {
  char path[1024];
  if (argc > 1)
    snprintf(path, sizeof path, "%s", argv[1]);
  else
    snprintf(path, sizeof path, "%s/frames/paper-kart.yaml", KO_SOURCE_DIR);
  static const double scales[] = {1.0, 0.5, 0.25, 0.125, 1.0 / 32};
  enum { NS = sizeof scales / sizeof scales[0] };
  double dofs[NS], ta[NS], tf[NS], ts[NS], tc[NS];
  printf("bench_fem: %s, case bench-left (or the first case), median of runs\n", path);
  printf("%8s %8s %8s %12s %12s %12s %14s %5s\n", "scale", "nodes", "DOFs", "assemble_ms",
         "factor_ms", "solve_ms", "condense_ms", "runs");
  int ns = 0;
  for (int s = 0; s < NS; s++) {
    ko_ctx ctx;
    ko_ctx_init(&ctx);
    ko_frame *f = NULL;
    ko_io_frame_options o = {scales[s]};
    if (ko_io_read_frame_opts(path, &o, &f, &ctx)) return fail("reading the frame", &ctx);
    const ko_load_case *lc = ko_frame_find_case(f, "bench-left");
    if (!lc && f->n_cases) lc = &f->cases[0];
    ko_fem_options fo = {0};
    if (lc) {
      fo.supports = lc->supports;
      fo.n_supports = lc->n_supports;
      fo.bare = lc->bare;
    }
    ko_fem *fem = NULL;
    if (ko_fem_create(f, &fo, &fem, &ctx)) return fail("ko_fem_create", &ctx);
    size_t nf = 6 * f->n_nodes;
    double *fv = calloc(nf, sizeof *fv), *u = calloc(nf, sizeof *u);
    if (lc)
      for (size_t k = 0; k < lc->n_loads; k++)
        for (int d = 0; d < 6; d++) fv[6 * (size_t)lc->loads[k].node + (size_t)d] += lc->loads[k].f[d];
    int runs = ko_fem_n_free(fem) < 20000 ? 15 : 5;
    double a[15], b[15], c[15], d[15];
    for (int r = 0; r < runs; r++) {
      double t0 = ko_seconds();
      if (ko_fem_assemble(fem, f, &ctx)) return fail("ko_fem_assemble", &ctx);
      double t1 = ko_seconds();
      if (ko_fem_factor(fem, &ctx)) return fail("ko_fem_factor", &ctx);
      double t2 = ko_seconds();
      if (ko_fem_solve(fem, fv, u, &ctx)) return fail("ko_fem_solve", &ctx);
      double t3 = ko_seconds();
      a[r] = t1 - t0;
      b[r] = t2 - t1;
      c[r] = t3 - t2;
    }
    ko_condenser *cd = NULL;
    ko_hub_compliance hc;
    int have_c = f->body_node >= 0 && !ko_condenser_create(f, &cd, &ctx);
    for (int r = 0; have_c && r < runs; r++) {
      double t0 = ko_seconds();
      if (ko_condenser_run(cd, f, &hc, &ctx)) return fail("ko_condenser_run", &ctx);
      d[r] = ko_seconds() - t0;
    }
    dofs[s] = (double)ko_fem_n_free(fem);
    ta[s] = ko_bench_median(a, runs);
    tf[s] = ko_bench_median(b, runs);
    ts[s] = ko_bench_median(c, runs);
    tc[s] = have_c ? ko_bench_median(d, runs) : NAN;
    printf("%8.4f %8zu %8.0f %12.3f %12.3f %12.3f %14.3f %5d\n", scales[s], f->n_nodes, dofs[s],
           1e3 * ta[s], 1e3 * tf[s], 1e3 * ts[s], 1e3 * tc[s], runs);
    fflush(stdout);
    ns++;
    ko_condenser_destroy(&cd);
    free(fv);
    free(u);
    ko_fem_destroy(&fem);
    ko_frame_destroy(&f);
  }
  printf("growth exponent (least-squares d log t / d log DOFs over the %d meshes):\n", ns);
  printf("  assemble %.2f, factor %.2f, solve %.2f, condense %.2f\n", slope(dofs, ta, ns),
         slope(dofs, tf, ns), slope(dofs, ts, ns), slope(dofs, tc, ns));
  for (int s = 1; s < ns; s++)
    printf("  %6.0f -> %6.0f DOFs: factor %.2f, solve %.2f\n", dofs[s - 1], dofs[s],
           log(tf[s] / tf[s - 1]) / log(dofs[s] / dofs[s - 1]),
           log(ts[s] / ts[s - 1]) / log(dofs[s] / dofs[s - 1]));

  /* condensation per call on the reference mesh: symbolic reuse vs none */
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_frame *f = NULL;
  if (ko_io_read_frame(path, &f, &ctx)) return fail("reading the frame", &ctx);
  ko_condenser *cd = NULL;
  ko_hub_compliance hc;
  if (ko_condenser_create(f, &cd, &ctx)) return fail("ko_condenser_create", &ctx);
  enum { NR = 41 };
  double reuse[NR], scratch[NR];
  int g = 0; /* vary the first group's wall as an optimiser would */
  double t0w = f->groups[g].section.t_m;
  for (int r = 0; r < NR; r++) {
    f->groups[g].section.t_m = t0w * (1.0 + 0.01 * (r % 5));
    double t0 = ko_seconds();
    if (ko_condenser_run(cd, f, &hc, &ctx)) return fail("ko_condenser_run", &ctx);
    double t1 = ko_seconds();
    if (ko_fem_condense(f, &hc, &ctx)) return fail("ko_fem_condense", &ctx);
    double t2 = ko_seconds();
    reuse[r] = t1 - t0;
    scratch[r] = t2 - t1;
  }
  double mr = ko_bench_median(reuse, NR), ms = ko_bench_median(scratch, NR);
  double minr = reuse[0], mins = scratch[0]; /* sorted by ko_bench_median() */
  printf("condensation per call on the reference mesh (%zu DOFs, median of %d):\n",
         ko_condenser_n_free(cd), NR);
  printf("  reused symbolic analysis (ko_condenser_run) %.3f ms = %.0f calls/s\n", 1e3 * mr,
         1.0 / mr);
  printf("  from scratch (ko_fem_condense)             %.3f ms = %.0f calls/s\n", 1e3 * ms,
         1.0 / ms);
  printf("  ratio scratch / reuse %.2f (of the fastest runs: %.3f / %.3f ms = %.2f)\n", ms / mr,
         1e3 * mins, 1e3 * minr, mins / minr);
  ko_condenser_destroy(&cd);
  ko_frame_destroy(&f);
  return 0;
}
