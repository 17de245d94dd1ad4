// make bench-runtime: swimmer-steps per second versus school size on one core (intra-op threads = 1),
// projection and steering included, for one school and for as many swimmers each steering on its own
// with obstacle avoidance, each on the packed grid and spaced as a game spawns them (bench_world); p50/p99 step latency; memory per swimmer; bare ABI call cost; tail-beat
// frequency and speed at several frame rates (frame_rate.h); the step time of body-aware steering beside
// root-point steering (body_steering_cost). Prints one JSON object per line.
// `swk_bench model --lod N` instead: level of detail (lod_step): N swimmers with LOD beside N and 1,000
// without, body steering and projection on, stepped in turn in one run, and the member pairs contact
// resolution moved apart a tick at LOD and at full rate. `swk_bench model --steering N
// [packed|spaced|solo]`: only the body_steering_cost lines for N swimmers (of one layout). `swk_bench model
// --swept`: the body's length and the width it sweeps swimming (what sets the spaced layout's rows).
#include <algorithm>
#include <chrono>
#include <ctime>
#include <vector>

#include "bench_common.h"
#include "frame_rate.h"

using Clock = std::chrono::steady_clock;

static double cpu_ms() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

// Worlds stepped in turn (so a change in the machine's load hits all alike): mean step ms of each, then
// its mean CPU ms (the process's: what another process's load on the core does not add), and of the
// first world its mean inference, steering and projection-integration ms.
static std::vector<double> steps_interleaved(const std::vector<swk_world*>& w, int steps, float dt, double* parts) {
  std::vector<double> ms(2 * w.size(), 0.0);
  for (int i = 0; i < steps; i++)
    for (size_t k0 = 0; k0 < w.size(); k0++) {
      const size_t k = (k0 + i) % w.size();
      auto s0 = Clock::now();
      const double c0 = cpu_ms();
      bench_check(swk_world_step(w[k], dt), "step");
      ms[w.size() + k] += (cpu_ms() - c0) / steps;
      ms[k] += std::chrono::duration<double, std::milli>(Clock::now() - s0).count() / steps;
      if (k > 0) continue;
      swk_world_stats st;
      swk_world_get_stats(w[0], &st);
      parts[0] += st.last_inference_ms / steps;
      parts[1] += st.last_steering_ms / steps;
      parts[2] += st.last_projection_ms / steps;
    }
  return ms;
}

// A spaced school of n (bench_world) seen from a camera at its first member's corner, with the default
// bands: LOD's step time beside the same school at full rate and a 1,000-swimmer one at full rate, over
// LOD_TIMED_S after a 2 s warm-up (past a new swimmer's 1.5 s at full rate), and LOD's over the first and
// the last second of it: a school's order, and so how many members play on, changes as it swims.
constexpr int LOD_TIMED_S = 10;
static void bench_lod(swk_controller* c, const char* model_name, int n) {
  std::vector<swk_world*> w = {bench_world(c, n, 0, 1, 1), bench_world(c, n, 0, 1, 1), bench_world(c, 1000, 0, 1, 1)};
  bench_check(swk_world_set_camera(w[0], 0.f, 0.f), "camera");
  const float dt = 1.f / 30.f;
  double parts[3] = {0, 0, 0};
  steps_interleaved(w, 60, dt, parts);  // warm-up
  const int per_s = 30, steps = LOD_TIMED_S * per_s;
  parts[0] = parts[1] = parts[2] = 0.0;
  std::vector<double> ms(2 * w.size(), 0.0), first, last;
  for (int k = 0; k < LOD_TIMED_S; k++) {
    double sec_parts[3] = {0, 0, 0};
    std::vector<double> sec = steps_interleaved(w, per_s, dt, sec_parts);
    for (size_t q = 0; q < ms.size(); q++) ms[q] += sec[q] / LOD_TIMED_S;
    for (int q = 0; q < 3; q++) parts[q] += sec_parts[q] / LOD_TIMED_S;
    if (k == 0) first = sec;
    last = sec;
  }
  swk_lod_band bands[SWK_MAX_LOD_BANDS];
  size_t nb = 0;
  bench_check(swk_world_get_lod_bands(w[0], bands, SWK_MAX_LOD_BANDS, &nb), "bands");
  std::vector<swk_id> ids(n);
  size_t got = 0;
  bench_check(swk_world_get_ids(w[0], ids.data(), ids.size(), &got), "ids");
  int by_div[SWK_MAX_LOD_DIVISOR + 1] = {0};
  double runs = 0.0;  // controller runs per tick, as a share of the swimmers
  for (swk_id id : ids) {
    uint32_t d = 1;
    bench_check(swk_swimmer_get_lod(w[0], id, &d), "lod");
    by_div[d]++;
    runs += 1.0 / d / n;
  }
  swk_world_stats st;
  swk_world_get_stats(w[0], &st);
  printf("{\"bench\": \"lod_step\", \"model\": \"%s\", \"school_size\": %d, \"steps\": %d, \"layout\": \"spaced\", "
         "\"camera\": \"corner\", \"steps_per_s_lod\": %.1f, \"steps_per_s_full\": %.1f, \"steps_per_s_1000_full\": %.1f, "
         "\"step_ms_lod\": %.3f, \"step_ms_full\": %.3f, \"step_ms_1000_full\": %.3f, \"speedup\": %.3f, "
         "\"step_ms_lod_first_s\": %.3f, \"step_ms_lod_last_s\": %.3f, \"speedup_last_s\": %.3f, "
         "\"cpu_ms_lod\": %.3f, \"cpu_ms_full\": %.3f, \"cpu_ms_1000_full\": %.3f, "
         "\"lod_inference_ms\": %.3f, \"lod_steering_ms\": %.3f, \"lod_projection_integration_ms\": %.3f, "
         "\"controller_runs_share\": %.4f, \"swimmers_by_divisor\": {",
         model_name, n, steps, 1000.0 / ms[0], 1000.0 / ms[1], 1000.0 / ms[2], ms[0], ms[1], ms[2], ms[1] / ms[0],
         first[0], last[0], last[1] / last[0], ms[3], ms[4],
         ms[5], parts[0],
         parts[1], parts[2], runs);
  const char* sep = "";
  for (int d = 1; d <= SWK_MAX_LOD_DIVISOR; d++)
    if (by_div[d]) printf("%s\"%d\": %d", sep, d, by_div[d]), sep = ", ";
  printf("}, \"bands\": [");
  for (size_t b = 0; b < nb; b++) printf("%s[%g, %u]", b ? ", " : "", bands[b].distance, bands[b].divisor);
  // Avoidance at LOD against full rate: the overlapping member pairs contact resolution moved apart, a tick.
  swk_contact_stats cl, cf;
  swk_world_get_contact_stats(w[0], &cl);
  swk_world_get_contact_stats(w[1], &cf);
  printf("], \"projected_states\": %llu, \"intra_op_threads\": 1, \"contact_pairs_per_tick_lod\": %.3f, "
         "\"contact_pairs_per_tick_full\": %.3f}\n", (unsigned long long)st.projected_states,
         cl.swimmer_ticks ? (double)cl.member_pairs / (double)cl.swimmer_ticks * n : 0.0,
         cf.swimmer_ticks ? (double)cf.member_pairs / (double)cf.swimmer_ticks * n : 0.0);
  fflush(stdout);
  for (swk_world* x : w) swk_world_release(x);
}

// Body-aware steering beside root-point steering, in one run: two worlds of each size stepped in turn
// (so a change in the machine's load hits both alike); the cost is the step time's extra share, also in
// the process's CPU time (what another process's load on the core does not add).
// Each size as a school on the packed grid and spaced by body length, and solo (spaced).
// only: -1 every layout, else 0 packed, 1 spaced, 2 solo.
static void bench_body_cost(swk_controller* c, const char* model_name, const std::vector<int>& sizes, int only = -1) {
  for (int job = 0; job < 3 * (int)sizes.size(); job++) {
    if (only >= 0 && job % 3 != only) continue;
    const int n = sizes[job / 3], solo = job % 3 == 2, spaced = job % 3 != 0;
    swk_world* w[2] = {bench_world(c, n, solo, 1, spaced), bench_world(c, n, solo, 0, spaced)};
    const float dt = 1.f / 30.f;
    for (int i = 0; i < 10; i++)
      for (int k = 0; k < 2; k++) bench_check(swk_world_step(w[k], dt), "warm-up");
    const int steps = std::max(30, std::min(2000, 200000 / n));
    double step_ms[2] = {0, 0}, steer_ms[2] = {0, 0}, step_cpu[2] = {0, 0};
    for (int i = 0; i < steps; i++)
      for (int k0 = 0; k0 < 2; k0++) {
        const int k = (k0 + i) % 2;  // alternate which goes first
        auto s0 = Clock::now();
        const double c0 = cpu_ms();
        bench_check(swk_world_step(w[k], dt), "step");
        step_cpu[k] += cpu_ms() - c0;
        step_ms[k] += std::chrono::duration<double, std::milli>(Clock::now() - s0).count();
        swk_world_stats st;
        swk_world_get_stats(w[k], &st);
        steer_ms[k] += st.last_steering_ms;
      }
    swk_contact_stats cs;
    swk_world_get_contact_stats(w[0], &cs);
    printf("{\"bench\": \"body_steering_cost\", \"model\": \"%s\", \"kind\": \"%s\", \"layout\": \"%s\", "
           "\"resolved_share\": %.4f, \"school_size\": %d, "
           "\"steps\": %d, \"step_ms_body\": %.4f, \"step_ms_root\": %.4f, \"steering_ms_body\": %.4f, "
           "\"steering_ms_root\": %.4f, \"extra_share\": %.4f, \"cpu_ms_body\": %.4f, \"cpu_ms_root\": %.4f, "
           "\"cpu_extra_share\": %.4f}\n",
           model_name, solo ? "solo" : "school", spaced ? "spaced" : "packed",
           cs.swimmer_ticks ? (double)cs.moved / (double)cs.swimmer_ticks : 0.0, n, steps, step_ms[0] / steps, step_ms[1] / steps, steer_ms[0] / steps,
           steer_ms[1] / steps, step_ms[0] / step_ms[1] - 1.0, step_cpu[0] / steps, step_cpu[1] / steps,
           step_cpu[0] / step_cpu[1] - 1.0);
    fflush(stdout);
    for (swk_world* x : w) swk_world_release(x);
  }
}

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: swk_bench model.onnx [sizes...]\n");
    return 2;
  }
  swk_controller_options opt = {1, 0, NULL, 0};
  swk_controller* c = NULL;
  bench_check(swk_controller_load_file(argv[1], &opt, &c), "load");
  swk_controller_info info;
  swk_controller_get_info(c, &info);
  const char* slash = strrchr(argv[1], '/');
  const char* model_name = slash ? slash + 1 : argv[1];
  if (argc == 4 && strcmp(argv[2], "--lod") == 0) {
    bench_lod(c, model_name, atoi(argv[3]));
    swk_controller_release(c);
    return 0;
  }
  if (argc == 3 && strcmp(argv[2], "--swept") == 0) {
    printf("{\"bench\": \"swept_width\", \"model\": \"%s\", \"body_length_m\": %.3f, \"swept_width_m\": %.3f}\n",
           model_name, bench_body_length(c), bench_swept_width(c));
    swk_controller_release(c);
    return 0;
  }
  if ((argc == 4 || argc == 5) && strcmp(argv[2], "--steering") == 0) {
    const char* layouts[3] = {"packed", "spaced", "solo"};
    int only = -1;
    for (int k = 0; k < 3 && argc == 5; k++)
      if (strcmp(argv[4], layouts[k]) == 0) only = k;
    bench_body_cost(c, model_name, {atoi(argv[3])}, only);
    swk_controller_release(c);
    return 0;
  }
  std::vector<int> sizes = {1, 10, 100, 1000, 5000};
  if (argc > 2) {
    sizes.clear();
    for (int i = 2; i < argc; i++) sizes.push_back(atoi(argv[i]));
  }
  {
    const int calls = 5000000;
    auto t0 = Clock::now();
    int bad = 0;
    for (int i = 0; i < calls; i++) bad += swk_noop(i & 1) != SWK_OK;
    double ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / calls;
    printf("{\"bench\": \"abi_call\", \"abi_call_ns\": %.2f, \"calls\": %d, \"errors\": %d}\n", ns, calls, bad);
  }
  {
    const double rates[5] = {24, 30, 60, 144, 60}, jitter[5] = {0, 0, 0, 0, 0.5};
    for (int k = 0; k < 5; k++) {
      gait_measure m = gait_measure_run(c, rates[k], jitter[k], 10.0);
      bench_check((swk_status)m.status, "frame rate");
      printf("{\"bench\": \"frame_rate\", \"model\": \"%s\", \"frame_hz\": %g, \"dt_jitter\": %g, "
             "\"tail_beat_hz\": %.4f, \"speed_m_per_s\": %.4f, \"frames\": %ld}\n",
             model_name, rates[k], jitter[k], m.tail_hz, m.speed, m.frames);
    }
  }
  // Each size as one school and solo, on the packed grid (a stress test of contact resolution: its bodies
  // start through each other) and spaced (bodies apart, as a game spawns a school).
  for (int job = 0; job < 4 * (int)sizes.size(); job++) {
    const int n = sizes[job / 4], solo = job % 2, spaced = job % 4 >= 2;
    long rss0 = rss_kib();
    swk_world* w = bench_world(c, n, solo, 1, spaced);
    const float dt = 1.f / 30.f;
    for (int i = 0; i < 10; i++) bench_check(swk_world_step(w, dt), "warm-up");
    long rss1 = rss_kib();
    // Enough steps for a stable p99 without the 5,000 case taking minutes.
    const int steps = std::max(30, std::min(2000, 200000 / n));
    std::vector<double> ms(steps);
    double infer = 0, proj = 0, steer = 0;
    auto t0 = Clock::now();
    for (int i = 0; i < steps; i++) {
      auto s0 = Clock::now();
      bench_check(swk_world_step(w, dt), "step");
      ms[i] = std::chrono::duration<double, std::milli>(Clock::now() - s0).count();
      swk_world_stats st;
      swk_world_get_stats(w, &st);
      infer += st.last_inference_ms;
      proj += st.last_projection_ms;
      steer += st.last_steering_ms;
    }
    double total = std::chrono::duration<double>(Clock::now() - t0).count();
    std::sort(ms.begin(), ms.end());
    swk_world_stats st;
    swk_world_get_stats(w, &st);
    printf("{\"bench\": \"%s\", \"model\": \"%s\", \"layout\": \"%s\", \"school_size\": %d, \"steps\": %d, \"swimmer_steps_per_s\": %.0f, "
           "\"steps_per_s\": %.1f, \"p50_ms\": %.3f, \"p99_ms\": %.3f, \"inference_ms\": %.3f, "
           "\"projection_integration_ms\": %.3f, \"steering_ms\": %.3f, \"projected_per_step\": %.2f, "
           "\"memory_per_swimmer_bytes\": %.0f, \"intra_op_threads\": 1, \"state_dim\": %u, \"control_dim\": %u}\n",
           solo ? "solo_step" : "school_step", model_name, spaced ? "spaced" : "packed", n, steps, (double)n * steps / total, steps / total, ms[steps / 2], ms[std::min(steps - 1, steps * 99 / 100)],
           infer / steps, proj / steps, steer / steps, (double)st.projected_states / (steps + 10),
           n > 0 ? (double)(rss1 - rss0) * 1024.0 / n : 0.0, info.state_dim, info.control_dim);
    fflush(stdout);
    swk_world_release(w);
  }
  bench_body_cost(c, model_name, sizes);
  swk_controller_release(c);
  return 0;
}
