/* Non-dominated archive and filter: hand-made fronts with dominated, weakly
 * dominated and duplicate points; random sets checked against the brute-force
 * definition (nothing kept is dominated, everything dropped is weakly
 * dominated by something kept); the archive is independent of insertion
 * order; knee point of a known front. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "optim/pareto.h"
#include "test_util.h"

static void hand(void) {
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  /* 0 (1,3) front; 1 (2,2) front; 2 (3,1) front; 3 (2.5,2.5) dominated;
   * 4 (1,4) weakly dominated by 0 (equal f1); 5 (2,2) duplicate of 1;
   * 6 (NaN,0) dropped; 7 (0.5, 5) front */
  const double f[] = {1, 3, 2, 2, 3, 1, 2.5, 2.5, 1, 4, 2, 2, NAN, 0, 0.5, 5};
  size_t keep[8], nk = 99;
  KO_CHECK_OK(ko_pareto_filter(f, 8, 2, 0, 0, keep, &nk, &ctx), &ctx);
  KO_CHECK(nk == 4);
  size_t want[4] = {0, 1, 2, 7};
  for (size_t i = 0; i < 4 && i < nk; i++) KO_CHECK(keep[i] == want[i]);

  /* tolerance: (1, 3+1e-12) is weakly dominated by (1, 3) only with atol */
  const double g[] = {1, 3, 1 + 1e-12, 3 - 1e-12};
  KO_CHECK_OK(ko_pareto_filter(g, 2, 2, 0, 0, keep, &nk, &ctx), &ctx);
  KO_CHECK(nk == 2);
  KO_CHECK_OK(ko_pareto_filter(g, 2, 2, 0, 1e-9, keep, &nk, &ctx), &ctx);
  KO_CHECK(nk == 1 && keep[0] == 0);

  /* three objectives */
  const double h[] = {0, 1, 1, 1, 0, 1, 1, 1, 0, 1, 1, 1, 0.5, 0.5, 0.5, 0, 1, 1.5};
  KO_CHECK_OK(ko_pareto_filter(h, 6, 3, 0, 0, keep, &nk, &ctx), &ctx);
  KO_CHECK(nk == 4);
  size_t want3[4] = {0, 1, 2, 4};
  for (size_t i = 0; i < 4 && i < nk; i++) KO_CHECK(keep[i] == want3[i]);

  KO_CHECK(ko_pareto_dominates(f + 2, f + 6, 2));
  KO_CHECK(!ko_pareto_dominates(f + 2, f + 10, 2)); /* equal */
  KO_CHECK(ko_pareto_weakly_dominates(f + 2, f + 10, 2, 0, 0));
  KO_CHECK(!ko_pareto_weakly_dominates(f, f + 2, 2, 0, 0));

  ko_ctx_init(&ctx);
  KO_CHECK(ko_pareto_filter(f, 8, 1, 0, 0, keep, &nk, &ctx) == KO_ERR_INPUT);
  ko_pareto_archive *a = NULL;
  ko_ctx_init(&ctx);
  KO_CHECK(ko_pareto_archive_create(2, -1, 0, &a, &ctx) == KO_ERR_INPUT && !a);

  /* archive: ids, order by f1, hypervolume */
  ko_ctx_init(&ctx);
  KO_CHECK_OK(ko_pareto_archive_create(2, 0, 0, &a, &ctx), &ctx);
  int acc = -1;
  for (long i = 0; i < 8; i++) {
    KO_CHECK_OK(ko_pareto_archive_insert(a, f + 2 * i, 100 + i, &acc, &ctx), &ctx);
    if (i == 3 || i == 4 || i == 5 || i == 6) KO_CHECK(acc == 0);
  }
  KO_CHECK(ko_pareto_archive_size(a) == 4);
  long wid[4] = {107, 100, 101, 102};
  for (size_t i = 0; i < 4; i++) KO_CHECK(ko_pareto_archive_id(a, i) == wid[i]);
  KO_CHECK_CLOSE(ko_pareto_archive_point(a, 0)[0], 0.5, 0, 0);
  const double ref[2] = {4, 6};
  double hv = 0;
  KO_CHECK_OK(ko_pareto_archive_hypervolume(a, ref, &hv, &ctx), &ctx);
  /* (0.5,5): 3.5*1; (1,3): 3*2; (2,2): 2*1; (3,1): 1*1 */
  KO_CHECK_CLOSE(hv, 3.5 + 6 + 2 + 1, 0, 1e-14);
  /* a newcomer that dominates everything evicts all */
  const double best[2] = {0, 0};
  KO_CHECK_OK(ko_pareto_archive_insert(a, best, 1, &acc, &ctx), &ctx);
  KO_CHECK(acc == 1 && ko_pareto_archive_size(a) == 1);
  ko_pareto_archive_destroy(&a);
  KO_CHECK(a == NULL);
  ko_pareto_archive_destroy(&a);
}

static void random_sets(void) {
  srand(11);
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  for (int trial = 0; trial < 100; trial++) {
    int m = 2 + trial % 2;
    size_t n = 1 + (size_t)(rand() % 60);
    double f[180];
    for (size_t i = 0; i < n * (size_t)m; i++) f[i] = (double)(rand() % 6);
    size_t keep[60], nk;
    KO_CHECK_OK(ko_pareto_filter(f, n, m, 0, 0, keep, &nk, &ctx), &ctx);
    char kept[60] = {0};
    for (size_t i = 0; i < nk; i++) kept[keep[i]] = 1;
    for (size_t i = 0; i < n; i++) {
      if (kept[i]) { /* not weakly dominated by any other kept, not dominated by anyone */
        for (size_t k = 0; k < n; k++) {
          if (k == i) continue;
          KO_CHECK(!ko_pareto_dominates(f + k * m, f + i * m, m));
          if (kept[k]) KO_CHECK(!ko_pareto_weakly_dominates(f + k * m, f + i * m, m, 0, 0));
        }
      } else { /* dropped: weakly dominated by a kept point */
        int found = 0;
        for (size_t k = 0; k < n; k++)
          if (kept[k] && ko_pareto_weakly_dominates(f + k * m, f + i * m, m, 0, 0)) found = 1;
        KO_CHECK(found);
      }
    }
    /* archive built in reverse order holds the same objective vectors */
    ko_pareto_archive *a = NULL;
    KO_CHECK_OK(ko_pareto_archive_create(m, 0, 0, &a, &ctx), &ctx);
    for (size_t i = n; i-- > 0;)
      KO_CHECK_OK(ko_pareto_archive_insert(a, f + i * m, (long)i, NULL, &ctx), &ctx);
    KO_CHECK(ko_pareto_archive_size(a) == nk);
    for (size_t i = 0; i < ko_pareto_archive_size(a); i++) {
      int match = 0;
      for (size_t k = 0; k < nk; k++)
        if (!memcmp(ko_pareto_archive_point(a, i), f + keep[k] * m, sizeof(double) * m))
          match = 1;
      KO_CHECK(match);
    }
    ko_pareto_archive_destroy(&a);
  }
}

static void knee(void) {
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  const double f[] = {0, 10, 1, 3, 2, 1, 4, 0};
  size_t k = 99;
  KO_CHECK_OK(ko_pareto_knee(f, 4, 2, &k, &ctx), &ctx);
  /* normalised: (0,1) (0.25,0.3) (0.5,0.1) (1,0): distances^2 .1525 .26 -> index 1 */
  KO_CHECK(k == 1);
  KO_CHECK_OK(ko_pareto_knee(f, 0, 2, &k, &ctx), &ctx);
  KO_CHECK(k == (size_t)-1);
}

int main(void) {
  hand();
  random_sets();
  knee();
  return ko_test_result();
}
