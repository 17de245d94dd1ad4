/* C tests of the ABI's edges: array lengths, the size-query convention, I/O errors with paths, domain
 * loading, double release, ids tied to one world and kind, and finite, bounded read-backs. */
#define _XOPEN_SOURCE 700 /* mkdtemp */
#include "test_common.h"

#include <unistd.h>

static void test_array_lengths(void) {
  swk_controller* c = load("dd.onnx");
  swk_world* w = NULL;
  swk_world_create(&w);
  swk_id id = 0;
  float three[3] = {0, 0, 0}, big[13], rec[66];
  memset(rec, 0, sizeof(rec));
  swk_swimmer_desc d = {{0, 0, 0}, three, 3, NULL, 0};
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_INVALID_ARGUMENT); /* was read past its end */
  CHECK(strstr(swk_last_error_message(), "has 3 floats, the controller wants 13") != NULL);
  d.initial_state = NULL;
  d.initial_state_count = 13;
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_INVALID_ARGUMENT);
  for (int i = 0; i < 13; i++) big[i] = 1e30f;
  d.initial_state = big;
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_INVALID_ARGUMENT && strstr(swk_last_error_message(), "bound"));
  for (int i = 0; i < 13; i++) big[i] = 0.1f;
  d.initial_recurrent = rec;
  d.initial_recurrent_count = 65;
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_INVALID_ARGUMENT);
  d.initial_recurrent_count = 66;
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_OK);
  swk_world_release(w);
  swk_controller_release(c);
}

/* NULL buffer: the count and SWK_OK, for every read-back; a short buffer names the size it needs. */
static void test_size_queries(void) {
  swk_controller* c = load("mm.onnx");
  swk_world* w = NULL;
  swk_world_create(&w);
  swk_swimmer_desc d = {{0, 0, 0}, NULL, 0, NULL, 0};
  swk_id id = 0;
  for (int i = 0; i < 3; i++) CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_OK);
  swk_world_step(w, 1.f / 30.f);
  size_t n = 0;
  CHECK(swk_world_get_ids(w, NULL, 0, &n) == SWK_OK && n == 3);
  CHECK(swk_world_get_roots(w, NULL, 0, &n) == SWK_OK && n == 3);
  CHECK(swk_world_get_links(w, NULL, 0, &n) == SWK_OK && n == 15);
  CHECK(swk_world_get_events(w, NULL, 0, &n) == SWK_OK);
  CHECK(swk_swimmer_get_links(w, id, NULL, 0, &n) == SWK_OK && n == 5);
  CHECK(swk_swimmer_get_state(w, id, NULL, 0, &n) == SWK_OK && n == 13);
  CHECK(swk_swimmer_get_trajectory(w, id, NULL, 0, &n) == SWK_OK && n == 24);
  CHECK(swk_controller_get_links(c, NULL, 0, &n) == SWK_OK && n == 5);
  CHECK(swk_controller_get_joints(c, NULL, 0, &n) == SWK_OK && n == 4);
  CHECK(swk_controller_get_metadata(c, "swimkit.controller_kind", NULL, 0, &n) == SWK_OK && n == 16);
  CHECK(swk_swimmer_get_links(w, id, NULL, 0, NULL) == SWK_INVALID_ARGUMENT);
  swk_pose2 roots[2];
  float st[12];
  char small[4];
  CHECK(swk_world_get_roots(w, roots, 2, &n) == SWK_INVALID_ARGUMENT && n == 3);
  CHECK(strstr(swk_last_error_message(), "needs 3") != NULL);
  CHECK(swk_swimmer_get_state(w, id, st, 12, &n) == SWK_INVALID_ARGUMENT && strstr(swk_last_error_message(), "needs 13"));
  CHECK(swk_controller_get_metadata(c, "swimkit.controller_kind", small, 4, &n) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "needs 16") != NULL);
  swk_world_release(w);
  swk_controller_release(c);
}

static void copy_file(const char* from, const char* to) {
  size_t n = 0;
  unsigned char* data = read_all(from, &n);
  FILE* f = fopen(to, "wb");
  if (f && data) fwrite(data, 1, n, f);
  if (f) fclose(f);
  free(data);
}

static void test_io_and_domains(void) {
  swk_controller* c = NULL;
  /* A directory is an I/O error naming it, not an internal one. */
  CHECK(swk_controller_load_file(g_dir, NULL, &c) == SWK_IO_ERROR && c == NULL);
  CHECK(strstr(swk_last_error_message(), g_dir) && strstr(swk_last_error_message(), "directory"));
  CHECK(swk_controller_load_file("/nonexistent/x.onnx", NULL, &c) == SWK_IO_ERROR);
  CHECK(strstr(swk_last_error_message(), "/nonexistent/x.onnx") != NULL);
  /* A model copied without its sidecar: a clear error, or no projection when asked for. */
  char dir[] = "/tmp/swk_test_XXXXXX";
  CHECK(mkdtemp(dir) != NULL);
  char path[256];
  snprintf(path, sizeof(path), "%s/dd.onnx", dir);
  copy_file(model("dd.onnx"), path);
  CHECK(swk_controller_load_file(path, NULL, &c) == SWK_IO_ERROR && c == NULL);
  CHECK(strstr(swk_last_error_message(), "dd.domain") && strstr(swk_last_error_message(), "allow_missing_domain"));
  swk_controller_options opt = {1, 1, NULL, 0};
  swk_controller_info info;
  CHECK(swk_controller_load_file(path, &opt, &c) == SWK_OK);
  CHECK(swk_controller_get_info(c, &info) == SWK_OK && info.has_domain == 0);
  swk_controller_release(c);
  remove(path);
  rmdir(dir);
  /* From memory, with the domain bytes in the same call. */
  size_t size = 0, dsize = 0;
  unsigned char* data = read_all(model("dd.onnx"), &size);
  unsigned char* dom = read_all(model("dd.domain"), &dsize);
  swk_controller_options with = {1, 0, dom, dsize};
  CHECK(swk_controller_load_memory(data, size, &with, &c) == SWK_OK);
  CHECK(swk_controller_get_info(c, &info) == SWK_OK && info.has_domain == 1);
  swk_controller_release(c);
  with.domain_size = dsize - 4;
  CHECK(swk_controller_load_memory(data, size, &with, &c) == SWK_MODEL_ERROR && c == NULL);
  with.domain_data = NULL;
  CHECK(swk_controller_load_memory(data, size, &with, &c) == SWK_INVALID_ARGUMENT && c == NULL);
  free(data);
  free(dom);
}

/* Releasing twice does nothing; a released handle's calls are errors, not crashes. */
static void test_double_release(void) {
  swk_controller* c = load("dd.onnx");
  swk_world* w = NULL;
  swk_world_create(&w);
  swk_swimmer_desc d = {{0, 0, 0}, NULL, 0, NULL, 0};
  swk_id id = 0;
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_OK);
  swk_controller_release(c);
  swk_controller_release(c); /* must not drop the world's reference */
  CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
  swk_controller_info info;
  CHECK(swk_controller_get_info(c, &info) == SWK_INVALID_ARGUMENT && strstr(swk_last_error_message(), "released"));
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_INVALID_ARGUMENT);
  swk_world_release(w);
  swk_world_release(w);
  swk_controller_release(c); /* a tombstone by now */
  CHECK(swk_world_step(w, 1.f / 30.f) == SWK_INVALID_ARGUMENT && strstr(swk_last_error_message(), "released"));
  swk_pose2 p;
  CHECK(swk_swimmer_get_root(w, id, &p) == SWK_INVALID_ARGUMENT);
  swk_world_release(NULL);
  swk_controller_release(NULL);
}

/* Another world's id, or an id of another kind, is SWK_NOT_FOUND. */
static void test_ids_tied_to_world(void) {
  swk_controller* c = load("dd.onnx");
  swk_world *a = NULL, *b = NULL;
  swk_world_create(&a);
  swk_world_create(&b);
  swk_swimmer_desc d = {{0, 0, 0}, NULL, 0, NULL, 0};
  swk_id ia = 0, ib = 0, school = 0, ob = 0;
  CHECK(swk_world_add_swimmer(a, c, &d, &ia) == SWK_OK);
  CHECK(swk_world_add_swimmer(b, c, &d, &ib) == SWK_OK);
  CHECK(ia != ib && ia != 0 && ib != 0);
  swk_pose2 p;
  CHECK(swk_swimmer_get_root(b, ia, &p) == SWK_NOT_FOUND);
  CHECK(swk_world_remove_swimmer(a, ib) == SWK_NOT_FOUND);
  swk_school_params prm = swk_school_params_default();
  CHECK(swk_school_create(a, &prm, &school) == SWK_OK);
  CHECK(swk_world_add_circle(a, 5.f, 5.f, 1.f, &ob) == SWK_OK);
  CHECK(swk_swimmer_get_root(a, school, &p) == SWK_NOT_FOUND);
  CHECK(swk_school_add_member(a, ia, ia) == SWK_NOT_FOUND);
  CHECK(swk_school_add_member(b, school, ib) == SWK_NOT_FOUND);
  CHECK(swk_world_remove_obstacle(b, ob) == SWK_NOT_FOUND);
  CHECK(swk_world_remove_obstacle(a, school) == SWK_NOT_FOUND);
  CHECK(swk_swimmer_get_root(a, ia + ((swk_id)1 << 32), &p) == SWK_NOT_FOUND);
  CHECK(swk_world_remove_obstacle(a, ob) == SWK_OK);
  swk_world_release(a);
  swk_world_release(b);
  swk_controller_release(c);
}

static int pose_ok(swk_pose2 p) {
  return fabsf(p.x) <= SWK_POSITION_LIMIT && fabsf(p.y) <= SWK_POSITION_LIMIT && fabsf(p.heading) <= 3.1416f;
}

/* Runaway states are reset and counted, with or without a domain; positions stop at the world's bound;
 * headings are wrapped on input. */
static void test_bounded_read_backs(void) {
  swk_controller* c = load("dd_drift.onnx");
  swk_world* w = NULL;
  swk_world_create(&w);
  swk_world_set_projection(w, 0);
  float s0[13];
  for (int i = 0; i < 13; i++) s0[i] = 9000.f;
  swk_swimmer_desc d = {{0.f, 0.f, 1e30f}, s0, 13, NULL, 0};
  swk_id id = 0, edge = 0;
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_OK);
  swk_pose2 p;
  CHECK(swk_swimmer_get_root(w, id, &p) == SWK_OK && fabsf(p.heading) <= 3.1416f);
  for (int i = 0; i < 13; i++) s0[i] = 0.f;
  s0[0] = 9000.f; /* root velocity along +x, toward the bound */
  swk_swimmer_desc e = {{SWK_POSITION_LIMIT - 100.f, 0.f, 0.f}, s0, 13, NULL, 0};
  swk_controller* calm = load("dd.onnx"); /* decays rather than drifts: it reaches the bound */
  CHECK(swk_world_add_swimmer(w, calm, &e, &edge) == SWK_OK);
  int ok = 1;
  for (int k = 0; k < 300; k++) {
    CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
    swk_pose2 roots[2];
    swk_transform2 links[10];
    float st[13];
    size_t n = 0;
    ok &= swk_world_get_roots(w, roots, 2, &n) == SWK_OK && pose_ok(roots[0]) && pose_ok(roots[1]);
    ok &= swk_world_get_links(w, links, 10, &n) == SWK_OK;
    for (int i = 0; i < 10; i++) ok &= isfinite(links[i].x) && isfinite(links[i].y) && fabsf(links[i].angle) <= 3.1416f;
    swk_id both[2] = {id, edge};
    for (int j = 0; j < 2; j++) {
      ok &= swk_swimmer_get_state(w, both[j], st, 13, &n) == SWK_OK;
      for (int i = 0; i < 13; i++) ok &= fabsf(st[i]) <= SWK_STATE_LIMIT;
    }
  }
  swk_world_stats st;
  CHECK(swk_world_get_stats(w, &st) == SWK_OK);
  printf("bounds: %llu out-of-bounds resets, %llu non-finite resets in 300 ticks\n",
         (unsigned long long)st.bound_resets, (unsigned long long)st.nonfinite_resets);
  CHECK(ok);
  CHECK(st.bound_resets >= 2);
  CHECK(swk_swimmer_get_root(w, edge, &p) == SWK_OK && p.x <= SWK_POSITION_LIMIT && p.x > SWK_POSITION_LIMIT - 300.f);
  swk_world_release(w);
  swk_controller_release(c);
  swk_controller_release(calm);
}

int main(int argc, char** argv) {
  test_init(argc, argv);
  test_array_lengths();
  test_size_queries();
  test_io_and_domains();
  test_double_release();
  test_ids_tied_to_world();
  test_bounded_read_backs();
  return test_finish();
}
