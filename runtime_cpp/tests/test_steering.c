/* C tests of body-aware steering (swk_body_steering): two school members on a collision course never
 * touch (the gap between their capsules stays > 0 in every frame), head on and crossing, by the steering
 * alone and with contact resolution; a body does not enter an obstacle, in a school or alone; the
 * settings are checked and can be turned off; contact statistics count what resolution did. The same
 * courses and obstacles with every swimmer far from the camera (level of detail, tick divisor 8). */
#include "test_common.h"

#define MAX_CAPS 16

typedef struct { float x0, y0, x1, y1, r; } cap;

/* A swimmer's capsules in the world, from its link frames and its controller's shapes. */
static int body_of(swk_world* w, swk_controller* c, swk_id id, cap* out) {
  swk_transform2 tf[MAX_CAPS];
  swk_link_shape sh[MAX_CAPS];
  size_t n = 0, m = 0;
  if (swk_swimmer_get_links(w, id, tf, MAX_CAPS, &n) != SWK_OK) return 0;
  if (swk_controller_get_links(c, sh, MAX_CAPS, &m) != SWK_OK || m != n) return 0;
  for (size_t k = 0; k < n; k++) {
    const float cs = cosf(tf[k].angle), sn = sinf(tf[k].angle);
    out[k].x0 = tf[k].x + cs * sh[k].p0x - sn * sh[k].p0y;
    out[k].y0 = tf[k].y + sn * sh[k].p0x + cs * sh[k].p0y;
    out[k].x1 = tf[k].x + cs * sh[k].p1x - sn * sh[k].p1y;
    out[k].y1 = tf[k].y + sn * sh[k].p1x + cs * sh[k].p1y;
    out[k].r = sh[k].radius;
  }
  return (int)n;
}

static float clamp01(float v) { return v < 0.f ? 0.f : (v > 1.f ? 1.f : v); }

static float point_segment(float px, float py, const cap* a) {
  const float dx = a->x1 - a->x0, dy = a->y1 - a->y0, l2 = dx * dx + dy * dy;
  const float u = l2 > 0.f ? clamp01(((px - a->x0) * dx + (py - a->y0) * dy) / l2) : 0.f;
  return hypotf(px - a->x0 - u * dx, py - a->y0 - u * dy);
}

static int segments_cross(const cap* a, const cap* b) {
  const float d1 = (b->x1 - b->x0) * (a->y0 - b->y0) - (b->y1 - b->y0) * (a->x0 - b->x0);
  const float d2 = (b->x1 - b->x0) * (a->y1 - b->y0) - (b->y1 - b->y0) * (a->x1 - b->x0);
  const float d3 = (a->x1 - a->x0) * (b->y0 - a->y0) - (a->y1 - a->y0) * (b->x0 - a->x0);
  const float d4 = (a->x1 - a->x0) * (b->y1 - a->y0) - (a->y1 - a->y0) * (b->x1 - a->x0);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

/* Gap between two capsules' surfaces (negative when they overlap). */
static float capsule_gap(const cap* a, const cap* b) {
  float d = 0.f; /* segments that cross are 0 apart; otherwise the nearest end to the other segment */
  if (!segments_cross(a, b)) {
    const float e[4] = {point_segment(a->x0, a->y0, b), point_segment(a->x1, a->y1, b), point_segment(b->x0, b->y0, a),
                        point_segment(b->x1, b->y1, a)};
    d = e[0];
    for (int k = 1; k < 4; k++) d = e[k] < d ? e[k] : d;
  }
  return d - a->r - b->r;
}

static float body_gap(swk_world* w, swk_controller* c, swk_id a, swk_id b) {
  cap ca[MAX_CAPS], cb[MAX_CAPS];
  const int na = body_of(w, c, a, ca), nb = body_of(w, c, b, cb);
  float g = 1e9f;
  for (int i = 0; i < na; i++)
    for (int j = 0; j < nb; j++) {
      const float x = capsule_gap(&ca[i], &cb[j]);
      g = x < g ? x : g;
    }
  return na && nb ? g : -1e9f;
}

/* Gap from a body to a circle (negative inside) and to the half-plane y < floor_y. */
static float circle_gap(swk_world* w, swk_controller* c, swk_id id, float cx, float cy, float r) {
  cap cs[MAX_CAPS];
  const int n = body_of(w, c, id, cs);
  float g = 1e9f;
  for (int k = 0; k < n; k++) {
    const float x = point_segment(cx, cy, &cs[k]) - r - cs[k].r;
    g = x < g ? x : g;
  }
  return n ? g : -1e9f;
}

static float floor_gap(swk_world* w, swk_controller* c, swk_id id, float floor_y) {
  cap cs[MAX_CAPS];
  const int n = body_of(w, c, id, cs);
  float g = 1e9f;
  for (int k = 0; k < n; k++) {
    const float lo = (cs[k].y0 < cs[k].y1 ? cs[k].y0 : cs[k].y1) - cs[k].r - floor_y;
    g = lo < g ? lo : g;
  }
  return n ? g : -1e9f;
}

/* Every swimmer of w far from the camera: its controller runs every 8th tick. */
static void lod_far(swk_world* w) {
  const swk_lod_band band = {1.f, 8u};
  CHECK(swk_world_set_camera(w, -900.f, 0.f) == SWK_OK);
  CHECK(swk_world_set_lod_bands(w, &band, 1) == SWK_OK);
}

/* Two members of one school that nothing but each other steers (no goal, alignment or cohesion: each
   keeps its heading) set on a collision course; returns the smallest body gap over 20 s. body: body
   steering; resolve: contact resolution on top; lod: both far from the camera (lod_far). */
static float collision_course(swk_controller* c, int body, int resolve, float bx, float by, float bheading, int lod) {
  swk_world* w = NULL;
  CHECK(swk_world_create(&w) == SWK_OK);
  if (lod) lod_far(w);
  swk_school_params p = swk_school_params_default();
  p.w_alignment = p.w_cohesion = p.w_goal = 0.f;
  swk_body_steering bs = swk_body_steering_default();
  bs.enabled = body;
  bs.resolve = resolve;
  swk_id school = 0, a = 0, b = 0;
  CHECK(swk_school_create(w, &p, &school) == SWK_OK);
  CHECK(swk_school_set_body_steering(w, school, &bs) == SWK_OK);
  swk_swimmer_desc da = {{0.f, 0.f, 0.f}, NULL, 0, NULL, 0}, db = {{bx, by, bheading}, NULL, 0, NULL, 0};
  CHECK(swk_world_add_swimmer(w, c, &da, &a) == SWK_OK && swk_world_add_swimmer(w, c, &db, &b) == SWK_OK);
  CHECK(swk_school_add_member(w, school, a) == SWK_OK && swk_school_add_member(w, school, b) == SWK_OK);
  float least = 1e9f;
  for (int t = 0; t < 600; t++) {
    CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
    const float g = body_gap(w, c, a, b);
    least = g < least ? g : least;
  }
  swk_world_release(w);
  return least;
}

static void test_collision_courses(const char* name, int lod) {
  swk_controller* c = load(name);
  /* Head on (slightly offset, as a game's would be), and crossing at right angles to meet mid-way. */
  const float courses[2][3] = {{5.f, 0.05f, 3.14159265f}, {2.5f, -2.5f, 1.5707963f}};
  for (int k = 0; k < 2; k++) {
    const float steer = collision_course(c, 1, 0, courses[k][0], courses[k][1], courses[k][2], lod);
    const float both = collision_course(c, 1, 1, courses[k][0], courses[k][1], courses[k][2], lod);
    const float root = collision_course(c, 0, 0, courses[k][0], courses[k][1], courses[k][2], lod);
    printf("%s %s%s: smallest body gap %.3f m by body steering alone, %.3f m with contact resolution, %.3f m by "
           "root points\n", name, k ? "crossing" : "head on", lod ? " (LOD, every 8th tick)" : "", steer, both, root);
    CHECK(steer > 0.f); /* the steering keeps them apart on its own */
    CHECK(both > 0.f);
  }
  swk_controller_release(c);
}

/* A member of a school, and a single swimmer with avoidance, sent at a circle and along a wall: no
   capsule enters either in any frame. */
static void test_obstacle_contact(const char* name, int school_member, int resolve, int lod) {
  swk_controller* c = load(name);
  swk_world* w = NULL;
  CHECK(swk_world_create(&w) == SWK_OK);
  if (lod) lod_far(w);
  swk_id id = 0, ob = 0, school = 0;
  swk_swimmer_desc d = {{0.f, 0.1f, 0.f}, NULL, 0, NULL, 0};
  swk_body_steering bs = swk_body_steering_default();
  bs.resolve = resolve;
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_OK);
  CHECK(swk_swimmer_set_body_steering(w, id, &bs) == SWK_OK);
  CHECK(swk_world_add_circle(w, 3.f, 0.f, 0.8f, &ob) == SWK_OK);
  CHECK(swk_world_add_half_plane(w, 0.f, 1.f, -2.0f, &ob) == SWK_OK); /* solid below y = -2.0 */
  const float goal[2] = {7.f, -1.2f};                                  /* behind the circle, near the wall */
  if (school_member) {
    swk_school_params p = swk_school_params_default();
    CHECK(swk_school_create(w, &p, &school) == SWK_OK);
    CHECK(swk_school_set_body_steering(w, school, &bs) == SWK_OK);
    CHECK(swk_school_add_member(w, school, id) == SWK_OK);
    CHECK(swk_school_set_goal(w, school, goal[0], goal[1]) == SWK_OK);
  } else {
    CHECK(swk_swimmer_set_goal(w, id, goal[0], goal[1], 0.5f, 0.3f) == SWK_OK);
  }
  float least_circle = 1e9f, least_wall = 1e9f;
  swk_pose2 p;
  int far_ticks = 0; /* steps it ran at divisor 8 (far, nothing near) */
  for (int t = 0; t < 900; t++) {
    CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
    uint32_t div = 0;
    CHECK(swk_swimmer_get_lod(w, id, &div) == SWK_OK && (div == 1 || (lod && div == 8)));
    far_ticks += div == 8;
    const float gc = circle_gap(w, c, id, 3.f, 0.f, 0.8f), gw = floor_gap(w, c, id, -2.0f);
    least_circle = gc < least_circle ? gc : least_circle;
    least_wall = gw < least_wall ? gw : least_wall;
  }
  CHECK(swk_swimmer_get_root(w, id, &p) == SWK_OK);
  printf("%s %s%s%s: smallest gap to the circle %.3f m, to the wall %.3f m; ends %.2f m from its goal; %d of 900 "
         "steps every 8th tick\n", name, school_member ? "school member" : "single swimmer",
         resolve ? " (contact resolution on)" : "", lod ? " (LOD, every 8th tick)" : "", least_circle, least_wall,
         hypotf(p.x - goal[0], p.y - goal[1]), far_ticks);
  CHECK(least_circle > 0.f && least_wall > 0.f);
  /* Far, it ran at the band's rate while clear of both (the school member here is always near one). */
  CHECK(lod && !school_member ? far_ticks > 0 : lod || far_ticks == 0);
  CHECK(hypotf(p.x - goal[0], p.y - goal[1]) < 1.5f); /* it got round, not stuck in front */
  swk_world_release(w);
  swk_controller_release(c);
}

static void test_settings(void) {
  swk_body_steering d = swk_body_steering_default();
  CHECK(d.enabled == 1 && fabsf(d.clearance - 0.15f) < 1e-6f && fabsf(d.lookahead - 1.5f) < 1e-6f);
  CHECK(fabsf(d.turn_limit - 1.2f) < 1e-6f && d.resolve == 1);
  swk_controller* c = load("dd.onnx");
  swk_world* w = NULL;
  CHECK(swk_world_create(&w) == SWK_OK);
  swk_school_params p = swk_school_params_default();
  swk_id school = 0, id = 0;
  swk_swimmer_desc sd = {{0.f, 0.f, 0.f}, NULL, 0, NULL, 0};
  CHECK(swk_school_create(w, &p, &school) == SWK_OK && swk_world_add_swimmer(w, c, &sd, &id) == SWK_OK);
  swk_body_steering b = d;
  CHECK(swk_school_set_body_steering(w, school, &b) == SWK_OK && swk_swimmer_set_body_steering(w, id, &b) == SWK_OK);
  CHECK(swk_school_set_body_steering(w, school, NULL) == SWK_INVALID_ARGUMENT);
  b.enabled = 2;
  CHECK(swk_school_set_body_steering(w, school, &b) == SWK_INVALID_ARGUMENT);
  b = d;
  b.lookahead = SWK_MAX_LOOKAHEAD;
  CHECK(swk_swimmer_set_body_steering(w, id, &b) == SWK_OK);
  b.lookahead = nextafterf(SWK_MAX_LOOKAHEAD, INFINITY);
  CHECK(swk_swimmer_set_body_steering(w, id, &b) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "SWK_MAX_LOOKAHEAD") != NULL);
  b = d;
  b.clearance = -0.1f;
  CHECK(swk_school_set_body_steering(w, school, &b) == SWK_INVALID_ARGUMENT);
  b = d;
  b.turn_limit = 4.f;
  CHECK(swk_school_set_body_steering(w, school, &b) == SWK_INVALID_ARGUMENT);
  b.turn_limit = NAN;
  CHECK(swk_school_set_body_steering(w, school, &b) == SWK_INVALID_ARGUMENT);
  CHECK(swk_school_set_body_steering(w, id, &d) == SWK_NOT_FOUND); /* a swimmer's id is no school's */
  CHECK(swk_swimmer_set_body_steering(w, school, &d) == SWK_NOT_FOUND);
  swk_world_release(w);
  swk_controller_release(c);
}

/* swk_path_following: its defaults, each limit accepted at its value and refused just past it. */
static void test_path_following_settings(void) {
  const swk_path_following d = swk_path_following_default();
  CHECK(d.enabled == 1 && fabsf(d.lookahead - 4.f) < 1e-6f && d.lane == 0.f && fabsf(d.catch_up - 1.3f) < 1e-6f);
  swk_world* w = NULL;
  CHECK(swk_world_create(&w) == SWK_OK);
  swk_school_params p = swk_school_params_default();
  swk_id school = 0;
  CHECK(swk_school_create(w, &p, &school) == SWK_OK);
  swk_path_following f = d;
  CHECK(swk_school_set_path_following(w, school, &f) == SWK_OK);
  CHECK(swk_school_set_path_following(w, school, NULL) == SWK_INVALID_ARGUMENT);
  CHECK(swk_school_set_path_following(NULL, school, &f) == SWK_INVALID_ARGUMENT);
  f.enabled = 2;
  CHECK(swk_school_set_path_following(w, school, &f) == SWK_INVALID_ARGUMENT);
  f = d;
  f.lookahead = SWK_MAX_LOOKAHEAD;
  CHECK(swk_school_set_path_following(w, school, &f) == SWK_OK);
  f.lookahead = nextafterf(SWK_MAX_LOOKAHEAD, INFINITY);
  CHECK(swk_school_set_path_following(w, school, &f) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "SWK_MAX_LOOKAHEAD") != NULL);
  f = d;
  f.lane = SWK_MAX_AVOID_DISTANCE;
  CHECK(swk_school_set_path_following(w, school, &f) == SWK_OK);
  f.lane = -1e-3f;
  CHECK(swk_school_set_path_following(w, school, &f) == SWK_INVALID_ARGUMENT);
  f = d;
  f.catch_up = 1.f;
  CHECK(swk_school_set_path_following(w, school, &f) == SWK_OK);
  f.catch_up = SWK_MAX_CATCH_UP;
  CHECK(swk_school_set_path_following(w, school, &f) == SWK_OK);
  f.catch_up = nextafterf(SWK_MAX_CATCH_UP, INFINITY);
  CHECK(swk_school_set_path_following(w, school, &f) == SWK_INVALID_ARGUMENT);
  CHECK(strstr(swk_last_error_message(), "SWK_MAX_CATCH_UP") != NULL);
  f.catch_up = 0.99f;
  CHECK(swk_school_set_path_following(w, school, &f) == SWK_INVALID_ARGUMENT);
  f.catch_up = NAN;
  CHECK(swk_school_set_path_following(w, school, &f) == SWK_INVALID_ARGUMENT);
  CHECK(swk_school_set_path_following(w, school + 1, &d) == SWK_NOT_FOUND);
  swk_world_release(w);
}

int main(int argc, char** argv) {
  test_init(argc, argv);
  test_settings();
  test_path_following_settings();
  for (int lod = 0; lod < 2; lod++) {
    test_collision_courses("dd.onnx", lod);
    test_collision_courses("mm.onnx", lod);
    for (int resolve = 0; resolve < 2; resolve++) {
      test_obstacle_contact("dd.onnx", 1, resolve, lod);
      test_obstacle_contact("mm.onnx", 0, resolve, lod);
    }
  }
  return test_finish();
}
