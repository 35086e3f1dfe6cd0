/* Checked allocation with a failure hook for the allocation-failure tests. */
#include "core/core.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static int hook_fails(ko_ctx *ctx) {
  if (!ctx) return 0;
  ctx->alloc_count++;
  return ctx->fail_alloc_after > 0 && ctx->alloc_count >= ctx->fail_alloc_after;
}

void *ko_calloc(ko_ctx *ctx, size_t n, size_t size) {
  if (n == 0 || size == 0) n = size = 1;
  if (n > SIZE_MAX / size || hook_fails(ctx)) {
    ko_fail(ctx, KO_ERR_NOMEM, "out of memory (%zu x %zu bytes)", n, size);
    return NULL;
  }
  void *p = calloc(n, size);
  if (!p) ko_fail(ctx, KO_ERR_NOMEM, "out of memory (%zu x %zu bytes)", n, size);
  return p;
}

ko_status ko_grow(ko_ctx *ctx, void **p, size_t old_n, size_t n, size_t size) {
  if (n <= old_n && *p) return KO_OK;
  if (size == 0 || n > SIZE_MAX / size || hook_fails(ctx))
    return ko_fail(ctx, KO_ERR_NOMEM, "out of memory (%zu x %zu bytes)", n, size);
  void *q = realloc(*p, n * size);
  if (!q) return ko_fail(ctx, KO_ERR_NOMEM, "out of memory (%zu x %zu bytes)", n, size);
  if (n > old_n) memset((char *)q + old_n * size, 0, (n - old_n) * size);
  *p = q;
  return KO_OK;
}

void ko_free(void *p) { free(p); }

char *ko_strdup(ko_ctx *ctx, const char *s) {
  size_t n = strlen(s) + 1;
  char *d = ko_calloc(ctx, n, 1);
  if (d) memcpy(d, s, n);
  return d;
}
