// Unit tests of the pieces behind the ABI: domain projection, steering, metadata parsing, the level of
// detail's play-back.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "domain.h"
#include "error.h"
#include "metadata.h"
#include "steering.h"
#include "world.h"

#ifdef SWK_TEST_STATUS_STRING
extern "C" const char* swk_status_string(swk_status) { return "status"; }
#endif

static int g_failed = 0, g_passed = 0;
#define CHECK(c)                                                          \
  do {                                                                    \
    if (c) g_passed++;                                                    \
    else { g_failed++; std::fprintf(stderr, "%s:%d: CHECK(%s)\n", __FILE__, __LINE__, #c); } \
  } while (0)

// A 2-feature domain with 1 PCA dimension along x, points at x = 0, 1, 2.
static std::vector<char> domain_bytes(float radius) {
  std::vector<char> b(32);
  std::memcpy(b.data(), "SWKD", 4);
  uint32_t h[4] = {1, 2, 1, 3};
  std::memcpy(b.data() + 4, h, 16);
  std::memcpy(b.data() + 20, &radius, 4);
  float rmax = 0.5f;
  std::memcpy(b.data() + 24, &rmax, 4);
  const float body[] = {0, 0, 1, 1, 1, 0, 0, 1, 2};
  b.insert(b.end(), (const char*)body, (const char*)body + sizeof(body));
  return b;
}

static void test_domain() {
  swk::Domain d;
  std::vector<char> b = domain_bytes(0.25f);
  swk::domain_parse(b.data(), b.size(), 2, &d);
  float scratch[8];
  int hint = 0;
  float inside[2] = {1.1f, 0.2f};
  CHECK(swk::domain_project(d, inside, &hint, scratch) == 0.f);
  CHECK(inside[0] == 1.1f && inside[1] == 0.2f && hint == 1);
  float outside[2] = {5.f, 2.f};
  float moved = swk::domain_project(d, outside, &hint, scratch);
  CHECK(moved > 0.f && hint == 2);
  CHECK(std::fabs(outside[0] - 2.25f) < 1e-5f && std::fabs(outside[1] - 0.5f) < 1e-5f);
  bool threw = false;
  try {
    swk::domain_parse(b.data(), b.size() - 1, 2, &d);
  } catch (const swk::Error& e) {
    threw = e.status == SWK_MODEL_ERROR;
  }
  CHECK(threw);
  threw = false;
  try {
    swk::domain_parse(b.data(), b.size(), 3, &d);
  } catch (const swk::Error&) {
    threw = true;
  }
  CHECK(threw);
}

// The pruned search finds the same nearest point as a brute-force scan (checked through the result of
// projecting far-away states, which lands on the nearest point's ball).
static void test_domain_search() {
  const int F = 3, P = 2, N = 500;
  std::vector<float> body;
  for (int i = 0; i < F; i++) body.push_back(0.f);  // mean
  for (int i = 0; i < F; i++) body.push_back(1.f);  // scale
  const float comps[] = {1, 0, 0, 0, 1, 0};
  body.insert(body.end(), comps, comps + 6);
  std::vector<float> pts;
  for (int i = 0; i < N; i++) {
    pts.push_back(std::sin(i * 1.7f) * 5.f);
    pts.push_back(std::cos(i * 2.3f) * 5.f);
  }
  body.insert(body.end(), pts.begin(), pts.end());
  std::vector<char> b(32);
  std::memcpy(b.data(), "SWKD", 4);
  uint32_t h[4] = {1, F, P, N};
  std::memcpy(b.data() + 4, h, 16);
  float radius = 0.05f, rmax = 10.f;
  std::memcpy(b.data() + 20, &radius, 4);
  std::memcpy(b.data() + 24, &rmax, 4);
  b.insert(b.end(), (const char*)body.data(), (const char*)(body.data() + body.size()));
  swk::Domain d;
  swk::domain_parse(b.data(), b.size(), F, &d);
  int agree = 0;
  for (int t = 0; t < 200; t++) {
    float x[3] = {std::sin(t * 0.37f) * 7.f, std::cos(t * 0.91f) * 7.f, 0.f};
    float best = 1e30f, bx = 0, by = 0;
    for (int i = 0; i < N; i++) {
      float e = (pts[2 * i] - x[0]) * (pts[2 * i] - x[0]) + (pts[2 * i + 1] - x[1]) * (pts[2 * i + 1] - x[1]);
      if (e < best) { best = e; bx = pts[2 * i]; by = pts[2 * i + 1]; }
    }
    float scratch[16];
    int hint = t % N;
    swk::domain_project(d, x, &hint, scratch);
    float dd = std::hypot(x[0] - bx, x[1] - by);
    agree += best <= radius * radius ? 1 : std::fabs(dd - radius) < 1e-3f;
  }
  CHECK(agree == 200);
}

static void test_steering() {
  swk_school_params p{1.f, 0.5f, 1.f, 1.f, 1.f, 0.f, 0.f, 0.f, 1.f};
  // Two close members: separation pushes them apart along x.
  float pos[4] = {0.f, 0.f, 0.2f, 0.f}, vel[4] = {0, 1, 0, 1}, out[4];
  swk::SteerScratch s;
  swk::steering_compute(p, pos, vel, 2, swk::SteerTarget(), nullptr, 0, nullptr, 0, &s, out);
  CHECK(out[0] < 0.f && out[2] > 0.f);
  CHECK(std::fabs(std::hypot(out[0], out[1]) - 1.f) < 1e-4f);
  // One member heading at a wall y < 0 (solid): avoidance turns it to +y.
  swk::HalfPlane wall{0.f, 1.f, 0.f};
  float p1[2] = {0.f, 0.3f}, v1[2] = {0.f, -1.f}, o1[2];
  swk::steering_compute(p, p1, v1, 1, swk::SteerTarget(), nullptr, 0, &wall, 1, &s, o1);
  CHECK(o1[1] > 0.9f);
  // Grid neighbours across cell borders and negative coordinates are found like a brute-force scan.
  const int n = 300;
  std::vector<float> P(2 * n), V(2 * n, 0.f), O(2 * n);
  for (int i = 0; i < n; i++) {
    P[2 * i] = std::sin(i * 12.9898f) * 6.f;
    P[2 * i + 1] = std::cos(i * 78.233f) * 6.f;
  }
  swk_school_params q{1.f, 1.f, 1.f, 1.f, 0.f, 0.f, 1.f, 0.f, 0.f};
  swk::steering_compute(q, P.data(), V.data(), n, swk::SteerTarget(), nullptr, 0, nullptr, 0, &s, O.data());
  int agree = 0;
  for (int i = 0; i < n; i++) {
    float cx = 0, cy = 0;
    int c = 0;
    for (int j = 0; j < n; j++) {
      float dx = P[2 * j] - P[2 * i], dy = P[2 * j + 1] - P[2 * i + 1];
      if (j != i && dx * dx + dy * dy <= 1.f) { cx += dx; cy += dy; c++; }
    }
    float m = std::hypot(cx, cy);
    if (c == 0 || m < 1e-4f) { agree++; continue; }
    agree += std::fabs(O[2 * i] - cx / m) < 1e-3f && std::fabs(O[2 * i + 1] - cy / m) < 1e-3f;
  }
  CHECK(agree == n);
  // Non-finite and huge coordinates never become an out-of-range integer in the spatial hash (UBSan
  // checks the conversions and the neighbour-cell arithmetic); the finite members still get finite output.
  float bad[10] = {NAN, 0.f, INFINITY, -INFINITY, 3e38f, -3e38f, -2.2e9f, 2.2e9f, 0.5f, 0.5f}, bv[10] = {}, bo[10];
  swk::steering_compute(q, bad, bv, 5, swk::SteerTarget(), nullptr, 0, nullptr, 0, &s, bo);
  CHECK(std::isfinite(bo[8]) && std::isfinite(bo[9]));
  swk::Circle circle{0.f, 0.f, 1.f};
  float ax = 0.f, ay = 0.f;
  swk::avoid_obstacles(1.5f, 0.f, 0.f, 1.f, 1.f, &circle, 1, nullptr, 0, &ax, &ay);
  CHECK(ax > 0.f && ay > 0.f);  // pushed out, and along the side it already heads to
}

// Body-aware steering reads its pairs from a list kept over ticks while members move little: over ticks
// of a moving school it gives what a steering built afresh each tick gives (the same close pairs, the
// same desired velocities but for summation order); contact resolution, which skips the pairs whose
// steering gap (less how far both bodies moved since) keeps them apart, moves every body exactly as
// measuring every candidate pair does.
// A three-link chain (1.1 m of capsules, two joints) of the given link shapes ("name,x0,y0,x1,y1,r;...").
static swk::ControllerSpec chain_spec(const char* links) {
  swk::MetadataMap m = {{"swimkit.contract_version", "1"},
                        {"swimkit.controller_kind", "direct_distillation"},
                        {"swimkit.control_rate_hz", "30"},
                        {"swimkit.state_layout",
                         "root_linear_velocity:0:2;root_angular_velocity:2:1;com_velocity:3:2;joint_angles:5:2;"
                         "joint_velocities:7:2"},
                        {"swimkit.control_layout", "target_direction:0:2"},
                        {"swimkit.links", links},
                        {"swimkit.joints", "j1,0,1,-0.4,0,-1,1;j2,1,2,-0.4,0,-1,1"}};
  swk::ControllerSpec sp;
  swk::spec_parse(m, &sp);
  return sp;
}

static void test_pair_list() {
  const swk::ControllerSpec sp = chain_spec("a,0,0,-0.4,0,0.08;b,0,0,-0.4,0,0.06;c,0,0,-0.3,0,0.04");
  const float L = swk::body_rest_length(sp);
  const int n = 300;
  std::vector<float> x(n), y(n), h(n), vx(n), vy(n), pos(2 * n), vel(2 * n), outA(2 * n), outB(2 * n);
  for (int i = 0; i < n; i++) {  // rows 1.2 L apart along, 0.5 L across, jittered; speeds vary
    x[i] = (i % 20) * 1.2f * L + 0.1f * std::sin(i * 3.1f);
    y[i] = (i / 20) * 0.5f * L + 0.05f * std::cos(i * 1.7f);
    h[i] = 0.3f * std::sin(i * 0.9f);
    const float v = 0.3f + 0.2f * (0.5f + 0.5f * std::sin(i * 2.3f));
    vx[i] = v * std::cos(h[i]), vy[i] = v * std::sin(h[i]);
  }
  swk_school_params prm{1.f, 0.6f * L, 1.f, 1.f, 0.3f, 1.f, 0.4f, 1.f, 1.f};
  prm.neighbor_radius = 1.6f * L;
  const swk_body_steering bp{1, 0.15f, 1.5f, 1.2f, 1};  // the defaults
  swk::SteerScratch A, C;
  swk::Bodies b, b2;
  int reused = 0, same_near = 0, close = 0, resolved_same = 0, moved_any = 0;
  const int ticks = 60;
  for (int t = 0; t < ticks; t++) {
    b.clear();
    for (int i = 0; i < n; i++) {
      const float ja[2] = {0.4f * std::sin(0.3f * t + i), 0.4f * std::cos(0.3f * t + 2 * i)};
      swk::bodies_add(&b, sp, swk_pose2{x[i], y[i], h[i]}, ja, L);
      pos[2 * i] = x[i], pos[2 * i + 1] = y[i], vel[2 * i] = vx[i], vel[2 * i + 1] = vy[i];
    }
    swk::steering_compute(prm, pos.data(), vel.data(), n, swk::SteerTarget(), nullptr, 0, nullptr, 0, &A,
                          outA.data(), &b, &bp);
    swk::SteerScratch B;  // built afresh: the list is this tick's
    swk::steering_compute(prm, pos.data(), vel.data(), n, swk::SteerTarget(), nullptr, 0, nullptr, 0, &B,
                          outB.data(), &b, &bp);
    reused += A.list_pos != B.list_pos;
    std::vector<uint64_t> na(A.near), nb(B.near);
    std::sort(na.begin(), na.end()), std::sort(nb.begin(), nb.end());
    same_near += na == nb && !na.empty();
    bool ok = true;
    for (int k = 0; k < 2 * n; k++) ok &= std::fabs(outA[k] - outB[k]) < 1e-4f;
    close += ok;
    // The members move on (one jumps every 20 ticks: the list is built again), bent differently.
    for (int i = 0; i < n; i++) x[i] += vx[i] / 30.f, y[i] += vy[i] / 30.f;
    if (t % 20 == 19) x[7] += 5.f * L;
    b2.clear();
    for (int i = 0; i < n; i++) {
      const float ja[2] = {0.4f * std::sin(0.3f * (t + 1) + i), 0.4f * std::cos(0.3f * (t + 1) + 2 * i)};
      swk::bodies_add(&b2, sp, swk_pose2{x[i], y[i], h[i]}, ja, L);
    }
    swk::Bodies b3 = b2;
    std::vector<float> d1(2 * n), d2(2 * n);
    A.steer_caps = b.caps;  // the capsules the steering measured on
    C = A;
    C.steer_caps.clear();   // no bound: every candidate measured
    swk::contacts_resolve(b2, nullptr, 0, nullptr, 0, true, true, &A, d1.data());
    swk::contacts_resolve(b3, nullptr, 0, nullptr, 0, true, true, &C, d2.data());
    resolved_same += d1 == d2 && b2.caps == b3.caps;
    for (float d : d1) moved_any += d != 0.f;
  }
  CHECK(reused > ticks / 2 && reused < ticks);  // the list served most ticks, and was built again
  CHECK(same_near == ticks);
  CHECK(close == ticks);
  CHECK(resolved_same == ticks && moved_any > 0);
}

// A body's hull bounds its gap to another from below (the pair filter skips a pair only on that), for
// bodies bent up to curled, in any pose, and after contact resolution moved them; two straight bodies
// side by side have a hull gap equal to their gap (the hull is tight where a school's bodies lie).
static void test_body_hull() {
  const swk::ControllerSpec sp = chain_spec("a,0,0,-0.4,0,0.08;b,0,0,-0.4,0,0.06;c,0,0,-0.3,0,0.04");
  const float L = swk::body_rest_length(sp);
  uint32_t seed = 7;
  auto uni = [&]() {
    seed = seed * 1664525u + 1013904223u;
    return (float)(seed >> 8) / 16777216.f;
  };
  int bounded = 0, pairs = 0, within = 0;
  for (int t = 0; t < 400; t++) {
    swk::Bodies b;
    b.clear();
    for (int i = 0; i < 2; i++) {
      const float ja[2] = {0.8f * (uni() - 0.5f) * (t % 4), 0.8f * (uni() - 0.5f) * (t % 4)};
      swk::bodies_add(&b, sp, swk_pose2{2.f * L * uni(), 2.f * L * uni(), 6.2832f * uni()}, ja, L);
    }
    float px, py, qx, qy;
    const float gap = swk::body_gap(b, 0, 1, &px, &py, &qx, &qy), hull = swk::body_hull_gap(b, 0, 1);
    pairs++;
    bounded += hull <= gap + 1e-5f;
    within += gap < 0.3f;
    swk::SteerScratch s;
    std::vector<float> disp(4);
    swk::contacts_resolve(b, nullptr, 0, nullptr, 0, true, false, &s, disp.data());
    bounded += swk::body_hull_gap(b, 0, 1) <= swk::body_gap(b, 0, 1, &px, &py, &qx, &qy) + 1e-5f;
  }
  CHECK(bounded == 2 * pairs);
  CHECK(within > 20);  // close pairs (touching ones too) were among them
  swk::Bodies b;
  b.clear();
  const float ja[2] = {0.f, 0.f};
  swk::bodies_add(&b, sp, swk_pose2{0.f, 0.f, 0.5f}, ja, L);
  swk::bodies_add(&b, sp, swk_pose2{-0.4f * std::sin(0.5f), 0.4f * std::cos(0.5f), 0.5f}, ja, L);
  float px, py, qx, qy;
  CHECK(std::fabs(swk::body_hull_gap(b, 0, 1) - swk::body_gap(b, 0, 1, &px, &py, &qx, &qy)) < 1e-5f);
  swk::bodies_add(&b, sp, swk_pose2{NAN, 0.f, 0.f}, ja, L);
  CHECK(!(swk::body_hull_gap(b, 0, 2) > 0.f));  // a non-finite body is never skipped
}

// Body avoidance of a rock met head on goes round on the side of the way the swimmer wants to go while
// that way is ahead of it, whichever way its stroke has swung its heading; with no such way, or one behind
// it, on the side it heads to.
static void test_avoid_toward_goal() {
  const swk::ControllerSpec sp = chain_spec("a,0,0,-0.4,0,0.08;b,0,0,-0.4,0,0.08;c,0,0,-0.3,0,0.08");
  const float L = swk::body_rest_length(sp);
  const float ja[2] = {0.f, 0.f};
  const swk::Circle rock{0.6f, 0.f, 0.3f};
  swk::Bodies b;
  b.clear();
  swk::bodies_add(&b, sp, swk_pose2{0.f, 0.f, 0.1f}, ja, L);  // heading a little to the left of the rock's centre
  auto push_y = [&](float wx, float wy) {
    float ax = 0.f, ay = 0.f;
    swk::avoid_obstacles_body(b, 0, 0.f, 0.f, 0.3f, 0.f, wx, wy, 1.f, 0.15f, &rock, 1, nullptr, 0, &ax, &ay);
    return ay;
  };
  CHECK(push_y(0.f, 0.f) > 0.f);                          // no goal: round the side it heads to
  CHECK(push_y(0.8f, -0.6f) < 0.f);                       // a goal ahead on the right: round the right
  CHECK(push_y(-0.8f, -0.6f) > 0.f);                      // a goal behind it: the side it heads to
}

// Contact resolution comes apart in a jam: six (and fourteen) rows of bodies lying along a wall, each row
// pressed 2 cm into the next and the first 1 cm into the wall (a school pushed against it by the ones
// behind), leave no pair overlapping by more than 1 mm and no body in the wall. Fourteen rows still
// overlapped 10 mm after 64 rounds (CONTACT_ITERATIONS before 256).
static void resolve_jam_rows(int rows) {
  const swk::ControllerSpec sp = chain_spec("a,0,0,-0.4,0,0.08;b,0,0,-0.4,0,0.08;c,0,0,-0.3,0,0.08");
  const float L = swk::body_rest_length(sp), r = 0.08f;
  const int per_row = 8, n = rows * per_row;
  swk::Bodies b;
  b.clear();
  for (int i = 0; i < n; i++) {  // straight bodies heading +y, rows at x = r - 1 cm + k (2r - 2 cm)
    const float ja[2] = {0.f, 0.f};
    const int k = i / per_row;
    swk::bodies_add(&b, sp, swk_pose2{r - 0.01f + k * (2.f * r - 0.02f), (i % per_row) * 1.05f * L, 1.5707963f}, ja, L);
  }
  const swk::HalfPlane wall{1.f, 0.f, 0.f};  // solid where x < 0
  swk::SteerScratch s;
  std::vector<float> disp(2 * n);
  swk::contacts_resolve(b, nullptr, 0, &wall, 1, true, false, &s, disp.data());
  float worst = INFINITY, wall_worst = INFINITY;
  float px, py, qx, qy;
  for (int i = 0; i < n; i++)
    for (int j = i + 1; j < n; j++) worst = std::min(worst, swk::body_gap(b, i, j, &px, &py, &qx, &qy, 1.f));
  for (size_t k = 0; k < b.caps.size(); k += 5) wall_worst = std::min(wall_worst, std::min(b.caps[k], b.caps[k + 2]) - b.caps[k + 4]);
  CHECK(worst > -1e-3f);
  CHECK(wall_worst > -1e-3f);
}

static void test_resolve_jam() {
  for (const int rows : {6, 14}) resolve_jam_rows(rows);
}

// Level of detail's play-back (gait_continue) of a row whose ring holds a beat of two joints (1.5 Hz), and
// whose present joint angles are 0.1 rad off that beat (a learned gait does not repeat exactly): the
// played-back joints start from its own and the offset fades, halved every GAIT_FADE_HALF_LIFE_S,
// over a band's longest run of play-back ticks, rather than jumping onto the ring's entries.
static void test_gait_fade() {
  swk_controller ctl;
  ctl.spec.s_joint_angles = 0;
  swk::Group g;
  g.ctrl = &ctl;
  g.S = g.J = 2;
  g.tick_s = 1.0 / 30.0;
  g.ring = swk::gait_ring_ticks(g.tick_s);
  g.ids.assign(1, 1);
  g.state.assign(2, 0.f);
  g.next_state.assign(2, 0.f);
  g.gait_lag.assign(1, 0);
  g.gait_matched.assign(1, 0);
  g.gait_age.assign(1, 0);
  g.gait_since.assign(1, 0);
  g.gait_offset.assign(2, 0.f);
  const double w = 2.0 * M_PI * 1.5;
  auto beat = [&](int t, int j) { return (float)(0.4 * std::sin(w * t * g.tick_s - 0.5 * j)); };
  swk::gait_add_row(g, 0);
  g.state = {beat(0, 0), beat(0, 1)};
  swk::gait_init(g, 0, g.state.data(), nullptr);
  int t = 0;
  for (; t < g.ring; t++) {  // the ring fills with the beat, as ticks of the controller would
    g.state = {beat(t, 0), beat(t, 1)};
    g.gait_head = (g.gait_head + 1) % g.ring;
    swk::gait_observe(g, 0, true);
  }
  const float off = 0.1f;  // the controller's last tick left the joints off the beat
  g.state = {beat(t, 0) + off, beat(t, 1) + off};
  g.gait_head = (g.gait_head + 1) % g.ring;
  swk::gait_observe(g, 0, true);
  float worst = 0.f;
  for (int k = 1; k < SWK_MAX_LOD_DIVISOR; k++) {
    swk::gait_continue(g, 0);
    const float want = off * (float)std::exp2(-k * g.tick_s / swk::GAIT_FADE_HALF_LIFE_S);
    for (int j = 0; j < 2; j++) worst = std::max(worst, std::fabs(g.next_state[j] - beat(t + k, j) - want));
    std::swap(g.state, g.next_state);
    g.gait_head = (g.gait_head + 1) % g.ring;
    swk::gait_observe(g, 0, false);
  }
  std::printf("play-back of a beat 0.1 rad off: joints within %.4f rad of the beat plus the faded offset\n", worst);
  CHECK(worst < 0.01f);
}

// Designer trajectories: a route walked at a speed, in the root frame, resting on its last point.
static void test_route_trajectory() {
  const float times[3] = {0.5f, 1.5f, 3.f};
  float out[12];
  // Root at (1, 1) facing +y; route: 1 m up, then 1 m to the left (world -x).
  const float route[4] = {1.f, 2.f, 0.f, 2.f};
  swk::route_trajectory(1.f, 1.f, 1.57079633f, route, 2, 1.f, times, 3, out);
  auto near = [](float a, float b) { return std::fabs(a - b) < 1e-5f; };
  CHECK(near(out[0], 0.5f) && near(out[1], 0.f) && near(out[2], 1.f) && near(out[3], 0.f));    // ahead
  CHECK(near(out[4], 1.f) && near(out[5], 0.5f) && near(out[6], 0.f) && near(out[7], 1.f));    // turned left
  CHECK(near(out[8], 1.f) && near(out[9], 1.f) && near(out[10], 0.f) && near(out[11], 0.f));   // at rest
  // No route: the straight line along the heading; order of the times does not matter.
  const float back[2] = {1.f, 0.25f};
  swk::route_trajectory(0.f, 0.f, 0.f, nullptr, 0, 2.f, back, 2, out);
  CHECK(near(out[0], 2.f) && near(out[1], 0.f) && near(out[2], 2.f) && near(out[4], 0.5f) && near(out[6], 2.f));
}

static void test_metadata() {
  swk::MetadataMap m = {{"swimkit.contract_version", "1"},
                        {"swimkit.controller_kind", "direct_distillation"},
                        {"swimkit.control_rate_hz", "30"},
                        {"swimkit.state_layout",
                         "root_linear_velocity:0:2;root_angular_velocity:2:1;com_velocity:3:2;joint_angles:5:1;"
                         "joint_velocities:6:1"},
                        {"swimkit.control_layout", "target_direction:0:2"},
                        {"swimkit.links", "a,0,0,1,0,0.1;b,0,0,1,0,0.1"},
                        {"swimkit.joints", "j,0,1,1,0,-1,1"}};
  swk::ControllerSpec s;
  swk::spec_parse(m, &s);
  CHECK(s.state.width == 7 && s.s_joint_angles == 5 && s.c_target == 0 && s.contract_version == 1);
  // Version 2: the same keys mean the same; a gait policy (with its own state and control extras) is a
  // kind the parser knows (the controller then refuses it: it needs the simulator).
  swk::MetadataMap g = m;
  g["swimkit.contract_version"] = "2";
  g["swimkit.controller_kind"] = "gait_policy";
  g["swimkit.state_layout"] = m["swimkit.state_layout"] + ";last_action:7:1";
  g["swimkit.control_layout"] = "target_direction:0:2;gait_clock:2:2";
  swk::spec_parse(g, &s);
  CHECK(s.kind == SWK_KIND_GAIT_POLICY && s.state.width == 8 && s.control.width == 4 && s.contract_version == 2);
  CHECK(s.c_speed == -1);
  // Version 3: a desired speed slice with its trained range.
  swk::MetadataMap v3 = m;
  v3["swimkit.contract_version"] = "3";
  v3["swimkit.control_layout"] = "target_direction:0:2;desired_speed:2:1";
  v3["swimkit.speed_range"] = "0.1,0.5";
  swk::spec_parse(v3, &s);
  CHECK(s.c_speed == 2 && s.speed_low == 0.1f && s.speed_high == 0.5f && s.contract_version == 3);
  // Version 4: a gait policy's clock that keeps a share of its beat at any pace.
  swk::MetadataMap v4 = g;
  v4["swimkit.contract_version"] = "4";
  v4["swimkit.control_layout"] = "target_direction:0:2;desired_speed:2:1;gait_clock:3:2";
  v4["swimkit.speed_range"] = "0.1,0.5";
  v4["swimkit.gait_clock_base"] = "0.3";
  swk::spec_parse(v4, &s);
  CHECK(s.kind == SWK_KIND_GAIT_POLICY && s.gait_clock_base == 0.3f && s.contract_version == 4);
  const char* bad_base[][2] = {{"swimkit.gait_clock_base", "1"},          // not a share below 1
                               {"swimkit.gait_clock_base", "-0.1"},
                               {"swimkit.contract_version", "3"},         // key before version 4
                               {"swimkit.controller_kind", "direct_distillation"}};  // no clock to shape
  const char* bad_speed[][2] = {{"swimkit.speed_range", ""},            // slice without its range
                                {"swimkit.speed_range", "0.5,0.1"},     // low above high
                                {"swimkit.speed_range", "0,0.5"},       // not a speed
                                {"swimkit.speed_range", "0.1"},         // one number
                                {"swimkit.contract_version", "2"}};     // slice before version 3
  // A spec the parser must refuse with SWK_MODEL_ERROR and a message.
  auto refused = [&s](const swk::MetadataMap& mm) {
    try {
      swk::spec_parse(mm, &s);
    } catch (const swk::Error& e) {
      return e.status == SWK_MODEL_ERROR && !e.message.empty();
    }
    return false;
  };
  for (auto& kv : bad_speed) {
    swk::MetadataMap mm = v3;
    if (kv[1][0]) mm[kv[0]] = kv[1]; else mm.erase(kv[0]);
    CHECK(refused(mm));
  }
  for (auto& kv : bad_base) {  // refused for the clock share itself, naming its key
    swk::MetadataMap mm = v4;
    mm[kv[0]] = kv[1];
    bool named = false;
    try {
      swk::spec_parse(mm, &s);
    } catch (const swk::Error& e) {
      named = e.status == SWK_MODEL_ERROR && e.message.find("swimkit.gait_clock_base") != std::string::npos;
    }
    CHECK(named);
  }
  const char* bad[][2] = {{"swimkit.contract_version", "5"},
                          {"swimkit.speed_range", "0.1,0.5"},
                          {"swimkit.contract_version", "0"},
                          {"swimkit.control_rate_hz", "nan"},
                          {"swimkit.state_layout", "root_linear_velocity:1:2"},
                          {"swimkit.joints", "j,1,0,1,0,-1,1"},
                          {"swimkit.joints", "j,0,1,1,0,1,-1"},
                          {"swimkit.links", "a,0,0,1,0"},
                          {"swimkit.controller_kind", "teleport"},
                          {"swimkit.domain_file", "../etc/passwd"}};
  for (auto& kv : bad) {
    swk::MetadataMap mm = m;
    mm[kv[0]] = kv[1];
    CHECK(refused(mm));
  }
}

// Path following: the cursor moves on segment by segment and counts laps, the point ahead turns the
// corner before the member reaches it, a member's offset is kept up to the lane, and a rock on the way
// is passed by its tangent on the member's side; a lane point is kept off rocks beside the path and walls.
static void test_path_follow() {
  const float sq[] = {0.f, 0.f, 10.f, 0.f, 10.f, 10.f, 0.f, 10.f};  // a square, counter-clockwise
  swk::PathCursor cur;
  float gx = 0.f, gy = 0.f;
  float p = swk::path_follow(sq, 4, true, 2.f, 0.f, 1.f, 0.f, 0.f, nullptr, 0, nullptr, 0, &cur, &gx, &gy);
  CHECK(cur.seg == 0 && cur.laps == 0 && std::fabs(p - 2.f) < 1e-5f);
  CHECK(std::fabs(gx - 3.f) < 1e-5f && std::fabs(gy) < 1e-5f);                 // 1 m on along the path
  p = swk::path_follow(sq, 4, true, 9.5f, 0.f, 1.f, 0.f, 0.f, nullptr, 0, nullptr, 0, &cur, &gx, &gy);
  CHECK(cur.seg == 0 && std::fabs(gx - 10.f) < 1e-5f && std::fabs(gy - 0.5f) < 1e-5f);  // round the corner early
  // Offsets: 0.5 m left of the path is kept with a lane of 1 m, 3 m is held to the lane.
  swk::PathCursor c2;
  swk::path_follow(sq, 4, true, 5.f, 0.5f, 1.f, 1.f, 0.f, nullptr, 0, nullptr, 0, &c2, &gx, &gy);
  CHECK(std::fabs(gx - 6.f) < 1e-5f && std::fabs(gy - 0.5f) < 1e-5f);
  swk::PathCursor c3;
  swk::path_follow(sq, 4, true, 5.f, -3.f, 1.f, 1.f, 0.f, nullptr, 0, nullptr, 0, &c3, &gx, &gy);
  CHECK(std::fabs(gx - 6.f) < 1e-5f && std::fabs(gy + 1.f) < 1e-5f);
  // Round the square: the segment moves on, and a lap is counted back at the start.
  const float walk[][2] = {{10.5f, 5.f}, {5.f, 10.5f}, {-0.5f, 5.f}, {2.f, -0.2f}};
  const int seg[] = {1, 2, 3, 0};
  for (int k = 0; k < 4; k++) {
    p = swk::path_follow(sq, 4, true, walk[k][0], walk[k][1], 1.f, 0.f, 0.f, nullptr, 0, nullptr, 0, &cur, &gx, &gy);
    CHECK(cur.seg == seg[k]);
  }
  CHECK(cur.laps == 1 && std::fabs(p - 42.f) < 1e-4f);
  // An open path ends on its last point; a path of one point is that point.
  swk::PathCursor c4;
  swk::path_follow(sq, 3, false, 10.f, 9.8f, 5.f, 0.f, 0.f, nullptr, 0, nullptr, 0, &c4, &gx, &gy);
  CHECK(c4.seg == 1 && std::fabs(gx - 10.f) < 1e-5f && std::fabs(gy - 10.f) < 1e-5f);
  swk::PathCursor c5;
  swk::path_follow(sq, 1, false, 3.f, 3.f, 5.f, 0.f, 0.f, nullptr, 0, nullptr, 0, &c5, &gx, &gy);
  CHECK(gx == 0.f && gy == 0.f);
  // A rock on the path at (5, 0): a member just left of the path passes it on the left, one right of it
  // on the right, each heading for a point clear of the rock inflated by the margin.
  const swk::Circle rock{5.f, 0.f, 1.f};
  for (float side : {0.2f, -0.2f}) {
    swk::PathCursor c6;
    swk::path_follow(sq, 4, true, 3.f, side, 4.f, 1.f, 0.3f, &rock, 1, nullptr, 0, &c6, &gx, &gy);
    CHECK(gy * side > 0.f);
    // The straight way to the new point clears the inflated rock.
    float u, v;
    const float d2 = swk::segment_closest(3.f, side, gx, gy, rock.cx, rock.cy, rock.cx, rock.cy, &u, &v);
    CHECK(std::sqrt(d2) >= rock.r + 0.3f - 1e-3f);
  }
  // Nothing on the way: the point is left where it was.
  swk::PathCursor c7;
  swk::path_follow(sq, 4, true, 3.f, 2.5f, 1.f, 5.f, 0.3f, &rock, 1, nullptr, 0, &c7, &gx, &gy);
  CHECK(c7.seg == 0 && std::fabs(gx - 4.f) < 1e-5f && std::fabs(gy - 2.5f) < 1e-5f);
  // A rock beside the path (its centre 2 m left of it): a lane point inside it, just short of its centre
  // along the path, moves sideways to the path's side of it, not out toward the member (whose way would
  // then end on the rock's face).
  const swk::Circle beside{5.f, 2.f, 1.f};
  swk::PathCursor c9;
  swk::path_follow(sq, 4, true, 3.f, 1.8f, 1.9f, 2.f, 0.3f, &beside, 1, nullptr, 0, &c9, &gx, &gy);
  CHECK(gx > 4.7f && gy < 2.f - 1.29f && gy > 0.f);  // moved out from the centre: (4.41, 0.83)
  // A lane offset reaching past a wall (solid above y = 1): the point is kept 2 margin below it.
  const swk::HalfPlane ceiling{0.f, -1.f, -1.f};
  swk::PathCursor c10;
  swk::path_follow(sq, 4, true, 3.f, 0.9f, 1.f, 2.f, 0.3f, nullptr, 0, &ceiling, 1, &c10, &gx, &gy);
  CHECK(std::fabs(gx - 4.f) < 1e-5f && std::fabs(gy - 0.4f) < 1e-5f);
  // Equally near two segments: the one leading to the path's first point (a loop's closing one).
  swk::PathCursor c8;
  swk::path_follow(sq, 4, true, 3.f, 3.f, 1.f, 5.f, 0.f, nullptr, 0, nullptr, 0, &c8, &gx, &gy);
  CHECK(c8.seg == 3);
}

int main() {
  test_domain();
  test_domain_search();
  test_steering();
  test_pair_list();
  test_resolve_jam();
  test_body_hull();
  test_route_trajectory();
  test_path_follow();
  test_avoid_toward_goal();
  test_metadata();
  test_gait_fade();
  std::printf("%d passed, %d failed\n", g_passed, g_failed);
  return g_failed ? 1 : 0;
}
