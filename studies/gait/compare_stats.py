"""Paired statistics over compare.py's results, one JSON line per seed (`make compare-sb3-summary`).

    .venv/bin/python studies/gait/compare_stats.py runs/compare_sb3/results.jsonl [more logs ...]

Takes logs or .jsonl files holding compare.py's lines; hands on one JSON line of statistics.

Each seed trains both learners on the same seeded driver, so the seeds pair up: the question
"does ours learn at least as well as SB3?" is a non-inferiority test on the paired differences
d = ours - sb3 of the unaided evaluation return. Ours is shown non-inferior at margin m (a fraction of
SB3's mean) when the one-sided 95 % lower confidence bound of mean(d) lies above -m * mean(sb3).
A plain "no significant difference" (p > 0.05) is not that: it also holds for a handful of noisy seeds.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
from scipy import stats


def read_results(paths: list[str | Path]) -> list[dict]:
    """The comparison lines in these files, one per seed (a later line for a seed replaces an earlier one).

    All lines must compare at the same env and budget, with the same recorded overrides (lines from
    before overrides were recorded have none and match any); anything else is a ValueError naming the file.
    """
    by_seed: dict[int, dict] = {}
    key = None
    overrides = None
    for path in paths:
        for n, line in enumerate(Path(path).read_text().splitlines(), 1):
            line = line.strip()
            if not line.startswith("{"):
                continue  # progress bars and make's echo share the log
            try:
                d = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line cut off by a killed run
            if not isinstance(d.get("ours"), dict) or not isinstance(d.get("sb3"), dict):
                continue  # a one-sided run (--side) or another command's line
            k = (d.get("env"), d.get("steps"))
            if key is None:
                key = k
            elif k != key:
                raise ValueError(f"{path}:{n}: compares {k[0]} at {k[1]} steps, earlier lines {key[0]} at {key[1]}")
            if d.get("overrides") is not None:
                o = sorted(d["overrides"])
                if overrides is None:
                    overrides = o
                elif o != overrides:
                    raise ValueError(f"{path}:{n}: overrides {o} differ from earlier lines' {overrides}")
            by_seed[int(d["seed"])] = d
    return [by_seed[s] for s in sorted(by_seed)]


def paired_summary(results: list[dict], metric: str = "eval_return_mean", margin: float = 0.05) -> dict:
    """Means, medians, the paired t and Wilcoxon tests and the non-inferiority verdict at `margin`."""
    if len(results) < 3:
        raise ValueError(f"need at least 3 seeds for paired statistics, got {len(results)}")
    ours = np.array([r["ours"][metric] for r in results], float)
    sb3 = np.array([r["sb3"][metric] for r in results], float)
    d = ours - sb3
    n = len(d)
    sd = float(np.std(d, ddof=1))
    se = sd / math.sqrt(n)
    t_crit_two = float(stats.t.ppf(0.975, n - 1))
    t_crit_one = float(stats.t.ppf(0.95, n - 1))
    t_stat, t_p = stats.ttest_rel(ours, sb3)
    w_p = float(stats.wilcoxon(d).pvalue) if np.any(d != 0) else 1.0
    lower_one_sided = float(d.mean() - t_crit_one * se)
    bound = -margin * float(sb3.mean())
    rate_ours = np.array([r["ours"]["env_steps_per_s"] for r in results], float)
    rate_sb3 = np.array([r["sb3"]["env_steps_per_s"] for r in results], float)
    return {
        "metric": metric, "seeds": [int(r["seed"]) for r in results], "n": n,
        "env": results[0].get("env"), "steps": results[0].get("steps"),
        "ours_mean": round(float(ours.mean()), 3), "sb3_mean": round(float(sb3.mean()), 3),
        "ours_median": round(float(np.median(ours)), 3), "sb3_median": round(float(np.median(sb3)), 3),
        "ours_ahead_seeds": int(np.sum(d > 0)),
        "diff_mean": round(float(d.mean()), 3), "diff_sd": round(sd, 3),
        "diff_ci95": [round(float(d.mean() - t_crit_two * se), 3), round(float(d.mean() + t_crit_two * se), 3)],
        "t": round(float(t_stat), 3), "t_p": round(float(t_p), 4), "wilcoxon_p": round(w_p, 4),
        "margin": margin, "margin_abs": round(-bound, 3), "diff_lower_95_one_sided": round(lower_one_sided, 3),
        "non_inferior": bool(lower_one_sided > bound),
        # Rates are only indicative when other work shared the machine; the count is what can be read.
        "faster_seeds": int(np.sum(rate_ours > rate_sb3)),
        "env_steps_per_s_median": [round(float(np.median(rate_ours)), 1), round(float(np.median(rate_sb3)), 1)],
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+", help="logs or .jsonl files holding compare.py's lines")
    ap.add_argument("--metric", default="eval_return_mean", help="per-learner field to compare")
    ap.add_argument("--margin", type=float, default=0.05,
                    help="non-inferiority margin as a fraction of SB3's mean (0.05: within 5 %%)")
    a = ap.parse_args(argv)
    try:
        summary = paired_summary(read_results(a.files), metric=a.metric, margin=a.margin)
    except (OSError, ValueError) as e:
        raise SystemExit(f"compare_stats: {e}") from None
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
