"""Stage 5: ONNX export of swimkit controllers.

Takes trained torch modules (from ``swimkit.distil``; gait policies from ``swimkit.gait``) with their
contract metadata (vector layouts from ``swimkit.layouts``) and training states;
hands on ONNX files and their feasible-domain sidecars that obey docs/controller_contract.md, for the
runtime (``runtime_cpp``, ``swimkit.runtime``) and Unity. Modules: the contract (contract.py), its
checker (checker.py), the writer (writer.py), feasible-domain data (domain.py) and reference
controllers for tests (reference_models.py).
"""
from .contract import CONTRACT_VERSION  # noqa: F401
