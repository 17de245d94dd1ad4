// Boids-style school steering: separation, alignment, cohesion, goal or path following, and avoidance
// of circles and half-planes, producing each member's desired velocity.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "swimkit/swimkit.h"

namespace swk {

struct Circle {
  float cx, cy, r;
};
struct HalfPlane {  // solid where dot(n, p) < offset; n is unit length
  float nx, ny, offset;
};

// Preallocated per school; grows only when the school does.
struct SteerScratch {
  std::vector<uint32_t> bucket_start;  // [buckets + 1]
  std::vector<uint32_t> order;         // member indices sorted by bucket
  std::vector<uint32_t> bucket_of;     // [members]
  std::vector<uint32_t> cursor;        // [buckets], fill position while sorting
  std::vector<float> centre;           // [members][2] body centres (body-aware steering)
  std::vector<float> fvel;             // [members][2] forward velocities (body-aware steering)
  std::vector<float> speed;            // [members] forward speeds (body-aware steering)
  std::vector<uint64_t> touching;      // member pairs (i << 32 | j) in contact (contact resolution)
  std::vector<uint64_t> near;          // member pairs within CONTACT_GUARD at the last steering
  std::vector<float> near_gap;         // [near] each pair's gap as the steering measured it
  std::vector<float> steer_caps;       // the Bodies::caps the steering measured `near_gap` on (or empty)
  std::vector<float> cand_bound;       // [candidates] a lower bound of each pair's gap (contact resolution)
  std::vector<float> cand_moved;       // [candidates] the pair's summed motion when its bound was taken
  std::vector<float> moved;            // [members] how far each body has moved in contact resolution
  int near_n = -1;                     // the members `near` is for
  std::vector<float> acc;              // [members][8] per-member sums of the pairwise pass (body-aware)
  std::vector<int> count;              // [members] neighbours counted (body-aware)
  std::vector<uint64_t> pairs;         // member pairs (i << 32 | j, i < j) whose centres were within
  std::vector<float> list_pos;         // list_reach at list_pos ([members][2]): body-aware steering's
  float list_reach = 0.f;              // list of the pairs it reads (rebuilt once members moved far)
  int list_n = -1;                     // the members `pairs` is for
};
// m: how much farther apart than the steering's cell the pairs on its list may be, so that the list
// serves the ticks until members have moved half this (body-aware steering).
constexpr float PAIR_LIST_SKIN = 0.6f;

struct SteerTarget {
  bool active = false;
  float x = 0.f, y = 0.f;
  // Path following (swk_path_following): [n][2] each member's own goal point and [n] the factor on the
  // school's speed it is asked (catching up); when set they replace (x, y) and the school's centre.
  const float* points = nullptr;
  const float* pace = nullptr;
};

// A school member's place on its school's path (swk_path_following): the segment it is on (-1: not
// placed yet, for path `version`) and the laps it has swum.
struct PathCursor {
  int32_t seg = -1, laps = 0;
  uint32_t version = 0;
  float progress = 0.f;  // what path_follow last returned (valid once seg >= 0)
  bool rejoining = false;  // strayed from its school, heading for its core (follow_path)
};

// Path following of one member at (x, y): advances its cursor (to the next segment once the member is
// nearer to it than to its own, or past its end), then writes the point to head for: the path point
// `ahead` metres on from the member's nearest point, moved off the path by the member's own offset
// from it clamped to `lane` (members swim abreast), kept 2 `margin` clear of the half-planes and moved
// sideways out of any circle inflated by `margin` (to the side the path passes it), and, when such a
// circle stands between the member and that point, the point beside it on the tangent (on the side of
// the line the member is already on). Returns the member's progress: the arc length from the first
// point, laps included. A looped path's last segment closes it; a path of one point is that point.
float path_follow(const float* path, int npts, bool loop, float x, float y, float ahead, float lane, float margin,
                  const Circle* circles, int nc, const HalfPlane* planes, int np, PathCursor* cur, float* gx,
                  float* gy);

struct ControllerSpec;

// The members' bodies at their last tick, for body-aware steering: each member's capsules in world
// coordinates, the disc bounding them, its root frame and its length. Preallocated; grows with the school.
struct Bodies {
  int n = 0;
  std::vector<uint32_t> start;  // [n + 1]: member i's capsules are caps[start[i] .. start[i + 1])
  std::vector<float> caps;      // [capsules][5]: x0, y0, x1, y1, radius
  std::vector<float> mid;       // [capsules][3]: the disc around each capsule: centre x, y, radius
  std::vector<float> disc;      // [n][3]: bounding disc centre x, y and radius
  std::vector<float> hull;      // [n][5]: bounding capsule along the root's heading: x0, y0, x1, y1, radius
  std::vector<float> frame;     // [n][4]: root x, y and heading as a unit vector hx, hy
  std::vector<float> length;    // [n]: the body's length at rest, m
  void clear() {
    n = 0;
    start.assign(1, 0);
    caps.clear();
    mid.clear();
    disc.clear();
    hull.clear();
    frame.clear();
    length.clear();
  }
};

// The length at rest (joint angles 0) of a controller's body along its root's x axis, capsule ends included.
float body_rest_length(const ControllerSpec& sp);
// Appends one member: its capsules placed by links_compute from the root pose and joint angles.
void bodies_add(Bodies* b, const ControllerSpec& sp, const swk_pose2& root, const float* joint_angles, float length);

// Body-aware obstacle avoidance of member i of `b` moving at (vx, vy), its body moved by (ox, oy) (a
// prediction): adds the push away from (and along) every circle and half-plane closer than dist to the
// body, a push on the rear of the body counting for less; along a circle it goes round on the side of
// (wx, wy), the way it wants to go, while that is ahead of its heading (else, or zero: the side its
// velocity and heading point to). Returns how close an obstacle ahead is to touching (0: farther than
// clearance, 1: touching), for slowing down.
float avoid_obstacles_body(const Bodies& b, int i, float ox, float oy, float vx, float vy, float wx, float wy, float dist,
                           float clearance, const Circle* circles, int nc, const HalfPlane* planes, int np, float* ax,
                           float* ay);

// Closest points of segments p0-p1 and q0-q1: returns the squared distance, (*s, *t) the parameters.
float segment_closest(float p0x, float p0y, float p1x, float p1y, float q0x, float q0y, float q1x, float q1y, float* s,
                      float* t);
// Gap between members i and j's bodies (capsule surfaces; negative when they overlap) and the closest
// points on each (pi on i's capsule axes, pj on j's); INFINITY when it is not below `cutoff` (then the
// points are the roots).
float body_gap(const Bodies& b, int i, int j, float* pix, float* piy, float* pjx, float* pjy,
               float cutoff = INFINITY);
// A lower bound of body_gap(b, i, j): the gap between the two bodies' hulls (NaN for a non-finite body).
float body_hull_gap(const Bodies& b, int i, int j);

// Adds to (ax, ay) the push away from (and along) every circle and half-plane closer than dist to the
// point (px, py) moving at (vx, vy).
void avoid_obstacles(float px, float py, float vx, float vy, float dist, const Circle* circles, int nc,
                     const HalfPlane* planes, int np, float* ax, float* ay);

// A designer trajectory: the route from the root at (px, py) through `route` ([npts][2] world points,
// in order) walked at `speed`, sampled at `times` (seconds > 0): out[k] = (x, y, vx, vy) relative to a
// root frame at (px, py) facing `heading`. Beyond the route's last point a sample rests there with zero
// velocity. With no points it is the straight line along `heading`.
void route_trajectory(float px, float py, float heading, const float* route, int npts, float speed,
                      const float* times, int ntimes, float* out);

// Contact resolution after a tick (swk_body_steering.resolve): what it did.
struct ContactStats {
  uint64_t member_pairs = 0, obstacle_contacts = 0, moved = 0;  // pair and obstacle corrections, members moved
  double total_move = 0.0, max_move = 0.0;                     // m
};
// Contact resolution: rounds at most (it stops once a round moves no pair), and how far a round moves a
// touching pair apart, in units of what would just part it (over-relaxation: 1.5 parts it and half as far
// again, so a pack jammed against a solid comes apart in fewer rounds; with 16 plain rounds, five_link
// DD's dense school kept overlaps in a third of its frames). A jam of three or more bodies, or a pair
// touching from two sides (a head inside another's curl), can still touch after 64 rounds: five_link
// DD's dense school crossed in up to 1.41 % of frames with 64, 0.59 % with 256
// (docs/results/2026-12-25-contact-rounds.md).
enum { CONTACT_ITERATIONS = 256 };
constexpr float CONTACT_RELAX = 1.5f;
constexpr float CONTACT_MARGIN = 3e-3f;  // m: resolved bodies are left this far apart
// m: two bodies farther apart than this when a tick's steering runs are taken not to touch after it (a
// tick moves a body's points a few cm); a pair that does is resolved a tick later.
constexpr float CONTACT_GUARD = 0.25f;

// Moves the members of `b` out of each other (members: each of a pair half the overlap, along the
// line between their nearest points; the pairs touching when it starts, among s->near when near_valid
// and it is for these n members, else found by the spatial hash) and out of every obstacle (the
// whole overlap), in up to CONTACT_ITERATIONS rounds, obstacles last; disp: [n][2] how far each
// member's body (and so its root) moved. When s->steer_caps holds the capsules the steering measured
// s->near_gap on (same layout as b.caps), a pair is measured again only once its bound (that gap less
// how far each body's capsule ends have moved since, and in resolution) could put it in contact.
ContactStats contacts_resolve(Bodies& b, const Circle* circles, int nc, const HalfPlane* planes, int np,
                              bool members, bool near_valid, SteerScratch* s, float* disp);

// pos, vel: [n][2] world positions and velocities of the members; out: [n][2] desired velocities.
// bodies (with body steering on, swk_body_steering): the members' bodies, in the same order; null steers
// by the root points. active (level of detail): [n] the members steered this tick, null for all; the
// others' desired velocities are left as they were, and pairs of two of them are not measured.
// engaged (may be null): [n] set for each steered member with an obstacle within avoid_distance or (by
// bodies) a neighbour's body predicted within twice `clearance` one `lookahead` on, or closing by more
// than twice `clearance` over two `lookahead`s to within separation_radius; (by root points) one close
// ahead;
// cleared for the others steered.
void steering_compute(const swk_school_params& prm, const float* pos, const float* vel, int n,
                      const SteerTarget& target, const Circle* circles, int ncircles, const HalfPlane* planes,
                      int nplanes, SteerScratch* scratch, float* out, const Bodies* bodies = nullptr,
                      const swk_body_steering* body = nullptr, const uint8_t* active = nullptr,
                      uint8_t* engaged = nullptr);

}  // namespace swk
