"""``swimkit evaluate MODEL``: one file judged in every scene a game uses, by its body.

Takes a controller ONNX file (run in the runtime) or a gait-policy checkpoint (the teacher, run in the
fluid) and, for a controller, the teacher it was distilled from (``models/<swimmer>/gait_policy.pt``
beside it unless named); hands on JSON lines (one per scene and side, then the targets, then a
summary), a card (``<out>/evaluation.json``) and film strips (``<out>/<scene>.png``, ``school.gif``).

Every solo scene (``scenes.solo_scenes``) runs on both sides under the same commands; the teacher's runs
are the reference for sideslip and bend; the novelty is measured against a motion dataset of the teacher
(``--dataset``, or one of ``REFERENCE_FRAMES`` frames made by the dataset stage under ``out/evaluate/reference``). The school scene runs in the runtime only. A controller meets a scene's
targets (``TARGETS``) when

    sideslip_median     its median sideslip <= the teacher's + 5°
    sideslip_p90        its 90th percentile <= the teacher's + 10°
    bend                its median persistent bend lies in the teacher's 5-95 % range or in that range
                        reflected (``bend_met``)
    novelty             its poses' 99th-percentile novelty <= 1.5x the reference's own
    projection          the projection changed <= 5 % of its steps
    stroke              its stroke amplitude within 1.5x of the teacher's, either way
    limbs               (a body with joints off its spine) each limb's swing within 1.5x of the
                        teacher's, either way; a limb the teacher holds still (below
                        ``LIMB_STILL_RAD``) may swing at most 1.5x that
    school: the six above against the teacher's ``commands`` scene (the fluid holds no school: steering
            is a sequence of changing commands), and
    school: no_obstacle no member's body inside an obstacle in any frame
    school: crossings   member bodies cross in <= 1 % of frames (the runtime's steering)
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator, Optional

import numpy as np
from tqdm import tqdm

from swimkit import layouts as L
from swimkit.dataset import schema as DS
from swimkit.dataset.generate import DatasetSettings, generate
from swimkit.export import contract as C
from swimkit.files import atomic_write_bytes
from swimkit.gait.teacher import Teacher
from swimkit.runtime import Controller, SwimkitError
from swimkit.runtime import render as school_render
from swimkit.simulate import load_swimmer

from . import filmstrip
from .body import Body, Novelty, pose_features, scene_metrics, school_contacts
from .rollout import Record, controller_scene, school_scene, teacher_scene
from .scenes import SCHOOL_MEMBERS, SCHOOL_SECONDS, Scene, designer_path, solo_scenes

SIDESLIP_MEDIAN_MARGIN_DEG = 5.0
SIDESLIP_P90_MARGIN_DEG = 10.0
NOVELTY_RATIO_MAX = 1.5
PROJECTION_SHARE_MAX = 0.05
CROSSING_FRAMES_MAX = 0.01
STROKE_RATIO_MAX = 1.5   # the stroke's amplitude within this factor of the teacher's, either way
LIMB_STILL_RAD = 0.05    # a limb whose swing in the teacher's strokes is below this is held still
TARGETS = ("sideslip_median", "sideslip_p90", "bend", "novelty", "projection", "stroke", "limbs")
SCHOOL_TARGETS = TARGETS + ("no_obstacle", "crossings")
LIMBED_ONLY = ("limbs",)   # judged only on a body with joints off its spine: a card's target_set leaves them out otherwise
SCHOOL_REFERENCE = "commands"   # the teacher's scene a school member's body is held to: steering is changing commands
STRIP_EVERY_S = {"directions": 2.0, "path": 3.0, "commands": 2.0}   # film-strip interval; 1.5 s otherwise
STRIP_SCHOOL_TIMES_S = (25.0, 50.0, 75.0, 100.0)
STRIP_SPACING_BL = 0.6   # ... or longer, so that outlines lie about this many body lengths apart at the pace
REFERENCE_FRAMES = 20_000
DEFAULT_PACE = 0.3   # m/s asked of a teacher without a speed input, whose commands carry no speed


@dataclass(frozen=True)
class EvaluateSettings:
    grid: int = 80                 # the teacher's fluid
    threads: int = 2
    school_seconds: float = SCHOOL_SECONDS
    school_members: int = SCHOOL_MEMBERS
    scene_seconds: Optional[float] = None   # shorten every solo scene (the test's miniature); None: as defined
    strips: bool = True
    reference_frames: int = REFERENCE_FRAMES   # the reference dataset made when none is named
    reference_root: str = "out/evaluate/reference"
    allow_incomplete: bool = False             # read a named --dataset whose shards are not all there


def strip_interval(scene: str, length_m: float, pace: float, stroke_hz: Optional[float] = None) -> float:
    """Seconds between a film strip's outlines: the scene's (``STRIP_EVERY_S``, else 1.5 s), or for a slow
    swimmer the time it takes to travel ``STRIP_SPACING_BL`` body lengths, so that outlines do not pile up;
    then, given the teacher's stroke frequency, moved to a whole number of strokes and a half, so that
    consecutive outlines show opposite phases of the stroke instead of one pose (no aliasing)."""
    t = max(STRIP_EVERY_S.get(scene, 1.5), STRIP_SPACING_BL * length_m / max(pace, 1e-3))
    if not stroke_hz:
        return t
    return (max(0, round(t * stroke_hz - 0.5)) + 0.5) / stroke_hz


def scene_caption(scene: Scene, pace: float) -> str:
    """A film strip's words for its scene: what was asked."""
    if "factor" in scene.meta:
        return f"straight ahead at {scene.meta['factor']:g} x the pace ({scene.meta['factor'] * pace:.2f} m/s)"
    return {"directions": f"16 directions from rest at {pace:.2f} m/s",
            "commands": "a new direction (and speed) every 0.5-3 s",
            "path": f"the designer path at {pace:.2f} m/s"}.get(scene.name, scene.name)


def is_controller(model: str | Path) -> bool:
    return str(model).endswith(".onnx")


def teacher_of(model: str | Path, teacher: Optional[str]) -> Path:
    """The teacher of a controller: ``teacher`` or ``gait_policy.pt`` beside the file."""
    path = Path(teacher) if teacher else Path(model).parent / "gait_policy.pt"
    if not path.is_file():
        raise FileNotFoundError(f"{model}: no teacher at {path} (name one with --teacher)")
    return path


def _shorten(scenes: list[Scene], seconds: Optional[float]) -> list[Scene]:
    if seconds is None:
        return scenes
    return [Scene(s.name, min(s.seconds, seconds), s.commands, s.runs[:4] if s.runs else (), s.meta) for s in scenes]


class TeacherRuns:
    """A teacher's scene records, run once per (pace, speed input) and shared by every controller."""

    def __init__(self, settings: EvaluateSettings):
        self.settings = settings
        self.cache: dict[tuple, tuple[Teacher, dict[str, Record]]] = {}

    def get(self, path: Path, scenes: list[Scene], progress: Callable[[str], None]) -> tuple[Teacher, dict[str, Record]]:
        key = (str(path.resolve()), tuple((s.name, s.seconds, repr(s.run_commands())) for s in scenes))
        if key not in self.cache:
            teacher = Teacher.load(path)
            records = {}
            for s in scenes:
                progress(f"teacher {s.name}")
                records[s.name] = teacher_scene(teacher, s, grid=self.settings.grid, threads=self.settings.threads)
            self.cache[key] = (teacher, records)
        return self.cache[key]


def reference_dataset(teacher_path: Path, swimmer: str, folder: Path, frames: int, threads: int) -> Path:
    """A motion dataset of the teacher (``swimkit.dataset.generate``, the dataset stage's own sampling)
    in ``folder``, made or finished there (shards resume), for the novelty when none is named."""
    settings = DatasetSettings(swimmer=swimmer, policy=str(teacher_path), frames=frames,
                               shard_frames=max(1, frames // 4))
    generate(settings, folder, threads=threads, progress=False)
    return folder


def reference_novelty(dataset: Path, allow_incomplete: bool = False) -> Novelty:
    """The poses novelty is measured against: a dataset's frames, every other one; each episode a run
    for the reference's own leave-one-run-out distances."""
    ds = DS.load_dataset(dataset, allow_incomplete=allow_incomplete)
    state = ds.frames[DS.STATE]
    S = L.body_state_layout(ds.frames[DS.ACTION].shape[1])
    feats = np.concatenate([S.get(state, L.JOINT_ANGLES), S.get(state, L.JOINT_VELOCITIES)], 1)
    return Novelty(feats[::2], ds.frames[DS.EPISODE][::2])


def limbs_met(ctrl: Optional[list[float]], ref: Optional[list[float]]) -> bool:
    """Each limb's swing (``body.scene_metrics``' ``limb_swing_rad``) against the teacher's: within
    ``STROKE_RATIO_MAX`` either way, or at most that times ``LIMB_STILL_RAD`` where the teacher's is still."""
    if not ctrl or not ref or len(ctrl) != len(ref):
        return False
    return all(c <= STROKE_RATIO_MAX * max(r, LIMB_STILL_RAD) and (r < LIMB_STILL_RAD or c >= r / STROKE_RATIO_MAX)
               for c, r in zip(ctrl, ref))


def bend_met(median: Optional[float], p5: Optional[float], p95: Optional[float]) -> bool:
    """A held bend against the teacher's 5-95 % range [p5, p95] or its reflection [-p95, -p5]: the body and
    the fluid are left-right symmetric, so a teacher's one-sided bend is as valid to the other side
    (goldfish's MM holds -0.167 rad at half the pace, where its teacher's range is [0.066, 0.288];
    docs/results/2026-12-25-bend-reflected.md)."""
    if median is None or p5 is None or p95 is None:
        return False
    return p5 <= median <= p95 or -p95 <= median <= -p5


def scene_targets(ctrl: dict[str, Any], ref: dict[str, Any]) -> dict[str, bool]:
    """The per-scene targets (module docstring) of a controller's metrics against its teacher's; the
    ``LIMBED_ONLY`` ones only where the teacher's body has limbs."""
    def le(a, b):
        return a is not None and b is not None and a <= b
    limbed = {"limbs": limbs_met(ctrl.get("limb_swing_rad"), ref.get("limb_swing_rad"))} if "limb_joints" in ref else {}
    return {
        "sideslip_median": le(ctrl["sideslip_deg_p50"], None if ref["sideslip_deg_p50"] is None
                              else ref["sideslip_deg_p50"] + SIDESLIP_MEDIAN_MARGIN_DEG),
        "sideslip_p90": le(ctrl["sideslip_deg_p90"], None if ref["sideslip_deg_p90"] is None
                           else ref["sideslip_deg_p90"] + SIDESLIP_P90_MARGIN_DEG),
        "bend": bend_met(ctrl["bend_rad_median"], ref["bend_rad_p5"], ref["bend_rad_p95"]),
        "novelty": le(ctrl["novelty_p99_ratio"], NOVELTY_RATIO_MAX),
        "projection": le(ctrl["projection_share"], PROJECTION_SHARE_MAX),
        "stroke": (bool(ctrl.get("amplitude_m")) and bool(ref.get("amplitude_m"))
                   and 1.0 / STROKE_RATIO_MAX <= ctrl["amplitude_m"] / ref["amplitude_m"] <= STROKE_RATIO_MAX),
        **limbed,
    }


def school_targets(mine: dict[str, Any], ref: dict[str, Any]) -> dict[str, bool]:
    """The school scene's targets: ``scene_targets`` of the members' metrics against the teacher's
    ``SCHOOL_REFERENCE`` scene, and the contacts ``mine`` holds (``body.school_contacts``)."""
    return {**scene_targets(mine, ref), "no_obstacle": mine["inside_obstacle_frames"] == 0,
            "crossings": mine["crossing_frames_share"] <= CROSSING_FRAMES_MAX}


def _public(m: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in m.items() if not k.startswith("_")}


def evaluate_model(model: str | Path, out: str | Path, teacher: Optional[str] = None, dataset: Optional[str] = None,
                   settings: EvaluateSettings = EvaluateSettings(), teachers: Optional[TeacherRuns] = None,
                   progress: Optional[Callable[[str], None]] = None) -> Iterator[dict[str, Any]]:
    """Yields the JSON lines of one file's evaluation and writes its card and film strips to ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    teachers = teachers or TeacherRuns(settings)
    say = progress or (lambda _msg: None)
    controller = is_controller(model)
    if controller:
        ctrl = Controller.load(str(model))
        swimmer, kind = ctrl.metadata(C.META_SWIMMER), str(ctrl.info["kind"])
        pace = float(ctrl.info["nominal_speed"]) or DEFAULT_PACE
        try:
            ctrl.metadata(C.META_SPEED_RANGE)
            takes_speed = True
        except KeyError:
            takes_speed = kind == "motion_matching"   # MM is asked its pace through the desired trajectory
        body = Body.from_arrays(ctrl.links(), ctrl.joints()[:, :4])
        policy_path = teacher_of(model, teacher)
    else:
        ctrl, kind, policy_path = None, "gait_policy", Path(model)
        t = Teacher.load(policy_path)
        swimmer = t.swimmer
        pace = float(np.mean(t.speed_range)) if t.speed_range else DEFAULT_PACE
        takes_speed = t.speed_range is not None
        body = Body.from_spec(load_swimmer(swimmer))
    scenes = _shorten(solo_scenes(pace, takes_speed), settings.scene_seconds)
    head = {"model": str(model), "swimmer": swimmer, "kind": kind, "pace_m_s": round(pace, 4)}
    the_teacher, ref_records = teachers.get(policy_path, scenes, say)
    teacher_body = Body.from_spec(load_swimmer(the_teacher.swimmer))
    if controller and len(teacher_body.capsules) != len(body.capsules):
        raise ValueError(f"{model}: {len(body.capsules)} links, but its teacher {policy_path} swims "
                         f"{the_teacher.swimmer} of {len(teacher_body.capsules)}")
    if dataset is None:
        say("reference dataset")
        dataset = str(reference_dataset(policy_path, the_teacher.swimmer, Path(settings.reference_root) /
                                        f"{the_teacher.swimmer}-{DS.file_sha256(policy_path)[:12]}",
                                        settings.reference_frames, settings.threads))
    novelty = reference_novelty(Path(dataset), settings.allow_incomplete)
    rows, card = [], {**head, "teacher": str(policy_path), "dataset": dataset, "scenes": {}}
    for s in scenes:
        ref = scene_metrics(ref_records[s.name], teacher_body)
        ref.update(novelty.summary(pose_features(ref_records[s.name])[0]))
        entry: dict[str, Any] = {"teacher": _public(ref)}
        rows.append({**head, "scene": s.name, "side": "teacher", **_public(ref)})
        panels = [(f"teacher ({policy_path.name}) in the {settings.grid}² fluid", ref_records[s.name])]
        if controller:
            say(f"{kind} {s.name}")
            rec = controller_scene(ctrl, s)
            mine = scene_metrics(rec, body)
            mine.update(novelty.summary(pose_features(rec)[0]))
            met = scene_targets(mine, ref)
            entry.update({"controller": _public(mine), "targets": met})
            rows.append({**head, "scene": s.name, "side": "controller", **_public(mine), "targets": met})
            panels.append((f"{kind.replace('_', ' ')} ({Path(model).name}) in the runtime", rec))
        if settings.strips:
            entry["film_strip"] = filmstrip.scene_strip(
                out / f"{s.name}.png", body, panels, strip_interval(s.name, body.length, pace, ref["stroke_hz"]),
                title=f"{swimmer} {kind.replace('_', ' ')}: {scene_caption(s, pace)}; colour is time, dots are heads",
                path=designer_path() if s.name == "path" else None)
        card["scenes"][s.name] = entry
        yield rows[-1]
    if controller:
        say(f"{kind} school")
        rec, info = school_scene(str(model), settings.school_seconds, settings.school_members)
        k = info["scale"]
        circles = [(x * k, y * k, r * k) for x, y, r in school_render.CIRCLES]
        planes = [(0.0, 1.0, school_render.FLOOR * k), (0.0, -1.0, -school_render.CEILING * k)]
        contacts = school_contacts(rec, body, circles, planes)
        mine = scene_metrics(rec, body)
        mine.update(novelty.summary(pose_features(rec)[0]))
        mine.update(contacts)
        met = school_targets(mine, card["scenes"][SCHOOL_REFERENCE]["teacher"])
        entry = {"controller": _public(mine), "targets": met, "reference_scene": SCHOOL_REFERENCE}
        view = tuple(v * k for v in school_render.VIEW)
        if settings.strips:
            entry["film_strip"] = filmstrip.school_frames(
                out / "school.png", body, rec, [t for t in STRIP_SCHOOL_TIMES_S if t <= settings.school_seconds] or
                [settings.school_seconds], circles, planes, view, title=f"{swimmer} {kind.replace('_', ' ')}: school")
            entry["animation"] = filmstrip.school_animation(out / "school.gif", body, rec, circles, planes, view,
                                                            title=f"{swimmer} {kind.replace('_', ' ')} school")
        card["scenes"]["school"] = entry
        yield {**head, "scene": "school", "side": "controller", **entry["controller"], "targets": met}
        ctrl.close()
    summary = summarise(card)
    card["summary"] = summary
    atomic_write_bytes(out / "evaluation.json", json.dumps(card, indent=1).encode())
    yield {**head, "summary": summary}


def summarise(card: dict[str, Any]) -> dict[str, Any]:
    """Per scene: passed or the targets missed; in all: scenes passed, targets missed."""
    per, missed, judged = {}, 0, set()
    for name, e in card["scenes"].items():
        if "targets" not in e:
            continue
        judged |= set(e["targets"])
        miss = [k for k, ok in e["targets"].items() if not ok]
        per[name] = "pass" if not miss else "miss: " + ", ".join(miss)
        missed += len(miss)
    return {"scenes": per, "scenes_passed": sum(v == "pass" for v in per.values()), "scenes_judged": len(per),
            "targets_missed": missed, "passes": bool(per) and missed == 0,
            "target_set": [k for k in SCHOOL_TARGETS if k not in LIMBED_ONLY or k in judged]}


SCENE_ORDER = ("straight_050", "straight_100", "straight_125", "directions", "commands", "path", "school")


def _fmt(v: Any, f: str = "{:.1f}") -> str:
    return "–" if v is None else f.format(v)


def swing_shares(mine: Optional[list[float]], ref: Optional[list[float]]) -> str:
    """A card table's limb-swing cell: the least and largest share of the teacher's swing over the limbs
    it swings (``LIMB_STILL_RAD`` or more); the teacher's own median swing (rad) without ``ref``."""
    if not mine:
        return "–"
    if not ref:
        return f"{float(np.median(mine)):.2f} rad"
    shares = [c / r for c, r in zip(mine, ref) if r >= LIMB_STILL_RAD]
    return f"{min(shares):.2f}–{max(shares):.2f}×" if shares else "–"


def table_markdown(cards: list[dict[str, Any]]) -> str:
    """The cards of one ``swimkit evaluate`` call as Markdown: pass or the targets missed per file and
    scene, then per scene each file's numbers beside its teacher's."""
    lines = ["# The body evaluation of every file evaluated together", "",
             "`swimkit evaluate` (docs/evaluation.md); for the shipped files: `make evaluate-all`. A scene reads "
             "`pass` or ✗ and the targets missed; a teacher (gait_policy.pt) is the reference and has none.", "",
             "| swimmer | file | " + " | ".join(SCENE_ORDER) + " |", "|" + "---|" * (len(SCENE_ORDER) + 2)]
    for c in cards:
        per = c["summary"]["scenes"]
        cells = [("pass" if per[s] == "pass" else per[s].replace("miss: ", "✗ ")) if s in per else "–"
                 for s in SCENE_ORDER]
        lines.append(f"| {c['swimmer']} | {Path(c['model']).name} | " + " | ".join(cells) + " |")
    lines += ["", "Per scene: sideslip median / p90 (°), bend median (rad) [teacher's 5–95 %], novelty p99 ratio, "
              "projection share, the share of steps the body crosses itself (no target), the limbs' swing as the "
              "least and largest share of the teacher's (a body with limbs or fins); the teacher's own numbers on its row.", ""]
    for s in SCENE_ORDER:
        rows = [(c, c["scenes"][s]) for c in cards if s in c["scenes"]]
        if not rows:
            continue
        lines += [f"### {s}", "", "| swimmer | file | sideslip p50 / p90 | bend [range] | novelty | projection | "
                  "stroke amplitude, m [teacher's] | self crossing | limb swing |" +
                  (" crossing frames | pairs/frame | in obstacle (frames) | lost |" if s == "school" else ""),
                  "|" + "---|" * (9 + (4 if s == "school" else 0))]
        for c, e in rows:
            side = e.get("controller") or e["teacher"]
            ref = e.get("teacher") or (c["scenes"].get(e["reference_scene"], {}).get("teacher", {})
                                       if "reference_scene" in e else {})
            rng = f" [{_fmt(ref.get('bend_rad_p5'), '{:.2f}')}, {_fmt(ref.get('bend_rad_p95'), '{:.2f}')}]" if ref else ""
            amp = f" [{_fmt(ref.get('amplitude_m'), '{:.3f}')}]" if ref and e.get("controller") else ""
            row = (f"| {c['swimmer']} | {Path(c['model']).name} | {_fmt(side['sideslip_deg_p50'])} / "
                   f"{_fmt(side['sideslip_deg_p90'])} | {_fmt(side['bend_rad_median'], '{:.2f}')}{rng} | "
                   f"{_fmt(side['novelty_p99_ratio'], '{:.2f}')} | {_fmt(side['projection_share'], '{:.1%}')} | "
                   f"{_fmt(side.get('amplitude_m'), '{:.3f}')}{amp} | {_fmt(side.get('self_crossing_share'), '{:.1%}')} | "
                   f"{swing_shares(side.get('limb_swing_rad'), ref.get('limb_swing_rad') if e.get('controller') else None)} |")
            if s == "school":
                row += (f" {side['crossing_frames_share']:.0%} | {side['crossing_pairs_per_frame']:.2f} | "
                        f"{side['inside_obstacle_frames']} | {side['lost_members']} |")
            lines.append(row)
        lines.append("")
    return "\n".join(lines)


def run_cli(models: list[str], out: Optional[str], teacher: Optional[str], dataset: Optional[str],
            settings: EvaluateSettings, quiet: bool = False, beside: bool = False,
            table: Optional[str] = None) -> Iterator[dict[str, Any]]:
    """Every file in ``models``, one progress bar; ``out`` holds a folder per file (default
    ``out/evaluate/<swimmer>/<file stem>``); ``beside``: each card also as ``<stem>_evaluation.json``
    beside its file; ``table``: the Markdown table of them all (``table_markdown``) written there."""
    teachers = TeacherRuns(settings)
    cards: list[dict[str, Any]] = []
    with tqdm(total=len(models), desc="evaluate", unit="model", disable=quiet) as bar:
        for m in models:
            folder = Path(out) / Path(m).parent.name / Path(m).stem if out else \
                Path("out/evaluate") / Path(m).parent.name / Path(m).stem
            yield from evaluate_model(m, folder, teacher=teacher, dataset=dataset, settings=settings,
                                      teachers=teachers, progress=lambda s, m=m: bar.set_postfix_str(f"{Path(m).parent.name}: {s}"))
            card = json.loads((folder / "evaluation.json").read_text())
            cards.append(card)
            if beside:
                atomic_write_bytes(Path(m).with_name(f"{Path(m).stem}_evaluation.json"), json.dumps(card, indent=1).encode())
            bar.update(1)
    if table:
        atomic_write_bytes(Path(table), table_markdown(cards).encode())


def card_beside(model: str | Path) -> Optional[dict[str, Any]]:
    """The body card ``--beside`` wrote next to a file (``<stem>_evaluation.json``), or None."""
    path = Path(model).with_name(f"{Path(model).stem}_evaluation.json")
    return json.loads(path.read_text()) if path.is_file() else None


def best_scoring(models: list[str]) -> str:
    """Of ``models``, the one whose card beside it misses the fewest targets (the first on a tie; a file
    without a card counts as missing every target)."""
    def missed(m: str) -> float:
        card = card_beside(m)
        return math.inf if card is None else card["summary"]["targets_missed"]
    return min(models, key=missed)


def best_main(a: Any) -> int:
    print(best_scoring(a.models))
    return 0


def add_arguments(p: Any) -> None:
    p.add_argument("models", nargs="+", help="controller .onnx files and/or gait-policy .pt files")
    p.add_argument("--out", default=None, help="folder for the cards and film strips (default out/evaluate), "
                                               "one subfolder <swimmer>/<file stem> per file")
    p.add_argument("--teacher", default=None, help="the controllers' gait policy (default gait_policy.pt beside each)")
    p.add_argument("--dataset", default=None, help="motion dataset the novelty is measured against (default: one "
                                                   f"of {REFERENCE_FRAMES} frames of the teacher, made once under "
                                                   "out/evaluate/reference/<swimmer>)")
    p.add_argument("--reference-frames", type=int, default=REFERENCE_FRAMES)
    p.add_argument("--allow-incomplete", action="store_true", help="read a --dataset whose shards are not all made")
    p.add_argument("--grid", type=int, default=80)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--scene-seconds", type=float, default=None, help="shorten every solo scene (a quick look)")
    p.add_argument("--school-seconds", type=float, default=SCHOOL_SECONDS)
    p.add_argument("--school-members", type=int, default=SCHOOL_MEMBERS)
    p.add_argument("--no-strips", action="store_true", help="no film strips or animation")
    p.add_argument("--beside", action="store_true", help="also write each card beside its file "
                                                         "(<stem>_evaluation.json: the shipped cards)")
    p.add_argument("--table", default=None, help="write the Markdown table of every file evaluated here")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def main(a: Any) -> int:
    settings = EvaluateSettings(grid=a.grid, threads=a.threads, school_seconds=a.school_seconds,
                                school_members=a.school_members, scene_seconds=a.scene_seconds, strips=not a.no_strips,
                                reference_frames=a.reference_frames, allow_incomplete=a.allow_incomplete)
    for m in a.models:
        if not Path(m).is_file():
            raise SystemExit(f"evaluate: {m}: no such file")
    try:
        for row in run_cli(a.models, a.out, a.teacher, a.dataset, settings, quiet=a.quiet, beside=a.beside,
                           table=a.table):
            print(json.dumps(row), flush=True)
    except (FileNotFoundError, ValueError, DS.DatasetError, SwimkitError) as e:   # TeacherError is a ValueError
        raise SystemExit(f"evaluate: {e}") from None
    return 0
