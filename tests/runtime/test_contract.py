"""The contract checker accepts the reference controllers and rejects what Barracuda/Sentis cannot import."""
import onnx
import pytest
import torch
from onnx import TensorProto, helper

from swimkit import layouts as L
from swimkit.export import contract as C
from swimkit.export.checker import ContractError, assert_conforms, check_controller
from swimkit.export.reference_models import reference_geometry
from swimkit.export.writer import export_controller
from swimkit.layouts import Layout


@pytest.mark.parametrize("name", ["dd.onnx", "mm.onnx", "mm_large.onnx"])
@pytest.mark.parametrize("profile", ["barracuda", "sentis"])
def test_reference_controllers_conform(models, name, profile):
    assert check_controller(str(models / name), profile) == []


def test_reference_graphs_use_plain_ops_and_opset9(models):
    m = onnx.load(str(models / "dd.onnx"))
    assert [o.version for o in m.opset_import if o.domain in ("", "ai.onnx")] == [9]
    ops = {n.op_type for n in m.graph.node}
    assert "LSTM" not in ops and {"Gemm", "Sigmoid", "Tanh"} <= ops
    meta = {p.key: p.value for p in m.metadata_props}
    assert meta[C.META_KIND] == C.KIND_DIRECT_DISTILLATION
    assert Layout.parse(meta[C.META_STATE_LAYOUT])[3] == ("joint_angles", 5, 4)
    geom = C.geometry_parse(meta[C.META_LINKS], meta[C.META_JOINTS])
    assert len(geom.links) == 5 and geom.joints[0].parent == 0


def _meta(**over):
    kind = C.KIND_DIRECT_DISTILLATION
    meta = C.metadata_for(kind, C.chain_geometry("t", [0.2, 0.2]), L.controller_state_layout(kind, 1),
                          L.controller_control_layout(kind))
    meta.update(over)
    return meta


def _graph_model(nodes, inputs, outputs, opset=9, meta=None, inits=()):
    g = helper.make_graph(nodes, "g", inputs, outputs, initializer=list(inits))
    m = helper.make_model(g, opset_imports=[helper.make_opsetid("", opset)])
    m.ir_version = 7
    for k, v in (meta or _meta()).items():
        p = m.metadata_props.add()
        p.key, p.value = k, v
    return m


def _io(width_state=7, batch="batch"):
    ins = [helper.make_tensor_value_info("state", TensorProto.FLOAT, [batch, width_state]),
           helper.make_tensor_value_info("control", TensorProto.FLOAT, [batch, 2])]
    outs = [helper.make_tensor_value_info("next_state", TensorProto.FLOAT, [batch, width_state])]
    return ins, outs


def _findings(model, profile="barracuda"):
    return " | ".join(map(str, check_controller(model, profile)))


def test_minimal_handwritten_model_conforms():
    ins, outs = _io()
    assert check_controller(_graph_model([helper.make_node("Identity", ["state"], ["next_state"])], ins, outs)) == []


def test_rejects_forbidden_ops_opsets_and_shapes():
    ins, outs = _io()
    lstm = _graph_model([helper.make_node("Identity", ["state"], ["next_state"]),
                         helper.make_node("Einsum", ["state", "state"], ["e"], equation="bi,bi->b")],
                        ins, outs, opset=12)
    text = _findings(lstm)
    assert "Einsum is forbidden" in text and "opset 12 outside barracuda" in text
    assert "opset" not in _findings(_graph_model([helper.make_node("Identity", ["state"], ["next_state"])],
                                                 ins, outs, opset=12), "sentis")
    ins_fixed, outs_fixed = _io(batch=1)
    assert "dynamic batch axis" in _findings(
        _graph_model([helper.make_node("Identity", ["state"], ["next_state"])], ins_fixed, outs_fixed))
    ins_w, outs_w = _io(width_state=8)
    assert "width must be 7" in _findings(
        _graph_model([helper.make_node("Identity", ["state"], ["next_state"])], ins_w, outs_w))
    # A rank-5 intermediate.
    shape = helper.make_tensor("shape", TensorProto.INT64, [5], [-1, 7, 1, 1, 1])
    r5 = _graph_model([helper.make_node("Reshape", ["state", "shape"], ["r"]),
                       helper.make_node("Identity", ["state"], ["next_state"])], ins, outs, inits=[shape])
    assert "rank 5 > 4" in _findings(r5)
    # Squeeze with axes as an input (opset 13 style) even inside an allowed opset range.
    axes = helper.make_tensor("axes", TensorProto.INT64, [1], [1])
    sq = _graph_model([helper.make_node("Unsqueeze", ["state", "axes"], ["u"]),
                       helper.make_node("Identity", ["state"], ["next_state"])], ins, outs, opset=13, inits=[axes])
    assert "axes as an input" in _findings(sq, "sentis")


def test_rejects_bad_metadata():
    ins, outs = _io()
    node = [helper.make_node("Identity", ["state"], ["next_state"])]
    assert "missing 'swimkit.links'" in _findings(
        _graph_model(node, ins, outs, meta={k: v for k, v in _meta().items() if k != C.META_LINKS}))
    assert "version '5'" in _findings(_graph_model(node, ins, outs, meta=_meta(**{C.META_CONTRACT_VERSION: "5"})))
    # Version-1 to -3 direct-distillation and motion-matching files mean the same under version 4.
    for old in ("1", "2", "3"):
        assert _findings(_graph_model(node, ins, outs, meta=_meta(**{C.META_CONTRACT_VERSION: old}))) == ""
    # A speed range without its desired_speed slice, and a bad range with one.
    assert "present exactly when" in _findings(_graph_model(node, ins, outs,
                                                            meta=_meta(**{C.META_SPEED_RANGE: "0.1,0.5"})))
    speed = _meta(**{C.META_CONTROL_LAYOUT: "target_direction:0:2;desired_speed:2:1",
                     C.META_SPEED_RANGE: "0.5,0.1"})
    ins3 = [ins[0], helper.make_tensor_value_info("control", TensorProto.FLOAT, ["batch", 3])]
    assert "0 < low <= high" in _findings(_graph_model(node, ins3, outs, meta=speed))
    assert "defined from version 3" in _findings(_graph_model(
        node, ins3, outs, meta={**speed, C.META_SPEED_RANGE: "0.1,0.5", C.META_CONTRACT_VERSION: "2"}))
    assert "unknown kind" in _findings(_graph_model(node, ins, outs, meta=_meta(**{C.META_KIND: "teleport"})))
    assert "joint_angles" in _findings(_graph_model(
        node, ins, outs, meta=_meta(**{C.META_STATE_LAYOUT: "root_linear_velocity:0:2;root_angular_velocity:2:1;"
                                                            "com_velocity:3:2;joint_angles:5:2"})))


def test_torch_lstm_op_is_rejected_and_lstmcell_accepted(tmp_path):
    """nn.LSTM exports as the ONNX LSTM op (forbidden); nn.LSTMCell as Gemm/Sigmoid/Tanh (accepted)."""
    class WithLSTM(torch.nn.Module):
        def __init__(self):
            super().__init__()
            self.lstm = torch.nn.LSTM(7, 7, batch_first=True)

        def forward(self, state, control):
            y, _ = self.lstm(state.unsqueeze(1))
            return y[:, 0]

    class WithCell(torch.nn.Module):
        def __init__(self):
            super().__init__()
            self.cell = torch.nn.LSTMCell(9, 7)

        def forward(self, state, control):
            zero = state * 0.0  # explicit h/c: a cell left to make its own zeros exports Shape/ConstantOfShape
            h, _ = self.cell(torch.cat([state, control], 1), (zero, zero))
            return h

    meta = _meta()
    with pytest.raises(ContractError, match="LSTM is forbidden"):
        export_controller(WithLSTM(), str(tmp_path / "lstm.onnx"), meta)
    path = export_controller(WithCell(), str(tmp_path / "cell.onnx"), meta)
    assert_conforms(path)


def test_geometry_roundtrip():
    g = reference_geometry(3)
    back = C.geometry_parse(C.links_format(g.links), C.joints_format(g.joints))
    assert [l.name for l in back.links] == [l.name for l in g.links]
    assert back.joints[2].anchor == pytest.approx(g.joints[2].anchor)
