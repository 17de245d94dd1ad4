"""Writes the reference controllers the runtime's tests, benchmarks and pictures use, plus two
contract-violating files, into one folder (default build/runtime/models)."""
import os
import sys

import onnx

from swimkit.export import contract as C
from swimkit.export import reference_models as R


def main(out: str) -> None:
    os.makedirs(out, exist_ok=True)
    R.write_direct_distillation(os.path.join(out, "dd.onnx"))
    R.write_direct_distillation(os.path.join(out, "dd_drift.onnx"), drift=0.15)
    R.write_motion_matching(os.path.join(out, "mm.onnx"))
    R.write_motion_matching(os.path.join(out, "mm_drift.onnx"), drift=0.15)
    # The benchmark's "realistic size" motion-matching controller: 8 experts of 256 units.
    R.write_motion_matching(os.path.join(out, "mm_large.onnx"), experts=8, hidden=256)
    m = onnx.load(os.path.join(out, "dd.onnx"))
    del m.metadata_props[:]
    onnx.save(m, os.path.join(out, "bad_no_metadata.onnx"))
    m = onnx.load(os.path.join(out, "dd.onnx"))
    for p in m.metadata_props:
        if p.key == C.META_CONTROL_LAYOUT:
            p.value = "target_direction:0:2;extra:2:1"
    onnx.save(m, os.path.join(out, "bad_width.onnx"))
    print(f"reference controllers written to {out}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "build/runtime/models")
