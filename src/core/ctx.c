/* The error context: first failure wins, with file/line/column/key. */
#include "core/core.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void ko_ctx_init(ko_ctx *ctx) { memset(ctx, 0, sizeof *ctx); }

void ko_ctx_clear(ko_ctx *ctx) {
  ctx->status = KO_OK;
  ctx->message[0] = ctx->file[0] = ctx->key[0] = '\0';
  ctx->line = ctx->column = 0;
}

static void copy_str(char *dst, size_t size, const char *src) {
  snprintf(dst, size, "%s", src ? src : "");
}

static ko_status fail_v(ko_ctx *ctx, ko_status s, const char *file, int line,
                        int column, const char *key, const char *fmt, va_list ap) {
  if (!ctx || ctx->status != KO_OK) return s;
  ctx->status = s;
  vsnprintf(ctx->message, sizeof ctx->message, fmt, ap);
  copy_str(ctx->file, sizeof ctx->file, file);
  copy_str(ctx->key, sizeof ctx->key, key);
  ctx->line = line;
  ctx->column = column;
  return s;
}

ko_status ko_fail(ko_ctx *ctx, ko_status s, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fail_v(ctx, s, NULL, 0, 0, NULL, fmt, ap);
  va_end(ap);
  return s;
}

ko_status ko_fail_at(ko_ctx *ctx, ko_status s, const char *file, int line,
                     int column, const char *key, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fail_v(ctx, s, file, line, column, key, fmt, ap);
  va_end(ap);
  return s;
}

void ko_ctx_format(const ko_ctx *ctx, char *buf, size_t size) {
  size_t n = 0;
  buf[0] = '\0';
#define KO_APPEND(...)                                                          \
  do {                                                                          \
    if (n < size) {                                                             \
      int w = snprintf(buf + n, size - n, __VA_ARGS__);                         \
      if (w > 0) n += (size_t)w;                                                \
    }                                                                           \
  } while (0)
  if (ctx->file[0]) {
    KO_APPEND("%s", ctx->file);
    if (ctx->line > 0) KO_APPEND(":%d", ctx->line);
    if (ctx->column > 0) KO_APPEND(":%d", ctx->column);
    KO_APPEND(": ");
  }
  if (ctx->key[0]) KO_APPEND("key '%s': ", ctx->key);
  KO_APPEND("%s", ctx->message[0] ? ctx->message : ko_status_text(ctx->status));
#undef KO_APPEND
}
