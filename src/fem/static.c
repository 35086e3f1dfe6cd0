/* Static analysis of a load case: solve, reactions, element stresses and,
 * for a bench (torsion) test, K_T = F b^2 / dy (paper eq. 14). */
#include "fem/fem.h"

#include <math.h>
#include <string.h>

void ko_static_result_destroy(ko_static_result **pr) {
  if (!pr || !*pr) return;
  ko_free((*pr)->u_full);
  ko_free((*pr)->reaction_full);
  ko_free((*pr)->elements);
  ko_free(*pr);
  *pr = NULL;
}

ko_status ko_static_solve(const ko_frame *f, const ko_load_case *lc, ko_static_result **out,
                          ko_ctx *ctx) {
  *out = NULL;
  ko_fem *fem = NULL;
  double *f_full = NULL;
  ko_status st;
  ko_static_result *r = ko_calloc(ctx, 1, sizeof *r);
  if (!r) return KO_ERR_NOMEM;
  size_t nf = 6 * f->n_nodes;
  r->n_nodes = f->n_nodes;
  r->n_elements = f->n_elements;
  r->max_von_mises_element = -1;
  r->u_full = ko_calloc(ctx, nf + 1, sizeof(double));
  r->reaction_full = ko_calloc(ctx, nf + 1, sizeof(double));
  r->elements = ko_calloc(ctx, f->n_elements + 1, sizeof *r->elements);
  f_full = ko_calloc(ctx, nf + 1, sizeof(double));
  if (!r->u_full || !r->reaction_full || !r->elements || !f_full) {
    st = KO_ERR_NOMEM;
    goto fail;
  }
  for (size_t k = 0; k < lc->n_loads; k++) {
    const ko_load *ld = &lc->loads[k];
    if (ld->node < 0 || (size_t)ld->node >= f->n_nodes) {
      st = ko_fail(ctx, KO_ERR_INPUT, "load case '%s': load on a missing node %d", lc->name,
                   ld->node);
      goto fail;
    }
    for (int d = 0; d < 6; d++) {
      if (!isfinite(ld->f[d])) {
        st = ko_fail(ctx, KO_ERR_INPUT, "load case '%s': non-finite load", lc->name);
        goto fail;
      }
      f_full[6 * (size_t)ld->node + (size_t)d] += ld->f[d];
    }
    for (int d = 0; d < 3; d++) r->load_sum_N[d] += ld->f[d];
  }
  ko_fem_options opt = {.supports = lc->supports, .n_supports = lc->n_supports, .bare = lc->bare};
  st = ko_fem_create(f, &opt, &fem, ctx);
  if (!st) st = ko_fem_assemble(fem, f, ctx);
  for (size_t k = 0; !st && k < lc->n_loads; k++)
    for (int d = 0; d < 6; d++) {
      size_t i = 6 * (size_t)lc->loads[k].node + (size_t)d;
      if (lc->loads[k].f[d] != 0.0 && !ko_fem_dof_in_model(fem, i)) {
        static const char *const dn[6] = {"tx", "ty", "tz", "rx", "ry", "rz"};
        const char *pn = "";
        for (size_t q = 0; q < f->n_points; q++)
          if (f->points[q].node == lc->loads[k].node) { pn = f->points[q].name; break; }
        st = ko_fail(ctx, KO_ERR_INPUT,
                     "load case '%s': a load on node %d%s%s%s, DOF %s, which no present "
                     "element or link carries",
                     lc->name, lc->loads[k].node, pn[0] ? " (point '" : "", pn,
                     pn[0] ? "')" : "", dn[d]);
        break;
      }
    }
  if (!st) st = ko_fem_factor(fem, ctx);
  if (!st) st = ko_fem_solve(fem, f_full, r->u_full, ctx);
  if (!st) st = ko_fem_reactions(fem, f, r->u_full, f_full, r->reaction_full, ctx);
  if (st) goto fail;
  r->n_free = ko_fem_n_free(fem);
  for (size_t n = 0; n < f->n_nodes; n++)
    for (int d = 0; d < 3; d++) r->reaction_sum_N[d] += r->reaction_full[6 * n + (size_t)d];
  for (size_t e = 0; e < f->n_elements; e++) {
    st = ko_element_forces_compute(f, e, r->u_full, &r->elements[e], ctx);
    if (st) goto fail;
    for (int end = 0; end < 2; end++)
      if (r->elements[e].von_mises_Pa[end] > r->max_von_mises_Pa) {
        r->max_von_mises_Pa = r->elements[e].von_mises_Pa[end];
        r->max_von_mises_element = (long)e;
      }
  }
  if (lc->torsion_node >= 0 && lc->lever_arm_m > 0) {
    if ((size_t)lc->torsion_node >= f->n_nodes) {
      st = ko_fail(ctx, KO_ERR_INPUT, "load case '%s': torsion node %d is missing", lc->name,
                   lc->torsion_node);
      goto fail;
    }
    size_t iz = 6 * (size_t)lc->torsion_node + 2;
    r->torsion_load_N = fabs(f_full[iz]);
    r->torsion_dz_m = fabs(r->u_full[iz]);
    if (!(r->torsion_load_N > 0) || !(r->torsion_dz_m > 0)) {
      st = ko_fail(ctx, KO_ERR_INPUT,
                   "load case '%s': the torsion node carries no vertical load or does not move",
                   lc->name);
      goto fail;
    }
    /* K_T = F b^2 / dy in N m/rad, then N mm/deg (x 1000 mm/m x pi/180 rad/deg). */
    double b = lc->lever_arm_m;
    r->torsional_stiffness_Nmm_per_deg =
        r->torsion_load_N * b * b / r->torsion_dz_m / KO_MM * KO_DEG;
  }
  ko_fem_destroy(&fem);
  ko_free(f_full);
  *out = r;
  return KO_OK;
fail:
  ko_fem_destroy(&fem);
  ko_free(f_full);
  ko_static_result_destroy(&r);
  return st;
}
