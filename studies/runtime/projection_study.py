"""What the feasible-domain projection costs and what it prevents, through the real library.

Prevents: the same drifting controllers rolled out with and without projection (100 swimmers x 1,000
steps, each steered to random goals), reporting the largest state magnitude and NaN resets.
Costs: the post-inference part of a step (projection + integration) for a 1,000-swimmer school of the
well-behaved motion-matching controller, with projection on and off. Prints JSON lines.
"""
import json
import sys
import time

import numpy as np

from swimkit.runtime import Controller, World


def rollout(model, projection, swimmers=100, steps=1000, seed=0):
    c = Controller.load(model)
    w = World(projection=projection)
    rng = np.random.default_rng(seed)
    ids = [w.add_swimmer(c, x=float(rng.uniform(-5, 5)), y=float(rng.uniform(-5, 5))) for _ in range(swimmers)]
    peak, diverged_at = 0.0, None
    for s in range(steps):
        if s % 150 == 0:
            for i in ids:
                w.set_goal(i, float(rng.uniform(-8, 8)), float(rng.uniform(-8, 8)), float(rng.uniform(0.3, 0.7)))
        w.step(1 / 30)
        if s % 10 == 9:
            m = max(float(np.abs(w.state(i)).max()) for i in ids)
            peak = max(peak, m)
            if diverged_at is None and m > 100.0:
                diverged_at = s + 1
    st = w.stats()
    return {"bench": "projection_effect", "model": model.split("/")[-1], "projection": projection,
            "swimmers": swimmers, "steps": steps, "max_abs_state": round(peak, 3),
            "first_step_over_100": diverged_at, "nonfinite_resets": st["nonfinite_resets"],
            "projected_fraction": round(st["projected_states"] / (swimmers * steps), 4)}


def cost(model, projection, swimmers=1000, steps=150):
    c = Controller.load(model)
    w = World(projection=projection)
    school = w.create_school()
    for k in range(swimmers):
        w.add_member(school, w.add_swimmer(c, x=0.45 * (k % 32), y=0.45 * (k // 32)))
    w.set_school_goal(school, 40.0, 7.0)
    post, infer = [], []
    t0 = time.perf_counter()
    for s in range(steps):
        w.step(1 / 30)
        st = w.stats()
        if s >= 10:
            post.append(st["last_projection_ms"])
            infer.append(st["last_inference_ms"])
    return {"bench": "projection_cost", "model": model.split("/")[-1], "projection": projection,
            "school_size": swimmers, "post_inference_ms": round(float(np.mean(post)), 3),
            "inference_ms": round(float(np.mean(infer)), 3),
            "step_ms": round((time.perf_counter() - t0) * 1e3 / steps, 3),
            "projected_per_step": round(w.stats()["projected_states"] / steps, 2)}


def main(models):
    for name in ("mm_drift.onnx", "dd_drift.onnx", "mm.onnx"):
        for proj in (True, False):
            print(json.dumps(rollout(f"{models}/{name}", proj)), flush=True)
    for proj in (True, False):
        print(json.dumps(cost(f"{models}/mm.onnx", proj)), flush=True)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "build/runtime/models")
