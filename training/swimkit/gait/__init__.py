"""Gait policy learning (thesis §3.1): PPO with the thesis' reward, curriculum and gait priors.

Stage 2. Takes the simulator's environment (``swimkit.simulate``) for one swimmer; hands on a gait
policy per swimmer (``models/<swimmer>/gait_policy.{pt,onnx,json}``) for ``swimkit.dataset`` to roll
out into motion data.

Modules: ``ppo`` (the learner), ``aids`` (curriculum, target easing, retry, gait priors),
``drivers`` (vectorised envs), ``config`` (``RunConfig``: a run as data), ``options`` (reading
option dataclasses from JSON and ``NAME=VALUE``), ``train`` (runs, checkpoints, logs), ``export``
(``FrozenPolicy``, ONNX), ``teacher`` (a published policy rolled out in the fluid: the one loop),
``warm_start``, ``stroke_prior``, ``symmetry``, ``plots``, ``bench`` (throughput), ``cli``. Judging and
publishing a policy (the 8-target figure, the fluid evaluation, ``models/<swimmer>/``) is the evaluation
stage's (``swimkit.evaluate``), which imports this one; this one never imports it. Studies built on them
(curriculum vs plain PPO, stable-baselines3 side by side) live in ``studies/gait/``.
"""
