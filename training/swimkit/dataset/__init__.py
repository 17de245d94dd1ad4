"""Stage 3: motion datasets (empty until the stage is built).

Takes a published gait policy (``models/<swimmer>/gait_policy.*``, from ``swimkit.gait``) and the
simulator (``swimkit.simulate``), rolls the policy out in the fluid toward varied targets and hands on
motion shards: per control step, the body's state and control sliced as the controller contract lays
them out (docs/controller_contract.md), for ``swimkit.distil`` to train on.
"""
