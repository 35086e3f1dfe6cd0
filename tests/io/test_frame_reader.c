/* The frame reader on a small valid frame (tests/data/frames/small.yaml):
 * node and element counts worked out by hand, merged nodes where tubes meet,
 * tube splitting at key points, the bent-tube geometry (tangent length
 * R tan(theta/2), arc length R theta) against its analytic value, masses per
 * group against A L rho, and an extending file with overrides. */
#include <math.h>
#include <string.h>

#include "fem/fem.h"
#include "io/io.h"
#include "test_util.h"

static const ko_member *member(const ko_frame *f, const char *name) {
  for (size_t i = 0; i < f->n_members; i++)
    if (!strcmp(f->members[i].name, name)) return &f->members[i];
  return NULL;
}

static double member_length(const ko_frame *f, const ko_member *m) {
  double L = 0;
  for (size_t e = m->first_element; e < m->first_element + m->n_elements; e++)
    L += ko_element_length(f, e);
  return L;
}

static double tube_area(double od, double t) {
  return KO_PI / 4 * (od * od - (od - 2 * t) * (od - 2 * t));
}

int main(void) {
  char path[1024];
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_frame *f = NULL;
  KO_CHECK_OK(ko_io_read_frame(ko_test_path("tests/data/frames/small.yaml", path, sizeof path),
                               &f, &ctx), &ctx);
  if (!f) return ko_test_result();

  /* Counts by hand (element length 100 mm, arcs at most 15 deg per element):
   * front 3+5+3, left split at a0 and ml 2+3+5, right split at mr 5+5,
   * rear 6, cross 6, loop (half circle) 12, axle split at the bearings
   * 1+6+1, posts 1+1: 65 elements.  Nodes: 74 tube ends and interiors
   * minus 11 shared joints, plus hub_fl, hub_fr and the body node: 66. */
  KO_CHECK(f->n_elements == 65);
  KO_CHECK(f->n_nodes == 66);
  KO_CHECK(f->n_members == 9);
  KO_CHECK(f->n_groups == 4);
  KO_CHECK(f->n_materials == 2);
  KO_CHECK(!strcmp(f->name, "small"));
  KO_CHECK(member(f, "front") && member(f, "front")->n_elements == 11);
  KO_CHECK(member(f, "left") && member(f, "left")->n_elements == 10);
  KO_CHECK(member(f, "loop") && member(f, "loop")->n_elements == 12);
  KO_CHECK(member(f, "axle") && member(f, "axle")->n_elements == 8);

  /* Merged nodes: the joint rl is one node shared by left, rear and post_l;
   * ml (on the left rail's interior) is the end of the cross tube. */
  int rl = ko_frame_find_point(f, "rl"), ml = ko_frame_find_point(f, "ml");
  int bl = ko_frame_find_point(f, "bl");
  KO_CHECK(rl >= 0 && ml >= 0 && bl >= 0);
  int uses_rl = 0, uses_ml = 0, uses_bl = 0;
  for (size_t e = 0; e < f->n_elements; e++) {
    uses_rl += f->elements[e].n1 == rl || f->elements[e].n2 == rl;
    uses_ml += f->elements[e].n1 == ml || f->elements[e].n2 == ml;
    uses_bl += f->elements[e].n1 == bl || f->elements[e].n2 == bl;
  }
  KO_CHECK(uses_rl == 3); /* left, rear, post_l */
  KO_CHECK(uses_ml == 3); /* two halves of left, cross */
  KO_CHECK(uses_bl == 3); /* post_l, two pieces of the axle */
  /* no two nodes closer than the merge tolerance */
  int close_pairs = 0;
  for (size_t i = 0; i < f->n_nodes; i++)
    for (size_t j = i + 1; j < f->n_nodes; j++) {
      double d[3];
      ko_vec3_sub(f->xyz[i], f->xyz[j], d);
      close_pairs += ko_vec3_norm(d) < 1e-6;
    }
  KO_CHECK(close_pairs == 0);
  /* the bend corner is geometry only: no node there */
  KO_CHECK(ko_frame_find_point(f, "corner") < 0);

  /* Bent tube fl -> corner -> fr, R = 100 mm: legs of 360.555 mm, deflection
   * theta = acos(5/13), tangent length T = R tan(theta/2) = 66.667 mm. */
  double R = 0.1, leg = sqrt(0.2 * 0.2 + 0.3 * 0.3), th = acos(5.0 / 13.0);
  double T = R * tan(th / 2);
  KO_VALIDATE("io", "bend tangent length R tan(theta/2) vs hand figure 200/3 mm (m)", T, 0.2 / 3.0,
              1e-12, 0, "hand calculation");
  const ko_member *front = member(f, "front");
  /* 3 straight elements, 5 chords of the arc, 3 straight */
  double want_front = 2 * (leg - T) + 5 * 2 * R * sin(th / 10);
  KO_VALIDATE("io", "bent front tube meshed length, 5 chords on the arc (m)",
              member_length(f, front), want_front, 1e-12, 0,
              "closed form 2 (leg - R tan(theta/2)) + 10 R sin(theta/10)");
  /* half-circle arc, 12 chords */
  KO_VALIDATE("io", "half-circle loop meshed length, 12 chords (m)",
              member_length(f, member(f, "loop")), 12 * 2 * 0.1 * sin(KO_PI / 24), 1e-12, 0,
              "closed form 24 R sin(pi/24)");
  /* every arc node lies on the circle of radius 100 mm centred at (-200, 200) */
  const ko_member *loop = member(f, "loop");
  for (size_t e = loop->first_element; e < loop->first_element + loop->n_elements; e++) {
    const double *x = f->xyz[f->elements[e].n2];
    KO_CHECK_CLOSE(hypot(x[0] + 0.2, x[1] - 0.2), 0.1, 1e-12, 0);
  }

  /* Mass per group: A L rho from the meshed lengths and by hand. */
  double gm[4], total;
  KO_CHECK_OK(ko_frame_group_masses(f, gm, &total, &ctx), &ctx);
  int g_main = ko_frame_find_group(f, "main"), g_axle = ko_frame_find_group(f, "axle");
  int g_bar = ko_frame_find_group(f, "bar"), g_plate = ko_frame_find_group(f, "plate");
  double L_main = want_front + 1.0 + 1.0 + 0.6 + 12 * 2 * 0.1 * sin(KO_PI / 24);
  KO_VALIDATE("io", "group mass, main tubes 30x2 steel (kg)", gm[g_main],
              tube_area(0.030, 0.002) * L_main * 7850, 1e-12, 0, "A L rho");
  KO_VALIDATE("io", "group mass, axle tube 40x3 steel (kg)", gm[g_axle],
              tube_area(0.040, 0.003) * 0.8 * 7850, 1e-12, 0, "A L rho");
  KO_VALIDATE("io", "group mass, round aluminium bar 20 mm (kg)", gm[g_bar],
              KO_PI * 0.01 * 0.01 * 0.6 * 2700, 1e-12, 0, "A L rho");
  KO_VALIDATE("io", "group mass, steel plate 40x5 (kg)", gm[g_plate], 0.040 * 0.005 * 0.1 * 7850,
              1e-12, 0, "A L rho");
  KO_CHECK_CLOSE(total, gm[0] + gm[1] + gm[2] + gm[3], 1e-14, 0);
  /* hand figure for the axle: 348.72 mm^2 x 800 mm x 7850 kg/m^3 = 2.18994 kg */
  KO_VALIDATE("io", "group mass, axle tube vs hand figure (kg)", gm[g_axle], 2.18994, 1e-5, 0,
              "hand calculation 348.72 mm^2 x 800 mm x 7850 kg/m^3");

  /* Materials: alu with G = E / (2 (1 + nu)); default steel. */
  int alu = ko_frame_find_material(f, "alu"), steel = ko_frame_find_material(f, "steel");
  KO_CHECK(alu >= 0 && steel >= 0);
  KO_CHECK_CLOSE(f->materials[alu].G_Pa, 70e9 / 2.66, 1e-12, 0);
  KO_CHECK_CLOSE(f->materials[steel].E_Pa, 206e9, 1e-15, 0);
  KO_CHECK_CLOSE(f->materials[steel].G_Pa, 206e9 / 2.6, 1e-12, 0);
  KO_CHECK(f->groups[g_bar].optional && f->groups[g_bar].present);
  KO_CHECK(f->groups[g_plate].section.kind == KO_SECTION_RECT);

  /* Hubs, body, links, masses, cases. */
  KO_CHECK(f->hub[KO_FL] == ko_frame_find_point(f, "hub_fl") && f->hub[KO_FL] >= 0);
  KO_CHECK(f->hub[KO_RR] == ko_frame_find_point(f, "hub_rr") && f->hub[KO_RR] >= 0);
  KO_CHECK(f->body_node == ko_frame_find_point(f, "body") && f->body_node >= 0);
  KO_CHECK(f->n_links == 3);
  KO_CHECK(!strcmp(f->links[0].name, "body_spider") && f->links[0].n_dependent == 2 &&
           f->links[0].dofs == (KO_DOF_TX | KO_DOF_TY | KO_DOF_TZ));
  KO_CHECK(f->links[0].independent == f->body_node && f->links[0].body);
  KO_CHECK(!f->links[1].body);
  KO_CHECK(f->links[1].dofs == KO_DOF_ALL && f->links[1].dependent[0] == f->hub[KO_FL]);
  KO_CHECK(f->n_masses == 2 && f->masses[0].m_kg == 75 && !f->masses[0].bare &&
           f->masses[1].bare && f->masses[0].I_kg_m2[2] == 7);
  const ko_load_case *c = ko_frame_find_case(f, "twist");
  KO_CHECK(c != NULL);
  if (c) {
    KO_CHECK(c->bare);
    KO_CHECK(c->n_supports == 2 && c->supports[0].dofs == KO_DOF_ALL);
    KO_CHECK(c->n_loads == 1 && c->loads[0].f[2] == -100);
    KO_CHECK(c->n_measure == 2 && !strcmp(c->measure_names[1], "right"));
    KO_CHECK(c->torsion_node == ko_frame_find_point(f, "fl"));
    KO_CHECK_CLOSE(c->lever_arm_m, 0.3, 1e-15, 0);
  }

  /* Refinement: element length x0.5 doubles straight-part elements; the
   * meshed half circle converges to pi R. */
  ko_frame *fine = NULL;
  ko_io_frame_options opt = {0.01};
  KO_CHECK_OK(ko_io_read_frame_opts(path, &opt, &fine, &ctx), &ctx);
  if (fine) {
    KO_CHECK(member(fine, "axle")->n_elements == 800);
    KO_VALIDATE("io", "half-circle loop meshed length at 10 mm elements vs arc pi R (m)",
                member_length(fine, member(fine, "loop")), KO_PI * 0.1, 1e-5, 0,
                "analytic arc length R theta");
    KO_VALIDATE("io", "bent front tube length at 10 mm elements vs tangents + arc R theta (m)",
                member_length(fine, member(fine, "front")), 2 * (leg - T) + R * th, 1e-5, 0,
                "analytic arc length R theta");
  }
  ko_frame_destroy(&fine);

  /* An extending file with overrides. */
  ko_frame *soft = NULL;
  KO_CHECK_OK(ko_io_read_frame(ko_test_path("tests/data/frames/small-soft.yaml", path,
                                            sizeof path), &soft, &ctx), &ctx);
  if (soft) {
    int gm_ = ko_frame_find_group(soft, "main"), gb = ko_frame_find_group(soft, "bar");
    KO_CHECK(!strcmp(soft->name, "small-soft"));
    KO_CHECK_CLOSE(soft->groups[gm_].section.od_m, 0.028, 1e-15, 0);
    KO_CHECK_CLOSE(soft->groups[gm_].section.t_m, 0.0015, 1e-15, 0);
    KO_CHECK(!soft->groups[gb].present);
    KO_CHECK(soft->n_elements > f->n_elements); /* 50 mm elements */
    KO_CHECK(soft->n_nodes - soft->n_elements == f->n_nodes - f->n_elements); /* same topology */
    KO_CHECK_CLOSE(soft->materials[ko_frame_find_material(soft, "alu")].E_Pa, 72e9, 1e-15, 0);
    KO_CHECK_CLOSE(soft->materials[ko_frame_find_material(soft, "alu")].G_Pa, 72e9 / 2.66,
                   1e-12, 0);
    KO_CHECK_CLOSE(soft->xyz[soft->hub[KO_FL]][1], 0.42, 1e-15, 0);
    KO_CHECK(soft->masses[0].m_kg == 80);
    double sm[4], st;
    KO_CHECK_OK(ko_frame_group_masses(soft, sm, &st, &ctx), &ctx);
    KO_CHECK(sm[gb] == 0); /* absent group weighs nothing */
  }
  ko_frame_destroy(&soft);
  ko_frame_destroy(&f);

  /* An extending file with definitions: appended tubes and masses, a group
   * and a case replaced as a whole, a new case. */
  ko_frame *plus = NULL;
  KO_CHECK_OK(ko_io_read_frame(ko_test_path("tests/data/frames/small-plus.yaml", path,
                                            sizeof path), &plus, &ctx), &ctx);
  if (plus) {
    KO_CHECK(!strcmp(plus->name, "small")); /* the base's name is kept */
    KO_CHECK(plus->n_members == 11 && member(plus, "nose_r") != NULL);
    /* the nose legs: 424.264 mm each at 100 mm elements, 5 elements and 4
     * interior nodes each, plus the nose node */
    KO_CHECK(plus->n_elements == 65 + 10);
    KO_CHECK(plus->n_nodes == 66 + 9);
    int gp = ko_frame_find_group(plus, "plate");
    KO_CHECK_CLOSE(plus->groups[gp].section.b_m, 0.05, 1e-15, 0);
    KO_CHECK_CLOSE(plus->groups[gp].section.h_m, 0.006, 1e-15, 0);
    KO_CHECK(plus->n_masses == 3 && !strcmp(plus->masses[2].name, "ballast"));
    KO_CHECK(plus->n_cases == 2);
    const ko_load_case *tw = ko_frame_find_case(plus, "twist");
    KO_CHECK(tw && tw->n_supports == 1 && tw->loads[0].f[2] == -50 && tw->torsion_node < 0 &&
             !tw->bare);
    const ko_load_case *pu = ko_frame_find_case(plus, "push");
    KO_CHECK(pu && pu->loads[0].node == ko_frame_find_point(plus, "nose"));
  }
  ko_frame_destroy(&plus);

  /* Allocation failure at every allocation of reading the extending file:
   * always KO_ERR_NOMEM, never a frame, nothing leaked (ASan build). */
  ko_test_path("tests/data/frames/small-soft.yaml", path, sizeof path);
  ko_ctx_init(&ctx);
  KO_CHECK_OK(ko_io_read_frame(path, &soft, &ctx), &ctx);
  long n_alloc = ctx.alloc_count;
  ko_frame_destroy(&soft);
  KO_CHECK(n_alloc > 50);
  int bad = 0;
  for (long k = 1; k <= n_alloc; k++) {
    ko_ctx_init(&ctx);
    ctx.fail_alloc_after = k;
    ko_frame *g = NULL;
    ko_status st = ko_io_read_frame(path, &g, &ctx);
    if (st != KO_ERR_NOMEM || g != NULL) bad++;
    ko_frame_destroy(&g);
  }
  KO_CHECK(bad == 0);
  return ko_test_result();
}
