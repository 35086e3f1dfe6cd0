/* YAML access over libfyaml with positions and key paths in every error. */
#include "io/yaml_impl.h"

#include <errno.h>
#include <libfyaml.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static void quiet_output(struct fy_diag *diag, void *user, const char *buf, size_t len) {
  (void)diag; (void)user; (void)buf; (void)len;
}

static char *dir_of(const char *path, ko_ctx *ctx) {
  const char *slash = strrchr(path, '/');
  if (!slash) return ko_strdup(ctx, ".");
  size_t n = (size_t)(slash - path);
  if (n == 0) n = 1;
  char *d = ko_calloc(ctx, n + 1, 1);
  if (d) memcpy(d, path, n);
  return d;
}

/* ---- input bytes, checked before libfyaml sees them ---------------------
 *
 * libfyaml 0.7.12 loops forever on a directive holding a byte that is not
 * UTF-8, was found by fuzzing to write through NULL after a NUL following a
 * tab in a complex key, and expands aliases without bound (docs/libfyaml.md);
 * a device or a pipe given as a file is read forever.  So a file must be a
 * regular file of at most
 * KO_YAML_MAX_BYTES, its bytes UTF-8 without NUL, and its node tree, with
 * every alias expanded, at most KO_YAML_MAX_NODES nodes and
 * KO_YAML_MAX_DEPTH levels deep, and at most KO_YAML_ALIAS_GROWTH times the
 * nodes written plus KO_YAML_ALIAS_SLACK. */

/* Why path cannot be an input file, into why as a phrase that follows the
 * file's name ("is a directory, not a file"), or NULL when it can: it must
 * be a regular file (stat follows links) of at most KO_YAML_MAX_BYTES.
 * errno_out is the stat error, 0 for the other reasons. */
static const char *file_problem(const char *path, char *why, size_t size, int *errno_out) {
  struct stat st;
  *errno_out = 0;
  if (stat(path, &st) != 0) {
    *errno_out = errno;
    snprintf(why, size, "cannot open: %s", strerror(errno));
  } else if (S_ISDIR(st.st_mode)) {
    snprintf(why, size, "is a directory, not a file");
  } else if (!S_ISREG(st.st_mode)) {
    snprintf(why, size, "is not a regular file (a device, pipe or socket)");
  } else if ((unsigned long long)st.st_size > KO_YAML_MAX_BYTES) {
    snprintf(why, size, "holds %lld bytes, more than the %d an input file may hold",
             (long long)st.st_size, KO_YAML_MAX_BYTES);
  } else {
    return NULL;
  }
  return why;
}

ko_status ko_yaml_read_file(const char *path, char **out, size_t *len, ko_ctx *ctx) {
  *out = NULL;
  if (len) *len = 0;
  char why[256];
  int err = 0;
  if (file_problem(path, why, sizeof why, &err))
    return ko_fail_at(ctx, err ? KO_ERR_IO : KO_ERR_INPUT, path, 0, 0, NULL, "%s", why);
  FILE *f = fopen(path, "rb");
  if (!f) return ko_fail_at(ctx, KO_ERR_IO, path, 0, 0, NULL, "cannot open: %s", strerror(errno));
  /* read at most one byte past the limit: a file that grew since stat */
  size_t cap = 4096, n = 0;
  char *buf = ko_calloc(ctx, cap, 1);
  while (buf) {
    size_t got = fread(buf + n, 1, cap - n - 1, f);
    n += got;
    if (n < cap - 1 || n > KO_YAML_MAX_BYTES) break;
    if (ko_grow(ctx, (void **)&buf, cap, 2 * cap, 1)) { ko_free(buf); buf = NULL; break; }
    cap *= 2;
  }
  int bad = ferror(f);
  fclose(f);
  if (!buf) return ctx->status;
  if (bad) {
    ko_free(buf);
    return ko_fail_at(ctx, KO_ERR_IO, path, 0, 0, NULL, "read error");
  }
  if (n > KO_YAML_MAX_BYTES) {
    ko_free(buf);
    return ko_fail_at(ctx, KO_ERR_INPUT, path, 0, 0, NULL,
                      "more than the %d bytes an input file may hold", KO_YAML_MAX_BYTES);
  }
  buf[n] = '\0';
  *out = buf;
  if (len) *len = n;
  return KO_OK;
}

/* Length of the UTF-8 sequence at s (at most n bytes), 0 if it is not one
 * (RFC 3629: no overlong forms, no surrogates, nothing above U+10FFFF). */
static size_t utf8_length(const unsigned char *s, size_t n) {
  unsigned c = s[0];
  if (c < 0x80) return 1;
  size_t k;
  unsigned lo = 0x80, hi = 0xBF; /* range of the second byte */
  if (c >= 0xC2 && c <= 0xDF) k = 2;
  else if (c >= 0xE0 && c <= 0xEF) {
    k = 3;
    if (c == 0xE0) lo = 0xA0;
    if (c == 0xED) hi = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    k = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;
  } else {
    return 0;
  }
  if (n < k || s[1] < lo || s[1] > hi) return 0;
  for (size_t i = 2; i < k; i++)
    if (s[i] < 0x80 || s[i] > 0xBF) return 0;
  return k;
}

/* 1 if the line at s (up to end) starts with the document marker m ("---"
 * or "...") followed by a blank, a line end or the end of the text. */
static int is_marker(const char *s, const char *end, const char *m) {
  if (end - s < 3 || memcmp(s, m, 3)) return 0;
  return end - s == 3 || s[3] == ' ' || s[3] == '\t' || s[3] == '\n' || s[3] == '\r';
}

/* A file holds one YAML document: libfyaml reads the first and ignores the
 * rest, so a second `---` after content, or content after a `...` end
 * marker, is an error at that line.  Document markers stand at column 1 and
 * end any block scalar (YAML 1.2 section 9.1), so a line scan finds them. */
static ko_status one_document(const char *name, const char *text, size_t len, ko_ctx *ctx) {
  const char *end = text + len;
  int line = 1, started = 0, ended = 0;
  for (const char *s = text; s < end; line++) {
    const char *eol = memchr(s, '\n', (size_t)(end - s));
    if (!eol) eol = end;
    const char *q = s;
    while (q < eol && (*q == ' ' || *q == '\t' || *q == '\r')) q++;
    int blank = q == eol || *q == '#';
    if (is_marker(s, end, "---")) {
      if (started || ended)
        return ko_fail_at(ctx, KO_ERR_INPUT, name, line, 1, NULL,
                          "a second YAML document: a file holds one document");
      started = 1;
    } else if (is_marker(s, end, "...")) {
      ended = 1;
    } else if (!blank && *s != '%') {
      if (ended)
        return ko_fail_at(ctx, KO_ERR_INPUT, name, line, 1, NULL,
                          "content after the document's end marker '...': a file holds one "
                          "document");
      started = 1;
    }
    s = eol + 1;
  }
  return KO_OK;
}

/* 1 when the line at s (n bytes) opens a block complex key: after spaces
 * and sequence indicators ("- "), a '?' followed by a blank or the line's
 * end; *at is then the '?''s offset.  libfyaml 0.7.12 writes through NULL
 * while cleaning up after the parse error of some such keys (`? a:<TAB>:`,
 * found by fuzzing; docs/libfyaml.md 3), so they are refused before it
 * sees them.  Keys in kartopt's formats are plain scalars. */
static int block_complex_key(const unsigned char *s, size_t n, size_t *at) {
  size_t i = 0;
  for (;;) {
    while (i < n && s[i] == ' ') i++;
    if (i + 1 < n && s[i] == '-' && (s[i + 1] == ' ' || s[i + 1] == '\t')) {
      i += 2;
      continue;
    }
    break;
  }
  if (i >= n || s[i] != '?') return 0;
  if (i + 1 < n && s[i + 1] != ' ' && s[i + 1] != '\t' && s[i + 1] != '\n' &&
      s[i + 1] != '\r')
    return 0;
  *at = i;
  return 1;
}

ko_status ko_yaml_check_text(const char *name, const char *text, size_t len, ko_ctx *ctx) {
  if (len > KO_YAML_MAX_BYTES)
    return ko_fail_at(ctx, KO_ERR_INPUT, name, 0, 0, NULL,
                      "more than the %d bytes an input file may hold", KO_YAML_MAX_BYTES);
  const unsigned char *s = (const unsigned char *)text;
  int line = 1, col = 1;
  for (size_t i = 0; i < len;) {
    if (s[i] == 0)
      return ko_fail_at(ctx, KO_ERR_INPUT, name, line, col, NULL,
                        "a NUL byte: not a text file");
    size_t k = utf8_length(s + i, len - i);
    if (k == 0)
      return ko_fail_at(ctx, KO_ERR_INPUT, name, line, col, NULL,
                        "byte 0x%02x is not valid UTF-8 here (the file must be UTF-8)",
                        s[i]);
    size_t q = 0;
    if (col == 1 && block_complex_key(s + i, len - i, &q))
      return ko_fail_at(ctx, KO_ERR_INPUT, name, line, 1 + (int)q, NULL,
                        "a complex mapping key ('? ' at the start of a line): kartopt's files "
                        "use plain keys, and libfyaml 0.7.12 crashes on some of these "
                        "(docs/libfyaml.md 3)");
    if (s[i] == '\n') line++, col = 1;
    else col++;
    i += k;
  }
  return one_document(name, text, len, ctx);
}

static void node_position(struct fy_node *fyn, int *line, int *col);
static void cursor_free(ko_yaml_cursor *c);

/* Counts the nodes of the tree under fyn, every alias expanded when follow
 * is set (else an alias is one node), from *budget down; fails at the node
 * where the budget runs out (with the message over) or the nesting passes
 * KO_YAML_MAX_DEPTH.  An alias that does not resolve is left for
 * fy_document_resolve to report. */
static ko_status count_expanded(const char *name, struct fy_node *fyn, int follow, int depth,
                                size_t *budget, const char *over, ko_ctx *ctx) {
  if (!fyn) return KO_OK;
  int line = 0, col = 0;
  if (depth > KO_YAML_MAX_DEPTH) {
    node_position(fyn, &line, &col);
    return ko_fail_at(ctx, KO_ERR_INPUT, name, line, col, NULL,
                      "nested deeper than %d levels", KO_YAML_MAX_DEPTH);
  }
  if (*budget == 0) {
    node_position(fyn, &line, &col);
    return ko_fail_at(ctx, KO_ERR_INPUT, name, line, col, NULL, "%s", over);
  }
  (*budget)--;
  if (fy_node_is_alias(fyn))
    return follow ? count_expanded(name, fy_node_resolve_alias(fyn), follow, depth + 1, budget,
                                   over, ctx)
                  : KO_OK;
  void *it = NULL;
  ko_status st = KO_OK;
  if (fy_node_is_mapping(fyn)) {
    struct fy_node_pair *p;
    while (!st && (p = fy_node_mapping_iterate(fyn, &it)))
      if (!(st = count_expanded(name, fy_node_pair_key(p), follow, depth + 1, budget, over, ctx)))
        st = count_expanded(name, fy_node_pair_value(p), follow, depth + 1, budget, over, ctx);
  } else if (fy_node_is_sequence(fyn)) {
    struct fy_node *c;
    while (!st && (c = fy_node_sequence_iterate(fyn, &it)))
      st = count_expanded(name, c, follow, depth + 1, budget, over, ctx);
  }
  return st;
}

/* Refuses a single-quoted scalar (key or value) anywhere in the tree under
 * fyn that holds two escaped quotes in a row (''''), at the scalar's
 * position.  libfyaml 0.7.12 reads such a scalar wrong: 'x''''y' comes out
 * as x''' (a quote for the y), and where its chunks outgrow the iterator's
 * eight in place it also loses them (docs/libfyaml.md 4).  The scalar is
 * found from its source bytes (text, between the token's marks, which
 * exclude the quotes) before any call makes its text; one escaped quote
 * ('it''s') reads right and is kept.  Nesting past KO_YAML_MAX_DEPTH is
 * left for count_expanded to report. */
static ko_status check_single_quoted(const char *name, const char *text, size_t len,
                                     struct fy_node *fyn, const char *key, int is_key, int depth,
                                     ko_ctx *ctx) {
  if (!fyn || depth > KO_YAML_MAX_DEPTH || fy_node_is_alias(fyn)) return KO_OK;
  void *it = NULL;
  ko_status st = KO_OK;
  if (fy_node_is_scalar(fyn)) {
    struct fy_token *tok =
        fy_node_get_style(fyn) == FYNS_SINGLE_QUOTED ? fy_node_get_scalar_token(fyn) : NULL;
    const struct fy_mark *m0 = tok ? fy_token_start_mark(tok) : NULL;
    const struct fy_mark *m1 = tok ? fy_token_end_mark(tok) : NULL;
    if (!m0 || !m1 || !(m0->input_pos < m1->input_pos) || m1->input_pos > len) return KO_OK;
    const char *s = text + m0->input_pos;
    size_t n = m1->input_pos - m0->input_pos;
    for (size_t i = 0; i + 3 < n; i++) {
      if (memcmp(s + i, "''''", 4) != 0) continue;
      char shown[65]; /* the scalar as written: control bytes as '?', cut at 64 */
      size_t k = n < 64 ? n : 64;
      for (size_t j = 0; j < k; j++) shown[j] = (unsigned char)s[j] < 0x20 ? '?' : s[j];
      shown[k] = '\0';
      /* the position of the opening quote, just before the mark */
      return ko_fail_at(ctx, KO_ERR_INPUT, name, m0->line + 1, m0->column > 0 ? m0->column : 1,
                        is_key ? shown : key,
                        "%s%s%stwo escaped quotes in a row ('''') in a single-quoted scalar, "
                        "which libfyaml 0.7.12 reads wrong (docs/libfyaml.md 4): write it in "
                        "double quotes", is_key ? "" : "'", is_key ? "" : shown,
                        is_key ? "" : "': ");
    }
  } else if (fy_node_is_mapping(fyn)) {
    struct fy_node_pair *p;
    while (!st && (p = fy_node_mapping_iterate(fyn, &it))) {
      struct fy_node *k = fy_node_pair_key(p);
      if ((st = check_single_quoted(name, text, len, k, NULL, 1, depth + 1, ctx))) break;
      /* the key's text for the message: a scalar key that passed above */
      const char *kt = k && fy_node_is_scalar(k) && !fy_node_is_alias(k) ? fy_node_get_scalar0(k)
                                                                          : NULL;
      st = check_single_quoted(name, text, len, fy_node_pair_value(p), kt, 0, depth + 1, ctx);
    }
  } else if (fy_node_is_sequence(fyn)) {
    struct fy_node *c;
    while (!st && (c = fy_node_sequence_iterate(fyn, &it)))
      st = check_single_quoted(name, text, len, c, key, 0, depth + 1, ctx);
  }
  return st;
}

/* ---- duplicate keys, one pass over the tree ------------------------------
 *
 * libfyaml 0.7.12 compares each key of a mapping with every earlier one,
 * twice: while building (the per-mapping hash it calls an accelerator is
 * never set up for the documents its builder makes: fy_document_create tests
 * fy_document_is_accelerated where fy_document_can_be_accelerated is meant)
 * and again in fy_document_resolve, whatever the flags.  A mapping of k keys
 * costs k^2 / 2 comparisons each time: the points of a frame of 10 000 tubes
 * took seconds (docs/read-cost.md).  So the tree is built with
 * FYPCF_ALLOW_DUPLICATE_KEYS, the keys are checked here through one hash of
 * (mapping, key text) in document order, and a tree without aliases is not
 * resolved at all (resolving changes nothing there).  A tree that has an
 * alias or a key that is empty or not a scalar is built again the old way,
 * so that libfyaml's own rules (merge keys, keys equal after resolving)
 * apply. */

typedef struct key_seen {
  const struct fy_node *map; /* the mapping holding the key, NULL: empty slot */
  const char *text;          /* the key's text (libfyaml's, not NUL-terminated) */
  size_t len;
  struct fy_node *key; /* the key node, for its position */
} key_seen;

typedef struct key_index {
  key_seen *slot; /* open addressing, linear probing, at most half full */
  size_t cap, n;  /* cap a power of two or 0 */
} key_index;

/* FNV-1a of the mapping's address and the key's bytes. */
static size_t key_hash(const struct fy_node *map, const char *text, size_t len) {
  size_t h = 2166136261u;
  uintptr_t a = (uintptr_t)map;
  for (size_t i = 0; i < sizeof a; i++, a >>= 8) h = (h ^ (a & 0xffu)) * 16777619u;
  for (size_t i = 0; i < len; i++) h = (h ^ (unsigned char)text[i]) * 16777619u;
  return h;
}

/* The slot of (map, text) in x: the entry holding it, or the empty one
 * where it goes. */
static key_seen *key_slot(const key_index *x, const struct fy_node *map, const char *text,
                          size_t len) {
  for (size_t h = key_hash(map, text, len) & (x->cap - 1);; h = (h + 1) & (x->cap - 1)) {
    key_seen *e = &x->slot[h];
    if (!e->map || (e->map == map && e->len == len && !memcmp(e->text, text, len))) return e;
  }
}

/* Adds key (text of len bytes) of mapping map to x, or points *first at the
 * key of map with the same text seen before. */
static ko_status key_add(key_index *x, const struct fy_node *map, struct fy_node *key,
                         const char *text, size_t len, struct fy_node **first, ko_ctx *ctx) {
  *first = NULL;
  if (2 * (x->n + 1) > x->cap) {
    key_index bigger = {NULL, x->cap ? 2 * x->cap : 256, 0};
    if (!(bigger.slot = ko_calloc(ctx, bigger.cap, sizeof *bigger.slot))) return ctx->status;
    for (size_t i = 0; i < x->cap; i++)
      if (x->slot[i].map) *key_slot(&bigger, x->slot[i].map, x->slot[i].text, x->slot[i].len) =
                              x->slot[i];
    bigger.n = x->n;
    ko_free(x->slot);
    *x = bigger;
  }
  key_seen *e = key_slot(x, map, text, len);
  if (e->map) {
    *first = e->key;
    return KO_OK;
  }
  *e = (key_seen){map, text, len, key};
  x->n++;
  return KO_OK;
}

/* Checks that no mapping under fyn holds two equal keys (equal texts, as
 * libfyaml compares scalars), the first duplicate in document order being
 * an error at its position.  Clears *plain and stops at the first alias or
 * key that is empty or not a scalar, leaving those trees to libfyaml. */
static ko_status check_keys(const char *name, struct fy_node *fyn, key_index *x, int *plain,
                            ko_ctx *ctx) {
  if (!fyn || !*plain) return KO_OK;
  if (fy_node_is_alias(fyn)) {
    *plain = 0;
    return KO_OK;
  }
  void *it = NULL;
  ko_status st = KO_OK;
  if (fy_node_is_mapping(fyn)) {
    struct fy_node_pair *p;
    while (!st && *plain && (p = fy_node_mapping_iterate(fyn, &it))) {
      struct fy_node *k = fy_node_pair_key(p), *first = NULL;
      size_t len = 0;
      const char *text =
          k && fy_node_is_scalar(k) && !fy_node_is_alias(k) ? fy_node_get_scalar(k, &len) : NULL;
      if (!text || !len) {
        *plain = 0;
        break;
      }
      if ((st = key_add(x, fyn, k, text, len, &first, ctx))) break;
      if (first) {
        int line = 0, col = 0, line1 = 0, col1 = 0;
        node_position(k, &line, &col);
        node_position(first, &line1, &col1);
        char shown[65]; /* the key on one line: control bytes as '?', cut at 64 */
        size_t n = len < 64 ? len : 64;
        for (size_t i = 0; i < n; i++) shown[i] = (unsigned char)text[i] < 0x20 ? '?' : text[i];
        shown[n] = '\0';
        return ko_fail_at(ctx, KO_ERR_INPUT, name, line, col, NULL,
                          "not valid YAML: duplicate key '%s' (first at line %d, column %d)",
                          shown, line1, col1);
      }
      st = check_keys(name, fy_node_pair_value(p), x, plain, ctx);
    }
  } else if (fy_node_is_sequence(fyn)) {
    struct fy_node *c;
    while (!st && *plain && (c = fy_node_sequence_iterate(fyn, &it)))
      st = check_keys(name, c, x, plain, ctx);
  }
  return st;
}

/* The first error libfyaml collected in diag, as KO_ERR_INPUT at its position. */
static ko_status parse_fail(const char *name, struct fy_diag *diag, ko_ctx *ctx) {
  int line = 0, col = 0;
  const char *msg = "not a valid YAML document";
  void *it = NULL;
  struct fy_diag_error *e = fy_diag_errors_iterate(diag, &it);
  if (e) { line = e->line + 1; col = e->column + 1; if (e->msg) msg = e->msg; }
  return ko_fail_at(ctx, KO_ERR_INPUT, name, line, col, NULL, "not valid YAML: %s", msg);
}

/* libfyaml's tree of text (len bytes) with the parse flags FYPCF_QUIET
 * plus extra, NULL when it refuses the text (its errors in diag). */
static struct fy_document *build(const char *text, size_t len, unsigned extra,
                                 struct fy_diag *diag) {
  struct fy_parse_cfg pcfg = {0};
  pcfg.flags = (enum fy_parse_cfg_flags)(FYPCF_QUIET | extra);
  pcfg.diag = diag;
  return fy_document_build_from_string(&pcfg, text, len);
}

/* Parses text (len bytes, checked by ko_yaml_check_text; doc takes it) into
 * doc: builds the tree without resolving aliases, checks its keys, bounds
 * its expanded size, then resolves anchors and merge keys when it has any.
 * Errors carry the parser's position. */
static ko_status parse(const char *name, char *text, size_t len, ko_yaml_doc *doc,
                       ko_ctx *ctx) {
  doc->text = text;
  struct fy_diag_cfg dcfg;
  fy_diag_cfg_default(&dcfg);
  dcfg.fp = NULL;
  dcfg.output_fn = quiet_output;
  dcfg.colorize = false;
  struct fy_diag *diag = fy_diag_create(&dcfg);
  if (!diag) return ko_fail(ctx, KO_ERR_NOMEM, "out of memory");
  fy_diag_set_collect_errors(diag, true);
  /* the fast build first; a text it refuses, or a tree with aliases or
   * complex keys, built again with libfyaml's own duplicate-key check, so
   * that the error or the tree is the one libfyaml gives */
  int plain = 1;
  ko_status st = KO_OK;
  doc->fyd = build(text, len, FYPCF_ALLOW_DUPLICATE_KEYS, diag);
  if (doc->fyd) {
    key_index keys = {NULL, 0, 0};
    st = check_single_quoted(name, text, len, fy_document_root(doc->fyd), NULL, 0, 0, ctx);
    if (!st) st = check_keys(name, fy_document_root(doc->fyd), &keys, &plain, ctx);
    ko_free(keys.slot);
  }
  if (!st && !plain) {
    fy_document_destroy(doc->fyd);
    doc->fyd = NULL;
  }
  if (!st && !doc->fyd) {
    fy_diag_destroy(diag);
    if (!(diag = fy_diag_create(&dcfg))) return ko_fail(ctx, KO_ERR_NOMEM, "out of memory");
    fy_diag_set_collect_errors(diag, true);
    plain = 0;
    if (!(doc->fyd = build(text, len, 0, diag))) st = parse_fail(name, diag, ctx);
  }
  if (!st) {
    /* the nodes written first, then the expanded tree within the smaller of
     * KO_YAML_MAX_NODES and the growth aliases may bring, so that the walk
     * itself stays in proportion to the file */
    struct fy_node *root = fy_document_root(doc->fyd);
    char over[160];
    snprintf(over, sizeof over, "more than %d nodes with its aliases expanded (an alias bomb?)",
             KO_YAML_MAX_NODES);
    size_t written = KO_YAML_MAX_NODES;
    st = count_expanded(name, root, 0, 0, &written, over, ctx);
    size_t n_written = KO_YAML_MAX_NODES - written;
    size_t budget = (size_t)KO_YAML_ALIAS_GROWTH * n_written + KO_YAML_ALIAS_SLACK;
    if (budget < KO_YAML_MAX_NODES)
      snprintf(over, sizeof over,
               "its aliases expand the %zu nodes written to more than %zu (at most %d times "
               "plus %d: an alias bomb?)", n_written, budget, KO_YAML_ALIAS_GROWTH,
               KO_YAML_ALIAS_SLACK);
    else
      budget = KO_YAML_MAX_NODES;
    if (!st && !plain) st = count_expanded(name, root, 1, 0, &budget, over, ctx);
    if (!st && !plain && fy_document_resolve(doc->fyd) != 0) st = parse_fail(name, diag, ctx);
  }
  fy_diag_destroy(diag);
  return st;
}

/* Reads and checks a file (text == NULL) or a copy of text, then parses it. */
static ko_status load(const char *name, const char *text, ko_yaml_doc **out, ko_ctx *ctx) {
  *out = NULL;
  char *buf = NULL;
  size_t len = 0;
  ko_status st = text ? KO_OK : ko_yaml_read_file(name, &buf, &len, ctx);
  if (st) return st;
  if (text) {
    len = strlen(text);
    if ((st = ko_yaml_check_text(name, text, len, ctx))) return st;
    if (!(buf = ko_strdup(ctx, text))) return ctx->status;
  } else if ((st = ko_yaml_check_text(name, buf, len, ctx))) {
    ko_free(buf);
    return st;
  }
  ko_yaml_doc *doc = ko_calloc(ctx, 1, sizeof *doc);
  if (doc && !(doc->cursor = ko_calloc(ctx, 1, sizeof *doc->cursor))) ko_free(doc), doc = NULL;
  if (!doc) { ko_free(buf); return ctx->status; }
  doc->path = ko_strdup(ctx, name);
  doc->dir = doc->path ? dir_of(name, ctx) : NULL;
  if (!doc->dir) { ko_free(buf); ko_yaml_doc_destroy(&doc); return KO_ERR_NOMEM; }
  if ((st = parse(name, buf, len, doc, ctx))) {
    ko_yaml_doc_destroy(&doc);
    return st;
  }
  *out = doc;
  return KO_OK;
}

ko_status ko_yaml_load(const char *path, ko_yaml_doc **out, ko_ctx *ctx) {
  return load(path, NULL, out, ctx);
}

ko_status ko_yaml_load_string(const char *name, const char *text, ko_yaml_doc **out,
                              ko_ctx *ctx) {
  return load(name, text, out, ctx);
}

void ko_yaml_doc_destroy(ko_yaml_doc **doc) {
  if (!doc || !*doc) return;
  if ((*doc)->fyd) fy_document_destroy((*doc)->fyd);
  cursor_free((*doc)->cursor);
  ko_free((*doc)->text);
  ko_free((*doc)->path);
  ko_free((*doc)->dir);
  ko_free(*doc);
  *doc = NULL;
}

char *ko_yaml_resolve_path(const char *dir, const char *name, ko_ctx *ctx) {
  if (name[0] == '/' || !dir || !dir[0]) return ko_strdup(ctx, name);
  size_t n = strlen(dir) + strlen(name) + 2;
  char *p = ko_calloc(ctx, n, 1);
  if (p) snprintf(p, n, "%s/%s", dir, name);
  return p;
}

void ko_yaml_chain_free(ko_yaml_chain *chain) {
  if (!chain) return;
  for (size_t i = 0; i < chain->n; i++) ko_yaml_doc_destroy(&chain->docs[i]);
  ko_free(chain->docs);
  chain->docs = NULL;
  chain->n = 0;
}

enum { KO_CHAIN_MAX = 32 };

ko_status ko_yaml_chain_load(const char *path, const char *extend_key, ko_yaml_chain *out,
                             ko_ctx *ctx) {
  ko_yaml_doc *docs[KO_CHAIN_MAX];
  char *real[KO_CHAIN_MAX];
  size_t n = 0;
  ko_status st = KO_OK;
  out->docs = NULL;
  out->n = 0;
  char *next = ko_strdup(ctx, path);
  if (!next) return ctx->status;
  while (next) {
    ko_ynode root, ext;
    char *rp = realpath(next, NULL);
    for (size_t i = 0; rp && i < n; i++) {
      if (strcmp(rp, real[i]) == 0) {
        ko_yaml_root(docs[n - 1], &root, ctx);
        ko_yaml_get(&root, extend_key, &ext);
        st = ko_yaml_fail(ctx, &ext, "extend loop: '%s' is already in the chain", next);
        free(rp);
        goto done;
      }
    }
    if (n == KO_CHAIN_MAX) {
      free(rp);
      st = ko_fail_at(ctx, KO_ERR_INPUT, next, 0, 0, extend_key,
                      "extend chain longer than %d files", KO_CHAIN_MAX);
      goto done;
    }
    if ((st = ko_yaml_load(next, &docs[n], ctx))) { free(rp); goto done; }
    real[n] = rp;
    n++;
    ko_free(next);
    next = NULL;
    if ((st = ko_yaml_root(docs[n - 1], &root, ctx))) goto done;
    if (ko_yaml_get(&root, extend_key, &ext)) {
      const char *name;
      if ((st = ko_yaml_string(&ext, &name, ctx))) goto done;
      next = ko_yaml_resolve_path(docs[n - 1]->dir, name, ctx);
      if (!next) { st = ctx->status; goto done; }
      char why[256];
      int err = 0;
      if (file_problem(next, why, sizeof why, &err)) {
        if (err)
          st = ko_yaml_fail(ctx, &ext, "extends '%s', which cannot be opened: %s", next,
                            strerror(err));
        else
          st = ko_yaml_fail(ctx, &ext, "extends '%s', which %s", next, why);
        goto done;
      }
    }
  }
  out->docs = ko_calloc(ctx, n, sizeof *out->docs);
  if (!out->docs) { st = ctx->status; goto done; }
  for (size_t i = 0; i < n; i++) out->docs[i] = docs[n - 1 - i];
  out->n = n;
done:
  ko_free(next);
  for (size_t i = 0; i < n; i++) {
    free(real[i]);
    if (!out->docs) ko_yaml_doc_destroy(&docs[i]);
  }
  return st;
}

/* --- nodes ------------------------------------------------------------------ */

/* 1-based position of a node: its own token for scalars, its first item for
 * collections; 0 when it has none (the caller keeps the key's position). */
static void node_position(struct fy_node *fyn, int *line, int *col) {
  for (int depth = 0; fyn && depth < 64; depth++) {
    enum fy_node_type t = fy_node_get_type(fyn);
    if (t == FYNT_SCALAR) {
      struct fy_token *tok = fy_node_get_scalar_token(fyn);
      const struct fy_mark *m = tok ? fy_token_start_mark(tok) : NULL;
      if (m) { *line = m->line + 1; *col = m->column + 1; }
      return;
    }
    void *it = NULL;
    if (t == FYNT_MAPPING) {
      struct fy_node_pair *p = fy_node_mapping_iterate(fyn, &it);
      fyn = p ? fy_node_pair_key(p) : NULL;
    } else {
      fyn = fy_node_sequence_iterate(fyn, &it);
    }
  }
}

/* Writes a key path; a path longer than the buffer is cut (messages only). */
static void keypath_set(char *dst, size_t size, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void keypath_set(char *dst, size_t size, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(dst, size, fmt, ap);
  va_end(ap);
}

static void make_child(const ko_ynode *parent, struct fy_node *key, struct fy_node *value,
                       const char *name, long index, ko_ynode *out) {
  out->doc = parent->doc;
  out->fyn = value;
  out->line = parent->line;
  out->column = parent->column;
  if (key) node_position(key, &out->line, &out->column);
  else if (value) node_position(value, &out->line, &out->column);
  if (key && value && fy_node_get_type(value) == FYNT_SCALAR)
    node_position(value, &out->line, &out->column);
  if (index >= 0)
    keypath_set(out->keypath, sizeof out->keypath, "%s[%ld]", parent->keypath, index);
  else if (parent->keypath[0])
    keypath_set(out->keypath, sizeof out->keypath, "%s.%s", parent->keypath, name);
  else
    keypath_set(out->keypath, sizeof out->keypath, "%s", name);
}

ko_status ko_yaml_root(const ko_yaml_doc *doc, ko_ynode *out, ko_ctx *ctx) {
  memset(out, 0, sizeof *out);
  out->doc = doc;
  out->fyn = fy_document_root(doc->fyd);
  out->line = out->column = 1;
  if (out->fyn) node_position(out->fyn, &out->line, &out->column);
  if (!out->fyn || fy_node_get_type(out->fyn) != FYNT_MAPPING)
    return ko_yaml_fail(ctx, out, "the file must hold a YAML mapping of keys");
  return KO_OK;
}

int ko_yaml_is_map(const ko_ynode *n) {
  return n->fyn && fy_node_get_type(n->fyn) == FYNT_MAPPING;
}
int ko_yaml_is_seq(const ko_ynode *n) {
  return n->fyn && fy_node_get_type(n->fyn) == FYNT_SEQUENCE;
}
int ko_yaml_is_scalar(const ko_ynode *n) {
  return n->fyn && fy_node_get_type(n->fyn) == FYNT_SCALAR;
}
int ko_yaml_is_null(const ko_ynode *n) {
  if (!n->fyn) return 1;
  if (!ko_yaml_is_scalar(n)) return 0;
  if (fy_node_get_style(n->fyn) != FYNS_PLAIN) return 0;
  const char *s = fy_node_get_scalar0(n->fyn);
  return !s || !s[0] || !strcmp(s, "~") || !strcmp(s, "null") || !strcmp(s, "Null") ||
         !strcmp(s, "NULL");
}

ko_status ko_yaml_fail(ko_ctx *ctx, const ko_ynode *n, const char *fmt, ...) {
  char msg[768];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  return ko_fail_at(ctx, KO_ERR_INPUT, n->doc ? n->doc->path : NULL, n->line, n->column,
                    n->keypath, "%s", msg);
}

ko_status ko_yaml_expect_map(const ko_ynode *n, const char *const *allowed, ko_ctx *ctx) {
  if (!ko_yaml_is_map(n)) return ko_yaml_fail(ctx, n, "expected a mapping of keys");
  void *it = NULL;
  struct fy_node_pair *p;
  while ((p = fy_node_mapping_iterate(n->fyn, &it))) {
    struct fy_node *k = fy_node_pair_key(p);
    const char *name = k ? fy_node_get_scalar0(k) : NULL;
    int known = 0;
    for (size_t i = 0; name && allowed && allowed[i]; i++)
      if (!strcmp(name, allowed[i])) { known = 1; break; }
    if (!known) {
      char list[512] = "";
      size_t used = 0;
      for (size_t i = 0; allowed && allowed[i] && used < sizeof list; i++) {
        int w = snprintf(list + used, sizeof list - used, "%s%s", i ? ", " : "", allowed[i]);
        if (w > 0) used += (size_t)w;
      }
      ko_ynode at;
      make_child(n, k, NULL, name ? name : "?", -1, &at);
      return ko_yaml_fail(ctx, &at, "unknown key '%s' (expected one of: %s)",
                          name ? name : "?", list);
    }
  }
  return KO_OK;
}

ko_status ko_yaml_expect_seq(const ko_ynode *n, ko_ctx *ctx) {
  if (!ko_yaml_is_seq(n)) return ko_yaml_fail(ctx, n, "expected a sequence (a list)");
  return KO_OK;
}

int ko_yaml_get(const ko_ynode *n, const char *key, ko_ynode *out) {
  if (!ko_yaml_is_map(n)) return 0;
  void *it = NULL;
  struct fy_node_pair *p;
  while ((p = fy_node_mapping_iterate(n->fyn, &it))) {
    struct fy_node *k = fy_node_pair_key(p);
    const char *name = k ? fy_node_get_scalar0(k) : NULL;
    if (name && !strcmp(name, key)) {
      make_child(n, k, fy_node_pair_value(p), key, -1, out);
      return 1;
    }
  }
  return 0;
}

ko_status ko_yaml_require(const ko_ynode *n, const char *key, ko_ynode *out, ko_ctx *ctx) {
  if (ko_yaml_get(n, key, out)) return KO_OK;
  ko_ynode at = *n;
  if (at.keypath[0])
    keypath_set(at.keypath, sizeof at.keypath, "%s.%s", n->keypath, key);
  else
    keypath_set(at.keypath, sizeof at.keypath, "%s", key);
  return ko_yaml_fail(ctx, &at, "missing required key '%s'", key);
}

/* The next item of the sequence (map = 0) or mapping (map = 1) fyn after
 * libfyaml's iterator state *it, NULL at the end. */
static void *next_item(struct fy_node *fyn, int map, void **it) {
  return map ? (void *)fy_node_mapping_iterate(fyn, it) : (void *)fy_node_sequence_iterate(fyn, it);
}

/* The slot of container fyn in the cursor c: the one holding it, or the
 * empty one where it goes. */
static ko_yaml_items *items_slot(const ko_yaml_cursor *c, const struct fy_node *fyn) {
  uintptr_t a = (uintptr_t)fyn;
  size_t h = (size_t)((a >> 4) ^ (a >> 20)) * 2654435761u; /* Knuth's multiplicative hash */
  for (h &= c->cap - 1;; h = (h + 1) & (c->cap - 1))
    if (!c->slot[h].of || c->slot[h].of == fyn) return &c->slot[h];
}

/* The item array of the container n when it has more than KO_YAML_SHORT
 * items, made on first use; NULL for a short container, a scalar, or when
 * memory runs out (the caller then walks the list, which is only slower). */
static const ko_yaml_items *items_of(const ko_ynode *n) {
  ko_yaml_cursor *c = n->doc ? n->doc->cursor : NULL;
  int map = ko_yaml_is_map(n);
  if (!c || (!map && !ko_yaml_is_seq(n))) return NULL;
  if (c->cap) {
    ko_yaml_items *e = items_slot(c, n->fyn);
    if (e->of) return e;
  }
  void *it = NULL;
  size_t count = 0;
  while (count <= KO_YAML_SHORT && next_item(n->fyn, map, &it)) count++;
  if (count <= KO_YAML_SHORT) return NULL;
  ko_ctx scratch;
  ko_ctx_init(&scratch);
  if (2 * (c->n + 1) > c->cap) {
    ko_yaml_cursor bigger = {NULL, c->cap ? 2 * c->cap : 64, c->n};
    if (!(bigger.slot = ko_calloc(&scratch, bigger.cap, sizeof *bigger.slot))) return NULL;
    for (size_t i = 0; i < c->cap; i++)
      if (c->slot[i].of) *items_slot(&bigger, c->slot[i].of) = c->slot[i];
    ko_free(c->slot);
    *c = bigger;
  }
  size_t total = (size_t)(map ? fy_node_mapping_item_count(n->fyn)
                              : fy_node_sequence_item_count(n->fyn));
  void **item = ko_calloc(&scratch, total, sizeof *item);
  if (!item) return NULL;
  it = NULL;
  for (size_t i = 0; i < total; i++) item[i] = next_item(n->fyn, map, &it);
  ko_yaml_items *e = items_slot(c, n->fyn);
  *e = (ko_yaml_items){n->fyn, total, item};
  c->n++;
  return e;
}

static void cursor_free(ko_yaml_cursor *c) {
  if (!c) return;
  for (size_t i = 0; i < c->cap; i++) ko_free(c->slot[i].item);
  ko_free(c->slot);
  ko_free(c);
}

size_t ko_yaml_count(const ko_ynode *n) {
  const ko_yaml_items *x = items_of(n);
  if (x) return x->count;
  if (ko_yaml_is_map(n)) return (size_t)fy_node_mapping_item_count(n->fyn);
  if (ko_yaml_is_seq(n)) return (size_t)fy_node_sequence_item_count(n->fyn);
  return 0;
}

/* Item i of the sequence (map = 0, a struct fy_node *) or mapping (map = 1,
 * a struct fy_node_pair *) n; NULL past the end. */
static void *item_at(const ko_ynode *n, size_t i, int map) {
  const ko_yaml_items *x = items_of(n);
  if (x) return i < x->count ? x->item[i] : NULL;
  void *it = NULL, *item = next_item(n->fyn, map, &it);
  for (size_t k = 0; item && k < i; k++) item = next_item(n->fyn, map, &it);
  return item;
}

ko_status ko_yaml_seq_at(const ko_ynode *n, size_t i, ko_ynode *out, ko_ctx *ctx) {
  if (!ko_yaml_is_seq(n)) return ko_yaml_fail(ctx, n, "expected a sequence (a list)");
  struct fy_node *item = item_at(n, i, 0);
  if (!item) return ko_yaml_fail(ctx, n, "no item %zu", i);
  make_child(n, NULL, item, NULL, (long)i, out);
  return KO_OK;
}

ko_status ko_yaml_map_at(const ko_ynode *n, size_t i, const char **key, ko_ynode *out,
                         ko_ctx *ctx) {
  if (!ko_yaml_is_map(n)) return ko_yaml_fail(ctx, n, "expected a mapping of keys");
  struct fy_node_pair *p = item_at(n, i, 1);
  if (!p) return ko_yaml_fail(ctx, n, "no item %zu", i);
  struct fy_node *k = fy_node_pair_key(p);
  const char *name = k ? fy_node_get_scalar0(k) : NULL;
  if (!name) return ko_yaml_fail(ctx, n, "a key must be a plain string");
  make_child(n, k, fy_node_pair_value(p), name, -1, out);
  *key = name;
  return KO_OK;
}

/* --- scalars ---------------------------------------------------------------- */

ko_status ko_yaml_string(const ko_ynode *n, const char **out, ko_ctx *ctx) {
  if (!ko_yaml_is_scalar(n) || ko_yaml_is_null(n))
    return ko_yaml_fail(ctx, n, "expected a string");
  *out = fy_node_get_scalar0(n->fyn);
  if (!*out) return ko_yaml_fail(ctx, n, "expected a string");
  return KO_OK;
}

ko_status ko_yaml_req_string(const ko_ynode *map, const char *key, const char **out,
                             ko_ctx *ctx) {
  ko_ynode v;
  ko_status st = ko_yaml_require(map, key, &v, ctx);
  return st ? st : ko_yaml_string(&v, out, ctx);
}

ko_status ko_yaml_number(const ko_ynode *n, double scale, int check, double *out,
                         ko_ctx *ctx) {
  const char *s = ko_yaml_is_scalar(n) && !ko_yaml_is_null(n) ? fy_node_get_scalar0(n->fyn)
                                                             : NULL;
  if (!s) return ko_yaml_fail(ctx, n, "expected a number");
  char *end = NULL;
  errno = 0;
  double v = strtod(s, &end);
  while (end && (*end == ' ' || *end == '\t')) end++;
  if (end == s || !end || *end != '\0')
    return ko_yaml_fail(ctx, n, "expected a number, found '%s'", s);
  if (!isfinite(v) || errno == ERANGE)
    return ko_yaml_fail(ctx, n, "the value '%s' is not a finite number", s);
  if ((check & KO_Y_POSITIVE) && !(v > 0))
    return ko_yaml_fail(ctx, n, "the value must be positive, found %s", s);
  if ((check & KO_Y_NONNEG) && !(v >= 0))
    return ko_yaml_fail(ctx, n, "the value must not be negative, found %s", s);
  *out = v * scale;
  return KO_OK;
}

ko_status ko_yaml_opt_number(const ko_ynode *map, const char *key, double scale, int check,
                             double *out, ko_ctx *ctx) {
  ko_ynode v;
  if (!ko_yaml_get(map, key, &v)) return KO_OK;
  return ko_yaml_number(&v, scale, check, out, ctx);
}

ko_status ko_yaml_req_number(const ko_ynode *map, const char *key, double scale, int check,
                             double *out, ko_ctx *ctx) {
  ko_ynode v;
  ko_status st = ko_yaml_require(map, key, &v, ctx);
  return st ? st : ko_yaml_number(&v, scale, check, out, ctx);
}

ko_status ko_yaml_numbers(const ko_ynode *node, size_t n, double scale, double *out,
                          ko_ctx *ctx) {
  if (!ko_yaml_is_seq(node) || ko_yaml_count(node) != n)
    return ko_yaml_fail(ctx, node, "expected a list of %zu numbers", n);
  for (size_t i = 0; i < n; i++) {
    ko_ynode item;
    ko_status st = ko_yaml_seq_at(node, i, &item, ctx);
    if (!st) st = ko_yaml_number(&item, scale, KO_Y_ANY, &out[i], ctx);
    if (st) return st;
  }
  return KO_OK;
}

ko_status ko_yaml_integer(const ko_ynode *n, long min, long max, long *out, ko_ctx *ctx) {
  const char *s = ko_yaml_is_scalar(n) && !ko_yaml_is_null(n) ? fy_node_get_scalar0(n->fyn)
                                                             : NULL;
  if (!s) return ko_yaml_fail(ctx, n, "expected an integer");
  char *end = NULL;
  errno = 0;
  long v = strtol(s, &end, 10);
  if (end == s || *end != '\0' || errno == ERANGE)
    return ko_yaml_fail(ctx, n, "expected an integer, found '%s'", s);
  if (v < min || v > max)
    return ko_yaml_fail(ctx, n, "the value %ld is outside %ld..%ld", v, min, max);
  *out = v;
  return KO_OK;
}

ko_status ko_yaml_bool(const ko_ynode *n, int *out, ko_ctx *ctx) {
  static const char *const yes[] = {"true", "True", "TRUE", "yes", "on", NULL};
  static const char *const no[] = {"false", "False", "FALSE", "no", "off", NULL};
  const char *s = ko_yaml_is_scalar(n) ? fy_node_get_scalar0(n->fyn) : NULL;
  for (size_t i = 0; s && yes[i]; i++) if (!strcmp(s, yes[i])) { *out = 1; return KO_OK; }
  for (size_t i = 0; s && no[i]; i++) if (!strcmp(s, no[i])) { *out = 0; return KO_OK; }
  return ko_yaml_fail(ctx, n, "expected true or false");
}

ko_status ko_yaml_opt_bool(const ko_ynode *map, const char *key, int *out, ko_ctx *ctx) {
  ko_ynode v;
  if (!ko_yaml_get(map, key, &v)) return KO_OK;
  return ko_yaml_bool(&v, out, ctx);
}

ko_status ko_yaml_choice(const ko_ynode *n, const char *const *choices, int *index,
                         ko_ctx *ctx) {
  const char *s;
  ko_status st = ko_yaml_string(n, &s, ctx);
  if (st) return st;
  char list[512] = "";
  size_t used = 0;
  for (int i = 0; choices[i]; i++) {
    if (!strcmp(s, choices[i])) { *index = i; return KO_OK; }
    int w = snprintf(list + used, sizeof list - used, "%s%s", i ? ", " : "", choices[i]);
    if (w > 0 && (size_t)w < sizeof list - used) used += (size_t)w;
  }
  return ko_yaml_fail(ctx, n, "unknown value '%s' (expected one of: %s)", s, list);
}
