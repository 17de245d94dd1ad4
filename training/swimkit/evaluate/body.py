"""Body-realism metrics: what a player sees of a swimmer's body, computed identically on both sides.

Takes a ``Record`` (``swimkit.evaluate.rollout``: link frames, joints, projection flags per step and
swimmer) and the swimmer's ``Body`` (capsules and spine, from its config or a controller file); hands on
JSON-able numbers. Definitions (docs/evaluation.md):

    stroke window   one stroke period 1/f, f the spectral peak of the joint that moves most in the run
                    (1 s when the body does not beat); windows slide by a third of it over the measured
                    steps (after ``scenes.STARTUP_S``)
    sideslip        per window, the angle between the body axis (head minus tail point, averaged over
                    the window) and the direction the body's centre travelled over the window; windows
                    in which the centre moved less than ``STILL_BL`` body lengths are left out
    persistent bend per window, the spine joints' angles summed and averaged over the window
    pose novelty    each pose's distance (joint angles and velocities, scaled by the reference's
                    per-feature spread) to its nearest reference pose, set against the reference's own
                    leave-one-run-out nearest distances (``Novelty``)
    stroke          f, and the amplitude: the largest peak-to-peak excursion of a capsule end about the
                    centre, across the travel direction (2√2 × its standard deviation)
    projection      the share of steps the runtime's feasible-domain projection changed
    limb swing      per joint off the spine (arms, legs, fins), its angle's standard deviation within each
                    stroke window, averaged over the windows: how far the limb rows in a stroke (a limb
                    held still along the body has none, however the trunk beats)
    self crossing   the share of steps in which two links of one body that lie apart at rest intersect
                    (an arm through the tail: the simulator has no self-collision), reported, no target
    school          per frame, member pairs whose capsules intersect; members with a capsule inside an
                    obstacle; members farther than ``LOST_BL`` body lengths from every other for longer
                    than ``LOST_S``; the pace: the members' mean progress along the school's looped path
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Optional, Sequence

import numpy as np
from scipy.spatial import cKDTree

from .scenes import STARTUP_S

if TYPE_CHECKING:   # the metrics read Records; they need not load the runtime to define the stroke measures
    from .rollout import Record

STILL_BL = 0.05        # a window in which the centre moves less than this (body lengths) has no travel direction
LOST_BL, LOST_S = 4.0, 5.0
MIN_BEAT_HZ, MAX_BEAT_HZ = 0.2, 5.0
SPINE_TOLERANCE_M = 1e-6
REST_GAP_M = 1e-4      # capsules closer than this at rest touch there (float32 files round their ends)
FRAMES_PER_CHUNK = 64


@dataclass(frozen=True)
class Body:
    """A swimmer's capsules and its spine (the links from the root along the body's axis)."""
    capsules: np.ndarray   # (links, 5): segment ends p0x, p0y, p1x, p1y and radius, in each link's frame
    spine: tuple[int, ...]         # link indices from the root to the tail
    spine_joints: tuple[int, ...]  # joint indices along the spine
    head: tuple[int, int]          # (link, end 0|1): the head point, the root capsule's front end
    tail: tuple[int, int]          # the tail point: the last spine capsule's end away from its pivot
    self_pairs: tuple[tuple[int, int], ...] = ()   # link pairs that may not intersect (``rest_apart``)

    @staticmethod
    def from_arrays(capsules: np.ndarray, joints: np.ndarray, rest_angles: Optional[np.ndarray] = None) -> "Body":
        """From capsules (links, 5) and joints (joints, 4): parent link, child link, anchor x, anchor y
        (the child's pivot in the parent frame). A child hangs on the spine when its pivot lies on the
        parent's axis (anchor y = 0): limbs and fins hang off it. ``rest_angles`` (per joint): the angle
        of each child's frame at rest, where the capsules do not hold it (a config; controller files
        hold the capsules at rest)."""
        capsules = np.asarray(capsules, np.float64)
        joints = np.asarray(joints, np.float64)
        spine, spine_joints = [0], []
        while True:
            nxt = [j for j, row in enumerate(joints) if int(row[0]) == spine[-1] and abs(row[3]) < SPINE_TOLERANCE_M]
            if not nxt:
                break
            spine_joints.append(nxt[0])
            spine.append(int(joints[nxt[0], 1]))
        head = (0, int(capsules[0, 2] > capsules[0, 0]))
        last = capsules[spine[-1]]
        tail = (spine[-1], int(np.hypot(last[2], last[3]) > np.hypot(last[0], last[1])))
        return Body(capsules, tuple(spine), tuple(spine_joints), head, tail, rest_apart(capsules, joints, rest_angles))

    @staticmethod
    def from_spec(spec: Any) -> "Body":
        """From a ``SwimmerSpec`` (``swimkit.simulate.load_swimmer``)."""
        names = [l.name for l in spec.links]
        caps = np.array([[*l.a, *l.b, l.radius] for l in spec.links])
        joints = np.array([[names.index(j.parent), names.index(j.child), *j.anchor] for j in spec.joints])
        return Body.from_arrays(caps, joints.reshape(-1, 4), np.array([j.rest_angle for j in spec.joints]))

    @property
    def length(self) -> float:
        """Head to tail along the spine at rest, plus the end caps: the body length the metrics scale by."""
        c = self.capsules[list(self.spine)]
        return float(np.hypot(c[:, 2] - c[:, 0], c[:, 3] - c[:, 1]).sum() + c[0, 4] + c[-1, 4])

    def segments(self, links: np.ndarray) -> np.ndarray:
        """World capsule segments (..., links, 2 ends, 2) for link frames (..., links, 3)."""
        x, y, a = links[..., 0], links[..., 1], links[..., 2]
        c, s = np.cos(a), np.sin(a)
        out = []
        for e in (0, 2):
            px, py = self.capsules[:, e], self.capsules[:, e + 1]
            out.append(np.stack([x + c * px - s * py, y + s * px + c * py], -1))
        return np.stack(out, -2)

    def centre(self, seg: np.ndarray) -> np.ndarray:
        """Area-weighted centroid (..., 2) of the capsules: the body's centre at uniform density."""
        r = self.capsules[:, 4]
        w = 2 * r * np.hypot(self.capsules[:, 2] - self.capsules[:, 0], self.capsules[:, 3] - self.capsules[:, 1]) \
            + math.pi * r * r
        mid = seg.mean(-2)
        return (mid * w[:, None]).sum(-2) / w.sum()

    def axis_points(self, seg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return seg[..., self.head[0], self.head[1], :], seg[..., self.tail[0], self.tail[1], :]

    def self_crossing(self, seg: np.ndarray) -> np.ndarray:
        """Whether any of ``self_pairs`` intersect (segment distance below the sum of the radii), per
        frame of world segments (..., links, 2, 2): a limb through the body, which the simulator allows."""
        if not self.self_pairs:
            return np.zeros(seg.shape[:-3], bool)
        i, j = (np.array(k) for k in zip(*self.self_pairs))
        r = self.capsules[:, 4]
        d = segment_distance(seg[..., i, 0, :], seg[..., i, 1, :], seg[..., j, 0, :], seg[..., j, 1, :])
        return np.any(d < r[i] + r[j], axis=-1)

    @property
    def limb_joints(self) -> tuple[int, ...]:
        """Joint indices off the spine (a tree: one joint per link but the root): limbs and fins."""
        return tuple(j for j in range(len(self.capsules) - 1) if j not in self.spine_joints)

    def track(self, links: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The centre (..., 2) and the unit axis, head minus tail (..., 2), for link frames (..., links, 3)."""
        seg = self.segments(links)
        head, tail = self.axis_points(seg)
        axis = head - tail
        return self.centre(seg), axis / np.maximum(np.linalg.norm(axis, axis=-1, keepdims=True), 1e-12)


def rest_frames(joints: np.ndarray, links: int, rest_angles: Optional[np.ndarray] = None) -> np.ndarray:
    """Link frames (links, 3: x, y, angle) of the body at rest, the root at the origin: every joint at
    its rest angle (0 unless ``rest_angles``), a child's frame its parent's moved by the anchor."""
    rest = np.zeros(len(joints)) if rest_angles is None else np.asarray(rest_angles, np.float64)
    frame = np.full((links, 3), np.nan)
    frame[0] = 0.0
    for _ in range(links):                 # joints in any order: a child is placed once its parent is
        for (parent, child, ax, ay), a in zip(joints[:, :4], rest):
            x, y, th = frame[int(parent)]
            if np.isfinite(th):
                c, s = math.cos(th), math.sin(th)
                frame[int(child)] = (x + c * ax - s * ay, y + s * ax + c * ay, th + a)
    return frame


def rest_apart(capsules: np.ndarray, joints: np.ndarray, rest_angles: Optional[np.ndarray] = None
               ) -> tuple[tuple[int, int], ...]:
    """Link pairs (i < j) joined by no joint whose capsules lie apart in the rest pose (every joint at
    its rest angle, 0 unless ``rest_angles``). Pairs that touch at rest (siblings hung from one pivot)
    are left out: only what the body holds apart can cross."""
    n = len(capsules)
    seg = Body(capsules, (0,), (), (0, 0), (0, 0)).segments(rest_frames(joints, n, rest_angles))
    joined = {tuple(sorted((int(p), int(c)))) for p, c in joints[:, :2]}
    r = capsules[:, 4]
    return tuple((i, j) for i in range(n) for j in range(i + 1, n) if (i, j) not in joined
                 and float(segment_distance(seg[i, 0], seg[i, 1], seg[j, 0], seg[j, 1])) > r[i] + r[j] + REST_GAP_M)


# -- strokes ------------------------------------------------------------------------------------------
def stroke_frequency(angles: np.ndarray, dt: float) -> float:
    """Spectral peak (Hz) of the joint angle with the largest spread (angles (T, n)); Hann window,
    parabolic interpolation of the peak; NaN for fewer than 8 steps."""
    if angles.shape[0] < 8:
        return float("nan")
    x = angles[:, int(np.argmax(angles.std(0)))]
    x = (x - x.mean()) * np.hanning(len(x))
    pad = 8 * len(x)
    mag = np.abs(np.fft.rfft(x, pad))
    freqs = np.fft.rfftfreq(pad, dt)
    band = freqs >= 0.1
    k = int(np.flatnonzero(band)[np.argmax(mag[band])])
    if 0 < k < len(mag) - 1:
        a, b, c = np.log(mag[k - 1:k + 2] + 1e-30)
        k = k + 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) != 0 else k
    return float(k * (freqs[1] - freqs[0]))


def stroke_amplitude(ends: np.ndarray, centre: np.ndarray, direction: np.ndarray) -> float:
    """Largest peak-to-peak lateral excursion (m) of a point ``ends`` (T, points, 2) about ``centre``
    (T, 2), across the unit ``direction``: 2√2 × its standard deviation (exact for a sinusoid)."""
    n = np.array([-direction[1], direction[0]])
    lateral = (ends - centre[:, None, :]) @ n
    return float(2.0 * math.sqrt(2.0) * lateral.std(0).max())


def _angle(v: np.ndarray) -> np.ndarray:
    return np.arctan2(v[..., 1], v[..., 0])


def _wrap_deg(a: np.ndarray) -> np.ndarray:
    return np.degrees(np.abs((a + np.pi) % (2 * np.pi) - np.pi))


def _percentiles(x: np.ndarray, prefix: str, qs=(50, 90)) -> dict[str, Optional[float]]:
    return {f"{prefix}_p{q}": (round(float(np.percentile(x, q)), 3) if x.size else None) for q in qs}


def run_windows(rec: Record, body: Body, m: int) -> dict[str, Any]:
    """Stroke windows of member ``m``'s measured steps: sideslip (deg), bend (rad) per window, stroke."""
    dt = rec.dt
    first = min(int(round(STARTUP_S / dt)), int(rec.end[m]) - 8)
    span = slice(max(first, 0), int(rec.end[m]) + 1)
    seg = body.segments(rec.links[span, m])
    centre = body.centre(seg)
    head, tail = body.axis_points(seg)
    joints = rec.joints[span, m]
    f = stroke_frequency(joints, dt)
    beats = np.isfinite(f) and MIN_BEAT_HZ <= f <= MAX_BEAT_HZ
    w = max(2, int(round((1.0 / f if beats else 1.0) / dt)))
    stride = max(1, w // 3)
    axis = head - tail
    axis /= np.maximum(np.linalg.norm(axis, axis=-1, keepdims=True), 1e-12)
    bend_t = joints[:, list(body.spine_joints)].sum(1) if body.spine_joints else np.zeros(len(joints))
    limbs = joints[:, list(body.limb_joints)]
    slips, bends, swings, still = [], [], [], 0
    for s in range(0, len(centre) - w, stride):
        e = s + w
        bends.append(float(bend_t[s:e].mean()))
        swings.append(limbs[s:e].std(0))
        travel = centre[e] - centre[s]
        if np.linalg.norm(travel) < STILL_BL * body.length:
            still += 1
            continue
        mean_axis = axis[s:e].mean(0)
        slips.append(float(_wrap_deg(_angle(mean_axis) - _angle(travel))))
    travel_all = centre[-1] - centre[0]
    direction = travel_all / max(float(np.linalg.norm(travel_all)), 1e-9)
    seconds = (len(centre) - 1) * dt
    return {"sideslip": np.array(slips), "bend": np.array(bends), "still_windows": still,
            "limb_swing": np.mean(swings, 0) if swings else None,
            "stroke_hz": round(f, 3) if beats else None,
            "amplitude_m": round(stroke_amplitude(seg.reshape(len(seg), -1, 2), centre, direction), 4),
            "speed_m_s": round(float(np.linalg.norm(travel_all) / max(seconds, dt)), 4)}


def scene_metrics(rec: Record, body: Body, members: Optional[Sequence[int]] = None) -> dict[str, Any]:
    """Sideslip, bend, stroke and projection over a scene's runs (pooled windows), JSON-able; the
    per-window arrays under ``_windows`` for comparisons (dropped before writing)."""
    members = range(rec.members) if members is None else members
    per = [run_windows(rec, body, m) for m in members]
    slip = np.concatenate([p["sideslip"] for p in per]) if per else np.zeros(0)
    bend = np.concatenate([p["bend"] for p in per]) if per else np.zeros(0)
    first = int(round(STARTUP_S / rec.dt))
    proj = np.concatenate([rec.projected[first:int(rec.end[m]) + 1, m] for m in members])
    crossed = np.concatenate([body.self_crossing(body.segments(rec.links[first:int(rec.end[m]) + 1, m]))
                              for m in members])
    hz = [p["stroke_hz"] for p in per if p["stroke_hz"] is not None]
    swing = [p["limb_swing"] for p in per if p["limb_swing"] is not None]
    out = {**_percentiles(slip, "sideslip_deg"), "sideslip_windows": int(slip.size),
           "still_windows": int(sum(p["still_windows"] for p in per)),
           "bend_rad_median": round(float(np.median(bend)), 3) if bend.size else None,
           **{f"bend_rad_p{q}": (round(float(np.percentile(bend, q)), 3) if bend.size else None) for q in (5, 95)},
           "stroke_hz": round(float(np.median(hz)), 3) if hz else None,
           "amplitude_m": round(float(np.median([p["amplitude_m"] for p in per])), 4),
           "speed_m_s": round(float(np.median([p["speed_m_s"] for p in per])), 4),
           "projection_share": round(float(proj.mean()), 4) if proj.size else 0.0,
           "self_crossing_share": round(float(crossed.mean()), 4) if crossed.size else 0.0}
    if body.limb_joints:   # per limb joint (``Body.limb_joints``), the median over the runs
        out["limb_joints"] = list(body.limb_joints)
        out["limb_swing_rad"] = [round(float(v), 4) for v in np.median(swing, 0)] if swing else None
    out["_windows"] = {"sideslip": slip, "bend": bend}
    return out


# -- pose novelty -------------------------------------------------------------------------------------
def pose_features(rec: Record, members: Optional[Sequence[int]] = None, stride: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(features (P, 2n): joint angles and velocities of the measured steps, run index (P,))."""
    first = int(round(STARTUP_S / rec.dt))
    feats, runs = [], []
    for m in (range(rec.members) if members is None else members):
        span = slice(first, int(rec.end[m]) + 1, stride)
        f = np.concatenate([rec.joints[span, m], rec.joint_velocities[span, m]], 1)
        feats.append(f)
        runs.append(np.full(len(f), m))
    return np.concatenate(feats), np.concatenate(runs)


class Novelty:
    """Nearest-pose distances to a reference set of poses (the dataset, or the teacher's own scene runs),
    in units of the reference's per-feature spread (floored at a tenth of the mean spread, so a joint the
    reference never moved does not blow a wobble up)."""

    def __init__(self, features: np.ndarray, runs: np.ndarray):
        std = features.std(0)
        self.scale = np.maximum(std, 0.1 * float(std.mean()) + 1e-9)
        self.z = features / self.scale
        self.runs = runs
        self.tree = cKDTree(self.z)
        self.reference = self._leave_one_run_out()

    def _leave_one_run_out(self) -> np.ndarray:
        """Each reference pose's distance to the nearest pose of another run."""
        out = np.zeros(len(self.z))
        for r in np.unique(self.runs):
            mine = self.runs == r
            if mine.all():
                return self.tree.query(self.z, k=2)[0][:, 1]   # one run only: nearest other pose
            out[mine] = cKDTree(self.z[~mine]).query(self.z[mine])[0]
        return out

    def distances(self, features: np.ndarray) -> np.ndarray:
        return self.tree.query(features / self.scale)[0]

    def summary(self, features: np.ndarray) -> dict[str, float]:
        d = self.distances(features)
        ref99 = float(np.percentile(self.reference, 99))
        return {"novelty_p50": round(float(np.median(d)), 3), "novelty_p99": round(float(np.percentile(d, 99)), 3),
                "reference_p99": round(ref99, 3),
                "novelty_p99_ratio": round(float(np.percentile(d, 99)) / max(ref99, 1e-9), 3)}


# -- schools ------------------------------------------------------------------------------------------
def segment_distance(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """Shortest distance between segments p0-p1 and q0-q1 (broadcast over leading axes, last axis 2)."""
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, e = (d1 * d1).sum(-1), (d2 * d2).sum(-1)
    b, c, f = (d1 * d2).sum(-1), (d1 * r).sum(-1), (d2 * r).sum(-1)
    denom = a * e - b * b
    s = np.where(denom > 1e-12, np.clip((b * f - c * e) / np.maximum(denom, 1e-12), 0, 1), 0.0)
    t = (b * s + f) / np.maximum(e, 1e-12)
    t_c = np.clip(t, 0, 1)
    s = np.where((t < 0) | (t > 1), np.clip((b * t_c - c) / np.maximum(a, 1e-12), 0, 1), s)
    cp = p0 + d1 * s[..., None]
    cq = q0 + d2 * t_c[..., None]
    return np.linalg.norm(cp - cq, axis=-1)


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip(((p - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-12), 0, 1)
    return np.linalg.norm(p - (a + ab * t[..., None]), axis=-1)


def body_reach(body: Body, seg: np.ndarray) -> float:
    """The farthest any capsule's surface gets from its body's centre in ``seg`` (..., M, links, 2, 2):
    two bodies whose centres are farther apart than twice this cannot touch."""
    centre = body.centre(seg)
    return float(np.linalg.norm(seg - centre[..., None, None, :], axis=-1).max() + body.capsules[:, 4].max())


def crossing_pairs(body: Body, seg: np.ndarray, centre: Optional[np.ndarray] = None,
                   reach: Optional[float] = None) -> np.ndarray:
    """(P, 2) member pairs i < j whose capsules intersect (segment distance below the sum of the radii)
    in one frame's world segments ``seg`` (M, links, 2, 2). Only pairs whose centres lie within twice
    the bodies' reach (``body_reach``) are measured, so a frame costs O(M) and the answer is every pair's."""
    centre = body.centre(seg) if centre is None else centre
    reach = body_reach(body, seg) if reach is None else reach
    near = cKDTree(centre).query_pairs(2.0 * reach, output_type="ndarray")
    if not len(near):
        return np.zeros((0, 2), int)
    r = body.capsules[:, 4]
    a, b = seg[near[:, 0]], seg[near[:, 1]]            # (P, links, 2, 2)
    d = segment_distance(a[:, :, None, 0], a[:, :, None, 1], b[:, None, :, 0], b[:, None, :, 1])
    return near[np.any(d < r[:, None] + r[None, :], axis=(-1, -2))]


def crossing_members(body: Body, links: np.ndarray) -> set[int]:
    """The members (of link frames (M, links, 3) at one moment) whose capsules intersect another's."""
    return {int(m) for m in crossing_pairs(body, body.segments(links)).ravel()}


def school_contacts(rec: Record, body: Body, circles: Sequence[tuple[float, float, float]],
                    half_planes: Sequence[tuple[float, float, float]]) -> dict[str, Any]:
    """Per frame (after the start-up): intersecting member pairs, members inside an obstacle (circles
    (cx, cy, r); half-planes (nx, ny, offset) of solid where n·p < offset), lost members."""
    return frame_contacts(rec.links, rec.dt, body, circles, half_planes)


def frame_contacts(links: np.ndarray, dt: float, body: Body, circles: Sequence[tuple[float, float, float]],
                   half_planes: Sequence[tuple[float, float, float]]) -> dict[str, Any]:
    """``school_contacts`` of link frames (T+1, M, links, 3) ``dt`` seconds apart (every step of a
    Record, or frames sampled from a run)."""
    first = int(round(STARTUP_S / dt))
    seg = body.segments(links[first:])                # (T, M, links, 2, 2)
    r = body.capsules[:, 4]
    T, M = seg.shape[:2]
    centre = body.centre(seg)                         # (T, M, 2)
    reach = body_reach(body, seg)
    pairs = np.array([len(crossing_pairs(body, seg[t], centre[t], reach)) for t in range(T)], int)
    inside = np.zeros((T, M), bool)
    for cx, cy, rad in circles:
        d = point_segment_distance(np.array([cx, cy]), seg[..., 0, :], seg[..., 1, :])
        inside |= np.any(d < rad + r, axis=-1)
    for nx, ny, off in half_planes:
        depth = (seg @ np.array([nx, ny])) - r[:, None]      # (T, M, links, 2)
        inside |= np.any(depth < off, axis=(-1, -2))
    lost = int((lost_from(centre, dt, body.length) >= 0).sum())
    return {"frames": T, "crossing_frames_share": round(float((pairs > 0).mean()), 4),
            "crossing_pairs_per_frame": round(float(pairs.mean()), 3),
            "inside_obstacle_member_frames_share": round(float(inside.mean()), 4),
            "inside_obstacle_frames": int(inside.any(1).sum()), "lost_members": lost}


def lost_from(centre: np.ndarray, dt: float, length: float) -> np.ndarray:
    """Per member of a school's centres (T, M, 2), ``dt`` seconds apart: the first frame of the first
    stretch longer than ``LOST_S`` in which it was farther than ``LOST_BL`` body lengths (``length`` m)
    from every other member, centre to centre; -1 for a member never lost."""
    T, M = centre.shape[:2]
    if M < 2:
        return np.full(M, -1)
    nearest = np.stack([cKDTree(c).query(c, k=2)[0][:, 1] for c in centre])   # (T, M)
    alone = nearest > LOST_BL * length
    need = int(round(LOST_S / dt)) + 1
    if T < need:
        return np.full(M, -1)
    stretch = np.stack([np.convolve(alone[:, m], np.ones(need), "valid") >= need for m in range(M)], 1)
    return np.where(stretch.any(0), stretch.argmax(0), -1)


def path_progress(points: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Arc length (m) walked along the closed polyline ``points`` by a swimmer at ``xy`` (T, 2): a cursor
    on one segment at a time that moves on to the next segment once the swimmer is nearer to it (so a
    cut corner counts, and a swimmer beside the path is not mapped onto a segment it has not reached)."""
    a = points
    b = np.roll(points, -1, axis=0)
    seg = b - a
    seg_len = np.linalg.norm(seg, axis=1)
    start = np.concatenate([[0.0], np.cumsum(seg_len)[:-1]])
    total, n = float(seg_len.sum()), len(points)

    def on(k: int, p: np.ndarray) -> tuple[float, float]:
        u = float(np.clip((p - a[k]) @ seg[k] / seg_len[k] ** 2, 0.0, 1.0))
        return u, float(np.linalg.norm(p - (a[k] + u * seg[k])))

    # The start: the segment nearest the first position.
    k = int(np.argmin([on(j, xy[0])[1] for j in range(n)]))
    laps, out = 0, []
    for p in xy:
        while True:
            u, d = on(k, p)
            un, dn = on((k + 1) % n, p)
            if dn < d or (u >= 1.0 and dn <= d + 1e-9):
                k = (k + 1) % n
                laps += k == 0
                continue
            break
        out.append(laps * total + start[k] + u * seg_len[k])
    return np.array(out)


def school_pace(links: np.ndarray, dt: float, body: Body, path: np.ndarray) -> float:
    """The members' mean progress (m/s) along the looped ``path``: the arc length each body's centre
    walked (``path_progress``) from ``STARTUP_S`` to the last of the link frames (T+1, M, links, 3)."""
    first = int(round(STARTUP_S / dt))
    centre = body.centre(body.segments(links[first:]))   # (T, M, 2)
    walked = [path_progress(path, centre[:, m]) for m in range(centre.shape[1])]
    return float(np.mean([w[-1] - w[0] for w in walked])) / max((centre.shape[0] - 1) * dt, dt)
