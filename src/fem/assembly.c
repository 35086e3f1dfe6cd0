/* The FEM workspace: DOF numbering with rigid and distributing links (RBE2,
 * RBE3) eliminated as constraints (u_full = T u_red), supports and
 * unreached nodes removed, the CHOLMOD sparsity pattern and symbolic analysis
 * built once, numeric (re)assembly through a precomputed value map,
 * factorisation with the mechanism check, and solves.  Equations: docs/fem.md
 * sections 2-4. */
#include "fem/fem.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A block: an element (12 DOFs) or a lumped mass (6 DOFs), with its map
 * from its full DOFs to reduced DOFs (sparse rows of T) and the positions of
 * its reduced pairs in the CSC value array. */
typedef struct blk {
  int kind;          /* 0 element, 1 lumped mass */
  size_t index;      /* element or mass index */
  int nd;            /* 12 or 6 */
  int r;             /* reduced DOFs touched */
  int *red;          /* [r] reduced indices */
  int ent_ptr[13];   /* entries of element DOF i: ent_ptr[i]..ent_ptr[i+1] */
  int *ent_a;        /* local reduced slot 0..r-1 */
  double *ent_c;     /* coefficient */
  long *pos;         /* [r*r] position of (red[a], red[b]) in the upper triangle */
} blk;

struct ko_fem {
  size_t n_nodes, n_full, n_free;
  /* T0 over independent ("primary") DOFs: row i of full DOF i is
   * sum_k t_val[k] u_primary[t_prim[k]], k in [t_ptr[i], t_ptr[i+1]). */
  size_t *t_ptr;
  int *t_prim;
  double *t_val;
  int *fixed;        /* [n_full] 1 if a support fixes this primary DOF */
  int *dependent;    /* [n_full] link index + 1 for a dependent DOF, else 0 */
  long *red_of;      /* [n_full] reduced index of a primary DOF, or -1 */
  int *full_of;      /* [n_free] */
  int *red_active;   /* [n_free] 1 when its node is reached by a present element */
  int *node_active;  /* [n_nodes] */
  blk *blocks;
  size_t n_blocks;
  int mass, lumped, bare; /* bare: also leave out links with body set */
  size_t n_elements, n_masses;
  cholmod_common cm;
  int cm_started;
  cholmod_sparse *K, *M;
  cholmod_factor *L;
  int factored;
  cholmod_dense *X, *Y, *E, *B; /* solve workspaces */
  double t_assemble, t_factor;
  /* names for messages */
  char (*node_name)[KO_NAME_MAX];
};

static const char *dof_name(int d) {
  static const char *n[6] = {"tx", "ty", "tz", "rx", "ry", "rz"};
  return (d >= 0 && d < 6) ? n[d] : "?";
}

size_t ko_fem_n_free(const ko_fem *fem) { return fem->n_free; }
const cholmod_sparse *ko_fem_stiffness(const ko_fem *fem) { return fem->K; }
const cholmod_sparse *ko_fem_mass(const ko_fem *fem) { return fem->M; }
cholmod_common *ko_fem_cholmod(ko_fem *fem) { return &fem->cm; }
size_t ko_fem_free_dof(const ko_fem *fem, size_t i) { return (size_t)fem->full_of[i]; }
long ko_fem_reduced_index(const ko_fem *fem, size_t full_dof) {
  if (full_dof >= fem->n_full || fem->dependent[full_dof]) return -1;
  return fem->red_of[full_dof];
}
int ko_fem_dof_in_model(const ko_fem *fem, size_t full_dof) {
  if (full_dof >= fem->n_full) return 0;
  for (size_t k = fem->t_ptr[full_dof]; k < fem->t_ptr[full_dof + 1]; k++) {
    int p = fem->t_prim[k];
    long r = fem->red_of[p];
    if (fem->fixed[p] || (r >= 0 && fem->red_active[r])) return 1;
  }
  return 0;
}
double ko_fem_assemble_seconds(const ko_fem *fem) { return fem->t_assemble; }
double ko_fem_factor_seconds(const ko_fem *fem) { return fem->t_factor; }

void ko_fem_destroy(ko_fem **pfem) {
  if (!pfem || !*pfem) return;
  ko_fem *fem = *pfem;
  if (fem->blocks)
    for (size_t b = 0; b < fem->n_blocks; b++) {
      ko_free(fem->blocks[b].red);
      ko_free(fem->blocks[b].ent_a);
      ko_free(fem->blocks[b].ent_c);
      ko_free(fem->blocks[b].pos);
    }
  ko_free(fem->blocks);
  if (fem->cm_started) {
    cholmod_free_sparse(&fem->K, &fem->cm);
    cholmod_free_sparse(&fem->M, &fem->cm);
    cholmod_free_factor(&fem->L, &fem->cm);
    cholmod_free_dense(&fem->X, &fem->cm);
    cholmod_free_dense(&fem->Y, &fem->cm);
    cholmod_free_dense(&fem->E, &fem->cm);
    cholmod_free_dense(&fem->B, &fem->cm);
    cholmod_finish(&fem->cm);
  }
  ko_free(fem->t_ptr);
  ko_free(fem->t_prim);
  ko_free(fem->t_val);
  ko_free(fem->fixed);
  ko_free(fem->dependent);
  ko_free(fem->red_of);
  ko_free(fem->full_of);
  ko_free(fem->red_active);
  ko_free(fem->node_active);
  ko_free(fem->node_name);
  ko_free(fem);
  *pfem = NULL;
}

/* ---- constraint rows ------------------------------------------------- */

/* Growable list of (primary, coeff) rows built by memoised recursion. */
typedef struct rowbuf {
  int **prim;
  double **val;
  int *len;
  int *state; /* 0 not built, 1 in progress, 2 built */
} rowbuf;

static ko_status rowbuf_alloc(ko_ctx *ctx, rowbuf *rb, size_t n) {
  rb->prim = ko_calloc(ctx, n + 1, sizeof(int *));
  rb->val = ko_calloc(ctx, n + 1, sizeof(double *));
  rb->len = ko_calloc(ctx, n + 1, sizeof(int));
  rb->state = ko_calloc(ctx, n + 1, sizeof(int));
  return rb->prim && rb->val && rb->len && rb->state ? KO_OK : KO_ERR_NOMEM;
}

static void rowbuf_free(rowbuf *rb, size_t n) {
  for (size_t i = 0; i < n; i++) {
    if (rb->prim) ko_free(rb->prim[i]);
    if (rb->val) ko_free(rb->val[i]);
  }
  ko_free(rb->prim);
  ko_free(rb->val);
  ko_free(rb->len);
  ko_free(rb->state);
  memset(rb, 0, sizeof *rb);
}

static ko_status row_add(ko_ctx *ctx, rowbuf *rb, size_t i, int p, double c) {
  for (int k = 0; k < rb->len[i]; k++)
    if (rb->prim[i][k] == p) {
      rb->val[i][k] += c;
      return KO_OK;
    }
  int n = rb->len[i];
  if (ko_grow(ctx, (void **)&rb->prim[i], (size_t)n, (size_t)n + 1, sizeof(int)) ||
      ko_grow(ctx, (void **)&rb->val[i], (size_t)n, (size_t)n + 1, sizeof(double)))
    return KO_ERR_NOMEM;
  rb->prim[i][n] = p;
  rb->val[i][n] = c;
  rb->len[i] = n + 1;
  return KO_OK;
}

/* Row of full DOF i over the primary DOFs: itself when independent; for a
 * dependent DOF its constraint equation u_i = sum c_j u_j (eq, built by
 * link_equations) with each u_j replaced by its own row, so chains of links
 * resolve to primaries (docs/fem.md 2). */
static ko_status build_row(const ko_fem *fem, const rowbuf *eq, rowbuf *rb, size_t i,
                           ko_ctx *ctx) {
  if (rb->state[i] == 2) return KO_OK;
  if (rb->state[i] == 1)
    return ko_fail(ctx, KO_ERR_INPUT,
                   "links form a loop at node %zu, DOF %s (a node depends on itself)",
                   i / 6, dof_name((int)(i % 6)));
  rb->state[i] = 1;
  if (!fem->dependent[i]) {
    if (row_add(ctx, rb, i, (int)i, 1.0)) return KO_ERR_NOMEM;
    rb->state[i] = 2;
    return KO_OK;
  }
  for (int e = 0; e < eq->len[i]; e++) {
    size_t j = (size_t)eq->prim[i][e];
    ko_status st = build_row(fem, eq, rb, j, ctx);
    if (st) return st;
    for (int q = 0; q < rb->len[j]; q++)
      if (row_add(ctx, rb, i, rb->prim[j][q], eq->val[i][e] * rb->val[j][q]))
        return KO_ERR_NOMEM;
  }
  rb->state[i] = 2;
  return KO_OK;
}

/* Marks full DOF i dependent on link l (an error when another link has it). */
static ko_status tie_dof(const ko_frame *f, ko_fem *fem, size_t i, size_t l, ko_ctx *ctx) {
  if (fem->dependent[i])
    return ko_fail(ctx, KO_ERR_INPUT, "DOF %s of node %zu is tied by two links ('%s' and '%s')",
                   dof_name((int)(i % 6)), i / 6, f->links[fem->dependent[i] - 1].name,
                   f->links[l].name);
  fem->dependent[i] = (int)l + 1;
  return KO_OK;
}

/* Rigid link l (docs/fem.md 2.1): for dependent node d and master m, arm
 * r = x_d - x_m,  u_d = u_m + theta_m x r,  theta_d = theta_m. */
static ko_status rigid_equations(const ko_frame *f, ko_fem *fem, rowbuf *eq, size_t l,
                                 ko_ctx *ctx) {
  const ko_rigid_link *lk = &f->links[l];
  size_t m = (size_t)lk->independent;
  for (size_t j = 0; j < lk->n_dependent; j++)
    for (int k = 0; k < 6; k++) {
      if (!(lk->dofs & (1u << k))) continue;
      size_t d = (size_t)lk->dependent[j], i = 6 * d + (size_t)k;
      ko_status st = tie_dof(f, fem, i, l, ctx);
      if (st) return st;
      double r[3], c[6] = {0};
      ko_vec3_sub(f->xyz[d], f->xyz[m], r);
      c[k] = 1.0;
      if (k == 0) { c[4] = r[2]; c[5] = -r[1]; }
      if (k == 1) { c[5] = r[0]; c[3] = -r[2]; }
      if (k == 2) { c[3] = r[1]; c[4] = -r[0]; }
      for (int q = 0; q < 6; q++)
        if (c[q] != 0.0 && row_add(ctx, eq, i, (int)(6 * m) + q, c[q])) return KO_ERR_NOMEM;
    }
  return KO_OK;
}

/* Distributing link l (docs/fem.md 2.1a), u_ref = G u_att.  Free reference:
 * the reference DOFs are the dependent ones, each a row of G.  A reference
 * held by a support is instead an independent node, and six attachment DOFs
 * (chosen by Gauss-Jordan elimination of [G | I] with complete pivoting among
 * attachment translations no other link or support holds) become dependent:
 * u_m = E u_ref - S u_s, the same six equations solved for other unknowns. */
static ko_status distributing_equations(const ko_frame *f, ko_fem *fem, rowbuf *eq, size_t l,
                                        ko_ctx *ctx) {
  const ko_rigid_link *lk = &f->links[l];
  size_t na = 3 * lk->n_dependent, ref = 6 * (size_t)lk->independent;
  int held = 0;
  for (int k = 0; k < 6; k++) held |= fem->fixed[ref + (size_t)k];
  if (held && lk->dofs != KO_DOF_ALL)
    return ko_fail(ctx, KO_ERR_INPUT,
                   "distributing link '%s': a support holds its reference node, which needs "
                   "all six reference DOFs defined",
                   lk->name);
  size_t ld = na + 6;
  double *A = ko_calloc(ctx, 6 * ld, sizeof *A);
  int *piv = ko_calloc(ctx, na, sizeof *piv);
  if (!A || !piv) {
    ko_free(A);
    ko_free(piv);
    return KO_ERR_NOMEM;
  }
  ko_status st = ko_link_distributing_matrix(f, lk, A, ctx);
  if (!st && held) {
    /* A = [G | I] expanded to leading dimension na + 6, then reduced */
    for (int r = 5; r >= 0; r--) {
      memmove(A + (size_t)r * ld, A + (size_t)r * na, na * sizeof *A);
      memset(A + (size_t)r * ld + na, 0, 6 * sizeof *A);
      A[(size_t)r * ld + na + (size_t)r] = 1.0;
    }
    double gmax = 0;
    for (size_t k = 0; k < 6 * ld; k++) gmax = fmax(gmax, fabs(A[k]));
    int rowcol[6];
    for (int r = 0; !st && r < 6; r++) {
      size_t br = 0, bc = 0;
      double best = 0;
      for (size_t q = (size_t)r; q < 6; q++)
        for (size_t c = 0; c < na; c++) {
          size_t dof = 6 * (size_t)lk->dependent[c / 3] + c % 3;
          if (piv[c] || fem->dependent[dof] || fem->fixed[dof]) continue;
          if (fabs(A[q * ld + c]) > best) {
            best = fabs(A[q * ld + c]);
            br = q;
            bc = c;
          }
        }
      if (!(best > 1e-12 * gmax)) {
        st = ko_fail(ctx, KO_ERR_INPUT,
                     "distributing link '%s': its reference node is held, and its attachment "
                     "points have too few translations not tied by other links or supports "
                     "to carry the six constraints",
                     lk->name);
        break;
      }
      for (size_t c = 0; c < ld; c++) {
        double t = A[(size_t)r * ld + c];
        A[(size_t)r * ld + c] = A[br * ld + c];
        A[br * ld + c] = t;
      }
      double p = A[(size_t)r * ld + bc];
      for (size_t c = 0; c < ld; c++) A[(size_t)r * ld + c] /= p;
      for (size_t q = 0; q < 6; q++) {
        if (q == (size_t)r || A[q * ld + bc] == 0.0) continue;
        double m = A[q * ld + bc];
        for (size_t c = 0; c < ld; c++) A[q * ld + c] -= m * A[(size_t)r * ld + c];
      }
      piv[bc] = 1;
      rowcol[r] = (int)bc;
    }
    for (int r = 0; !st && r < 6; r++) {
      size_t c0 = (size_t)rowcol[r];
      size_t i = 6 * (size_t)lk->dependent[c0 / 3] + c0 % 3;
      st = tie_dof(f, fem, i, l, ctx);
      for (size_t c = 0; !st && c < na; c++) {
        double v = A[(size_t)r * ld + c];
        if (piv[c] || v == 0.0) continue;
        if (row_add(ctx, eq, i, (int)(6 * (size_t)lk->dependent[c / 3] + c % 3), -v))
          st = KO_ERR_NOMEM;
      }
      for (size_t k = 0; !st && k < 6; k++) {
        double v = A[(size_t)r * ld + na + k];
        if (v != 0.0 && row_add(ctx, eq, i, (int)(ref + k), v)) st = KO_ERR_NOMEM;
      }
    }
  } else if (!st) {
    for (size_t k = 0; !st && k < 6; k++) {
      if (!(lk->dofs & (1u << k))) continue;
      st = tie_dof(f, fem, ref + k, l, ctx);
      for (size_t c = 0; !st && c < na; c++) {
        double v = A[k * na + c];
        if (v != 0.0 && row_add(ctx, eq, ref + k, (int)(6 * (size_t)lk->dependent[c / 3] + c % 3), v))
          st = KO_ERR_NOMEM;
      }
    }
  }
  ko_free(A);
  ko_free(piv);
  return st;
}

/* The constraint equations of every link taking part (bare: no body links),
 * rigid links first so that a held distributing link picks its dependent
 * attachment DOFs among those the rigid links leave free. */
static ko_status link_equations(const ko_frame *f, ko_fem *fem, rowbuf *eq, ko_ctx *ctx) {
  for (int pass = 0; pass < 2; pass++)
    for (size_t l = 0; l < f->n_links; l++) {
      const ko_rigid_link *lk = &f->links[l];
      if ((fem->bare && lk->body) || (int)lk->kind != (pass ? KO_LINK_DISTRIBUTING : KO_LINK_RIGID))
        continue;
      ko_status st = pass ? distributing_equations(f, fem, eq, l, ctx)
                          : rigid_equations(f, fem, eq, l, ctx);
      if (st) return st;
    }
  return KO_OK;
}

/* Node activity: touched by a present element, or the independent node of a
 * link with an active dependent (to a fixed point, for chains of links). */
static void compute_activity(const ko_frame *f, int *active, int only_present, int bare) {
  memset(active, 0, f->n_nodes * sizeof *active);
  for (size_t e = 0; e < f->n_elements; e++) {
    const ko_element *el = &f->elements[e];
    if (only_present && !f->groups[el->group].present) continue;
    active[el->n1] = active[el->n2] = 1;
  }
  for (int changed = 1; changed;) {
    changed = 0;
    for (size_t l = 0; l < f->n_links; l++) {
      const ko_rigid_link *lk = &f->links[l];
      if (active[lk->independent] || (bare && lk->body)) continue;
      for (size_t j = 0; j < lk->n_dependent; j++)
        if (active[lk->dependent[j]]) {
          active[lk->independent] = 1;
          changed = 1;
          break;
        }
    }
  }
}

/* K with its upper triangle's sparsity pattern and zero values: the diagonal
 * of every free DOF and every pair (i <= j) of the reduced DOFs of one
 * block, as CHOLMOD triplets of a symmetric (upper) matrix, which
 * cholmod_triplet_to_sparse sorts by column and row and merges (linear in
 * the pairs).  NULL when CHOLMOD is out of memory. */
static cholmod_sparse *upper_pattern(ko_fem *fem) {
  size_t n = fem->n_free, nt = n;
  for (size_t b = 0; b < fem->n_blocks; b++)
    nt += (size_t)fem->blocks[b].r * (size_t)(fem->blocks[b].r + 1) / 2;
  cholmod_triplet *T = cholmod_allocate_triplet(n, n, nt, 1, CHOLMOD_REAL, &fem->cm);
  if (!T) return NULL;
  int *ti = T->i, *tj = T->j;
  double *tx = T->x;
  size_t k = 0;
  for (size_t j = 0; j < n; j++, k++) ti[k] = tj[k] = (int)j;
  for (size_t b = 0; b < fem->n_blocks; b++) {
    const blk *bk = &fem->blocks[b];
    for (int a = 0; a < bk->r; a++)
      for (int c = a; c < bk->r; c++, k++) {
        int i = bk->red[a], j = bk->red[c];
        ti[k] = i < j ? i : j;
        tj[k] = i < j ? j : i;
      }
  }
  memset(tx, 0, nt * sizeof *tx);
  T->nnz = nt;
  cholmod_sparse *K = cholmod_triplet_to_sparse(T, 0, &fem->cm);
  cholmod_free_triplet(&T, &fem->cm);
  return K;
}

static long find_pos(const cholmod_sparse *A, long row, long col) {
  const int *Ap = A->p, *Ai = A->i;
  long lo = Ap[col], hi = Ap[col + 1] - 1;
  while (lo <= hi) {
    long mid = (lo + hi) / 2;
    if (Ai[mid] == row) return mid;
    if (Ai[mid] < row) lo = mid + 1; else hi = mid - 1;
  }
  return -1;
}

static ko_status check_frame(const ko_frame *f, ko_ctx *ctx) {
  for (size_t e = 0; e < f->n_elements; e++) {
    const ko_element *el = &f->elements[e];
    if (el->n1 < 0 || el->n2 < 0 || (size_t)el->n1 >= f->n_nodes ||
        (size_t)el->n2 >= f->n_nodes || el->n1 == el->n2)
      return ko_fail(ctx, KO_ERR_INPUT, "element %zu has bad nodes %d-%d", e, el->n1, el->n2);
    if (el->group < 0 || (size_t)el->group >= f->n_groups)
      return ko_fail(ctx, KO_ERR_INPUT, "element %zu has a bad group %d", e, el->group);
  }
  for (size_t l = 0; l < f->n_links; l++) {
    const ko_rigid_link *lk = &f->links[l];
    if (lk->independent < 0 || (size_t)lk->independent >= f->n_nodes)
      return ko_fail(ctx, KO_ERR_INPUT, "link '%s' has a bad %s node", lk->name,
                     lk->kind == KO_LINK_DISTRIBUTING ? "reference" : "independent");
    if (lk->kind != KO_LINK_RIGID && lk->kind != KO_LINK_DISTRIBUTING)
      return ko_fail(ctx, KO_ERR_INPUT, "link '%s' has an unknown kind %d", lk->name,
                     (int)lk->kind);
    for (size_t j = 0; j < lk->n_dependent; j++)
      if (lk->dependent[j] < 0 || (size_t)lk->dependent[j] >= f->n_nodes ||
          lk->dependent[j] == lk->independent)
        return ko_fail(ctx, KO_ERR_INPUT, "link '%s' has a bad %s node %d", lk->name,
                       lk->kind == KO_LINK_DISTRIBUTING ? "attachment" : "dependent",
                       lk->dependent[j]);
  }
  for (size_t m = 0; m < f->n_masses; m++)
    if (f->masses[m].node < 0 || (size_t)f->masses[m].node >= f->n_nodes)
      return ko_fail(ctx, KO_ERR_INPUT, "lumped mass '%s' has a bad node", f->masses[m].name);
  return KO_OK;
}

/* Builds the block map of one block over full DOFs dofs[nd]. */
static ko_status build_block(ko_fem *fem, blk *b, const int *dofs, int nd, ko_ctx *ctx) {
  int cap = 0;
  for (int i = 0; i < nd; i++) cap += (int)(fem->t_ptr[dofs[i] + 1] - fem->t_ptr[dofs[i]]);
  b->nd = nd;
  b->red = ko_calloc(ctx, (size_t)cap + 1, sizeof(int));
  b->ent_a = ko_calloc(ctx, (size_t)cap + 1, sizeof(int));
  b->ent_c = ko_calloc(ctx, (size_t)cap + 1, sizeof(double));
  if (!b->red || !b->ent_a || !b->ent_c) return KO_ERR_NOMEM;
  int ne = 0;
  b->r = 0;
  for (int i = 0; i < nd; i++) {
    b->ent_ptr[i] = ne;
    for (size_t k = fem->t_ptr[dofs[i]]; k < fem->t_ptr[dofs[i] + 1]; k++) {
      long red = fem->red_of[fem->t_prim[k]];
      if (red < 0) continue; /* fixed or unnumbered: zero */
      int a = 0;
      while (a < b->r && b->red[a] != (int)red) a++;
      if (a == b->r) b->red[b->r++] = (int)red;
      b->ent_a[ne] = a;
      b->ent_c[ne] = fem->t_val[k];
      ne++;
    }
  }
  b->ent_ptr[nd] = ne;
  if (b->r > 72)
    return ko_fail(ctx, KO_ERR_INPUT,
                   "rigid links chained so deeply that one element reaches %d independent "
                   "DOFs (at most 72)",
                   b->r);
  b->pos = ko_calloc(ctx, (size_t)b->r * (size_t)b->r + 1, sizeof(long));
  return b->pos ? KO_OK : KO_ERR_NOMEM;
}

static void block_dofs(const ko_frame *f, const blk *b, int *dofs) {
  if (b->kind == 0) {
    const ko_element *el = &f->elements[b->index];
    for (int d = 0; d < 6; d++) {
      dofs[d] = 6 * el->n1 + d;
      dofs[6 + d] = 6 * el->n2 + d;
    }
  } else {
    for (int d = 0; d < 6; d++) dofs[d] = 6 * f->masses[b->index].node + d;
  }
}

ko_status ko_fem_create(const ko_frame *f, const ko_fem_options *opt, ko_fem **out,
                        ko_ctx *ctx) {
  *out = NULL;
  ko_status st = check_frame(f, ctx);
  if (st) return st;
  ko_fem *fem = ko_calloc(ctx, 1, sizeof *fem);
  if (!fem) return KO_ERR_NOMEM;
  ko_fem_options o = opt ? *opt : (ko_fem_options){0};
  if (o.n_supports && !o.supports) {
    ko_free(fem);
    return ko_fail(ctx, KO_ERR_INTERNAL, "ko_fem_create: n_supports without supports");
  }
  fem->mass = o.mass;
  fem->lumped = o.lumped;
  fem->bare = o.bare;
  fem->n_nodes = f->n_nodes;
  fem->n_full = 6 * f->n_nodes;
  fem->n_elements = f->n_elements;
  fem->n_masses = f->n_masses;
  size_t nf = fem->n_full;
  rowbuf rb = {0}, eq = {0};
  int *numbered = NULL;
  fem->fixed = ko_calloc(ctx, nf + 1, sizeof(int));
  fem->dependent = ko_calloc(ctx, nf + 1, sizeof(int));
  fem->red_of = ko_calloc(ctx, nf + 1, sizeof(long));
  fem->node_active = ko_calloc(ctx, f->n_nodes + 1, sizeof(int));
  fem->node_name = ko_calloc(ctx, f->n_nodes + 1, KO_NAME_MAX);
  numbered = ko_calloc(ctx, f->n_nodes + 1, sizeof(int));
  if (!fem->fixed || !fem->dependent || !fem->red_of || !fem->node_active ||
      !fem->node_name || !numbered || rowbuf_alloc(ctx, &rb, nf) || rowbuf_alloc(ctx, &eq, nf)) {
    st = KO_ERR_NOMEM;
    goto fail;
  }
  for (size_t p = 0; p < f->n_points; p++)
    if (f->points[p].node >= 0 && (size_t)f->points[p].node < f->n_nodes &&
        !fem->node_name[f->points[p].node][0])
      snprintf(fem->node_name[f->points[p].node], KO_NAME_MAX, "%s", f->points[p].name);

  /* supports (before the links: a held distributing reference changes which
   * DOFs its link makes dependent) */
  for (size_t s = 0; s < o.n_supports; s++) {
    const ko_support *sp = &o.supports[s];
    if (sp->node < 0 || (size_t)sp->node >= f->n_nodes) {
      st = ko_fail(ctx, KO_ERR_INPUT, "support on a missing node %d", sp->node);
      goto fail;
    }
    for (int k = 0; k < 6; k++)
      if (sp->dofs & (1u << k)) fem->fixed[6 * (size_t)sp->node + (size_t)k] = 1;
  }
  /* dependent DOFs and their constraint equations */
  st = link_equations(f, fem, &eq, ctx);
  if (st) goto fail;
  for (size_t i = 0; i < nf; i++) {
    if (!fem->fixed[i] || !fem->dependent[i]) continue;
    int node = (int)(i / 6);
    const ko_rigid_link *lk = &f->links[fem->dependent[i] - 1];
    st = ko_fail(ctx, KO_ERR_INPUT,
                 "support on DOF %s of node %d%s%s%s, which %s link '%s' ties to node %d: "
                 "support the independent node instead",
                 dof_name((int)(i % 6)), node, fem->node_name[node][0] ? " (point '" : "",
                 fem->node_name[node], fem->node_name[node][0] ? "')" : "",
                 lk->kind == KO_LINK_DISTRIBUTING ? "distributing" : "rigid", lk->name,
                 lk->independent);
    goto fail;
  }
  /* constraint rows */
  for (size_t i = 0; i < nf; i++) {
    st = build_row(fem, &eq, &rb, i, ctx);
    if (st) goto fail;
  }
  fem->t_ptr = ko_calloc(ctx, nf + 1, sizeof(size_t));
  if (!fem->t_ptr) { st = KO_ERR_NOMEM; goto fail; }
  for (size_t i = 0; i < nf; i++) fem->t_ptr[i + 1] = fem->t_ptr[i] + (size_t)rb.len[i];
  fem->t_prim = ko_calloc(ctx, fem->t_ptr[nf] + 1, sizeof(int));
  fem->t_val = ko_calloc(ctx, fem->t_ptr[nf] + 1, sizeof(double));
  if (!fem->t_prim || !fem->t_val) { st = KO_ERR_NOMEM; goto fail; }
  for (size_t i = 0; i < nf; i++)
    for (int k = 0; k < rb.len[i]; k++) {
      fem->t_prim[fem->t_ptr[i] + (size_t)k] = rb.prim[i][k];
      fem->t_val[fem->t_ptr[i] + (size_t)k] = rb.val[i][k];
    }

  /* numbering: independent, unfixed DOFs of nodes any element (present or
   * not) can reach; presence is applied per assembly (placeholders). */
  compute_activity(f, numbered, 0, fem->bare);
  fem->n_free = 0;
  for (size_t i = 0; i < nf; i++) {
    fem->red_of[i] = -1;
    if (!fem->dependent[i] && !fem->fixed[i] && numbered[i / 6])
      fem->red_of[i] = (long)fem->n_free++;
  }
  if (fem->n_free == 0) {
    st = ko_fail(ctx, KO_ERR_INPUT, "the model has no free degrees of freedom");
    goto fail;
  }
  fem->full_of = ko_calloc(ctx, fem->n_free, sizeof(int));
  fem->red_active = ko_calloc(ctx, fem->n_free, sizeof(int));
  if (!fem->full_of || !fem->red_active) { st = KO_ERR_NOMEM; goto fail; }
  for (size_t i = 0; i < nf; i++)
    if (fem->red_of[i] >= 0) fem->full_of[fem->red_of[i]] = (int)i;

  /* blocks */
  fem->n_blocks = f->n_elements + f->n_masses;
  fem->blocks = ko_calloc(ctx, fem->n_blocks + 1, sizeof(blk));
  if (!fem->blocks) { st = KO_ERR_NOMEM; goto fail; }
  for (size_t b = 0; b < fem->n_blocks; b++) {
    blk *bk = &fem->blocks[b];
    int dofs[12];
    bk->kind = b < f->n_elements ? 0 : 1;
    bk->index = bk->kind ? b - f->n_elements : b;
    block_dofs(f, bk, dofs);
    st = build_block(fem, bk, dofs, bk->kind ? 6 : 12, ctx);
    if (st) goto fail;
  }

  cholmod_start(&fem->cm);
  fem->cm_started = 1;
  fem->cm.print = 0; /* library code never prints */
  fem->cm.error_handler = NULL;
  if (o.factor == KO_FACTOR_SIMPLICIAL) fem->cm.supernodal = CHOLMOD_SIMPLICIAL;
  if (o.factor == KO_FACTOR_SUPERNODAL) fem->cm.supernodal = CHOLMOD_SUPERNODAL;
  fem->K = upper_pattern(fem);
  if (!fem->K) { st = ko_fail(ctx, KO_ERR_NOMEM, "CHOLMOD could not allocate K"); goto fail; }
  for (size_t b = 0; b < fem->n_blocks; b++) {
    blk *bk = &fem->blocks[b];
    for (int a = 0; a < bk->r; a++)
      for (int c = 0; c < bk->r; c++) {
        long i = bk->red[a], j = bk->red[c];
        bk->pos[a * bk->r + c] = i <= j ? find_pos(fem->K, i, j) : find_pos(fem->K, j, i);
      }
  }
  if (fem->mass) {
    fem->M = cholmod_copy_sparse(fem->K, &fem->cm);
    if (!fem->M) { st = ko_fail(ctx, KO_ERR_NOMEM, "CHOLMOD could not allocate M"); goto fail; }
  }
  fem->L = cholmod_analyze(fem->K, &fem->cm);
  if (!fem->L) {
    st = ko_fail(ctx, KO_ERR_SOLVER, "CHOLMOD symbolic analysis failed (status %d)",
                 fem->cm.status);
    goto fail;
  }
  fem->B = cholmod_zeros(fem->n_free, 1, CHOLMOD_REAL, &fem->cm);
  if (!fem->B) { st = ko_fail(ctx, KO_ERR_NOMEM, "CHOLMOD could not allocate"); goto fail; }

  rowbuf_free(&rb, nf);
  rowbuf_free(&eq, nf);
  ko_free(numbered);
  *out = fem;
  return KO_OK;
fail:
  rowbuf_free(&rb, nf);
  rowbuf_free(&eq, nf);
  ko_free(numbered);
  ko_fem_destroy(&fem);
  return st ? st : KO_ERR_INTERNAL;
}

/* Adds T_b^T A T_b of a block into the value array x. */
static void scatter(const ko_fem *fem, const blk *b, const double *A, int ld, double *x) {
  double Kr[72 * 72];
  int r = b->r; /* <= 72, checked in build_block */
  memset(Kr, 0, (size_t)r * (size_t)r * sizeof(double));
  for (int i = 0; i < b->nd; i++)
    for (int ki = b->ent_ptr[i]; ki < b->ent_ptr[i + 1]; ki++) {
      int a = b->ent_a[ki];
      double ci = b->ent_c[ki];
      for (int j = 0; j < b->nd; j++) {
        double aij = A[i * ld + j];
        if (aij == 0.0) continue;
        for (int kj = b->ent_ptr[j]; kj < b->ent_ptr[j + 1]; kj++)
          Kr[a * r + b->ent_a[kj]] += ci * b->ent_c[kj] * aij;
      }
    }
  for (int a = 0; a < r; a++) {
    if (!fem->red_active[b->red[a]]) continue;
    for (int c = 0; c < r; c++) {
      if (b->red[a] > b->red[c] || !fem->red_active[b->red[c]]) continue;
      x[b->pos[a * r + c]] += Kr[a * r + c];
    }
  }
}

ko_status ko_fem_assemble(ko_fem *fem, const ko_frame *f, ko_ctx *ctx) {
  double t0 = ko_seconds();
  if (f->n_nodes != fem->n_nodes || f->n_elements != fem->n_elements ||
      f->n_masses != fem->n_masses)
    return ko_fail(ctx, KO_ERR_INPUT,
                   "the frame's topology (%zu nodes, %zu elements) is not the one the FEM "
                   "workspace was built for (%zu nodes, %zu elements)",
                   f->n_nodes, f->n_elements, fem->n_nodes, fem->n_elements);
  fem->factored = 0;
  compute_activity(f, fem->node_active, 1, fem->bare);
  for (size_t i = 0; i < fem->n_free; i++)
    fem->red_active[i] = fem->node_active[fem->full_of[i] / 6];
  double *kx = fem->K->x, *mx = fem->M ? fem->M->x : NULL;
  size_t nnz = (size_t)((int *)fem->K->p)[fem->n_free];
  memset(kx, 0, nnz * sizeof(double));
  if (mx) memset(mx, 0, nnz * sizeof(double));
  for (size_t b = 0; b < fem->n_blocks; b++) {
    const blk *bk = &fem->blocks[b];
    if (bk->kind == 0) {
      if (!f->groups[f->elements[bk->index].group].present) continue;
      double K[144], M[144];
      ko_status st = ko_element_matrices(f, bk->index, fem->lumped, K, mx ? M : NULL, ctx);
      if (st) return st;
      scatter(fem, bk, K, 12, kx);
      if (mx) scatter(fem, bk, M, 12, mx);
    } else if (mx) {
      const ko_lumped_mass *lm = &f->masses[bk->index];
      if (fem->bare && !lm->bare) continue;
      if (!(lm->m_kg >= 0) || !isfinite(lm->m_kg))
        return ko_fail(ctx, KO_ERR_INPUT, "lumped mass '%s' is negative or not finite",
                       lm->name);
      double Mn[6][6] = {{0}};
      for (int d = 0; d < 3; d++) {
        Mn[d][d] = lm->m_kg;
        Mn[3 + d][3 + d] = lm->I_kg_m2[d];
      }
      scatter(fem, bk, &Mn[0][0], 6, mx);
    }
  }
  /* Placeholders on DOFs of nodes no present element reaches: decoupled, with
   * a unit-scale stiffness and a negligible mass (docs/fem.md 2.3). */
  double ksum = 0, msum = 0;
  size_t nact = 0;
  const int *Ap = fem->K->p, *Ai = fem->K->i;
  for (size_t j = 0; j < fem->n_free; j++) {
    long d = Ap[j + 1] - 1; /* sorted: diagonal last in the upper triangle */
    if ((size_t)Ai[d] != j) return ko_fail(ctx, KO_ERR_INTERNAL, "diagonal missing in K");
    if (fem->red_active[j]) {
      ksum += fabs(kx[d]);
      if (mx) msum += fabs(mx[d]);
      nact++;
    }
  }
  double kph = nact ? ksum / (double)nact : 1.0, mph = nact ? 1e-12 * msum / (double)nact : 0;
  if (!(kph > 0)) kph = 1.0;
  if (!(mph > 0)) mph = 1e-12;
  for (size_t j = 0; j < fem->n_free; j++) {
    if (fem->red_active[j]) continue;
    long d = Ap[j + 1] - 1;
    kx[d] = kph;
    if (mx) mx[d] = mph;
  }
  for (size_t k = 0; k < nnz; k++)
    if (!isfinite(kx[k]) || (mx && !isfinite(mx[k])))
      return ko_fail(ctx, KO_ERR_NUMERIC, "non-finite entry in the assembled matrices");
  fem->t_assemble = ko_seconds() - t0;
  return KO_OK;
}

/* Pivot of permuted column j of the factor: D(j,j) for LDL', L(j,j)^2 for LL'. */
static double pivot(const cholmod_factor *L, size_t j) {
  const double *x = L->x;
  if (L->is_super) {
    const int *super = L->super, *pi = L->pi, *px = L->px;
    /* find supernode s containing column j (binary search on super) */
    size_t lo = 0, hi = L->nsuper;
    while (hi - lo > 1) {
      size_t mid = (lo + hi) / 2;
      if ((size_t)super[mid] <= j) lo = mid; else hi = mid;
    }
    size_t k1 = (size_t)super[lo], nsrow = (size_t)(pi[lo + 1] - pi[lo]);
    double v = x[px[lo] + (j - k1) * nsrow + (j - k1)];
    return v * v;
  }
  const int *Lp = L->p;
  double v = x[Lp[j]];
  return L->is_ll ? v * v : v;
}

static ko_status mechanism(ko_fem *fem, size_t red, const char *why, ko_ctx *ctx) {
  int full = fem->full_of[red];
  int node = full / 6, d = full % 6;
  const char *nm = fem->node_name[node];
  if (nm[0])
    return ko_fail(ctx, KO_ERR_MECHANISM, "the frame is a mechanism at node %d (point '%s'), DOF %s%s",
                   node, nm, dof_name(d), why);
  return ko_fail(ctx, KO_ERR_MECHANISM, "the frame is a mechanism at node %d, DOF %s%s", node,
                 dof_name(d), why);
}

ko_status ko_fem_factor(ko_fem *fem, ko_ctx *ctx) {
  double t0 = ko_seconds();
  fem->factored = 0;
  int ok = cholmod_factorize(fem->K, fem->L, &fem->cm);
  const int *perm = fem->L->Perm;
  if (fem->cm.status == CHOLMOD_NOT_POSDEF) {
    size_t j = fem->L->minor < fem->n_free ? fem->L->minor : 0;
    return mechanism(fem, perm ? (size_t)perm[j] : j, " (stiffness matrix not positive definite)",
                     ctx);
  }
  if (!ok || fem->cm.status < CHOLMOD_OK)
    return ko_fail(ctx, KO_ERR_SOLVER, "CHOLMOD factorisation failed (status %d)",
                   fem->cm.status);
  /* Near-zero pivots: d_j <= 1e-11 K_jj (the DOF is, to round-off, not held)
   * or d_j <= 1e-14 max d (docs/fem.md 4). */
  const double *kx = fem->K->x;
  const int *Ap = fem->K->p;
  double dmax = 0;
  for (size_t j = 0; j < fem->n_free; j++) dmax = fmax(dmax, pivot(fem->L, j));
  for (size_t j = 0; j < fem->n_free; j++) {
    size_t red = perm ? (size_t)perm[j] : j;
    double d = pivot(fem->L, j), kjj = kx[Ap[red + 1] - 1];
    if (!(d > 1e-11 * fabs(kjj)) || !(d > 1e-14 * dmax))
      return mechanism(fem, red, " (near-zero pivot)", ctx);
  }
  fem->factored = 1;
  fem->t_factor = ko_seconds() - t0;
  return KO_OK;
}

void ko_fem_expand(const ko_fem *fem, const double *u_red, double *u_full) {
  for (size_t i = 0; i < fem->n_full; i++) {
    double s = 0;
    for (size_t k = fem->t_ptr[i]; k < fem->t_ptr[i + 1]; k++) {
      long r = fem->red_of[fem->t_prim[k]];
      if (r >= 0 && fem->red_active[r]) s += fem->t_val[k] * u_red[r];
    }
    u_full[i] = s;
  }
}

void ko_fem_restrict(const ko_fem *fem, const double *f_full, double *f_red) {
  memset(f_red, 0, fem->n_free * sizeof *f_red);
  for (size_t i = 0; i < fem->n_full; i++) {
    if (f_full[i] == 0.0) continue;
    for (size_t k = fem->t_ptr[i]; k < fem->t_ptr[i + 1]; k++) {
      long r = fem->red_of[fem->t_prim[k]];
      if (r >= 0 && fem->red_active[r]) f_red[r] += fem->t_val[k] * f_full[i];
    }
  }
}

ko_status ko_fem_solve_reduced(ko_fem *fem, size_t nrhs, const double *b_red, double *x_red,
                               ko_ctx *ctx) {
  if (!fem->factored)
    return ko_fail(ctx, KO_ERR_INTERNAL, "ko_fem_solve before a successful ko_fem_factor");
  size_t n = fem->n_free;
  if (fem->B->ncol != nrhs) {
    cholmod_free_dense(&fem->B, &fem->cm);
    fem->B = cholmod_zeros(n, nrhs, CHOLMOD_REAL, &fem->cm);
    if (!fem->B) return ko_fail(ctx, KO_ERR_NOMEM, "CHOLMOD could not allocate");
  }
  memcpy(fem->B->x, b_red, n * nrhs * sizeof(double));
  if (!cholmod_solve2(CHOLMOD_A, fem->L, fem->B, NULL, &fem->X, NULL, &fem->Y, &fem->E,
                      &fem->cm))
    return ko_fail(ctx, KO_ERR_SOLVER, "CHOLMOD solve failed (status %d)", fem->cm.status);
  const double *x = fem->X->x;
  for (size_t k = 0; k < n * nrhs; k++)
    if (!isfinite(x[k])) return ko_fail(ctx, KO_ERR_NUMERIC, "non-finite displacement");
  memcpy(x_red, x, n * nrhs * sizeof(double));
  return KO_OK;
}

ko_status ko_fem_solve(ko_fem *fem, const double *f_full, double *u_full, ko_ctx *ctx) {
  double *b = ko_calloc(ctx, 2 * fem->n_free, sizeof(double));
  if (!b) return KO_ERR_NOMEM;
  ko_fem_restrict(fem, f_full, b);
  ko_status st = ko_fem_solve_reduced(fem, 1, b, b + fem->n_free, ctx);
  if (!st) ko_fem_expand(fem, b + fem->n_free, u_full);
  ko_free(b);
  return st;
}

ko_status ko_fem_reactions(const ko_fem *fem, const ko_frame *f, const double *u_full,
                           const double *f_full, double *r_full, ko_ctx *ctx) {
  size_t nf = fem->n_full;
  double *g = ko_calloc(ctx, nf, sizeof(double));
  if (!g) return KO_ERR_NOMEM;
  for (size_t e = 0; e < f->n_elements; e++) {
    double K[144], ue[12];
    const ko_element *el = &f->elements[e];
    if (!f->groups[el->group].present) continue;
    ko_status st = ko_element_matrices(f, e, 0, K, NULL, ctx);
    if (st) { ko_free(g); return st; }
    for (int d = 0; d < 6; d++) {
      ue[d] = u_full[6 * el->n1 + d];
      ue[6 + d] = u_full[6 * el->n2 + d];
    }
    for (int i = 0; i < 12; i++) {
      double s = 0;
      for (int j = 0; j < 12; j++) s += K[12 * i + j] * ue[j];
      g[(i < 6 ? 6 * (size_t)el->n1 : 6 * (size_t)el->n2 - 6) + (size_t)i] += s;
    }
  }
  memset(r_full, 0, nf * sizeof *r_full);
  for (size_t i = 0; i < nf; i++) {
    double gi = g[i] - f_full[i];
    if (gi == 0.0) continue;
    for (size_t k = fem->t_ptr[i]; k < fem->t_ptr[i + 1]; k++) {
      int p = fem->t_prim[k];
      if (fem->fixed[p]) r_full[p] += fem->t_val[k] * gi;
    }
  }
  ko_free(g);
  return KO_OK;
}
