"""The left-right reflection of a swimmer's body and of the vectors named by ``swimkit.layouts``.

Takes a ``SwimmerSpec`` (and a ``Layout``); hands on, per joint, the joint that is its mirror image
(``joint_mirror``: itself on the midline, its partner on the other side for a limb), and the affine map
of a named vector onto the reflected body's (``observation_mirror``: lateral components and turn rates
negated, joints swapped with their images and negated). A body not drawn symmetric is refused by name.
Shared by the gait stage's mirror loss (``gait.symmetry``), the distillation stage's mirrored windows
and the closed loop's mirrored rollouts, none of which may import another's stage.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from swimkit import layouts as L

_TOL = 1e-9


def joint_mirror(spec: Any) -> list[int]:
    """Per joint of ``spec``: the index of the joint that is its reflection in the root's x axis.
    ValueError naming the first joint, link or limit that does not reflect."""
    root = spec.links[0]
    links = {link.name: link for link in spec.links}

    def reflects(a: tuple[float, float], b: tuple[float, float]) -> bool:
        return abs(a[0] - b[0]) <= _TOL and abs(a[1] + b[1]) <= _TOL

    if not (reflects(root.a, root.a) and reflects(root.b, root.b)):
        raise ValueError(f"{spec.name}: root link {root.name} is not on its own x axis, so the body has no mirror")
    link_image = {root.name: root.name}
    out: list[int] = []
    for i, j in enumerate(spec.joints):       # parent-first (the schema's rule): the parent's image is known
        parent_image = link_image[j.parent]
        match = [k for k, m in enumerate(spec.joints)
                 if m.parent == parent_image and reflects(j.anchor, m.anchor)
                 and abs(j.rest_angle + m.rest_angle) <= _TOL]
        if not match:
            raise ValueError(f"{spec.name}: joint {j.name} has no mirror image (a joint on {parent_image} at "
                             f"anchor ({j.anchor[0]:g}, {-j.anchor[1]:g}) with rest angle {-j.rest_angle:g})")
        m = spec.joints[match[0]]
        if abs(j.lower + m.upper) > _TOL or abs(j.upper + m.lower) > _TOL:
            raise ValueError(f"{spec.name}: joint {j.name}'s limits [{j.lower:g}, {j.upper:g}] do not mirror "
                             f"{m.name}'s [{m.lower:g}, {m.upper:g}]")
        a, b = links[j.child], links[m.child]
        if not (reflects(a.a, b.a) and reflects(a.b, b.b) and abs(a.radius - b.radius) <= _TOL):
            raise ValueError(f"{spec.name}: link {a.name} is not the mirror image of {b.name}")
        link_image[j.child] = m.child
        out.append(match[0])
    return out


def observation_mirror(spec: Any, obs_layout: L.Layout) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(index, scale, shift): the reflection of a vector of ``obs_layout``'s named slices (the gait
    observation, or a controller's state and control): mirrored[i] = shift[i] + scale[i] * x[index[i]]."""
    perm = np.asarray(joint_mirror(spec))
    n = len(perm)
    D = obs_layout.total
    index, scale, shift = np.arange(D), np.ones(D), np.zeros(D)

    def put(name: str, src: np.ndarray, sc: np.ndarray, sh: np.ndarray | None = None) -> None:
        if name not in obs_layout:      # a controller's state has no target, its control no joints
            return
        s = obs_layout[name]
        if s.size != len(src):
            raise ValueError(f"observation slice {name} has {s.size} entries, the mirror expects {len(src)}")
        index[s.start:s.stop] = s.start + src
        scale[s.start:s.stop] = sc
        shift[s.start:s.stop] = 0.0 if sh is None else sh

    xy, flip_y = np.arange(2), np.array([1.0, -1.0])
    handled = {L.ROOT_LINEAR_VELOCITY, L.COM_VELOCITY, L.TARGET_DIRECTION, L.ROOT_ANGULAR_VELOCITY,
               L.JOINT_ANGLES, L.JOINT_VELOCITIES, L.LAST_ACTION, L.DESIRED_SPEED, L.GAIT_CLOCK}
    unknown = [nm for nm in obs_layout.names if nm not in handled]
    if unknown:
        raise ValueError(f"no mirror is defined for observation slices {unknown}")
    for name in (L.ROOT_LINEAR_VELOCITY, L.COM_VELOCITY, L.TARGET_DIRECTION):
        put(name, xy, flip_y)
    put(L.ROOT_ANGULAR_VELOCITY, np.arange(1), -np.ones(1))
    # inverse permutation: mirrored[perm[j]] = -x[j], so mirrored[i] takes x[perm^-1[i]] (perm is an involution)
    inv = np.argsort(perm)
    for name in (L.JOINT_ANGLES, L.JOINT_VELOCITIES):
        put(name, inv, -np.ones(n))
    put(L.LAST_ACTION, inv, -np.ones(n), np.ones(n))
    put(L.GAIT_CLOCK, xy, -np.ones(2))
    return index, scale, shift
