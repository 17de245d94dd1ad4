"""The evaluation stage: gait policies and controllers judged as a player sees them.

Stage 7, after ``swimkit.export``. Takes a published gait policy (``models/<swimmer>/gait_policy.pt``,
rolled out in the fluid through ``swimkit.gait.teacher``) or a controller ONNX file (run in the C++
runtime through ``swimkit.runtime``); hands on JSON lines, cards (``models/<swimmer>/*.json``), film
strips of body outlines and the publishing decision.

Modules: ``scenes`` (the commands a game gives: straight, 16 directions, a changing command sequence, a
designer path, the school scene), ``rollout`` (the one runtime loop and the teacher's scene runs),
``body`` (body-realism metrics: sideslip, persistent bend, pose novelty, stroke, projection share,
school contacts), ``filmstrip`` (body outlines along the route), ``model`` (``swimkit evaluate
MODEL``: every scene, the targets, the card), ``cli``.
"""
