"""ONNX export of swimkit controllers: the contract (contract.py), its checker (checker.py), the writer
(writer.py), feasible-domain data (domain.py) and reference controllers for tests (reference_models.py)."""
from .contract import CONTRACT_VERSION  # noqa: F401
