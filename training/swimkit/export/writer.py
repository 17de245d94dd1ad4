"""Write a torch controller as a contract-conformant ONNX file (+ its feasible-domain sidecar).

The training pipeline calls `export_controller`; the tests call it on the reference controllers.
"""
from __future__ import annotations

import os
from typing import Dict, Optional

import onnx
import torch

from swimkit.layouts import Layout

from . import contract as C
from .checker import assert_conforms
from .domain import Domain


def _output_names(kind: str, recurrent: int):
    if kind == C.KIND_GAIT_POLICY:
        names = [C.OUTPUT_ACTION]
    else:
        names = [C.OUTPUT_STATE]
    if recurrent:
        names.append(C.OUTPUT_RECURRENT)
    if kind == C.KIND_MOTION_MATCHING:
        names.append(C.OUTPUT_TRAJECTORY)
    return names


def export_controller(module: torch.nn.Module, path: str, metadata: Dict[str, str],
                      domain: Optional[Domain] = None, opset: int = 9,
                      profile: str = "barracuda") -> str:
    """Export `module(state, control[, recurrent_in])` to `path` and check it against the contract.

    `module` must return its outputs in contract order: next_state (action for a gait policy),
    then recurrent_out when it has recurrent state, then future_trajectory for motion matching.
    Normalisation belongs inside `module` so that it is folded into the graph.
    """
    kind = metadata[C.META_KIND]
    s = Layout.parse(metadata[C.META_STATE_LAYOUT]).total
    c = Layout.parse(metadata[C.META_CONTROL_LAYOUT]).total
    r = Layout.parse(metadata.get(C.META_RECURRENT_LAYOUT, "")).total
    args = [torch.zeros(2, s), torch.zeros(2, c)]
    names = [C.INPUT_STATE, C.INPUT_CONTROL]
    if r:
        args.append(torch.zeros(2, r))
        names.append(C.INPUT_RECURRENT)
    outs = _output_names(kind, r)
    meta = dict(metadata)
    if domain is not None:
        if domain.mean.size != s:
            raise ValueError(f"domain has {domain.mean.size} features, state has {s}")
        side = os.path.splitext(os.path.basename(path))[0] + ".domain"
        domain.save(os.path.join(os.path.dirname(path) or ".", side))
        meta[C.META_DOMAIN_FILE] = side
    module = module.eval()
    # Written beside the target and moved there only once it conforms: a failed export never leaves a
    # non-conforming file under the final name.
    tmp = os.path.join(os.path.dirname(path) or ".", f".{os.path.basename(path)}.tmp{os.getpid()}")
    with torch.no_grad():
        torch.onnx.export(module, tuple(args), tmp, input_names=names, output_names=outs,
                          dynamic_axes={n: {0: C.BATCH_DIM} for n in names + outs},
                          opset_version=opset, dynamo=False, do_constant_folding=True)
    model = onnx.load(tmp)
    # The exporter may leave widths symbolic behind a Reshape; the contract fixes them, so write them.
    widths = {C.INPUT_STATE: s, C.INPUT_CONTROL: c, C.INPUT_RECURRENT: r, C.OUTPUT_STATE: s,
              C.OUTPUT_RECURRENT: r, C.OUTPUT_ACTION: Layout.parse(metadata.get(C.META_ACTION_LAYOUT, "")).total,
              C.OUTPUT_TRAJECTORY: C.TRAJECTORY_SAMPLE_WIDTH * len(
                  [t for t in metadata.get(C.META_FUTURE_TIMES, "").split(",") if t])}
    for vi in list(model.graph.input) + list(model.graph.output):
        dims = vi.type.tensor_type.shape.dim
        if vi.name in widths and len(dims) == 2:
            dims[0].dim_param = C.BATCH_DIM
            dims[1].dim_value = widths[vi.name]
    del model.metadata_props[:]
    for k, v in sorted(meta.items()):
        p = model.metadata_props.add()
        p.key, p.value = k, v
    model.producer_name = "swimkit"
    try:
        assert_conforms(model, profile)
        onnx.save(model, tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path
