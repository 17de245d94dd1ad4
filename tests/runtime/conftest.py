"""Fixtures for the runtime's Python tests: the reference controllers (written once per session) and
the real shared library from build/runtime (built by `make runtime-build`)."""
import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
try:
    import swimkit.export  # noqa: F401
except ImportError:  # running from a checkout without `make setup`'s editable install
    sys.path.insert(0, str(ROOT / "training"))

LIB = ROOT / "build" / "runtime" / "libswimkit.so"


@pytest.fixture(scope="session")
def models(tmp_path_factory):
    """The folder `make runtime-models` writes; written here when a test runs on its own."""
    built = ROOT / "build" / "runtime" / "models"
    if (built / ".written").exists():
        return built
    out = tmp_path_factory.mktemp("models")
    sys.path.insert(0, str(ROOT / "runtime_cpp" / "tools"))
    import write_models
    write_models.main(str(out))
    return out


@pytest.fixture(scope="session")
def runtime():
    if not LIB.exists() and not os.environ.get("SWIMKIT_RUNTIME_LIB"):
        pytest.fail(f"{LIB} is missing: run `make runtime-build` (make test does)")
    import swimkit.runtime as rt
    rt.library()
    return rt
