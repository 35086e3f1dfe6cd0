/* The error context: first failure wins, with file/line/column/key. */
#include "core/core.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#if defined(__SANITIZE_ADDRESS__)
#define KO_LSAN_HOOK 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define KO_LSAN_HOOK 1
#endif
#endif

#ifdef KO_LSAN_HOOK
/* LeakSanitizer's suppressions, read at start-up from the program itself
 * (so they sit here, in the file every program links through ko_ctx_init).
 * Two kinds of third-party memory, nothing of kartopt's:
 * - the cairo driver of the plotting module loads fontconfig, which keeps
 *   its font cache for the life of the process by design;
 * - libfyaml 0.7.12's fy_atom_is_number and fy_atom_format_text return
 *   before releasing their atom iterator's heap chunks (docs/libfyaml.md 4);
 *   only leaks allocated under these two functions are suppressed, so a
 *   document kartopt failed to destroy is still reported.  These two match
 *   only when the stack is unwound through libfyaml (valgrind, or
 *   ASAN_OPTIONS=fast_unwind_on_malloc=0): the default frame-pointer
 *   unwinder stops in libfyaml, which is built without frame pointers.  The
 *   input that reaches the leak, a single-quoted scalar holding '''', is
 *   refused before libfyaml makes its text (src/io/yaml.c). */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) {
  return "leak:libfontconfig.so\nleak:libcairo.so\nleak:libpango\n"
         "leak:fy_atom_is_number\nleak:fy_atom_format_text\n";
}
#endif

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
