/* C tests of the limits the header states (SWK_MAX_*, SWK_MIN_*): each is enforced at its stated value,
 * the value itself accepted and the next one refused; files that never end or cannot be read are
 * SWK_IO_ERROR naming their path; a school's goal is bounded like a swimmer's. */
#define _XOPEN_SOURCE 700 /* mkdtemp, ftruncate */
#include "test_common.h"

#include <unistd.h>

/* A world with one swimmer of dd.onnx; the caller releases both. */
static swk_world* one_swimmer(swk_controller* c, swk_id* id) {
  swk_world* w = NULL;
  CHECK(swk_world_create(&w) == SWK_OK);
  swk_swimmer_desc d = {{0, 0, 0}, NULL, 0, NULL, 0};
  CHECK(swk_world_add_swimmer(w, c, &d, id) == SWK_OK);
  return w;
}

/* /dev/zero reports size 0 and never ends: the read stops at SWK_MAX_MODEL_BYTES. */
static void test_endless_and_special_files(void) {
  swk_controller* c = NULL;
#if defined(__linux__)
  CHECK(swk_controller_load_file("/dev/zero", NULL, &c) == SWK_IO_ERROR && c == NULL);
  CHECK(strstr(swk_last_error_message(), "/dev/zero") && strstr(swk_last_error_message(), "SWK_MAX_MODEL_BYTES"));
  CHECK(swk_controller_load_file("/proc/self/mem", NULL, &c) == SWK_IO_ERROR && c == NULL);
  CHECK(strstr(swk_last_error_message(), "/proc/self/mem") != NULL);
  swk_controller* dd = load("dd.onnx");
  CHECK(swk_controller_load_domain_file(dd, "/dev/zero") == SWK_IO_ERROR);
  CHECK(strstr(swk_last_error_message(), "/dev/zero") != NULL);
  swk_controller_release(dd);
#endif
  /* The limit itself: a file of exactly SWK_MAX_MODEL_BYTES is read (and then is no model), one byte
     more is not read at all. Sparse files, so the test writes nothing. */
  char dir[] = "/tmp/swk_limits_XXXXXX";
  CHECK(mkdtemp(dir) != NULL);
  char path[256];
  snprintf(path, sizeof(path), "%s/big.onnx", dir);
  FILE* f = fopen(path, "wb");
  CHECK(f != NULL);
  if (f) {
    CHECK(ftruncate(fileno(f), (off_t)SWK_MAX_MODEL_BYTES) == 0);
    fclose(f);
    CHECK(swk_controller_load_file(path, NULL, &c) == SWK_MODEL_ERROR && c == NULL);
    f = fopen(path, "r+b");
    CHECK(f && ftruncate(fileno(f), (off_t)SWK_MAX_MODEL_BYTES + 1) == 0);
    if (f) fclose(f);
    CHECK(swk_controller_load_file(path, NULL, &c) == SWK_IO_ERROR && c == NULL);
    CHECK(strstr(swk_last_error_message(), path) && strstr(swk_last_error_message(), "SWK_MAX_MODEL_BYTES"));
  }
  remove(path);
  rmdir(dir);
  /* From memory the same limit holds (calloc: untouched pages cost nothing). */
  unsigned char* big = (unsigned char*)calloc((size_t)SWK_MAX_MODEL_BYTES + 1, 1);
  CHECK(big != NULL);
  if (big) {
    CHECK(swk_controller_load_memory(big, (size_t)SWK_MAX_MODEL_BYTES + 1, NULL, &c) == SWK_MODEL_ERROR && c == NULL);
    CHECK(strstr(swk_last_error_message(), "SWK_MAX_MODEL_BYTES") != NULL);
    free(big);
  }
}

static void test_threads(void) {
  size_t size = 0;
  unsigned char* data = read_all(model("tiny.onnx"), &size);
  size_t dsize = 0;
  unsigned char* dom = read_all(model("tiny.domain"), &dsize);
  swk_controller* c = NULL;
  swk_controller_options o = {SWK_MAX_INTRA_OP_THREADS, 0, dom, dsize};
  CHECK(swk_controller_load_memory(data, size, &o, &c) == SWK_OK && c);
  swk_controller_release(c);
  o.intra_op_threads = SWK_MAX_INTRA_OP_THREADS + 1;
  CHECK(swk_controller_load_memory(data, size, &o, &c) == SWK_INVALID_ARGUMENT && c == NULL);
  CHECK(strstr(swk_last_error_message(), "SWK_MAX_INTRA_OP_THREADS") != NULL);
  o.intra_op_threads = -1;
  CHECK(swk_controller_load_memory(data, size, &o, &c) == SWK_INVALID_ARGUMENT);
  free(data);
  free(dom);
}

static void test_school_goal_bounded(swk_controller* c) {
  swk_world* w = NULL;
  CHECK(swk_world_create(&w) == SWK_OK);
  swk_school_params p = swk_school_params_default();
  swk_id school = 0;
  CHECK(swk_school_create(w, &p, &school) == SWK_OK);
  /* The school's goal agrees with a swimmer's (need_position): the limit itself is a valid goal. */
  CHECK(swk_school_set_goal(w, school, SWK_POSITION_LIMIT, -SWK_POSITION_LIMIT) == SWK_OK);
  CHECK(swk_school_set_goal(w, school, 2.f * SWK_POSITION_LIMIT, 0.f) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "x beyond SWK_POSITION_LIMIT") != NULL);
  CHECK(swk_school_set_goal(w, school, 0.f, -2.f * SWK_POSITION_LIMIT) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "y beyond SWK_POSITION_LIMIT") != NULL);
  CHECK(swk_school_set_goal(w, school, NAN, 0.f) == SWK_INVALID_ARGUMENT);
  swk_id id = 0;
  swk_world* w2 = one_swimmer(c, &id);
  CHECK(swk_swimmer_set_goal(w2, id, 2.f * SWK_POSITION_LIMIT, 0.f, 0.5f, 0.25f) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "x beyond SWK_POSITION_LIMIT") != NULL);
  const float far[2] = {0.f, 2.f * SWK_POSITION_LIMIT};
  CHECK(swk_school_set_path(w, school, far, 1, 0) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "path point beyond SWK_POSITION_LIMIT") != NULL);
  swk_world_release(w2);
  swk_world_release(w);
}

static void test_paths(swk_controller* c) {
  swk_id id = 0, school = 0;
  swk_world* w = one_swimmer(c, &id);
  swk_school_params p = swk_school_params_default();
  CHECK(swk_school_create(w, &p, &school) == SWK_OK);
  const size_t n = SWK_MAX_PATH_POINTS + 1;
  float* xy = (float*)calloc(2 * n, sizeof(float));
  for (size_t i = 0; i < n; i++) xy[2 * i] = (float)i * 0.01f;
  CHECK(swk_swimmer_set_path(w, id, xy, SWK_MAX_PATH_POINTS, 0.5f, 0, 0.25f) == SWK_OK);
  CHECK(swk_swimmer_set_path(w, id, xy, n, 0.5f, 0, 0.25f) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "SWK_MAX_PATH_POINTS") != NULL);
  CHECK(swk_swimmer_set_path(w, id, xy, 0, 0.5f, 0, 0.25f) == SWK_INVALID_ARGUMENT);
  CHECK(swk_school_set_path(w, school, xy, SWK_MAX_PATH_POINTS, 1) == SWK_OK);
  CHECK(swk_school_set_path(w, school, xy, n, 1) == SWK_INVALID_ARGUMENT);
  free(xy);
  swk_world_release(w);
}

static void test_avoidance_and_distances(swk_controller* c) {
  swk_id id = 0;
  swk_world* w = one_swimmer(c, &id);
  CHECK(swk_swimmer_set_avoidance(w, id, SWK_MAX_AVOID_WEIGHT, 1.f) == SWK_OK);
  CHECK(swk_swimmer_set_avoidance(w, id, nextafterf(SWK_MAX_AVOID_WEIGHT, INFINITY), 1.f) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "SWK_MAX_AVOID_WEIGHT") != NULL);
  CHECK(swk_swimmer_set_avoidance(w, id, 0.f, 1.f) == SWK_OK);
  CHECK(swk_swimmer_set_avoidance(w, id, -1e-6f, 1.f) == SWK_INVALID_ARGUMENT);
  CHECK(swk_swimmer_set_avoidance(w, id, 1.f, SWK_MAX_AVOID_DISTANCE) == SWK_OK);
  CHECK(swk_swimmer_set_avoidance(w, id, 1.f, nextafterf(SWK_MAX_AVOID_DISTANCE, INFINITY)) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "SWK_MAX_AVOID_DISTANCE") != NULL);
  CHECK(swk_swimmer_set_avoidance(w, id, 1.f, SWK_MIN_DISTANCE) == SWK_INVALID_ARGUMENT); /* strictly greater */
  CHECK(strstr(swk_last_error_message(), "SWK_MIN_DISTANCE") != NULL);
  CHECK(swk_swimmer_set_avoidance(w, id, 1.f, nextafterf(SWK_MIN_DISTANCE, INFINITY)) == SWK_OK);
  /* School params: neighbor_radius and avoid_distance beyond SWK_MIN_DISTANCE, speed up to SWK_MAX_SPEED. */
  swk_school_params p = swk_school_params_default();
  swk_id school = 0;
  p.avoid_distance = SWK_MIN_DISTANCE;
  CHECK(swk_school_create(w, &p, &school) == SWK_INVALID_ARGUMENT);
  p.avoid_distance = nextafterf(SWK_MIN_DISTANCE, INFINITY);
  p.neighbor_radius = SWK_MIN_DISTANCE;
  CHECK(swk_school_create(w, &p, &school) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "SWK_MIN_DISTANCE") != NULL);
  p.neighbor_radius = nextafterf(SWK_MIN_DISTANCE, INFINITY);
  p.speed = SWK_MAX_SPEED;
  CHECK(swk_school_create(w, &p, &school) == SWK_OK);
  p.speed = nextafterf(SWK_MAX_SPEED, INFINITY);
  CHECK(swk_school_set_params(w, school, &p) == SWK_INVALID_ARGUMENT);
  /* Speeds, arrival radii and dt at their limits. */
  CHECK(swk_swimmer_set_goal(w, id, 1.f, 1.f, SWK_MAX_SPEED, SWK_MAX_ARRIVAL_RADIUS) == SWK_OK);
  CHECK(swk_swimmer_set_goal(w, id, 1.f, 1.f, nextafterf(SWK_MAX_SPEED, INFINITY), 1.f) == SWK_INVALID_ARGUMENT);
  CHECK(swk_swimmer_set_goal(w, id, 1.f, 1.f, 1.f, nextafterf(SWK_MAX_ARRIVAL_RADIUS, INFINITY)) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "SWK_MAX_ARRIVAL_RADIUS") != NULL);
  CHECK(swk_world_step(w, SWK_MAX_STEP_DT) == SWK_OK);
  CHECK(swk_world_step(w, nextafterf(SWK_MAX_STEP_DT, INFINITY)) == SWK_INVALID_ARGUMENT);
  swk_world_release(w);
}

static void test_directions(swk_controller* c) {
  swk_id id = 0, ob = 0;
  swk_world* w = one_swimmer(c, &id);
  const float m = SWK_MIN_DIRECTION_LENGTH, below = nextafterf(SWK_MIN_DIRECTION_LENGTH, 0.f);
  CHECK(swk_swimmer_set_direction(w, id, m, 0.f, 0.5f) == SWK_OK);
  CHECK(swk_swimmer_set_direction(w, id, 0.f, -m, 0.5f) == SWK_OK);
  CHECK(swk_swimmer_set_direction(w, id, below, 0.f, 0.5f) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "SWK_MIN_DIRECTION_LENGTH") != NULL);
  CHECK(swk_swimmer_set_direction(w, id, 0.f, 0.f, 0.5f) == SWK_INVALID_ARGUMENT);
  CHECK(swk_world_add_half_plane(w, 0.f, m, -5.f, &ob) == SWK_OK);
  CHECK(swk_world_add_half_plane(w, below, 0.f, -5.f, &ob) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "SWK_MIN_DIRECTION_LENGTH") != NULL);
  CHECK(swk_world_add_half_plane(w, 3e38f, 3e38f, 0.f, &ob) == SWK_INVALID_ARGUMENT); /* its length overflows */
  CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
  swk_world_release(w);
}

static void test_obstacles(swk_controller* c) {
  swk_id id = 0, ob = 0, first = 0;
  swk_world* w = one_swimmer(c, &id);
  int ok = 1;
  for (unsigned i = 0; i < SWK_MAX_OBSTACLES; i++) {
    ok &= (i % 2 ? swk_world_add_circle(w, 100.f + (float)i, 100.f, 0.5f, &ob)
                 : swk_world_add_half_plane(w, 0.f, 1.f, -100.f - (float)i, &ob)) == SWK_OK;
    if (i == 0) first = ob;
  }
  CHECK(ok);
  CHECK(swk_world_add_circle(w, 0.f, 50.f, 1.f, &ob) == SWK_CAPACITY);
  CHECK(strstr(swk_last_error_message(), "SWK_MAX_OBSTACLES") != NULL);
  CHECK(swk_world_add_half_plane(w, 1.f, 0.f, -50.f, &ob) == SWK_CAPACITY);
  CHECK(swk_world_remove_obstacle(w, first) == SWK_OK); /* a free slot again */
  CHECK(swk_world_add_circle(w, 0.f, 50.f, 1.f, &ob) == SWK_OK);
  CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
  swk_world_release(w);
}

int main(int argc, char** argv) {
  test_init(argc, argv);
  swk_controller* c = load("dd.onnx");
  test_endless_and_special_files();
  test_threads();
  test_school_goal_bounded(c);
  test_paths(c);
  test_avoidance_and_distances(c);
  test_directions(c);
  test_obstacles(c);
  swk_controller_release(c);
  return test_finish();
}
