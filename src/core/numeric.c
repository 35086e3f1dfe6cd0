/* Small numerical helpers: vector norms, closeness, the clock. */
#include "core/core.h"

#include <math.h>
#include <time.h>

double ko_vec3_norm(const double a[3]) { return sqrt(ko_vec3_dot(a, a)); }

double ko_vec3_normalize(double a[3]) {
  double n = ko_vec3_norm(a);
  if (n > 0) { a[0] /= n; a[1] /= n; a[2] /= n; }
  return n;
}

int ko_close(double a, double b, double rtol, double atol) {
  if (isnan(a) || isnan(b)) return 0;
  if (a == b) return 1;
  if (isinf(a) || isinf(b)) return 0;
  double scale = fmax(fabs(a), fabs(b));
  return fabs(a - b) <= atol + rtol * scale;
}

double ko_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
