"""Writes the reference controllers the runtime's tests, benchmarks and pictures use, plus two
contract-violating files, into one folder (default build/runtime/models)."""
import os
import sys

import onnx

from swimkit import layouts as L
from swimkit.export import contract as C
from swimkit.export import reference_models as R


def main(out: str) -> None:
    os.makedirs(out, exist_ok=True)
    R.write_direct_distillation(os.path.join(out, "dd.onnx"))
    R.write_direct_distillation(os.path.join(out, "dd_drift.onnx"), drift=0.15)
    R.write_direct_distillation(os.path.join(out, "dd_speed.onnx"), speed_range=(0.2, 0.8))
    R.write_motion_matching(os.path.join(out, "mm.onnx"))
    R.write_motion_matching(os.path.join(out, "mm_drift.onnx"), drift=0.15)
    # The benchmark's range of "realistic size" motion-matching controllers: mm.onnx is 4 experts of
    # 128 units; these span the rest of 4-8 experts x 128-256 units.
    R.write_motion_matching(os.path.join(out, "mm_8x128.onnx"), experts=8, hidden=128)
    R.write_motion_matching(os.path.join(out, "mm_4x256.onnx"), experts=4, hidden=256)
    R.write_motion_matching(os.path.join(out, "mm_large.onnx"), experts=8, hidden=256)
    m = onnx.load(os.path.join(out, "dd.onnx"))
    del m.metadata_props[:]
    onnx.save(m, os.path.join(out, "bad_no_metadata.onnx"))
    m = onnx.load(os.path.join(out, "dd.onnx"))
    for p in m.metadata_props:
        if p.key == C.META_CONTROL_LAYOUT:
            p.value = "target_direction:0:2;extra:2:1"
    onnx.save(m, os.path.join(out, "bad_width.onnx"))
    write_tiny(os.path.join(out, "tiny.onnx"))
    print(f"reference controllers written to {out}")


def write_tiny(path: str) -> None:
    """A contract-conformant controller of a few nodes (one joint): the loader fuzzer's seed, small so
    each execution is cheap."""
    from onnx import TensorProto, helper
    kind = C.KIND_DIRECT_DISTILLATION
    meta = C.metadata_for(kind, C.chain_geometry("tiny", [0.2, 0.2]), L.controller_state_layout(kind, 1),
                          L.controller_control_layout(kind))
    w = helper.make_tensor("w", TensorProto.FLOAT, [2, 7], [0.1] * 14)
    g = helper.make_graph([helper.make_node("MatMul", ["control", "w"], ["m"]),
                           helper.make_node("Tanh", ["m"], ["t"]),
                           helper.make_node("Add", ["state", "t"], ["next_state"])], "tiny",
                          [helper.make_tensor_value_info("state", TensorProto.FLOAT, ["batch", 7]),
                           helper.make_tensor_value_info("control", TensorProto.FLOAT, ["batch", 2])],
                          [helper.make_tensor_value_info("next_state", TensorProto.FLOAT, ["batch", 7])],
                          initializer=[w])
    m = helper.make_model(g, opset_imports=[helper.make_opsetid("", 9)])
    m.ir_version = 7
    for k, v in meta.items():
        p = m.metadata_props.add()
        p.key, p.value = k, v
    onnx.save(m, path)
    # A small domain (8 points) to go with it, so domain fuzzing also runs on small inputs.
    import numpy as np
    from swimkit.export.domain import build_domain
    states = np.random.default_rng(0).normal(size=(64, 7))
    build_domain(states, pca_dim=2, max_points=8).save(os.path.splitext(path)[0] + ".domain")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "build/runtime/models")
