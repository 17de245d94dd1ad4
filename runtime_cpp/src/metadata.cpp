#include "metadata.h"

#include <cmath>
#include <cstdlib>

#include "error.h"

namespace swk {

static std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(sep, start);
    if (end == std::string::npos) end = text.size();
    if (end > start) out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

static float parse_float(const std::string& s, const char* key) {
  char* end = nullptr;
  float v = std::strtof(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v)) fail(SWK_MODEL_ERROR, std::string(key) + ": bad number '" + s + "'");
  return v;
}

static int parse_int(const std::string& s, const char* key, int lo, int hi) {
  char* end = nullptr;
  long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || v < lo || v > hi)
    fail(SWK_MODEL_ERROR, std::string(key) + ": bad integer '" + s + "'");
  return (int)v;
}

static const std::string& require(const MetadataMap& meta, const char* key) {
  auto it = meta.find(key);
  if (it == meta.end()) fail(SWK_MODEL_ERROR, std::string("missing metadata '") + key + "'");
  return it->second;
}

static std::string optional(const MetadataMap& meta, const char* key) {
  auto it = meta.find(key);
  return it == meta.end() ? std::string() : it->second;
}

static Layout parse_layout(const std::string& text, const char* key) {
  Layout l;
  for (const std::string& item : split(text, ';')) {
    std::vector<std::string> f = split(item, ':');
    if (f.size() != 3) fail(SWK_MODEL_ERROR, std::string(key) + ": slice '" + item + "' is not name:offset:size");
    Slice s{f[0], parse_int(f[1], key, 0, MAX_WIDTH), parse_int(f[2], key, 1, MAX_WIDTH)};
    // Slices are contiguous from 0: the width is then unambiguous and nothing is left unfilled.
    if (s.offset != l.width) fail(SWK_MODEL_ERROR, std::string(key) + ": slice '" + s.name + "' is not contiguous");
    for (const Slice& o : l.slices)
      if (o.name == s.name) fail(SWK_MODEL_ERROR, std::string(key) + ": duplicate slice '" + s.name + "'");
    l.width += s.size;
    if (l.width > MAX_WIDTH) fail(SWK_MODEL_ERROR, std::string(key) + ": too wide");
    l.slices.push_back(s);
  }
  return l;
}

static int slice_offset(const Layout& l, const char* name, int size, const char* key, bool required) {
  for (const Slice& s : l.slices) {
    if (s.name != name) continue;
    if (s.size != size)
      fail(SWK_MODEL_ERROR, std::string(key) + ": slice '" + name + "' must have size " + std::to_string(size));
    return s.offset;
  }
  if (required) fail(SWK_MODEL_ERROR, std::string(key) + ": missing slice '" + name + "'");
  return -1;
}

static std::vector<float> parse_floats(const std::string& text, const char* key) {
  std::vector<float> out;
  for (const std::string& s : split(text, ',')) out.push_back(parse_float(s, key));
  if (out.size() > MAX_SAMPLES * 64) fail(SWK_MODEL_ERROR, std::string(key) + ": too many values");
  return out;
}

void spec_parse(const MetadataMap& meta, ControllerSpec* out) {
  ControllerSpec s;
  s.contract_version = parse_int(require(meta, "swimkit.contract_version"), "swimkit.contract_version", 0, 1 << 20);
  if (s.contract_version < SWK_CONTRACT_VERSION_MIN || s.contract_version > SWK_CONTRACT_VERSION)
    fail(SWK_MODEL_ERROR, "contract version " + std::to_string(s.contract_version) + " is not one this runtime reads (" +
                              std::to_string(SWK_CONTRACT_VERSION_MIN) + ".." + std::to_string(SWK_CONTRACT_VERSION) + ")");
  const std::string& kind = require(meta, "swimkit.controller_kind");
  if (kind == "direct_distillation") s.kind = SWK_KIND_DIRECT_DISTILLATION;
  else if (kind == "motion_matching") s.kind = SWK_KIND_MOTION_MATCHING;
  else if (kind == "gait_policy") s.kind = SWK_KIND_GAIT_POLICY;
  else fail(SWK_MODEL_ERROR, "unknown controller kind '" + kind + "'");
  s.control_rate_hz = parse_float(require(meta, "swimkit.control_rate_hz"), "swimkit.control_rate_hz");
  if (!(s.control_rate_hz > 0.f && s.control_rate_hz <= 1000.f)) fail(SWK_MODEL_ERROR, "control rate out of range");
  std::string speed = optional(meta, "swimkit.nominal_speed");
  if (!speed.empty()) s.nominal_speed = parse_float(speed, "swimkit.nominal_speed");

  for (const std::string& item : split(require(meta, "swimkit.links"), ';')) {
    std::vector<std::string> f = split(item, ',');
    if (f.size() != 6) fail(SWK_MODEL_ERROR, "swimkit.links: a link is name,x0,y0,x1,y1,radius");
    swk_link_shape l{parse_float(f[1], "swimkit.links"), parse_float(f[2], "swimkit.links"),
                     parse_float(f[3], "swimkit.links"), parse_float(f[4], "swimkit.links"),
                     parse_float(f[5], "swimkit.links")};
    if (l.radius < 0.f) fail(SWK_MODEL_ERROR, "swimkit.links: negative radius");
    s.links.push_back(l);
    if (s.links.size() > MAX_LINKS) fail(SWK_MODEL_ERROR, "swimkit.links: too many links");
  }
  if (s.links.empty()) fail(SWK_MODEL_ERROR, "swimkit.links: the root link is required");
  const int nlinks = (int)s.links.size();
  for (const std::string& item : split(require(meta, "swimkit.joints"), ';')) {
    std::vector<std::string> f = split(item, ',');
    if (f.size() != 7) fail(SWK_MODEL_ERROR, "swimkit.joints: a joint is name,parent,child,ax,ay,lower,upper");
    swk_joint_desc j{parse_int(f[1], "swimkit.joints", 0, nlinks - 1), parse_int(f[2], "swimkit.joints", 0, nlinks - 1),
                     parse_float(f[3], "swimkit.joints"), parse_float(f[4], "swimkit.joints"),
                     parse_float(f[5], "swimkit.joints"), parse_float(f[6], "swimkit.joints")};
    // Forward kinematics walks joints in order, so a parent must already be placed.
    if (!(j.parent < j.child)) fail(SWK_MODEL_ERROR, "swimkit.joints: parent must precede child");
    if (!(j.lower < j.upper)) fail(SWK_MODEL_ERROR, "swimkit.joints: lower limit must be below upper");
    for (const swk_joint_desc& o : s.joints)
      if (o.child == j.child) fail(SWK_MODEL_ERROR, "swimkit.joints: a link has two parent joints");
    s.joints.push_back(j);
  }
  if ((int)s.joints.size() != nlinks - 1) fail(SWK_MODEL_ERROR, "swimkit.joints: need one joint per non-root link");
  const int n = (int)s.joints.size();

  s.state = parse_layout(require(meta, "swimkit.state_layout"), "swimkit.state_layout");
  s.control = parse_layout(require(meta, "swimkit.control_layout"), "swimkit.control_layout");
  s.recurrent = parse_layout(optional(meta, "swimkit.recurrent_layout"), "swimkit.recurrent_layout");
  if (s.state.width == 0 || s.control.width == 0) fail(SWK_MODEL_ERROR, "state and control must not be empty");
  const char* sk = "swimkit.state_layout";
  s.s_root_velocity = slice_offset(s.state, "root_linear_velocity", 2, sk, true);
  s.s_root_angular = slice_offset(s.state, "root_angular_velocity", 1, sk, true);
  s.s_com_velocity = slice_offset(s.state, "com_velocity", 2, sk, true);
  if (n > 0) {
    s.s_joint_angles = slice_offset(s.state, "joint_angles", n, sk, true);
    s.s_joint_velocities = slice_offset(s.state, "joint_velocities", n, sk, true);
  }
  s.past_times = parse_floats(optional(meta, "swimkit.past_trajectory_times"), "swimkit.past_trajectory_times");
  s.future_times = parse_floats(optional(meta, "swimkit.future_trajectory_times"), "swimkit.future_trajectory_times");
  if (s.past_times.size() > MAX_SAMPLES || s.future_times.size() > MAX_SAMPLES)
    fail(SWK_MODEL_ERROR, "too many trajectory samples");
  for (float t : s.past_times)
    if (!(t < 0.f && t >= -10.f)) fail(SWK_MODEL_ERROR, "past trajectory times must lie in [-10, 0)");
  for (float t : s.future_times)
    if (!(t > 0.f && t <= 10.f)) fail(SWK_MODEL_ERROR, "future trajectory times must lie in (0, 10]");
  const char* ck = "swimkit.control_layout";
  if (s.kind == SWK_KIND_MOTION_MATCHING) {
    if (s.future_times.empty()) fail(SWK_MODEL_ERROR, "motion matching needs future trajectory times");
    s.c_desired = slice_offset(s.control, "desired_trajectory", 4 * (int)s.future_times.size(), ck, true);
    s.c_past = slice_offset(s.control, "past_trajectory", 4 * (int)s.past_times.size(), ck, !s.past_times.empty());
  } else {
    s.c_target = slice_offset(s.control, "target_direction", 2, ck, true);
    s.c_speed = slice_offset(s.control, "desired_speed", 1, ck, false);
  }
  // A desired speed comes with the range it was trained over, and only from contract 3 on.
  const std::string range = optional(meta, "swimkit.speed_range");
  if ((s.c_speed >= 0) != !range.empty())
    fail(SWK_MODEL_ERROR, "swimkit.speed_range: present exactly when the control has 'desired_speed'");
  if (s.c_speed >= 0) {
    if (s.contract_version < 3) fail(SWK_MODEL_ERROR, "swimkit.control_layout: 'desired_speed' needs contract 3");
    std::vector<float> r = parse_floats(range, "swimkit.speed_range");
    if (r.size() != 2 || !(r[0] > 0.f && r[0] <= r[1] && std::isfinite(r[1])))
      fail(SWK_MODEL_ERROR, "swimkit.speed_range: need 'low,high' m/s with 0 < low <= high");
    s.speed_low = r[0];
    s.speed_high = r[1];
  }
  // A gait clock that keeps a share of its beat at any pace: a speed-conditioned gait policy's, from contract 4.
  const std::string base = optional(meta, "swimkit.gait_clock_base");
  if (!base.empty()) {
    const char* bk = "swimkit.gait_clock_base";
    if (s.contract_version < 4) fail(SWK_MODEL_ERROR, std::string(bk) + ": needs contract 4");
    if (s.kind != SWK_KIND_GAIT_POLICY || s.c_speed < 0 || slice_offset(s.control, "gait_clock", 2, ck, false) < 0)
      fail(SWK_MODEL_ERROR, std::string(bk) + ": only a gait policy with 'gait_clock' and 'desired_speed' has one");
    s.gait_clock_base = parse_float(base, bk);
    if (!(s.gait_clock_base >= 0.f && s.gait_clock_base < 1.f)) fail(SWK_MODEL_ERROR, std::string(bk) + ": need a share in [0, 1)");
  }
  s.recurrent_init.assign(s.recurrent.width, 0.f);
  std::string init = optional(meta, "swimkit.recurrent_init");
  if (!init.empty()) {
    std::vector<float> v = parse_floats(init, "swimkit.recurrent_init");
    if ((int)v.size() != s.recurrent.width) fail(SWK_MODEL_ERROR, "swimkit.recurrent_init: wrong length");
    s.recurrent_init = v;
  }
  s.domain_file = optional(meta, "swimkit.domain_file");
  // A domain file name is joined to the model's folder: it must not climb out of it.
  if (s.domain_file.find('/') != std::string::npos || s.domain_file.find('\\') != std::string::npos ||
      s.domain_file == "..")
    fail(SWK_MODEL_ERROR, "swimkit.domain_file must be a plain file name");
  *out = std::move(s);
}

}  // namespace swk
