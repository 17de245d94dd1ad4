"""Gait subcommands for the ``swimkit`` CLI: ``add_subcommands(subparsers, judges)``.

    swimkit train-gait       train one gait policy (any continuous gymnasium env with --env)
    swimkit gait-bench       training throughput and time-to-speed (one JSON line)
    swimkit gait-prior       clone a prescribed limb stroke into a policy to start a PPO run from

(``gait-eval``, ``gait-publish`` and ``gait-card`` are the evaluation stage's: ``swimkit.evaluate.cli``.)

Takes the command line; hands on one ``RunConfig`` per command, built once here by
``config_from_args`` (the studies in ``studies/gait/`` and ``swimkit.evaluate.cli``'s ``gait-publish``
build theirs with it too). The run options (``add_run_options``) have no parser defaults: an option
not given keeps the value of the base config — ``RunConfig()``'s defaults, the file of ``--config FILE``,
or, with ``--resume``, the run folder's recorded config.json.

Three commands judge what they make: train-gait evaluates its run (unless ``--no-eval``), gait-prior
``--assess-prior`` evaluates the stroke, gait-bench times the training to a speed. The evaluations are
the evaluation stage's, which imports this one (never the reverse), so they come in as ``Judges``:
``swimkit.cli`` hands in ``swimkit.evaluate.cli.gait_judges()``. Standalone, ``python -m swimkit.gait.cli
<subcommand> ...`` has none, and a command that would judge says so before it starts.
"""
from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import sys
from pathlib import Path
from typing import Any, Callable

import swimkit

swimkit.limit_blas_threads()  # before anything imports numpy

from . import options  # noqa: E402
from .config import HYDRO_MODELS, RunConfig, read_config  # noqa: E402
from .options import ConfigError  # noqa: E402
from swimkit.simulate.task import ACTION_SPACES, FACING_MEASURES, HEADING_MEASURES  # noqa: E402

# option dest -> RunConfig field, PPOConfig field; the aids each --no-<aid> switches off
_RUN_FIELDS = ("swimmer", "hydro", "grid", "env_id", "sim_threads", "clock_hz", "clock_base", "action_smoothing",
               "speed_range", "speed_overshoot", "w_exploration", "w_energy",
               "energy_bound_scale", "energy_per_metre", "w_beat", "beat_gate", "w_heading", "heading_measure", "w_facing", "facing_exponent", "facing_measure",
               "action_space", "generator_max_hz", "generator_coupling", "generator_start_hz",
               "generator_start_lag", "init_from", "out", "checkpoint_every")
_PPO_FIELDS = {"num_envs": "num_envs", "num_steps": "num_steps", "steps": "total_steps", "seed": "seed"}
AID_SWITCHES = ("curriculum", "slerp", "retry", "init_variation", "gait_priors")
RUN_OPTION_DESTS = frozenset({"config", "set", "aid", *_RUN_FIELDS, *_PPO_FIELDS,
                              *(f"no_{n}" for n in AID_SWITCHES)})


def add_run_options(p: argparse.ArgumentParser) -> None:
    """The options a ``RunConfig`` is built from (``--steps``/``--seed`` included; each command adds
    ``--out`` where it takes one). Defaults shown are ``RunConfig()``'s."""
    S, d = argparse.SUPPRESS, RunConfig()
    p.add_argument("--config", default=S, metavar="FILE",
                   help="start from a recorded run config: a run folder, config.json, gait_policy.json or .pt")
    p.add_argument("--swimmer", default=S, help=f"swimmer config name ({d.swimmer})")
    p.add_argument("--hydro", choices=HYDRO_MODELS, default=S,
                   help=f"hydrodynamics model; simplified is far cheaper ({d.hydro})")
    p.add_argument("--grid", type=int, default=S, help=f"fluid grid cells per side, cfd ({d.grid})")
    p.add_argument("--env", dest="env_id", default=S, metavar="ID",
                   help="train on another registered gymnasium env with a Box action space")
    p.add_argument("--steps", type=int, default=S, help=f"env steps, all envs together ({d.ppo.total_steps})")
    p.add_argument("--seed", type=int, default=S, help=f"seed ({d.ppo.seed})")
    p.add_argument("--num-envs", type=int, default=S, help=f"parallel episodes per batch ({d.ppo.num_envs})")
    p.add_argument("--num-steps", type=int, default=S, help=f"steps per episode per batch ({d.ppo.num_steps})")
    p.add_argument("--sim-threads", type=int, default=S, help=f"threads of the simulator batch ({d.sim_threads})")
    p.add_argument("--set", action="append", default=S, metavar="NAME=VALUE",
                   help="override any PPOConfig field, e.g. --set gae_lambda=0.9 (repeatable)")
    p.add_argument("--aid", action="append", default=S, metavar="NAME=VALUE",
                   help="override any AidConfig field, e.g. --aid stage_steps=100000 (repeatable)")
    for name in AID_SWITCHES:
        p.add_argument(f"--no-{name.replace('_', '-')}", dest=f"no_{name}", action="store_true", default=S,
                       help=f"switch the {name.replace('_', ' ')} aid off")
    p.add_argument("--clock-hz", type=float, default=S, metavar="HZ",
                   help=f"observe a gait clock (sin, cos) of this frequency; 0: thesis observation ({d.clock_hz})")
    p.add_argument("--clock-base", type=float, default=S, metavar="C",
                   help=f"with --clock-hz and --speed-range: the clock runs at HZ x (C + (1 - C) v_d / v_mid), "
                        f"C the share of the beat kept at any pace ({d.clock_base})")
    p.add_argument("--action-smoothing", type=float, default=S, metavar="B",
                   help=f"actuator control follows the action by u += B (a - u) per step; 1: thesis "
                        f"({d.action_smoothing})")
    p.add_argument("--speed-range", type=float, nargs=2, default=S, metavar=("LOW", "HIGH"),
                   help="observe a desired speed drawn per episode from [LOW, HIGH] m/s and reward holding it "
                        "(docs/gait_fluid.md, 'Speed control'); default: the thesis task, no speed input")
    p.add_argument("--speed-overshoot", type=float, default=S, metavar="K",
                   help=f"with --speed-range: reward lost per m/s above the desired speed, as a multiple of what it "
                        f"earned below ({d.speed_overshoot})")
    p.add_argument("--w-exploration", type=float, default=S, metavar="W",
                   help=f"weight of the thesis' exploration term, eq. 3.8 ({d.w_exploration})")
    p.add_argument("--w-energy", type=float, default=S, metavar="W",
                   help=f"weight of the thesis' energy term, eq. 3.7: reward lost per W above the bound ({d.w_energy})")
    p.add_argument("--energy-bound-scale", type=float, default=S, metavar="S",
                   help=f"the energy term's bound: S x the sum over joints of torque limit x range, in W; 0: every "
                        f"W of joint power costs ({d.energy_bound_scale})")
    p.add_argument("--energy-per-metre", action="store_true", default=S,
                   help="with --speed-range: divide the energy term by the desired speed (J per metre at the request)")
    p.add_argument("--w-beat", type=float, default=S, metavar="W",
                   help=f"with --clock-hz: pay up to W a step for the last joint beating at the clock's phase "
                        f"(docs/gait_fluid.md, 'Reward terms'; {d.w_beat})")
    p.add_argument("--beat-gate", type=float, default=S, metavar="G",
                   help=f"with --w-beat: multiply the beat term by (direction term)^G, so it pays while facing the "
                        f"goal and a turn round may stroke at any rate; 0: everywhere ({d.beat_gate})")
    p.add_argument("--w-heading", type=float, default=S, metavar="W",
                   help=f"pay W x the alignment with the target (or, --heading-measure angle, the error angle) gained each step: the turn is paid as it happens "
                        f"(docs/gait_fluid.md, 'Reward terms'; {d.w_heading})")
    p.add_argument("--heading-measure", choices=HEADING_MEASURES, default=S,
                   help=f"the heading shaping's potential: the alignment (cosine, flat where a turn round "
                        f"starts) or the heading error's angle (the same pay per degree) ({d.heading_measure})")
    p.add_argument("--w-facing", type=float, default=S, metavar="W",
                   help=f"pay W x the direction term each step, at any requested speed: facing the goal sooner "
                        f"pays a slow request as much as a fast one (docs/gait_fluid.md, 'Reward terms'; {d.w_facing})")
    p.add_argument("--facing-exponent", type=float, default=S, metavar="K",
                   help=f"the facing term is W x (direction term)^K: K > 1 also pays a tight heading hold "
                        f"({d.facing_exponent})")
    p.add_argument("--facing-measure", choices=FACING_MEASURES, default=S,
                   help=f"what the facing term aligns with the goal: the body's heading, its travel (the 1-s "
                        f"mean velocity, paid at the requested pace), or the mean of the plain heading term and "
                        f"the travel term ({d.facing_measure})")
    p.add_argument("--action-space", choices=ACTION_SPACES, default=S,
                   help=f"what the policy acts on: joint targets, or a stroke generator's amplitude, frequency, "
                        f"phase offset and bias per joint group (docs/gait.md, 'Stroke generator'; {d.action_space})")
    p.add_argument("--generator-max-hz", type=float, default=S, metavar="HZ",
                   help=f"with --action-space stroke_generator: its top frequency ({d.generator_max_hz})")
    p.add_argument("--generator-coupling", type=float, default=S, metavar="K",
                   help=f"with --action-space stroke_generator: rad/s pulling its groups' phases together "
                        f"({d.generator_coupling}: independent oscillators)")
    p.add_argument("--generator-start-hz", type=float, default=S, metavar="HZ",
                   help=f"with --action-space stroke_generator: the fresh policy's mean strokes the prescribed "
                        f"mirrored limb stroke at this beat, midline joints held ({d.generator_start_hz}: "
                        f"half range at half the top frequency)")
    p.add_argument("--generator-start-lag", type=float, default=S, metavar="RAD",
                   help=f"in that start stroke, each joint further out along a limb lags by RAD "
                        f"({d.generator_start_lag}; alien's fastest stroke: -1.6)")
    p.add_argument("--init-from", default=S, metavar="POLICY",
                   help="start from a trained policy (run folder, checkpoint or gait_policy.pt) of the same "
                        "swimmer; inputs it lacks start at zero weight")


def config_from_args(a: argparse.Namespace, base: RunConfig | None = None) -> RunConfig:
    """The ``RunConfig`` of the run options given in ``a`` applied to ``base`` (default: the file of
    ``--config``, else ``RunConfig()``), with derived values resolved. Bad values: ``ConfigError``."""
    v = {k: x for k, x in vars(a).items() if x is not None}
    if base is None:
        base = read_config(v["config"]) if "config" in v else RunConfig()
    try:
        rc = base.replace(**{k: v[k] for k in _RUN_FIELDS if k in v})
    except ValueError as e:
        raise ConfigError(str(e)) from None
    ppo = rc.ppo.replace(**{f: v[k] for k, f in _PPO_FIELDS.items() if k in v})
    for item in v.get("set", []):
        ppo = options.override(ppo, item, "--set")
    aids = dataclasses.replace(rc.aids, **{n: False for n in AID_SWITCHES if v.get(f"no_{n}")})
    for item in v.get("aid", []):
        aids = options.override(aids, item, "--aid")
    return rc.replace(ppo=ppo, aids=aids).resolved()


def reporting(cmd: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
    """A bad config value ends the command with its message (exit status 1), not a traceback."""
    @functools.wraps(cmd)
    def run(a: argparse.Namespace) -> int:
        try:
            return cmd(a)
        except ConfigError as e:
            raise SystemExit(f"swimkit {a.command}: {e}") from None
    return run


def stderr_log(msg: str) -> None:
    print(msg, file=sys.stderr)


@dataclasses.dataclass(frozen=True)
class Judges:
    """The evaluations the gait commands run on what they make (``swimkit.evaluate.cli.gait_judges``)."""
    run: Callable[[str, bool], dict[str, Any]]          # train-gait: a run folder's stats, (run, video)
    prior: Callable[[Any, dict[str, Any], int, Callable[[str], None]], dict[str, Any]]
    # gait-prior --assess-prior: the fluid evaluation of (policy, run config, grid, progress log)
    speed: Callable[[Callable[[Any], Any], dict[str, Any]], float]
    # gait-bench: the mean speed toward 8 targets of (act, run config)


def _judges(a: argparse.Namespace, what: str) -> Judges:
    """The judges a command was registered with; ConfigError naming ``what`` needs them when it has none."""
    if a.judges is None:
        raise ConfigError(f"{what} needs the evaluation stage (swimkit.evaluate), which this command line lacks: "
                          f"run it as `swimkit {a.command}` (python -m swimkit.cli)")
    return a.judges


def cmd_train(a: argparse.Namespace) -> int:
    from .train import train

    rc = config_from_args(a)
    out = a.out or f"runs/gait/{rc.name}_s{rc.ppo.seed}"
    if a.resume and (Path(out) / "config.json").exists():
        if getattr(a, "config", None):
            raise ConfigError("--resume continues the run folder's own config; drop --config")
        rc = config_from_args(a, base=read_config(out))
    rc = rc.replace(out=out)
    judges = _judges(a, "the evaluation after training (--no-eval skips it)") if rc.is_swim and not a.no_eval else None
    summary = train(rc, resume=a.resume, progress=not a.no_progress, plot=True, log=stderr_log)
    if judges is not None:
        summary["eval"] = judges.run(out, not a.no_video)
    print(json.dumps(summary, default=str))
    return 0


def cmd_bench(a: argparse.Namespace) -> int:
    from .bench import run_bench
    rc = config_from_args(a)
    timed = rc.is_swim and a.max_wall > 0
    speed_of = _judges(a, "the time to speed (--max-wall 0 skips it)").speed if timed else None
    print(json.dumps(run_bench(rc, speed=a.speed, max_wall=a.max_wall, speed_of=speed_of), default=str))
    return 0


def cmd_prior(a: argparse.Namespace) -> int:
    from swimkit.files import atomic_torch_save, atomic_write_bytes

    from .stroke_prior import StrokePrior, StrokeSettings, clone_prior
    from .train import build_learner

    rc = config_from_args(a).replace(out=a.out, init_from="")
    st = StrokeSettings(lag=a.lag, pair_lag=a.pair_lag, amp_slow=a.amp_slow, amp_fast=a.amp_fast,
                        turn_full_deg=a.turn_full_deg, turn_hold=a.turn_hold, midline_bend=a.midline_bend)
    bad = st.out_of_range()
    if bad:
        raise ConfigError("out of range: " + ", ".join(f"--{k.replace('_', '-')} {getattr(st, k)}" for k in bad))
    if rc.speed_range is None:
        raise ConfigError("the stroke's amplitude follows the desired speed: give --speed-range")
    if a.assess_only and not a.assess_prior:
        raise ConfigError("--assess-only needs --assess-prior")
    judges = _judges(a, "--assess-prior") if a.assess_prior else None
    learner = build_learner(rc)
    try:
        prior = StrokePrior(learner.driver.spec, learner.driver.obs_layout, rc.speed_range, st)
    except ValueError as e:
        raise ConfigError(str(e)) from None
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    if judges is not None:
        res = judges.prior(prior, rc.to_dict(), a.eval_grid, stderr_log)
        for s in res["summary"]:
            print(json.dumps({"prior_summary": s}), flush=True)
        print(json.dumps({"prior_verdict": res["verdict"]}), flush=True)
        atomic_write_bytes(out / "prior_assess.json", json.dumps(
            {"stroke": dataclasses.asdict(st), "summary": res["summary"], "verdict": res["verdict"]}, indent=2).encode())
        if a.assess_only:
            return 0
    stats = clone_prior(learner, prior, rounds=a.rounds, epochs=a.epochs, steps=rc.ppo.num_steps, seed=rc.ppo.seed,
                        progress=lambda row: print(json.dumps(row), flush=True))
    info = {"stroke": dataclasses.asdict(st), "rounds": stats}
    atomic_torch_save({"run_config": rc.to_dict(), "learner": learner.state_dict(), "stroke_prior": info},
                      out / "checkpoint.pt")
    atomic_write_bytes(out / "config.json", json.dumps(rc.to_dict(), indent=2).encode())
    atomic_write_bytes(out / "stroke_prior.json", json.dumps(info, indent=2).encode())
    return 0


def add_subcommands(subparsers: Any, judges: Judges | None = None) -> None:
    """Register train-gait, gait-bench and gait-prior; ``judges``: their evaluations (module docstring)."""
    p = subparsers.add_parser("train-gait", help="learn a swimmer's gait policy with PPO")
    add_run_options(p)
    p.add_argument("--out", default=None, help="run folder (default runs/gait/<swimmer>_s<seed>)")
    p.add_argument("--resume", action="store_true",
                   help="continue the run in --out with its recorded config; only the execution options "
                        "(--out, --sim-threads, --checkpoint-every) and --steps may differ from it")
    p.add_argument("--checkpoint-every", type=int, default=argparse.SUPPRESS,
                   help=f"PPO updates between checkpoints ({RunConfig().checkpoint_every})")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-eval", action="store_true", help="skip the 8-target evaluation and video")
    p.add_argument("--no-video", action="store_true", help="skip the rollout video")
    p.set_defaults(func=reporting(cmd_train), judges=judges)

    p = subparsers.add_parser("gait-bench", help="training throughput + time to a target speed")
    add_run_options(p)
    p.set_defaults(steps=3 * 8192)  # the throughput part's budget
    p.add_argument("--speed", type=float, default=None,
                   help="speed toward target (m/s) five_link must reach; default 0.1 * length")
    p.add_argument("--max-wall", type=float, default=900.0, help="give up time-to-speed after this (s)")
    p.add_argument("--out", default="runs/bench", help="bench folder (emptied first)")
    p.set_defaults(func=reporting(cmd_bench), judges=judges)

    p = subparsers.add_parser("gait-prior", help="clone a prescribed limb stroke (swimkit.gait.stroke_prior) into a "
                                                 "policy; start train-gait from it with --init-from OUT")
    add_run_options(p)
    d = _stroke_defaults()
    p.add_argument("--out", required=True, help="folder for checkpoint.pt, config.json and stroke_prior.json")
    p.add_argument("--lag", type=float, default=d.lag, help=f"rad, each joint further out along a limb ({d.lag})")
    p.add_argument("--pair-lag", type=float, default=d.pair_lag, help=f"rad, each limb pair further back ({d.pair_lag})")
    p.add_argument("--amp-slow", type=float, default=d.amp_slow,
                   help=f"share of the joint range swung at the speed range's low end ({d.amp_slow})")
    p.add_argument("--amp-fast", type=float, default=d.amp_fast, help=f"and at its high end ({d.amp_fast})")
    p.add_argument("--turn-full-deg", type=float, default=d.turn_full_deg,
                   help=f"heading error at which the near side swings least ({d.turn_full_deg})")
    p.add_argument("--turn-hold", type=float, default=d.turn_hold, help=f"the near side's scale there ({d.turn_hold})")
    p.add_argument("--midline-bend", type=float, default=d.midline_bend,
                   help=f"share of half its range a spine or tail bends to turn toward the target there ({d.midline_bend})")
    p.add_argument("--rounds", type=int, default=4, help="DAgger rounds, one episode per env each (4)")
    p.add_argument("--epochs", type=int, default=30, help="passes over the samples after each round (30)")
    p.add_argument("--assess-prior", action="store_true",
                   help="first evaluate the prescribed stroke itself as gait-eval --full does (prior_assess.json)")
    p.add_argument("--assess-only", action="store_true",
                   help="with --assess-prior: stop after it, cloning nothing (a sweep of stroke settings)")
    p.add_argument("--eval-grid", type=int, default=80, help="--assess-prior: the fluid grid (80)")
    p.set_defaults(func=reporting(cmd_prior), judges=judges)


def _stroke_defaults():
    from .stroke_prior import StrokeSettings
    return StrokeSettings()


def build_parser(judges: Judges | None = None) -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="swimkit", description="swimkit gait policy learning")
    add_subcommands(ap.add_subparsers(dest="command", required=True), judges)
    return ap


def main(argv: list[str] | None = None, judges: Judges | None = None) -> int:
    a = build_parser(judges).parse_args(argv)
    return int(a.func(a) or 0)


if __name__ == "__main__":
    sys.exit(main())
