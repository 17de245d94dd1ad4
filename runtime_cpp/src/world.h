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
  float arrival_radius = 0.25f;
  std::vector<float> path;  // (x, y) pairs
  int path_next = 0;
  bool loop = false;
  bool arrived = false, path_finished = false;  // idle while arrived
  bool projected = false;                       // the last tick was projected
  float avoid_weight = 3.f, avoid_distance = 1.f;
  float goal_distance = 0.f;
  bool avoiding = false;                        // obstacle avoidance bent the last desired velocity
  // Level of detail: its steering dealt with a neighbour, an obstacle or a near goal (engaged), and the
  // ticks it still runs every tick since it last did (LOD_ENGAGED_HOLD_S).
  bool engaged = false;
  uint16_t engaged_ticks = 0;
  swk_body_steering body{};                     // swk_body_steering_default once added
  PathCursor cursor;                            // its place on its school's path (path following)
};

// Struct-of-arrays for every swimmer running one controller; rows are swap-removed so the batch stays
// dense. All arrays are [count][width].
struct Group {
  swk_controller* ctrl = nullptr;
  int S = 0, C = 0, R = 0, T = 0, H = 0;  // widths; T = trajectory floats; H = history length in steps
  std::vector<int> past_back;             // [past_times]: each past sample's ticks back in the history ring
  std::vector<swk_id> ids;
  std::vector<swk_pose2> pose;
  std::vector<float> state, control, recurrent, next_state, recurrent_out, trajectory;
  std::vector<float> desired;    // [count][2] desired world velocity
  std::vector<float> route;      // scratch: the waypoints a motion-matching desired trajectory walks
  // World x, y, vx, vy at the last H control steps, a ring laid out by tick as the gait ring is,
  // [H][history_rows][4]: a tick writes one run of memory, and the rows built a control read runs.
  std::vector<float> history;
  size_t history_rows = 0;       // rows each tick of the history has room for (grows by doubling)
  std::vector<int> domain_hint;
  std::vector<SwimmerControl> controls;
  std::vector<swk_pose2> prev_pose;   // the tick before the last, for interpolated read-backs
  std::vector<float> prev_joints;     // [count][joints] joint angles of that tick
  int J = 0;                          // joints
  float body_length = 0.f;            // the controller's body at rest, m (body-aware steering)
  Bodies solo;                        // scratch: one single swimmer's body for its obstacle avoidance
  // Level of detail (lod.cpp): per row its tick divisor, whether it runs its controller this tick, the
  // lag it plays back from between controller ticks (and whether it is matched since its controller
  // last ran), and its last `ring` states and recurrent states, newest at gait_head. The ring is laid out
  // by tick, [ring][ring_rows][S + R], so a tick writes (and the rows playing back read) one run of
  // memory rather than one entry every ring * (S + R) floats.
  std::vector<uint8_t> lod_div, lod_active, gait_lag, gait_matched;
  std::vector<uint8_t> gait_age;      // ticks its ring holds of its own motion (up to `ring`)
  // [count][J]: its joint angles less the matched entry's at the play-back's match, faded into the
  // play-back (GAIT_FADE_HALF_LIFE_S); and the ticks played back since that match.
  std::vector<float> gait_offset;
  std::vector<uint8_t> gait_since;
  std::vector<float> gait_ring;
  size_t ring_rows = 0;               // rows each tick of the ring has room for (grows by doubling)
  int ring = 0, gait_head = 0;
  uint32_t lod_tick = 0;              // the group's ticks, for the bands' schedules
  int active = 0;                     // rows running their controller this tick
  // Scratch: the running rows gathered for one dense inference when not all run.
  std::vector<int> lod_rows;
  std::vector<float> c_state, c_control, c_recurrent, c_next, c_recurrent_out, c_trajectory;
  InferenceBinding lod_binding;
  int history_head = 0;          // ring index of the newest history entry, shared by the group
  double tick_s = 0.0;           // 1 / control_rate_hz
  double ahead_s = 0.0;          // simulated time beyond the time the steps reached, in [0, tick_s)
  int ticks_due = 0;             // ticks this step still has to run
  // One binding per pair of state buffers: each tick swaps state with next_state (and recurrent with
  // recurrent_out), so each binding stays bound to its own buffers and a steady step allocates nothing.
  InferenceBinding binding[2];
  int flip = 0;                  // which binding the buffers now in `state` belong to (toggled by the swap)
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
  swk_body_steering body{};  // swk_body_steering_default once created
  std::vector<swk_id> members;
  SteerTarget target;
  std::vector<float> path;
  int path_next = 0;
  bool loop = false;
  swk_path_following follow{};  // swk_path_following_default once created
  uint32_t path_version = 0;    // bumped by every swk_school_set_path: members' cursors are placed anew
  std::vector<float> goals, pace, progress;  // [members][2], [members], [members]: path following's
  std::vector<float> ranked;                 // [members] scratch: progress, partly sorted for its quartiles
  // Gather buffers for steering (positions, velocities, desired velocities): sized with the school.
  std::vector<float> pos, vel, out;
  std::vector<uint8_t> active;   // [members] steered this tick (level of detail), when not all are
  std::vector<uint8_t> engaged;  // [members] their steering dealt with a neighbour or an obstacle
  Bodies bodies;
  bool bodies_fresh = false;  // `bodies` are the members' as they stand (contact resolution left them so)
  bool near_valid = false;    // scratch.near lists this tick's close pairs (the steering ran with bodies)
  SteerScratch scratch;
};

struct Obstacle {
  bool alive = false, circle = true;
  uint32_t generation = 1;
  float a = 0, b = 0, c = 0;
};

}  // namespace swk

struct swk_world {
  uint32_t magic = 0;              // swk::WORLD_LIVE until released, then a tombstone
  uint32_t serial = 0;             // the world part of its ids
  swk_world* next_dead = nullptr;  // tombstone list
  std::vector<swk::Group> groups;
  std::vector<swk::Slot> slots;
  std::vector<uint32_t> free_slots;
  std::vector<swk::School> schools;
  std::vector<swk::Obstacle> obstacles;
  std::vector<swk::Circle> circles;       // rebuilt from obstacles when they change
  std::vector<swk::HalfPlane> planes;
  std::vector<float> project_scratch;
  bool projection = true, interpolation = true;
  bool camera = false;             // level of detail: on once a camera is set (and bands exist)
  float camera_x = 0.f, camera_y = 0.f;
  swk_lod_band lod_bands[SWK_MAX_LOD_BANDS] = {{20.f, 2u}, {40.f, 4u}, {80.f, 8u}};
  int lod_band_count = 3;
  std::vector<swk_event> events;   // raised by the last step
  uint32_t tick_in_step = 0;
  swk_world_stats stats{};
  swk_contact_stats contacts{};
  std::vector<float> contact_disp;   // scratch: contact resolution's displacements
  double projection_distance_sum = 0.0;
};

namespace swk {

enum : uint32_t { WORLD_LIVE = 0x53574B57u, WORLD_DEAD = 0x44454144u };

// Ids: [world serial 28 bits][kind 4][generation 12][slot 20]. The generation rejects a stale id
// (removed, slot reused); the serial and kind reject another world's id or another kind's.
enum IdKind : uint32_t { ID_SWIMMER = 1, ID_SCHOOL = 2, ID_OBSTACLE = 3 };
enum { ID_SLOT_BITS = 20, ID_GEN_BITS = 12, ID_KIND_SHIFT = 32, ID_SERIAL_SHIFT = 36 };
inline swk_id id_make(const swk_world* w, IdKind kind, uint32_t slot, uint32_t gen) {
  return ((swk_id)w->serial << ID_SERIAL_SHIFT) | ((swk_id)kind << ID_KIND_SHIFT) | ((swk_id)gen << ID_SLOT_BITS) |
         slot;
}
inline uint32_t id_slot(swk_id id) { return (uint32_t)(id & ((1u << ID_SLOT_BITS) - 1)); }
inline uint32_t id_gen(swk_id id) { return (uint32_t)(id >> ID_SLOT_BITS) & ((1u << ID_GEN_BITS) - 1); }
inline bool id_owned(const swk_world* w, IdKind kind, swk_id id) {
  return (id >> ID_SERIAL_SHIFT) == w->serial && ((id >> ID_KIND_SHIFT) & 0xFu) == kind;
}
inline uint32_t gen_next(uint32_t gen) { return (gen % ((1u << ID_GEN_BITS) - 1)) + 1; }  // never 0

swk_world* world_create();
// Throws Error{SWK_NOT_FOUND} for unknown, stale or foreign ids.
Slot& world_slot(swk_world* w, swk_id id);
const Slot& world_slot(const swk_world* w, swk_id id);
School& world_school(swk_world* w, swk_id id);
swk_id swimmer_id(const swk_world* w, uint32_t slot);
swk_id school_id(const swk_world* w, uint32_t slot);

swk_id world_add_swimmer(swk_world* w, swk_controller* c, const swk_swimmer_desc& d);
void world_remove_swimmer(swk_world* w, swk_id id);
// Releases everything the world holds and leaves a tombstone (never freed, so a second release or a
// later call on the handle reads valid memory).
void world_release(swk_world* w);
void world_step(swk_world* w, float dt);
void world_obstacles_changed(swk_world* w);
void school_remove_member(swk_world* w, swk_id school, swk_id swimmer);

constexpr float LOD_GOAL_NEAR_S = 2.f;     // s of swimming from its goal or path point: a row runs every tick
constexpr double LOD_ENGAGED_HOLD_S = 1.0; // s a row runs every tick after its steering was last engaged
constexpr float LOD_TURN_RAD = 0.35f;      // rad: asked to swim farther than this off its heading, a row runs every tick
// s: the half-life over which a play-back's joint angles fade from the row's own (at the match) into the
// ring entries' (lod.cpp). A learned gait does not repeat exactly from beat to beat, so the best match is
// still off by a few degrees per joint; taken at once, the body jumps 0.1-0.2 m in a tick
// (docs/results/2026-12-25-lod-engagement.md).
constexpr double GAIT_FADE_HALF_LIFE_S = 0.25;
// Path following (swk_path_following): rocks are passed this many body lengths clear of the root; a
// member this many body lengths behind the school's mean progress (or behind a point CATCH_UP_REAR_BL
// ahead of its rear, when nearer the rear) starts to catch up, fully that many more on.
constexpr float PATH_DETOUR_BL = 0.35f;
constexpr float CATCH_UP_FROM_BL = 1.f;
constexpr float CATCH_UP_FULL_BL = 2.f;
constexpr float CATCH_UP_REAR_BL = 2.f;
// A member this many body lengths farther from its school's core than twice the members' median
// distance from it, and not ahead of the school, heads for the core (follow_path).
constexpr float REJOIN_BL = 2.f;

// Level of detail (lod.cpp). Marks the rows of g that run their controller this tick (lod_active,
// g.active of them; every row without LOD) and their divisors, advancing the group's schedule.
void lod_assign(const swk_world* w, Group& g);
// Row i's state (and recurrent state) one tick on without its controller (into next_state and
// recurrent_out): on the first such tick, the state
// of its own last GAIT_RING_S most like its present one is found (its gait_lag); it then plays on from
// there, one ring entry a tick, until its controller runs again, its joint angles starting from its own
// and fading into the entries'.
void gait_continue(Group& g, size_t i);
// After a tick: row i's state and recurrent state into its ring (at gait_head); `ran`: its controller ran
// (matches anew).
void gait_observe(Group& g, size_t i, bool ran);
// Row i's gait from a state and recurrent state (a new swimmer's, or a reset one's): the ring filled with them.
void gait_init(Group& g, size_t i, const float* state, const float* recurrent);
// Room in the ring for row n (a swimmer being added), then filled by gait_init.
void gait_add_row(Group& g, size_t n);
// Row `last` moved into row i of the ring (swap-remove of row i).
void gait_remove_row(Group& g, size_t i, size_t last);
inline int ring_width(const Group& g) { return g.S + g.R; }  // floats of a ring entry
// The ring's length for a controller's tick.
int gait_ring_ticks(double tick_s);

// Interpolated read-backs of swimmer `i` of group g (the last tick when interpolation is off).
float group_alpha(const swk_world* w, const Group& g);
swk_pose2 swimmer_pose(const swk_world* w, const Group& g, size_t i);
void swimmer_links(const swk_world* w, const Group& g, size_t i, swk_transform2* out);

}  // namespace swk
