/* C tests of the runtime in a game loop: frame-rate independence (fixed-rate ticks, interpolation,
 * hitch cap), arrival and path events, obstacle avoidance for single swimmers, capabilities and the
 * batched link read-back. */
#include "test_common.h"

#include "../bench/frame_rate.h"

/* Tail-beat frequency and travel speed at 24, 30, 60, 144 Hz and a jittery 60 Hz (dt +-50 %) equal the
 * 30 Hz ones within 2 %. */
static void test_frame_rate(const char* name) {
  swk_controller* c = load(name);
  const double rates[5] = {30, 24, 60, 144, 60};
  const double jitter[5] = {0, 0, 0, 0, 0.5};
  gait_measure ref = {0, 0, 0, 0};
  for (int k = 0; k < 5; k++) {
    gait_measure m = gait_measure_run(c, rates[k], jitter[k], 10.0);
    CHECK(m.status == SWK_OK);
    if (k == 0) ref = m;
    printf("frame rate %s: %g Hz%s: tail beat %.4f Hz, speed %.4f m/s (%+.2f %%, %+.2f %% of 30 Hz), %ld frames\n",
           name, rates[k], jitter[k] > 0 ? " jittered" : "", m.tail_hz, m.speed,
           100.0 * (m.tail_hz / ref.tail_hz - 1.0), 100.0 * (m.speed / ref.speed - 1.0), m.frames);
    CHECK(ref.tail_hz > 0.5 && ref.speed > 0.1);
    CHECK(fabs(m.tail_hz / ref.tail_hz - 1.0) < 0.02);
    CHECK(fabs(m.speed / ref.speed - 1.0) < 0.02);
  }
  swk_controller_release(c);
}

/* Half a tick reads back half-way between the last two ticks; a hitch runs at most
 * SWK_MAX_TICKS_PER_STEP ticks and counts the rest as dropped. */
static void test_interpolation_and_hitch(void) {
  swk_controller* c = load("mm.onnx");
  swk_world* w = NULL;
  CHECK(swk_world_create(&w) == SWK_OK);
  swk_swimmer_desc d = {{0.f, 0.f, 0.f}, NULL, 0, NULL, 0};
  swk_id id = 0;
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_OK);
  CHECK(swk_swimmer_set_direction(w, id, 1.f, 1.f, 0.5f) == SWK_OK);
  for (int i = 0; i < 30; i++) CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
  swk_world_stats st;
  CHECK(swk_world_get_stats(w, &st) == SWK_OK && st.steps == 30 && st.ticks == 30);
  swk_pose2 p0, p1, half;
  CHECK(swk_swimmer_get_root(w, id, &p0) == SWK_OK);
  CHECK(swk_world_step(w, 1.f / 60.f) == SWK_OK); /* runs the next tick, reads back half-way to it */
  swk_swimmer_status ss;
  CHECK(swk_swimmer_get_status(w, id, &ss) == SWK_OK && fabsf(ss.interpolation - 0.5f) < 1e-3f);
  CHECK(swk_swimmer_get_root(w, id, &half) == SWK_OK);
  CHECK(swk_world_set_interpolation(w, 0) == SWK_OK);
  CHECK(swk_swimmer_get_root(w, id, &p1) == SWK_OK);
  CHECK(swk_world_set_interpolation(w, 1) == SWK_OK);
  CHECK(fabsf(half.x - 0.5f * (p0.x + p1.x)) < 1e-5f && fabsf(half.y - 0.5f * (p0.y + p1.y)) < 1e-5f);
  CHECK(fabsf(half.heading - 0.5f * (p0.heading + p1.heading)) < 1e-4f);
  CHECK(p1.x != p0.x);
  swk_transform2 links[5];
  size_t n = 0;
  CHECK(swk_swimmer_get_links(w, id, links, 5, &n) == SWK_OK && links[0].x == half.x);
  CHECK(swk_world_step(w, 1.f / 60.f) == SWK_OK); /* no tick: the time reaches the tick already run */
  CHECK(swk_world_get_stats(w, &st) == SWK_OK && st.ticks == 31 && st.steps == 32);
  CHECK(swk_swimmer_get_root(w, id, &half) == SWK_OK && half.x == p1.x && half.y == p1.y);
  CHECK(swk_world_step(w, 1.f) == SWK_OK); /* a one-second hitch: 8 ticks run, 22 dropped */
  CHECK(swk_world_get_stats(w, &st) == SWK_OK);
  printf("hitch of 1 s at 30 Hz: %llu ticks run in total, %llu dropped\n", (unsigned long long)st.ticks,
         (unsigned long long)st.dropped_ticks);
  CHECK(st.ticks == 31 + SWK_MAX_TICKS_PER_STEP && st.dropped_ticks == 30 - SWK_MAX_TICKS_PER_STEP);
  swk_world_release(w);
  swk_controller_release(c);
}

static int count_events(swk_world* w, swk_id id, int type) {
  swk_event ev[256];
  size_t n = 0;
  if (swk_world_get_events(w, ev, 256, &n) != SWK_OK) return -1;
  int k = 0;
  for (size_t i = 0; i < n; i++) k += ev[i].swimmer == id && ev[i].type == type;
  return k;
}

/* At the goal: one ARRIVED event, then an idle that neither spins nor wanders off. */
static void test_arrival(const char* name) {
  swk_controller* c = load(name);
  swk_world* w = NULL;
  swk_world_create(&w);
  swk_swimmer_desc d = {{0.f, 0.f, 0.f}, NULL, 0, NULL, 0};
  swk_id id = 0;
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_OK);
  CHECK(swk_swimmer_set_goal(w, id, 2.f, 1.f, 0.5f, 0.3f) == SWK_OK);
  CHECK(swk_swimmer_set_goal(w, id, 2.f, 1.f, 0.5f, 0.f) == SWK_INVALID_ARGUMENT);
  CHECK(swk_swimmer_set_goal(w, id, 2.0e6f, 1.f, 0.5f, 0.3f) == SWK_INVALID_ARGUMENT); /* beyond SWK_POSITION_LIMIT */
  {
    const float far_path[4] = {0.f, 0.f, 3.0e38f, 0.f}; /* its distance would overflow to inf */
    CHECK(swk_swimmer_set_path(w, id, far_path, 2, 0.5f, 0, 0.3f) == SWK_INVALID_ARGUMENT);
  }
  int arrived = 0, arrived_at = -1;
  double sweep = 0, max_dist = 0, last_heading = 0, speed = 0;
  swk_pose2 p, q;
  for (int i = 0; i < 30 * 20; i++) {
    CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
    arrived += count_events(w, id, SWK_EVENT_ARRIVED);
    swk_swimmer_get_root(w, id, &p);
    if (arrived && arrived_at < 0) arrived_at = i, last_heading = p.heading;
    if (arrived_at >= 0 && i > arrived_at + 30) { /* a second for the stop, then 5+ s of idle */
      sweep += fabs(gait_wrap((double)p.heading - last_heading));
      max_dist = fmax(max_dist, hypot(p.x - 2.0, p.y - 1.0));
      speed = hypot(p.x - q.x, p.y - q.y) * 30.0;
    }
    last_heading = p.heading;
    q = p;
  }
  swk_swimmer_status ss;
  CHECK(swk_swimmer_get_status(w, id, &ss) == SWK_OK);
  printf("arrival %s: arrived after %.2f s, then heading swept %.3f rad, farthest %.3f m from the goal, "
         "final speed %.4f m/s, flags 0x%x\n", name, (arrived_at + 1) / 30.0, sweep, max_dist, speed, ss.flags);
  CHECK(arrived == 1);
  CHECK((ss.flags & SWK_STATUS_ARRIVED) && (ss.flags & SWK_STATUS_IDLE));
  CHECK(sweep < 0.5);    /* no spinning in place (the goal-seeking reference swept 10.9 rad in 5 s) */
  CHECK(max_dist < 0.6); /* within twice the arrival radius */
  CHECK(speed < 0.05);   /* at rest, not orbiting */
  swk_world_release(w);
  swk_controller_release(c);
}

/* A path ends with PATH_FINISHED; a looping one wraps (PATH_LOOPED) and never finishes. */
static void test_path_events(void) {
  swk_controller* c = load("mm.onnx");
  swk_world* w = NULL;
  swk_world_create(&w);
  swk_swimmer_desc d = {{0.f, 0.f, 0.f}, NULL, 0, NULL, 0};
  swk_id a = 0, b = 0;
  CHECK(swk_world_add_swimmer(w, c, &d, &a) == SWK_OK);
  CHECK(swk_world_add_swimmer(w, c, &d, &b) == SWK_OK);
  const float path[] = {1.5f, 0.f, 1.5f, 1.5f, 0.f, 1.5f};
  CHECK(swk_swimmer_set_path(w, a, path, 3, 0.5f, 0, 0.3f) == SWK_OK);
  CHECK(swk_swimmer_set_path(w, b, path, 3, 0.5f, 1, 0.3f) == SWK_OK);
  int finished_a = 0, finished_b = 0, looped_b = 0;
  for (int i = 0; i < 30 * 40; i++) {
    CHECK(swk_world_step(w, 1.f / 30.f) == SWK_OK);
    finished_a += count_events(w, a, SWK_EVENT_PATH_FINISHED);
    finished_b += count_events(w, b, SWK_EVENT_PATH_FINISHED);
    looped_b += count_events(w, b, SWK_EVENT_PATH_LOOPED);
  }
  swk_swimmer_status sa, sb;
  CHECK(swk_swimmer_get_status(w, a, &sa) == SWK_OK && swk_swimmer_get_status(w, b, &sb) == SWK_OK);
  printf("paths: finished %d (flags 0x%x, next point %u); looping: %d laps, finished %d\n", finished_a, sa.flags,
         sa.path_next, looped_b, finished_b);
  CHECK(finished_a == 1 && (sa.flags & SWK_STATUS_PATH_FINISHED) && sa.path_next == 2);
  CHECK(looped_b >= 2 && finished_b == 0 && !(sb.flags & SWK_STATUS_PATH_FINISHED));
  swk_world_release(w);
  swk_controller_release(c);
}

/* The drifting controller is pulled back into its domain: PROJECTED events and status. */
static void test_projected_events(void) {
  swk_controller* c = load("dd_drift.onnx");
  swk_world* w = NULL;
  swk_world_create(&w);
  swk_swimmer_desc d = {{0.f, 0.f, 0.f}, NULL, 0, NULL, 0};
  swk_id id = 0;
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_OK);
  int projected = 0, flagged = 0;
  for (int i = 0; i < 300; i++) {
    swk_world_step(w, 1.f / 30.f);
    int k = count_events(w, id, SWK_EVENT_PROJECTED);
    swk_swimmer_status ss;
    swk_swimmer_get_status(w, id, &ss);
    projected += k;
    flagged += (k > 0) == ((ss.flags & SWK_STATUS_PROJECTED) != 0);
  }
  swk_world_stats st;
  swk_world_get_stats(w, &st);
  CHECK(projected > 0 && (uint64_t)projected == st.projected_states && flagged == 300);
  swk_world_release(w);
  swk_controller_release(c);
}

/* A single swimmer with a goal behind a circle goes around it; with its weight at 0 it goes through. */
static float single_gap(const char* name, float weight) {
  swk_controller* c = load(name);
  swk_world* w = NULL;
  swk_world_create(&w);
  swk_id id = 0, ob = 0;
  swk_swimmer_desc d = {{-3.f, 0.05f, 0.f}, NULL, 0, NULL, 0};
  CHECK(swk_world_add_circle(w, 0.f, 0.f, 0.6f, &ob) == SWK_OK);
  CHECK(swk_world_add_swimmer(w, c, &d, &id) == SWK_OK);
  CHECK(swk_swimmer_set_goal(w, id, 3.f, 0.f, 0.5f, 0.3f) == SWK_OK);
  CHECK(swk_swimmer_set_avoidance(w, id, weight, 1.f) == SWK_OK);
  CHECK(swk_swimmer_set_avoidance(w, id, -1.f, 1.f) == SWK_INVALID_ARGUMENT);
  float gap = 1e9f;
  swk_pose2 p;
  for (int i = 0; i < 30 * 20; i++) {
    swk_world_step(w, 1.f / 30.f);
    swk_swimmer_get_root(w, id, &p);
    gap = fminf(gap, hypotf(p.x, p.y) - 0.6f);
  }
  CHECK(hypotf(p.x - 3.f, p.y) < 0.6f); /* it still got to the goal */
  swk_world_release(w);
  swk_controller_release(c);
  return gap;
}

static void test_single_avoidance(void) {
  const char* names[2] = {"dd.onnx", "mm.onnx"};
  for (int k = 0; k < 2; k++) {
    float on = single_gap(names[k], 3.f), off = single_gap(names[k], 0.f);
    printf("single swimmer %s past a 0.6 m circle: smallest gap %.3f m avoiding, %.3f m with weight 0\n", names[k],
           on, off);
    CHECK(on > 0.05f);
    CHECK(off < 0.f);
  }
}

static void test_capabilities_and_batched_links(void) {
  swk_controller* dd = load("dd.onnx");
  swk_controller* mm = load("mm.onnx");
  swk_controller_info info;
  CHECK(swk_controller_get_info(dd, &info) == SWK_OK);
  CHECK((info.capabilities & (SWK_CAP_DIRECTION | SWK_CAP_GOAL | SWK_CAP_PATH)) ==
        (SWK_CAP_DIRECTION | SWK_CAP_GOAL | SWK_CAP_PATH));
  CHECK(!(info.capabilities & SWK_CAP_SPEED));
  CHECK(swk_controller_get_info(mm, &info) == SWK_OK && (info.capabilities & SWK_CAP_SPEED));
  swk_world* w = NULL;
  swk_world_create(&w);
  swk_id ids[5];
  for (int i = 0; i < 5; i++) {
    swk_swimmer_desc d = {{(float)i, 0.f, 0.3f * i}, NULL, 0, NULL, 0};
    CHECK(swk_world_add_swimmer(w, i % 2 ? dd : mm, &d, &ids[i]) == SWK_OK);
  }
  swk_swimmer_status ss;
  CHECK(swk_swimmer_get_status(w, ids[1], &ss) == SWK_OK && (ss.flags & SWK_STATUS_SPEED_IGNORED));
  CHECK(swk_swimmer_get_status(w, ids[0], &ss) == SWK_OK && !(ss.flags & SWK_STATUS_SPEED_IGNORED));
  for (int i = 0; i < 7; i++) swk_world_step(w, 1.f / 45.f);
  size_t n = 0, k = 0, m = 0;
  CHECK(swk_world_get_links(w, NULL, 0, &n) == SWK_OK && n == 25);
  swk_transform2 all[25], one[5];
  CHECK(swk_world_get_links(w, all, 24, &n) == SWK_INVALID_ARGUMENT && strstr(swk_last_error_message(), "needs 25"));
  CHECK(swk_world_get_links(w, all, 25, &n) == SWK_OK);
  swk_id order[5];
  CHECK(swk_world_get_ids(w, order, 5, &m) == SWK_OK && m == 5);
  int same = 1;
  for (size_t i = 0; i < 5; i++) {
    CHECK(swk_swimmer_get_links(w, order[i], one, 5, &k) == SWK_OK && k == 5);
    same &= memcmp(one, all + 5 * i, sizeof(one)) == 0;
  }
  CHECK(same);
  swk_world_release(w);
  swk_controller_release(dd);
  swk_controller_release(mm);
}

int main(int argc, char** argv) {
  test_init(argc, argv);
  test_frame_rate("mm.onnx");
  test_frame_rate("dd.onnx");
  test_interpolation_and_hitch();
  test_arrival("mm.onnx");
  test_arrival("dd.onnx");
  test_path_events();
  test_projected_events();
  test_single_avoidance();
  test_capabilities_and_batched_links();
  return test_finish();
}
