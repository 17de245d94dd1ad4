/* swimkit runtime — the one public C header.
 *
 * Runs learned swimming controllers (ONNX, see docs/controller_contract.md) for single swimmers and
 * schools. Rules of the boundary:
 *   - every function returns an swk_status (or a plain value that cannot fail);
 *   - on failure, swk_last_error_message() holds a message for the calling thread until its next call;
 *   - handles are opaque; no C++ exception and no abort crosses this boundary;
 *   - the caller owns every output buffer and says how large it is;
 *   - swimmer, school and obstacle ids are plain integers that become invalid (SWK_NOT_FOUND) once removed.
 * A world is not thread-safe: call it from one thread at a time. Controllers may be shared by worlds.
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

/* Bumped on any change to a signature or struct below. */
#define SWK_API_VERSION 1
/* The controller contract versions this runtime reads: SWK_CONTRACT_VERSION_MIN..SWK_CONTRACT_VERSION
   (docs/controller_contract.md; version 2 defined the gait_policy kind, which stays unsupported). */
#define SWK_CONTRACT_VERSION 2
#define SWK_CONTRACT_VERSION_MIN 1

typedef enum swk_status {
  SWK_OK = 0,
  SWK_INVALID_ARGUMENT = 1, /* null pointer, NaN/Inf, out-of-range value, buffer too small */
  SWK_NOT_FOUND = 2,        /* unknown or removed id, missing metadata key */
  SWK_IO_ERROR = 3,         /* a file could not be read */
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

typedef struct swk_controller_info {
  uint32_t contract_version;
  swk_controller_kind kind;
  uint32_t state_dim, control_dim, recurrent_dim;
  uint32_t link_count, joint_count;
  uint32_t past_samples, future_samples; /* trajectory samples (motion matching) */
  float control_rate_hz;
  float nominal_speed;                   /* m/s the controller was trained around; 0 if unknown */
  int32_t has_domain;                    /* feasible-domain data loaded */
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
  int32_t intra_op_threads;              /* ONNX Runtime intra-op threads; 0 -> 1 */
} swk_controller_options;

typedef struct swk_swimmer_desc {
  swk_pose2 pose;
  const float* initial_state;            /* state_dim floats, or NULL for the domain mean / zeros */
  const float* initial_recurrent;        /* recurrent_dim floats, or NULL for the model's initial value */
} swk_swimmer_desc;

typedef struct swk_school_params {
  float neighbor_radius;                 /* m: alignment and cohesion look this far */
  float separation_radius;               /* m: closer neighbours push apart */
  float avoid_distance;                  /* m: obstacles closer than this push away */
  float speed;                           /* m/s, the members' desired speed */
  float w_separation, w_alignment, w_cohesion, w_goal, w_avoid;
} swk_school_params;

typedef struct swk_world_stats {
  uint64_t steps;
  uint64_t projected_states;             /* states moved by the feasible-domain projection, total */
  uint64_t nonfinite_resets;             /* swimmers whose prediction was NaN/Inf and were reset */
  double last_step_ms, last_inference_ms, last_projection_ms, last_steering_ms;
  double mean_projection_distance;       /* in normalised state units, over projected states */
} swk_world_stats;

/* ---- library ---- */
SWK_EXPORT uint32_t swk_api_version(void);
SWK_EXPORT const char* swk_last_error_message(void);   /* "" when the last call succeeded */
SWK_EXPORT const char* swk_status_string(swk_status status);
SWK_EXPORT swk_status swk_noop(int32_t value);          /* the bare cost of one checked ABI call */
SWK_EXPORT swk_school_params swk_school_params_default(void);

/* ---- controllers ---- */
/* Loads an ONNX controller. When loaded from a path and the model names a domain file
 * (swimkit.domain_file), that file is loaded from the model's folder too. options may be NULL. */
SWK_EXPORT swk_status swk_controller_load_file(const char* path, const swk_controller_options* options,
                                               swk_controller** out);
SWK_EXPORT swk_status swk_controller_load_memory(const void* data, size_t size,
                                                 const swk_controller_options* options, swk_controller** out);
/* Releasing a controller that worlds still use is deferred until the last such world is released.
 * The ONNX Runtime environment lives from the first controller load to the last release; release
 * every controller (and world) before the process exits, so ONNX Runtime shuts down before its own
 * static destructors run. */
SWK_EXPORT void swk_controller_release(swk_controller* controller);
SWK_EXPORT swk_status swk_controller_load_domain_file(swk_controller* controller, const char* path);
SWK_EXPORT swk_status swk_controller_load_domain_memory(swk_controller* controller, const void* data,
                                                        size_t size);
SWK_EXPORT swk_status swk_controller_get_info(const swk_controller* controller, swk_controller_info* out);
/* Copies a metadata value (NUL-terminated) into buffer; *needed gets its size including the NUL.
 * A too-small buffer gives SWK_INVALID_ARGUMENT with *needed set, so callers can size and retry. */
SWK_EXPORT swk_status swk_controller_get_metadata(const swk_controller* controller, const char* key,
                                                  char* buffer, size_t buffer_size, size_t* needed);
SWK_EXPORT swk_status swk_controller_get_links(const swk_controller* controller, swk_link_shape* out,
                                               size_t capacity);
SWK_EXPORT swk_status swk_controller_get_joints(const swk_controller* controller, swk_joint_desc* out,
                                                size_t capacity);

/* ---- worlds and swimmers ---- */
SWK_EXPORT swk_status swk_world_create(swk_world** out);
SWK_EXPORT void swk_world_release(swk_world* world);
SWK_EXPORT swk_status swk_world_add_swimmer(swk_world* world, swk_controller* controller,
                                            const swk_swimmer_desc* desc, uint32_t* out_id);
SWK_EXPORT swk_status swk_world_remove_swimmer(swk_world* world, uint32_t swimmer);
SWK_EXPORT swk_status swk_world_swimmer_count(const swk_world* world, size_t* out);
/* Ids of all swimmers in the order swk_world_get_roots writes them. */
SWK_EXPORT swk_status swk_world_get_ids(const swk_world* world, uint32_t* out, size_t capacity, size_t* count);
SWK_EXPORT swk_status swk_world_set_projection(swk_world* world, int32_t enabled);
/* Advances every swimmer: one batched inference per controller, then projection and integration.
 * dt in (0, 1] s; controllers are trained for dt = 1 / control_rate_hz. */
SWK_EXPORT swk_status swk_world_step(swk_world* world, float dt);
SWK_EXPORT swk_status swk_world_get_stats(const swk_world* world, swk_world_stats* out);

/* Controls (the latest call wins; a swimmer in a school is steered by the school instead). */
SWK_EXPORT swk_status swk_swimmer_set_direction(swk_world* world, uint32_t swimmer, float dir_x, float dir_y,
                                                float speed);
SWK_EXPORT swk_status swk_swimmer_set_goal(swk_world* world, uint32_t swimmer, float x, float y, float speed);
/* xy: point_count (x, y) pairs, copied. loop != 0 restarts at the first point after the last. */
SWK_EXPORT swk_status swk_swimmer_set_path(swk_world* world, uint32_t swimmer, const float* xy,
                                           size_t point_count, float speed, int32_t loop);

/* Read back into caller-owned buffers. */
SWK_EXPORT swk_status swk_swimmer_get_root(const swk_world* world, uint32_t swimmer, swk_pose2* out);
SWK_EXPORT swk_status swk_world_get_roots(const swk_world* world, swk_pose2* out, size_t capacity,
                                          size_t* count);
SWK_EXPORT swk_status swk_swimmer_get_links(const swk_world* world, uint32_t swimmer, swk_transform2* out,
                                            size_t capacity, size_t* count);
SWK_EXPORT swk_status swk_swimmer_get_state(const swk_world* world, uint32_t swimmer, float* out,
                                            size_t capacity, size_t* count);
/* The controller's predicted future trajectory (motion matching; 4 floats per sample, root frame). */
SWK_EXPORT swk_status swk_swimmer_get_trajectory(const swk_world* world, uint32_t swimmer, float* out,
                                                 size_t capacity, size_t* count);

/* ---- schools and obstacles ---- */
SWK_EXPORT swk_status swk_school_create(swk_world* world, const swk_school_params* params, uint32_t* out_id);
SWK_EXPORT swk_status swk_school_remove(swk_world* world, uint32_t school);
SWK_EXPORT swk_status swk_school_set_params(swk_world* world, uint32_t school, const swk_school_params* params);
SWK_EXPORT swk_status swk_school_add_member(swk_world* world, uint32_t school, uint32_t swimmer);
SWK_EXPORT swk_status swk_school_remove_member(swk_world* world, uint32_t school, uint32_t swimmer);
SWK_EXPORT swk_status swk_school_set_goal(swk_world* world, uint32_t school, float x, float y);
SWK_EXPORT swk_status swk_school_set_path(swk_world* world, uint32_t school, const float* xy, size_t point_count,
                                          int32_t loop);
/* Obstacles steer school members away: circles, and half-planes {p : dot(n, p) < offset} of solid. */
SWK_EXPORT swk_status swk_world_add_circle(swk_world* world, float cx, float cy, float radius, uint32_t* out_id);
SWK_EXPORT swk_status swk_world_add_half_plane(swk_world* world, float nx, float ny, float offset,
                                               uint32_t* out_id);
SWK_EXPORT swk_status swk_world_remove_obstacle(swk_world* world, uint32_t obstacle);

#ifdef __cplusplus
}
#endif
#endif /* SWIMKIT_H */
