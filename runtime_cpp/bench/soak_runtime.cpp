// make soak-runtime: a long run of one school (default 1,000 swimmers x 1,000 control ticks = 1,000,000
// swimmer-steps) checking for NaN, bounded state and no memory growth. Frames come at 45 Hz for the 30 Hz
// controllers, so read-backs are interpolated between ticks. Prints one JSON line; exits non-zero on
// any failure.
#include <math.h>

#include <vector>

#include "bench_common.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: swk_soak model.onnx [swimmers] [steps]\n");
    return 2;
  }
  const int n = argc > 2 ? atoi(argv[2]) : 1000;
  const int steps = argc > 3 ? atoi(argv[3]) : 1000;
  swk_controller_options opt = {1, 0, NULL, 0};
  swk_controller* c = NULL;
  bench_check(swk_controller_load_file(argv[1], &opt, &c), "load");
  swk_controller_info info;
  swk_controller_get_info(c, &info);
  swk_world* w = bench_world(c, n, 0);
  std::vector<float> state(info.state_dim);
  std::vector<swk_id> ids(n);
  std::vector<swk_pose2> roots(n);
  size_t count = 0;
  bench_check(swk_world_get_ids(w, ids.data(), ids.size(), &count), "ids");
  long rss_after_warmup = 0, rss_end = 0;
  double max_abs_state = 0, max_abs_pos = 0;
  long nonfinite = 0;
  const int frames = steps * 3 / 2;
  for (int s = 0; s < frames; s++) {
    bench_check(swk_world_step(w, 1.f / 45.f), "step");
    if (s == 74) rss_after_warmup = rss_kib();
    if (s % 15 == 0 || s == frames - 1) {
      bench_check(swk_world_get_roots(w, roots.data(), roots.size(), &count), "roots");
      for (int i = 0; i < n; i++) {
        bench_check(swk_swimmer_get_state(w, ids[i], state.data(), state.size(), &count), "state");
        for (float v : state) {
          if (!isfinite(v)) nonfinite++;
          else if (fabs(v) > max_abs_state) max_abs_state = fabs(v);
        }
        const float p[3] = {roots[i].x, roots[i].y, roots[i].heading};
        for (float v : p) {
          if (!isfinite(v)) nonfinite++;
          else if (fabs(v) > max_abs_pos) max_abs_pos = fabs(v);
        }
      }
    }
  }
  rss_end = rss_kib();
  swk_world_stats st;
  swk_world_get_stats(w, &st);
  const long growth = rss_end - rss_after_warmup;
  // Bounds: joint velocities of the reference swimmers stay well under 50 rad/s; positions stay in
  // the few tens of metres the path spans.
  const bool ok = nonfinite == 0 && st.nonfinite_resets == 0 && max_abs_state < 50.0 && max_abs_pos < 1000.0 &&
                  growth < 2048;
  printf("{\"bench\": \"soak\", \"swimmers\": %d, \"ticks\": %llu, \"frames\": %d, \"swimmer_steps\": %lld, \"nonfinite\": %ld, "
         "\"nonfinite_resets\": %llu, \"max_abs_state\": %.3f, \"max_abs_position\": %.2f, \"rss_after_warmup_kib\": %ld, "
         "\"rss_end_kib\": %ld, \"rss_growth_kib\": %ld, \"projected_states\": %llu, \"ok\": %s}\n",
         n, (unsigned long long)st.ticks, frames, (long long)n * (long long)st.ticks, nonfinite, (unsigned long long)st.nonfinite_resets, max_abs_state, max_abs_pos,
         rss_after_warmup, rss_end, growth, (unsigned long long)st.projected_states, ok ? "true" : "false");
  swk_world_release(w);
  swk_controller_release(c);
  return ok ? 0 : 1;
}
