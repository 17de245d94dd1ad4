"""Gait policy learning (thesis §3.1): PPO with the thesis' reward, curriculum and gait priors.

Stage 2. Takes the simulator's environment (``swimkit.simulate``) for one swimmer; hands on a gait
policy per swimmer (``models/<swimmer>/gait_policy.{pt,onnx,json}``) for ``swimkit.dataset`` to roll
out into motion data.

Modules: ``ppo`` (the learner), ``aids`` (curriculum, target easing, retry, gait priors),
``drivers`` (vectorised envs), ``train`` (runs, checkpoints, logs), ``export`` (ONNX),
``evaluate`` (rollouts, 8-target figure, video), ``experiment`` (curriculum vs plain PPO),
``bench`` (throughput), ``compare`` (side by side with stable-baselines3), ``cli``.
"""
