// Feasible-domain projection: keeps predicted states inside the region the controller was trained on.
// Data format "SWKD" v1: training/swimkit/export/domain.py and docs/controller_contract.md.
#pragma once
#include <cstddef>
#include <vector>

namespace swk {

struct Domain {
  int features = 0, dims = 0, points = 0;
  float radius = 0.f, residual_max = 0.f;
  std::vector<float> mean, scale, inv_scale;  // [features]
  std::vector<float> components;              // [dims][features], orthonormal rows
  std::vector<float> point_data;              // [points][dims], sorted by the first PCA coordinate
};

// Throws Error{SWK_MODEL_ERROR} on a malformed or mismatched file.
void domain_parse(const void* data, size_t size, int state_dim, Domain* out);

// Floats of scratch that domain_project needs.
inline int domain_scratch_size(const Domain& d) { return 2 * d.features + d.dims; }

// Projects x (features floats) in place. *hint is the point found last time for this swimmer: if x is
// still within radius of it, x is inside and nothing is searched (the common case). Otherwise points are
// scanned outward from x's first PCA coordinate (the axis of largest variance, which the points are sorted
// by), stopping at the first point within radius or once that axis alone rules out the rest. Returns the
// distance moved in normalised units (0 when x was inside).
float domain_project(const Domain& d, float* x, int* hint, float* scratch);

}  // namespace swk
