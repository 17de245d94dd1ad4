"""Where a controller's inference time goes: ONNX Runtime's per-operator profile (one intra-op thread,
the runtime's settings) at a given batch, printed as one JSON line.

    .venv/bin/python studies/runtime/profile_inference.py build/runtime/models/mm_large.onnx 1000
"""
import collections
import json
import os
import sys
import time

import numpy as np
import onnxruntime as ort


def profile(path: str, batch: int, runs: int = 20) -> dict:
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    so.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
    so.enable_profiling = True
    sess = ort.InferenceSession(path, so, providers=["CPUExecutionProvider"])
    rng = np.random.default_rng(0)
    feeds = {i.name: (0.1 * rng.standard_normal((batch, i.shape[1]))).astype(np.float32) for i in sess.get_inputs()}
    for _ in range(5):
        sess.run(None, feeds)
    t0 = time.process_time()
    for _ in range(runs):
        sess.run(None, feeds)
    cpu_ms = (time.process_time() - t0) / runs * 1e3
    trace = sess.end_profiling()
    per_op: collections.Counter = collections.Counter()
    with open(trace) as f:
        for e in json.load(f):
            if e.get("cat") == "Node" and e["name"].endswith("_kernel_time"):
                per_op[e["args"]["op_name"]] += e["dur"]
    os.remove(trace)
    total = sum(per_op.values()) or 1
    return {"bench": "inference_profile", "model": os.path.basename(path), "batch": batch,
            "cpu_ms_per_run": round(cpu_ms, 2),
            "op_share": {k: round(v / total, 3) for k, v in per_op.most_common()}}


if __name__ == "__main__":
    print(json.dumps(profile(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 1000)))
