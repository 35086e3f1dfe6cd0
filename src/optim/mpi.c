/* MPI glue for distributed sub-problems (Open MPI): initialisation, a
 * barrier and a sum over ranks.  Built against MPI when CMake finds it
 * (KO_HAVE_MPI); otherwise every call reports that MPI is not available, so
 * `--mpi` is a clear error rather than a missing symbol. */
#include "optim/pareto.h"

#ifdef KO_HAVE_MPI
#include <mpi.h>

#if defined(__SANITIZE_ADDRESS__)
/* Open MPI's components (loaded with dlopen and unloaded at MPI_Finalize)
 * keep allocations for the life of the process; LeakSanitizer would report
 * them, from frames it can no longer name, in every MPI program.  The MPI
 * calls below run with leak tracking off: only Open MPI's own allocations
 * are left out, kartopt's are still checked. */
#include <sanitizer/lsan_interface.h>
#define KO_MPI_CALL(call)                                                      \
  __extension__({                                                              \
    __lsan_disable();                                                          \
    int ko_rc_ = (call);                                                       \
    __lsan_enable();                                                           \
    ko_rc_;                                                                    \
  })
#else
#define KO_MPI_CALL(call) (call)
#endif

int ko_mpi_available(void) { return 1; }

ko_status ko_mpi_init(int *rank, int *size, ko_ctx *ctx) {
  int flag = 0;
  MPI_Initialized(&flag);
  if (!flag) {
    int provided = 0;
    /* the sweep calls MPI only from the main thread, between thread pools */
    if (KO_MPI_CALL(MPI_Init_thread(NULL, NULL, MPI_THREAD_FUNNELED, &provided)) != MPI_SUCCESS)
      return ko_fail(ctx, KO_ERR_SOLVER, "MPI_Init failed");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, rank);
  MPI_Comm_size(MPI_COMM_WORLD, size);
  return KO_OK;
}

void ko_mpi_finalize(void) {
  int init = 0, fin = 0;
  MPI_Initialized(&init);
  MPI_Finalized(&fin);
  if (init && !fin) (void)KO_MPI_CALL(MPI_Finalize());
}

ko_status ko_mpi_barrier(ko_ctx *ctx) {
  if (KO_MPI_CALL(MPI_Barrier(MPI_COMM_WORLD)) != MPI_SUCCESS)
    return ko_fail(ctx, KO_ERR_SOLVER, "MPI_Barrier failed");
  return KO_OK;
}

ko_status ko_mpi_allreduce_sum(long *v, int n, ko_ctx *ctx) {
  if (KO_MPI_CALL(MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_LONG, MPI_SUM, MPI_COMM_WORLD)) !=
      MPI_SUCCESS)
    return ko_fail(ctx, KO_ERR_SOLVER, "MPI_Allreduce failed");
  return KO_OK;
}

#else

static ko_status no_mpi(ko_ctx *ctx) {
  return ko_fail(ctx, KO_ERR_USAGE,
                 "this kartopt was built without MPI (install libopenmpi-dev and re-run cmake)");
}

int ko_mpi_available(void) { return 0; }
ko_status ko_mpi_init(int *rank, int *size, ko_ctx *ctx) {
  *rank = 0;
  *size = 1;
  return no_mpi(ctx);
}
void ko_mpi_finalize(void) {}
ko_status ko_mpi_barrier(ko_ctx *ctx) { return no_mpi(ctx); }
ko_status ko_mpi_allreduce_sum(long *v, int n, ko_ctx *ctx) {
  (void)v;
  (void)n;
  return no_mpi(ctx);
}

#endif
