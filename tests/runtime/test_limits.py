"""The limits the header states, through the binding: the binding's constants are the header's, and
each limit is enforced at its stated value (endless and unreadable files, a school's goal, threads,
avoidance, directions)."""
import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
HEADER = ROOT / "runtime_cpp" / "include" / "swimkit" / "swimkit.h"


def _f32_above(v):
    return float(np.nextafter(np.float32(v), np.float32(np.inf)))


def _f32_below(v):
    return float(np.nextafter(np.float32(v), np.float32(0)))


def test_binding_constants_are_the_headers(runtime):
    from swimkit.runtime import _native as N
    defines = re.findall(r"^#define SWK_(\w+) ([-+0-9.eE]+)[uf]?\b", HEADER.read_text(), re.M)
    assert len(defines) >= 19
    for name, value in defines:
        assert hasattr(N, name), f"_native lacks SWK_{name}"
        assert np.float32(getattr(N, name)) == np.float32(float(value)), name


@pytest.mark.parametrize("path", ["/dev/zero", "/proc/self/mem"])
def test_endless_and_special_files_are_io_errors(runtime, path):
    if not Path(path).exists():
        pytest.skip(f"no {path} here")
    with pytest.raises(runtime.SwimkitError) as e:
        runtime.Controller.load(path)
    from swimkit.runtime import _native as N
    assert e.value.status == N.IO_ERROR and path in str(e.value)
    if path == "/dev/zero":
        assert "SWK_MAX_MODEL_BYTES" in str(e.value)


def test_limits_at_their_stated_values(models, runtime):
    from swimkit.runtime import _native as N
    c = runtime.Controller.load(models / "dd.onnx", intra_op_threads=N.MAX_INTRA_OP_THREADS)
    with pytest.raises(runtime.SwimkitError, match="SWK_MAX_INTRA_OP_THREADS"):
        runtime.Controller.load(models / "dd.onnx", intra_op_threads=N.MAX_INTRA_OP_THREADS + 1)
    w = runtime.World()
    fish = w.add_swimmer(c)
    school = w.create_school()
    lim = N.POSITION_LIMIT
    w.set_school_goal(school, lim, -lim)
    for x, y, axis in ((2 * lim, 0.0, "x"), (0.0, -2 * lim, "y")):
        with pytest.raises(runtime.SwimkitError, match=f"{axis} beyond SWK_POSITION_LIMIT") as e:
            w.set_school_goal(school, x, y)
        assert e.value.status == N.INVALID_ARGUMENT
        with pytest.raises(runtime.SwimkitError, match=f"{axis} beyond SWK_POSITION_LIMIT"):
            w.set_goal(fish, x, y, 0.5)
    w.set_avoidance(fish, N.MAX_AVOID_WEIGHT, N.MAX_AVOID_DISTANCE)
    with pytest.raises(runtime.SwimkitError, match="SWK_MAX_AVOID_WEIGHT"):
        w.set_avoidance(fish, _f32_above(N.MAX_AVOID_WEIGHT), 1.0)
    with pytest.raises(runtime.SwimkitError, match="SWK_MAX_AVOID_DISTANCE"):
        w.set_avoidance(fish, 1.0, _f32_above(N.MAX_AVOID_DISTANCE))
    with pytest.raises(runtime.SwimkitError, match="SWK_MIN_DISTANCE"):
        w.set_avoidance(fish, 1.0, N.MIN_DISTANCE)
    w.set_direction(fish, N.MIN_DIRECTION_LENGTH, 0.0, 0.5)
    with pytest.raises(runtime.SwimkitError, match="SWK_MIN_DIRECTION_LENGTH"):
        w.set_direction(fish, _f32_below(N.MIN_DIRECTION_LENGTH), 0.0, 0.5)
    with pytest.raises(runtime.SwimkitError, match="SWK_MIN_DIRECTION_LENGTH"):
        w.add_half_plane(_f32_below(N.MIN_DIRECTION_LENGTH), 0.0, -5.0)
    path = np.zeros((N.MAX_PATH_POINTS + 1, 2), np.float32)
    w.set_path(fish, path[:-1], 0.5)
    with pytest.raises(runtime.SwimkitError, match="SWK_MAX_PATH_POINTS"):
        w.set_school_path(school, path)
    w.step(N.MAX_STEP_DT)
    w.close()
    c.close()
