/* Shared part of the libFuzzer targets (tests/fuzz/fuzz_*.c, docs/fuzzing.md).
 * The readers take a path, so each input is written to a file in a private
 * directory that mirrors the source tree's layout: in/ holds links to the
 * entries of frames/, objectives/ (with maneuvers/), tests/data/frames,
 * tests/data/vehicle and tests/data/bdf (with parts/), and frames/ beside it
 * links to the source frames/.  An input that names `paper-kart.yaml`,
 * `maneuvers/corner.yaml`, `reference-kart.yaml` (which extends
 * ../frames/paper-kart.yaml) or `parts/rest.bdf` therefore reaches the same
 * files as in the source tree, and the readers' path handling is fuzzed too.
 *
 * A target defines KO_FUZZ_INPUT_NAME (the input's file name, whose
 * extension the readers may look at) before including this header, and
 * ko_fuzz_read, which reads the file at path with one reader and frees what
 * it made; this header defines libFuzzer's two entry points. */
#ifndef KO_FUZZ_UTIL_H
#define KO_FUZZ_UTIL_H

#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/core.h"

static char ko_fuzz_root[512];   /* the private directory */
static char ko_fuzz_input[4096]; /* the file each input is written to */

/* Removes the private directory: the links and the input in in/, then the
 * frames/ link (run at exit). */
static void ko_fuzz_cleanup(void) {
  char dir[4096], p[4096 + 256];
  snprintf(dir, sizeof dir, "%s/in", ko_fuzz_root);
  DIR *d = opendir(dir);
  if (d) {
    for (struct dirent *e; (e = readdir(d)) != NULL;) {
      if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
      snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
      unlink(p);
    }
    closedir(d);
  }
  rmdir(dir);
  snprintf(p, sizeof p, "%s/frames", ko_fuzz_root);
  unlink(p);
  rmdir(ko_fuzz_root);
}

/* Links every entry of directory src (relative to the source tree) into dir,
 * keeping the first of two entries with the same name. */
static void ko_fuzz_link_entries(const char *dir, const char *src) {
  char from[4096], to[4096];
  snprintf(from, sizeof from, "%s/%s", KO_SOURCE_DIR, src);
  DIR *d = opendir(from);
  if (!d) return;
  for (struct dirent *e; (e = readdir(d)) != NULL;) {
    if (e->d_name[0] == '.') continue;
    snprintf(from, sizeof from, "%s/%s/%s", KO_SOURCE_DIR, src, e->d_name);
    snprintf(to, sizeof to, "%s/%s", dir, e->d_name);
    if (symlink(from, to) != 0) continue; /* a name already linked */
  }
  closedir(d);
}

/* Makes the private directory under $TMPDIR (/tmp when unset or not an
 * absolute path) and sets ko_fuzz_input to in/NAME.  Each input is written
 * and truncated there once per execution, so a memory file system (run.sh
 * picks /dev/shm) spares the disk file system's flush on every rewrite.
 * Aborts (a harness failure, not a finding) when the directory cannot be
 * made. */
static void ko_fuzz_setup(const char *name) {
  char dir[4096], src[4096];
  const char *tmp = getenv("TMPDIR");
  if (!tmp || tmp[0] != '/' || strlen(tmp) > 400) tmp = "/tmp";
  snprintf(ko_fuzz_root, sizeof ko_fuzz_root, "%s/kartopt-fuzz-XXXXXX", tmp);
  if (!mkdtemp(ko_fuzz_root)) abort();
  atexit(ko_fuzz_cleanup);
  snprintf(dir, sizeof dir, "%s/in", ko_fuzz_root);
  if (mkdir(dir, 0700) != 0) abort();
  snprintf(src, sizeof src, "%s/frames", KO_SOURCE_DIR);
  snprintf(ko_fuzz_input, sizeof ko_fuzz_input, "%s/frames", ko_fuzz_root);
  if (symlink(src, ko_fuzz_input) != 0) abort();
  static const char *const sources[] = {"frames", "objectives", "tests/data/frames",
                                        "tests/data/vehicle", "tests/data/bdf"};
  for (size_t i = 0; i < sizeof sources / sizeof sources[0]; i++)
    ko_fuzz_link_entries(dir, sources[i]);
  snprintf(ko_fuzz_input, sizeof ko_fuzz_input, "%s/%s", dir, name);
}

/* Writes the input to ko_fuzz_input; 0 on success. */
static int ko_fuzz_write(const uint8_t *data, size_t size) {
  FILE *f = fopen(ko_fuzz_input, "wb");
  if (!f) return -1;
  size_t n = size ? fwrite(data, 1, size, f) : 0;
  int bad = fclose(f) != 0 || n != size;
  return bad ? -1 : 0;
}

static void ko_fuzz_read(const char *path, ko_ctx *ctx);

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerInitialize(int *argc, char ***argv) {
  (void)argc;
  (void)argv;
  ko_fuzz_setup(KO_FUZZ_INPUT_NAME);
  return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (ko_fuzz_write(data, size)) return 0;
  ko_ctx ctx;
  ko_ctx_init(&ctx);
  ko_fuzz_read(ko_fuzz_input, &ctx);
  return 0;
}

#endif
