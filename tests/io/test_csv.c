/* ko_csv_write: names and units rows, numbers read back bit for bit,
 * quoting, non-finite values, unwritable paths. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/io.h"
#include "test_util.h"

int main(void) {
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  const char *names[3] = {"t", "F_z1", "note, quoted"};
  const char *units[3] = {"s", "N", "-"};
  enum { R = 50, C = 3 };
  double data[R * C];
  for (int r = 0; r < R; r++) {
    data[r * C + 0] = 0.001 * r;
    data[r * C + 1] = 1.0 / 3.0 * r + KO_PI * 1e-7;
    data[r * C + 2] = r % 2 ? -DBL_MIN * r : DBL_MAX / (r + 1);
  }
  data[7 * C + 1] = NAN;
  data[8 * C + 1] = -INFINITY;
  KO_CHECK_OK(ko_csv_write("test_csv_out.csv", names, units, C, data, R, &ctx), &ctx);

  FILE *in = fopen("test_csv_out.csv", "r");
  KO_CHECK(in != NULL);
  if (in) {
    char line[4096];
    KO_CHECK(fgets(line, sizeof line, in) && !strcmp(line, "t,F_z1,\"note, quoted\"\n"));
    KO_CHECK(fgets(line, sizeof line, in) && !strcmp(line, "s,N,-\n"));
    int rows = 0, exact = 0;
    while (fgets(line, sizeof line, in)) {
      char *p = line;
      for (int c = 0; c < C; c++) {
        char *end;
        double v = strtod(p, &end);
        KO_CHECK(end != p);
        double want = data[rows * C + c];
        if ((isnan(want) && isnan(v)) || memcmp(&v, &want, sizeof v) == 0) exact++;
        p = *end == ',' ? end + 1 : end;
      }
      rows++;
    }
    fclose(in);
    KO_CHECK(rows == R);
    KO_CHECK(exact == R * C); /* every value bit for bit */
  }

  /* no units: an empty units row */
  KO_CHECK_OK(ko_csv_write("test_csv_nounits.csv", names, NULL, 2, data, 1, &ctx), &ctx);
  in = fopen("test_csv_nounits.csv", "r");
  if (in) {
    char line[256];
    KO_CHECK(fgets(line, sizeof line, in) && !strcmp(line, "t,F_z1\n"));
    KO_CHECK(fgets(line, sizeof line, in) && !strcmp(line, ",\n"));
    KO_CHECK(fgets(line, sizeof line, in) && !strncmp(line, "0,", 2));
    KO_CHECK(strtod(line + 2, NULL) == data[1]);
    fclose(in);
  }

  ko_ctx_clear(&ctx);
  KO_CHECK(ko_csv_write("/nonexistent-dir/out.csv", names, units, C, data, R, &ctx) ==
           KO_ERR_IO);
  KO_CHECK(strstr(ctx.message, "/nonexistent-dir/out.csv") != NULL);
  ko_ctx_clear(&ctx);
  KO_CHECK(ko_csv_write("test_csv_bad.csv", names, units, 0, data, R, &ctx) == KO_ERR_USAGE);
  return ko_test_result();
}
