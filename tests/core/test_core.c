/* Core: status table, error context formatting, allocation hook, ko_close. */
#include <math.h>
#include <string.h>

#include "test_util.h"

int main(void) {
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  KO_CHECK(ko_status_exit_code(KO_OK) == 0);
  KO_CHECK(ko_status_exit_code(KO_ERR_INPUT) == 2);
  KO_CHECK(ko_status_exit_code(KO_ERR_MECHANISM) == 1);
  KO_CHECK(!strcmp(ko_status_name(KO_ERR_ROLLOVER), "KO_ERR_ROLLOVER"));

  /* First failure wins; the formatted line names file, line, column, key. */
  ko_fail_at(&ctx, KO_ERR_INPUT, "kart.yaml", 12, 5, "groups.rails.t_mm", "too thick");
  ko_fail(&ctx, KO_ERR_SOLVER, "later");
  char buf[512];
  ko_ctx_format(&ctx, buf, sizeof buf);
  KO_CHECK(ctx.status == KO_ERR_INPUT);
  KO_CHECK(!strcmp(buf, "kart.yaml:12:5: key 'groups.rails.t_mm': too thick"));

  /* The allocation hook fails the n-th allocation and records KO_ERR_NOMEM. */
  ko_ctx_init(&ctx);
  ctx.fail_alloc_after = 2;
  void *a = ko_calloc(&ctx, 4, 8);
  void *b = ko_calloc(&ctx, 4, 8);
  KO_CHECK(a != NULL);
  KO_CHECK(b == NULL);
  KO_CHECK(ctx.status == KO_ERR_NOMEM);
  ko_free(a);

  KO_CHECK(ko_close(1.0, 1.0 + 1e-12, 1e-9, 0));
  KO_CHECK(!ko_close(1.0, 1.1, 1e-3, 0));
  KO_CHECK(!ko_close(NAN, NAN, 1, 1));
  KO_CHECK(ko_close(0.0, 1e-15, 0, 1e-12));
  return ko_test_result();
}
