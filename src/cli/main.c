/* kartopt: the command table (generated from src/cli/cmd_*.c, sorted) and
 * the dispatcher, in the manner of git.c. */
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "commands.h"

/* OpenBLAS: the thread count of later calls (cblas.h declares it only in
 * some versions), and the stop of its worker threads (the function its own
 * fork handler calls; weak, so that a BLAS without it links and skips it). */
void openblas_set_num_threads(int num_threads);
extern int blas_thread_shutdown_(void) __attribute__((weak));

/* Every command runs OpenBLAS on one thread (docs/architecture.md,
 * "Start-up"): a frame's supernodes are small, so a second thread makes no
 * factorisation faster (none at 30 063 DOFs), and one thread keeps the
 * factorisations bit-reproducible run to run (a resumed optimisation replays
 * them bitwise; parallel workers must not start N x N BLAS threads).  The
 * worker threads that OpenBLAS's constructor started before main are
 * stopped: idle, each spins on sched_yield for about 0.1 s before it sleeps,
 * which took a second core for the whole life of a short command (static of
 * the reference kart: 17 or 36 ms of CPU, as the other core was busy or
 * idle).  static's displacements are bit for bit those of 2 threads. */
static void blas_one_thread(void) {
  openblas_set_num_threads(1);
  if (blas_thread_shutdown_) blas_thread_shutdown_();
}

typedef struct ko_command {
  const char *name;
  int (*run)(int argc, char **argv);
  const char *summary;
} ko_command;

static const ko_command commands[] = {KO_COMMAND_ROWS{NULL, NULL, NULL}};
static const size_t n_commands = sizeof commands / sizeof commands[0] - 1;

static void print_help(FILE *out) {
  fprintf(out,
          "usage: kartopt COMMAND [options]   (kartopt COMMAND --help for each)\n\n"
          "Designs go-kart chassis: beam FEM of the frame, hub compliance by static\n"
          "condensation, a kart cornering with elastic load transfer, NLopt on top.\n\n"
          "commands:\n");
  for (size_t i = 0; i < n_commands; i++)
    fprintf(out, "  %-10s %s\n", commands[i].name, commands[i].summary);
  fprintf(out, "\nexit codes: 0 success, 1 the analysis ran and failed, 2 bad input or usage\n");
}

int main(int argc, char **argv) {
  blas_one_thread();
  if (argc < 2 || !strcmp(argv[1], "help") || !strcmp(argv[1], "--help") ||
      !strcmp(argv[1], "-h")) {
    print_help(argc < 2 ? stderr : stdout);
    return ko_cli_finish(argc < 2 ? 2 : 0);
  }
  if (!strcmp(argv[1], "--version")) {
    printf("kartopt 0.1.0\n");
    return ko_cli_finish(0);
  }
  for (size_t i = 0; i < n_commands; i++)
    if (!strcmp(argv[1], commands[i].name))
      return ko_cli_finish(commands[i].run(argc - 1, argv + 1));
  fprintf(stderr, "kartopt: '%s' is not a command; see 'kartopt help'\n", argv[1]);
  return 2;
}
