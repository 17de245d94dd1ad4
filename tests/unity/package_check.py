"""Validates a Unity (UPM) package folder and writes missing .meta files.

Takes the package root (default unity_package/); hands on a list of problems, one string each:
  - package.json: well-formed JSON with name (reverse-domain, lower case), semver version, unity
    (YYYY.N, 2022.3 or newer), displayName, description, and samples whose paths exist under Samples~/;
  - every .asmdef: well-formed JSON with a name, unique across the package, whose references name
    package asmdefs or Unity's own (UnityEngine.* / UnityEditor.*);
  - .meta files: every file and folder Unity imports (not hidden, not ending in '~', not inside such a
    folder) has one; every .meta has fileFormatVersion 2 and a 32-hex-digit guid, unique; no .meta is
    left without its asset, except those of the build outputs the package's .gitignore lists;
  - each .meta names the importer Unity gives its asset (MonoImporter for .cs, ...);
  - references (.asset files, scripts' defaultReferences) name GUIDs of the package; each shipped
    controller asset holds its model and a domain; SwimmerBody and SwimSchool default to the asset
    default.txt names;
  - native plugin .meta files (Plugins/): a PluginImporter that enables exactly the platform its folder
    names (Linux x86_64 or Windows x86_64), for the editor and the player.
`python package_check.py [root]` prints the problems (exit 1 if any); `--write-metas` first creates
missing .meta files with fresh GUIDs (plugin metas with their platform settings) and points each shipped
controller asset at the domain file it reads.
"""
from __future__ import annotations

import json
import re
import sys
import uuid
from pathlib import Path
from typing import List, Optional

PLUGIN_PLATFORMS = {  # folder under Plugins/ -> (editor OS, player platform key)
    "Linux/x86_64": ("Linux", "Linux64"),
    "Windows/x86_64": ("Windows", "Win64"),
}
PLAYER_KEYS = ("Android", "Linux64", "OSXUniversal", "Win", "Win64", "iOS")


def imported(path: Path, root: Path) -> bool:
    """Whether Unity imports path: no part is hidden or ends in '~' (Samples~, Documentation~)."""
    parts = path.relative_to(root).parts
    return not any(p.startswith(".") or p.endswith("~") for p in parts) and path.suffix != ".meta"


def ignored_outputs(root: Path) -> List[str]:
    gi = root / ".gitignore"
    if not gi.exists():
        return []
    return [l.strip().lstrip("/") for l in gi.read_text().splitlines() if l.strip() and not l.startswith("#")]


def plugin_meta(guid: str, folder: str) -> str:
    os_name, player = PLUGIN_PLATFORMS[folder]
    lines = ["fileFormatVersion: 2", f"guid: {guid}", "PluginImporter:", "  externalObjects: {}",
             "  serializedVersion: 2", "  iconMap: {}", "  executionOrder: {}", "  defineConstraints: []",
             "  isPreloaded: 0", "  isOverridable: 1", "  isExplicitlyReferenced: 0", "  validateReferences: 1",
             "  platformData:", "  - first:", "      : Any", "    second:", "      enabled: 0", "      settings: {}",
             "  - first:", "      Any: ", "    second:", "      enabled: 0", "      settings: {}",
             "  - first:", "      Editor: Editor", "    second:", "      enabled: 1", "      settings:",
             "        CPU: x86_64", "        DefaultValueInitialized: true", f"        OS: {os_name}"]
    for key in PLAYER_KEYS:
        on = key == player
        lines += ["  - first:", f"      Standalone: {key}" if key not in ("Android", "iOS") else f"      {key}: {key}",
                  "    second:", f"      enabled: {1 if on else 0}", "      settings:",
                  f"        CPU: {'x86_64' if on else 'None'}"]
    lines += ["  userData: ", "  assetBundleName: ", "  assetBundleVariant: ", ""]
    return "\n".join(lines)


IMPORTERS = {".cs": "MonoImporter", ".asmdef": "AssemblyDefinitionImporter", ".md": "TextScriptImporter",
             ".bytes": "TextScriptImporter", ".txt": "TextScriptImporter", ".json": "PackageManifestImporter",
             ".asset": "NativeFormatImporter"}


def importer_for(path: Path) -> str:
    """The importer Unity gives a path (folders and unknown files: DefaultImporter)."""
    return "DefaultImporter" if path.is_dir() or path.suffix not in IMPORTERS else IMPORTERS[path.suffix]


def default_meta(guid: str, path: Path) -> str:
    importer = importer_for(path)
    head = f"fileFormatVersion: 2\nguid: {guid}\n" + ("folderAsset: yes\n" if path.is_dir() else "") + f"{importer}:\n"
    if importer == "MonoImporter":
        body = ("  externalObjects: {}\n  serializedVersion: 2\n  defaultReferences: []\n  executionOrder: 0\n"
                "  icon: {instanceID: 0}\n")
    else:
        body = "  externalObjects: {}\n"
    return head + body + "  userData: \n  assetBundleName: \n  assetBundleVariant: \n"


def plugin_folder(path: Path, root: Path) -> str | None:
    rel = path.relative_to(root).as_posix()
    for folder in PLUGIN_PLATFORMS:
        if rel.startswith(f"Plugins/{folder}/") and path.suffix in (".so", ".dll"):
            return folder
    return None


def expected_assets(root: Path) -> List[Path]:
    """Every path Unity imports, plus the ignored build outputs (tracked metas, files may be absent)."""
    paths = [p for p in sorted(root.rglob("*")) if imported(p, root)]
    for pattern in ignored_outputs(root):
        if "*" not in pattern:
            p = root / pattern
            if p not in paths:
                paths.append(p)
    return paths


def write_metas(root: Path) -> List[Path]:
    written = []
    for p in expected_assets(root):
        meta = p.with_name(p.name + ".meta")
        if meta.exists():
            continue
        guid = uuid.uuid4().hex
        folder = plugin_folder(p, root)
        meta.write_text(plugin_meta(guid, folder) if folder else default_meta(guid, p))
        written.append(meta)
    return written


def check_package_json(root: Path, problems: List[str]) -> None:
    pj = root / "package.json"
    try:
        data = json.loads(pj.read_text())
    except (OSError, ValueError) as e:
        problems.append(f"{pj}: not readable JSON ({e})")
        return
    if not re.fullmatch(r"[a-z0-9-]+(\.[a-z0-9-]+){2,}", str(data.get("name", ""))):
        problems.append(f"{pj}: name {data.get('name')!r} is not a lower-case reverse-domain name")
    if not re.fullmatch(r"\d+\.\d+\.\d+(-[0-9A-Za-z.-]+)?", str(data.get("version", ""))):
        problems.append(f"{pj}: version {data.get('version')!r} is not semver")
    m = re.fullmatch(r"(\d{4})\.(\d+)", str(data.get("unity", "")))
    if not m or (int(m.group(1)), int(m.group(2))) < (2022, 3):
        problems.append(f"{pj}: unity {data.get('unity')!r} is not 2022.3 or newer")
    for key in ("displayName", "description"):
        if not isinstance(data.get(key), str) or not data[key].strip():
            problems.append(f"{pj}: {key} is missing")
    for i, s in enumerate(data.get("samples", [])):
        path = s.get("path", "") if isinstance(s, dict) else ""
        if not path.startswith("Samples~/") or not (root / path).is_dir():
            problems.append(f"{pj}: samples[{i}].path {path!r} is not a folder under Samples~/")
        elif not any((root / path).glob("*.cs")):
            problems.append(f"{pj}: samples[{i}] ({path}) holds no script")


def check_asmdefs(root: Path, problems: List[str]) -> None:
    asmdefs = {}
    for p in sorted(root.rglob("*.asmdef")):
        try:
            data = json.loads(p.read_text())
        except ValueError as e:
            problems.append(f"{p}: not well-formed JSON ({e})")
            continue
        name = data.get("name")
        if not isinstance(name, str) or not name:
            problems.append(f"{p}: no name")
        elif name in asmdefs:
            problems.append(f"{p}: name {name} is also used by {asmdefs[name]}")
        else:
            asmdefs[name] = p
    for p in sorted(root.rglob("*.asmdef")):
        try:
            refs = json.loads(p.read_text()).get("references", [])
        except ValueError:
            continue
        for r in refs:
            if r not in asmdefs and not r.startswith(("UnityEngine.", "UnityEditor.")):
                problems.append(f"{p}: reference {r!r} is neither a package asmdef nor Unity's")


GUID_RE = re.compile(r"^guid: ([0-9a-f]{32})\s*$", re.M)


def check_metas(root: Path, problems: List[str]) -> None:
    expected = expected_assets(root)
    guids = {}
    for p in expected:
        meta = p.with_name(p.name + ".meta")
        if not meta.exists():
            problems.append(f"{p.relative_to(root)}: no .meta file")
            continue
        text = meta.read_text()
        if not text.startswith("fileFormatVersion: 2\n"):
            problems.append(f"{meta.relative_to(root)}: does not start with fileFormatVersion: 2")
        m = GUID_RE.search(text)
        if not m:
            problems.append(f"{meta.relative_to(root)}: no 32-hex-digit guid")
            continue
        if m.group(1) in guids:
            problems.append(f"{meta.relative_to(root)}: guid {m.group(1)} is also {guids[m.group(1)]}")
        guids[m.group(1)] = meta.relative_to(root).as_posix()
        if p.exists() and p.is_dir() != ("folderAsset: yes" in text):
            problems.append(f"{meta.relative_to(root)}: folderAsset does not match a {'folder' if p.is_dir() else 'file'}")
        folder = plugin_folder(p, root)
        if not folder and p.exists() and f"\n{importer_for(p)}:\n" not in text:
            problems.append(f"{meta.relative_to(root)}: not a {importer_for(p)}")
        if folder:
            check_plugin_meta(meta, text, folder, problems, root)
    wanted = {p.with_name(p.name + ".meta") for p in expected}
    for meta in sorted(root.rglob("*.meta")):
        if imported(meta.with_suffix(""), root) and meta not in wanted:
            problems.append(f"{meta.relative_to(root)}: .meta without its asset")


def check_plugin_meta(meta: Path, text: str, folder: str, problems: List[str], root: Path) -> None:
    os_name, player = PLUGIN_PLATFORMS[folder]
    rel = meta.relative_to(root)
    if "PluginImporter:" not in text:
        problems.append(f"{rel}: not a PluginImporter")
        return
    blocks = re.split(r"\n  - first:\n", text)
    enabled = {}
    for b in blocks[1:]:
        key = b.splitlines()[0].strip()
        on = re.search(r"enabled: (\d)", b)
        enabled[key] = (on and on.group(1) == "1", b)
    editor = enabled.get("Editor: Editor")
    if not editor or not editor[0] or f"OS: {os_name}" not in editor[1] or "CPU: x86_64" not in editor[1]:
        problems.append(f"{rel}: the editor is not enabled for {os_name} x86_64")
    for key, (on, b) in enabled.items():
        is_player = key.split(": ")[-1] == player
        if key.startswith(("Standalone:", "Android:", "iOS:")) and on != is_player:
            problems.append(f"{rel}: {key} is {'enabled' if on else 'disabled'}; only {player} should be")
        if is_player and "CPU: x86_64" not in b:
            problems.append(f"{rel}: {key} CPU is not x86_64")
    if not any(k.endswith(player) for k in enabled):
        problems.append(f"{rel}: no {player} player entry")


REF_RE = re.compile(r"\{fileID: (\d+), guid: ([0-9a-f]{32}), type: (\d)\}")
CONTROLLERS = "Runtime/Resources/Swimkit/Controllers"
# Components whose `controller` field defaults (MonoImporter defaultReferences) to the shipped default asset.
DEFAULTED_COMPONENTS = ("Runtime/Components/SwimmerBody.cs", "Runtime/Components/SwimSchool.cs")


def shipped_domain(folder: Path, controller: str) -> Optional[Path]:
    """The domain file a shipped controller reads, as ShippedControllers.DomainBytes resolves it: its own
    (<controller>.domain.bytes) when shipped, else its swimmer's (the name up to the last '_')."""
    own = folder / f"{controller}.domain.bytes"
    swimmer = folder / f"{controller.rsplit('_', 1)[0]}.domain.bytes"
    return own if own.exists() else swimmer if swimmer.exists() else None


def wire_controller_domains(root: Path) -> List[Path]:
    """Point each shipped controller asset's domainFile at the domain it reads (shipped_domain); returns
    the assets it changed."""
    changed = []
    folder = root / CONTROLLERS
    for asset in sorted(folder.glob("*.asset")):
        domain = shipped_domain(folder, asset.stem)
        meta = domain.with_name(domain.name + ".meta") if domain else None
        m = GUID_RE.search(meta.read_text()) if meta and meta.exists() else None
        if not m:
            continue
        text = asset.read_text()
        wired = re.sub(r"^(  domainFile: \{fileID: 4900000, guid: )[0-9a-f]{32}", r"\g<1>" + m.group(1), text, flags=re.M)
        if wired != text:
            asset.write_text(wired)
            changed.append(asset)
    return changed


def check_references(root: Path, problems: List[str]) -> None:
    """Every reference in a .asset file or in a script's defaultReferences names a GUID of this package;
    each shipped controller asset holds its own model and a domain; the components default to the asset
    default.txt names."""
    guids = {}
    for meta in root.rglob("*.meta"):
        m = GUID_RE.search(meta.read_text())
        if m and imported(meta.with_suffix(""), root):
            guids[m.group(1)] = meta.with_suffix("").relative_to(root).as_posix()
    sources = [p for p in root.rglob("*.asset") if imported(p, root)]
    sources += [p for p in root.rglob("*.cs.meta") if imported(p.with_suffix(""), root)]
    for src in sorted(sources):
        for file_id, guid, _ in REF_RE.findall(src.read_text()):
            if guid not in guids:
                problems.append(f"{src.relative_to(root)}: references guid {guid}, which is no asset of the package")
    folder = root / CONTROLLERS
    for asset in sorted(folder.glob("*.asset")):
        refs = dict(re.findall(r"^  (m_Script|modelFile|domainFile): \{fileID: \d+, guid: ([0-9a-f]{32})", asset.read_text(), re.M))
        rel = asset.relative_to(root)
        if guids.get(refs.get("m_Script", "")) != "Runtime/Components/ControllerAsset.cs":
            problems.append(f"{rel}: m_Script is not ControllerAsset.cs")
        if guids.get(refs.get("modelFile", "")) != f"{CONTROLLERS}/{asset.stem}.onnx.bytes":
            problems.append(f"{rel}: modelFile is not {asset.stem}.onnx.bytes")
        want_domain = shipped_domain(folder, asset.stem)
        if want_domain is None:
            problems.append(f"{rel}: neither {asset.stem}.domain.bytes nor its swimmer's domain is shipped")
        elif guids.get(refs.get("domainFile", "")) != f"{CONTROLLERS}/{want_domain.name}":
            problems.append(f"{rel}: domainFile is not {want_domain.name}, the domain ShippedControllers reads"
                            " (python tests/unity/package_check.py --write-metas)")
    default_txt = folder / "default.txt"
    if default_txt.exists():
        want = f"{CONTROLLERS}/{default_txt.read_text().strip()}.asset"
        for comp in DEFAULTED_COMPONENTS:
            meta = root / (comp + ".meta")
            if not meta.exists():
                continue
            m = re.search(r"^  - controller: \{fileID: 11400000, guid: ([0-9a-f]{32}), type: 2\}", meta.read_text(), re.M)
            got = guids.get(m.group(1)) if m else None
            if got != want:
                problems.append(f"{comp}.meta: the controller field defaults to {got}, not {want} (default.txt)")


def validate(root: Path) -> List[str]:
    problems: List[str] = []
    if not (root / "package.json").exists():
        return [f"{root}: no package.json"]
    check_package_json(root, problems)
    check_asmdefs(root, problems)
    check_metas(root, problems)
    check_references(root, problems)
    return problems


def main(argv: List[str]) -> int:
    args = [a for a in argv if not a.startswith("--")]
    root = Path(args[0] if args else Path(__file__).resolve().parents[2] / "unity_package")
    if "--write-metas" in argv:
        for m in write_metas(root) + wire_controller_domains(root):
            print(f"wrote {m}")
    problems = validate(root)
    for p in problems:
        print(p)
    print(f"{root}: {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
