/* Mode shapes for ParaView, through the project's VTK writer
 * (ko_io_write_vtk, src/io/vtk.c): the frame with one point vector field
 * mode_1, mode_2, ... per elastic mode, .vtu (XML) or, for a path ending in
 * ".vtk", legacy ASCII.  Each shape is scaled so that its largest nodal
 * translation is 1 (a shape, unitless); frequencies are in the caller's
 * JSON/text output, not in the file. */
#include <math.h>
#include <stdio.h>

#include "io/io.h"

enum { KO_VTK_MODE_NAME = 32 }; /* "mode_" + up to 20 digits + NUL */

ko_status ko_vtk_write_modes(const char *path, const ko_frame *f, const ko_modes *m,
                             ko_ctx *ctx) {
  size_t nn = f->n_nodes, ne = m->n > m->n_rigid ? m->n - m->n_rigid : 0;
  size_t cap = ne ? ne : 1;
  double *vals = ko_calloc(ctx, 3 * nn * cap, sizeof *vals);
  ko_vtk_field *fl = ko_calloc(ctx, cap, sizeof *fl);
  char (*names)[KO_VTK_MODE_NAME] = ko_calloc(ctx, cap, sizeof *names);
  ko_status st = KO_OK;
  if (!vals || !fl || !names) {
    st = ctx->status;
    goto done;
  }
  for (size_t k = 0; k < ne; k++) {
    const double *p = m->phi + (m->n_rigid + k) * 6 * nn;
    double *v = vals + k * 3 * nn, amax = 0;
    for (size_t i = 0; i < nn; i++)
      amax = fmax(amax, sqrt(p[6 * i] * p[6 * i] + p[6 * i + 1] * p[6 * i + 1] +
                             p[6 * i + 2] * p[6 * i + 2]));
    double s = amax > 0 ? 1 / amax : 0;
    for (size_t i = 0; i < nn; i++)
      for (int d = 0; d < 3; d++) v[3 * i + (size_t)d] = s * p[6 * i + (size_t)d];
    snprintf(names[k], sizeof names[k], "mode_%zu", k + 1);
    fl[k] = (ko_vtk_field){names[k], v, 3, 3};
  }
  ko_vtk_fields fx = {fl, ne, NULL, 0};
  st = ko_io_write_vtk(f, &fx, path, ctx);
done:
  ko_free(vals);
  ko_free(fl);
  ko_free(names);
  return st;
}
