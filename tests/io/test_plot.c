/* ko_plot_write_png: a valid PNG of the expected pixel size (IHDR chunk),
 * non-finite values and log axes handled, bad arguments and unwritable paths
 * reported. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "io/io.h"
#include "test_util.h"

/* Reads the PNG signature and IHDR; returns 0 and the size when valid. */
static int png_size(const char *path, unsigned *w, unsigned *h, long *bytes) {
  FILE *in = fopen(path, "rb");
  if (!in) return -1;
  unsigned char b[33];
  size_t got = fread(b, 1, sizeof b, in);
  fseek(in, 0, SEEK_END);
  *bytes = ftell(in);
  fclose(in);
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (got != sizeof b || memcmp(b, sig, 8) || memcmp(b + 12, "IHDR", 4)) return -1;
  unsigned len = (unsigned)b[8] << 24 | (unsigned)b[9] << 16 | (unsigned)b[10] << 8 | b[11];
  if (len != 13) return -1;
  *w = (unsigned)b[16] << 24 | (unsigned)b[17] << 16 | (unsigned)b[18] << 8 | b[19];
  *h = (unsigned)b[20] << 24 | (unsigned)b[21] << 16 | (unsigned)b[22] << 8 | b[23];
  return 0;
}

int main(void) {
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  enum { N = 200 };
  double t[N], y1[N], y2[N], y3[N];
  for (int i = 0; i < N; i++) {
    t[i] = 0.01 * i;
    y1[i] = sin(2 * KO_PI * t[i]);
    y2[i] = i == 50 ? NAN : 0.5 * cos(2 * KO_PI * t[i]); /* a gap */
    y3[i] = i == 0 ? 0.0 : exp(-3.0 * t[i]) * 1e3;       /* 0 on a log axis: skipped */
  }
  y1[10] = INFINITY;
  ko_plot_series s1[2] = {{"steer (deg)", t, y1, N, KO_PLOT_LINE},
                          {"yaw rate (rad/s)", t, y2, N, KO_PLOT_LINE_POINTS}};
  ko_plot_series s2[1] = {{"decay", t, y3, N, KO_PLOT_POINTS}};
  ko_plot_note note = {0.25, 1.0, "peak"};
  ko_plot_span span = {0.5, 0.8};
  ko_plot panels[2];
  memset(panels, 0, sizeof panels);
  panels[0].title = "Sine steer";
  panels[0].xlabel = "time (s)";
  panels[0].ylabel = "value";
  panels[0].series = s1;
  panels[0].n_series = 2;
  panels[0].notes = &note;
  panels[0].n_notes = 1;
  panels[0].spans = &span;
  panels[0].n_spans = 1;
  panels[1].title = "Log axis";
  panels[1].xlabel = "time (s)";
  panels[1].ylabel = "amplitude (N)";
  panels[1].logy = 1;
  panels[1].series = s2;
  panels[1].n_series = 1;

  unsigned w = 0, h = 0;
  long bytes = 0;
  remove("test_plot_2x1.png");
  KO_CHECK_OK(ko_plot_write_png("test_plot_2x1.png", panels, 2, 2, 1, &ctx), &ctx);
  KO_CHECK(png_size("test_plot_2x1.png", &w, &h, &bytes) == 0);
  KO_CHECK(w == 1000);
  KO_CHECK(h == 1400);
  KO_CHECK(bytes > 10000); /* something was drawn, not a blank page */

  /* side by side, and a single panel */
  KO_CHECK_OK(ko_plot_write_png("test_plot_1x2.png", panels, 2, 1, 2, &ctx), &ctx);
  KO_CHECK(png_size("test_plot_1x2.png", &w, &h, &bytes) == 0);
  KO_CHECK(w == 2000 && h == 700);
  KO_CHECK_OK(ko_plot_write_png("test_plot_1.png", panels, 1, 1, 1, &ctx), &ctx);
  KO_CHECK(png_size("test_plot_1.png", &w, &h, &bytes) == 0);
  KO_CHECK(w == 1000 && h == 700);

  /* an empty panel (no data) still gives a framed plot */
  ko_plot empty;
  memset(&empty, 0, sizeof empty);
  empty.title = "nothing";
  KO_CHECK_OK(ko_plot_write_png("test_plot_empty.png", &empty, 1, 1, 1, &ctx), &ctx);
  KO_CHECK(png_size("test_plot_empty.png", &w, &h, &bytes) == 0);

  /* bad arguments and paths */
  ko_ctx_clear(&ctx);
  KO_CHECK(ko_plot_write_png("/nonexistent-dir/x.png", panels, 1, 1, 1, &ctx) == KO_ERR_IO);
  KO_CHECK(strstr(ctx.message, "/nonexistent-dir/x.png") != NULL);
  ko_ctx_clear(&ctx);
  KO_CHECK(ko_plot_write_png("test_plot_bad.png", panels, 2, 1, 1, &ctx) == KO_ERR_USAGE);
  ko_ctx_clear(&ctx);
  ko_plot_series broken = {"x", NULL, y1, 3, KO_PLOT_LINE};
  ko_plot bad = panels[0];
  bad.series = &broken;
  bad.n_series = 1;
  KO_CHECK(ko_plot_write_png("test_plot_bad.png", &bad, 1, 1, 1, &ctx) == KO_ERR_INPUT);
  return ko_test_result();
}
