"""swimkit outside the checkout: the wheel (``pip wheel .``) installed into a fresh virtual environment in
another folder finds its swimmers from the package's own copy of the configs and evaluates a shipped
controller. The wheel reuses the editable install's build folder, so only packaging runs; the fresh
environment borrows the project environment's dependencies through a .pth file instead of downloading."""
import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LIB = ROOT / "build" / "runtime" / "libswimkit.so"


def test_an_installed_swimkit_finds_its_swimmers_and_evaluates(tmp_path):
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-build-isolation", "--no-deps", "-q",
                    "-w", str(wheels)], check=True, capture_output=True, cwd=ROOT, timeout=900)
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    py = venv / "bin" / "python"
    subprocess.run([str(py), "-m", "pip", "install", "-q", "--no-deps", "--no-index", *map(str, wheels.glob("*.whl"))],
                   check=True, capture_output=True, timeout=600)
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          check=True, capture_output=True, text=True).stdout.strip()
    (Path(site) / "borrowed_dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    work = tmp_path / "elsewhere"
    shipped = work / "models" / "five_link"
    shipped.mkdir(parents=True)
    for name in ("direct_distillation.onnx", "direct_distillation.domain", "gait_policy.pt"):
        shutil.copy(ROOT / "models" / "five_link" / name, shipped / name)
    env = {**os.environ, "SWIMKIT_RUNTIME_LIB": str(LIB)}
    env.pop("SWIMKIT_SWIMMERS", None)
    where = subprocess.run([str(py), "-c", "import swimkit.simulate.swimmer_config as s; print(s.config_dir())"],
                           check=True, capture_output=True, text=True, cwd=work, env=env).stdout.strip()
    assert Path(where).is_relative_to(venv) and (Path(where) / "five_link.yaml").is_file()
    run = subprocess.run([str(venv / "bin" / "swimkit"), "evaluate", "models/five_link/direct_distillation.onnx",
                          "--grid", "24", "--scene-seconds", "3", "--school-seconds", "3", "--school-members", "2",
                          "--reference-frames", "300", "--no-strips", "--quiet"],
                         capture_output=True, text=True, cwd=work, env=env, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    rows = [json.loads(x) for x in run.stdout.splitlines()]
    assert rows[-1]["swimmer"] == "five_link" and "summary" in rows[-1]
    assert (work / "out" / "evaluate" / "five_link" / "direct_distillation" / "evaluation.json").is_file()
