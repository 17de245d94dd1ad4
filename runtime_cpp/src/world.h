// A world: swimmers grouped by controller (one batched inference per group), schools and obstacles.
#pragma once
#include <cstdint>
#include <vector>

#include "controller.h"
#include "steering.h"

namespace swk {

enum ControlMode { CONTROL_DIRECTION, CONTROL_GOAL, CONTROL_PATH, CONTROL_SCHOOL };

struct SwimmerControl {
  ControlMode mode = CONTROL_DIRECTION;
  float dir_x = 1.f, dir_y = 0.f, speed = 0.f;
  float goal_x = 0.f, goal_y = 0.f;
  std::vector<float> path;  // (x, y) pairs
  int path_next = 0;
  bool loop = false;
};

// Struct-of-arrays for every swimmer running one controller; rows are swap-removed so the batch stays
// dense. All arrays are [count][width].
struct Group {
  swk_controller* ctrl = nullptr;
  int S = 0, C = 0, R = 0, T = 0, H = 0;  // widths; T = trajectory floats; H = history length in steps
  std::vector<uint32_t> ids;
  std::vector<swk_pose2> pose;
  std::vector<float> state, control, recurrent, next_state, recurrent_out, trajectory;
  std::vector<float> desired;    // [count][2] desired world velocity
  std::vector<float> history;    // [count][H][4] world x, y, vx, vy at past control steps (ring)
  std::vector<int> domain_hint;
  std::vector<SwimmerControl> controls;
  int history_head = 0;          // ring index of the newest history entry, shared by the group
  InferenceBinding binding;
};

struct Slot {
  int group = -1, index = -1;
  uint32_t generation = 1;
  int school = -1;
};

struct School {
  bool alive = false;
  uint32_t generation = 1;
  swk_school_params params{};
  std::vector<uint32_t> members;
  SteerTarget target;
  std::vector<float> path;
  int path_next = 0;
  bool loop = false;
  // Gather buffers for steering (positions, velocities, desired velocities): sized with the school.
  std::vector<float> pos, vel, out;
  SteerScratch scratch;
};

struct Obstacle {
  bool alive = false, circle = true;
  uint32_t generation = 1;
  float a = 0, b = 0, c = 0;
};

}  // namespace swk

struct swk_world {
  std::vector<swk::Group> groups;
  std::vector<swk::Slot> slots;
  std::vector<uint32_t> free_slots;
  std::vector<swk::School> schools;
  std::vector<swk::Obstacle> obstacles;
  std::vector<swk::Circle> circles;       // rebuilt from obstacles when they change
  std::vector<swk::HalfPlane> planes;
  std::vector<float> project_scratch;
  bool projection = true;
  swk_world_stats stats{};
  double projection_distance_sum = 0.0;
};

namespace swk {

// Ids carry a generation so a stale id (removed, slot reused) is rejected instead of aliasing.
enum { ID_SLOT_BITS = 20 };
inline uint32_t id_make(uint32_t slot, uint32_t gen) { return (gen << ID_SLOT_BITS) | slot; }
inline uint32_t id_slot(uint32_t id) { return id & ((1u << ID_SLOT_BITS) - 1); }
inline uint32_t id_gen(uint32_t id) { return id >> ID_SLOT_BITS; }

// Throws Error{SWK_NOT_FOUND} for unknown or stale ids.
Slot& world_slot(swk_world* w, uint32_t id);
const Slot& world_slot(const swk_world* w, uint32_t id);
School& world_school(swk_world* w, uint32_t id);

uint32_t world_add_swimmer(swk_world* w, swk_controller* c, const swk_swimmer_desc& d);
void world_remove_swimmer(swk_world* w, uint32_t id);
void world_release(swk_world* w);
void world_step(swk_world* w, float dt);
void world_obstacles_changed(swk_world* w);
void school_remove_member(swk_world* w, uint32_t school, uint32_t swimmer);

}  // namespace swk
