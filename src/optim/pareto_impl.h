/* Private to src/optim/pareto*.c: the sweep tables and the front loader
 * shared by the sweep (warm starts, live hypervolume) and the export. */
#ifndef KO_OPTIM_PARETO_IMPL_H
#define KO_OPTIM_PARETO_IMPL_H

#include <sqlite3.h>

#include "optim/pareto.h"

/* Tables of the sweep, beside the driver's runs/subproblems/evaluations. */
extern const char ko_pareto_schema[];

/* Reads the front from an open database.  runs (n_runs > 0) restricts to
 * those run ids, sweep_id >= 0 to that sweep's runs; names/senses give the
 * m objectives (metric names).  ideal/nadir (may be NULL) normalise the
 * hypervolume; NULL: the sweep's, else the front's own extents. */
ko_status ko_pareto_front_read(sqlite3 *db, const char *db_path, const long long *runs,
                               size_t n_runs, long long sweep_id,
                               const char names[][64], const int *senses, int m,
                               double constraint_tol, const double *ideal,
                               const double *nadir, ko_pareto_front **out, ko_ctx *ctx);

/* Runs sql on db; a failure is KO_ERR_IO naming the database path and
 * SQLite's message. */
ko_status ko_pareto_db_exec(sqlite3 *db, const char *sql, const char *path, ko_ctx *ctx);

/* Normalised hypervolume of min-form points against ideal/nadir, ref 1.1. */
ko_status ko_pareto_hv_normalised(const double *fmin, size_t n, int m, const double *ideal,
                                  const double *nadir, double *hv, ko_ctx *ctx);

#endif
