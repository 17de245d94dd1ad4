"""Shared by the distillation tests: the scripts of studies/distil, loaded as modules by file name."""
import importlib.util
from pathlib import Path

import pytest

STUDIES = Path(__file__).resolve().parents[2] / "studies" / "distil"


@pytest.fixture(scope="session")
def distil_study():
    """``distil_study("heading_feedback")``: studies/distil/heading_feedback.py as a module."""
    def load(name: str):
        spec = importlib.util.spec_from_file_location(name, STUDIES / f"{name}.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return mod
    return load
