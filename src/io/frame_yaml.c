/* Frame files (YAML): reads a chain of files (`extend` + `overrides`) into
 * tables of points, materials, groups and tubes (straight, polylines with
 * bend radii, arcs), has frame_mesh.c mesh the tubes, and fills a ko_frame
 * with groups, members, elements, rigid links, lumped masses, named points,
 * hubs, the mass body and load cases.  The format is documented key by key in
 * docs/frame-format.md.  mm, deg, GPa and MPa in the file; SI in the frame.
 * No physics here: masses per group come from ko_frame_group_masses. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/frame_yaml_impl.h"

/* Appends a zeroed slot of size bytes to *arr; returns it or NULL. */
void *ko_fyaml_push(reader *r, void **arr, size_t *n, size_t *cap, size_t size) {
  if (*n == *cap) {
    size_t ncap = *cap ? 2 * *cap : 16;
    if (ko_grow(r->ctx, arr, *cap, ncap, size)) return NULL;
    *cap = ncap;
  }
  void *slot = (char *)*arr + *n * size;
  memset(slot, 0, size);
  (*n)++;
  return slot;
}

static ko_status copy_name(reader *r, const ko_ynode *at, const char *src, char *dst) {
  if (strlen(src) >= KO_NAME_MAX)
    return ko_yaml_fail(r->ctx, at, "the name '%s' is longer than %d characters", src,
                        KO_NAME_MAX - 1);
  if (!src[0]) return ko_yaml_fail(r->ctx, at, "a name must not be empty");
  snprintf(dst, KO_NAME_MAX, "%s", src);
  return KO_OK;
}

/* FNV-1a of a name. */
static size_t name_hash(const char *s) {
  size_t h = 2166136261u;
  for (; *s; s++) h = (h ^ (unsigned char)*s) * 16777619u;
  return h;
}

#define NAME_AT(base, stride, i) ((const char *)(base) + (size_t)(i) * (stride))

/* Index of the entry named name, or -1; names at base + i stride. */
static int names_find(const rd_names *x, const void *base, size_t stride, const char *name) {
  if (!x->cap) return -1;
  for (size_t h = name_hash(name) & (x->cap - 1);; h = (h + 1) & (x->cap - 1)) {
    int e = x->slot[h];
    if (!e) return -1;
    if (!strcmp(NAME_AT(base, stride, e - 1), name)) return e - 1;
  }
}

/* Adds entry i (its name not yet in the index), doubling the slots past
 * half full. */
static ko_status names_add(reader *r, rd_names *x, const void *base, size_t stride, int i) {
  if (2 * (x->n + 1) > x->cap) {
    size_t cap = x->cap ? 2 * x->cap : 64;
    int *slot = ko_calloc(r->ctx, cap, sizeof *slot);
    if (!slot) return r->ctx->status;
    for (size_t k = 0; k < x->cap; k++) {
      int e = x->slot[k];
      if (!e) continue;
      size_t h = name_hash(NAME_AT(base, stride, e - 1)) & (cap - 1);
      while (slot[h]) h = (h + 1) & (cap - 1);
      slot[h] = e;
    }
    ko_free(x->slot);
    x->slot = slot;
    x->cap = cap;
  }
  size_t h = name_hash(NAME_AT(base, stride, i)) & (x->cap - 1);
  while (x->slot[h]) h = (h + 1) & (x->cap - 1);
  x->slot[h] = i + 1;
  x->n++;
  return KO_OK;
}

static int find_point(const reader *r, const char *name) {
  return r->pts ? names_find(&r->pt_names, r->pts[0].name, sizeof *r->pts, name) : -1;
}
static int find_group(const reader *r, const char *name) {
  for (size_t i = 0; i < r->n_groups; i++)
    if (!strcmp(r->groups[i].g.name, name)) return (int)i;
  return -1;
}
static int find_material(const reader *r, const char *name) {
  for (size_t i = 0; i < r->n_mats; i++)
    if (!strcmp(r->mats[i].m.name, name)) return (int)i;
  return -1;
}

/* A string naming a defined key point; its index in *index. */
ko_status ko_fyaml_point_ref(reader *r, const ko_ynode *n, int *index) {
  const char *s;
  ko_status st = ko_yaml_string(n, &s, r->ctx);
  if (st) return st;
  int i = find_point(r, s);
  if (i < 0)
    return ko_yaml_fail(r->ctx, n, "point '%s' is used but not defined under 'points'", s);
  *index = i;
  return KO_OK;
}

/* DOF list: a list of integers 1..6, an integer/string of digits ("123456",
 * Nastran style) or "all".  Returns the KO_DOF_* mask. */
static ko_status parse_dofs(reader *r, const ko_ynode *n, unsigned *mask) {
  *mask = 0;
  if (ko_yaml_is_seq(n)) {
    size_t k = ko_yaml_count(n);
    if (!k) return ko_yaml_fail(r->ctx, n, "the DOF list is empty");
    for (size_t i = 0; i < k; i++) {
      ko_ynode item;
      long d;
      ko_status st = ko_yaml_seq_at(n, i, &item, r->ctx);
      if (!st) st = ko_yaml_integer(&item, 1, 6, &d, r->ctx);
      if (st) return st;
      *mask |= 1u << (d - 1);
    }
    return KO_OK;
  }
  const char *s;
  ko_status st = ko_yaml_string(n, &s, r->ctx);
  if (st) return st;
  if (!strcmp(s, "all")) { *mask = KO_DOF_ALL; return KO_OK; }
  for (const char *p = s; *p; p++) {
    if (*p < '1' || *p > '6')
      return ko_yaml_fail(r->ctx, n,
                          "DOFs are digits 1..6 (1-3 translations, 4-6 rotations) or 'all', "
                          "found '%s'", s);
    *mask |= 1u << (*p - '1');
  }
  if (!*mask) return ko_yaml_fail(r->ctx, n, "the DOF list is empty");
  return KO_OK;
}

/* ---- materials and groups ---------------------------------------------- */

static const char *const material_keys[] = {"E_GPa", "nu", "G_GPa", "density_kg_m3",
                                            "yield_MPa", NULL};

/* Reads a material map into m over the values already in m (steel for a
 * definition, the current values for an override).  G = E / (2 (1 + nu));
 * a key left out keeps nu (so E alone rescales G). */
static ko_status parse_material(reader *r, const ko_ynode *n, ko_material *m) {
  ko_status st = ko_yaml_expect_map(n, material_keys, r->ctx);
  if (st) return st;
  double nu = m->E_Pa / (2.0 * m->G_Pa) - 1.0;
  ko_ynode vnu, vg;
  int has_nu = ko_yaml_get(n, "nu", &vnu), has_g = ko_yaml_get(n, "G_GPa", &vg);
  if (has_nu && has_g) return ko_yaml_fail(r->ctx, &vg, "give either nu or G_GPa, not both");
  if ((st = ko_yaml_opt_number(n, "E_GPa", KO_GPA, KO_Y_POSITIVE, &m->E_Pa, r->ctx)))
    return st;
  if (has_nu) {
    if ((st = ko_yaml_number(&vnu, 1.0, KO_Y_ANY, &nu, r->ctx))) return st;
    if (!(nu > -1.0 && nu < 0.5))
      return ko_yaml_fail(r->ctx, &vnu, "Poisson's ratio must lie in (-1, 0.5), found %g", nu);
  }
  if (has_g) {
    if ((st = ko_yaml_number(&vg, KO_GPA, KO_Y_POSITIVE, &m->G_Pa, r->ctx))) return st;
  } else {
    m->G_Pa = m->E_Pa / (2.0 * (1.0 + nu)); /* isotropic: G = E / (2 (1 + nu)) */
  }
  if ((st = ko_yaml_opt_number(n, "density_kg_m3", 1.0, KO_Y_POSITIVE, &m->rho_kg_per_m3,
                               r->ctx)))
    return st;
  return ko_yaml_opt_number(n, "yield_MPa", KO_MPA, KO_Y_POSITIVE, &m->yield_Pa, r->ctx);
}

static ko_status parse_materials(reader *r, const ko_ynode *map) {
  ko_status st = ko_yaml_is_map(map) ? KO_OK
                                     : ko_yaml_fail(r->ctx, map, "expected a mapping of materials");
  for (size_t i = 0; !st && i < ko_yaml_count(map); i++) {
    const char *key;
    ko_ynode v;
    if ((st = ko_yaml_map_at(map, i, &key, &v, r->ctx))) break;
    int k = find_material(r, key);
    rd_material *m;
    if (k < 0) {
      m = ko_fyaml_push(r, (void **)&r->mats, &r->n_mats, &r->cap_mats, sizeof *m);
      if (!m) return r->ctx->status;
      if ((st = copy_name(r, &v, key, m->m.name))) break;
    } else {
      m = &r->mats[k];
    }
    /* A definition starts from steel (DESIGN.md 3.1). */
    m->m.E_Pa = 206 * KO_GPA;
    m->m.G_Pa = m->m.E_Pa / 2.6;
    m->m.rho_kg_per_m3 = 7850;
    m->m.yield_Pa = 700 * KO_MPA;
    m->at = v;
    st = parse_material(r, &v, &m->m);
  }
  return st;
}

static const char *const group_keys[] = {"section", "od_mm", "t_mm", "b_mm", "h_mm",
                                         "material", "optional", "present", "parent", NULL};
static const char *const override_group_keys[] = {"od_mm", "t_mm", "b_mm", "h_mm",
                                                  "material", "present", NULL};

/* Checks the dimensions of a section, through its kind's row: each one
 * positive, and the wall-thickness rule (ko_section_wall_ok); reported at
 * node at. */
static ko_status check_section(reader *r, const ko_ynode *at, const ko_section *s) {
  const ko_section_ops *k = ko_section_ops_get(s->kind);
  if (!k) return ko_yaml_fail(r->ctx, at, "unknown section");
  for (size_t i = 0; i < k->n_dims; i++)
    if (!(ko_section_dim_m(s, i) > 0)) return ko_yaml_fail(r->ctx, at, "%s", k->needs);
  if (!ko_section_wall_ok(s))
    return ko_yaml_fail(r->ctx, at,
                        "t_mm (%g) must be less than od_mm/2 (%g): the tube would be solid",
                        s->t_m / KO_MM, 0.5 * s->od_m / KO_MM);
  return KO_OK;
}

/* Reads the section dimensions and material of a group map (definition or
 * override) into g. */
static ko_status parse_group_fields(reader *r, const ko_ynode *n, ko_group *g) {
  ko_ynode v;
  ko_status st;
  /* a dimension the section's kind does not have (a wall on a rectangle) */
  const ko_section_ops *ops = ko_section_ops_get(g->section.kind);
  static const char *const dims[] = {"od_mm", "t_mm", "b_mm", "h_mm"};
  for (size_t i = 0; ops && i < sizeof dims / sizeof *dims; i++) {
    if (!ko_yaml_get(n, dims[i], &v)) continue;
    int known = 0;
    for (size_t j = 0; j < ops->n_dims; j++) known |= !strcmp(ops->dim_key[j], dims[i]);
    if (!known)
      return ko_yaml_fail(r->ctx, &v, "a %s section has no %s (its dimensions: %s%s%s)",
                          ops->name, dims[i], ops->dim_key[0], ops->n_dims > 1 ? ", " : "",
                          ops->n_dims > 1 ? ops->dim_key[1] : "");
    double d;
    if ((st = ko_yaml_number(&v, KO_MM, KO_Y_POSITIVE, &d, r->ctx))) return st;
    if (d > KO_IO_MAX_SECTION_M)
      return ko_yaml_fail(r->ctx, &v, "%g mm is larger than the %g mm a kart's section may be",
                          d / KO_MM, KO_IO_MAX_SECTION_M / KO_MM);
  }
  if ((st = ko_yaml_opt_number(n, "od_mm", KO_MM, KO_Y_POSITIVE, &g->section.od_m, r->ctx)) ||
      (st = ko_yaml_opt_number(n, "t_mm", KO_MM, KO_Y_POSITIVE, &g->section.t_m, r->ctx)) ||
      (st = ko_yaml_opt_number(n, "b_mm", KO_MM, KO_Y_POSITIVE, &g->section.b_m, r->ctx)) ||
      (st = ko_yaml_opt_number(n, "h_mm", KO_MM, KO_Y_POSITIVE, &g->section.h_m, r->ctx)))
    return st;
  if (ko_yaml_get(n, "material", &v)) {
    const char *s;
    if ((st = ko_yaml_string(&v, &s, r->ctx))) return st;
    int k = find_material(r, s);
    if (k < 0)
      return ko_yaml_fail(r->ctx, &v, "material '%s' is not defined under 'materials'", s);
    g->material = k;
  }
  if (ko_yaml_get(n, "present", &v)) {
    int present;
    if ((st = ko_yaml_bool(&v, &present, r->ctx))) return st;
    if (!present && !g->optional)
      return ko_yaml_fail(r->ctx, &v,
                          "group '%s' is not optional: only a group with 'optional: true' "
                          "can be switched off", g->name);
    g->present = present;
  }
  return KO_OK;
}

/* "a, b, c": the names of the first n groups, for error messages. */
static void group_list(const reader *r, size_t n, char *list, size_t size) {
  size_t used = 0;
  list[0] = '\0';
  for (size_t j = 0; j < n && used < size; j++) {
    int w = snprintf(list + used, size - used, "%s%s", j ? ", " : "", r->groups[j].g.name);
    if (w > 0) used += (size_t)w;
  }
}

/* Bits of the dimensions of g's kind that map n sets (od_mm, t_mm, ...). */
static unsigned dims_given(const ko_ynode *n, const ko_group *g) {
  const ko_section_ops *ops = ko_section_ops_get(g->section.kind);
  unsigned bits = 0;
  ko_ynode v;
  for (size_t i = 0; ops && i < ops->n_dims; i++)
    if (ko_yaml_get(n, ops->dim_key[i], &v)) bits |= 1u << i;
  return bits;
}

/* The `parent` key of group map v (docs/frame-format.md, groups): the parent
 * must be defined above (in this file or a base) and not be g itself; g
 * takes its section kind and, unless set here, its material and every
 * dimension (resolved by resolve_group once all files are read).  *has is
 * 1 when v names a parent. */
static ko_status parse_group_parent(reader *r, const ko_ynode *v, rd_group *g, int *has) {
  ko_ynode vp, vs;
  *has = 0;
  if (!ko_yaml_get(v, "parent", &vp)) return KO_OK;
  const char *name;
  ko_status st = ko_yaml_string(&vp, &name, r->ctx);
  if (st) return st;
  int k = find_group(r, name);
  if (k < 0 || &r->groups[k] == g) {
    char list[512];
    group_list(r, (size_t)(g - r->groups), list, sizeof list);
    return ko_yaml_fail(r->ctx, &vp,
                        k < 0 ? "parent '%s' is not defined above this group (groups so far: %s)"
                              : "group '%s' cannot be its own parent (groups so far: %s)",
                        name, list);
  }
  if (ko_yaml_get(v, "section", &vs))
    return ko_yaml_fail(r->ctx, &vs, "a group with a parent takes the parent's section kind "
                        "(%s): leave out 'section'",
                        ko_section_ops_get(r->groups[k].g.section.kind)->name);
  snprintf(g->g.parent, sizeof g->g.parent, "%s", name);
  g->g.section.kind = r->groups[k].g.section.kind;
  g->g.material = r->groups[k].g.material;
  *has = 1;
  return KO_OK;
}

static ko_status parse_groups(reader *r, const ko_ynode *map) {
  if (!ko_yaml_is_map(map)) return ko_yaml_fail(r->ctx, map, "expected a mapping of groups");
  for (size_t i = 0; i < ko_yaml_count(map); i++) {
    const char *key;
    ko_ynode v, vs;
    ko_status st;
    if ((st = ko_yaml_map_at(map, i, &key, &v, r->ctx))) return st;
    if ((st = ko_yaml_expect_map(&v, group_keys, r->ctx))) return st;
    int k = find_group(r, key);
    rd_group *g;
    if (k < 0) {
      g = ko_fyaml_push(r, (void **)&r->groups, &r->n_groups, &r->cap_groups, sizeof *g);
      if (!g) return r->ctx->status;
    } else {
      g = &r->groups[k];
    }
    memset(&g->g, 0, sizeof g->g);
    if ((st = copy_name(r, &v, key, g->g.name))) return st;
    g->at = v;
    g->g.material = find_material(r, "steel");
    g->g.present = 1;
    g->own_material = 0;
    if ((st = ko_yaml_opt_bool(&v, "optional", &g->g.optional, r->ctx))) return st;
    int has_parent;
    if ((st = parse_group_parent(r, &v, g, &has_parent))) return st;
    if (has_parent) {
      /* dimensions and material resolved in build(), after the overrides */
      if ((st = parse_group_fields(r, &v, &g->g))) return st;
      const ko_section_ops *ops = ko_section_ops_get(g->g.section.kind);
      g->g.inherit = ((1u << ops->n_dims) - 1u) & ~dims_given(&v, &g->g);
      g->own_material = ko_yaml_get(&v, "material", &vs);
      continue;
    }
    int kind;
    if (ko_yaml_get(&v, "section", &vs)) {
      const char *names[KO_SECTION_NKINDS + 1] = {NULL};
      for (int j = 0; j < KO_SECTION_NKINDS; j++) names[j] = ko_section_ops_get(j)->name;
      if ((st = ko_yaml_choice(&vs, names, &kind, r->ctx))) return st;
    } else {
      /* no `section` key: the kind from the dimensions given (docs/frame-format.md) */
      ko_ynode tmp;
      kind = ko_yaml_get(&v, "b_mm", &tmp) || ko_yaml_get(&v, "h_mm", &tmp) ? KO_SECTION_RECT
             : ko_yaml_get(&v, "t_mm", &tmp)                               ? KO_SECTION_TUBE
                                                                           : KO_SECTION_BAR;
    }
    g->g.section.kind = (ko_section_kind)kind;
    if ((st = parse_group_fields(r, &v, &g->g))) return st;
    ko_ynode vt;
    if ((st = check_section(r, ko_yaml_get(&v, "t_mm", &vt) ? &vt : &v, &g->g.section)))
      return st;
  }
  return KO_OK;
}

/* ---- points, mesh, body, lists ----------------------------------------- */

static ko_status parse_points(reader *r, const ko_ynode *map, int override) {
  if (!ko_yaml_is_map(map)) return ko_yaml_fail(r->ctx, map, "expected a mapping of points");
  for (size_t i = 0; i < ko_yaml_count(map); i++) {
    const char *key;
    ko_ynode v;
    double xyz[3];
    ko_status st;
    if ((st = ko_yaml_map_at(map, i, &key, &v, r->ctx))) return st;
    if ((st = ko_yaml_numbers(&v, 3, KO_MM, xyz, r->ctx))) return st;
    for (int c = 0; c < 3; c++) {
      if (fabs(xyz[c]) <= KO_IO_MAX_COORD_M) continue;
      ko_ynode vc;
      if ((st = ko_yaml_seq_at(&v, (size_t)c, &vc, r->ctx))) return st;
      return ko_yaml_fail(r->ctx, &vc, "coordinate %g mm is beyond the %g m a kart frame may span",
                          xyz[c] / KO_MM, KO_IO_MAX_COORD_M);
    }
    int k = find_point(r, key);
    if (override && k < 0)
      return ko_yaml_fail(r->ctx, &v, "override of point '%s', which is not defined", key);
    rd_point *p;
    if (k < 0) {
      p = ko_fyaml_push(r, (void **)&r->pts, &r->n_pts, &r->cap_pts, sizeof *p);
      if (!p) return r->ctx->status;
      if ((st = copy_name(r, &v, key, p->name)) ||
          (st = names_add(r, &r->pt_names, r->pts[0].name, sizeof *r->pts, (int)(r->n_pts - 1))))
        return st;
    } else {
      p = &r->pts[k];
    }
    memcpy(p->xyz, xyz, sizeof xyz);
    p->at = v;
    p->node = -1;
  }
  return KO_OK;
}

static const char *const mesh_keys[] = {"element_length_mm", "max_bend_angle_deg", NULL};

static ko_status parse_mesh(reader *r, const ko_ynode *n) {
  ko_status st = ko_yaml_expect_map(n, mesh_keys, r->ctx);
  if (!st) st = ko_yaml_opt_number(n, "element_length_mm", KO_MM, KO_Y_POSITIVE, &r->h_m, r->ctx);
  if (!st)
    st = ko_yaml_opt_number(n, "max_bend_angle_deg", KO_DEG, KO_Y_POSITIVE, &r->max_bend_rad,
                            r->ctx);
  ko_ynode vb;
  if (!st && r->max_bend_rad > KO_PI / 2 && ko_yaml_get(n, "max_bend_angle_deg", &vb))
    st = ko_yaml_fail(r->ctx, &vb, "max_bend_angle_deg must be at most 90");
  if (!ko_yaml_get(n, "element_length_mm", &r->mesh_at) && !r->mesh_at.doc) r->mesh_at = *n;
  ko_yaml_get(n, "max_bend_angle_deg", &r->bend_at);
  return st;
}

static const char *const analysis_keys[] = {"beam_theory", NULL};

/* `analysis: {beam_theory: timoshenko | euler-bernoulli}` (docs/frame-format.md):
 * the frame's ko_frame.euler_bernoulli, the same switch as the command
 * line's --euler-bernoulli. */
static ko_status parse_analysis(reader *r, const ko_ynode *n) {
  static const char *const theory[] = {"timoshenko", "euler-bernoulli", NULL};
  ko_status st = ko_yaml_expect_map(n, analysis_keys, r->ctx);
  ko_ynode v;
  if (!st && ko_yaml_get(n, "beam_theory", &v))
    st = ko_yaml_choice(&v, theory, &r->euler_bernoulli, r->ctx);
  return st;
}

/* Appends the items of sequence n to a list of item nodes. */
static ko_status collect_seq(reader *r, const ko_ynode *n, ko_ynode **arr, size_t *cnt,
                             size_t *cap) {
  ko_status st = ko_yaml_expect_seq(n, r->ctx);
  for (size_t i = 0; !st && i < ko_yaml_count(n); i++) {
    ko_ynode *slot = ko_fyaml_push(r, (void **)arr, cnt, cap, sizeof *slot);
    if (!slot) return r->ctx->status;
    st = ko_yaml_seq_at(n, i, slot, r->ctx);
  }
  return st;
}

static ko_status collect_cases(reader *r, const ko_ynode *map) {
  if (!ko_yaml_is_map(map)) return ko_yaml_fail(r->ctx, map, "expected a mapping of load cases");
  for (size_t i = 0; i < ko_yaml_count(map); i++) {
    const char *key;
    ko_ynode v;
    ko_status st;
    if ((st = ko_yaml_map_at(map, i, &key, &v, r->ctx))) return st;
    rd_case *c = NULL;
    for (size_t k = 0; k < r->n_cases; k++)
      if (!strcmp(r->cases[k].name, key)) c = &r->cases[k];
    if (!c) {
      c = ko_fyaml_push(r, (void **)&r->cases, &r->n_cases, &r->cap_cases, sizeof *c);
      if (!c) return r->ctx->status;
      if ((st = copy_name(r, &v, key, c->name))) return st;
    }
    c->at = v;
  }
  return KO_OK;
}

/* ---- overrides ----------------------------------------------------------- */

static const char *const override_keys[] = {"groups", "materials", "points", "mesh",
                                            "masses", NULL};

/* Mass overrides are applied when the masses are built: remembered here. */
typedef struct rd_mass_override {
  char name[KO_NAME_MAX];
  ko_ynode at;
} rd_mass_override;

static ko_status apply_overrides(reader *r, const ko_ynode *n, rd_mass_override **mo,
                                 size_t *n_mo, size_t *cap_mo) {
  ko_status st = ko_yaml_expect_map(n, override_keys, r->ctx);
  ko_ynode v;
  if (st) return st;
  if (ko_yaml_get(n, "materials", &v)) {
    if (!ko_yaml_is_map(&v)) return ko_yaml_fail(r->ctx, &v, "expected a mapping of materials");
    for (size_t i = 0; i < ko_yaml_count(&v); i++) {
      const char *key;
      ko_ynode m;
      if ((st = ko_yaml_map_at(&v, i, &key, &m, r->ctx))) return st;
      int k = find_material(r, key);
      if (k < 0) return ko_yaml_fail(r->ctx, &m, "override of unknown material '%s'", key);
      if ((st = parse_material(r, &m, &r->mats[k].m))) return st;
    }
  }
  if (ko_yaml_get(n, "groups", &v)) {
    if (!ko_yaml_is_map(&v)) return ko_yaml_fail(r->ctx, &v, "expected a mapping of groups");
    for (size_t i = 0; i < ko_yaml_count(&v); i++) {
      const char *key;
      ko_ynode g;
      if ((st = ko_yaml_map_at(&v, i, &key, &g, r->ctx))) return st;
      int k = find_group(r, key);
      if (k < 0) {
        char list[512];
        group_list(r, r->n_groups, list, sizeof list);
        return ko_yaml_fail(r->ctx, &g, "override of unknown group '%s' (groups: %s)", key,
                            list);
      }
      if ((st = ko_yaml_expect_map(&g, override_group_keys, r->ctx))) return st;
      rd_group *rg = &r->groups[k];
      if ((st = parse_group_fields(r, &g, &rg->g))) return st;
      ko_ynode vt;
      if (rg->g.parent[0]) { /* the dimensions set here are its own from now on */
        rg->g.inherit &= ~dims_given(&g, &rg->g);
        if (ko_yaml_get(&g, "material", &vt)) rg->own_material = 1;
        continue;
      }
      if ((st = check_section(r, ko_yaml_get(&g, "t_mm", &vt) ? &vt : &g, &rg->g.section)))
        return st;
    }
  }
  if (ko_yaml_get(n, "points", &v) && (st = parse_points(r, &v, 1))) return st;
  if (ko_yaml_get(n, "mesh", &v) && (st = parse_mesh(r, &v))) return st;
  if (ko_yaml_get(n, "masses", &v)) {
    if (!ko_yaml_is_map(&v)) return ko_yaml_fail(r->ctx, &v, "expected a mapping of masses");
    for (size_t i = 0; i < ko_yaml_count(&v); i++) {
      const char *key;
      ko_ynode m;
      if ((st = ko_yaml_map_at(&v, i, &key, &m, r->ctx))) return st;
      rd_mass_override *o = ko_fyaml_push(r, (void **)mo, n_mo, cap_mo, sizeof *o);
      if (!o) return r->ctx->status;
      if ((st = copy_name(r, &m, key, o->name))) return st;
      o->at = m;
    }
  }
  return KO_OK;
}

static const char *const tube_keys[] = {"name", "group", "from", "to", "path",
                                        "bend_radius_mm", "arc", "ref",
                                        "element_length_mm", NULL};
static const char *const arc_keys[] = {"from", "through", "to", NULL};

/* The pieces of a tube given as a `path` (node vp) of key points with an
 * optional `bend_radius_mm` (node vr, or NULL): one radius for every interior
 * point or one per interior point, 0 for a sharp corner; the polyline with
 * its bends is built by ko_mesh_build_polyline. */
static ko_status parse_path(reader *r, const ko_ynode *n, const ko_ynode *vp, const ko_ynode *vr) {
  ko_ctx *ctx = r->ctx;
  ko_status st = KO_OK;
  size_t np = ko_yaml_count(vp);
  if (!ko_yaml_is_seq(vp) || np < 2)
    return ko_yaml_fail(ctx, vp, "a path is a list of at least two point names");
  double(*P)[3] = ko_calloc(ctx, np, sizeof *P);
  int *pid = ko_calloc(ctx, np, sizeof *pid);
  double *R = ko_calloc(ctx, np, sizeof *R);
  if (!P || !pid || !R) st = ctx->status;
  for (size_t i = 0; !st && i < np; i++) {
    ko_ynode item;
    if (!(st = ko_yaml_seq_at(vp, i, &item, ctx)) &&
        !(st = ko_fyaml_point_ref(r, &item, &pid[i])))
      memcpy(P[i], r->pts[pid[i]].xyz, sizeof P[i]);
  }
  if (!st && vr) {
    if (ko_yaml_is_seq(vr)) {
      /* one radius per interior corner */
      if (ko_yaml_count(vr) != np - 2)
        st = ko_yaml_fail(ctx, vr, "give one bend radius per interior point of the path "
                          "(%zu), or one for all", np - 2);
      for (size_t i = 0; !st && i + 2 < np; i++) {
        ko_ynode item;
        if (!(st = ko_yaml_seq_at(vr, i, &item, ctx)))
          st = ko_yaml_number(&item, KO_MM, KO_Y_NONNEG, &R[i + 1], ctx);
      }
    } else {
      double R0 = 0;
      st = ko_yaml_number(vr, KO_MM, KO_Y_NONNEG, &R0, ctx);
      for (size_t i = 1; !st && i + 1 < np; i++) R[i] = R0;
    }
  }
  if (!st) st = ko_mesh_build_polyline(r, n, vp, (const double(*)[3])P, pid, np, R);
  ko_free(P);
  ko_free(pid);
  ko_free(R);
  return st;
}

static ko_status parse_tube(reader *r, const ko_ynode *n, size_t index) {
  ko_ctx *ctx = r->ctx;
  ko_status st = ko_yaml_expect_map(n, tube_keys, ctx);
  if (st) return st;
  rd_tube *t = ko_fyaml_push(r, (void **)&r->tubes, &r->n_tubes, &r->cap_tubes, sizeof *t);
  if (!t) return ctx->status;
  t->at = *n;
  ko_ynode v, vp, va, vf, vt;
  const char *s;
  if (ko_yaml_get(n, "name", &v)) {
    if ((st = ko_yaml_string(&v, &s, ctx)) || (st = copy_name(r, &v, s, t->name))) return st;
    if (names_find(&r->tube_names, r->tubes[0].name, sizeof *r->tubes, t->name) >= 0)
      return ko_yaml_fail(ctx, &v, "a tube named '%s' is already defined", t->name);
  } else {
    snprintf(t->name, sizeof t->name, "tube%zu", index + 1);
  }
  if ((st = names_add(r, &r->tube_names, r->tubes[0].name, sizeof *r->tubes,
                      (int)(r->n_tubes - 1))))
    return st;
  if ((st = ko_yaml_require(n, "group", &v, ctx)) || (st = ko_yaml_string(&v, &s, ctx)))
    return st;
  t->group = find_group(r, s);
  if (t->group < 0) return ko_yaml_fail(ctx, &v, "group '%s' is not defined under 'groups'", s);
  if (ko_yaml_get(n, "ref", &v)) {
    if ((st = ko_yaml_numbers(&v, 3, 1.0, t->ref, ctx))) return st;
    if (!(ko_vec3_norm(t->ref) > 0))
      return ko_yaml_fail(ctx, &v, "the orientation vector must not be zero");
    t->has_ref = 1;
  }
  if ((st = ko_yaml_opt_number(n, "element_length_mm", KO_MM, KO_Y_POSITIVE, &t->h_m, ctx)))
    return st;
  int has_from = ko_yaml_get(n, "from", &vf), has_to = ko_yaml_get(n, "to", &vt);
  int has_path = ko_yaml_get(n, "path", &vp), has_arc = ko_yaml_get(n, "arc", &va);
  int kinds = (has_from || has_to) + has_path + has_arc;
  if (kinds != 1)
    return ko_yaml_fail(ctx, n, "a tube needs exactly one of 'from'+'to' (straight), 'path' "
                        "(bent polyline) or 'arc'");
  ko_ynode vr;
  int has_r = ko_yaml_get(n, "bend_radius_mm", &vr);
  if (has_r && !has_path)
    return ko_yaml_fail(ctx, &vr, "bend_radius_mm belongs to a tube with a 'path'");
  t->first_piece = r->n_pieces;
  if (has_from || has_to) {
    int a = -1, b = -1;
    if (!has_from || !has_to)
      return ko_yaml_fail(ctx, n, "a straight tube needs both 'from' and 'to'");
    if ((st = ko_fyaml_point_ref(r, &vf, &a)) || (st = ko_fyaml_point_ref(r, &vt, &b))) return st;
    if (ko_mesh_dist(r->pts[a].xyz, r->pts[b].xyz) <= KO_MERGE_TOL_M)
      return ko_yaml_fail(ctx, &vt, "tube '%s' has zero length: '%s' and '%s' coincide",
                          t->name, r->pts[a].name, r->pts[b].name);
    if ((st = ko_mesh_add_straight(r, r->pts[a].xyz, r->pts[b].xyz))) return st;
  } else if (has_arc) {
    int a, b, c;
    ko_ynode x;
    if ((st = ko_yaml_expect_map(&va, arc_keys, ctx))) return st;
    if ((st = ko_yaml_require(&va, "from", &x, ctx)) || (st = ko_fyaml_point_ref(r, &x, &a)) ||
        (st = ko_yaml_require(&va, "through", &x, ctx)) || (st = ko_fyaml_point_ref(r, &x, &b)) ||
        (st = ko_yaml_require(&va, "to", &x, ctx)) || (st = ko_fyaml_point_ref(r, &x, &c)))
      return st;
    if (ko_mesh_dist(r->pts[a].xyz, r->pts[c].xyz) <= KO_MERGE_TOL_M ||
        ko_mesh_dist(r->pts[a].xyz, r->pts[b].xyz) <= KO_MERGE_TOL_M)
      return ko_yaml_fail(ctx, &va, "tube '%s' has zero length: its arc points coincide",
                          t->name);
    rd_piece p;
    if ((st = ko_mesh_make_arc3(r, &va, r->pts[a].xyz, r->pts[b].xyz, r->pts[c].xyz, &p)))
      return st;
    if ((st = ko_mesh_add_piece(r, &p))) return st;
  } else {
    if ((st = parse_path(r, n, &vp, has_r ? &vr : NULL))) return st;
  }
  t = &r->tubes[r->n_tubes - 1];
  t->n_pieces = r->n_pieces - t->first_piece;
  double L = 0;
  for (size_t i = 0; i < t->n_pieces; i++)
    L += ko_mesh_piece_length(&r->pieces[t->first_piece + i]);
  if (!(L > KO_MERGE_TOL_M)) return ko_yaml_fail(ctx, n, "tube '%s' has zero length", t->name);
  return KO_OK;
}

/* ---- links, body, masses, cases ---------------------------------------- */

static const char *const link_keys[] = {"name", "independent", "dependent", "dofs", NULL};

static ko_status build_link(reader *r, const ko_ynode *n, const char *default_name,
                            const char *indep_key, const char *dep_key) {
  ko_ctx *ctx = r->ctx;
  ko_ynode vi, vd, v;
  ko_rigid_link l;
  memset(&l, 0, sizeof l);
  ko_status st;
  const char *s;
  snprintf(l.name, sizeof l.name, "%s", default_name);
  if (ko_yaml_get(n, "name", &v) &&
      ((st = ko_yaml_string(&v, &s, ctx)) || (st = copy_name(r, &v, s, l.name))))
    return st;
  if ((st = ko_yaml_require(n, indep_key, &vi, ctx)) ||
      (st = ko_mesh_point_ref_node(r, &vi, &l.independent)))
    return st;
  if ((st = ko_yaml_require(n, dep_key, &vd, ctx))) return st;
  l.dofs = KO_DOF_ALL;
  if (ko_yaml_get(n, "dofs", &v) && (st = parse_dofs(r, &v, &l.dofs))) return st;
  size_t nd = ko_yaml_is_seq(&vd) ? ko_yaml_count(&vd) : 1;
  if (ko_yaml_is_seq(&vd) && !nd) return ko_yaml_fail(ctx, &vd, "the list of points is empty");
  l.dependent = ko_calloc(ctx, nd, sizeof *l.dependent);
  if (!l.dependent) return ctx->status;
  l.n_dependent = nd;
  for (size_t i = 0; !st && i < nd; i++) {
    ko_ynode item = vd;
    if (ko_yaml_is_seq(&vd)) st = ko_yaml_seq_at(&vd, i, &item, ctx);
    if (!st) st = ko_mesh_point_ref_node(r, &item, &l.dependent[i]);
    if (!st && l.dependent[i] == l.independent)
      st = ko_yaml_fail(ctx, &item, "a link cannot tie a point to itself");
  }
  if (!st) st = ko_frame_add_link(r->f, &l, NULL, ctx);
  ko_free(l.dependent);
  return st;
}

/* One entry of `bodies`: a mass body's reference point hung on its
 * attachment points by a distributing link (DESIGN.md 3.1, docs/fem.md 2.1a);
 * `clamp: true` makes its reference the node the hub compliance clamps. */
static const char *const bodies_keys[] = {"name", "point", "attach", "weights", "clamp", NULL};

static ko_status build_body(reader *r, const ko_ynode *n, size_t index, int *clamped) {
  ko_ctx *ctx = r->ctx;
  ko_ynode v;
  char def[KO_NAME_MAX];
  snprintf(def, sizeof def, "body%zu", index + 1);
  ko_status st = ko_yaml_expect_map(n, bodies_keys, ctx);
  if (!st) st = build_link(r, n, def, "point", "attach");
  if (st) return st;
  ko_rigid_link *l = &r->f->links[r->f->n_links - 1];
  l->kind = KO_LINK_DISTRIBUTING;
  l->body = 1;
  if (ko_yaml_get(n, "weights", &v)) {
    l->weight = ko_calloc(ctx, l->n_dependent, sizeof *l->weight);
    if (!l->weight) return ctx->status;
    if ((st = ko_yaml_numbers(&v, l->n_dependent, 1.0, l->weight, ctx))) return st;
  }
  if ((st = ko_yaml_require(n, "attach", &v, ctx))) return st;
  double *G = ko_calloc(ctx, 18 * l->n_dependent, sizeof *G);
  if (!G) return ctx->status;
  ko_ctx check;
  ko_ctx_init(&check);
  st = ko_link_distributing_matrix(r->f, l, G, &check);
  ko_free(G);
  if (st) return ko_yaml_fail(ctx, &v, "%s", check.message);
  int clamp = 0;
  if ((st = ko_yaml_opt_bool(n, "clamp", &clamp, ctx))) return st;
  if (clamp) {
    if (*clamped) return ko_yaml_fail(ctx, n, "only one body may have clamp: true");
    *clamped = 1;
    r->f->body_node = l->independent;
  }
  return KO_OK;
}

/* The bodies list (after `body`, whose point a clamped body replaces). */
static ko_status build_bodies(reader *r) {
  int clamped = 0;
  for (size_t i = 0; i < r->n_body_nodes; i++) {
    ko_status st = build_body(r, &r->body_nodes[i], i, &clamped);
    if (st) return st;
  }
  if (clamped && r->has_body)
    return ko_yaml_fail(r->ctx, &r->body, "a frame has either `body` or a body in `bodies` "
                        "with clamp: true, not both");
  return KO_OK;
}

static const char *const body_keys[] = {"point", "attach", "dofs", NULL};
static const char *const mass_keys[] = {"name", "at", "mass_kg", "inertia_kg_m2", "bare", NULL};
static const char *const mass_override_keys[] = {"mass_kg", "inertia_kg_m2", NULL};

static ko_status mass_values(reader *r, const ko_ynode *n, ko_lumped_mass *m) {
  ko_ynode v;
  ko_status st = ko_yaml_opt_number(n, "mass_kg", 1.0, KO_Y_NONNEG, &m->m_kg, r->ctx);
  if (!st && ko_yaml_get(n, "inertia_kg_m2", &v)) {
    st = ko_yaml_numbers(&v, 3, 1.0, m->I_kg_m2, r->ctx);
    for (int k = 0; !st && k < 3; k++)
      if (m->I_kg_m2[k] < 0) st = ko_yaml_fail(r->ctx, &v, "inertias must not be negative");
  }
  return st;
}

static ko_status build_mass(reader *r, const ko_ynode *n, size_t index) {
  ko_ctx *ctx = r->ctx;
  ko_lumped_mass m;
  memset(&m, 0, sizeof m);
  ko_ynode v;
  const char *s;
  ko_status st = ko_yaml_expect_map(n, mass_keys, ctx);
  if (st) return st;
  snprintf(m.name, sizeof m.name, "mass%zu", index + 1);
  if (ko_yaml_get(n, "name", &v) &&
      ((st = ko_yaml_string(&v, &s, ctx)) || (st = copy_name(r, &v, s, m.name))))
    return st;
  for (size_t i = 0; i < r->f->n_masses; i++)
    if (!strcmp(r->f->masses[i].name, m.name))
      return ko_yaml_fail(ctx, n, "a mass named '%s' is already defined", m.name);
  if ((st = ko_yaml_require(n, "at", &v, ctx)) || (st = ko_mesh_point_ref_node(r, &v, &m.node)))
    return st;
  if ((st = ko_yaml_require(n, "mass_kg", &v, ctx)) || (st = mass_values(r, n, &m)) ||
      (st = ko_yaml_opt_bool(n, "bare", &m.bare, ctx)))
    return st;
  return ko_frame_add_mass(r->f, &m, NULL, ctx);
}

static const char *const case_keys[] = {"supports", "loads", "measure", "torsion", "bare",
                                        NULL};
static const char *const support_keys[] = {"at", "dofs", NULL};
static const char *const load_keys[] = {"at", "force_N", "moment_Nm", NULL};
static const char *const torsion_keys[] = {"at", "lever_arm_mm", NULL};

static ko_status build_case(reader *r, const rd_case *rc) {
  ko_ctx *ctx = r->ctx;
  const ko_ynode *n = &rc->at;
  ko_status st = ko_yaml_expect_map(n, case_keys, ctx);
  if (st) return st;
  ko_load_case *c;
  if ((st = ko_frame_add_case(r->f, rc->name, &c, ctx))) return st;
  ko_ynode v, item, x;
  if ((st = ko_yaml_opt_bool(n, "bare", &c->bare, ctx))) return st;
  if (ko_yaml_get(n, "supports", &v)) {
    if ((st = ko_yaml_expect_seq(&v, ctx))) return st;
    for (size_t i = 0; i < ko_yaml_count(&v); i++) {
      int node;
      unsigned dofs;
      if ((st = ko_yaml_seq_at(&v, i, &item, ctx)) ||
          (st = ko_yaml_expect_map(&item, support_keys, ctx)) ||
          (st = ko_yaml_require(&item, "at", &x, ctx)) ||
          (st = ko_mesh_point_ref_node(r, &x, &node)) ||
          (st = ko_yaml_require(&item, "dofs", &x, ctx)) || (st = parse_dofs(r, &x, &dofs)) ||
          (st = ko_case_add_support(c, node, dofs, ctx)))
        return st;
    }
  }
  if (ko_yaml_get(n, "loads", &v)) {
    if ((st = ko_yaml_expect_seq(&v, ctx))) return st;
    for (size_t i = 0; i < ko_yaml_count(&v); i++) {
      int node;
      double fv[6] = {0};
      if ((st = ko_yaml_seq_at(&v, i, &item, ctx)) ||
          (st = ko_yaml_expect_map(&item, load_keys, ctx)) ||
          (st = ko_yaml_require(&item, "at", &x, ctx)) ||
          (st = ko_mesh_point_ref_node(r, &x, &node)))
        return st;
      int any = 0;
      if (ko_yaml_get(&item, "force_N", &x)) {
        if ((st = ko_yaml_numbers(&x, 3, 1.0, fv, ctx))) return st;
        any = 1;
      }
      if (ko_yaml_get(&item, "moment_Nm", &x)) {
        if ((st = ko_yaml_numbers(&x, 3, 1.0, fv + 3, ctx))) return st;
        any = 1;
      }
      if (!any) return ko_yaml_fail(ctx, &item, "a load needs force_N and/or moment_Nm");
      if ((st = ko_case_add_load(c, node, fv, ctx))) return st;
    }
  }
  if (ko_yaml_get(n, "measure", &v)) {
    if (!ko_yaml_is_map(&v))
      return ko_yaml_fail(ctx, &v, "measure is a mapping of label: point name");
    for (size_t i = 0; i < ko_yaml_count(&v); i++) {
      const char *label;
      int node;
      char buf[KO_NAME_MAX];
      if ((st = ko_yaml_map_at(&v, i, &label, &item, ctx)) ||
          (st = copy_name(r, &item, label, buf)) ||
          (st = ko_mesh_point_ref_node(r, &item, &node)) ||
          (st = ko_case_add_measure(c, buf, node, ctx)))
        return st;
    }
  }
  if (ko_yaml_get(n, "torsion", &v)) {
    if ((st = ko_yaml_expect_map(&v, torsion_keys, ctx)) ||
        (st = ko_yaml_require(&v, "at", &x, ctx)) ||
        (st = ko_mesh_point_ref_node(r, &x, &c->torsion_node)) ||
        (st = ko_yaml_req_number(&v, "lever_arm_mm", KO_MM, KO_Y_POSITIVE, &c->lever_arm_m, ctx)))
      return st;
  }
  if (!c->n_supports && !c->n_loads)
    return ko_yaml_fail(ctx, n, "load case '%s' has neither supports nor loads", rc->name);
  return KO_OK;
}

/* ---- the reader ------------------------------------------------------------ */

static const char *const root_keys[] = {"name", "description", "extend", "mesh", "materials",
                                        "groups", "points", "tubes", "links", "body",
                                        "bodies", "masses", "cases", "overrides", "vehicle",
                                        "analysis", NULL};
static const char *const hub_names[KO_NWHEELS] = {"hub_fl", "hub_fr", "hub_rl", "hub_rr"};

static void reader_free(reader *r) {
  ko_free(r->pts);
  ko_free(r->pt_names.slot);
  ko_free(r->tube_names.slot);
  ko_free(r->groups);
  ko_free(r->mats);
  ko_free(r->tube_nodes);
  ko_free(r->link_nodes);
  ko_free(r->mass_nodes);
  ko_free(r->body_nodes);
  ko_free(r->cases);
  ko_free(r->tubes);
  ko_free(r->pieces);
  ko_free(r->bucket);
  ko_free(r->next);
  ko_free(r->origin);
}

static ko_status read_chain(reader *r, const ko_yaml_chain *chain, rd_mass_override **mo,
                            size_t *n_mo, size_t *cap_mo) {
  ko_ctx *ctx = r->ctx;
  ko_status st = KO_OK;
  for (size_t d = 0; d < chain->n; d++) {
    ko_ynode root, v;
    if ((st = ko_yaml_root(chain->docs[d], &root, ctx))) return st;
    if ((st = ko_yaml_expect_map(&root, root_keys, ctx))) return st;
    r->root_last = root;
    if (ko_yaml_get(&root, "name", &v)) {
      const char *s;
      if ((st = ko_yaml_string(&v, &s, ctx)) || (st = copy_name(r, &v, s, r->name))) return st;
    }
    if (ko_yaml_get(&root, "description", &v) && !ko_yaml_is_scalar(&v))
      return ko_yaml_fail(ctx, &v, "description is a string");
    if (ko_yaml_get(&root, "mesh", &v) && (st = parse_mesh(r, &v))) return st;
    if (ko_yaml_get(&root, "analysis", &v) && (st = parse_analysis(r, &v))) return st;
    if (ko_yaml_get(&root, "materials", &v) && (st = parse_materials(r, &v))) return st;
    if (ko_yaml_get(&root, "groups", &v) && (st = parse_groups(r, &v))) return st;
    if (ko_yaml_get(&root, "points", &v)) {
      if ((st = parse_points(r, &v, 0))) return st;
      r->points_at = v;
      r->has_points_at = 1;
    }
    if (ko_yaml_get(&root, "tubes", &v) &&
        (st = collect_seq(r, &v, &r->tube_nodes, &r->n_tube_nodes, &r->cap_tube_nodes)))
      return st;
    if (ko_yaml_get(&root, "links", &v) &&
        (st = collect_seq(r, &v, &r->link_nodes, &r->n_link_nodes, &r->cap_link_nodes)))
      return st;
    if (ko_yaml_get(&root, "bodies", &v) &&
        (st = collect_seq(r, &v, &r->body_nodes, &r->n_body_nodes, &r->cap_body_nodes)))
      return st;
    if (ko_yaml_get(&root, "masses", &v) &&
        (st = collect_seq(r, &v, &r->mass_nodes, &r->n_mass_nodes, &r->cap_mass_nodes)))
      return st;
    if (ko_yaml_get(&root, "cases", &v) && (st = collect_cases(r, &v))) return st;
    if (ko_yaml_get(&root, "body", &v)) {
      r->body = v;
      r->has_body = 1;
    }
    /* `vehicle` belongs to the vehicle reader: accepted and skipped here. */
    if (ko_yaml_get(&root, "overrides", &v) && (st = apply_overrides(r, &v, mo, n_mo, cap_mo)))
      return st;
  }
  return st;
}

/* Group i with a parent: its inherited dimensions and material from the
 * parent's resolved ones (the parent first, depth at most n_groups: deeper
 * is a loop of parents), then the section checked at the group's entry. */
static ko_status resolve_group(reader *r, size_t i, size_t depth) {
  rd_group *g = &r->groups[i];
  if (!g->g.parent[0]) return KO_OK;
  if (depth > r->n_groups)
    return ko_yaml_fail(r->ctx, &g->at, "the parents of group '%s' form a loop (parent '%s')",
                        g->g.name, g->g.parent);
  int k = find_group(r, g->g.parent);
  ko_status st = resolve_group(r, (size_t)k, depth + 1);
  if (st) return st;
  const rd_group *p = &r->groups[k];
  if (p->g.section.kind != g->g.section.kind)
    return ko_yaml_fail(r->ctx, &g->at, "group '%s' is a %s, its parent '%s' now a %s",
                        g->g.name, ko_section_ops_get(g->g.section.kind)->name, p->g.name,
                        ko_section_ops_get(p->g.section.kind)->name);
  const ko_section_ops *ops = ko_section_ops_get(g->g.section.kind);
  for (size_t d = 0; d < ops->n_dims; d++)
    if (g->g.inherit >> d & 1u)
      ko_section_set_dim_m(&g->g.section, d, ko_section_dim_m(&p->g.section, d));
  if (!g->own_material) g->g.material = p->g.material;
  ko_ynode vt;
  return check_section(r, ko_yaml_get(&g->at, "t_mm", &vt) ? &vt : &g->at, &g->g.section);
}

static ko_status build(reader *r, const rd_mass_override *mo, size_t n_mo) {
  ko_ctx *ctx = r->ctx;
  ko_status st;
  /* materials and groups */
  for (size_t i = 0; i < r->n_mats; i++)
    if ((st = ko_frame_add_material(r->f, &r->mats[i].m, NULL, ctx))) return st;
  for (size_t i = 0; i < r->n_groups; i++)
    if ((st = resolve_group(r, i, 0))) return st;
  for (size_t i = 0; i < r->n_groups; i++)
    if ((st = ko_frame_add_group(r->f, &r->groups[i].g, NULL, ctx))) return st;
  /* hubs must be defined */
  for (int w = 0; w < KO_NWHEELS; w++) {
    if (find_point(r, hub_names[w]) >= 0) continue;
    const ko_ynode *at = r->has_points_at ? &r->points_at : &r->root_last;
    ko_ynode here = *at;
    snprintf(here.keypath, sizeof here.keypath, "points.%s", hub_names[w]);
    return ko_yaml_fail(ctx, &here, "missing hub point '%s': the four hub centres hub_fl, "
                        "hub_fr, hub_rl, hub_rr must be defined under 'points'", hub_names[w]);
  }
  /* geometry and mesh */
  for (size_t i = 0; i < r->n_tube_nodes; i++)
    if ((st = parse_tube(r, &r->tube_nodes[i], i))) return st;
  if ((st = ko_mesh_split_at_points(r))) return st;
  r->n_bucket = 1024;
  r->bucket = ko_calloc(ctx, r->n_bucket, sizeof *r->bucket);
  if (!r->bucket) return ctx->status;
  for (size_t i = 0; i < r->n_bucket; i++) r->bucket[i] = -1;
  if ((st = ko_mesh_tubes(r))) return st;
  for (size_t q = 0; q < r->n_pts; q++) r->pts[q].node = ko_mesh_node_find(r, r->pts[q].xyz);
  /* hubs, body, links, masses, cases (creating nodes at off-tube points) */
  for (int w = 0; w < KO_NWHEELS; w++)
    if ((st = ko_mesh_point_node(r, find_point(r, hub_names[w]), &r->f->hub[w]))) return st;
  if (r->has_body) {
    ko_ynode v;
    if ((st = ko_yaml_expect_map(&r->body, body_keys, ctx)) ||
        (st = ko_yaml_require(&r->body, "point", &v, ctx)) ||
        (st = ko_mesh_point_ref_node(r, &v, &r->f->body_node)))
      return st;
    if (ko_yaml_get(&r->body, "attach", &v)) {
      ko_ynode mapn = r->body;
      if ((st = build_link(r, &mapn, "body_spider", "point", "attach"))) return st;
      r->f->links[r->f->n_links - 1].body = 1;
    }
  }
  if ((st = build_bodies(r))) return st;
  for (size_t i = 0; i < r->n_link_nodes; i++) {
    char def[KO_NAME_MAX];
    snprintf(def, sizeof def, "link%zu", i + 1);
    if ((st = ko_yaml_expect_map(&r->link_nodes[i], link_keys, ctx)) ||
        (st = build_link(r, &r->link_nodes[i], def, "independent", "dependent")))
      return st;
  }
  for (size_t i = 0; i < r->n_mass_nodes; i++)
    if ((st = build_mass(r, &r->mass_nodes[i], i))) return st;
  for (size_t i = 0; i < n_mo; i++) {
    ko_lumped_mass *m = NULL;
    for (size_t k = 0; k < r->f->n_masses; k++)
      if (!strcmp(r->f->masses[k].name, mo[i].name)) m = &r->f->masses[k];
    if (!m) return ko_yaml_fail(ctx, &mo[i].at, "override of unknown mass '%s'", mo[i].name);
    if ((st = ko_yaml_expect_map(&mo[i].at, mass_override_keys, ctx)) ||
        (st = mass_values(r, &mo[i].at, m)))
      return st;
  }
  for (size_t i = 0; i < r->n_cases; i++)
    if ((st = build_case(r, &r->cases[i]))) return st;
  /* named points: every key point that has a node */
  for (size_t q = 0; q < r->n_pts; q++)
    if (r->pts[q].node >= 0 && (st = ko_frame_add_point(r->f, r->pts[q].name, r->pts[q].node, ctx)))
      return st;
  return ko_mesh_check_connected(r);
}

static ko_status read_frame(const char *path, const ko_io_frame_options *opt,
                            const ko_io_point_move *moves, size_t n_moves, ko_frame **out,
                            ko_ctx *ctx) {
  *out = NULL;
  if (opt && !(opt->element_length_scale >= 0 && isfinite(opt->element_length_scale)))
    return ko_fail(ctx, KO_ERR_USAGE, "element_length_scale must be a positive number");
  reader r;
  memset(&r, 0, sizeof r);
  r.ctx = ctx;
  r.opt = opt;
  r.h_m = KO_DEFAULT_ELEMENT_M;
  r.max_bend_rad = KO_DEFAULT_MAX_BEND_DEG * KO_DEG;
  rd_mass_override *mo = NULL;
  size_t n_mo = 0, cap_mo = 0;
  ko_yaml_chain chain = {0};
  ko_status st = ko_yaml_chain_load(path, "extend", &chain, ctx);
  if (st) goto done;
  /* the default material */
  rd_material *steel = ko_fyaml_push(&r, (void **)&r.mats, &r.n_mats, &r.cap_mats, sizeof *steel);
  if (!steel) { st = ctx->status; goto done; }
  snprintf(steel->m.name, sizeof steel->m.name, "steel");
  steel->m.E_Pa = 206 * KO_GPA;
  steel->m.G_Pa = steel->m.E_Pa / 2.6;
  steel->m.rho_kg_per_m3 = 7850;
  steel->m.yield_Pa = 700 * KO_MPA;
  if ((st = read_chain(&r, &chain, &mo, &n_mo, &cap_mo))) goto done;
  for (size_t i = 0; i < n_moves; i++) {
    int k = find_point(&r, moves[i].name);
    if (k < 0) {
      st = ko_yaml_fail(ctx, r.has_points_at ? &r.points_at : &r.root_last,
                        "no key point '%s' to move (a set-up variable moves the frame's "
                        "own points)", moves[i].name);
      goto done;
    }
    for (int c = 0; c < 3; c++) r.pts[k].xyz[c] += moves[i].d_m[c];
  }
  if ((st = ko_frame_create(&r.f, ctx))) goto done;
  if (!r.name[0]) {
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    snprintf(r.name, sizeof r.name, "%s", base);
    char *dot = strrchr(r.name, '.');
    if (dot && dot != r.name) *dot = '\0';
  }
  snprintf(r.f->name, sizeof r.f->name, "%s", r.name);
  r.f->euler_bernoulli = r.euler_bernoulli;
  if ((st = build(&r, mo, n_mo))) goto done;
  *out = r.f;
  r.f = NULL;
done:
  ko_frame_destroy(&r.f);
  ko_free(mo);
  reader_free(&r);
  ko_yaml_chain_free(&chain);
  return st;
}

ko_status ko_io_read_frame_opts(const char *path, const ko_io_frame_options *opt,
                                ko_frame **out, ko_ctx *ctx) {
  return read_frame(path, opt, NULL, 0, out, ctx);
}

ko_status ko_io_read_frame_moved(const char *path, const ko_io_point_move *moves,
                                 size_t n_moves, ko_frame **out, ko_ctx *ctx) {
  return read_frame(path, NULL, moves, n_moves, out, ctx);
}

ko_status ko_io_read_frame(const char *path, ko_frame **out, ko_ctx *ctx) {
  return read_frame(path, NULL, NULL, 0, out, ctx);
}
