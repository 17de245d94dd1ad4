"""Feasible-domain data: a normalised, PCA-compressed sample of the training states that the runtime
projects predicted states onto (keeps long autoregressive rollouts inside the region the controller
was trained on). Binary sidecar format "SWKD" v1, little-endian (docs/controller_contract.md §Domain):

    offset 0   char[4] magic "SWKD"
           4   u32 version (1)
           8   u32 feature_dim F (= the state width)
          12   u32 pca_dim P (1..F)
          16   u32 point_count N
          20   f32 radius        distance in PCA space within which a state counts as inside
          24   f32 residual_max  largest allowed norm of the part of z outside the PCA subspace
          28   u32 reserved (0)
          32   f32 mean[F], f32 scale[F], f32 components[P][F] (orthonormal rows), f32 points[N][P]
"""
from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

MAGIC = b"SWKD"
VERSION = 1
HEADER = struct.Struct("<4sIIIIffI")
assert HEADER.size == 32


@dataclass
class Domain:
    mean: np.ndarray         # [F]
    scale: np.ndarray        # [F]
    components: np.ndarray   # [P, F]
    points: np.ndarray       # [N, P]
    radius: float
    residual_max: float

    def to_bytes(self) -> bytes:
        f, p, n = self.mean.size, self.components.shape[0], self.points.shape[0]
        head = HEADER.pack(MAGIC, VERSION, f, p, n, float(self.radius), float(self.residual_max), 0)
        body = [a.astype("<f4").tobytes() for a in (self.mean, self.scale, self.components, self.points)]
        return head + b"".join(body)

    def save(self, path: str) -> None:
        with open(path, "wb") as fh:
            fh.write(self.to_bytes())

    @staticmethod
    def from_bytes(data: bytes) -> "Domain":
        magic, version, f, p, n, radius, rmax, _ = HEADER.unpack_from(data, 0)
        if magic != MAGIC or version != VERSION:
            raise ValueError("not a SWKD v1 domain file")
        arr = np.frombuffer(data, dtype="<f4", offset=HEADER.size)
        want = 2 * f + p * f + n * p
        if arr.size != want:
            raise ValueError(f"domain payload has {arr.size} floats, header says {want}")
        mean, scale = arr[:f], arr[f:2 * f]
        comps = arr[2 * f:2 * f + p * f].reshape(p, f)
        pts = arr[2 * f + p * f:].reshape(n, p)
        return Domain(mean.copy(), scale.copy(), comps.copy(), pts.copy(), radius, rmax)

    def project(self, x: np.ndarray) -> np.ndarray:
        """Reference projection (the C++ runtime implements the same maths; tests compare them)."""
        z = (x - self.mean) / self.scale
        y = z @ self.components.T
        resid = z - y @ self.components
        d2 = ((y[:, None, :] - self.points[None]) ** 2).sum(-1)
        nn = self.points[d2.argmin(1)]
        d = np.sqrt(d2.min(1))[:, None]
        y = np.where(d > self.radius, nn + (y - nn) * (self.radius / np.maximum(d, 1e-12)), y)
        rn = np.linalg.norm(resid, axis=1, keepdims=True)
        resid = np.where(rn > self.residual_max, resid * (self.residual_max / np.maximum(rn, 1e-12)), resid)
        return (y @ self.components + resid) * self.scale + self.mean


def build_domain(states: np.ndarray, pca_dim: int = 8, max_points: int = 2048,
                 radius_quantile: float = 0.995, seed: int = 0) -> Domain:
    """Compress a [M, F] sample of training states into a Domain."""
    states = np.asarray(states, dtype=np.float64)
    m, f = states.shape
    pca_dim = int(min(pca_dim, f))
    rng = np.random.default_rng(seed)
    mean = states.mean(0)
    std = states.std(0)
    # A near-constant feature (a locked joint, a lateral velocity the data never exercised) must not turn
    # a controller's harmless 1e-3 wobble into a large normalised distance: floor the scale.
    scale = np.maximum(std, 0.1 * float(std.mean()) + 1e-6)
    z = (states - mean) / scale
    _, _, vt = np.linalg.svd(z - z.mean(0), full_matrices=False)
    comps = vt[:pca_dim]
    y = z @ comps.T
    keep = rng.choice(m, size=min(max_points, m), replace=False)
    pts = y[keep]
    # The radius is set from samples NOT used as points, so it measures how far genuine training
    # states lie from the stored sample, not zero.
    rest = np.setdiff1d(np.arange(m), keep)[:4096]
    if rest.size:
        d = np.sqrt(((y[rest, None, :] - pts[None]) ** 2).sum(-1).min(1))
        radius = float(np.quantile(d, radius_quantile)) + 1e-3
    else:
        radius = 0.1
    resid = np.linalg.norm(z - y @ comps, axis=1)
    residual_max = float(np.quantile(resid, 0.999)) + 0.1
    return Domain(mean.astype(np.float32), scale.astype(np.float32), comps.astype(np.float32),
                  pts.astype(np.float32), radius, residual_max)
