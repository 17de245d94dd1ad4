#include "domain.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "error.h"

namespace swk {

struct DomainHeader {
  char magic[4];
  uint32_t version, features, dims, points;
  float radius, residual_max;
  uint32_t reserved;
};
static_assert(sizeof(DomainHeader) == 32, "SWKD header is 32 bytes");
static_assert(offsetof(DomainHeader, radius) == 20, "SWKD header layout");

void domain_parse(const void* data, size_t size, int state_dim, Domain* out) {
  if (!data || size < sizeof(DomainHeader)) fail(SWK_MODEL_ERROR, "domain data is truncated (no header)");
  DomainHeader h;
  std::memcpy(&h, data, sizeof(h));
  if (std::memcmp(h.magic, "SWKD", 4) != 0) fail(SWK_MODEL_ERROR, "domain data has no SWKD magic");
  if (h.version != 1) fail(SWK_MODEL_ERROR, "domain version " + std::to_string(h.version) + " is not 1");
  if ((int)h.features != state_dim)
    fail(SWK_MODEL_ERROR, "domain has " + std::to_string(h.features) + " features, the state has " +
                              std::to_string(state_dim));
  if (h.dims < 1 || h.dims > h.features || h.points < 1 || h.points > (1u << 20))
    fail(SWK_MODEL_ERROR, "domain dimensions out of range");
  if (!(std::isfinite(h.radius) && h.radius > 0.f && std::isfinite(h.residual_max) && h.residual_max >= 0.f))
    fail(SWK_MODEL_ERROR, "domain radius must be finite and positive");
  const uint64_t floats = 2ull * h.features + (uint64_t)h.dims * h.features + (uint64_t)h.points * h.dims;
  if (size != sizeof(DomainHeader) + floats * 4)
    fail(SWK_MODEL_ERROR, "domain data size " + std::to_string(size) + " does not match its header");
  Domain d;
  d.features = (int)h.features;
  d.dims = (int)h.dims;
  d.points = (int)h.points;
  d.radius = h.radius;
  d.residual_max = h.residual_max;
  const char* p = (const char*)data + sizeof(DomainHeader);
  auto take = [&](std::vector<float>& v, size_t n) {
    v.resize(n);
    std::memcpy(v.data(), p, n * 4);
    p += n * 4;
    for (float f : v)
      if (!std::isfinite(f)) fail(SWK_MODEL_ERROR, "domain data holds NaN/Inf");
  };
  take(d.mean, d.features);
  take(d.scale, d.features);
  take(d.components, (size_t)d.dims * d.features);
  take(d.point_data, (size_t)d.points * d.dims);
  // Sort points by their first coordinate so a search can prune on that axis alone.
  {
    const int P = d.dims;
    std::vector<int> order(d.points);
    for (int i = 0; i < d.points; i++) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return d.point_data[(size_t)a * P] < d.point_data[(size_t)b * P]; });
    std::vector<float> sorted((size_t)d.points * P);
    for (int i = 0; i < d.points; i++)
      std::memcpy(&sorted[(size_t)i * P], &d.point_data[(size_t)order[i] * P], P * sizeof(float));
    d.point_data.swap(sorted);
  }
  d.inv_scale.resize(d.features);
  for (int i = 0; i < d.features; i++) {
    if (!(d.scale[i] > 0.f)) fail(SWK_MODEL_ERROR, "domain scale must be positive");
    d.inv_scale[i] = 1.f / d.scale[i];
  }
  *out = std::move(d);
}

static float dist2(const float* a, const float* b, int n) {
  float s = 0.f;
  for (int i = 0; i < n; i++) {
    float e = a[i] - b[i];
    s += e * e;
  }
  return s;
}

float domain_project(const Domain& d, float* x, int* hint, float* scratch) {
  const int F = d.features, P = d.dims;
  float* z = scratch;          // normalised state
  float* r = scratch + F;      // residual outside the PCA subspace
  float* y = scratch + 2 * F;  // PCA coordinates
  for (int i = 0; i < F; i++) z[i] = (x[i] - d.mean[i]) * d.inv_scale[i];
  for (int k = 0; k < P; k++) {
    const float* c = &d.components[(size_t)k * F];
    float s = 0.f;
    for (int i = 0; i < F; i++) s += c[i] * z[i];
    y[k] = s;
  }
  float rn2 = 0.f;
  for (int i = 0; i < F; i++) {
    float s = z[i];
    for (int k = 0; k < P; k++) s -= d.components[(size_t)k * F + i] * y[k];
    r[i] = s;
    rn2 += s * s;
  }
  const float r2 = d.radius * d.radius;
  int best = (*hint >= 0 && *hint < d.points) ? *hint : 0;
  float best_d2 = dist2(y, &d.point_data[(size_t)best * P], P);
  if (best_d2 > r2) {
    // First point whose first coordinate is >= y[0].
    int lo = 0, hi = d.points;
    while (lo < hi) {
      int mid = (lo + hi) / 2;
      if (d.point_data[(size_t)mid * P] < y[0]) lo = mid + 1;
      else hi = mid;
    }
    int up = lo, down = lo - 1;
    while (best_d2 > r2 && (up < d.points || down >= 0)) {
      bool moved = false;
      if (up < d.points) {
        const float* q = &d.point_data[(size_t)up * P];
        const float gap = q[0] - y[0];
        if (gap * gap < best_d2) {
          float e = dist2(y, q, P);
          if (e < best_d2) { best_d2 = e; best = up; }
          up++;
          moved = true;
        } else {
          up = d.points;  // every later point is at least this far along axis 0
        }
      }
      if (down >= 0 && best_d2 > r2) {
        const float* q = &d.point_data[(size_t)down * P];
        const float gap = y[0] - q[0];
        if (gap * gap < best_d2) {
          float e = dist2(y, q, P);
          if (e < best_d2) { best_d2 = e; best = down; }
          down--;
          moved = true;
        } else {
          down = -1;
        }
      }
      if (!moved && up >= d.points && down < 0) break;
    }
  }
  *hint = best;
  const bool out_pca = best_d2 > r2;
  const bool out_res = rn2 > d.residual_max * d.residual_max;
  if (!out_pca && !out_res) return 0.f;
  // Pull y onto the ball of the nearest sample and shrink the off-subspace residual: the smallest
  // change that puts the state back where the controller has seen data.
  float moved2 = 0.f;
  if (out_pca) {
    const float* q = &d.point_data[(size_t)best * P];
    const float bd = std::sqrt(best_d2), f = d.radius / bd;
    for (int k = 0; k < P; k++) {
      float ny = q[k] + (y[k] - q[k]) * f;
      moved2 += (ny - y[k]) * (ny - y[k]);
      y[k] = ny;
    }
  }
  if (out_res) {
    const float rn = std::sqrt(rn2), f = d.residual_max / rn;
    moved2 += (rn - d.residual_max) * (rn - d.residual_max);
    for (int i = 0; i < F; i++) r[i] *= f;
  }
  for (int i = 0; i < F; i++) {
    float s = r[i];
    for (int k = 0; k < P; k++) s += d.components[(size_t)k * F + i] * y[k];
    x[i] = d.mean[i] + s * d.scale[i];
  }
  return std::sqrt(moved2);
}

}  // namespace swk
