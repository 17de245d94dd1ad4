"""Publish a run's gait policy under ``models/<swimmer>/`` (``swimkit gait-publish``).

Takes a ``RunConfig`` (``train_and_publish``: trains it, resuming its run folder after a crash) or a
finished run folder (``publish``, which reads the folder's recorded config.json); hands on::

    gait_policy.pt      policy-only checkpoint (weights, normaliser, action map, run config)
    gait_policy.onnx    deterministic policy, opset 9, checked against PyTorch with onnxruntime
    gait_policy.json    the whole run config, the command that retrains it (or, for a weight average of
                        two policies, ``averaged_from`` and the command that averages them), budget,
                        wall time, final reward, mean speed to target
    targets8.png        trajectories toward 8 target directions
    learning_curve.png  from the run's progress.csv (an average has none)
    rollout.mp4 / .png  one unaided episode over the vorticity field (grid fluid), target drawn

``publish_if_better`` (``gait-publish --from-run RUN --if-better``) first judges the run's policy and
the shipped one with the fluid evaluation (``assess``: targets met, then the cruise worst/best ratio)
and publishes only a better one that keeps the shipped policy's course at cruise, from rest and from a steady
start (``course_lost``), and that scores at least as well as the shipped one on a held-out direction set
(``held_out_settings``: a candidate picked among many on the 16 directions can fit those 16); or
the run's, whatever the scores, when the shipped policy was trained on a body the swimmer's config no
longer describes (its ``gait_policy.onnx`` geometry differs; one with other joints cannot be run on the
new body, and its published score stands in for the record). It adds::

    gait_eval.json      the evaluation: per start x speed (the speed table) and the targets met, and the
                        held-out directions' scores
    gait_eval.md        the same as a Markdown speed table, then per-direction tables of its episodes
    targets16.png       16-direction trajectories and speed per direction at three speeds
    targets4.mp4 / .png toward 4 targets over the vorticity (replaces rollout.mp4)

``card_tables_add`` (``swimkit gait-card``) writes an older card's gait_eval.md again with those tables, from
an evaluation whose summaries are the card's.
"""
from __future__ import annotations

import json
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any, Callable

import torch

from swimkit.gait.config import RunConfig, read_config
from swimkit.gait.export import FrozenPolicy, export_onnx
from swimkit.gait.plots import learning_curve
from swimkit.gait.train import atomic_torch_save, load_checkpoint, train
from swimkit.simulate import load_swimmer

from .assess import (AssessSettings, assess_run, body_mismatch, course_lost, evaluation_rows, score,
                     speed_table_markdown, targets_met)
from .gait_rollouts import eval_returns, rollout_video, target_rollouts, targets8_figure


def train_and_publish(rc: RunConfig, models: Path, video: bool = True,
                      log: Callable[[str], None] = print) -> dict[str, Any]:
    """Train ``rc`` into ``rc.out`` (a run folder already there resumes when its recorded config is
    this one, and is refused otherwise) and publish it."""
    train(rc, resume=True, progress=False, log=log)
    return publish(Path(rc.out), models, video=video)


def publish(run: Path, models: Path, video: bool = True) -> dict[str, Any]:
    """Publish the finished run in ``run`` under ``models/<swimmer>/``; returns gait_policy.json's dict."""
    rc = read_config(run).to_dict()
    state = load_checkpoint(run / "checkpoint.pt")
    ls = state["learner"]
    sw = rc["swimmer"]
    dst = models / sw
    dst.mkdir(parents=True, exist_ok=True)
    small = {"run_config": rc, "learner": {k: ls[k] for k in ("config", "model", "obs_rms", "action_map",
                                                               "global_step", "wall_s")}}
    atomic_torch_save(small, dst / "gait_policy.pt")
    pol = FrozenPolicy.load(dst / "gait_policy.pt")
    onnx_res = export_onnx(pol, dst / "gait_policy.onnx", rc)
    ro = target_rollouts(pol.act, rc, steps=256)
    targets8_figure(ro, dst / "targets8.png", title=f"{sw} gait policy ({rc['hydro']} hydrodynamics)")
    averaged = state.get("averaged_from")  # studies/gait/average_policies.py: no training of its own
    if (run / "progress.csv").is_file():
        learning_curve(run / "progress.csv", dst / "learning_curve.png", title=f"{sw} ({rc['hydro']})")
    else:  # the shipped curve was another policy's
        (dst / "learning_curve.png").unlink(missing_ok=True)
    ev = eval_returns(pol.act, rc, episodes=16)
    clip: dict[str, Any] = {}
    if video:
        try:
            clip = rollout_video(pol, rc, dst / "rollout.mp4")
        except Exception as e:  # noqa: BLE001 - the policy and its numbers stay useful without the video
            clip = {"video_error": f"{type(e).__name__}: {e}"}
    summ = json.loads((run / "summary.json").read_text()) if (run / "summary.json").exists() else {}
    info = {
        "swimmer": sw, "command": average_command(averaged, run) if averaged else
        f"swimkit train-gait --config {dst / 'gait_policy.json'}",
        "hydro": rc["hydro"], "grid": rc["grid"],
        "env_steps": int(ls["global_step"]), "wall_s": round(float(ls["wall_s"]), 1),
        "final_training_return_last10": summ.get("mean_episode_return"),
        "curriculum_stage": summ.get("curriculum_stage"), "v_eps_final": summ.get("v_eps"),
        "eval_unaided": ev,
        "mean_speed_toward_target_8dirs_m_s": round(float(ro["speed_toward_target"].mean()), 4),
        "min_speed_toward_target_8dirs_m_s": round(float(ro["speed_toward_target"].min()), 4),
        "speed_toward_target_per_direction_m_s": [round(float(x), 4) for x in ro["speed_toward_target"]],
        "swimmer_length_m": round(float(load_swimmer(sw).total_length), 4),
        "onnx": {"opset": onnx_res["opset"], "max_abs_diff_vs_torch": onnx_res["max_abs_diff"]},
        "rollout_video": clip,
        "run_config": rc,
        "torch_version": torch.__version__,
    }
    if averaged:
        info["averaged_from"] = averaged
    (dst / "gait_policy.json").write_text(json.dumps(info, indent=2, default=str) + "\n")
    return info


def average_command(averaged: dict[str, Any], run: Path) -> str:
    """The command that made an averaged policy (``averaged_from``, recorded by average_policies.py)."""
    return (f"studies/gait/average_policies.py {averaged['a']} {averaged['b']} --weight {averaged['weight_b']} "
            f"--out {run}")


def _assessment(policy: Path, out: Path, swimmer: str, st: AssessSettings, video: bool,
                log: Callable[[str], None]) -> dict:
    """``out/assess.json`` when it judged exactly this file with these settings, else a new evaluation."""
    import hashlib
    rec = out / "assess.json"
    sha = hashlib.sha256(policy.read_bytes()).hexdigest()
    res = json.loads(rec.read_text()) if rec.is_file() else {}
    same = res.get("policy_sha256") == sha and res.get("verdict", {}).get("settings") == asdict(st)
    if not same or (video and not (out / "targets4.mp4").is_file()):
        for _ in assess_run(policy, st, out_dir=out, video=video, log=log):
            pass
        res = json.loads(rec.read_text())
    # judged with the current rules, whatever version of them wrote the file
    v = res["verdict"]
    v["targets"] = targets_met(res["summary"], v, swimmer)
    v["score"] = list(score(v["targets"], res["summary"]))
    return res


def held_out_settings(st: AssessSettings) -> AssessSettings:
    """The held-out check's settings: ``st`` with one direction fewer. Goals 360°/(n − 1) apart share
    only 0° with the n directions 360°/n apart (n and n − 1 have no common factor), so 15 directions
    24° apart test 14 goals that no candidate was picked on."""
    return replace(st, directions=max(1, st.directions - 1))


def shipped_body_change(dst: Path, swimmer: str) -> str | None:
    """Why the policy shipped in ``dst`` was trained on another body than ``swimmer``'s config describes
    (its exported joints or links differ), or None when they match or nothing is exported to tell."""
    import onnx

    from swimkit.export import contract as C

    path = dst / "gait_policy.onnx"
    if not path.is_file():
        return None
    meta = {p.key: p.value for p in onnx.load(str(path)).metadata_props}
    geometry = C.geometry_from_spec(load_swimmer(swimmer))
    for key, now in ((C.META_JOINTS, C.joints_format(geometry.joints)), (C.META_LINKS, C.links_format(geometry.links))):
        if meta.get(key) != now:
            return f"{path}: its {key} differ from configs/swimmers/{swimmer}.yaml's (the body was redrawn)"
    return None


def fits_body(policy: Path, swimmer: str) -> bool:
    """Whether ``policy`` moves as many joints as ``swimmer``'s config has: one trained on a body with other
    joints (an added spine) cannot even be run on it, so only its recorded evaluation can be shown."""
    return body_mismatch(FrozenPolicy.load(policy), swimmer, policy) is None


def publish_if_better(run: Path, models: Path, st: AssessSettings = AssessSettings(), video: bool = True,
                      log: Callable[[str], None] = print) -> dict[str, Any]:
    """Publish ``run`` only if the fluid evaluation rates it above the shipped policy of its swimmer."""
    import shutil

    rc = read_config(run)
    dst = models / rc.swimmer
    new = _assessment(run / "checkpoint.pt", run, rc.swimmer, st, video, log)
    shipped = dst / "gait_policy.pt"
    old, recorded = None, False
    changed = shipped_body_change(dst, rc.swimmer) if shipped.is_file() else None
    if shipped.is_file() and (not changed or fits_body(shipped, rc.swimmer)):
        eval_dir = run / "shipped_eval"
        eval_dir.mkdir(exist_ok=True)
        old = _assessment(shipped, eval_dir, rc.swimmer, st, False, log)
    elif changed and (dst / "gait_eval.json").is_file():    # for the record: as it scored on its own body
        old, recorded = json.loads((dst / "gait_eval.json").read_text()), True
    result = {"swimmer": rc.swimmer, "run": str(run), "score_new": new["verdict"]["score"],
              "targets_new": new["verdict"]["targets"],
              "score_shipped": old["verdict"]["score"] if old else None,
              "targets_shipped": old["verdict"]["targets"] if old else None}
    if recorded:
        result["shipped_score_recorded"] = "its joints are not the config's: its published gait_eval.json"
    if changed:
        result["shipped_body_changed"] = changed
        log(f"the shipped policy is not compared: {changed}")
    elif old is not None and tuple(new["verdict"]["score"]) <= tuple(old["verdict"]["score"]):
        return {**result, "published": False, "why": "the shipped policy scores as well or better"}
    elif old is not None and (lost := course_lost(new["summary"], old["summary"])):
        return {**result, "published": False, "why": f"it loses the course: {lost}"}
    if old is not None and not changed:
        ho = held_out_settings(st)
        new_ho = _assessment(run / "checkpoint.pt", run / "held_out_eval", rc.swimmer, ho, False, log)
        old_ho = _assessment(shipped, run / "shipped_held_out_eval", rc.swimmer, ho, False, log)
        result["score_held_out_new"] = new_ho["verdict"]["score"]
        result["score_held_out_shipped"] = old_ho["verdict"]["score"]
        if tuple(new_ho["verdict"]["score"]) < tuple(old_ho["verdict"]["score"]):
            return {**result, "published": False,
                    "why": f"on {ho.directions} held-out directions it scores {new_ho['verdict']['score']}, "
                           f"the shipped policy {old_ho['verdict']['score']}"}
    info = publish(run, models, video=False)
    for name in ("targets16.png", "targets4.mp4", "targets4.png"):
        if (run / name).is_file():
            shutil.copyfile(run / name, dst / name)
    if (dst / "targets4.mp4").is_file():  # the 4-target video replaces the one-target one
        for stale in ("rollout.mp4", "rollout.png"):
            (dst / stale).unlink(missing_ok=True)
        info["rollout_video"] = {"video": str(dst / "targets4.mp4"), "targets": [0, 90, 180, 270]}
    card = {k: new[k] for k in ("summary", "verdict", "speed_range", "grid_trained")}
    card["replaced"] = result["score_shipped"]
    card["held_out"] = {k: result.get(f"score_held_out_{k}") for k in ("new", "shipped")}
    (dst / "gait_eval.json").write_text(json.dumps(card, indent=2) + "\n")
    card_markdown_write(dst, rc.swimmer, card, evaluation_rows(run, new))
    info["evaluation"] = {"file": str(dst / "gait_eval.json"), "score": new["verdict"]["score"],
                          "targets": new["verdict"]["targets"], "replaced_score": result["score_shipped"]}
    info["warm_start"] = json.loads((run / "summary.json").read_text()).get("warm_start") \
        if (run / "summary.json").is_file() else None
    (dst / "gait_policy.json").write_text(json.dumps(info, indent=2, default=str) + "\n")
    return {**result, "published": True}


def card_markdown_write(dst: Path, swimmer: str, card: dict[str, Any], rows: list[dict[str, Any]] | None) -> Path:
    """``dst/gait_eval.md``: the card's speed table, with per-direction tables when ``rows`` are given."""
    path = dst / "gait_eval.md"
    path.write_text(speed_table_markdown(card, f"{swimmer} gait policy in the fluid", rows))
    return path


def card_tables_add(models: Path, swimmer: str, eval_dir: Path) -> dict[str, Any]:
    """Rewrite ``models/<swimmer>/gait_eval.md`` with the per-direction tables of ``eval_dir``, an evaluation
    of the shipped policy (``gait-eval --full`` of ``gait_policy.pt``, or the run it was published from) with
    the card's settings (``swimkit gait-card``). Cards published before the tables existed hold none.
    ValueError, naming both files, when that evaluation's summaries or settings are not the card's."""
    card_path = models / swimmer / "gait_eval.json"
    if not card_path.is_file():
        raise FileNotFoundError(f"{card_path}: no published evaluation of {swimmer} (gait-publish --if-better)")
    card = json.loads(card_path.read_text())
    rows = evaluation_rows(eval_dir, card)
    if rows is None:
        st = card["verdict"]["settings"]
        raise ValueError(f"{Path(eval_dir) / 'assess.jsonl'} is missing or is not the evaluation in {card_path} "
                         f"(other summaries or settings); evaluate {models / swimmer / 'gait_policy.pt'} with "
                         f"gait-eval --full --grid {st.get('grid')} --out DIR")
    if not rows:
        raise ValueError(f"{Path(eval_dir) / 'assess.jsonl'} holds no per-direction rows")
    path = card_markdown_write(models / swimmer, swimmer, card, rows)
    return {"swimmer": swimmer, "card": str(path), "rows": len(rows), "from": str(eval_dir)}

