/* The mesher of the YAML frame reader: tube centre lines as straight pieces
 * and arcs (polylines with bend radii, three-point arcs), split at key points
 * that lie on them, cut into beam elements of the target length with
 * coincident nodes merged, then checked for connectivity.  It fills the
 * nodes, members and elements of the frame.  It lives in io beside the
 * reader, not in fem, because every one of its errors points at the YAML node
 * of the tube, path, point or key at fault (file, line, column), which
 * tests/cli/check_errors.sh asserts. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/frame_yaml_impl.h"

/* ---- geometry ------------------------------------------------------------ */

static void v_axpy(double a, const double x[3], double y[3]) {
  y[0] += a * x[0]; y[1] += a * x[1]; y[2] += a * x[2];
}
double ko_mesh_dist(const double a[3], const double b[3]) {
  double d[3];
  ko_vec3_sub(a, b, d);
  return ko_vec3_norm(d);
}

static void piece_at(const rd_piece *p, double s, double out[3]) {
  if (!p->arc) {
    for (int k = 0; k < 3; k++) out[k] = p->p0[k] + s * (p->p1[k] - p->p0[k]);
    return;
  }
  double phi = s * p->theta, c = cos(phi), sn = sin(phi);
  for (int k = 0; k < 3; k++) out[k] = p->c[k] + p->R * (c * p->u[k] + sn * p->v[k]);
}

double ko_mesh_piece_length(const rd_piece *p) {
  return p->arc ? p->R * p->theta : ko_mesh_dist(p->p0, p->p1);
}

ko_status ko_mesh_add_piece(reader *r, const rd_piece *p) {
  rd_piece *slot =
      ko_fyaml_push(r, (void **)&r->pieces, &r->n_pieces, &r->cap_pieces, sizeof *slot);
  if (!slot) return r->ctx->status;
  *slot = *p;
  return KO_OK;
}

ko_status ko_mesh_add_straight(reader *r, const double a[3], const double b[3]) {
  rd_piece p;
  memset(&p, 0, sizeof p);
  memcpy(p.p0, a, sizeof p.p0);
  memcpy(p.p1, b, sizeof p.p1);
  return ko_mesh_add_piece(r, &p);
}

/* Arc through three points a -> b -> c (circumcircle). */
ko_status ko_mesh_make_arc3(reader *r, const ko_ynode *at, const double a[3], const double b[3],
                            const double c[3], rd_piece *p) {
  double ab[3], ac[3], n[3], t1[3], t2[3], off[3];
  ko_vec3_sub(b, a, ab);
  ko_vec3_sub(c, a, ac);
  ko_vec3_cross(ab, ac, n);
  double n2 = ko_vec3_dot(n, n);
  if (!(sqrt(n2) > KO_MERGE_TOL_M * (ko_vec3_norm(ab) + ko_vec3_norm(ac))))
    return ko_yaml_fail(r->ctx, at, "the three points of the arc are on one line");
  /* centre = a + (|ac|^2 (n x ab) + |ab|^2 (ac x n)) / (2 |n|^2) */
  ko_vec3_cross(n, ab, t1);
  ko_vec3_cross(ac, n, t2);
  double sac = ko_vec3_dot(ac, ac), sab = ko_vec3_dot(ab, ab);
  for (int k = 0; k < 3; k++) off[k] = (sac * t1[k] + sab * t2[k]) / (2.0 * n2);
  memset(p, 0, sizeof *p);
  p->arc = 1;
  for (int k = 0; k < 3; k++) p->c[k] = a[k] + off[k];
  p->R = ko_vec3_norm(off);
  for (int k = 0; k < 3; k++) p->u[k] = -off[k] / p->R;
  ko_vec3_normalize(n);
  ko_vec3_cross(n, p->u, p->v);
  double cc[3];
  ko_vec3_sub(c, p->c, cc);
  double th = atan2(ko_vec3_dot(cc, p->v), ko_vec3_dot(cc, p->u));
  if (th <= 0) th += 2 * KO_PI;
  p->theta = th;
  return KO_OK;
}

/* Polyline through points P[0..n-1] with bend radius R[i] at interior
 * corner i (0: sharp corner).  At a corner of deflection angle theta the
 * straight parts stop at the tangent length T = R tan(theta/2) from the
 * corner and an arc of radius R and length R theta joins them. */
ko_status ko_mesh_build_polyline(reader *r, const ko_ynode *at, const ko_ynode *path,
                                 const double (*P)[3], const int *pid, size_t n, const double *R) {
  double *T = ko_calloc(r->ctx, n, sizeof *T);
  rd_piece *arcs = ko_calloc(r->ctx, n, sizeof *arcs);
  ko_status st = KO_OK;
  if (!T || !arcs) { st = r->ctx->status; goto done; }
  for (size_t i = 0; i + 1 < n; i++) {
    if (ko_mesh_dist(P[i], P[i + 1]) <= KO_MERGE_TOL_M) {
      st = ko_yaml_fail(r->ctx, path, "points '%s' and '%s' of the path coincide: a zero-length "
                        "segment", r->pts[pid[i]].name, r->pts[pid[i + 1]].name);
      goto done;
    }
  }
  for (size_t i = 1; i + 1 < n; i++) {
    double d1[3], d2[3];
    ko_vec3_sub(P[i], P[i - 1], d1);
    ko_vec3_sub(P[i + 1], P[i], d2);
    ko_vec3_normalize(d1);
    ko_vec3_normalize(d2);
    double cth = ko_vec3_dot(d1, d2);
    if (cth > 1) cth = 1;
    if (cth < -1) cth = -1;
    double th = acos(cth);
    if (th > KO_PI - 1e-6) {
      st = ko_yaml_fail(r->ctx, path, "the path turns back on itself at point '%s'",
                        r->pts[pid[i]].name);
      goto done;
    }
    if (th < 1e-9 || R[i] == 0) continue; /* straight through, or a sharp corner */
    T[i] = R[i] * tan(0.5 * th);
    rd_piece *a = &arcs[i];
    a->arc = 1;
    a->R = R[i];
    a->theta = th;
    double S[3], nrm[3];
    memcpy(S, P[i], sizeof S);
    v_axpy(-T[i], d1, S);
    for (int k = 0; k < 3; k++) nrm[k] = d2[k] - cth * d1[k];
    ko_vec3_normalize(nrm);
    for (int k = 0; k < 3; k++) {
      a->c[k] = S[k] + R[i] * nrm[k];
      a->u[k] = -nrm[k];
      a->v[k] = d1[k];
    }
  }
  for (size_t i = 0; i + 1 < n; i++) {
    double L = ko_mesh_dist(P[i], P[i + 1]);
    if (T[i] + T[i + 1] > L + KO_MERGE_TOL_M) {
      st = ko_yaml_fail(r->ctx, at,
                        "bend radius too large: the bends at '%s' and '%s' need %.1f mm of the "
                        "%.1f mm segment between them", r->pts[pid[i]].name,
                        r->pts[pid[i + 1]].name, (T[i] + T[i + 1]) / KO_MM, L / KO_MM);
      goto done;
    }
    if (i > 0 && T[i] > 0 && (st = ko_mesh_add_piece(r, &arcs[i]))) goto done;
    double d[3], a[3], b[3];
    ko_vec3_sub(P[i + 1], P[i], d);
    ko_vec3_normalize(d);
    memcpy(a, P[i], sizeof a);
    memcpy(b, P[i + 1], sizeof b);
    v_axpy(T[i], d, a);
    v_axpy(-T[i + 1], d, b);
    if (ko_mesh_dist(a, b) > KO_MERGE_TOL_M && (st = ko_mesh_add_straight(r, a, b))) goto done;
  }
done:
  ko_free(T);
  ko_free(arcs);
  return st;
}

static unsigned long cell_hash(long i, long j, long k) {
  return (unsigned long)(i * 73856093L) ^ (unsigned long)(j * 19349663L) ^
         (unsigned long)(k * 83492791L);
}

/* The pieces being rebuilt tube by tube by ko_mesh_split_at_points. */
typedef struct piece_list {
  rd_piece *v;
  size_t n, cap;
} piece_list;

/* Splits the first piece of tube tb (its pieces at the end of out) that key
 * point q lies on, inside: 1 when split, 0 when q is on none, -1 out of
 * memory. */
static int split_tube_at(reader *r, rd_tube *tb, piece_list *out, size_t q) {
  const double *x = r->pts[q].xyz;
  for (size_t k = tb->first_piece; k < tb->first_piece + tb->n_pieces; k++) {
    rd_piece *p = &out->v[k];
    double s = -1;
    double a[3], b[3];
    piece_at(p, 0, a);
    piece_at(p, 1, b);
    if (ko_mesh_dist(x, a) <= KO_MERGE_TOL_M || ko_mesh_dist(x, b) <= KO_MERGE_TOL_M) continue;
    if (!p->arc) {
      double d[3], w[3];
      ko_vec3_sub(p->p1, p->p0, d);
      ko_vec3_sub(x, p->p0, w);
      double L2 = ko_vec3_dot(d, d);
      double sp = ko_vec3_dot(w, d) / L2;
      if (sp <= 0 || sp >= 1) continue;
      double foot[3];
      piece_at(p, sp, foot);
      if (ko_mesh_dist(foot, x) <= KO_MERGE_TOL_M) s = sp;
    } else {
      double w[3], nrm[3];
      ko_vec3_sub(x, p->c, w);
      ko_vec3_cross(p->u, p->v, nrm);
      double pu = ko_vec3_dot(w, p->u), pv = ko_vec3_dot(w, p->v);
      if (fabs(ko_vec3_dot(w, nrm)) > KO_MERGE_TOL_M) continue;
      if (fabs(sqrt(pu * pu + pv * pv) - p->R) > KO_MERGE_TOL_M) continue;
      double phi = atan2(pv, pu);
      if (phi < 0) phi += 2 * KO_PI;
      if (phi <= 0 || phi >= p->theta) continue;
      s = phi / p->theta;
    }
    if (s < 0) continue;
    /* split piece k at s: k keeps [0, s], a new piece k+1 holds [s, 1] */
    rd_piece first = *p, second = *p;
    if (!first.arc) {
      memcpy(first.p1, x, sizeof first.p1);
      memcpy(second.p0, x, sizeof second.p0);
    } else {
      double phi = s * p->theta;
      first.theta = phi;
      second.theta = p->theta - phi;
      for (int j = 0; j < 3; j++) {
        second.u[j] = cos(phi) * p->u[j] + sin(phi) * p->v[j];
        second.v[j] = -sin(phi) * p->u[j] + cos(phi) * p->v[j];
      }
    }
    if (!ko_fyaml_push(r, (void **)&out->v, &out->n, &out->cap, sizeof *out->v))
      return -1;
    memmove(&out->v[k + 2], &out->v[k + 1], (out->n - k - 2) * sizeof *out->v);
    out->v[k] = first;
    out->v[k + 1] = second;
    tb->n_pieces++;
    return 1; /* a point lies on a tube once */
  }
  return 0;
}

/* Cell of the point grid holding coordinate v (cells of side h). */
static double grid_cell(double v, double h) { return floor(v / h); }

/* Bounding box of a piece, widened by the merge tolerance. */
static void piece_box(const rd_piece *p, double lo[3], double hi[3]) {
  for (int k = 0; k < 3; k++) {
    double a = p->arc ? p->c[k] - p->R : fmin(p->p0[k], p->p1[k]);
    double b = p->arc ? p->c[k] + p->R : fmax(p->p0[k], p->p1[k]);
    lo[k] = a - KO_MERGE_TOL_M;
    hi[k] = b + KO_MERGE_TOL_M;
  }
}

static int cmp_size(const void *a, const void *b) {
  size_t x = *(const size_t *)a, y = *(const size_t *)b;
  return (x > y) - (x < y);
}

/* Splits pieces of every tube at key points that lie on their interior
 * (within KO_MERGE_TOL_M of the centre line, farther than that from the
 * ends), so that a tube ending on another tube shares its node.  The key
 * points sit in a hashed grid of cells of the mean piece size; a tube tests
 * only the points in the cells its pieces' boxes cover (all points when
 * that is more cells than points), in index order, so the splits are those
 * of testing every point against every tube, at a cost near linear in the
 * tubes and points. */
ko_status ko_mesh_split_at_points(reader *r) {
  ko_status st = KO_OK;
  size_t np = r->n_pts, nb = 64;
  while (nb < 2 * np) nb *= 2;
  int *bucket = ko_calloc(r->ctx, nb, sizeof *bucket);
  int *next = ko_calloc(r->ctx, np ? np : 1, sizeof *next);
  size_t *seen = ko_calloc(r->ctx, np ? np : 1, sizeof *seen);
  size_t *cand = ko_calloc(r->ctx, np ? np : 1, sizeof *cand);
  piece_list out = {NULL, 0, 0};
  if (!bucket || !next || !seen || !cand) { st = r->ctx->status; goto done; }
  double h = 0;
  for (size_t k = 0; k < r->n_pieces; k++) {
    double lo[3], hi[3];
    piece_box(&r->pieces[k], lo, hi);
    h += fmax(hi[0] - lo[0], fmax(hi[1] - lo[1], hi[2] - lo[2]));
  }
  h = r->n_pieces ? fmax(h / (double)r->n_pieces, 1e-3) : 1e-3;
  int gridded = 1;
  for (size_t i = 0; i < nb; i++) bucket[i] = -1;
  for (size_t q = 0; q < np; q++) {
    const double *x = r->pts[q].xyz;
    for (int k = 0; k < 3; k++)
      if (!(fabs(x[k] / h) < 1e9)) gridded = 0; /* cell_hash stays in range */
    if (!gridded) break;
    size_t b = cell_hash((long)grid_cell(x[0], h), (long)grid_cell(x[1], h),
                         (long)grid_cell(x[2], h)) & (nb - 1);
    next[q] = bucket[b];
    bucket[b] = (int)q;
  }
  for (size_t t = 0; t < r->n_tubes; t++) {
    rd_tube *tb = &r->tubes[t];
    size_t first = out.n, nc = 0;
    double cells = 0;
    for (size_t k = 0; k < tb->n_pieces && gridded; k++) {
      double lo[3], hi[3], c = 1;
      piece_box(&r->pieces[tb->first_piece + k], lo, hi);
      for (int d = 0; d < 3; d++) c *= grid_cell(hi[d], h) - grid_cell(lo[d], h) + 1;
      cells += c;
    }
    if (!gridded || cells > (double)np) {
      for (size_t q = 0; q < np; q++) cand[nc++] = q;
    } else {
      for (size_t k = 0; k < tb->n_pieces; k++) {
        double lo[3], hi[3];
        piece_box(&r->pieces[tb->first_piece + k], lo, hi);
        long c0[3], c1[3];
        for (int d = 0; d < 3; d++) {
          c0[d] = (long)grid_cell(lo[d], h);
          c1[d] = (long)grid_cell(hi[d], h);
        }
        for (long i = c0[0]; i <= c1[0]; i++)
          for (long j = c0[1]; j <= c1[1]; j++)
            for (long l = c0[2]; l <= c1[2]; l++)
              for (int q = bucket[cell_hash(i, j, l) & (nb - 1)]; q >= 0; q = next[q])
                if (seen[q] != t + 1) {
                  seen[q] = t + 1;
                  cand[nc++] = (size_t)q;
                }
      }
      qsort(cand, nc, sizeof *cand, cmp_size);
    }
    for (size_t k = 0; k < tb->n_pieces; k++) {
      rd_piece *slot = ko_fyaml_push(r, (void **)&out.v, &out.n, &out.cap, sizeof *slot);
      if (!slot) { st = r->ctx->status; goto done; }
      *slot = r->pieces[tb->first_piece + k];
    }
    tb->first_piece = first;
    for (size_t c = 0; c < nc; c++)
      if (split_tube_at(r, tb, &out, cand[c]) < 0) { st = r->ctx->status; goto done; }
  }
  ko_free(r->pieces);
  r->pieces = out.v;
  r->n_pieces = out.n;
  r->cap_pieces = out.cap;
  out.v = NULL;
done:
  ko_free(out.v);
  ko_free(bucket);
  ko_free(next);
  ko_free(seen);
  ko_free(cand);
  return st;
}

/* ---- nodes with merging ------------------------------------------------ */


#define KO_CELL_M 1e-4

/* Node within KO_MERGE_TOL_M of x, or -1. */
int ko_mesh_node_find(const reader *r, const double x[3]) {
  long lo[3], hi[3];
  for (int k = 0; k < 3; k++) {
    lo[k] = (long)floor((x[k] - KO_MERGE_TOL_M) / KO_CELL_M);
    hi[k] = (long)floor((x[k] + KO_MERGE_TOL_M) / KO_CELL_M);
  }
  for (long i = lo[0]; i <= hi[0]; i++)
    for (long j = lo[1]; j <= hi[1]; j++)
      for (long k = lo[2]; k <= hi[2]; k++) {
        size_t b = cell_hash(i, j, k) & (r->n_bucket - 1);
        for (int nd = r->bucket[b]; nd >= 0; nd = r->next[nd])
          if (ko_mesh_dist(r->f->xyz[nd], x) <= KO_MERGE_TOL_M) return nd;
      }
  return -1;
}

/* Node at x: an existing one within the tolerance, or a new one. */
static ko_status node_at(reader *r, const double x[3], int origin, int *out) {
  int nd = ko_mesh_node_find(r, x);
  if (nd >= 0) { *out = nd; return KO_OK; }
  ko_status st = ko_frame_add_node(r->f, x, &nd, r->ctx);
  if (st) return st;
  if ((size_t)nd >= r->cap_next) {
    size_t ncap = r->cap_next ? 2 * r->cap_next : 256;
    if ((st = ko_grow(r->ctx, (void **)&r->next, r->cap_next, ncap, sizeof *r->next)) ||
        (st = ko_grow(r->ctx, (void **)&r->origin, r->cap_next, ncap, sizeof *r->origin)))
      return st;
    r->cap_next = ncap;
  }
  if (r->f->n_nodes > r->n_bucket) {
    /* rehash into twice the buckets */
    size_t nb = r->n_bucket * 2;
    int *b = ko_calloc(r->ctx, nb, sizeof *b);
    if (!b) return r->ctx->status;
    ko_free(r->bucket);
    r->bucket = b;
    r->n_bucket = nb;
    for (size_t i = 0; i < nb; i++) r->bucket[i] = -1;
    for (size_t i = 0; i < r->f->n_nodes; i++) {
      const double *p = r->f->xyz[i];
      size_t h = cell_hash((long)floor(p[0] / KO_CELL_M), (long)floor(p[1] / KO_CELL_M),
                           (long)floor(p[2] / KO_CELL_M)) & (nb - 1);
      r->next[i] = r->bucket[h];
      r->bucket[h] = (int)i;
    }
  } else {
    size_t h = cell_hash((long)floor(x[0] / KO_CELL_M), (long)floor(x[1] / KO_CELL_M),
                         (long)floor(x[2] / KO_CELL_M)) & (r->n_bucket - 1);
    r->next[nd] = r->bucket[h];
    r->bucket[h] = nd;
  }
  r->origin[nd] = origin;
  *out = nd;
  return KO_OK;
}

/* Node of key point q, created when no tube passes through it. */
ko_status ko_mesh_point_node(reader *r, int q, int *out) {
  if (r->pts[q].node < 0) {
    ko_status st = node_at(r, r->pts[q].xyz, -1 - q, &r->pts[q].node);
    if (st) return st;
  }
  *out = r->pts[q].node;
  return KO_OK;
}

ko_status ko_mesh_point_ref_node(reader *r, const ko_ynode *n, int *node) {
  int q = -1;
  ko_status st = ko_fyaml_point_ref(r, n, &q);
  return st ? st : ko_mesh_point_node(r, q, node);
}

/* Default orientation vector: the arc's plane normal for bends, global z for
 * straight parts, global x for a (near-)vertical element. */
static void default_ref(const rd_piece *p, const double axis[3], double ref[3]) {
  double z[3] = {0, 0, 1}, x[3] = {1, 0, 0};
  if (p->arc) {
    ko_vec3_cross(p->u, p->v, ref);
  } else {
    memcpy(ref, z, sizeof z);
  }
  double a[3] = {axis[0], axis[1], axis[2]};
  ko_vec3_normalize(a);
  if (fabs(ko_vec3_dot(a, ref)) > 0.99) memcpy(ref, fabs(a[0]) > 0.99 ? z : x, sizeof x);
}

/* Elements of piece p at target length h: ceil(L/h), and at least
 * ceil(theta / max_bend) along a bend.  As a double, to check it first. */
static double piece_elements(const reader *r, const rd_piece *p, double h) {
  double ne = ceil(ko_mesh_piece_length(p) / h - 1e-9);
  if (p->arc) ne = fmax(ne, ceil(p->theta / r->max_bend_rad - 1e-9));
  return fmax(ne, 1.0);
}

/* Bounds of the mesh, checked from the element counts before any element is
 * made.  A kart frame meshes into hundreds to thousands of elements; 2e5,
 * the bound on a BDF deck's elements, is 400 times the reference kart and
 * bounds memory and time.  A piece of length L is divided into at most
 * ceil(L / 0.1 mm) elements: 0.1 mm is 300 times shorter than a kart tube's
 * diameter, 100 times the node merge tolerance and the side of the node
 * hash's cells, so that a cell holds a bounded number of nodes (at 2 um, 50
 * nodes shared each cell and every lookup walked them).  A piece the
 * geometry makes shorter stays one element. */
#define KO_MAX_ELEMENTS 2e5
#define KO_MIN_ELEMENT_M 1e-4

/* Where a mesh bound of tube tb is reported: its own element_length_mm, else
 * the mesh block (or the end of the file when there is none). */
static ko_ynode mesh_key(const reader *r, const rd_tube *tb) {
  ko_ynode at = r->mesh_at.doc ? r->mesh_at : r->root_last;
  if (tb->h_m > 0 && !ko_yaml_get(&tb->at, "element_length_mm", &at)) at = tb->at;
  return at;
}

ko_status ko_mesh_tubes(reader *r) {
  ko_ctx *ctx = r->ctx;
  double scale = r->opt && r->opt->element_length_scale > 0 ? r->opt->element_length_scale : 1;
  double total = 0;
  for (size_t t = 0; t < r->n_tubes; t++) {
    const rd_tube *tb = &r->tubes[t];
    double h = (tb->h_m > 0 ? tb->h_m : r->h_m) * scale;
    for (size_t k = 0; k < tb->n_pieces; k++) {
      const rd_piece *p = &r->pieces[tb->first_piece + k];
      double len = ko_mesh_piece_length(p), ne = piece_elements(r, p, h);
      if (ne > 1 && ne > ceil(len / KO_MIN_ELEMENT_M - 1e-9)) {
        ko_ynode at = mesh_key(r, tb);
        if (p->arc && r->bend_at.doc && ne > ceil(len / h - 1e-9))
          at = r->bend_at; /* the bend angle, not the length, sets the count */
        char with[64] = "";
        if (scale != 1) snprintf(with, sizeof with, " (element lengths scaled by %g)", scale);
        return ko_yaml_fail(ctx, &at, "the mesh gives elements of %.3g mm on tube '%s'%s, "
                            "shorter than %.1f mm: use a longer element_length_mm (or a larger "
                            "max_bend_angle_deg)", len / ne * 1e3, tb->name, with,
                            KO_MIN_ELEMENT_M * 1e3);
      }
      total += ne;
    }
    if (total > KO_MAX_ELEMENTS) {
      ko_ynode at = mesh_key(r, tb);
      return ko_yaml_fail(ctx, &at, "the element length gives more than %.0f elements (at "
                          "tube '%s'): use a longer element_length_mm", KO_MAX_ELEMENTS,
                          tb->name);
    }
  }
  for (size_t t = 0; t < r->n_tubes; t++) {
    const rd_tube *tb = &r->tubes[t];
    double h = (tb->h_m > 0 ? tb->h_m : r->h_m) * scale;
    ko_member m;
    memset(&m, 0, sizeof m);
    snprintf(m.name, sizeof m.name, "%s", tb->name);
    m.group = tb->group;
    m.first_element = r->f->n_elements;
    int member;
    ko_status st = ko_frame_add_member(r->f, &m, &member, ctx);
    if (st) return st;
    for (size_t k = 0; k < tb->n_pieces; k++) {
      const rd_piece *p = &r->pieces[tb->first_piece + k];
      size_t ne = (size_t)piece_elements(r, p, h);
      double x0[3];
      int n0;
      piece_at(p, 0, x0);
      if ((st = node_at(r, x0, (int)t, &n0))) return st;
      for (size_t i = 1; i <= ne; i++) {
        double x1[3];
        int n1;
        piece_at(p, (double)i / (double)ne, x1);
        if ((st = node_at(r, x1, (int)t, &n1))) return st;
        if (n1 == n0)
          return ko_yaml_fail(ctx, &tb->at, "tube '%s' has an element shorter than %g mm",
                              tb->name, KO_MERGE_TOL_M / KO_MM);
        ko_element e;
        memset(&e, 0, sizeof e);
        e.n1 = n0;
        e.n2 = n1;
        e.group = tb->group;
        e.member = member;
        double axis[3];
        ko_vec3_sub(x1, x0, axis);
        if (tb->has_ref) {
          memcpy(e.ref, tb->ref, sizeof e.ref);
          double a[3] = {axis[0], axis[1], axis[2]}, rr[3] = {e.ref[0], e.ref[1], e.ref[2]};
          ko_vec3_normalize(a);
          ko_vec3_normalize(rr);
          if (fabs(ko_vec3_dot(a, rr)) > 0.999)
            return ko_yaml_fail(ctx, &tb->at, "the orientation vector 'ref' of tube '%s' is "
                                "parallel to the tube", tb->name);
        } else {
          default_ref(p, axis, e.ref);
        }
        if ((st = ko_frame_add_element(r->f, &e, NULL, ctx))) return st;
        n0 = n1;
        memcpy(x0, x1, sizeof x0);
      }
    }
    r->f->members[member].n_elements = r->f->n_elements - r->f->members[member].first_element;
  }
  return KO_OK;
}

/* ---- connectivity --------------------------------------------------------- */

static void origin_text(const reader *r, int origin, char *buf, size_t size, const ko_ynode **at) {
  if (origin >= 0) {
    snprintf(buf, size, "tube '%s'", r->tubes[origin].name);
    *at = &r->tubes[origin].at;
  } else {
    snprintf(buf, size, "point '%s'", r->pts[-1 - origin].name);
    *at = &r->pts[-1 - origin].at;
  }
}

/* All nodes must form one structure through elements (present or not) and
 * links (ko_frame_find_unconnected, the check the BDF reader calls too); the
 * error names the tube or point of the first node apart. */
ko_status ko_mesh_check_connected(reader *r) {
  if (!r->f->n_nodes) return ko_yaml_fail(r->ctx, &r->root_last, "the frame has no tubes");
  int i, i0;
  ko_status st = ko_frame_find_unconnected(r->f, &i, &i0, r->ctx);
  if (st || i < 0) return st;
  char a[160], b[160];
  const ko_ynode *at0, *at;
  origin_text(r, r->origin[i0], a, sizeof a, &at0);
  origin_text(r, r->origin[i], b, sizeof b, &at);
  const double *x = r->f->xyz[i];
  return ko_yaml_fail(r->ctx, at,
                      "the frame is not connected: %s (node at %.1f, %.1f, %.1f mm) is joined "
                      "to %s by no tube or rigid link (tubes meet only at shared key points)",
                      b, x[0] / KO_MM, x[1] / KO_MM, x[2] / KO_MM, a);
}
