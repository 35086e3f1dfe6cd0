/* The YAML layer: positions and key paths in errors, number checks, extend. */
#include <string.h>

#include "io/yaml_impl.h"
#include "test_util.h"

static const char *const keys[] = {"name", "od_mm", "items", NULL};

int main(void) {
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_yaml_doc *doc = NULL;
  KO_CHECK_OK(ko_yaml_load_string("t.yaml", "name: a\nod_mm: 32\nitems: [1, 2, x]\n", &doc, &ctx),
              &ctx);
  ko_ynode root, v;
  KO_CHECK_OK(ko_yaml_root(doc, &root, &ctx), &ctx);
  KO_CHECK_OK(ko_yaml_expect_map(&root, keys, &ctx), &ctx);
  double od = 0;
  KO_CHECK_OK(ko_yaml_req_number(&root, "od_mm", KO_MM, KO_Y_POSITIVE, &od, &ctx), &ctx);
  KO_CHECK_CLOSE(od, 0.032, 1e-15, 0);
  KO_CHECK(ko_yaml_get(&root, "items", &v));
  KO_CHECK(ko_yaml_count(&v) == 3);
  double nums[3];
  KO_CHECK(ko_yaml_numbers(&v, 3, 1.0, nums, &ctx) == KO_ERR_INPUT);
  KO_CHECK(ctx.line == 3 && ctx.column == 15);
  KO_CHECK(!strcmp(ctx.key, "items[2]"));
  ko_yaml_doc_destroy(&doc);

  /* Unknown key: named, at its own position. */
  ko_ctx_init(&ctx);
  KO_CHECK_OK(ko_yaml_load_string("t.yaml", "name: a\n  \nodd_mm: 3\n", &doc, &ctx), &ctx);
  KO_CHECK_OK(ko_yaml_root(doc, &root, &ctx), &ctx);
  KO_CHECK(ko_yaml_expect_map(&root, keys, &ctx) == KO_ERR_INPUT);
  KO_CHECK(ctx.line == 3 && ctx.column == 1 && !strcmp(ctx.key, "odd_mm"));
  ko_yaml_doc_destroy(&doc);

  /* NaN, negative, not a number. */
  const char *bad[] = {"od_mm: .nan\n", "od_mm: -1\n", "od_mm: 3x\n", "od_mm: 0\n"};
  for (size_t i = 0; i < 4; i++) {
    ko_ctx_init(&ctx);
    KO_CHECK_OK(ko_yaml_load_string("t.yaml", bad[i], &doc, &ctx), &ctx);
    KO_CHECK_OK(ko_yaml_root(doc, &root, &ctx), &ctx);
    KO_CHECK(ko_yaml_req_number(&root, "od_mm", KO_MM, KO_Y_POSITIVE, &od, &ctx) ==
             KO_ERR_INPUT);
    KO_CHECK(ctx.line == 1 && ctx.column == 8 && !strcmp(ctx.key, "od_mm"));
    ko_yaml_doc_destroy(&doc);
  }

  /* Not YAML: the parser's position. */
  ko_ctx_init(&ctx);
  KO_CHECK(ko_yaml_load_string("t.yaml", "a: [1, 2\nb: }\n", &doc, &ctx) == KO_ERR_INPUT);
  KO_CHECK(doc == NULL && ctx.line >= 1 && !strcmp(ctx.file, "t.yaml"));
  return ko_test_result();
}
