/* Mode shapes for ParaView: a legacy VTK ASCII POLYDATA file with the frame
 * (nodes as points, beam elements as lines) and one point vector field per
 * mode.  Coordinates in metres (SI, as ParaView takes them); each shape
 * scaled so that its largest nodal translation is 1 (a shape, unitless). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "io/io.h"

ko_status ko_vtk_write_modes(const char *path, const ko_frame *f, const ko_modes *m,
                             ko_ctx *ctx) {
  FILE *fp = fopen(path, "w");
  if (!fp)
    return ko_fail_at(ctx, KO_ERR_IO, path, 0, 0, "", "cannot write VTK file: %s",
                      strerror(errno));
  size_t nn = f->n_nodes, ne = 0;
  for (size_t e = 0; e < f->n_elements; e++)
    if (f->groups[f->elements[e].group].present) ne++;
  fprintf(fp, "# vtk DataFile Version 3.0\n");
  fprintf(fp, "kartopt modes of %.64s: %zu rigid-body, %zu elastic\n", f->name, m->n_rigid,
          m->n - m->n_rigid);
  fprintf(fp, "ASCII\nDATASET POLYDATA\n");
  if (m->n > m->n_rigid) { /* field data: frequency of mode_1, mode_2, ... */
    fprintf(fp, "FIELD FieldData 1\nfrequency_Hz 1 %zu double\n", m->n - m->n_rigid);
    for (size_t k = m->n_rigid; k < m->n; k++) fprintf(fp, "%.9g\n", m->f_Hz[k]);
  }
  fprintf(fp, "POINTS %zu double\n", nn);
  for (size_t i = 0; i < nn; i++)
    fprintf(fp, "%.9g %.9g %.9g\n", f->xyz[i][0], f->xyz[i][1], f->xyz[i][2]);
  fprintf(fp, "LINES %zu %zu\n", ne, 3 * ne);
  for (size_t e = 0; e < f->n_elements; e++)
    if (f->groups[f->elements[e].group].present)
      fprintf(fp, "2 %d %d\n", f->elements[e].n1, f->elements[e].n2);
  if (m->n > m->n_rigid) {
    fprintf(fp, "POINT_DATA %zu\n", nn);
    for (size_t k = m->n_rigid; k < m->n; k++) {
      const double *p = m->phi + k * 6 * nn;
      double amax = 0;
      for (size_t i = 0; i < nn; i++)
        amax = fmax(amax, sqrt(p[6 * i] * p[6 * i] + p[6 * i + 1] * p[6 * i + 1] +
                               p[6 * i + 2] * p[6 * i + 2]));
      double s = amax > 0 ? 1 / amax : 0;
      fprintf(fp, "VECTORS mode_%zu double\n", k - m->n_rigid + 1);
      for (size_t i = 0; i < nn; i++)
        fprintf(fp, "%.6e %.6e %.6e\n", s * p[6 * i], s * p[6 * i + 1], s * p[6 * i + 2]);
    }
  }
  int bad = ferror(fp);
  if (fclose(fp) != 0 || bad)
    return ko_fail_at(ctx, KO_ERR_IO, path, 0, 0, "", "error writing VTK file");
  return KO_OK;
}
