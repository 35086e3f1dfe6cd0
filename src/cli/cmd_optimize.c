/* kartopt optimize PROBLEM: the NLopt optimisation of a problem file.  A
 * single objective runs through ko_opt_run (src/optim/run.c: one
 * sub-problem per presence combination, every evaluation in a SQLite run
 * database, resumed when the same problem is run again); this file parses
 * the options, shows the progress and writes best.yaml, summary.json and
 * convergence.png into the output folder.  A problem with 2 or 3 objectives
 * is swept instead (epsilon constraint, threads, MPI, Slurm sub-problems:
 * ko_cli_pareto_sweep, shared with kartopt pareto --run). */
#include <jansson.h>
#include <math.h>
#include <stdio.h>

#include "cli/cli.h"
#include "io/io.h"
#include "kart/kart.h"
#include "optim/optim.h"
#include "optim/pareto.h"

const char ko_cmd_optimize_summary[] = "NLopt run of a problem file, run database, best design";

typedef struct progress_state {
  const ko_problem *p;
  int tty, quiet;
  double t_start;
  long long total_budget;
  int printed;
} progress_state;

static void fmt_design(const ko_problem *p, const double *x, char *buf, size_t size) {
  size_t n = 0;
  buf[0] = '\0';
  for (size_t i = 0; i < p->n_vars && n < size; i++) {
    const ko_design_var *v = &p->vars[i];
    int w = snprintf(buf + n, size - n, "%s%s=%.4g", i ? " " : "", v->name,
                     x[i] / v->file_scale);
    if (w > 0) n += (size_t)w;
  }
}

static void on_progress(void *user, const ko_opt_progress *pr) {
  progress_state *ps = user;
  if (ps->quiet) return;
  long long done = pr->evals_before + pr->evals;
  double elapsed = ko_seconds() - ps->t_start;
  double eta = done > 0 ? elapsed / (double)done * (double)(ps->total_budget - done) : 0;
  if (eta < 0) eta = 0;
  char design[512] = "-", best[64] = "none";
  if (pr->have_best) {
    fmt_design(ps->p, pr->best_x, design, sizeof design);
    snprintf(best, sizeof best, "%.6g", pr->best_objective);
  }
  double share = pr->evals ? 100.0 * (double)pr->feasible / (double)pr->evals : 0;
  if (ps->tty)
    fprintf(stderr, "\r\033[K");
  else
    fprintf(stderr, "[optimize] ");
  fprintf(stderr,
          "sub %zu/%zu  eval %lld/%lld%s  best %s %s [%s]  feasible %.0f%%  %.1f s  ETA %.0f s",
          pr->sub + 1, pr->n_subs, done, ps->total_budget,
          pr->cached ? " (cached)" : "", ps->p->objectives[0].name, best,
          design, share, elapsed, eta);
  if (!ps->tty) fprintf(stderr, "\n");
  ps->printed = 1;
  fflush(stderr);
}

static json_t *point_json(const ko_problem *p, const ko_evaluator *ev, const ko_opt_point *pt) {
  json_t *o = json_object();
  json_t *x = json_object();
  for (size_t i = 0; i < p->n_vars; i++)
    json_object_set_new(x, p->vars[i].name, json_real(pt->x[i] / p->vars[i].file_scale));
  json_object_set_new(o, "design", x);
  json_object_set_new(o, "objective", json_real(pt->objective));
  json_t *c = json_object();
  for (size_t i = 0; i < ev->n_constraints; i++)
    json_object_set_new(c, ev->constraint_names[i], json_real(pt->constraints[i]));
  json_object_set_new(o, "constraints", c);
  json_t *m = json_object();
  for (size_t i = 0; i < ev->n_metrics; i++)
    json_object_set_new(m, ev->metric_names[i],
                        isfinite(pt->metrics[i]) ? json_real(pt->metrics[i]) : json_null());
  json_object_set_new(o, "metrics", m);
  json_object_set_new(o, "evaluation", json_integer(pt->seq));
  return o;
}

static ko_status write_plot(const char *path, ko_rundb *db, long long run_id, const ko_problem *p,
                            ko_ctx *ctx) {
  ko_run_history h;
  ko_status s = ko_rundb_load_history(db, run_id, &h, ctx);
  if (s) return s;
  double *xf = ko_calloc(ctx, h.n + 1, sizeof *xf), *yf = ko_calloc(ctx, h.n + 1, sizeof *yf);
  double *xi = ko_calloc(ctx, h.n + 1, sizeof *xi), *yi = ko_calloc(ctx, h.n + 1, sizeof *yi);
  double *xb = ko_calloc(ctx, h.n + 1, sizeof *xb), *yb = ko_calloc(ctx, h.n + 1, sizeof *yb);
  if (!xf || !yf || !xi || !yi || !xb || !yb) {
    s = ctx->status;
    goto out;
  }
  size_t nf = 0, ni = 0, nb = 0;
  int sense = p->objectives[0].sense;
  double best = NAN;
  for (size_t i = 0; i < h.n; i++) {
    double y = h.objective[i];
    if (!isfinite(y)) continue; /* failed candidates have no objective */
    if (h.feasible[i]) {
      xf[nf] = (double)(i + 1);
      yf[nf++] = y;
      if (!isfinite(best) || sense * y < sense * best) best = y;
    } else {
      xi[ni] = (double)(i + 1);
      yi[ni++] = y;
    }
    if (isfinite(best)) {
      xb[nb] = (double)(i + 1);
      yb[nb++] = best;
    }
  }
  ko_plot_series series[3] = {
      {"feasible", xf, yf, nf, KO_PLOT_POINTS},
      {"infeasible", xi, yi, ni, KO_PLOT_POINTS},
      {"best feasible so far", xb, yb, nb, KO_PLOT_LINE},
  };
  char title[256], ylabel[128];
  snprintf(title, sizeof title, "%s: %s, %s", p->name, p->objectives[0].name,
           ko_opt_algorithm_name(p->alg.algorithm));
  snprintf(ylabel, sizeof ylabel, "%s (%s)", p->objectives[0].name,
           ko_kart_metric_unit(p->objectives[0].name));
  ko_plot plot = {0};
  plot.title = title;
  plot.xlabel = "evaluation";
  plot.ylabel = ylabel;
  plot.series = series;
  plot.n_series = 3;
  s = ko_plot_write_png(path, &plot, 1, 1, 1, ctx);
out:
  ko_free(xf); ko_free(yf); ko_free(xi); ko_free(yi); ko_free(xb); ko_free(yb);
  ko_run_history_free(&h);
  return s;
}

/* summary.json: the problem, the run, the counts, each sub-problem's
 * outcome and the best design (also bit for bit, as hex). */
static json_t *summary_json(const ko_problem *p, const ko_evaluator *ev, const ko_opt_run *run,
                            const char *db_path, long long run_id, int resumed,
                            const ko_opt_point *best, size_t best_task, const char *label) {
  ko_opt_totals t = ko_opt_run_totals(run);
  json_t *sum = json_object();
  json_object_set_new(sum, "problem", json_string(p->path));
  json_object_set_new(sum, "name", json_string(p->name));
  json_object_set_new(sum, "inputs_sha256", json_string(p->inputs_hash));
  json_object_set_new(sum, "database", json_string(db_path));
  json_object_set_new(sum, "run_id", json_integer(run_id));
  json_object_set_new(sum, "resumed", json_boolean(resumed));
  json_object_set_new(sum, "objective_name", json_string(p->objectives[0].name));
  json_object_set_new(sum, "sense", json_string(p->objectives[0].sense > 0 ? "min" : "max"));
  json_object_set_new(sum, "algorithm", json_string(ko_opt_algorithm_name(p->alg.algorithm)));
  json_object_set_new(sum, "seed", json_integer((json_int_t)p->alg.seed));
  json_object_set_new(sum, "maxeval", json_integer(p->alg.maxeval));
  json_object_set_new(sum, "evaluations", json_integer(t.evals));
  json_object_set_new(sum, "cached", json_integer(t.cached));
  json_object_set_new(sum, "feasible", json_integer(t.feasible));
  json_object_set_new(sum, "failed", json_integer(t.failed));
  json_object_set_new(sum, "interrupted", json_boolean(ko_opt_run_interrupted(run)));
  json_t *subs = json_array();
  json_object_set_new(sum, "time_limit_reached", json_boolean(ko_opt_run_time_up(run)));
  json_object_set_new(sum, "starts", json_integer(p->n_starts));
  for (size_t task = 0; task < ko_opt_run_n_tasks(run); task++) {
    const ko_opt_result *r = ko_opt_run_result(run, task);
    if (!r) continue;
    json_t *o = json_object();
    char l[512];
    ko_problem_sub_label(p, r->sub, l, sizeof l);
    json_object_set_new(o, "task", json_integer((json_int_t)task));
    json_object_set_new(o, "sub", json_integer((json_int_t)r->sub));
    json_object_set_new(o, "start", json_integer((json_int_t)r->start));
    json_object_set_new(o, "label", json_string(l));
    json_object_set_new(o, "nlopt_code", json_integer(r->nlopt_code));
    json_object_set_new(o, "nlopt_result", json_string(ko_opt_result_name(r->nlopt_code)));
    json_object_set_new(o, "nlopt_meaning", json_string(ko_opt_result_text(r->nlopt_code)));
    json_object_set_new(o, "algorithm_used", json_string(ko_opt_algorithm_name(r->algorithm_used)));
    json_object_set_new(o, "evaluations", json_integer(r->n_evals));
    json_object_set_new(o, "feasible", json_integer(r->n_feasible));
    json_object_set_new(o, "failed", json_integer(r->n_failed));
    json_object_set_new(o, "best", r->best.valid ? point_json(p, ev, &r->best) : json_null());
    json_object_set_new(o, "snapped", r->have_snapped ? point_json(p, ev, &r->snapped)
                                                      : json_null());
    if (r->have_snapped) json_object_set_new(o, "snapped_feasible", json_boolean(r->snapped.valid));
    json_array_append_new(subs, o);
  }
  json_object_set_new(sum, "subproblems", subs);
  if (best) {
    json_t *b = point_json(p, ev, best);
    json_object_set_new(b, "task", json_integer((json_int_t)best_task));
    json_object_set_new(b, "sub", json_integer((json_int_t)ko_opt_run_result(run, best_task)->sub));
    json_object_set_new(b, "start", json_integer((json_int_t)ko_opt_run_result(run, best_task)->start));
    json_object_set_new(b, "label", json_string(label));
    json_object_set_new(b, "snapped", json_boolean(best == &ko_opt_run_result(run, best_task)->snapped));
    json_object_set_new(sum, "best", b);
    /* the design bit for bit, for comparisons */
    json_t *hex = json_array();
    for (size_t i = 0; i < p->n_vars; i++) {
      char h[32];
      snprintf(h, sizeof h, "%a", best->x[i]);
      json_array_append_new(hex, json_string(h));
    }
    json_object_set_new(sum, "best_x_hex", hex);
  } else {
    json_object_set_new(sum, "best", json_null());
  }
  return sum;
}

/* Adds the start design (sub-problem 0, first evaluation: the variables'
 * start values, usually the base frame) to sum for comparison, and says on
 * stderr how the best compares with it unless quiet. */
static ko_status add_start_design(json_t *sum, ko_rundb *db, long long run_id,
                                  const ko_problem *p, const ko_opt_point *best, int quiet,
                                  ko_ctx *ctx) {
  ko_run_history h;
  if (ko_rundb_load_history(db, run_id, &h, ctx)) return ctx->status;
  int sense = p->objectives[0].sense;
  if (h.n && h.sub[0] == 0 && isfinite(h.objective[0])) {
    json_object_set_new(sum, "start_objective", json_real(h.objective[0]));
    json_object_set_new(sum, "start_feasible", json_boolean(h.feasible[0]));
    if (best) {
      json_object_set_new(sum, "improvement", json_real(sense * (h.objective[0] - best->objective)));
      if (!quiet)
        fprintf(stderr, "[optimize] start design %s %.10g, best %.10g: %s by %.4g (%.3g %%)\n",
                p->objectives[0].name, h.objective[0], best->objective,
                sense * (h.objective[0] - best->objective) >= 0 ? "better" : "worse",
                fabs(h.objective[0] - best->objective),
                100 * fabs(h.objective[0] - best->objective) / fmax(fabs(h.objective[0]), 1e-300));
    }
  }
  ko_run_history_free(&h);
  return KO_OK;
}

/* The three-line result on stdout. */
static void print_result(const ko_problem *p, const ko_opt_run *run, const ko_opt_point *best,
                         size_t best_task, const char *label, const char *out_dir,
                         const char *db_path, int report) {
  ko_opt_totals t = ko_opt_run_totals(run);
  size_t n_done = ko_opt_run_n_done(run);
  const ko_opt_result *last = n_done ? ko_opt_run_result(run, n_done - 1) : NULL;
  if (best) {
    char design[1024];
    fmt_design(p, best->x, design, sizeof design);
    printf("best %s %.10g  [%s]  sub-problem %s%s\n", p->objectives[0].name,
           best->objective, design, label,
           best == &ko_opt_run_result(run, best_task)->snapped ? " (snapped to the catalogue)"
                                                              : "");
  } else {
    printf("no feasible design found\n");
  }
  printf("%lld evaluations (%lld from the database, %lld feasible, %lld failed); %s\n", t.evals,
         t.cached, t.feasible, t.failed,
         last ? ko_opt_result_text(last->nlopt_code) : "");
  printf("wrote %s/best.yaml, summary.json, convergence.png%s; database %s\n", out_dir,
         report ? ", report.html" : "", db_path);
}

/* The tasks of p (sub-problems x starts) on `threads` threads, with Ctrl-C
 * and SIGTERM (ko_cli_catch_stop) and the time limit (time_limit_s > 0)
 * stopping them cleanly, and live progress on stderr unless quiet. */
static ko_status run_subproblems(ko_opt_run *run, const ko_problem *p, long threads,
                                 double time_limit_s, int quiet, ko_ctx *ctx) {
  ko_cli_saved_signals saved;
  ko_cli_catch_stop(&saved);
  int tty = ko_cli_is_tty();
  progress_state ps = {p, tty, quiet, ko_seconds(),
                       (long long)ko_opt_run_n_tasks(run) * p->alg.maxeval, 0};
  ko_opt_run_set_stop(run, &ko_cli_stop_flag);
  ko_opt_run_set_threads(run, (int)threads, ko_problem_evaluator_create);
  ko_opt_run_set_time_limit(run, time_limit_s);
  ko_opt_run_set_progress(run, on_progress, &ps, tty ? 0.2 : 5.0);
  ko_status s = ko_opt_run_optimize(run, ctx);
  ko_cli_release_stop(&saved);
  /* ps lives on this frame: a later replay of the run (gather_ranks) must
   * not report to it */
  ko_opt_run_set_progress(run, NULL, NULL, 0);
  if (ps.printed && tty) fprintf(stderr, "\n");
  return s;
}

/* This rank's run row: rank 0 in db_path (where the run is resumed), rank
 * r > 0 in its own database (ko_rundb_rank_path), first filled with what
 * db_path holds so that a resumed run replays there too. */
static ko_status open_rank_run(const ko_problem *p, const ko_evaluator *ev, const char *db_path,
                               int rank, ko_rundb **db, long long *run_id, int *resumed,
                               ko_ctx *ctx) {
  char my[KO_OPT_PATH_MAX + 32];
  if (rank == 0) snprintf(my, sizeof my, "%s", db_path);
  else ko_rundb_rank_path(db_path, rank, my, sizeof my);
  ko_status s = ko_rundb_open(my, db, ctx);
  if (!s && rank != 0) s = ko_rundb_merge_from(*db, db_path, NULL, ctx);
  if (!s) s = ko_rundb_begin_run(*db, p, ev, run_id, resumed, ctx);
  return s;
}

/* Collective over the MPI ranks: mine when it failed, else a failure when
 * another rank's status (reported by that rank) was one, else KO_OK. */
static ko_status ranks_status(ko_status mine, ko_ctx *ctx) {
  long failed[1] = {mine != KO_OK};
  ko_ctx local;
  ko_ctx_init(&local);
  if (ko_mpi_allreduce_sum(failed, 1, &local) && !mine)
    return ko_fail(ctx, local.status, "%s", local.message);
  if (mine || !failed[0]) return mine;
  return ko_fail(ctx, KO_ERR_SOLVER, "another MPI rank failed (its error is reported by it)");
}

/* The tasks of the other ranks into rank 0's run: every rank done (a
 * failure anywhere fails all), rank 0 merges their databases and replays
 * their tasks from it (no evaluation repeated). */
static ko_status gather_ranks(ko_opt_run *run, ko_rundb **db, int rank, int n_ranks,
                              ko_status mine, ko_ctx *ctx) {
  if (rank != 0) ko_rundb_close(db);
  ko_status s = ranks_status(mine, ctx);
  if (s || rank != 0) return s;
  if ((s = ko_rundb_merge_ranks(*db, n_ranks, ctx))) return s;
  ko_opt_run_set_ranks(run, 0, 1, 1);
  return ko_opt_run_optimize(run, ctx);
}

/* A single-objective problem: the run in its database, best.yaml,
 * convergence.png and summary.json in out_dir; returns the exit code.
 * mpi: the tasks distributed over the MPI ranks (ko_opt_run_set_ranks);
 * rank 0 writes the outputs, the others only their own database. */
static int optimize_single(const ko_problem *p, const char *db_path, const char *out_dir,
                           long threads, int mpi, double time_limit_s, int json, int quiet,
                           int report) {
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_evaluator *ev = NULL;
  ko_rundb *db = NULL;
  ko_opt_run *run = NULL;
  json_t *sum = NULL;
  int rc = 0, rank = 0, n_ranks = 1;
  char path[KO_OPT_PATH_MAX + 32];
  ko_cli_run_paths rp;
  if (mpi && ko_mpi_init(&rank, &n_ranks, &ctx)) goto fail;
  if (rank != 0) quiet = 1;
  if (ko_problem_evaluator_create(p, &ev, &ctx) ||
      ko_cli_run_paths_make(p->name, out_dir, db_path, &rp, &ctx))
    goto fail;
  out_dir = rp.out_dir;
  db_path = rp.db_path;
  long long run_id = -1, cached = 0;
  int resumed = 0;
  /* rank 0 makes the run row first; the others then copy its database
   * while rank 0 waits (no reader beside a writer).  From here every
   * failure passes through the ranks' collective calls. */
  ko_status st = rank == 0 ? open_rank_run(p, ev, db_path, 0, &db, &run_id, &resumed, &ctx)
                           : KO_OK;
  if (mpi && (st = ranks_status(st, &ctx))) goto fail;
  if (rank != 0) st = open_rank_run(p, ev, db_path, rank, &db, &run_id, &resumed, &ctx);
  if (mpi && (st = ranks_status(st, &ctx))) goto fail;
  if (!st && resumed) st = ko_rundb_count_evals(db, run_id, &cached, &ctx);
  if (!st && !quiet)
    fprintf(stderr,
            "[optimize] %s: %zu variable(s), %zu sub-problem(s) x %ld start(s), %s, budget %ld "
            "per search, seed %lu, %ld thread(s)%s; %s run %lld of %s\n",
            p->name, p->n_vars, ko_problem_n_subs(p), p->n_starts,
            ko_opt_algorithm_name(p->alg.algorithm), p->alg.maxeval, p->alg.seed,
            threads > 1 ? threads : 1, n_ranks > 1 ? " per MPI rank" : "",
            resumed ? "resuming" : "new", run_id, db_path);
  if (!st && !quiet && n_ranks > 1)
    fprintf(stderr, "[optimize] %d MPI ranks; rank 0's progress shown\n", n_ranks);
  if (!st && !quiet && resumed)
    fprintf(stderr, "[optimize] %lld evaluation(s) in the database are replayed\n", cached);

  if (!st) st = ko_opt_run_create(p, ev, db, run_id, &run, &ctx);
  if (!st) {
    ko_opt_run_set_ranks(run, rank, n_ranks, 0);
    st = run_subproblems(run, p, threads, time_limit_s, quiet, &ctx);
  }
  if (n_ranks > 1) st = gather_ranks(run, &db, rank, n_ranks, st, &ctx);
  if (st) goto fail;
  if (rank != 0) goto out;
  size_t best_task = 0;
  const ko_opt_point *best = ko_opt_run_best(run, &best_task);
  size_t best_sub = best ? ko_opt_run_result(run, best_task)->sub : 0;
  char label[512] = "";
  if (best) {
    ko_problem_task_label(p, best_task, label, sizeof label);
    snprintf(path, sizeof path, "%s/best.yaml", out_dir);
    char comment[1200];
    snprintf(comment, sizeof comment, "best design of %s (%s = %.10g), sub-problem %s",
             p->name, p->objectives[0].name, best->objective, label);
    if (ko_kart_write_design(path, p, best_sub, best->x, comment, &ctx)) goto fail;
  }
  snprintf(path, sizeof path, "%s/convergence.png", out_dir);
  if (write_plot(path, db, run_id, p, &ctx)) goto fail;
  snprintf(path, sizeof path, "%s/report.html", out_dir);
  if (report && ko_kart_report_write(db_path, run_id, path, &ctx)) goto fail;

  sum = summary_json(p, ev, run, db_path, run_id, resumed, best, best_task, label);
  json_object_set_new(sum, "mpi_ranks", json_integer(n_ranks));
  if (add_start_design(sum, db, run_id, p, best, json || quiet, &ctx)) goto fail;
  json_object_set_new(sum, "out_dir", json_string(out_dir));
  snprintf(path, sizeof path, "%s/summary.json", out_dir);
  if (ko_io_write_json(path, sum, JSON_INDENT(2) | JSON_REAL_PRECISION(17), &ctx)) goto fail;
  if (json) {
    rc = ko_cli_print_json(sum);
    sum = NULL;
  } else {
    print_result(p, run, best, best_task, label, out_dir, db_path, report);
  }
  if (ko_opt_run_time_up(run)) {
    fprintf(stderr, "kartopt optimize: stopped by the time limit (%g s); run the same "
                    "command again to resume\n", time_limit_s);
    rc = rc ? rc : KO_CLI_EXIT_TIME_LIMIT;
  } else if (ko_opt_run_interrupted(run)) {
    fprintf(stderr, "kartopt optimize: interrupted; run the same command again to resume\n");
    rc = rc ? rc : ko_status_exit_code(KO_ERR_INTERRUPTED);
  } else if (!best) {
    fprintf(stderr, "kartopt optimize: no feasible design was found\n");
    rc = rc ? rc : ko_status_exit_code(KO_ERR_INFEASIBLE);
  }
  goto out;
fail:
  rc = ko_cli_fail("optimize", &ctx);
out:
  json_decref(sum);
  ko_opt_run_destroy(&run);
  ko_rundb_close(&db);
  ko_evaluator_destroy(&ev);
  if (mpi) ko_mpi_finalize();
  return rc;
}

int ko_cmd_optimize(int argc, char **argv) {
  const char *db_path = NULL, *out_dir = NULL, *time_limit = NULL;
  long maxeval = -1, seed = -1, points = 0, threads = 0, subproblem = -1;
  int json = 0, quiet = 0, mpi = 0, no_report = 0;
  const ko_cli_option opts[] = {
      {.name = "db", .kind = KO_CLI_STRING, .target = &db_path, .arg = "FILE",
       .help = "run database (default DIR/run.sqlite)"},
      {.name = "out", .kind = KO_CLI_STRING, .target = &out_dir, .arg = "DIR",
       .help = "output folder (default results/NAME)"},
      {.name = "maxeval", .kind = KO_CLI_LONG, .target = &maxeval, .arg = "N",
       .help = "evaluation budget per sub-problem (overrides the file)",
       .min = 1, .max = 100000000, .need = "a positive integer"},
      {.name = "seed", .kind = KO_CLI_LONG, .target = &seed, .arg = "N",
       .help = "random seed (overrides the file)",
       .min = 0, .max = 2147483647.0, .need = "a non-negative integer"},
      {.name = "time-limit", .kind = KO_CLI_STRING, .target = &time_limit, .arg = "T",
       .help = "stop cleanly after T (90s, 30m, 8h; overrides the file's\n"
               "time_limit), exit code 3",
       .need = "a duration"},
      KO_CLI_OPT_JSON(&json),
      {.name = "quiet", .kind = KO_CLI_FLAG, .target = &quiet, .help = "no progress output"},
      {.name = "no-report", .kind = KO_CLI_FLAG, .target = &no_report,
       .help = "do not write DIR/report.html (kartopt report)"},
      KO_CLI_OPT_POINTS(&points),
      KO_CLI_OPT_THREADS(&threads),
      KO_CLI_OPT_MPI(&mpi),
      KO_CLI_OPT_SUBPROBLEM(&subproblem),
  };
  const ko_cli_arg args[] = {{"PROBLEM", "problem file (docs/problem-format.md)"}};
  const ko_cli_command cmd = {
      .name = "optimize", .summary = ko_cmd_optimize_summary,
      .text = "Optimises the frame of a problem file with NLopt.  Every evaluation goes\n"
              "to a SQLite run database; running the same problem again against that\n"
              "database resumes it (cached evaluations are replayed).  Ctrl-C or SIGTERM\n"
              "(Slurm's warning before it kills a job) stops cleanly: the evaluation in\n"
              "flight is finished and committed, the outputs written with the best design\n"
              "so far.  Writes DIR/best.yaml (a frame file), DIR/summary.json,\n"
              "DIR/convergence.png and DIR/report.html (kartopt report; not with\n"
              "--no-report).  A problem with multistart: {starts: K} runs K local\n"
              "searches per sub-problem from space-filling starts; --threads N runs them\n"
              "in parallel with the same result as one thread, bit for bit, and --mpi\n"
              "(under mpirun) spreads them over the ranks, all evaluations merged into\n"
              "the one database, with the same result again.\n\n"
              "A problem with 2 or 3 objectives runs the epsilon-constraint sweep\n"
              "(docs/optimisation.md, docs/cluster.md) and writes DIR/pareto.csv,\n"
              "pareto.json, pareto.png, DIR/designs/ and DIR/report.html of the front\n"
              "(not with --no-report or --subproblem) instead; --points and\n"
              "--subproblem are for such a sweep.\n\n"
              "Exit codes: 0 done; 1 stopped by Ctrl-C or SIGTERM (resumable), no\n"
              "feasible design, or an analysis failure; 2 bad input or usage; 3 stopped\n"
              "by the time limit (resumable).\n",
      .args = args, .n_args = 1, .min_pos = 1, .max_pos = 1,
      .missing_pos = "no problem file given", .extra_pos = "one problem file only",
      .opts = opts, .n_opts = KO_CLI_COUNT(opts)};
  const char *problem_path;
  size_t n_pos;
  int go = ko_cli_parse(&cmd, argc, argv, &problem_path, &n_pos);
  if (go != KO_CLI_GO) return go;
  if (mpi && !ko_mpi_available()) return ko_cli_usage(&cmd, "%s", ko_cli_no_mpi);
  if (mpi && subproblem >= 0)
    return ko_cli_usage(&cmd, "--mpi and --subproblem exclude each other");
  double time_limit_s = 0;
  if (time_limit && ko_io_parse_duration(time_limit, &time_limit_s))
    return ko_cli_usage(&cmd, "--time-limit needs a duration (90s, 30m, 8h), not '%s'",
                        time_limit);

  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_problem *p = NULL;
  int rc;
  if (ko_kart_read_problem(problem_path, &p, &ctx)) return ko_cli_fail("optimize", &ctx);
  if (maxeval > 0) p->alg.maxeval = maxeval;
  if (seed >= 0) p->alg.seed = (unsigned long)seed;
  if (p->n_objectives >= 2 && time_limit) {
    rc = ko_cli_usage(&cmd, "--time-limit is for a single-objective run (this problem has %zu "
                            "objectives)", p->n_objectives);
  } else if (p->n_objectives >= 2) {
    ko_cli_sweep_args sw = {db_path, out_dir, points, threads, mpi, subproblem, json, quiet,
                            NULL, 0, "optimize", !no_report};
    rc = ko_cli_pareto_sweep(p, &sw);
  } else if (points > 0 || subproblem >= 0) {
    ko_fail_at(&ctx, KO_ERR_USAGE, p->path, p->objectives[0].where.line,
               p->objectives[0].where.column, "objective",
               "--points and --subproblem are for a problem with 2 or 3 "
               "objectives (a Pareto sweep); this one has one (use --threads or --mpi)");
    rc = ko_cli_fail("optimize", &ctx);
  } else {
    if (!time_limit) time_limit_s = p->time_limit_s;
    rc = optimize_single(p, db_path, out_dir, threads, mpi, time_limit_s, json, quiet,
                         !no_report);
  }
  ko_problem_destroy(&p);
  return rc;
}
