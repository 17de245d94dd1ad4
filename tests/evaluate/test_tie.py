"""The pose-root tie (swimkit.closed_loop.tie) in miniature: f fitted on the tiny dataset gives its root
velocities, refits to the same weights, and its loss reaches the controller's pose and root but not f;
closed-loop-dd logs it (closed-loop-mm's: test_closed_loop_mm.py). Whether it helps is measured by studies/distil/root_from_pose.py and swimkit
evaluate (docs/results/2026-12-24-root-from-pose.md), not here."""
import json

import numpy as np
import pytest
import torch

from swimkit import layouts as L
from swimkit.closed_loop.dagger import ClosedLoopConfig, train
from swimkit.closed_loop.tie import chain_arrays, fit_pose_to_root, pose_inputs, tie_loss
from swimkit.dataset import schema as DS
from swimkit.distil.direct import dataset_controls
from swimkit.distil.train_dd import load_model
from swimkit.simulate.swimmer_config import load_swimmer


def test_pose_inputs_stack_the_lagged_poses_clamped_at_the_start():
    a = np.arange(10.0)[:, None] * np.ones((1, 2))
    x = pose_inputs(a, -a, (3,))
    assert x.shape == (10, 8)
    np.testing.assert_array_equal(x[5], [5, 5, -5, -5, 2, 2, -2, -2])
    np.testing.assert_array_equal(x[1, 4:], [0, 0, 0, 0])
    t = pose_inputs(torch.tensor(a)[None], -torch.tensor(a)[None], (3,))
    np.testing.assert_array_equal(t[0].numpy(), x)


def test_the_fitted_tie_gives_the_recorded_root_velocity(tiny):
    tmp, _ = tiny
    ds = DS.load_dataset(tmp / "ds")
    lay = L.body_state_layout(load_swimmer("five_link"))
    chains = ds.chains()
    pairs = chain_arrays(ds, chains, lay, (3, 6))
    X, Y = np.concatenate([p[0] for p in pairs]), np.concatenate([p[1] for p in pairs])
    f = fit_pose_to_root(ds, lay, chains, steps=400, seed=2)
    err = ((f.predict(X) - Y) ** 2).mean(0) / Y.var(0)
    assert np.all(err < 0.3), err                # most of each component's variance explained
    g = fit_pose_to_root(ds, lay, chains, steps=400, seed=2)     # a resumed run refits the same f
    assert all(torch.equal(a, b) for a, b in zip(f.state_dict().values(), g.state_dict().values()))
    assert not any(p.requires_grad for p in f.parameters())


def test_the_tie_loss_reaches_the_controller_not_f(tiny):
    tmp, _ = tiny
    ds = DS.load_dataset(tmp / "ds")
    lay = L.body_state_layout(load_swimmer("five_link"))
    f = fit_pose_to_root(ds, lay, ds.chains(), steps=50, seed=0)
    model = load_model(tmp / "run").train()
    ix = ds.chains()[0][:21]
    s = torch.as_tensor(ds.frames[DS.STATE][ix], dtype=torch.float32)[None].repeat(3, 1, 1)
    u = torch.as_tensor(dataset_controls(ds)[ix], dtype=torch.float32)[None].repeat(3, 1, 1)
    gap = tie_loss(model, f, s, u, warmup=4, weight=2.0, backward=True)
    assert gap > 0
    grads = [p.grad for p in model.parameters() if p.grad is not None]
    assert grads and any(float(g.abs().sum()) > 0 for g in grads)
    with pytest.raises(ValueError, match="nothing past step 10"):
        tie_loss(model, f, s[:, :9], u[:, :9], warmup=4, weight=1.0)


def test_closed_loop_dd_logs_the_tie(tiny):
    tmp, _ = tiny
    cfg = ClosedLoopConfig(base=str(tmp / "run"), out=str(tmp / "cl_tie"), iterations=1, steps=2, runs=1,
                           seconds=6.0, startups=0, tie_weight=1.0)
    train(cfg, progress=False)
    rows = [json.loads(x) for x in (tmp / "cl_tie" / "iterations.jsonl").read_text().splitlines()]
    assert rows[0]["tie_gap"] > 0 and "tie_gap" not in rows[-1]   # the final row only measures
    with pytest.raises(ValueError, match="--tie-weight"):
        ClosedLoopConfig(base="", out="", tie_weight=-1.0).check()

