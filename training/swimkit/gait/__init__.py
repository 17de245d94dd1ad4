"""Gait policy learning (thesis §3.1): PPO with the thesis' reward, curriculum and gait priors.

Stage 2. Takes the simulator's environment (``swimkit.simulate``) for one swimmer; hands on a gait
policy per swimmer (``models/<swimmer>/gait_policy.{pt,onnx,json}``) for ``swimkit.dataset`` to roll
out into motion data.

Modules: ``ppo`` (the learner), ``aids`` (curriculum, target easing, retry, gait priors),
``drivers`` (vectorised envs), ``config`` (``RunConfig``: a run as data), ``options`` (reading
option dataclasses from JSON and ``NAME=VALUE``), ``train`` (runs, checkpoints, logs), ``export``
(ONNX), ``evaluate`` (rollouts, 8-target figure, video), ``plots``, ``bench`` (throughput),
``publish`` (``models/<swimmer>/``), ``cli``. Studies built on them (curriculum vs plain PPO,
stable-baselines3 side by side) live in ``studies/gait/``.
"""
