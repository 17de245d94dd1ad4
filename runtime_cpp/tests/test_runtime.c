/* C tests of the public ABI against the reference controllers (written by mk/runtime.mk). */
#include "test_common.h"

/* Threads of this process (Linux: entries of /proc/self/task); -1 where that cannot be read. */
#if defined(__linux__)
#include <dirent.h>
static int thread_count(void) {
  DIR* d = opendir("/proc/self/task");
  if (!d) return -1;
  int n = 0;
  for (struct dirent* e; (e = readdir(d));)
    if (e->d_name[0] != '.') n++;
  closedir(d);
  return n;
}
#else
static int thread_count(void) { return -1; }
#endif

/* The ONNX Runtime environment lives as long as some controller does: releasing the last one releases it
   (an environment alive at exit races ONNX Runtime's static destructors), loading again must work, and
   load/release cycles must not accumulate threads. */
static void test_environment_lifetime(void) {
  int settled = -1;
  for (int round = 0; round < 3; round++) {
    swk_controller* a = NULL;
    swk_controller* b = NULL;
    CHECK(swk_controller_load_file(model("dd.onnx"), NULL, &a) == SWK_OK && a);
    CHECK(swk_controller_load_file(model("mm.onnx"), NULL, &b) == SWK_OK && b);
    swk_controller_release(a);
    swk_world* w = NULL;
    CHECK(swk_world_create(&w) == SWK_OK);
    swk_swimmer_desc d = {{0, 0, 0}, NULL, 0, NULL, 0};
    swk_id id = 0;
    CHECK(swk_world_add_swimmer(w, b, &d, &id) == SWK_OK);
    CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK); /* b still runs after a's release */
    swk_controller_release(b);                       /* deferred: the world still uses b */
    CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
    swk_world_release(w);
    swk_controller* bad = NULL;
    CHECK(swk_controller_load_memory("not a model at all", 18, NULL, &bad) == SWK_MODEL_ERROR && !bad);
    if (round == 0) settled = thread_count();
    else if (settled >= 0) CHECK(thread_count() == settled);
  }
}

static void test_load_and_metadata(void) {
  swk_controller* c = NULL;
  CHECK(swk_controller_load_file(model("dd.onnx"), NULL, &c) == SWK_OK && c);
  swk_controller_info info;
  CHECK(swk_controller_get_info(c, &info) == SWK_OK);
  CHECK(info.kind == SWK_KIND_DIRECT_DISTILLATION && info.state_dim == 13 && info.control_dim == 2);
  CHECK(info.joint_count == 4 && info.link_count == 5 && info.has_domain == 1);
  CHECK(fabsf(info.control_rate_hz - 30.f) < 1e-3f);
  char buf[256];
  size_t needed = 0;
  CHECK(swk_controller_get_metadata(c, "swimkit.controller_kind", buf, sizeof(buf), &needed) == SWK_OK);
  CHECK(strcmp(buf, "direct_distillation") == 0 && needed == strlen(buf) + 1);
  CHECK(swk_controller_get_metadata(c, "swimkit.controller_kind", buf, 3, &needed) == SWK_INVALID_ARGUMENT);
  CHECK(needed == strlen("direct_distillation") + 1);
  CHECK(swk_controller_get_metadata(c, "nope", buf, sizeof(buf), &needed) == SWK_NOT_FOUND);
  swk_link_shape links[5];
  swk_joint_desc joints[4];
  size_t count = 0;
  CHECK(swk_controller_get_links(c, links, 5, &count) == SWK_OK && links[0].radius > 0.f && count == 5);
  CHECK(swk_controller_get_links(c, links, 4, &count) == SWK_INVALID_ARGUMENT && count == 5);
  CHECK(strstr(swk_last_error_message(), "needs 5") != NULL);
  CHECK(swk_controller_get_joints(c, joints, 4, &count) == SWK_OK && joints[3].child == 4 && count == 4);
  swk_controller_release(c);

  size_t size = 0;
  unsigned char* data = read_all(model("mm.onnx"), &size);
  CHECK(data != NULL);
  /* From memory, the domain the model names must come along unless the caller says to go without. */
  CHECK(swk_controller_load_memory(data, size, NULL, &c) == SWK_INVALID_ARGUMENT && c == NULL);
  CHECK(strstr(swk_last_error_message(), "mm.domain") != NULL);
  swk_controller_options no_domain = {1, 1, NULL, 0};
  CHECK(swk_controller_load_memory(data, size, &no_domain, &c) == SWK_OK);
  CHECK(swk_controller_get_info(c, &info) == SWK_OK && info.kind == SWK_KIND_MOTION_MATCHING);
  CHECK(info.has_domain == 0 && info.future_samples == 6 && info.past_samples == 6);
  size_t dsize = 0;
  unsigned char* dom = read_all(model("mm.domain"), &dsize);
  CHECK(swk_controller_load_domain_memory(c, dom, dsize - 4) == SWK_MODEL_ERROR);
  CHECK(strstr(swk_last_error_message(), "size") != NULL);
  CHECK(swk_controller_load_domain_memory(c, dom, dsize) == SWK_OK);
  CHECK(swk_controller_get_info(c, &info) == SWK_OK && info.has_domain == 1);
  /* Truncated and corrupted models are errors with a message, never a crash. */
  swk_controller* bad = NULL;
  for (size_t cut = 0; cut < size; cut += size / 7 + 1) {
    CHECK(swk_controller_load_memory(data, cut, NULL, &bad) == SWK_MODEL_ERROR && bad == NULL);
    CHECK(strlen(swk_last_error_message()) > 0);
  }
  CHECK(swk_controller_load_file("/nonexistent/x.onnx", NULL, &bad) == SWK_IO_ERROR);
  CHECK(swk_controller_load_memory(NULL, 10, NULL, &bad) == SWK_INVALID_ARGUMENT);
  CHECK(swk_controller_load_file(model("bad_no_metadata.onnx"), NULL, &bad) == SWK_MODEL_ERROR);
  CHECK(strstr(swk_last_error_message(), "missing metadata") != NULL);
  CHECK(swk_controller_load_file(model("bad_width.onnx"), NULL, &bad) == SWK_MODEL_ERROR);
  CHECK(strstr(swk_last_error_message(), "width") != NULL);
  free(dom);
  free(data);
  swk_controller_release(c);
}

static void test_single_swimmer(void) {
  swk_controller* c = NULL;
  swk_world* w = NULL;
  CHECK(swk_controller_load_file(model("dd.onnx"), NULL, &c) == SWK_OK);
  CHECK(swk_world_create(&w) == SWK_OK);
  swk_swimmer_desc d = {{0.f, 0.f, 0.f}, NULL, 0, NULL, 0};
  swk_id id = 0;
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_OK);
  /* Target straight up (+y): the swimmer must turn left and end up heading roughly +y. */
  CHECK(swk_swimmer_set_direction(w, id, 0.f, 1.f, 0.5f) == SWK_OK);
  for (int i = 0; i < 150; i++) CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
  swk_pose2 p;
  CHECK(swk_swimmer_get_root(w, id, &p) == SWK_OK);
  CHECK(fabsf(p.heading - 1.5708f) < 0.35f);
  CHECK(p.y > 0.5f);
  /* Goal following: the swimmer gets close to a goal point. */
  CHECK(swk_swimmer_set_goal(w, id, 3.f, 3.f, 0.5f, 0.25f) == SWK_OK);
  for (int i = 0; i < 600; i++) swk_world_step(w, 1.f / 30.f);
  CHECK(swk_swimmer_get_root(w, id, &p) == SWK_OK);
  CHECK(hypotf(p.x - 3.f, p.y - 3.f) < 0.8f);
  /* Links: root link at the root; every link within the body length of the root. */
  swk_transform2 links[5];
  size_t count = 0;
  CHECK(swk_swimmer_get_links(w, id, links, 5, &count) == SWK_OK && count == 5);
  CHECK(links[0].x == p.x && links[0].y == p.y);
  for (int i = 1; i < 5; i++) CHECK(hypotf(links[i].x - p.x, links[i].y - p.y) < 0.8f);
  CHECK(swk_swimmer_get_links(w, id, links, 2, &count) == SWK_INVALID_ARGUMENT && count == 5);
  float state[13];
  CHECK(swk_swimmer_get_state(w, id, state, 13, &count) == SWK_OK && count == 13);
  /* Argument checks. */
  CHECK(swk_swimmer_set_direction(w, id, NAN, 1.f, 0.5f) == SWK_INVALID_ARGUMENT);
  CHECK(swk_swimmer_set_direction(w, id, 0.f, 0.f, 0.5f) == SWK_INVALID_ARGUMENT);
  CHECK(swk_swimmer_set_goal(w, id, 1.f, INFINITY, 0.5f, 0.25f) == SWK_INVALID_ARGUMENT);
  CHECK(swk_world_step(w, NAN) == SWK_INVALID_ARGUMENT);
  CHECK(swk_world_step(w, -1.f) == SWK_INVALID_ARGUMENT);
  CHECK(swk_world_step(NULL, 0.03f) == SWK_INVALID_ARGUMENT);
  CHECK(swk_swimmer_set_path(w, id, NULL, 3, 0.5f, 0, 0.3f) == SWK_INVALID_ARGUMENT);
  CHECK(swk_swimmer_get_root(w, id + 1, &p) == SWK_NOT_FOUND);
  CHECK(strstr(swk_last_error_message(), "unknown swimmer") != NULL);
  CHECK(swk_world_remove_swimmer(w, id) == SWK_OK);
  CHECK(swk_world_remove_swimmer(w, id) == SWK_NOT_FOUND);
  /* A new swimmer may reuse the slot, never the id. */
  swk_id id2 = 0;
  CHECK(swk_world_add_swimmer(w, c, &d, &id2) == SWK_OK && id2 != id);
  CHECK(swk_swimmer_get_root(w, id, &p) == SWK_NOT_FOUND);
  swk_controller_release(c); /* deferred: the world still runs it */
  CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
  swk_world_release(w);
}

static void test_path_and_mm(void) {
  swk_controller* c = NULL;
  swk_world* w = NULL;
  CHECK(swk_controller_load_file(model("mm.onnx"), NULL, &c) == SWK_OK);
  swk_world_create(&w);
  swk_swimmer_desc d = {{0.f, 0.f, 0.f}, NULL, 0, NULL, 0};
  swk_id id = 0;
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_OK);
  const float path[] = {2.f, 0.f, 2.f, 2.f, 0.f, 2.f};
  CHECK(swk_swimmer_set_path(w, id, path, 3, 0.5f, 0, 0.3f) == SWK_OK);
  float min_d[3] = {1e9f, 1e9f, 1e9f};
  for (int i = 0; i < 900; i++) {
    CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
    swk_pose2 p;
    swk_swimmer_get_root(w, id, &p);
    for (int k = 0; k < 3; k++) {
      float dd = hypotf(p.x - path[2 * k], p.y - path[2 * k + 1]);
      if (dd < min_d[k]) min_d[k] = dd;
    }
  }
  for (int k = 0; k < 3; k++) CHECK(min_d[k] < 0.6f);
  float traj[24];
  size_t n = 0;
  CHECK(swk_swimmer_get_trajectory(w, id, traj, 24, &n) == SWK_OK && n == 24);
  swk_world_release(w);
  swk_controller_release(c);
}

/* Runs a 40-member school past a circle toward a goal; returns the mean nearest-neighbour distance at
 * the end, and the centroid x and the smallest obstacle gap over the run. */
static float school_run(swk_controller* c, float w_separation, float* centroid_x, float* min_gap) {
  swk_world* w = NULL;
  swk_world_create(&w);
  swk_school_params prm = swk_school_params_default();
  prm.w_separation = w_separation;
  swk_id school = 0, obstacle = 0, wall = 0;
  CHECK(swk_school_create(w, &prm, &school) == SWK_OK);
  CHECK(swk_world_add_circle(w, 4.f, 0.f, 1.f, &obstacle) == SWK_OK);
  CHECK(swk_world_add_half_plane(w, 0.f, 1.f, -3.f, &wall) == SWK_OK);
  swk_id ids[40];
  for (int i = 0; i < 40; i++) {
    swk_swimmer_desc d = {{(float)(i % 8) * 0.3f - 1.f, (float)(i / 8) * 0.3f - 0.6f, 0.f}, NULL, 0, NULL, 0};
    CHECK(swk_world_add_swimmer(w, c, &d, &ids[i]) == SWK_OK);
    CHECK(swk_school_add_member(w, school, ids[i]) == SWK_OK);
  }
  CHECK(swk_school_set_goal(w, school, 9.f, 0.f) == SWK_OK);
  swk_pose2 roots[40];
  size_t n = 0;
  *min_gap = 1e9f;
  for (int s = 0; s < 900; s++) {
    CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
    CHECK(swk_world_get_roots(w, roots, 40, &n) == SWK_OK && n == 40);
    for (int i = 0; i < 40; i++) {
      float d = hypotf(roots[i].x - 4.f, roots[i].y) - 1.f;
      if (d < *min_gap) *min_gap = d;
    }
  }
  float nn_sum = 0.f;
  *centroid_x = 0.f;
  for (int i = 0; i < 40; i++) {
    float nn = 1e9f;
    for (int j = 0; j < 40; j++)
      if (j != i) {
        float p = hypotf(roots[i].x - roots[j].x, roots[i].y - roots[j].y);
        if (p < nn) nn = p;
      }
    nn_sum += nn / 40.f;
    *centroid_x += roots[i].x / 40.f;
  }
  swk_world_stats st;
  CHECK(swk_world_get_stats(w, &st) == SWK_OK && st.steps == 900 && st.nonfinite_resets == 0);
  swk_world_release(w);
  return nn_sum;
}

static void test_school(void) {
  swk_controller* c = NULL;
  swk_world* w = NULL;
  CHECK(swk_controller_load_file(model("mm.onnx"), NULL, &c) == SWK_OK);
  float cx = 0, gap = 0, cx0 = 0, gap0 = 0;
  float nn = school_run(c, 1.5f, &cx, &gap), nn0 = school_run(c, 0.f, &cx0, &gap0);
  printf("school: mean nearest neighbour %.3f m (no separation: %.3f), centroid x %.2f, min obstacle gap %.3f\n",
         nn, nn0, cx, gap);
  CHECK(cx > 6.f);        /* the school got past the obstacle toward the goal */
  CHECK(gap > 0.f);       /* without any root entering it */
  CHECK(nn > 0.2f && nn > 1.5f * nn0); /* separation spreads the members */

  /* Membership, removal and argument checks. */
  swk_world_create(&w);
  swk_school_params prm = swk_school_params_default();
  swk_id school = 0, obstacle = 0, ids[3];
  CHECK(swk_school_create(w, &prm, &school) == SWK_OK);
  prm.neighbor_radius = NAN;
  CHECK(swk_school_set_params(w, school, &prm) == SWK_INVALID_ARGUMENT);
  CHECK(swk_world_add_circle(w, 4.f, 0.f, -1.f, &obstacle) == SWK_INVALID_ARGUMENT);
  CHECK(swk_world_add_half_plane(w, 0.f, 0.f, 1.f, &obstacle) == SWK_INVALID_ARGUMENT);
  CHECK(swk_world_add_circle(w, 4.f, 0.f, 1.f, &obstacle) == SWK_OK);
  for (int i = 0; i < 3; i++) {
    swk_swimmer_desc d = {{(float)i, 0.f, 0.f}, NULL, 0, NULL, 0};
    CHECK(swk_world_add_swimmer(w, c, &d, &ids[i]) == SWK_OK);
    CHECK(swk_school_add_member(w, school, ids[i]) == SWK_OK);
  }
  CHECK(swk_school_add_member(w, school, ids[0]) == SWK_INVALID_ARGUMENT);
  CHECK(swk_swimmer_set_direction(w, ids[0], 1.f, 0.f, 0.5f) == SWK_INVALID_ARGUMENT);
  CHECK(swk_school_remove_member(w, school, ids[1]) == SWK_OK);
  CHECK(swk_swimmer_set_direction(w, ids[1], 1.f, 0.f, 0.5f) == SWK_OK);
  CHECK(swk_world_remove_swimmer(w, ids[2]) == SWK_OK);
  CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
  CHECK(swk_school_remove(w, school) == SWK_OK);
  CHECK(swk_school_set_goal(w, school, 0.f, 0.f) == SWK_NOT_FOUND);
  CHECK(swk_world_remove_obstacle(w, obstacle) == SWK_OK);
  CHECK(swk_world_remove_obstacle(w, obstacle) == SWK_NOT_FOUND);
  CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
  swk_world_release(w);
  swk_controller_release(c);
}

static double rollout_max_speed(const char* name, int projection) {
  swk_controller* c = NULL;
  swk_world* w = NULL;
  swk_controller_load_file(model(name), NULL, &c);
  swk_world_create(&w);
  swk_world_set_projection(w, projection);
  swk_swimmer_desc d = {{0.f, 0.f, 0.f}, NULL, 0, NULL, 0};
  swk_id id = 0;
  swk_world_add_swimmer(w, c, &d, &id);
  swk_swimmer_set_direction(w, id, 1.f, 1.f, 0.5f);
  double vmax = 0;
  for (int i = 0; i < 600; i++) {
    swk_world_step(w, 1.f / 30.f);
    float s[13];
    size_t n;
    swk_swimmer_get_state(w, id, s, 13, &n);
    double v = hypot(s[0], s[1]);
    if (!(v <= vmax)) vmax = v; /* NaN propagates into vmax */
  }
  swk_world_release(w);
  swk_controller_release(c);
  return vmax;
}

static void test_projection(void) {
  /* The drifting controller leaves the domain and diverges; projection keeps it bounded. */
  double with = rollout_max_speed("dd_drift.onnx", 1), without = rollout_max_speed("dd_drift.onnx", 0);
  printf("drift rollout: max speed with projection %.3g, without %.3g\n", with, without);
  CHECK(with < 2.0);
  CHECK(!(without < 10.0));
}

int main(int argc, char** argv) {
  test_init(argc, argv);
  CHECK(swk_api_version() == SWK_API_VERSION);
  CHECK(swk_noop(1) == SWK_OK && swk_noop(-1) == SWK_INVALID_ARGUMENT);
  test_environment_lifetime();
  test_load_and_metadata();
  test_single_swimmer();
  test_path_and_mm();
  test_school();
  test_projection();
  return test_finish();
}
