"""unity_package/ validates (package.json, asmdefs, .meta files, plugin import settings), and the
validator catches each kind of breakage in a copy of it."""
import json
import re
import shutil
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
import package_check  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
PACKAGE = REPO / "unity_package"


def test_package_validates():
    assert package_check.validate(PACKAGE) == []


@pytest.fixture
def copy(tmp_path):
    root = tmp_path / "unity_package"
    shutil.copytree(PACKAGE, root)
    assert package_check.validate(root) == []
    return root


def problems_after(root, edit):
    edit(root)
    return package_check.validate(root)


def test_broken_meta_guid_fails(copy):
    meta = copy / "Runtime/Core/World.cs.meta"
    meta.write_text(meta.read_text().replace("guid: ", "guid: zz", 1))
    assert any("World.cs.meta: no 32-hex-digit guid" in p for p in package_check.validate(copy))


def test_truncated_meta_fails(copy):
    (copy / "Runtime/Core/World.cs.meta").write_text("guid: 0123\n")
    problems = package_check.validate(copy)
    assert any("World.cs.meta: does not start with fileFormatVersion" in p for p in problems)


def test_duplicate_guid_fails(copy):
    a, b = copy / "Runtime/Core/World.cs.meta", copy / "Runtime/Core/School.cs.meta"
    guid = package_check.GUID_RE.search(a.read_text()).group(1)
    b.write_text(package_check.GUID_RE.sub(f"guid: {guid}", b.read_text()))
    assert any("is also" in p and guid in p for p in package_check.validate(copy))


def test_missing_and_orphan_meta_fail(copy):
    (copy / "Runtime/Core/World.cs.meta").unlink()
    (copy / "Runtime/Core/Gone.cs.meta").write_text((copy / "Runtime/Core/School.cs.meta").read_text())
    problems = package_check.validate(copy)
    assert "Runtime/Core/World.cs: no .meta file" in problems
    assert any("Gone.cs.meta: .meta without its asset" in p for p in problems)


def test_new_file_without_meta_fails_and_write_metas_fixes_it(copy):
    (copy / "Runtime/Core/Extra.cs").write_text("// new\n")
    assert "Runtime/Core/Extra.cs: no .meta file" in package_check.validate(copy)
    assert package_check.write_metas(copy) == [copy / "Runtime/Core/Extra.cs.meta"]
    assert package_check.validate(copy) == []


def test_wrong_importer_fails(copy):
    meta = copy / "Runtime/Core/World.cs.meta"
    meta.write_text(meta.read_text().replace("MonoImporter:", "DefaultImporter:"))
    assert any("World.cs.meta: not a MonoImporter" in p for p in package_check.validate(copy))


def test_bad_package_json_fails(copy):
    pj = copy / "package.json"
    data = json.loads(pj.read_text())
    data.update(name="Swimkit", version="1.0", unity="2021.3")
    data["samples"][0]["path"] = "Samples~/Nowhere"
    pj.write_text(json.dumps(data))
    problems = " | ".join(package_check.validate(copy))
    for what in ("reverse-domain", "not semver", "not 2022.3 or newer", "samples[0].path"):
        assert what in problems
    pj.write_text("{ not json")
    assert any("not readable JSON" in p for p in package_check.validate(copy))


def test_bad_asmdef_fails(copy):
    core = copy / "Runtime/Core/Swimkit.Core.asmdef"
    data = json.loads(core.read_text())
    data["references"].append("Swimkit.Nothing")
    core.write_text(json.dumps(data))
    (copy / "Runtime/Components/Swimkit.Components.asmdef").write_text(json.dumps({"name": "Swimkit.Core"}))
    problems = " | ".join(package_check.validate(copy))
    assert "'Swimkit.Nothing' is neither" in problems
    assert "name Swimkit.Core is also used" in problems


def test_plugin_meta_for_the_wrong_platform_fails(copy):
    meta = copy / "Plugins/Linux/x86_64/libswimkit.so.meta"
    text = meta.read_text()
    text = text.replace("OS: Linux", "OS: Windows")
    text = text.replace("      Standalone: Win64\n    second:\n      enabled: 0", "      Standalone: Win64\n    second:\n      enabled: 1")
    meta.write_text(text)
    problems = " | ".join(package_check.validate(copy))
    assert "editor is not enabled for Linux" in problems
    assert "Standalone: Win64 is enabled" in problems


def test_the_default_controller_is_the_best_scoring_shipped_one():
    """default.txt names the five_link controller whose body evaluation (the card beside it, written by
    make evaluate-all) misses fewer targets, as make unity-plugin's `swimkit evaluate-best` picks it."""
    from swimkit.evaluate.model import best_scoring
    models = [PACKAGE.parent / "models" / "five_link" / f"{k}.onnx" for k in ("motion_matching", "direct_distillation")]
    names = {str(models[0]): "five_link_mm", str(models[1]): "five_link_dd"}
    default = (PACKAGE / "Runtime" / "Resources" / "Swimkit" / "Controllers" / "default.txt").read_text().strip()
    assert default == names[best_scoring([str(m) for m in models])]


def test_shipped_controller_assets_and_the_components_defaults():
    """A ControllerAsset per shipped controller, and SwimmerBody / SwimSchool default to default.txt's."""
    folder = PACKAGE / package_check.CONTROLLERS
    names = sorted(p.stem for p in folder.glob("*.asset"))
    assert names == sorted(p.name[: -len(".onnx.bytes")] for p in folder.glob("*.onnx.bytes"))
    assert (folder / "default.txt").read_text().strip() in names


def test_each_shipped_controller_reads_its_models_domain():
    """The domain a shipped controller reads (its own file, else its swimmer's) is the one published
    beside its model in models/five_link; the swimmer's one file is shipped only when both controllers
    share it."""
    folder = PACKAGE / package_check.CONTROLLERS
    published = {"five_link_dd": REPO / "models" / "five_link" / "direct_distillation.domain",
                 "five_link_mm": REPO / "models" / "five_link" / "motion_matching.domain"}
    for name, domain in published.items():
        assert package_check.shipped_domain(folder, name).read_bytes() == domain.read_bytes(), name
    shared = (folder / "five_link.domain.bytes").exists()
    assert shared == (published["five_link_dd"].read_bytes() == published["five_link_mm"].read_bytes())


def test_a_controller_wired_to_another_file_fails_and_write_metas_rewires_it(copy):
    dd = copy / package_check.CONTROLLERS / "five_link_dd.asset"
    right = dd.read_text()
    model = re.search(r"modelFile: \{fileID: 4900000, guid: ([0-9a-f]{32})", right).group(1)
    dd.write_text(re.sub(r"(domainFile: \{fileID: 4900000, guid: )[0-9a-f]{32}", r"\g<1>" + model, right))
    assert "five_link_dd.asset: domainFile is not" in " | ".join(package_check.validate(copy))
    assert package_check.wire_controller_domains(copy) == [dd]
    assert dd.read_text() == right
    assert package_check.validate(copy) == []


def test_a_dangling_reference_fails(copy):
    asset = copy / package_check.CONTROLLERS / "five_link_mm.asset"
    asset.write_text(re.sub(r"(modelFile: \{fileID: 4900000, guid: )[0-9a-f]{32}", r"\g<1>" + "0" * 32, asset.read_text()))
    problems = " | ".join(package_check.validate(copy))
    assert "five_link_mm.asset: references guid " + "0" * 32 in problems
    assert "five_link_mm.asset: modelFile is not five_link_mm.onnx.bytes" in problems


def test_components_defaulting_to_another_controller_fail(copy):
    folder = copy / package_check.CONTROLLERS
    default = (folder / "default.txt").read_text().strip()
    other = "five_link_mm" if default == "five_link_dd" else "five_link_dd"
    (folder / "default.txt").write_text(other + "\n")
    problems = package_check.validate(copy)
    assert any("SwimmerBody.cs.meta: the controller field defaults to" in p and f"{other}.asset" in p for p in problems)
