/* Private to the YAML frame reader (frame_yaml.c) and its mesher
 * (frame_mesh.c): the tables read from the file, each entry with the YAML
 * node it came from so that a meshing error names the file, line, column and
 * key of the input at fault. */
#ifndef KO_FRAME_YAML_IMPL_H
#define KO_FRAME_YAML_IMPL_H

#include "io/io.h"
#include "io/yaml_impl.h"

/* Nodes closer than this are one node; key points closer than this to a
 * tube's centre line split the tube (DESIGN.md 3.1, docs/frame-format.md). */
#define KO_MERGE_TOL_M 1e-6
#define KO_DEFAULT_ELEMENT_M 0.025
#define KO_DEFAULT_MAX_BEND_DEG 15.0

/* ---- reader tables ---------------------------------------------------- */

typedef struct rd_point {
  char name[KO_NAME_MAX];
  double xyz[3];
  ko_ynode at;
  int node; /* -1 until meshed or referenced */
} rd_point;

typedef struct rd_group {
  ko_group g;
  ko_ynode at;
  int own_material; /* a group with a parent: 1 when it names its own material */
} rd_group;

typedef struct rd_material {
  ko_material m;
  ko_ynode at;
} rd_material;

/* A piece of tube centre line: straight p0 -> p1, or an arc
 * c + R (cos(phi) u + sin(phi) v), phi in [0, theta]. */
typedef struct rd_piece {
  int arc;
  double p0[3], p1[3];
  double c[3], u[3], v[3], R, theta;
} rd_piece;

typedef struct rd_tube {
  char name[KO_NAME_MAX];
  int group;
  ko_ynode at;
  size_t first_piece, n_pieces;
  double ref[3];
  int has_ref;
  double h_m; /* target element length, 0: the file's */
} rd_tube;

typedef struct rd_case {
  char name[KO_NAME_MAX];
  ko_ynode at;
} rd_case;

/* A hash index of the names of one table (points, tubes): open addressing
 * with linear probing, slot = entry index + 1 (0: empty), at most half full.
 * The names live in the table's entries, reached through a base pointer and
 * a stride given to every call, so the table may be reallocated. */
typedef struct rd_names {
  int *slot;
  size_t cap, n; /* cap a power of two or 0; n entries */
} rd_names;

typedef struct reader {
  ko_ctx *ctx;
  const ko_io_frame_options *opt;
  rd_point *pts;
  size_t n_pts, cap_pts;
  rd_names pt_names; /* index of pts[].name */
  rd_group *groups;
  size_t n_groups, cap_groups;
  rd_material *mats;
  size_t n_mats, cap_mats;
  ko_ynode *tube_nodes, *link_nodes, *mass_nodes, *body_nodes;
  size_t n_tube_nodes, cap_tube_nodes, n_link_nodes, cap_link_nodes, n_mass_nodes,
      cap_mass_nodes, n_body_nodes, cap_body_nodes;
  rd_case *cases;
  size_t n_cases, cap_cases;
  ko_ynode body;
  int has_body;
  ko_ynode points_at; /* the `points` key of the last file defining points */
  int has_points_at;
  ko_ynode root_last; /* root of the file asked for */
  double h_m, max_bend_rad;
  ko_ynode mesh_at;
  ko_ynode bend_at; /* mesh.max_bend_angle_deg, when a file gives it */
  int euler_bernoulli; /* analysis.beam_theory: 0 timoshenko, 1 euler-bernoulli */
  char name[KO_NAME_MAX];
  /* geometry */
  rd_tube *tubes;
  size_t n_tubes, cap_tubes;
  rd_names tube_names; /* index of tubes[].name */
  rd_piece *pieces;
  size_t n_pieces, cap_pieces;
  /* node hash: buckets of chained node indices */
  int *bucket, *next;
  size_t n_bucket, cap_next;
  int *origin; /* per node: tube index, or -1 - point index */
  size_t cap_origin;
  ko_frame *f;
} reader;

/* ---- frame_yaml.c: the reader ---- */

/* Appends a zeroed slot of size bytes to *arr; returns it or NULL. */
void *ko_fyaml_push(reader *r, void **arr, size_t *n, size_t *cap, size_t size);
/* A string naming a defined key point; its index in *index. */
ko_status ko_fyaml_point_ref(reader *r, const ko_ynode *n, int *index);

/* ---- frame_mesh.c: the mesher ---- */

/* Distance between two points (m). */
double ko_mesh_dist(const double a[3], const double b[3]);
/* Appends a piece (straight or arc) to the current tube's pieces. */
ko_status ko_mesh_add_piece(reader *r, const rd_piece *p);
/* Appends the straight piece a -> b. */
ko_status ko_mesh_add_straight(reader *r, const double a[3], const double b[3]);
/* Arc through three points a -> b -> c (circumcircle). */
ko_status ko_mesh_make_arc3(reader *r, const ko_ynode *at, const double a[3], const double b[3],
                            const double c[3], rd_piece *p);
/* Polyline through points P[0..n-1] with bend radius R[i] at interior
 * corner i (0: sharp corner).  At a corner of deflection angle theta the
 * straight parts stop at the tangent length T = R tan(theta/2) from the
 * corner and an arc of radius R and length R theta joins them. */
ko_status ko_mesh_build_polyline(reader *r, const ko_ynode *at, const ko_ynode *path,
                                 const double (*P)[3], const int *pid, size_t n, const double *R);
/* Centre-line length of a piece: |p1 - p0|, or R theta for an arc (m). */
double ko_mesh_piece_length(const rd_piece *p);
/* Splits pieces of every tube at key points that lie on their interior
 * (within KO_MERGE_TOL_M of the centre line, farther than that from the
 * ends), so that a tube ending on another tube shares its node. */
ko_status ko_mesh_split_at_points(reader *r);
/* Node within KO_MERGE_TOL_M of x, or -1. */
int ko_mesh_node_find(const reader *r, const double x[3]);
/* Node of key point q, created when no tube passes through it. */
ko_status ko_mesh_point_node(reader *r, int q, int *out);
/* Node of the key point named by the string at n (ko_fyaml_point_ref). */
ko_status ko_mesh_point_ref_node(reader *r, const ko_ynode *n, int *node);
/* Meshes every tube into a member of beam elements: ceil(L/h) elements per
 * piece at the tube's or the file's target length h (times the options'
 * scale), at least ceil(theta / max_bend) along a bend; coincident nodes
 * merged; orientation from the tube's ref, else the bend-plane normal of an
 * arc or global z for a straight piece, replaced by global x (z for an
 * element along x) when nearly parallel to the element.  Fails at the YAML
 * node at fault past 4e6 elements, on an element shorter than the merge
 * tolerance or a ref parallel to the tube. */
ko_status ko_mesh_tubes(reader *r);
/* All nodes must form one structure through elements (present or not) and
 * rigid links. */
ko_status ko_mesh_check_connected(reader *r);

#endif
