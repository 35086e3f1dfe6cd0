/* kartopt study PROBLEM: the parameter study of a problem file (DESIGN.md
 * 4; src/kart/study.c): each design variable over its bounds with the
 * others at their start values, or a grid of two, for every presence
 * combination of the switches.  This file parses the options, shows the
 * progress, and prints the spread and the smoothness check of each metric;
 * the study writes its tables, plots and study.json. */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "io/io.h"
#include "kart/kart.h"
#include "optim/optim.h"

const char ko_cmd_study_summary[] =
    "parameter study: each variable over its bounds, or a grid of two";

typedef struct progress_state {
  int tty, quiet, printed;
  double t_start, last;
} progress_state;

static void on_progress(void *user, size_t done, size_t total, size_t cached) {
  progress_state *ps = user;
  if (ps->quiet) return;
  double now = ko_seconds(), elapsed = now - ps->t_start;
  if (!ps->tty && done < total && now - ps->last < 5.0) return;
  if (ps->tty && done < total && now - ps->last < 0.2) return;
  ps->last = now;
  double eta = done > cached ? elapsed / (double)(done - cached) * (double)(total - done) : 0;
  fprintf(stderr, ps->tty ? "\r\033[K" : "[study] ");
  fprintf(stderr, "point %zu/%zu (%zu from the database)  %.1f s  ETA %.0f s", done, total,
          cached, elapsed, eta);
  if (!ps->tty) fprintf(stderr, "\n");
  ps->printed = 1;
  fflush(stderr);
}

/* Index of the variable named name in p, or -1. */
static int find_var(const ko_problem *p, const char *name, size_t len) {
  for (size_t i = 0; i < p->n_vars; i++)
    if (strlen(p->vars[i].name) == len && !strncmp(p->vars[i].name, name, len)) return (int)i;
  return -1;
}

/* The text summary: counts, then a row per metric with its range, spread
 * and smoothness, then the rough curves. */
static void print_summary(const json_t *o, const char *out_dir, const char *db_path) {
  printf("study %s: %lld evaluation(s) of %lld (%lld from the database, %lld failed)%s\n",
         json_string_value(json_object_get(o, "name")),
         (long long)json_integer_value(json_object_get(o, "evaluations")),
         (long long)json_integer_value(json_object_get(o, "planned")),
         (long long)json_integer_value(json_object_get(o, "cached")),
         (long long)json_integer_value(json_object_get(o, "failed")),
         json_is_true(json_object_get(o, "interrupted")) ? ", interrupted" : "");
  printf("%-34s %-9s %14s %14s %14s  %s\n", "metric", "unit", "min", "max", "spread", "smooth");
  const char *name;
  json_t *m;
  json_object_foreach(json_object_get(o, "metrics"), name, m) {
    json_t *lo = json_object_get(m, "min"), *hi = json_object_get(m, "max"),
           *sp = json_object_get(m, "spread");
    printf("%-34s %-9s %14.7g %14.7g %14.7g  %s\n", name,
           json_string_value(json_object_get(m, "unit")), json_is_number(lo) ? json_number_value(lo) : NAN,
           json_is_number(hi) ? json_number_value(hi) : NAN,
           json_is_number(sp) ? json_number_value(sp) : NAN,
           json_is_true(json_object_get(m, "rough")) ? "ROUGH" : "yes");
  }
  size_t i;
  json_t *r;
  json_array_foreach(json_object_get(o, "rough"), i, r)
      printf("rough (a step over %.0f x its neighbours', or an isolated point): %s\n", KO_STUDY_ROUGH_RATIO,
             json_string_value(r));
  printf("wrote %s/study.json, a table (.csv) and a plot (.png) per metric; database %s\n",
         out_dir, db_path);
}

static int run_study(const ko_problem *p, const ko_study_options *so, const char *out_dir,
                     const char *db_path, int json, int quiet) {
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_evaluator *ev = NULL;
  ko_rundb *db = NULL;
  ko_study_result res = {0};
  json_t *o = NULL;
  int rc = 0;
  char name[KO_OPT_NAME_MAX + 8];
  snprintf(name, sizeof name, "%s-study", p->name);
  ko_cli_run_paths rp;
  if (ko_problem_evaluator_create(p, &ev, &ctx) ||
      ko_cli_run_paths_make(name, out_dir, db_path, &rp, &ctx) ||
      ko_rundb_open(rp.db_path, &db, &ctx))
    goto fail;
  ko_study_options opt = *so;
  opt.db = db;
  progress_state ps = {ko_cli_is_tty(), quiet, 0, ko_seconds(), 0};
  opt.progress = on_progress;
  opt.progress_user = &ps;
  opt.stop = &ko_cli_stop_flag;
  if (!quiet) {
    size_t n_subs = ko_problem_n_subs(p);
    if (opt.grid[0] >= 0)
      fprintf(stderr, "[study] %s: grid of %s x %s, %ld x %ld points, %zu sub-problem(s)\n",
              p->name, p->vars[opt.grid[0]].name, p->vars[opt.grid[1]].name, opt.n_axis,
              opt.n_axis, n_subs);
    else
      fprintf(stderr, "[study] %s: %zu variable(s) x %ld points and the start point, %zu "
                      "sub-problem(s); database %s\n",
              p->name, p->n_vars, opt.n_axis, n_subs, rp.db_path);
  }
  ko_cli_saved_signals saved;
  ko_cli_catch_stop(&saved);
  ko_status s = ko_study_run(p, ev, &opt, &res, &ctx);
  ko_cli_release_stop(&saved);
  if (ps.printed && ps.tty) fprintf(stderr, "\n");
  if (s || ko_study_write(rp.out_dir, p, ev, &res, &ctx)) goto fail;
  o = ko_study_json(p, ev, &res);
  json_object_set_new(o, "database", json_string(rp.db_path));
  json_object_set_new(o, "out_dir", json_string(rp.out_dir));
  if (json) {
    rc = ko_cli_print_json(o);
    o = NULL;
  } else {
    print_summary(o, rp.out_dir, rp.db_path);
  }
  if (res.interrupted) {
    fprintf(stderr, "kartopt study: interrupted; run the same command again to resume\n");
    rc = rc ? rc : ko_status_exit_code(KO_ERR_INTERRUPTED);
  }
  goto out;
fail:
  rc = ko_cli_fail("study", &ctx);
out:
  json_decref(o);
  ko_study_result_free(&res);
  ko_rundb_close(&db);
  ko_evaluator_destroy(&ev);
  return rc;
}

int ko_cmd_study(int argc, char **argv) {
  const char *db_path = NULL, *out_dir = NULL, *grid = NULL;
  long points = 0, threads = 1;
  int json = 0, quiet = 0;
  const ko_cli_option opts[] = {
      {.name = "points", .kind = KO_CLI_LONG, .target = &points, .arg = "N",
       .help = "points per variable over its bounds (default: the\n"
               "problem's study.points, else 21)",
       .min = 2, .max = 10000, .need = "an integer 2..10000"},
      {.name = "grid", .kind = KO_CLI_STRING, .target = &grid, .arg = "A,B",
       .help = "a grid of the two variables A and B instead of one at a time"},
      {.name = "threads", .kind = KO_CLI_LONG, .target = &threads, .arg = "N",
       .help = "points in parallel threads (default 1; same results)",
       .min = 1, .max = 256, .need = "an integer 1..256"},
      {.name = "db", .kind = KO_CLI_STRING, .target = &db_path, .arg = "FILE",
       .help = "run database (default DIR/run.sqlite)"},
      {.name = "out", .kind = KO_CLI_STRING, .target = &out_dir, .arg = "DIR",
       .help = "output folder (default results/NAME-study)"},
      KO_CLI_OPT_JSON(&json),
      {.name = "quiet", .kind = KO_CLI_FLAG, .target = &quiet, .help = "no progress output"},
  };
  const ko_cli_arg args[] = {{"PROBLEM", "problem file (docs/problem-format.md)"}};
  const ko_cli_command cmd = {
      .name = "study", .summary = ko_cmd_study_summary,
      .text = "Evaluates the start point of each sub-problem (presence combination of the\n"
              "switches), then each design variable at N evenly spaced points over its\n"
              "bounds with the others at their start values (continuous values, not\n"
              "snapped to the catalogue), or the N x N grid of two variables.  Every\n"
              "evaluation is a row of the run database under a run of its own; the same\n"
              "study run again resumes.  Writes DIR/study.json and per metric DIR/COLUMN.csv\n"
              "and DIR/COLUMN.png, and per variable DIR/var_NAME.png, and prints each\n"
              "metric's spread over the bounds and whether a curve is rough (its largest\n"
              "step over 3 times its neighbours').\n",
      .args = args, .n_args = 1, .min_pos = 1, .max_pos = 1,
      .missing_pos = "no problem file given", .extra_pos = "one problem file only",
      .opts = opts, .n_opts = KO_CLI_COUNT(opts)};
  const char *problem_path;
  size_t n_pos;
  int go = ko_cli_parse(&cmd, argc, argv, &problem_path, &n_pos);
  if (go != KO_CLI_GO) return go;

  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_problem *p = NULL;
  if (ko_kart_read_problem(problem_path, &p, &ctx)) return ko_cli_fail("study", &ctx);
  ko_study_options so = {0};
  so.n_axis = points > 0 ? points : p->study_points > 0 ? p->study_points : 21;
  so.n_threads = (int)threads;
  so.grid[0] = so.grid[1] = -1;
  int rc;
  if (grid) {
    const char *comma = strchr(grid, ',');
    so.grid[0] = comma ? find_var(p, grid, (size_t)(comma - grid)) : -1;
    so.grid[1] = comma ? find_var(p, comma + 1, strlen(comma + 1)) : -1;
    if (so.grid[0] < 0 || so.grid[1] < 0 || so.grid[0] == so.grid[1]) {
      char names[1024] = "";
      for (size_t i = 0; i < p->n_vars; i++) {
        size_t len = strlen(names);
        snprintf(names + len, sizeof names - len, "%s%s", i ? ", " : "", p->vars[i].name);
      }
      ko_problem_destroy(&p);
      return ko_cli_usage(&cmd, "--grid needs two different variables A,B of the problem (%s), "
                                "not '%s'", names, grid);
    }
  } else if (p->study_grid[0][0]) {
    so.grid[0] = find_var(p, p->study_grid[0], strlen(p->study_grid[0]));
    so.grid[1] = find_var(p, p->study_grid[1], strlen(p->study_grid[1]));
  }
  rc = run_study(p, &so, out_dir, db_path, json, quiet);
  ko_problem_destroy(&p);
  return rc;
}
