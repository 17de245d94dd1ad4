// libFuzzer: the input is a program of API calls (opcode + operands, floats taken raw so NaN/Inf and
// huge values occur) against two worlds with two real controllers. Checks that every call returns a
// status, nothing crashes or leaks, and every read-back after SWK_OK is finite and within the header's
// bounds.
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <string>
#include <vector>

#include "swimkit/swimkit.h"

static swk_controller* g_ctrl[2];

// Releasing the controllers at exit also releases ONNX Runtime's environment (and joins its thread).
static void release_controllers() {
  for (swk_controller*& c : g_ctrl) swk_controller_release(c), c = nullptr;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* dir = getenv("SWK_FUZZ_MODELS");
  std::string base = dir ? dir : "build/runtime/models";
  const char* names[2] = {"/dd.onnx", "/mm.onnx"};
  for (int i = 0; i < 2; i++)
    if (swk_controller_load_file((base + names[i]).c_str(), nullptr, &g_ctrl[i]) != SWK_OK) {
      fprintf(stderr, "fuzz_api: %s\n", swk_last_error_message());
      abort();
    }
  atexit(release_controllers);
  return 0;
}

struct Reader {
  const uint8_t* p;
  size_t n;
  uint8_t u8() { return n ? (n--, *p++) : 0; }
  uint32_t u32() {
    uint32_t v = 0;
    for (int i = 0; i < 4; i++) v = v << 8 | u8();
    return v;
  }
  float f32() {
    // Mostly small sane values, sometimes raw bits (NaN, Inf, denormals, 1e38).
    uint8_t mode = u8();
    if (mode < 200) return ((float)(int8_t)u8()) * 0.1f;
    uint32_t bits = u32();
    float f;
    memcpy(&f, &bits, 4);
    return f;
  }
};

static void need_finite(const float* v, size_t n, float limit) {
  for (size_t i = 0; i < n; i++)
    if (!(fabsf(v[i]) <= limit)) abort();
}

static void need_pose(const swk_pose2& p) {
  if (!(fabsf(p.x) <= SWK_POSITION_LIMIT && fabsf(p.y) <= SWK_POSITION_LIMIT && fabsf(p.heading) <= 3.1416f)) abort();
}

static void need_links(const swk_transform2* l, size_t n) {
  for (size_t i = 0; i < n; i++)
    if (!(isfinite(l[i].x) && isfinite(l[i].y) && fabsf(l[i].angle) <= 3.1416f)) abort();
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Reader r{data, size};
  swk_world* worlds[2] = {nullptr, nullptr};
  for (swk_world*& x : worlds)
    if (swk_world_create(&x) != SWK_OK) abort();
  swk_world* w = worlds[0];
  std::vector<swk_id> ids, schools, obstacles;
  auto pick = [&](std::vector<swk_id>& v) -> swk_id {
    uint8_t k = r.u8();
    if (v.empty() || k == 255) return (swk_id)r.u32() << (r.u8() & 32);  // sometimes an arbitrary id
    return v[k % v.size()];
  };
  int steps = 0;
  float init[128];
  while (r.n > 0) {
    const uint8_t op = r.u8() % 24;
    swk_status s = SWK_OK;
    switch (op) {
      case 0: {
        swk_swimmer_desc d = {{r.f32(), r.f32(), r.f32()}, nullptr, 0, nullptr, 0};
        const uint8_t mode = r.u8();
        if (mode & 1) {  // an initial state of a random length, sometimes huge values
          d.initial_state = init;
          d.initial_state_count = r.u8() % 16;
          for (size_t i = 0; i < d.initial_state_count; i++) init[i] = (mode & 2) ? r.f32() * 1e3f : r.f32();
        }
        if (mode & 4) {
          d.initial_recurrent = init + 16;
          d.initial_recurrent_count = r.u8() % 100;
          for (size_t i = 0; i < d.initial_recurrent_count && i < 100; i++) init[16 + i] = r.f32();
        }
        swk_id id;
        s = swk_world_add_swimmer(w, g_ctrl[r.u8() & 1], &d, &id);
        if (s == SWK_OK && ids.size() < 32) ids.push_back(id);
        break;
      }
      case 1: s = swk_world_remove_swimmer(w, pick(ids)); break;
      case 2: s = swk_swimmer_set_direction(w, pick(ids), r.f32(), r.f32(), r.f32()); break;
      case 3: s = swk_swimmer_set_goal(w, pick(ids), r.f32(), r.f32(), r.f32(), r.f32()); break;
      case 4: {
        float pts[8];
        size_t n = r.u8() % 5;
        for (float& f : pts) f = r.f32();
        s = swk_swimmer_set_path(w, pick(ids), n ? pts : nullptr, n, r.f32(), r.u8() & 1, r.f32());
        break;
      }
      case 5:
        if (steps++ < 6) s = swk_world_step(w, r.u8() & 1 ? 1.f / 30.f : r.f32());
        break;
      case 6: {
        swk_school_params p = swk_school_params_default();
        if (r.u8() & 1) p.neighbor_radius = r.f32();
        if (r.u8() & 1) p.w_avoid = r.f32();
        swk_id id;
        s = swk_school_create(w, &p, &id);
        if (s == SWK_OK) schools.push_back(id);
        break;
      }
      case 7: s = swk_school_add_member(w, pick(schools), pick(ids)); break;
      case 8: s = swk_school_remove_member(w, pick(schools), pick(ids)); break;
      case 9: s = swk_school_set_goal(w, pick(schools), r.f32(), r.f32()); break;
      case 10: {
        swk_id id;
        s = (r.u8() & 1) ? swk_world_add_circle(w, r.f32(), r.f32(), r.f32(), &id)
                         : swk_world_add_half_plane(w, r.f32(), r.f32(), r.f32(), &id);
        if (s == SWK_OK) obstacles.push_back(id);
        break;
      }
      case 11: s = swk_world_remove_obstacle(w, pick(obstacles)); break;
      case 12: s = swk_school_remove(w, pick(schools)); break;
      case 13: {
        swk_transform2 links[8];
        size_t count;
        const bool query = r.u8() & 1;
        s = swk_swimmer_get_links(w, pick(ids), query ? nullptr : links, r.u8() % 9, &count);
        if (s == SWK_OK && !query) need_links(links, count);
        break;
      }
      case 14: {
        swk_pose2 roots[64];
        size_t count;
        s = swk_world_get_roots(w, roots, r.u8() % 65, &count);
        if (s == SWK_OK)
          for (size_t i = 0; i < count; i++) need_pose(roots[i]);
        break;
      }
      case 15: {
        float st[16];
        size_t count;
        const bool query = r.u8() & 1;
        s = swk_swimmer_get_state(w, pick(ids), query ? nullptr : st, r.u8() % 17, &count);
        if (s == SWK_OK && !query) need_finite(st, count, SWK_STATE_LIMIT);
        break;
      }
      case 16: s = swk_swimmer_set_avoidance(w, pick(ids), r.f32(), r.f32()); break;
      case 17: {
        swk_swimmer_status st;
        s = swk_swimmer_get_status(w, pick(ids), &st);
        if (s == SWK_OK && !(isfinite(st.goal_distance) && st.interpolation > 0.f && st.interpolation <= 1.f)) abort();
        break;
      }
      case 18: {
        swk_event ev[64];
        size_t count;
        s = swk_world_get_events(w, r.u8() & 1 ? ev : nullptr, r.u8() % 65, &count);
        break;
      }
      case 19: {
        static swk_transform2 all[32 * 8];
        size_t count;
        const bool query = r.u8() & 1;
        s = swk_world_get_links(w, query ? nullptr : all, (r.u8() * 2u) % (32 * 8 + 1), &count);  // never past all[]
        if (s == SWK_OK && !query) need_links(all, count);
        break;
      }
      case 20: {
        float tr[32];
        size_t count;
        s = swk_swimmer_get_trajectory(w, pick(ids), tr, r.u8() % 33, &count);
        if (s == SWK_OK) need_finite(tr, count, SWK_STATE_LIMIT);
        break;
      }
      case 21: s = swk_world_set_interpolation(w, r.u8() & 1); break;
      case 22: s = swk_world_set_projection(w, r.u8() & 1); break;
      case 23: {  // the other world: ids of this one must be unknown there
        swk_pose2 p;
        if (!ids.empty() && swk_swimmer_get_root(worlds[1], pick(ids), &p) == SWK_OK) abort();
        s = swk_swimmer_get_root(w, pick(ids), &p);
        if (s == SWK_OK) need_pose(p);
        break;
      }
    }
    if (s != SWK_OK && swk_last_error_message()[0] == '\0') abort();  // every failure says why
  }
  for (swk_world* x : worlds) swk_world_release(x), swk_world_release(x);  // twice: harmless
  return 0;
}
