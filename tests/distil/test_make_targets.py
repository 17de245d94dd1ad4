"""mk/distil.mk: every shipped swimmer keeps its dataset -> DD and dataset -> MM make chains (a dry run)."""
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SWIMMERS = ("five_link", "four_link", "goldfish", "alien", "four_legged")


def dry_run(target: str) -> str:
    p = subprocess.run(["make", "-n", target], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    return p.stdout


@pytest.mark.parametrize("swimmer", SWIMMERS)
def test_each_swimmer_has_its_dd_and_mm_chains(swimmer):
    dd = dry_run(f"distil-{swimmer}")
    assert f"swimkit.cli distil-dd --dataset datasets/{swimmer} --out runs/dd/{swimmer}" in dd
    assert f"swimkit.cli publish-dd runs/dd/{swimmer} --models models" in dd
    mm = dry_run(f"mm-{swimmer}")
    assert "swimkit.cli distil-mm" in mm and f"runs/mm/{swimmer}" in mm
