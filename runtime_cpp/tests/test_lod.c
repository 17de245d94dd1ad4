/* C tests of level of detail (swk_world_set_camera, swk_world_set_lod_bands): bad arguments and the
 * default bands; band assignment by distance from the camera, at once when a swimmer comes nearer, and
 * every tick without a camera or bands; read-backs of a far swimmer stay interpolated between ticks
 * and move as smoothly as at full rate; arrival and path events still fire for far swimmers; a school
 * swimming abreast within its separation radius plays on. */
#include "test_common.h"

static swk_id add_at(swk_world* w, swk_controller* c, float x, float y, float heading) {
  swk_swimmer_desc d = {{x, y, heading}, NULL, 0, NULL, 0};
  swk_id id = 0;
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_OK);
  return id;
}

static uint32_t lod_of(swk_world* w, swk_id id) {
  uint32_t d = 0;
  CHECK(swk_swimmer_get_lod(w, id, &d) == SWK_OK);
  return d;
}

static void steps(swk_world* w, int n, float dt) {
  for (int i = 0; i < n; i++) CHECK(swk_world_step(w, dt) == SWK_OK);
}

/* Every swimmer of w far: the camera 900 m off and one band from 1 m at divisor 8. */
static void all_far(swk_world* w) {
  const swk_lod_band band = {1.f, 8u};
  CHECK(swk_world_set_camera(w, -900.f, 0.f) == SWK_OK);
  CHECK(swk_world_set_lod_bands(w, &band, 1) == SWK_OK);
}

static void test_arguments(void) {
  swk_world* w = NULL;
  CHECK(swk_world_create(&w) == SWK_OK);
  swk_lod_band got[SWK_MAX_LOD_BANDS + 1];
  size_t n = 99;
  CHECK(swk_world_get_lod_bands(w, NULL, 0, &n) == SWK_OK && n == 3); /* the defaults */
  CHECK(swk_world_get_lod_bands(w, got, 2, &n) == SWK_INVALID_ARGUMENT && n == 3);
  CHECK(swk_world_get_lod_bands(w, got, SWK_MAX_LOD_BANDS, &n) == SWK_OK && n == 3);
  CHECK(got[0].distance == 20.f && got[0].divisor == 2 && got[1].distance == 40.f && got[1].divisor == 4);
  CHECK(got[2].distance == 80.f && got[2].divisor == 8);
  CHECK(swk_world_set_camera(NULL, 0.f, 0.f) == SWK_INVALID_ARGUMENT);
  CHECK(swk_world_set_camera(w, NAN, 0.f) == SWK_INVALID_ARGUMENT);
  CHECK(swk_world_set_camera(w, 0.f, INFINITY) == SWK_INVALID_ARGUMENT);
  CHECK(swk_world_set_camera(w, 2.f * SWK_POSITION_LIMIT, 0.f) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "SWK_POSITION_LIMIT") != NULL);
  CHECK(swk_world_set_camera(w, SWK_POSITION_LIMIT, -SWK_POSITION_LIMIT) == SWK_OK);
  swk_lod_band b[SWK_MAX_LOD_BANDS + 1];
  for (int k = 0; k <= SWK_MAX_LOD_BANDS; k++) b[k].distance = 10.f * (k + 1), b[k].divisor = 2u + k;
  b[SWK_MAX_LOD_BANDS - 1].divisor = SWK_MAX_LOD_DIVISOR;
  CHECK(swk_world_set_lod_bands(w, b, SWK_MAX_LOD_BANDS) == SWK_OK);
  CHECK(swk_world_set_lod_bands(w, b, SWK_MAX_LOD_BANDS + 1) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "SWK_MAX_LOD_BANDS") != NULL);
  CHECK(swk_world_set_lod_bands(w, NULL, 1) == SWK_INVALID_ARGUMENT);
  CHECK(swk_world_set_lod_bands(NULL, b, 1) == SWK_INVALID_ARGUMENT);
  const float bad_distance[] = {0.f, -1.f, NAN, INFINITY, nextafterf(SWK_MAX_LOD_DISTANCE, INFINITY)};
  for (int k = 0; k < 5; k++) {
    swk_lod_band one = {bad_distance[k], 2u};
    CHECK(swk_world_set_lod_bands(w, &one, 1) == SWK_INVALID_ARGUMENT);
  }
  swk_lod_band edge = {SWK_MAX_LOD_DISTANCE, SWK_MAX_LOD_DIVISOR};
  CHECK(swk_world_set_lod_bands(w, &edge, 1) == SWK_OK);
  const uint32_t bad_divisor[] = {0u, 1u, SWK_MAX_LOD_DIVISOR + 1u};
  for (int k = 0; k < 3; k++) {
    swk_lod_band one = {5.f, bad_divisor[k]};
    CHECK(swk_world_set_lod_bands(w, &one, 1) == SWK_INVALID_ARGUMENT);
    CHECK(strstr(swk_last_error_message(), "SWK_MAX_LOD_DIVISOR") != NULL);
  }
  swk_lod_band order[2] = {{20.f, 2u}, {20.f, 4u}}; /* distances must increase */
  CHECK(swk_world_set_lod_bands(w, order, 2) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "increase") != NULL);
  order[1].distance = 30.f, order[1].divisor = 2u; /* and divisors */
  CHECK(swk_world_set_lod_bands(w, order, 2) == SWK_INVALID_ARGUMENT);
  /* A failed call keeps the bands it found. */
  CHECK(swk_world_get_lod_bands(w, got, SWK_MAX_LOD_BANDS, &n) == SWK_OK && n == 1 && got[0].divisor == SWK_MAX_LOD_DIVISOR);
  CHECK(swk_world_set_lod_bands(w, NULL, 0) == SWK_OK);
  CHECK(swk_world_get_lod_bands(w, NULL, 0, &n) == SWK_OK && n == 0);
  uint32_t d = 0;
  CHECK(swk_swimmer_get_lod(w, 12345, &d) == SWK_NOT_FOUND);
  swk_controller* c = load("dd.onnx");
  const swk_id id = add_at(w, c, 0.f, 0.f, 0.f);
  CHECK(swk_swimmer_get_lod(w, id, NULL) == SWK_INVALID_ARGUMENT);
  CHECK(lod_of(w, id) == 1);
  swk_world_release(w);
  CHECK(swk_world_set_camera(w, 0.f, 0.f) == SWK_INVALID_ARGUMENT); /* a released world */
  CHECK(swk_swimmer_get_lod(w, id, &d) == SWK_INVALID_ARGUMENT);
  swk_controller_release(c);
}

/* Swimmers 5, 25, 50 and 100 m from the origin, swimming across the line of sight (their distance
   stays in band): the default bands give them divisors 1, 2, 4 and 8. */
static void test_bands(void) {
  swk_controller* c = load("mm.onnx");
  swk_world* w = NULL;
  CHECK(swk_world_create(&w) == SWK_OK);
  const float at[4] = {5.f, 25.f, 50.f, 100.f};
  const uint32_t want[4] = {1, 2, 4, 8};
  swk_id id[4];
  for (int k = 0; k < 4; k++) id[k] = add_at(w, c, at[k], 0.f, 1.5707963f);
  steps(w, 60, 1.f / 30.f);
  for (int k = 0; k < 4; k++) CHECK(lod_of(w, id[k]) == 1); /* no camera: every tick */
  CHECK(swk_world_set_camera(w, 0.f, 0.f) == SWK_OK);
  steps(w, 8, 1.f / 30.f);
  for (int k = 0; k < 4; k++) CHECK(lod_of(w, id[k]) == want[k]);
  /* The camera comes to the farthest: it runs every tick from the next step. */
  CHECK(swk_world_set_camera(w, 100.f, 0.f) == SWK_OK);
  steps(w, 1, 1.f / 30.f);
  CHECK(lod_of(w, id[3]) == 1);
  CHECK(lod_of(w, id[0]) == 8); /* 95 m from it now, at its next controller tick at the latest */
  /* No bands: all every tick, at once. */
  CHECK(swk_world_set_lod_bands(w, NULL, 0) == SWK_OK);
  steps(w, 1, 1.f / 30.f);
  for (int k = 0; k < 4; k++) CHECK(lod_of(w, id[k]) == 1);
  /* A new swimmer far away runs every tick for its first 1.5 s, then at its band's rate. */
  const swk_lod_band band = {1.f, 4u};
  CHECK(swk_world_set_lod_bands(w, &band, 1) == SWK_OK);
  const swk_id late = add_at(w, c, -300.f, 0.f, 0.f);
  steps(w, 30, 1.f / 30.f);
  CHECK(lod_of(w, late) == 1);
  steps(w, 30, 1.f / 30.f);
  CHECK(lod_of(w, late) == 4);
  swk_world_release(w);
  swk_controller_release(c);
}

/* A far swimmer stepped at twice its control rate: every other read-back lies half way between its
   neighbours (interpolated as at full rate), and its links move no more per tick than a full-rate
   twin's do (the play-back between controller ticks does not jump). */
static void test_interpolation(void) {
  swk_controller* c = load("mm.onnx");
  swk_controller_info info;
  CHECK(swk_controller_get_info(c, &info) == SWK_OK);
  const float dt = 0.5f / info.control_rate_hz;
  swk_world* w[2] = {NULL, NULL};
  swk_id id[2];
  for (int k = 0; k < 2; k++) {
    CHECK(swk_world_create(&w[k]) == SWK_OK);
    id[k] = add_at(w[k], c, 0.f, 0.f, 0.f);
    CHECK(swk_swimmer_set_direction(w[k], id[k], 1.f, 0.2f, 0.5f) == SWK_OK);
  }
  all_far(w[1]);
  enum { STEPS = 480, LINKS = 16 };
  swk_pose2 root[STEPS];
  float move_max[2] = {0.f, 0.f};
  swk_transform2 last[2][LINKS];
  size_t nl = 0;
  int far = 0, mid_ok = 0, mids = 0;
  for (int t = 0; t < STEPS; t++) {
    for (int k = 0; k < 2; k++) {
      CHECK(swk_world_step(w[k], dt) == SWK_OK);
      swk_transform2 links[LINKS];
      CHECK(swk_swimmer_get_links(w[k], id[k], links, LINKS, &nl) == SWK_OK);
      if (t >= 120 && t % 2 == 1) /* how far each link moved in a tick (odd steps read ticks) */
        for (size_t j = 0; j < nl; j++) {
          const float m = hypotf(links[j].x - last[k][j].x, links[j].y - last[k][j].y);
          move_max[k] = m > move_max[k] ? m : move_max[k];
        }
      if (t % 2 == 1) memcpy(last[k], links, sizeof(links));
    }
    CHECK(swk_swimmer_get_root(w[1], id[1], &root[t]) == SWK_OK);
    far += lod_of(w[1], id[1]) == 8;
    if (t >= 2 && t % 2 == 1) { /* a tick ran at t - 1, read half way from root[t - 2] (a tick's) to root[t] */
      mids++;
      mid_ok += fabsf(root[t - 1].x - 0.5f * (root[t - 2].x + root[t].x)) < 1e-4f &&
                fabsf(root[t - 1].y - 0.5f * (root[t - 2].y + root[t].y)) < 1e-4f;
    }
  }
  printf("far swimmer: %d of %d steps at divisor 8; %d of %d half-way reads interpolated; largest link move per "
         "tick %.4f m (full rate %.4f m)\n", far, STEPS, mid_ok, mids, move_max[1], move_max[0]);
  CHECK(far > STEPS / 2);
  CHECK(mid_ok == mids);
  CHECK(move_max[1] > 0.f && move_max[1] < 1.5f * move_max[0] + 0.01f);
  for (int k = 0; k < 2; k++) swk_world_release(w[k]);
  swk_controller_release(c);
}

/* A far swimmer sent to a goal 6 m off arrives (SWK_EVENT_ARRIVED, within the radius), as its full-rate
   twin does, and one on a looped path raises as many loop events as its twin. */
static void test_far_events(const char* name) {
  swk_controller* c = load(name);
  swk_world* w[2] = {NULL, NULL};
  swk_id goal[2], path[2];
  const float square[8] = {0.f, 20.f, 5.f, 20.f, 5.f, 25.f, 0.f, 25.f};
  for (int k = 0; k < 2; k++) {
    CHECK(swk_world_create(&w[k]) == SWK_OK);
    goal[k] = add_at(w[k], c, 0.f, 0.f, 0.f);
    path[k] = add_at(w[k], c, 0.f, 19.f, 0.f);
    CHECK(swk_swimmer_set_goal(w[k], goal[k], 6.f, 1.f, 0.5f, 0.3f) == SWK_OK);
    CHECK(swk_swimmer_set_path(w[k], path[k], square, 4, 0.5f, 1, 0.3f) == SWK_OK);
  }
  all_far(w[1]);
  int arrived_step[2] = {-1, -1}, loops[2] = {0, 0}, far = 0;
  for (int t = 0; t < 2400; t++) {
    for (int k = 0; k < 2; k++) {
      CHECK(swk_world_step(w[k], 1.f / 30.f) == SWK_OK);
      swk_event ev[64];
      size_t ne = 0;
      CHECK(swk_world_get_events(w[k], ev, 64, &ne) == SWK_OK);
      for (size_t e = 0; e < ne; e++) {
        if (ev[e].type == SWK_EVENT_ARRIVED && ev[e].swimmer == goal[k] && arrived_step[k] < 0) {
          arrived_step[k] = t;
          swk_swimmer_status st;
          CHECK(swk_swimmer_get_status(w[k], goal[k], &st) == SWK_OK);
          CHECK((st.flags & SWK_STATUS_ARRIVED) && st.goal_distance <= 0.3f);
        }
        loops[k] += ev[e].type == SWK_EVENT_PATH_LOOPED && ev[e].swimmer == path[k];
      }
    }
    far += lod_of(w[1], goal[1]) == 8 || lod_of(w[1], path[1]) == 8;
  }
  printf("%s far: arrived at step %d (full rate %d), %d path loops (full rate %d), %d steps with one at divisor 8\n",
         name, arrived_step[1], arrived_step[0], loops[1], loops[0], far);
  CHECK(arrived_step[0] >= 0 && arrived_step[1] >= 0);
  CHECK(abs(arrived_step[1] - arrived_step[0]) <= 60);
  CHECK(loops[0] >= 1 && abs(loops[1] - loops[0]) <= 1);
  CHECK(far > 0);
  for (int k = 0; k < 2; k++) swk_world_release(w[k]);
  swk_controller_release(c);
}

/* Three school members abreast, heading the same way 1 m apart (their bodies within a separation radius
   of 1 m, not closing fast), along a straight path: far from the camera they play on at divisor 8 most of the
   time (a neighbour within separation_radius alone does not engage steering every tick, or every member
   of a big school would run every tick), and their bodies never touch. */
static void test_school_abreast(const char* name) {
  swk_controller* c = load(name);
  swk_world* w = NULL;
  CHECK(swk_world_create(&w) == SWK_OK);
  all_far(w);
  swk_school_params p = swk_school_params_default();
  swk_controller_info info;
  CHECK(swk_controller_get_info(c, &info) == SWK_OK);
  if (info.nominal_speed > 0.f) p.speed = info.nominal_speed;
  p.separation_radius = 1.f;
  swk_id school = 0, id[3];
  CHECK(swk_school_create(w, &p, &school) == SWK_OK);
  for (int k = 0; k < 3; k++) {
    id[k] = add_at(w, c, 0.f, 1.f * (float)k, 0.f);
    CHECK(swk_school_add_member(w, school, id[k]) == SWK_OK);
  }
  const float path[4] = {400.f, 1.f, 401.f, 1.f};
  CHECK(swk_school_set_path(w, school, path, 2, 0) == SWK_OK);
  int far = 0, total = 0;
  for (int t = 0; t < 600; t++) {
    CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
    if (t < 150) continue; /* past a new swimmer's 1.5 s at full rate and the school's settling */
    for (int k = 0; k < 3; k++) far += lod_of(w, id[k]) == 8, total++;
  }
  swk_contact_stats cs;
  CHECK(swk_world_get_contact_stats(w, &cs) == SWK_OK);
  printf("%s school abreast, far: %d of %d member-steps at divisor 8, %llu overlapping pairs resolved\n", name, far,
         total, (unsigned long long)cs.member_pairs);
  CHECK(far > total / 2);
  CHECK(cs.member_pairs == 0);
  swk_world_release(w);
  swk_controller_release(c);
}

int main(int argc, char** argv) {
  test_init(argc, argv);
  test_arguments();
  test_bands();
  test_interpolation();
  test_far_events("dd.onnx");
  test_far_events("mm.onnx");
  test_school_abreast("dd.onnx");
  test_school_abreast("mm.onnx");
  return test_finish();
}
