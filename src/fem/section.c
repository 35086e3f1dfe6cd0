/* Cross-section properties of tubes, round bars and rectangles. */
#include "fem/fem.h"

#include <math.h>

/* Torsion constant of a solid b x h rectangle (Roark, 7th ed., Table 10.7,
 * case 4): J = a b^3 [16/3 - 3.36 (b/a)(1 - b^4/(12 a^4))] with 2a, 2b the
 * long and short sides. */
static double rect_torsion(double w, double h) {
  double a = 0.5 * fmax(w, h), b = 0.5 * fmin(w, h);
  return a * b * b * b * (16.0 / 3.0 - 3.36 * (b / a) * (1.0 - pow(b / a, 4) / 12.0));
}

ko_status ko_section_props_compute(const ko_section *s, ko_section_props *out, ko_ctx *ctx) {
  *out = (ko_section_props){0};
  switch (s->kind) {
  case KO_SECTION_TUBE: {
    double ro = 0.5 * s->od_m, t = s->t_m;
    if (!(ro > 0) || !(t > 0) || !isfinite(ro) || !isfinite(t))
      return ko_fail(ctx, KO_ERR_INPUT, "tube needs a positive diameter and wall");
    if (!(t < ro))
      return ko_fail(ctx, KO_ERR_INPUT,
                     "tube wall %.3g mm is not less than the outer radius %.3g mm", t / KO_MM,
                     ro / KO_MM);
    double ri = ro - t;
    out->A_m2 = KO_PI * (ro * ro - ri * ri);
    out->Iy_m4 = out->Iz_m4 = 0.25 * KO_PI * (pow(ro, 4) - pow(ri, 4));
    out->J_m4 = 2.0 * out->Iy_m4;
    out->Asy_m2 = out->Asz_m2 = 0.5 * out->A_m2;
    out->cy_m = out->cz_m = out->ct_m = ro;
    return KO_OK;
  }
  case KO_SECTION_BAR: {
    double r = 0.5 * s->od_m;
    if (!(r > 0) || !isfinite(r))
      return ko_fail(ctx, KO_ERR_INPUT, "bar needs a positive diameter");
    out->A_m2 = KO_PI * r * r;
    out->Iy_m4 = out->Iz_m4 = 0.25 * KO_PI * pow(r, 4);
    out->J_m4 = 2.0 * out->Iy_m4;
    out->Asy_m2 = out->Asz_m2 = 0.9 * out->A_m2;
    out->cy_m = out->cz_m = out->ct_m = r;
    return KO_OK;
  }
  case KO_SECTION_RECT: {
    double w = s->b_m, h = s->h_m;
    if (!(w > 0) || !(h > 0) || !isfinite(w) || !isfinite(h))
      return ko_fail(ctx, KO_ERR_INPUT, "rectangle needs a positive width and height");
    out->A_m2 = w * h;
    out->Iy_m4 = w * h * h * h / 12.0;
    out->Iz_m4 = h * w * w * w / 12.0;
    out->J_m4 = rect_torsion(w, h);
    out->Asy_m2 = out->Asz_m2 = 5.0 / 6.0 * out->A_m2;
    out->cy_m = 0.5 * w;
    out->cz_m = 0.5 * h;
    out->ct_m = 0.5 * fmax(w, h);
    return KO_OK;
  }
  }
  return ko_fail(ctx, KO_ERR_INPUT, "unknown section kind %d", (int)s->kind);
}
