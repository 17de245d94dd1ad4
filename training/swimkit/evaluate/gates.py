"""The publishing gate: whether a candidate controller may replace the shipped one.

Takes the candidate's and the shipped file's body evaluations (``swimkit evaluate`` cards:
``summary.targets_missed``) and their root-path evaluations (the publish card's ``evaluation`` summary:
Fig 4.1 rows, path and goal); hands on (publish?, why). A candidate is published when it meets every
body target; or, while the shipped file misses some, when it misses fewer and is no worse on any
root-path target (``ROOT_PATH``: a count may not drop, unless it still meets its target
(``COUNT_TARGETS``: the controllers issue's 14 of 16 for DD's speed and convergence), a met flag may not be lost, the MM path error
against the search baseline and its largest speed error straight ahead (``mm_speed_error_max``) may not
grow; MM's count is of the directions it converged in on the body,
which asks for its axis within 15° of the goal over the last second as well as its travel, so it is
stricter than the final heading alone). The shipped MM card's summary is computed again from its rows
(``compare.resummarise``), so a count added since it was written is compared too. The two root-path
cards must measure convergence on the same track (``converge_measured_on``; a shipped card from before
it is refreshed by ``swimkit refresh-cards``). The two body cards must be judged on the same targets (``summary.target_set``);
the shipped body cards are judged again under today's rules from the metrics they hold (``rejudge.rejudge``).
With no shipped file of its kind, a candidate is held to the swimmer's shipped file of the other kind
(``OTHER_KIND``): it may miss no more body targets than that one, and must meet its own kind's
``FIRST_FILE`` root-path flags (an MM that leaves the designer path is no game's controller); with neither,
it must meet every body target. Before any of this, a candidate must pass what the shipped-controller
tests ask of every shipped file of its kind (``SHIPPABLE``: an MM follows the designer path to its end in
time, within half a body length, and beats its joints at every paced request), so a published file never
fails ``make test``.
``publish_staged`` applies it to a candidate exported into a staging folder (``publish-dd``, ``publish-mm``).
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Optional, Sequence

from swimkit.files import atomic_write_bytes

from .compare import resummarise
from .model import EvaluateSettings, evaluate_model
from .rejudge import rejudge

ROOT_PATH = {   # kind -> (counts that may not drop, flags that may not be lost, ratios that may not grow)
    "direct_distillation": (("speed_within_10pct", "converge_within_1p2x", "heading_error_below_15deg"),
                            ("long_projection_ok",), ()),
    "motion_matching": (("motion_matching_converged",), ("mm_converges_fastest", "mm_speed_spread_below_policy", "mm_path_within_half_bl",
                             "mm_goal_within_half_bl", "mm_pace_within_15pct", "long_projection_ok"),
                        ("mm_path_error_vs_search", "mm_speed_error_max")),
}


# counts with a target, as a share of the directions: one that drops but still meets it is no loss
# (goldfish's DD with the pose-root tie: 3 body targets missed against 12, converging within 1.2x in 15 of 16
# against 16; docs/results/2026-12-24-root-from-pose.md)
COUNT_TARGETS = {"speed_within_10pct": 14 / 16, "converge_within_1p2x": 14 / 16}


def count_target(name: str, directions: int) -> Optional[int]:
    """The least count of ``directions`` that meets ``name``'s target; None without one."""
    share = COUNT_TARGETS.get(name)
    return None if share is None else math.ceil(share * directions - 1e-9)


OTHER_KIND = {"direct_distillation": "motion_matching", "motion_matching": "direct_distillation"}
SHIPPABLE = {   # kind -> root-path flags every published file must meet (tests/distil/test_shipped_*.py)
    "direct_distillation": (),
    "motion_matching": ("mm_reached_path_end", "mm_path_within_half_bl", "mm_beats_at_every_pace"),
}
FIRST_FILE = {   # kind -> root-path flags a first file of the kind must meet (publish card's evaluation)
    "direct_distillation": ("long_projection_ok",),
    "motion_matching": ("mm_path_within_half_bl", "mm_goal_within_half_bl", "long_projection_ok"),
}


def root_path_losses(kind: str, new: dict[str, Any], shipped: dict[str, Any]) -> list[str]:
    """The root-path targets on which ``new`` (a publish card's ``evaluation`` summary) is worse than
    ``shipped``; a target the shipped card lacks is not compared."""
    counts, flags, ratios = ROOT_PATH[kind]
    out = []
    for k in counts:
        if k in shipped and (new.get(k) or 0) < shipped[k]:
            floor = count_target(k, int(new.get("directions", 16)))
            if floor is not None and (new.get(k) or 0) >= floor:
                continue   # dropped, but still meets its target
            out.append(f"{k} {new.get(k)} < {shipped[k]}")
    for k in flags:
        if shipped.get(k) is True and new.get(k) is not True:
            out.append(f"{k} lost")
    for k in ratios:
        if shipped.get(k) is not None and (new.get(k) is None or new[k] > shipped[k]):
            out.append(f"{k} {new.get(k)} > {shipped[k]:.3g}")
    return out


def decide(kind: str, new_body: dict[str, Any], new_root: dict[str, Any],
           shipped_body: Optional[dict[str, Any]], shipped_root: Optional[dict[str, Any]],
           other_body: Optional[dict[str, Any]] = None) -> tuple[bool, str]:
    """(publish?, why) from the two files' body summaries and root-path summaries (module docstring);
    ``other_body``: the body summary of the swimmer's shipped file of the other kind, read only when
    there is no shipped file of this kind."""
    unshippable = [k for k in SHIPPABLE[kind] if new_root.get(k) is not True]
    if unshippable:
        return False, "fails the shipped-file tests' checks: " + ", ".join(unshippable)
    missed = int(new_body["targets_missed"])
    if missed == 0:
        return True, "meets every body target"
    if shipped_body is None and other_body is None:
        return False, (f"misses {missed} body targets and there is no shipped file's evaluation to improve on "
                       "(a first controller must meet them all)")
    ref, ref_name = ((shipped_body, "the shipped file") if shipped_body is not None
                     else (other_body, f"the shipped {OTHER_KIND[kind]}"))
    if ref.get("target_set") != new_body.get("target_set"):
        return False, (f"{ref_name}'s body card was judged on targets {ref.get('target_set')}, the candidate's on "
                       f"{new_body.get('target_set')}: evaluate the shipped files again first (make evaluate-all)")
    before = int(ref["targets_missed"])
    if shipped_body is None:
        unmet = [k for k in FIRST_FILE[kind] if new_root.get(k) is not True]
        if unmet:
            return False, f"a first {kind} file must meet " + ", ".join(unmet)
        if missed > before:
            return False, f"misses {missed} body targets, {ref_name} {before} (a first file may not miss more)"
        return True, (f"the first {kind} file: misses {missed} body targets, {ref_name} {before}, "
                      "and meets " + ", ".join(FIRST_FILE[kind]))
    ours, theirs = ((r or {}).get("converge_measured_on", "root") for r in (new_root, shipped_root))
    if shipped_root is not None and ours != theirs:
        return False, (f"the shipped card measured convergence on the {theirs}, the candidate's on the {ours}: "
                       "refresh the shipped cards first (swimkit refresh-cards models/<swimmer>)")
    if missed >= before:
        return False, f"misses {missed} body targets, the shipped file {before}"
    losses = root_path_losses(kind, new_root, shipped_root or {})
    if losses:
        return False, f"misses fewer body targets ({missed} < {before}) but is worse on the root path: " + "; ".join(losses)
    return True, f"misses fewer body targets ({missed} < {before}) and is no worse on the root path"


def judged_summary(path: Path) -> Optional[dict[str, Any]]:
    """The summary of the body card at ``path`` judged again under today's targets (``rejudge.rejudge``);
    None without the file; a card that cannot be judged again is refused, naming it."""
    if not path.is_file():
        return None
    try:
        return rejudge(json.loads(path.read_text()))["summary"]
    except (ValueError, KeyError, json.JSONDecodeError) as e:
        raise ValueError(f"{path}: the shipped body card cannot be judged again ({e})") from None


def publish_staged(kind: str, stage: Path, dst: Path, card: dict[str, Any], teacher: str, dataset: str,
                   files: Sequence[str], settings: EvaluateSettings = EvaluateSettings()) -> dict[str, Any]:
    """Judge a candidate exported into ``stage`` (its ``files``: ONNX, sidecar, card, figure) by its body
    (``swimkit evaluate`` beside ``teacher``, novelty against ``dataset``) and by ``decide`` against the
    shipped file in ``dst``; publish means moving the files into ``dst`` with the body card beside them
    (``<kind>_evaluation.json``). The card records the decision (``publish``) either way; a refused
    candidate stays in ``stage``."""
    # the shipped body cards, judged before the minutes of the candidate's evaluation; the other kind's is
    # read only without one of this kind
    shipped_body = dst / f"{kind}_evaluation.json"
    shipped_summary = judged_summary(shipped_body)
    other_summary = judged_summary(dst / f"{OTHER_KIND[kind]}_evaluation.json") if shipped_summary is None else None
    rows = list(evaluate_model(stage / f"{kind}.onnx", stage / "evaluation", teacher=teacher, dataset=dataset,
                               settings=settings))
    body = rows[-1]["summary"]
    shipped_card = dst / f"{kind}.json"
    shipped = json.loads(shipped_card.read_text()) if shipped_card.is_file() else None
    if shipped is None:
        shipped_root = None
    elif kind == "motion_matching" and "evaluation_rows" in shipped:
        shipped_root = resummarise(shipped)
    else:
        shipped_root = shipped.get("evaluation")
    ok, why = decide(kind, body, card.get("evaluation", {}), shipped_summary, shipped_root, other_summary)
    card["publish"] = {"published": ok, "why": why, "body_summary": body, "staged_in": str(stage)}
    atomic_write_bytes(stage / f"{kind}.json", json.dumps(card, indent=1).encode())
    if ok:
        dst.mkdir(parents=True, exist_ok=True)
        for name in files:
            os.replace(stage / name, dst / name)
        atomic_write_bytes(shipped_body, (stage / "evaluation" / "evaluation.json").read_bytes())
    return card
