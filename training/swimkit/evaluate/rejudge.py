"""Body cards judged again under today's targets from the metrics they hold: ``swimkit rejudge-cards CARD...``.

Takes ``swimkit evaluate`` cards (``evaluation.json``, or ``<stem>_evaluation.json`` beside a shipped file)
and hands on the same cards with every scene's ``targets`` and the ``summary`` computed again by
``model.scene_targets`` / ``model.school_targets`` from the card's own ``teacher`` and ``controller``
metrics, and ``rejudged`` recording the date and the targets missed before; one JSON line per card (its
targets missed before and after, and each target whose verdict changed). Nothing runs again: a target
whose rule changed (the bend's reflected range, 2026-12-25) needs no new rollout, and the publishing gate
judges the shipped card this way before it compares a candidate with it (``gates.publish_staged``).
A card is written atomically, and only when a verdict or its summary changed.
"""
from __future__ import annotations

import datetime
import json
from pathlib import Path
from typing import Any, Dict, Iterator, List

from swimkit.files import atomic_write_bytes

from .model import SCHOOL_REFERENCE, school_targets, scene_targets, summarise

# the metrics the targets read (model.scene_targets / school_targets): a card without one cannot be judged
CONTROLLER_METRICS = ("sideslip_deg_p50", "sideslip_deg_p90", "bend_rad_median", "novelty_p99_ratio",
                      "projection_share", "amplitude_m")
TEACHER_METRICS = ("sideslip_deg_p50", "sideslip_deg_p90", "bend_rad_p5", "bend_rad_p95", "amplitude_m")
SCHOOL_METRICS = ("inside_obstacle_frames", "crossing_frames_share")


def _need(metrics: Dict[str, Any], names: tuple, scene: str, side: str) -> None:
    missing = [k for k in names if k not in metrics]
    if missing:
        raise ValueError(f"scene {scene!r}: the {side}'s metrics lack {', '.join(missing)}; evaluate the file again")


def rejudge(card: Dict[str, Any]) -> Dict[str, Any]:
    """A copy of a controller's body ``card`` with its scenes' targets and summary judged again; a teacher's
    card (no targets) comes back as it is."""
    out = json.loads(json.dumps(card))
    scenes = out.get("scenes", {})
    for name, entry in scenes.items():
        if "targets" not in entry:
            continue
        _need(entry.get("controller", {}), CONTROLLER_METRICS, name, "controller")
        if "teacher" in entry:
            _need(entry["teacher"], TEACHER_METRICS, name, "teacher")
            entry["targets"] = scene_targets(entry["controller"], entry["teacher"])
        else:
            ref = entry.get("reference_scene", SCHOOL_REFERENCE)
            if ref not in scenes or "teacher" not in scenes[ref]:
                raise ValueError(f"scene {name!r} is judged against {ref!r}, which the card does not hold")
            _need(scenes[ref]["teacher"], TEACHER_METRICS, ref, "teacher")
            _need(entry["controller"], SCHOOL_METRICS, name, "controller")
            entry["targets"] = school_targets(entry["controller"], scenes[ref]["teacher"])
    if any("targets" in e for e in scenes.values()):
        out["summary"] = summarise(out)
    return out


def changes(before: Dict[str, Any], after: Dict[str, Any]) -> List[str]:
    """``scene: target ✓->✗`` for each verdict that differs between two cards of one file; a target only
    one of them judges reads ``scene: target added ✓`` or ``scene: target removed``."""
    mark = {True: "✓", False: "✗"}
    out = []
    was, now = before.get("scenes", {}), after.get("scenes", {})
    for name in list(now) + [n for n in was if n not in now]:
        old, new = was.get(name, {}).get("targets", {}), now.get(name, {}).get("targets", {})
        for k in list(new) + [k for k in old if k not in new]:
            if k not in old:
                out.append(f"{name}: {k} added {mark[bool(new[k])]}")
            elif k not in new:
                out.append(f"{name}: {k} removed")
            elif old[k] != new[k]:
                out.append(f"{name}: {k} {mark[bool(old[k])]}->{mark[bool(new[k])]}")
    return out


def rejudge_files(paths: List[str]) -> Iterator[Dict[str, Any]]:
    """Rejudges each card file in place (when anything changed); yields its JSON line."""
    for p in paths:
        path = Path(p)
        try:
            card = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as e:
            raise ValueError(f"{path}: not a readable card ({e})") from None
        if "scenes" not in card:
            raise ValueError(f"{path}: not a body card (no 'scenes'; swimkit evaluate writes them)")
        new = rejudge(card)
        flipped = changes(card, new)
        line = {"card": str(path), "targets_missed_before": card.get("summary", {}).get("targets_missed"),
                "targets_missed": new.get("summary", {}).get("targets_missed"), "changed": flipped}
        if flipped or new.get("summary") != card.get("summary"):
            new["rejudged"] = {"date": datetime.date.today().isoformat(),
                               "targets_missed_before": line["targets_missed_before"], "changed": flipped}
            atomic_write_bytes(path, json.dumps(new, indent=1).encode())
        yield line


def add_arguments(p: Any) -> None:
    p.add_argument("cards", nargs="+", help="body cards (models/<swimmer>/<kind>_evaluation.json, evaluation.json)")


def main(a: Any) -> int:
    try:
        for line in rejudge_files(a.cards):
            print(json.dumps(line, ensure_ascii=False), flush=True)
    except ValueError as e:
        raise SystemExit(f"rejudge-cards: {e}") from None
    return 0
