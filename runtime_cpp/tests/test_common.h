/* Shared by the C tests of the public ABI: a CHECK that counts and reports, the reference controllers'
 * folder (argv[1], written by mk/runtime.mk), and reading a whole file. */
#ifndef SWK_TEST_COMMON_H
#define SWK_TEST_COMMON_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "swimkit/swimkit.h"

static int g_failed = 0, g_passed = 0;
#define CHECK(cond)                                                                \
  do {                                                                             \
    if (cond) g_passed++;                                                          \
    else { g_failed++; fprintf(stderr, "%s:%d: CHECK(%s) failed; last error: %s\n", \
                               __FILE__, __LINE__, #cond, swk_last_error_message()); } \
  } while (0)

static char g_dir[1024];
static inline const char* model(const char* name) {
  static char buf[1200];
  snprintf(buf, sizeof(buf), "%s/%s", g_dir, name);
  return buf;
}

static inline unsigned char* read_all(const char* path, size_t* size) {
  FILE* f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  unsigned char* d = (unsigned char*)malloc((size_t)n);
  *size = fread(d, 1, (size_t)n, f);
  fclose(f);
  return d;
}

/* A reference controller from the models folder, loaded with the default options. */
static inline swk_controller* load(const char* name) {
  swk_controller* c = NULL;
  CHECK(swk_controller_load_file(model(name), NULL, &c) == SWK_OK && c);
  return c;
}

static void test_init(int argc, char** argv) {
  snprintf(g_dir, sizeof(g_dir), "%s", argc > 1 ? argv[1] : "build/runtime/models");
}

static int test_finish(void) {
  printf("%d passed, %d failed\n", g_passed, g_failed);
  return g_failed ? 1 : 0;
}

#endif
