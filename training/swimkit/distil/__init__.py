"""Stage 4: controller distillation (empty until the stage is built).

Takes motion datasets (``swimkit.dataset`` shards of contract-state slices) and trains the real-time
controllers of the contract's kinds (direct distillation, motion matching) on them; hands on torch
modules with their contract metadata to ``swimkit.export``, which writes and checks the ONNX files.
"""
