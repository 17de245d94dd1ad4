"""mk/distil.mk: every shipped swimmer keeps its dataset -> DD and dataset -> MM make chains, and the
closed-loop recipe of each kind (a dry run)."""
import json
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


# Where the shipped file was trained with the pose-root tie, its run folder as its card names it
DD_TIED = {"goldfish": "_tie1_s2", "four_link": "_tie1", "five_link": "_tie1_s0"}
MM_TIED = {"alien": "_tie1_s0", "four_link": "_tie1_s0", "goldfish": "_tie1_ask1_beat1_s1",
           "five_link": "_tie1_ask1_beat1_s2"}
# Where it was also trained with the command's pace and the joint beat (--pace-weight, --beat-weight)
MM_PACED = {"goldfish", "five_link"}


@pytest.mark.parametrize("swimmer", SWIMMERS)
def test_each_swimmer_has_the_closed_loop_recipes(swimmer):
    data = "alien_mix2" if swimmer == "alien" else f"{swimmer}_mix"
    dd = dry_run(f"cl-dd-{swimmer}")
    assert f"make-dataset --swimmer {swimmer} --frames 200000 --out datasets/{data}" in dd
    assert "--episode-mix classic=0.5,game=0.3,school=0.2" in dd
    out = f"runs/cl/{data}{DD_TIED.get(swimmer, '')}"
    assert f"closed-loop-dd runs/dd/{data} --out {out} --resume --iterations 4 --control-weight 4" in dd
    assert f"publish-dd {out} --models models" in dd
    assert ("--tie-weight 1" in dd) == (swimmer in DD_TIED)
    mm = dry_run(f"cl-mm-{swimmer}")
    out = f"runs/clmm/{data}{MM_TIED.get(swimmer, '')}"
    assert f"closed-loop-mm runs/mm/{data} --out {out} --resume --iterations 5 --teacher-every-s 1.0" in mm
    assert f"publish-mm {out} --models models" in mm
    assert ("--tie-weight 1" in mm) == (swimmer in MM_TIED)
    assert ("--pace-weight 1 --beat-weight 1" in mm) == (swimmer in MM_PACED)


def test_a_tied_recipe_names_its_shipped_cards_run():
    for swimmer, kind, tied in [(s, "direct_distillation", t) for s, t in DD_TIED.items()] + \
                               [(s, "motion_matching", t) for s, t in MM_TIED.items()]:
        card = json.loads((ROOT / "models" / swimmer / f"{kind}.json").read_text())
        assert "--tie-weight 1" in card["training"]["command"] and tied + " " in card["training"]["command"] + " "
    for swimmer in MM_PACED:
        card = json.loads((ROOT / "models" / swimmer / "motion_matching.json").read_text())
        assert "--pace-weight 1" in card["training"]["command"] and "--beat-weight 1" in card["training"]["command"]


def test_the_closed_loop_recipes_name_the_shipped_cards_seeds():
    # five_link's shipped closed-loop DD: base seed 1 unweighted, closed-loop seed 0 with the tie (its card's command)
    dd = dry_run("cl-dd-five_link")
    assert "--seed 1 --speed-weight 0" in dd and "--seed 0 --tie-weight 1 --quiet" in dd
    assert "--seed 1 --speed-weight 1" in dry_run("cl-dd-alien")
    assert "--seed 2 --tie-weight 1 --quiet" in dry_run("cl-dd-goldfish")
    assert "--seed 2 --tie-weight 1" in dry_run("cl-mm-five_link")
    assert "--seed 1 --tie-weight 1" in dry_run("cl-mm-goldfish")
