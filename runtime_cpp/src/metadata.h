// The controller contract's metadata, parsed and validated (docs/controller_contract.md).
#pragma once
#include <map>
#include <string>
#include <vector>
#include "swimkit/swimkit.h"

namespace swk {

struct Slice {
  std::string name;
  int offset = 0, size = 0;
};

struct Layout {
  std::vector<Slice> slices;
  int width = 0;
};

// Limits keep a hostile file from asking for absurd allocations.
enum { MAX_WIDTH = 4096, MAX_LINKS = 64, MAX_SAMPLES = 64 };

struct ControllerSpec {
  int contract_version = 0;
  swk_controller_kind kind = SWK_KIND_DIRECT_DISTILLATION;
  float control_rate_hz = 30.f;
  float nominal_speed = 0.f;
  Layout state, control, recurrent;
  std::vector<float> past_times, future_times;  // seconds, past < 0 < future
  std::vector<swk_link_shape> links;
  std::vector<swk_joint_desc> joints;
  std::vector<float> recurrent_init;
  std::string domain_file;
  // Offsets of the named slices the runtime reads or writes (-1 when absent).
  int s_root_velocity = -1, s_root_angular = -1, s_com_velocity = -1, s_joint_angles = -1, s_joint_velocities = -1;
  int c_target = -1, c_past = -1, c_desired = -1;
  int c_speed = -1;                          // desired_speed (contract 3), direct distillation / gait policy
  float speed_low = 0.f, speed_high = 0.f;   // swimkit.speed_range: the requested speed is clamped into it
  float gait_clock_base = 0.f;               // swimkit.gait_clock_base (contract 4, gait policy): share in [0, 1)
};

using MetadataMap = std::map<std::string, std::string>;

// Throws Error{SWK_MODEL_ERROR} with the offending key on any violation.
void spec_parse(const MetadataMap& meta, ControllerSpec* out);

}  // namespace swk
