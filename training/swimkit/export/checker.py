"""Automatic contract checker: does an ONNX controller obey docs/controller_contract.md and stay within
what Unity Barracuda (profile "barracuda") or Sentis (profile "sentis") import?

    swimkit check-controller model.onnx [more.onnx ...] [--profile barracuda|sentis]
    python -m swimkit.export.checker model.onnx [...]         (the same)
"""
from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from typing import Dict, List, Union

import onnx
from onnx import TensorProto

from swimkit import layouts as L
from swimkit.layouts import Layout

from . import contract as C

# Plain ops both importers handle. Anything else is rejected: Barracuda silently replaces unknown ops
# with Identity, which would make a wrong controller look like it loaded.
ALLOWED_OPS = frozenset("""
Add Sub Mul Div Neg Abs Sqrt Pow Exp Log Reciprocal Min Max Clip Sum Mean
MatMul Gemm Relu LeakyRelu Elu Selu Sigmoid Tanh Softmax Softplus HardSigmoid
Concat Split Slice Reshape Flatten Transpose Squeeze Unsqueeze Identity Constant
ReduceSum ReduceMean ReduceMax ReduceMin Cast Floor Ceil Sin Cos
""".split())
# Named with the reason, so an exporter change that introduces one gets a precise message.
FORBIDDEN_OPS: Dict[str, str] = {
    "LSTM": "write the cell out as Gemm/Sigmoid/Tanh and pass h/c through recurrent_in/out",
    "GRU": "not imported by Barracuda", "RNN": "not imported by Barracuda",
    "Einsum": "replaced by Identity in Barracuda", "LayerNormalization": "replaced by Identity in Barracuda",
    "Scan": "control flow is not imported", "Loop": "control flow is not imported",
    "If": "control flow is not imported", "GatherElements": "replaced by Identity in Barracuda",
    "CumSum": "replaced by Identity in Barracuda",
}
AXES_AS_ATTRIBUTE_OPS = ("Squeeze", "Unsqueeze", "ReduceSum", "ReduceMean", "ReduceMax", "ReduceMin")
PROFILES = {"barracuda": (7, 9), "sentis": (7, 15)}
MAX_RANK = 4


@dataclass
class Finding:
    where: str
    message: str

    def __str__(self) -> str:
        return f"{self.where}: {self.message}"


class ContractError(ValueError):
    def __init__(self, findings: List[Finding]):
        super().__init__("controller violates the contract:\n  " + "\n  ".join(map(str, findings)))
        self.findings = findings


def _shape(vi) -> List[Union[int, str, None]]:
    t = vi.type.tensor_type
    if not t.HasField("shape"):
        return []
    return [d.dim_value if d.HasField("dim_value") else (d.dim_param or None) for d in t.shape.dim]


def _check_io(vi, width: int, where: str, out: List[Finding]) -> None:
    if vi.type.tensor_type.elem_type != TensorProto.FLOAT:
        out.append(Finding(where, f"'{vi.name}' must be float32"))
    shape = _shape(vi)
    if len(shape) != 2:
        out.append(Finding(where, f"'{vi.name}' must be rank 2 [batch, {width}], got {shape}"))
        return
    if isinstance(shape[0], int):
        out.append(Finding(where, f"'{vi.name}' axis 0 must be the dynamic batch axis, got {shape[0]}"))
    if shape[1] != width:
        out.append(Finding(where, f"'{vi.name}' width must be {width} (from the layout), got {shape[1]}"))


def _check_layout(text: str, key: str, out: List[Finding]) -> Layout:
    try:
        layout = Layout.parse(text)
    except ValueError:
        out.append(Finding(key, f"cannot parse layout {text!r} (want name:offset:size;...)"))
        return Layout()
    off = 0
    for name, o, s in layout:
        if o != off or s <= 0:
            out.append(Finding(key, f"slice '{name}' must start at {off} with a positive size"))
        off = o + s
    if len(set(layout.names)) != len(layout.names):
        out.append(Finding(key, "duplicate slice names"))
    return layout


def _want_slices(layout: Layout, want: Layout, key: str, out: List[Finding]) -> None:
    for name, _, size in want:
        if layout.size(name) != size:
            out.append(Finding(key, f"slice '{name}' must have size {size}"))


def _number(meta: Dict[str, str], key: str, out: List[Finding], ok, rule: str) -> float:
    try:
        x = float(meta[key])
        if math.isfinite(x) and ok(x):
            return x
    except ValueError:
        pass
    out.append(Finding(key, f"must be {rule}, got {meta[key]!r}"))
    return 0.0


def _check_gait_policy(meta: Dict[str, str], n: int, state: Layout, control: Layout,
                       out: List[Finding]) -> int:
    """The gait_policy extras; returns the action width (0 when it cannot be read)."""
    missing = [k for k in C.REQUIRED_GAIT_META if k not in meta]
    for key in missing:
        out.append(Finding("metadata", f"missing '{key}' (required for {C.KIND_GAIT_POLICY})"))
    if L.LAST_ACTION in state and state.size(L.LAST_ACTION) != n:
        out.append(Finding(C.META_STATE_LAYOUT, f"slice '{L.LAST_ACTION}' must have size {n}"))
    if missing:
        return 0
    action = _check_layout(meta[C.META_ACTION_LAYOUT], C.META_ACTION_LAYOUT, out)
    _want_slices(action, L.action_layout(n), C.META_ACTION_LAYOUT, out)
    clock_hz = _number(meta, C.META_GAIT_CLOCK_HZ, out, lambda x: x >= 0, "a frequency >= 0")
    _number(meta, C.META_ACTION_SMOOTHING, out, lambda x: 0 < x <= 1, "a number in (0, 1]")
    if (clock_hz > 0) != (L.GAIT_CLOCK in control):
        out.append(Finding(C.META_CONTROL_LAYOUT, f"'{L.GAIT_CLOCK}' (size 2) is present exactly when "
                                                  f"{C.META_GAIT_CLOCK_HZ} > 0"))
    elif clock_hz > 0 and control.size(L.GAIT_CLOCK) != 2:
        out.append(Finding(C.META_CONTROL_LAYOUT, f"slice '{L.GAIT_CLOCK}' must have size 2"))
    if C.META_GAIT_CLOCK_BASE in meta:
        _number(meta, C.META_GAIT_CLOCK_BASE, out, lambda x: 0 <= x < 1, "a share in [0, 1)")
        if not (clock_hz > 0 and L.DESIRED_SPEED in control):
            out.append(Finding(C.META_GAIT_CLOCK_BASE, f"only with a gait clock and a '{L.DESIRED_SPEED}' slice"))
        version = meta[C.META_CONTRACT_VERSION]
        if version.isdigit() and int(version) < C.GAIT_CLOCK_BASE_SINCE:
            out.append(Finding(C.META_CONTRACT_VERSION, f"'{C.META_GAIT_CLOCK_BASE}' is defined from version "
                                                        f"{C.GAIT_CLOCK_BASE_SINCE}"))
    return action.total


def _check_speed_input(meta: Dict[str, str], control: Layout, out: List[Finding]) -> None:
    """``desired_speed`` (size 1, version >= 3) comes exactly with a ``low,high`` speed range."""
    has_slice, has_range = L.DESIRED_SPEED in control, C.META_SPEED_RANGE in meta
    if has_slice != has_range:
        out.append(Finding(C.META_SPEED_RANGE, f"present exactly when the control has '{L.DESIRED_SPEED}'"))
    if has_slice and control.size(L.DESIRED_SPEED) != 1:
        out.append(Finding(C.META_CONTROL_LAYOUT, f"slice '{L.DESIRED_SPEED}' must have size 1"))
    if has_slice and meta[C.META_CONTRACT_VERSION].isdigit() and int(meta[C.META_CONTRACT_VERSION]) < C.DESIRED_SPEED_SINCE:
        out.append(Finding(C.META_CONTRACT_VERSION, f"'{L.DESIRED_SPEED}' is defined from version "
                                                    f"{C.DESIRED_SPEED_SINCE}"))
    if has_range:
        try:
            lo, hi = (float(x) for x in meta[C.META_SPEED_RANGE].split(","))
            ok = 0.0 < lo <= hi < math.inf
        except ValueError:
            ok = False
        if not ok:
            out.append(Finding(C.META_SPEED_RANGE, f"must be 'low,high' m/s with 0 < low <= high, "
                                                   f"got {meta[C.META_SPEED_RANGE]!r}"))


def _check_metadata(meta: Dict[str, str], out: List[Finding]) -> Dict[str, object]:
    for key in C.REQUIRED_META:
        if key not in meta:
            out.append(Finding("metadata", f"missing '{key}'"))
    if any(k not in meta for k in C.REQUIRED_META):
        return {}
    version = meta[C.META_CONTRACT_VERSION]
    kind = meta[C.META_KIND]
    if version not in map(str, C.READABLE_VERSIONS):
        out.append(Finding(C.META_CONTRACT_VERSION, f"version {version!r} is not one of "
                                                    f"{', '.join(map(str, C.READABLE_VERSIONS))}"))
    elif kind == C.KIND_GAIT_POLICY and int(version) < C.GAIT_POLICY_SINCE:
        out.append(Finding(C.META_CONTRACT_VERSION, f"{C.KIND_GAIT_POLICY} files are defined from version "
                                                    f"{C.GAIT_POLICY_SINCE}; this one says {version!r}"))
    if kind not in C.KINDS:
        out.append(Finding(C.META_KIND, f"unknown kind {kind!r}"))
    _number(meta, C.META_CONTROL_RATE, out, lambda x: x > 0, "a positive number")
    try:
        geom = C.geometry_parse(meta[C.META_LINKS], meta[C.META_JOINTS])
    except ValueError:
        out.append(Finding("geometry", "cannot parse links/joints"))
        geom = C.Geometry("", [], [])
    if not geom.links:
        out.append(Finding(C.META_LINKS, "at least the root link is required"))
    for j in geom.joints:
        if not (0 <= j.parent < len(geom.links) and j.parent < j.child < len(geom.links)):
            out.append(Finding(C.META_JOINTS, f"joint '{j.name}': parent must precede child, both valid links"))
        if not j.lower < j.upper:
            out.append(Finding(C.META_JOINTS, f"joint '{j.name}': lower limit must be below upper"))
    n = len(geom.joints)
    state = _check_layout(meta[C.META_STATE_LAYOUT], C.META_STATE_LAYOUT, out)
    _want_slices(state, L.body_state_layout(n), C.META_STATE_LAYOUT, out)
    control = _check_layout(meta[C.META_CONTROL_LAYOUT], C.META_CONTROL_LAYOUT, out)
    recurrent = _check_layout(meta.get(C.META_RECURRENT_LAYOUT, ""), C.META_RECURRENT_LAYOUT, out)
    init = [t for t in meta.get(C.META_RECURRENT_INIT, "").split(",") if t]
    if init and len(init) != recurrent.total:
        out.append(Finding(C.META_RECURRENT_INIT, "needs one value per recurrent slot"))
    past = [float(t) for t in filter(None, meta.get(C.META_PAST_TIMES, "").split(","))]
    future = [float(t) for t in filter(None, meta.get(C.META_FUTURE_TIMES, "").split(","))]
    action = 0
    if kind in (C.KIND_DIRECT_DISTILLATION, C.KIND_GAIT_POLICY):
        if control.size(L.TARGET_DIRECTION) != 2:
            out.append(Finding(C.META_CONTROL_LAYOUT, f"needs '{L.TARGET_DIRECTION}' of size 2"))
        _check_speed_input(meta, control, out)
    if kind == C.KIND_GAIT_POLICY:
        action = _check_gait_policy(meta, n, state, control, out)
    if kind == C.KIND_MOTION_MATCHING:
        if not future or any(t <= 0 for t in future) or any(t >= 0 for t in past):
            out.append(Finding(C.META_FUTURE_TIMES, "motion matching needs future times > 0 and past times < 0"))
        w = C.TRAJECTORY_SAMPLE_WIDTH
        if control.size(L.DESIRED_TRAJECTORY) != w * len(future):
            out.append(Finding(C.META_CONTROL_LAYOUT, f"'{L.DESIRED_TRAJECTORY}' must be {w} x future samples"))
        if past and control.size(L.PAST_TRAJECTORY) != w * len(past):
            out.append(Finding(C.META_CONTROL_LAYOUT, f"'{L.PAST_TRAJECTORY}' must be {w} x past samples"))
    return {"kind": kind, "state": state.total, "control": control.total,
            "recurrent": recurrent.total, "future": len(future), "action": action}


def check_controller(model: Union[str, bytes, onnx.ModelProto], profile: str = "barracuda") -> List[Finding]:
    """Every contract violation found (empty when the model conforms)."""
    if profile not in PROFILES:
        raise ValueError(f"unknown profile {profile!r}; one of {sorted(PROFILES)}")
    if isinstance(model, str):
        model = onnx.load(model)
    elif isinstance(model, bytes):
        model = onnx.load_model_from_string(model)
    out: List[Finding] = []
    try:
        onnx.checker.check_model(model)
    except onnx.checker.ValidationError as e:
        out.append(Finding("onnx", f"invalid model: {str(e).splitlines()[0]}"))
    lo, hi = PROFILES[profile]
    for imp in model.opset_import:
        if imp.domain in ("", "ai.onnx"):
            if not lo <= imp.version <= hi:
                out.append(Finding("opset", f"opset {imp.version} outside {profile}'s {lo}..{hi}"))
        else:
            out.append(Finding("opset", f"custom domain '{imp.domain}' is not importable"))
    g = model.graph
    for node in g.node:
        where = f"node '{node.name or node.op_type}'"
        if node.domain not in ("", "ai.onnx"):
            out.append(Finding(where, f"op from custom domain '{node.domain}'"))
        elif node.op_type in FORBIDDEN_OPS:
            out.append(Finding(where, f"{node.op_type} is forbidden: {FORBIDDEN_OPS[node.op_type]}"))
        elif node.op_type not in ALLOWED_OPS:
            out.append(Finding(where, f"{node.op_type} is not in the contract's op set"))
        if node.op_type in AXES_AS_ATTRIBUTE_OPS and len(node.input) > 1:
            out.append(Finding(where, f"{node.op_type} takes axes as an input; the contract wants an attribute"))
    try:
        inferred = onnx.shape_inference.infer_shapes(model)
        for vi in list(inferred.graph.value_info) + list(g.input) + list(g.output):
            if len(_shape(vi)) > MAX_RANK:
                out.append(Finding(f"tensor '{vi.name}'", f"rank {len(_shape(vi))} > {MAX_RANK}"))
    except Exception as e:  # shape inference failing is itself a finding, not a crash
        out.append(Finding("shapes", f"shape inference failed: {e}"))
    meta = {p.key: p.value for p in model.metadata_props}
    dims = _check_metadata(meta, out)
    if not dims:
        return out
    init_names = {i.name for i in g.initializer}
    inputs = {vi.name: vi for vi in g.input if vi.name not in init_names}
    outputs = {vi.name: vi for vi in g.output}
    want_in = {C.INPUT_STATE: dims["state"], C.INPUT_CONTROL: dims["control"]}
    want_out = {C.OUTPUT_STATE: dims["state"]}
    if dims["kind"] == C.KIND_GAIT_POLICY:
        want_out = {C.OUTPUT_ACTION: int(dims["action"])}
    if dims["recurrent"]:
        want_in[C.INPUT_RECURRENT] = dims["recurrent"]
        want_out[C.OUTPUT_RECURRENT] = dims["recurrent"]
    if dims["kind"] == C.KIND_MOTION_MATCHING:
        want_out[C.OUTPUT_TRAJECTORY] = C.TRAJECTORY_SAMPLE_WIDTH * int(dims["future"])
    for names, want, what in ((inputs, want_in, "input"), (outputs, want_out, "output")):
        for name in names:
            if name not in want:
                out.append(Finding(what, f"unexpected {what} '{name}'"))
        for name, width in want.items():
            if name not in names:
                out.append(Finding(what, f"missing {what} '{name}'"))
            else:
                _check_io(names[name], width, what, out)
    return out


def assert_conforms(model, profile: str = "barracuda") -> None:
    findings = check_controller(model, profile)
    if findings:
        raise ContractError(findings)


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("models", nargs="+", metavar="MODEL", help="ONNX controller file(s)")
    ap.add_argument("--profile", default="barracuda", choices=sorted(PROFILES))


def run(args: argparse.Namespace) -> int:
    """Prints each file's findings and a verdict line; 1 when any file violates the contract."""
    bad = 0
    for path in args.models:
        findings = check_controller(path, args.profile)
        for f in findings:
            print(f"  {f}")
        print(f"{path}: {'conforms' if not findings else f'{len(findings)} violation(s)'} ({args.profile})")
        bad += bool(findings)
    return 1 if bad else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(ap)
    return run(ap.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
