"""Shipped controller cards measured again under today's definitions: ``swimkit refresh-cards models/<swimmer>``.

Takes one swimmer's models folder (``direct_distillation.{onnx,json}``, ``motion_matching.{onnx,json}``,
its gait policies) and hands on the same cards with ``evaluation`` and ``evaluation_rows`` measured again
(``controller.CONVERGE_ON``: convergence of the body, not of the root) and their figures redrawn. The
rest of a card (dataset, training, the publish decision) stays; ``refreshed`` records the date, the
definition it replaced and the teacher used. Nothing is retrained and no controller changes, so the
publishing gate can compare a candidate with the shipped file under one definition.

    DD card   ``controller.evaluate`` beside the teacher: the policy in the folder whose sha256 is the
              card's ``dataset.policy_sha256`` (an error names the card when none is)
    MM card   ``compare.evaluate_controllers`` with the gait policy's rows from the refreshed DD card and
              the search baseline's rows kept from the card: the search plays recorded frames and has no
              body, so none of its numbers change, and no dataset is needed. ``refreshed.same_teacher``
              says whether the card's old policy rows were the old DD card's (the same teacher then)

A card already measured under ``CONVERGE_ON`` is left alone unless ``force``. Each card is written
atomically once its evaluation is done, so a killed refresh leaves every card whole.
"""
from __future__ import annotations

import datetime
import hashlib
import json
from pathlib import Path
from typing import Any, Dict, Iterator, List, Optional

from swimkit.files import atomic_write_bytes

from .compare import evaluate_controllers, figure_controllers
from .controller import CONVERGE_ON, evaluate, figure

DD, MM = "direct_distillation", "motion_matching"


def measured_on(card: Dict[str, Any]) -> str:
    """What a card's direction rows were measured on: ``CONVERGE_ON``, or "root" for a card before it."""
    return card.get("evaluation", {}).get("converge_measured_on", "root")


def teacher_of(folder: Path, card_path: Path, card: Dict[str, Any]) -> Path:
    """The gait policy in ``folder`` whose sha256 is the DD card's ``dataset.policy_sha256``."""
    want = card.get("dataset", {}).get("policy_sha256")
    for pt in sorted(folder.glob("gait_policy*.pt")):
        if hashlib.sha256(pt.read_bytes()).hexdigest() == want:
            return pt
    raise ValueError(f"{card_path}: no gait policy in {folder} has its teacher's sha256 {want}")


def _policy_rows(card: Dict[str, Any]) -> List[tuple]:
    """The gait policy's direction rows at the cruise request, as comparable tuples."""
    rows = [r for r in card.get("evaluation_rows", []) if r.get("row") == "direction"
            and r.get("controller") == "gait_policy" and r.get("speed_name") in (None, "cruise")]
    return [(r["direction_deg"], round(r["speed_mean"], 6), r["converge_s"]) for r in rows]


def _stamp(card: Dict[str, Any], rows: List[Dict[str, Any]], teacher: str, **more: Any) -> Dict[str, Any]:
    card["refreshed"] = {"date": datetime.date.today().isoformat(), "replaced": measured_on(card),
                         "converge_measured_on": CONVERGE_ON, "teacher": teacher, **more}
    card["evaluation"], card["evaluation_rows"] = rows[-1], rows[:-1]
    return card


def refresh_cards(folder: str | Path, grid: int = 80, long_frames: int = 10_000, threads: int = 2,
                  force: bool = False, directions: int = 16, seconds: float = 10.0) -> Iterator[Dict[str, Any]]:
    """Refresh the DD card, then the MM card, of ``folder``; yields one JSON-able line per card. The
    evaluation's size (``grid``, ``directions``, ``seconds``, ``long_frames``) is the cards' by default."""
    folder = Path(folder)
    dd_json, mm_json = folder / f"{DD}.json", folder / f"{MM}.json"
    if not dd_json.is_file():
        raise FileNotFoundError(f"{dd_json}: no DD card (the MM card's teacher rows come from it)")
    dd = json.loads(dd_json.read_text())
    old_dd_rows = _policy_rows(dd)
    teacher = teacher_of(folder, dd_json, dd)
    if force or measured_on(dd) != CONVERGE_ON:
        rows, tracks = evaluate(str(folder / f"{DD}.onnx"), str(teacher), directions=directions, seconds=seconds,
                                grid=grid, long_frames=long_frames, threads=threads)
        figure(rows, tracks, str(folder / f"{DD}_eval.png"),
               title=f"{folder.name}: gait policy (fluid) vs direct distillation (runtime)")
        atomic_write_bytes(dd_json, json.dumps(_stamp(dd, rows, str(teacher)), indent=1).encode())
        yield {"card": str(dd_json), "refreshed": True, **_headline(rows[-1])}
    else:
        yield {"card": str(dd_json), "refreshed": False, "why": f"already measured on the {CONVERGE_ON}"}
    if not mm_json.is_file():
        return
    mm = json.loads(mm_json.read_text())
    if not force and measured_on(mm) == CONVERGE_ON:
        yield {"card": str(mm_json), "refreshed": False, "why": f"already measured on the {CONVERGE_ON}"}
        return
    same = _policy_rows(mm) == old_dd_rows
    search = [r for r in mm.get("evaluation_rows", []) if r.get("controller") == "search_mm"]
    rows, paths = evaluate_controllers(str(folder / f"{MM}.onnx"), dd=str(folder / f"{DD}.onnx"),
                                       policy_rows=str(dd_json), policy_sha256=dd["dataset"]["policy_sha256"],
                                       search_rows=search, directions=directions, seconds=seconds, grid=grid,
                                       long_frames=long_frames, threads=threads)
    figure_controllers(rows, paths, str(folder / f"{MM}_eval.png"),
                       title=f"{folder.name}: gait policy (fluid), DD and MM (runtime), search-based MM (card)")
    atomic_write_bytes(mm_json, json.dumps(_stamp(mm, rows, str(teacher), same_teacher=same), indent=1).encode())
    yield {"card": str(mm_json), "refreshed": True, "same_teacher": same, **_headline(rows[-1])}


def _headline(summary: Dict[str, Any]) -> Dict[str, Any]:
    keys = [k for k in summary if "converge" in k or k in ("speed_within_10pct", "mm_speed_spread_below_policy")]
    return {k: summary[k] for k in keys}


def main(a: Any) -> Optional[int]:
    try:
        for folder in a.folders:
            for line in refresh_cards(folder, grid=a.grid, long_frames=a.long_frames, threads=a.threads,
                                      force=a.force):
                print(json.dumps(line), flush=True)
    except (ValueError, FileNotFoundError) as e:
        raise SystemExit(f"refresh-cards: {e}")
    return 0


def add_arguments(p: Any) -> None:
    p.add_argument("folders", nargs="+", help="models/<swimmer> folders")
    p.add_argument("--grid", type=int, default=80)
    p.add_argument("--long-frames", type=int, default=10_000)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--force", action="store_true", help="refresh cards already measured under today's definition")
