/* kartopt optim/pareto: non-dominated archive, hypervolume, the thread pool
 * for independent sub-problems and the MPI split of those sub-problems.
 *
 * Convention: every objective vector handed to this module is to be
 * MINIMISED.  A maximised objective (inner-rear lift, peak lateral
 * acceleration) is sign-flipped by the caller (ko_pareto_sense_apply) before
 * it enters the archive or the hypervolume, and flipped back for display.
 *
 * Nothing here prints, exits or keeps global state (the one process-wide
 * setting, the BLAS thread count, is made by ko_parallel_run on request and
 * documented there). */
#ifndef KO_OPTIM_PARETO_H
#define KO_OPTIM_PARETO_H

#include <stddef.h>

#include "core/core.h"

enum { KO_PARETO_MAX_OBJ = 3 };

/* ===== Dominance ========================================================== */

/* a weakly dominates b (minimisation): a_j <= b_j + tol_j for every j, where
 * tol_j = atol + rtol * max(|a_j|, |b_j|).  With rtol = atol = 0 this is the
 * textbook a <= b componentwise. */
int ko_pareto_weakly_dominates(const double *a, const double *b, int m, double rtol,
                               double atol);
/* a dominates b: a weakly dominates b (exactly) and a_j < b_j for some j. */
int ko_pareto_dominates(const double *a, const double *b, int m);

/* Filters n points f[i*m + j] (m = 2 or 3 objectives, minimised) down to the
 * non-dominated set with weakly dominated points removed: point i is dropped
 * when another point k weakly dominates it (within the tolerance above) and
 * either k strictly dominates i or k < i (so of a group of equal points the
 * first one stays).  Points with a non-finite coordinate are dropped.
 * Writes the kept indices, in increasing order, to keep[] (capacity n) and
 * their count to *n_keep.  O(n log n) for m = 2, O(n^2) for m = 3. */
ko_status ko_pareto_filter(const double *f, size_t n, int m, double rtol, double atol,
                           size_t *keep, size_t *n_keep, ko_ctx *ctx);

/* ===== Archive ============================================================ */

/* An incremental non-dominated archive: each inserted point carries an id
 * (the evaluation's sequence number in the run database, say).  A point that
 * is weakly dominated by an archived one is rejected; one that enters evicts
 * every archived point it weakly dominates.  The archive therefore always
 * equals ko_pareto_filter of everything inserted (with the earlier of two
 * equal points kept), whatever the insertion order, up to ties. */
typedef struct ko_pareto_archive ko_pareto_archive;

ko_status ko_pareto_archive_create(int m, double rtol, double atol,
                                   ko_pareto_archive **out, ko_ctx *ctx);
void ko_pareto_archive_destroy(ko_pareto_archive **a);
/* Offers point f[m] with id.  *accepted (may be NULL) is 1 when it entered. */
ko_status ko_pareto_archive_insert(ko_pareto_archive *a, const double *f, long id,
                                   int *accepted, ko_ctx *ctx);
size_t ko_pareto_archive_size(const ko_pareto_archive *a);
int ko_pareto_archive_dim(const ko_pareto_archive *a);
/* Objectives (m values) and id of archived point i, 0 <= i < size.  The
 * order is by increasing first objective (then second, third, id). */
const double *ko_pareto_archive_point(const ko_pareto_archive *a, size_t i);
long ko_pareto_archive_id(const ko_pareto_archive *a, size_t i);
/* Hypervolume of the archive against ref (see ko_hypervolume). */
ko_status ko_pareto_archive_hypervolume(const ko_pareto_archive *a, const double *ref,
                                        double *hv, ko_ctx *ctx);

/* ===== Hypervolume ======================================================== */

/* Lebesgue measure of the region dominated by the points and dominating the
 * reference point: HV = vol( U_i [f_i, ref] ), minimisation, m = 2 or 3.
 * Points not strictly better than ref in every objective contribute nothing.
 * m = 2: sort by f1 and sweep the staircase (exact, O(n log n)).
 * m = 3: dimension sweep (HSO slicing, While et al. 2006 / Fonseca et al.
 * 2006): sort by f3, insert each point into a 2-D staircase of the points
 * below it and add area(staircase) * (next f3 - this f3) (exact, O(n^2)
 * worst case).  Never NaN: non-finite points are ignored. */
ko_status ko_hypervolume(const double *f, size_t n, int m, const double *ref, double *hv,
                         ko_ctx *ctx);

/* ===== Knee point ========================================================= */

/* Index of the knee of a front: the point with the smallest Euclidean
 * distance to the ideal point after normalising every objective to [0, 1]
 * between its minimum (ideal) and maximum (nadir) over the points given
 * (objectives with zero range are ignored).  *knee = (size_t)-1 when n = 0. */
ko_status ko_pareto_knee(const double *f, size_t n, int m, size_t *knee, ko_ctx *ctx);

/* ===== Thread pool for independent sub-problems ========================== */

/* One sub-problem: runs task `task` on worker `worker` (0..n_threads-1).  It
 * must touch only data of its own task (per-task output slots in user data,
 * its own FEM/CHOLMOD workspace) and report failure through its own ctx. */
typedef ko_status (*ko_parallel_task_fn)(size_t task, int worker, void *user,
                                         ko_ctx *ctx);

typedef struct ko_parallel_options {
  int n_threads;       /* worker threads; <= 0: 1 */
  int set_blas_single; /* 1: openblas_set_num_threads(1) before starting */
  int stop_on_error;   /* 1: no new task starts after a failure */
  volatile int *cancel; /* optional flag polled between tasks (Ctrl-C) */
} ko_parallel_options;

/* Runs tasks 0..n_tasks-1 on a pool of POSIX threads, each worker taking the
 * next unstarted task index.  Deterministic by construction: the caller
 * writes results into per-task slots and merges them in task order, so the
 * outcome does not depend on the thread count or timing.  status[task] (may
 * be NULL) receives each task's status (KO_ERR_INTERRUPTED when it never
 * ran).  The returned status is that of the lowest-numbered failed task,
 * whose message is copied into ctx; KO_OK when all succeeded. */
ko_status ko_parallel_run(size_t n_tasks, ko_parallel_task_fn fn, void *user,
                          const ko_parallel_options *opt, ko_status *status,
                          ko_ctx *ctx);

/* Sub-problem k belongs to rank r of n when k % n == r (round-robin). */
static inline int ko_parallel_owner(size_t k, int n_ranks) {
  return n_ranks > 0 ? (int)(k % (size_t)n_ranks) : 0;
}

#endif
