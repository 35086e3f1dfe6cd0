/* kartopt: the command table (generated from src/cli/cmd_*.c, sorted) and
 * the dispatcher, in the manner of git.c. */
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "commands.h"

/* OpenBLAS (cblas.h declares it only in some versions). */
void openblas_set_num_threads(int num_threads);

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
  /* Every command runs OpenBLAS on one thread (docs/architecture.md,
   * "Start-up"): a frame's supernodes are small, so a second thread makes no
   * factorisation faster (2 threads no faster at 30 063 DOFs), one thread
   * keeps the factorisations bit-reproducible run to run (a resumed
   * optimisation replays them bitwise; parallel workers must not start N x N
   * BLAS threads), and OpenBLAS's idle worker, once a call has woken it,
   * spins on sched_yield for the rest of a short process (0 to 19 ms of CPU
   * for `static` of the reference kart, with the same displacements). */
  openblas_set_num_threads(1);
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
