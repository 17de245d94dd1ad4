"""Stage 4: controller distillation.

Takes motion datasets (``swimkit.dataset`` shards of contract-state slices) and trains the real-time
controllers of the contract's kinds (direct distillation, motion matching) on them; hands on torch
modules with their contract metadata to ``swimkit.export``, which writes and checks the ONNX files.

Modules: ``direct`` (the DD network and its export), ``train_dd``, ``phase`` (the periodic autoencoder),
``mm`` (the motion-matching network and its export), ``train_mm``, ``search`` (search-based motion
matching, the baseline), ``run_folder``, ``export`` (ONNX vs torch, a motion-matching run exported),
``cli``. Evaluating and publishing the controllers beside their gait policy is the evaluation stage's
(``swimkit.evaluate``); this stage imports neither it nor ``swimkit.gait`` nor ``swimkit.runtime``.
"""
