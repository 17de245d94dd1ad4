"""The evaluation stage: gait policies and controllers judged as a player sees them.

Stage 7, after ``swimkit.export``. Takes a published gait policy (``models/<swimmer>/gait_policy.pt``,
rolled out in the fluid through ``swimkit.gait.teacher``) or a controller ONNX file (run in the C++
runtime through ``swimkit.runtime``); hands on JSON lines, cards (``models/<swimmer>/*.json``), film
strips of body outlines and the publishing decision.

Modules: ``scenes`` (the commands a game gives: straight, 16 directions, a changing command sequence, a
designer path, the school scene), ``rollout`` (the one runtime loop and the teacher's scene runs),
``body`` (body-realism metrics: sideslip, persistent bend, pose novelty, stroke, projection share,
school contacts), ``filmstrip`` (body outlines along the route), ``model`` (``swimkit evaluate
MODEL``: every scene, the targets, the card); for gait policies ``gait_rollouts`` (8-target rollouts,
unaided returns, figures, video: ``gait-eval``), ``assess`` (the fluid evaluation: 16 directions x 3
speeds x 2 starts, ``gait-eval --full``), ``gait_publish`` (``models/<swimmer>/gait_policy.*``:
``gait-publish``, ``gait-card``); for the distilled controllers beside their teacher ``controller``
(``eval-dd``, thesis Fig 4.1), ``compare`` (the four-column ``eval-controllers``), ``publish_dd`` and
``publish_mm`` (``publish-dd``, ``publish-mm``: export, evaluation, card); ``cli`` (the subcommands, and
``gait_judges``: the evaluations the gait stage's own commands run).

It imports the stages before it (``swimkit.gait``, ``swimkit.distil``, ``swimkit.runtime``); none of
them imports it (tests/test_import_graph.py).
"""
