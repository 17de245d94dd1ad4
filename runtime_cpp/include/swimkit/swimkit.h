/* swimkit runtime — the one public C header.
 *
 * Runs learned swimming controllers (ONNX, see docs/controller_contract.md) for single swimmers and
 * schools. Rules of the boundary:
 *   - every function returns an swk_status (or a plain value that cannot fail);
 *   - on failure, swk_last_error_message() holds a message for the calling thread until its next call;
 *   - handles are opaque; no C++ exception and no abort crosses this boundary;
 *   - every array argument comes with its length; the caller owns every output buffer;
 *   - size queries: a read-back given a NULL buffer writes the count it needs and returns SWK_OK; a
 *     non-NULL buffer that is too small gives SWK_INVALID_ARGUMENT, the count, and the size in the message;
 *   - swimmer, school and obstacle ids (swk_id) belong to one world and one kind: another world's id, a
 *     removed one or one of another kind is SWK_NOT_FOUND;
 *   - releasing a world or controller twice, or NULL, does nothing; any other call on a released handle
 *     returns SWK_INVALID_ARGUMENT (a released handle keeps a small tombstone so this stays safe);
 *   - every value read back after SWK_OK is finite and within the bounds below.
 * A world is not thread-safe: call it from one thread at a time. Controllers may be shared by worlds.
 *
 * Conventions. Units: metres, seconds, radians. The swimming plane is x-y, right-handed: +x right,
 * +y up, +z out of the plane toward the viewer; positive angles turn counter-clockwise (x toward y).
 * A heading or angle of 0 looks along +x; every angle read back lies in [-pi, pi], and headings given
 * to the runtime are wrapped into that range. A root pose is the root link's frame; link transform k is
 * the frame of link k: for k > 0 its origin is the pivot of the joint that attaches it (the anchor in
 * its parent), not the capsule centre; the capsule (swk_link_shape) is given in that frame.
 * Into a Y-up 3D engine, seen from above (the floor plane): right-handed (OpenGL, Godot): position
 * (x, 0, -y), yaw `angle` about +Y; left-handed (Unity): position (x, 0, y), yaw `-angle` about +Y.
 * Seen from the side: position (x, y, 0), `angle` about +Z (both keep the picture unmirrored).
 */
#ifndef SWIMKIT_H
#define SWIMKIT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(_WIN32)
#  ifdef SWK_BUILDING
#    define SWK_EXPORT __declspec(dllexport)
#  else
#    define SWK_EXPORT __declspec(dllimport)
#  endif
#else
#  define SWK_EXPORT __attribute__((visibility("default")))
#endif

/* Bumped on any change to a signature or struct below. Additions (a new function, struct or constant)
   keep it: a struct's size never changes, so a caller built against an older header keeps working. */
#define SWK_API_VERSION 2
/* The controller contract versions this runtime reads: SWK_CONTRACT_VERSION_MIN..SWK_CONTRACT_VERSION
   (docs/controller_contract.md; version 2 defined the gait_policy kind, which stays unsupported). */
#define SWK_CONTRACT_VERSION 4
#define SWK_CONTRACT_VERSION_MIN 1

/* Bounds every read-back keeps: a swimmer whose state leaves them is reset (stats count it). */
#define SWK_POSITION_LIMIT 1.0e6f   /* |x|, |y| of any root, m */
#define SWK_STATE_LIMIT 1.0e4f      /* |value| of any state or trajectory entry */
/* A step runs at most this many control ticks of a controller; time beyond them (a hitch) is dropped. */
#define SWK_MAX_TICKS_PER_STEP 8

/* Limits every call checks (beyond them: SWK_INVALID_ARGUMENT, or SWK_CAPACITY for counts of things a
   world holds, or SWK_IO_ERROR for files). Each is stated here once; the functions below name them. */
#define SWK_MAX_MODEL_BYTES 268435456u    /* bytes of a model (file or memory: SWK_MODEL_ERROR beyond) and
                                             of a domain file (256 MiB); files are read in bounded chunks,
                                             so an endless one stops there with SWK_IO_ERROR */
#define SWK_MAX_INTRA_OP_THREADS 256      /* swk_controller_options.intra_op_threads in [0, this] */
#define SWK_MAX_SWIMMERS 1048575u         /* swimmers in a world (2^20 - 1); schools likewise */
#define SWK_MAX_OBSTACLES 4096u           /* circles and half-planes in a world, together */
#define SWK_MAX_PATH_POINTS 65536u        /* points of a swimmer's or a school's path (at least 1) */
#define SWK_MAX_SPEED 100.0f              /* m/s, any requested speed (in [0, this]) */
#define SWK_MAX_ARRIVAL_RADIUS 100.0f     /* m, arrival radius in (0, this] */
#define SWK_MAX_STEP_DT 1.0f              /* s, swk_world_step's dt in (0, this] */
#define SWK_MAX_AVOID_WEIGHT 1000.0f      /* swk_swimmer_set_avoidance weight in [0, this] */
#define SWK_MAX_AVOID_DISTANCE 1000.0f    /* m, swk_swimmer_set_avoidance distance in (SWK_MIN_DISTANCE, this] */
#define SWK_MIN_DISTANCE 1.0e-3f          /* m, avoidance distances and neighbor_radius are greater */
#define SWK_MIN_DIRECTION_LENGTH 1.0e-6f  /* direction vectors and half-plane normals at least this long */
#define SWK_MAX_LOOKAHEAD 10.0f           /* s, swk_body_steering.lookahead in [0, this] */
#define SWK_MAX_CATCH_UP 2.0f             /* swk_path_following.catch_up in [1, this] */
#define SWK_MAX_LOD_BANDS 4               /* bands in swk_world_set_lod_bands (0..this) */
#define SWK_MAX_LOD_DIVISOR 8             /* a band's tick divisor in [2, this] */
#define SWK_MAX_LOD_DISTANCE 1.0e7f       /* m, a band's distance in (0, this] */

typedef uint64_t swk_id;            /* 0 is never a valid id */

typedef enum swk_status {
  SWK_OK = 0,
  SWK_INVALID_ARGUMENT = 1, /* null pointer, NaN/Inf, out-of-range value, buffer too small */
  SWK_NOT_FOUND = 2,        /* unknown or removed id, missing metadata key */
  SWK_IO_ERROR = 3,         /* a file could not be read (the message names the path) */
  SWK_MODEL_ERROR = 4,      /* malformed model or domain data, or one that violates the contract */
  SWK_UNSUPPORTED = 5,      /* valid, but not something this runtime can run (e.g. a gait policy) */
  SWK_RUNTIME_ERROR = 6,    /* inference failed */
  SWK_CAPACITY = 7,         /* a fixed limit was reached */
  SWK_INTERNAL = 8          /* a bug or out of memory; the object stays usable */
} swk_status;

typedef enum swk_controller_kind {
  SWK_KIND_DIRECT_DISTILLATION = 0,
  SWK_KIND_MOTION_MATCHING = 1,
  SWK_KIND_GAIT_POLICY = 2
} swk_controller_kind;

typedef struct swk_controller swk_controller;
typedef struct swk_world swk_world;

typedef struct swk_pose2 { float x, y, heading; } swk_pose2;      /* heading in rad; forward = +x */
typedef struct swk_transform2 { float x, y, angle; } swk_transform2;

/* What a controller's inputs let the runtime honour (swk_controller_info.capabilities). */
enum {
  SWK_CAP_DIRECTION = 1,   /* set_direction */
  SWK_CAP_GOAL = 2,        /* set_goal, arrival */
  SWK_CAP_PATH = 4,        /* set_path */
  SWK_CAP_SPEED = 8        /* the requested speed reaches the controller; without it speed is ignored and
                              an arrived swimmer glides to rest instead of holding with a slow gait */
};

typedef struct swk_controller_info {
  uint32_t contract_version;
  swk_controller_kind kind;
  uint32_t state_dim, control_dim, recurrent_dim;
  uint32_t link_count, joint_count;
  uint32_t past_samples, future_samples; /* trajectory samples (motion matching) */
  float control_rate_hz;
  float nominal_speed;                   /* m/s the controller was trained around; 0 if unknown */
  int32_t has_domain;                    /* feasible-domain data loaded */
  uint32_t capabilities;                 /* SWK_CAP_* bits */
} swk_controller_info;

typedef struct swk_link_shape {          /* a capsule in the link frame */
  float p0x, p0y, p1x, p1y, radius;
} swk_link_shape;

typedef struct swk_joint_desc {
  int32_t parent, child;                 /* link indices; parent < child */
  float anchor_x, anchor_y;              /* child frame origin in the parent frame */
  float lower, upper;                    /* limits, rad */
} swk_joint_desc;

typedef struct swk_controller_options {
  int32_t intra_op_threads;              /* ONNX Runtime intra-op threads, 0..SWK_MAX_INTRA_OP_THREADS; 0 -> 1 */
  int32_t allow_missing_domain;          /* 0: a model naming a domain file fails to load without it;
                                            1: it loads without projection (has_domain = 0) */
  const void* domain_data;               /* swk_controller_load_memory: the domain bytes, or NULL */
  size_t domain_size;                    /* bytes at domain_data */
} swk_controller_options;

typedef struct swk_swimmer_desc {
  swk_pose2 pose;                        /* |x|, |y| <= SWK_POSITION_LIMIT; heading is wrapped */
  const float* initial_state;            /* NULL for the domain mean / zeros, or exactly state_dim floats, */
  size_t initial_state_count;            /*   each |v| <= SWK_STATE_LIMIT */
  const float* initial_recurrent;        /* NULL for the model's initial value, or recurrent_dim floats */
  size_t initial_recurrent_count;
} swk_swimmer_desc;

/* A school's steering (swk_school_params_default gives the defaults in brackets). With body steering on
 * (swk_body_steering, the default) distances are gaps between bodies and from bodies to obstacles;
 * with it off, between root points. */
typedef struct swk_school_params {      /* every field finite and >= 0 */
  float neighbor_radius;                 /* m, > SWK_MIN_DISTANCE [1.0]: alignment and cohesion look this far */
  float separation_radius;               /* m [0.4]: neighbours closer than this push apart */
  float avoid_distance;                  /* m, > SWK_MIN_DISTANCE [1.0]: obstacles closer than this push away */
  float speed;                           /* m/s, <= SWK_MAX_SPEED [0.5]: the members' desired speed */
  float w_separation, w_alignment, w_cohesion, w_goal, w_avoid;   /* [1.5, 1.0, 0.6, 0.8, 3.0] */
} swk_school_params;

/* Body-aware steering of a school (swk_school_set_body_steering) or of a single swimmer's obstacle
 * avoidance (swk_swimmer_set_body_steering); every school and swimmer starts with
 * swk_body_steering_default (values in brackets). Kept apart from swk_school_params so that struct keeps
 * its size. A member's body is its capsules (swk_link_shape) placed by its last tick's link frames.
 *   - Neighbours: a member is pushed from the nearest point of each neighbour's body closer than
 *     separation_radius (the gap `lookahead` seconds on, both moving at their velocities, when it
 *     closes). Swimmers cannot sidestep: a push on the front of its body turns it (never backward: a
 *     push from behind its heading becomes a turn); a push on its rear counts for less (turning would
 *     swing the tail into what pushes it) and one from a body closing on its tail makes it hurry (up to
 *     1.3x). On crossing courses the one with the other on its right, or both when meeting head on, turns
 *     right; the other holds its course. Neighbours never slow a member (in a dense school the slowed
 *     ones mill); what the turns do not prevent, contact resolution (`resolve`) moves apart.
 *   - Obstacles: the nearest point of the body within avoid_distance is pushed away, now and `lookahead`
 *     on, harder than any neighbour within `clearance`; an obstacle about to touch the front slows it.
 *     Round a circle it goes on the side of its goal or path point while that lies ahead of it (else on
 *     the side it heads to), so a rock met head on does not send it round the far side.
 *   - The school: its goal or path point is steered for from the school's centre (one direction for
 *     all while it is farther than 2 neighbor_radius, so members do not funnel into one point), and that
 *     direction slides past obstacles by a disc the size of the school; alignment follows headings.
 *   - turn_limit: a school member is asked to swim at most this far off its heading.
 * The neighbour search stays one spatial hash, O(members). */
typedef struct swk_body_steering {
  int32_t enabled;                       /* [1]; 0: between root points, as before body steering */
  float clearance;                       /* m, in [0, SWK_MAX_AVOID_DISTANCE] [0.15]: about to touch */
  float lookahead;                       /* s, in [0, SWK_MAX_LOOKAHEAD] [1.5] */
  float turn_limit;                      /* rad, in [0, pi] [1.2]: a learned swimmer asked for a U-turn
                                            curls up; pi: no limit. Single swimmers are not limited */
  int32_t resolve;                       /* [1]: a contact the steering did not prevent is resolved after
                                            each tick: members whose bodies overlap are moved apart (each
                                            half the overlap, along the line between their nearest points)
                                            and a body inside an obstacle is moved out, obstacles last, round
                                            after round while any pair still touches (at most 256), so
                                            read-backs do not show bodies through each other (a pack jammed
                                            against a solid may keep overlaps of a few mm) or through a solid
                                            (a single swimmer: obstacles only, with avoidance on). It slides a
                                            body sideways, which a swimmer cannot do:
                                            swk_world_get_contact_stats says how often and how far.
                                            0: steering only. Needs enabled */
} swk_body_steering;

/* How a school follows its path (swk_school_set_path_following); every school starts with
 * swk_path_following_default (values in brackets). Kept apart from swk_school_params so that struct
 * keeps its size.
 *   - Each member keeps its own place on the path (the segment it is on, moving on once it is nearer the
 *     next one) and heads for the path point `lookahead` seconds of swimming (at the school's speed) on
 *     from its nearest point, so it starts a corner's turn before reaching it instead of overshooting;
 *     off the path by its own offset from it, at most `lane` (the school swims abreast, not in a file).
 *     A school wider than twice neighbor_radius wants `lane` near its half-width: the default folds it
 *     toward the path, every member turning and closing on others, so none plays on under LOD.
 *     That point is moved sideways out of a circle obstacle (inflated by about a third of a body
 *     length), to the side the path passes it, and kept two thirds of a body length off the walls;
 *     when a circle stands between the member and that point, it heads along the tangent past it, on
 *     the side it is already on.
 *   - A member strayed from the school (farther from its core, the median position of the members
 *     between the progress quartiles, than twice the members' median distance from it plus two body
 *     lengths) and not ahead of the school heads for the core instead, until it is back within the
 *     median distance plus a body length: its own place can be on the loop's far side.
 *   - catch_up: a member more than one body length behind the school's mean progress along the path is
 *     asked a higher speed, up to catch_up times the school's (reached three body lengths behind; in a
 *     school spread along the path, from two body lengths inside its rear rather than from the mean);
 *     a controller with a speed range (swimkit.speed_range) is held to it.
 *   - enabled = 0: the school's centre walks the waypoints (it moves on within 2 neighbor_radius) and all
 *     members head the one way from the centre to it (the steering before path following). */
typedef struct swk_path_following {
  int32_t enabled;                       /* [1] */
  float lookahead;                       /* s, in [0, SWK_MAX_LOOKAHEAD] [4.0] */
  float lane;                            /* m, in [0, SWK_MAX_AVOID_DISTANCE] [0: the school's neighbor_radius] */
  float catch_up;                        /* in [1, SWK_MAX_CATCH_UP] [1.3]; 1: no member hurries */
} swk_path_following;

typedef struct swk_contact_stats {       /* contact resolution (swk_body_steering.resolve) since the world began */
  uint64_t member_pairs;                 /* overlapping member pairs moved apart (each round counts) */
  uint64_t obstacle_contacts;            /* bodies moved out of an obstacle */
  uint64_t moved;                        /* swimmer-ticks with any correction */
  uint64_t swimmer_ticks;                /* swimmer-ticks resolution looked at */
  double total_move_m;                   /* sum of the corrections' lengths, m */
  double max_move_m;                     /* the largest single correction, m */
} swk_contact_stats;

typedef struct swk_world_stats {
  uint64_t steps;                        /* swk_world_step calls */
  uint64_t ticks;                        /* control ticks run (the most of any controller) */
  uint64_t dropped_ticks;                /* ticks not run because a step's dt exceeded SWK_MAX_TICKS_PER_STEP */
  uint64_t bound_resets;                 /* swimmers reset or clamped for leaving the SWK_*_LIMIT bounds */
  uint64_t projected_states;             /* states moved by the feasible-domain projection, total */
  uint64_t nonfinite_resets;             /* swimmers whose prediction was NaN/Inf and were reset */
  double last_step_ms, last_inference_ms, last_projection_ms;
  double last_steering_ms;               /* school steering, single swimmers' steering and control vectors */
  double mean_projection_distance;       /* in normalised state units, over projected states */
  uint64_t events_dropped;               /* events beyond SWK_MAX_EVENTS in one step */
} swk_world_stats;

/* Level of detail (swk_world_set_camera, swk_world_set_lod_bands): a swimmer at least `distance` m
 * from the camera runs its controller (steering, inference, projection) on every `divisor`-th control
 * tick only, the band's members spread evenly over the ticks; the farthest band it reaches applies.
 * Between its controller ticks it plays on from its own recent past: the state of its last 1.5 s most
 * like its present one is found, and the states that followed it are taken one a tick (velocities,
 * joints, recurrent state; the joint angles fade from its own into those, halved every 0.25 s, so the
 * body does not jump), so read-backs change every tick and are interpolated as without LOD.
 * Every tick, whatever its band: nearer than the first band (everywhere while no camera is set, or with
 * no bands); its first 1.5 s (and 1.5 s after a reset: the past it plays on from fills); while its
 * steering is engaged and 1 s after: a neighbour's body predicted within twice `clearance`
 * (swk_body_steering), or closing by more than that to within separation_radius twice `lookahead` on (a
 * neighbour only within separation_radius does not engage: schools keep about that far apart); an obstacle within its avoid
 * distance; its goal or path point within 2 s of swimming at its speed (plus the arrival radius); or
 * asked to swim more than 0.35 rad off its heading (the play-back cannot turn it). So avoidance, turns and arrival
 * keep full-rate precision. Events keep their ticks: arrival, path and loop events are checked
 * on every tick; projection and reset events come on controller ticks. A swimmer that comes nearer than
 * its band runs at its new rate from that tick; one that goes farther changes at its next controller
 * tick. Pose error against full rate: docs/runtime.md. */
typedef struct swk_lod_band {
  float distance;                        /* m, in (0, SWK_MAX_LOD_DISTANCE], increasing from band to band */
  uint32_t divisor;                      /* in [2, SWK_MAX_LOD_DIVISOR], increasing from band to band */
} swk_lod_band;
/* A world starts without a camera, and with the bands {20 m, 2}, {40 m, 4}, {80 m, 8}
   (swk_world_get_lod_bands reads them). */

/* Per-swimmer flags (swk_swimmer_status.flags). */
enum {
  SWK_STATUS_ARRIVED = 1,                /* within the arrival radius of its goal (or its path's last point) */
  SWK_STATUS_PATH_FINISHED = 2,          /* reached the last point of a non-looping path */
  SWK_STATUS_IDLE = 4,                   /* arrived and idling (holding with a slow gait, or gliding) */
  SWK_STATUS_PROJECTED = 8,              /* the last tick's state was pulled back into the feasible domain */
  SWK_STATUS_SPEED_IGNORED = 16          /* its controller has no speed input (no SWK_CAP_SPEED) */
};

typedef struct swk_swimmer_status {
  uint32_t flags;                        /* SWK_STATUS_* */
  uint32_t path_next;                    /* index of the path point it heads for (0 without a path) */
  float goal_distance;                   /* m to its goal or current path point; 0 when steered by direction */
  float interpolation;                   /* in (0, 1]: where read-backs lie between its last two ticks */
} swk_swimmer_status;

typedef enum swk_event_type {
  SWK_EVENT_ARRIVED = 1,                 /* entered the arrival radius of its goal or final path point */
  SWK_EVENT_PATH_FINISHED = 2,           /* reached the last point of a non-looping path */
  SWK_EVENT_PATH_LOOPED = 3,             /* a looping path wrapped to its first point */
  SWK_EVENT_PROJECTED = 4,               /* a tick's state was pulled back into the feasible domain */
  SWK_EVENT_RESET = 5                    /* a non-finite or out-of-bounds state was reset */
} swk_event_type;

#define SWK_MAX_EVENTS 65536             /* events kept per step */

typedef struct swk_event {
  swk_id swimmer;
  int32_t type;                          /* swk_event_type */
  uint32_t tick;                         /* 0-based tick within the step that raised it */
} swk_event;

/* ---- library ---- */
SWK_EXPORT uint32_t swk_api_version(void);
SWK_EXPORT const char* swk_last_error_message(void);   /* "" when the last call succeeded */
SWK_EXPORT const char* swk_status_string(swk_status status);
SWK_EXPORT swk_status swk_noop(int32_t value);          /* the bare cost of one checked ABI call */
SWK_EXPORT swk_school_params swk_school_params_default(void);
SWK_EXPORT swk_body_steering swk_body_steering_default(void);
SWK_EXPORT swk_path_following swk_path_following_default(void);

/* ---- controllers ---- */
/* Loads an ONNX controller; options may be NULL (defaults: one thread, domain required). When the model
 * names a domain file (swimkit.domain_file), load_file reads it from the model's folder and load_memory
 * takes it from options->domain_data; without it the load fails (SWK_IO_ERROR naming the path, or
 * SWK_INVALID_ARGUMENT from memory) unless options->allow_missing_domain is set. A file (model or domain)
 * that cannot be read, or reads past SWK_MAX_MODEL_BYTES (an endless /dev/zero included), is
 * SWK_IO_ERROR naming its path. */
SWK_EXPORT swk_status swk_controller_load_file(const char* path, const swk_controller_options* options,
                                               swk_controller** out);
SWK_EXPORT swk_status swk_controller_load_memory(const void* data, size_t size,
                                                 const swk_controller_options* options, swk_controller** out);
/* Releasing a controller that worlds still use is deferred until the last such world is released;
 * releasing it again (or NULL) does nothing.
 * The ONNX Runtime environment lives from the first controller load to the last release; release
 * every controller (and world) before the process exits, so ONNX Runtime shuts down before its own
 * static destructors run. */
SWK_EXPORT void swk_controller_release(swk_controller* controller);
SWK_EXPORT swk_status swk_controller_load_domain_file(swk_controller* controller, const char* path);
SWK_EXPORT swk_status swk_controller_load_domain_memory(swk_controller* controller, const void* data,
                                                        size_t size);
SWK_EXPORT swk_status swk_controller_get_info(const swk_controller* controller, swk_controller_info* out);
/* Copies a metadata value (NUL-terminated) into buffer; *needed gets its size including the NUL.
 * buffer NULL: *needed only, SWK_OK. A too-small buffer gives SWK_INVALID_ARGUMENT with *needed set. */
SWK_EXPORT swk_status swk_controller_get_metadata(const swk_controller* controller, const char* key,
                                                  char* buffer, size_t buffer_size, size_t* needed);
SWK_EXPORT swk_status swk_controller_get_links(const swk_controller* controller, swk_link_shape* out,
                                               size_t capacity, size_t* count);
SWK_EXPORT swk_status swk_controller_get_joints(const swk_controller* controller, swk_joint_desc* out,
                                                size_t capacity, size_t* count);

/* ---- worlds and swimmers ---- */
SWK_EXPORT swk_status swk_world_create(swk_world** out);
SWK_EXPORT void swk_world_release(swk_world* world);   /* twice, or NULL: nothing */
/* At most SWK_MAX_SWIMMERS in a world (SWK_CAPACITY beyond). */
SWK_EXPORT swk_status swk_world_add_swimmer(swk_world* world, swk_controller* controller,
                                            const swk_swimmer_desc* desc, swk_id* out_id);
SWK_EXPORT swk_status swk_world_remove_swimmer(swk_world* world, swk_id swimmer);
SWK_EXPORT swk_status swk_world_swimmer_count(const swk_world* world, size_t* out);
/* Ids of all swimmers in the order swk_world_get_roots writes them. */
SWK_EXPORT swk_status swk_world_get_ids(const swk_world* world, swk_id* out, size_t capacity, size_t* count);
SWK_EXPORT swk_status swk_world_set_projection(swk_world* world, int32_t enabled);
/* enabled (the default): root and link read-backs lie between each swimmer's last two control ticks,
 * at the time the steps have reached; 0: they give the last tick. */
SWK_EXPORT swk_status swk_world_set_interpolation(swk_world* world, int32_t enabled);
/* Advances the world by dt in (0, SWK_MAX_STEP_DT] s of game time. Each controller runs at its own control rate,
 * whatever dt is: an accumulator runs as many ticks of 1 / control_rate_hz as the time reached needs
 * (none, one or several; at most SWK_MAX_TICKS_PER_STEP, the rest of a hitch is dropped and counted).
 * A tick: steering, one batched inference per controller, projection, bounds, integration. */
SWK_EXPORT swk_status swk_world_step(swk_world* world, float dt);
/* Level of detail (swk_lod_band). The camera's (x, y) within SWK_POSITION_LIMIT; setting it turns LOD
 * on, from the next step. */
SWK_EXPORT swk_status swk_world_set_camera(swk_world* world, float x, float y);
/* count in [0, SWK_MAX_LOD_BANDS] bands (copied; bands may be NULL when count is 0): distances and
 * divisors each strictly increasing. 0 bands: every swimmer runs every tick. */
SWK_EXPORT swk_status swk_world_set_lod_bands(swk_world* world, const swk_lod_band* bands, size_t count);
SWK_EXPORT swk_status swk_world_get_lod_bands(const swk_world* world, swk_lod_band* out, size_t capacity,
                                              size_t* count);
/* The tick divisor a swimmer runs at now: 1 is every tick. */
SWK_EXPORT swk_status swk_swimmer_get_lod(const swk_world* world, swk_id swimmer, uint32_t* divisor);
SWK_EXPORT swk_status swk_world_get_stats(const swk_world* world, swk_world_stats* out);
SWK_EXPORT swk_status swk_world_get_contact_stats(const swk_world* world, swk_contact_stats* out);
/* Events raised by the last swk_world_step, in order (size query as above). */
SWK_EXPORT swk_status swk_world_get_events(const swk_world* world, swk_event* out, size_t capacity, size_t* count);

/* Controls (the latest call wins; a swimmer in a school is steered by the school instead). speed in
 * [0, SWK_MAX_SPEED] m/s; a controller without SWK_CAP_SPEED ignores it (SWK_STATUS_SPEED_IGNORED).
 * A direction is at least SWK_MIN_DIRECTION_LENGTH long. */
SWK_EXPORT swk_status swk_swimmer_set_direction(swk_world* world, swk_id swimmer, float dir_x, float dir_y,
                                                float speed);
/* Goal and path points within SWK_POSITION_LIMIT. arrival_radius in (0, SWK_MAX_ARRIVAL_RADIUS] m: inside
 * it the swimmer has arrived (SWK_EVENT_ARRIVED) and idles without
 * turning: with SWK_CAP_SPEED it holds with a slow gait, otherwise it glides to rest. It swims again
 * once it drifts beyond twice the radius. */
SWK_EXPORT swk_status swk_swimmer_set_goal(swk_world* world, swk_id swimmer, float x, float y, float speed,
                                           float arrival_radius);
/* xy: point_count (1..SWK_MAX_PATH_POINTS) (x, y) pairs, copied. loop != 0 restarts at the first point after the last; otherwise
 * the last point is a goal with arrival_radius (SWK_EVENT_PATH_FINISHED, then idle). */
SWK_EXPORT swk_status swk_swimmer_set_path(swk_world* world, swk_id swimmer, const float* xy,
                                           size_t point_count, float speed, int32_t loop, float arrival_radius);
/* Obstacle avoidance of a swimmer that is not in a school (schools use their own params): weight in
 * [0, SWK_MAX_AVOID_WEIGHT] (0 turns it off), distance in (SWK_MIN_DISTANCE, SWK_MAX_AVOID_DISTANCE] m. Every swimmer starts with the school defaults' w_avoid and
 * avoid_distance. */
SWK_EXPORT swk_status swk_swimmer_set_avoidance(swk_world* world, swk_id swimmer, float weight, float distance);
/* Its obstacle avoidance by its body (or its root point): see swk_body_steering. A school member keeps
 * its school's setting while it belongs to one. */
SWK_EXPORT swk_status swk_swimmer_set_body_steering(swk_world* world, swk_id swimmer, const swk_body_steering* body);
SWK_EXPORT swk_status swk_swimmer_get_status(const swk_world* world, swk_id swimmer, swk_swimmer_status* out);

/* Read back into caller-owned buffers. Roots and links are interpolated (swk_world_set_interpolation);
 * state and trajectory are the last tick's. */
SWK_EXPORT swk_status swk_swimmer_get_root(const swk_world* world, swk_id swimmer, swk_pose2* out);
SWK_EXPORT swk_status swk_world_get_roots(const swk_world* world, swk_pose2* out, size_t capacity,
                                          size_t* count);
SWK_EXPORT swk_status swk_swimmer_get_links(const swk_world* world, swk_id swimmer, swk_transform2* out,
                                            size_t capacity, size_t* count);
/* Every swimmer's link transforms in one buffer, swimmers in swk_world_get_ids order, each its
 * controller's link_count entries (for engines that upload them to GPU instancing). */
SWK_EXPORT swk_status swk_world_get_links(const swk_world* world, swk_transform2* out, size_t capacity,
                                          size_t* count);
SWK_EXPORT swk_status swk_swimmer_get_state(const swk_world* world, swk_id swimmer, float* out,
                                            size_t capacity, size_t* count);
/* The controller's predicted future trajectory (motion matching; 4 floats per sample, root frame). */
SWK_EXPORT swk_status swk_swimmer_get_trajectory(const swk_world* world, swk_id swimmer, float* out,
                                                 size_t capacity, size_t* count);

/* ---- schools and obstacles ---- */
SWK_EXPORT swk_status swk_school_create(swk_world* world, const swk_school_params* params, swk_id* out_id);
SWK_EXPORT swk_status swk_school_remove(swk_world* world, swk_id school);
SWK_EXPORT swk_status swk_school_set_params(swk_world* world, swk_id school, const swk_school_params* params);
SWK_EXPORT swk_status swk_school_set_body_steering(swk_world* world, swk_id school, const swk_body_steering* body);
SWK_EXPORT swk_status swk_school_set_path_following(swk_world* world, swk_id school,
                                                   const swk_path_following* follow);
SWK_EXPORT swk_status swk_school_add_member(swk_world* world, swk_id school, swk_id swimmer);
SWK_EXPORT swk_status swk_school_remove_member(swk_world* world, swk_id school, swk_id swimmer);
/* Goal and path points within SWK_POSITION_LIMIT, as for single swimmers; a path has 1..SWK_MAX_PATH_POINTS. */
SWK_EXPORT swk_status swk_school_set_goal(swk_world* world, swk_id school, float x, float y);
SWK_EXPORT swk_status swk_school_set_path(swk_world* world, swk_id school, const float* xy, size_t point_count,
                                          int32_t loop);
/* Obstacles steer every swimmer away (school members by their school's params, others by
 * swk_swimmer_set_avoidance): circles (radius > 0), and half-planes {p : dot(n, p) < offset} of solid
 * (n at least SWK_MIN_DIRECTION_LENGTH long, normalised). A world holds at most SWK_MAX_OBSTACLES
 * (SWK_CAPACITY beyond). */
SWK_EXPORT swk_status swk_world_add_circle(swk_world* world, float cx, float cy, float radius, swk_id* out_id);
SWK_EXPORT swk_status swk_world_add_half_plane(swk_world* world, float nx, float ny, float offset,
                                               swk_id* out_id);
SWK_EXPORT swk_status swk_world_remove_obstacle(swk_world* world, swk_id obstacle);

#ifdef __cplusplus
}
#endif
#endif /* SWIMKIT_H */
