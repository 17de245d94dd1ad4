"""The committed native plugins, read from their files: the Linux plugin asks for no glibc newer than
2.28 and no libstdc++ (mk/unity.mk builds it with zig cc for x86_64-linux-gnu.2.28), each plugin
exports exactly the functions of swimkit.h, and the Windows DLL is stripped. The version reader is
shown to catch a library built here against this machine's newer glibc."""
import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "unity_package"
LINUX = PACKAGE / "Plugins" / "Linux" / "x86_64" / "libswimkit.so"
WINDOWS = PACKAGE / "Plugins" / "Windows" / "x86_64" / "swimkit.dll"
HEADER = ROOT / "runtime_cpp" / "include" / "swimkit" / "swimkit.h"
# Ubuntu 20.04 (glibc 2.31) and RHEL 8 (glibc 2.28, GCC 8: GLIBCXX_3.4.25) are the oldest editor hosts.
MAX_GLIBC = (2, 28)
MAX_GLIBCXX = (3, 4, 25)
# The ONNX Runtime package's library (make unity-test unpacks it; its SONAME is what libswimkit needs).
UNITY_ORT = ROOT / "build" / "unity" / "onnxruntime-unity" / "package" / "Plugins" / "Linux" / "x64" / "libonnxruntime.so"


def objdump(*args) -> str:
    return subprocess.run(["objdump", *args], check=True, capture_output=True, text=True).stdout


def symbol_versions(path: Path) -> dict:
    """{"GLIBC": [(2, 17), ...], "GLIBCXX": [...], ...}: the versions the library's imports ask for."""
    found = {}
    for line in objdump("-T", str(path)).splitlines():
        if "*UND*" not in line:
            continue
        m = re.search(r"\b(GLIBC|GLIBCXX|CXXABI)_([0-9.]+)\b", line)
        if m:
            found.setdefault(m.group(1), set()).add(tuple(int(x) for x in m.group(2).split(".")))
    return {k: sorted(v) for k, v in found.items()}


def too_new(path: Path) -> list:
    """The imported symbol versions above the baseline, as "GLIBC_2.34" strings; libstdc++ at all."""
    v = symbol_versions(path)
    out = [f"GLIBC_{'.'.join(map(str, x))}" for x in v.get("GLIBC", []) if x > MAX_GLIBC]
    out += [f"GLIBCXX_{'.'.join(map(str, x))}" for x in v.get("GLIBCXX", []) if x > MAX_GLIBCXX]
    return out


def dynamic(path: Path, tag: str) -> list:
    return [line.split()[1] for line in objdump("-p", str(path)).splitlines() if line.split()[:1] == [tag]]


def header_functions() -> list:
    text = HEADER.read_text()
    return sorted(set(re.findall(r"SWK_EXPORT\s[^(;]*?\b(swk_[a-z0-9_]+)\(", text)))


def test_the_header_parse_finds_the_functions():
    names = header_functions()
    assert "swk_api_version" in names and "swk_world_step" in names and len(names) > 40


def test_linux_plugin_needs_glibc_2_28_at_most_and_no_libstdcxx():
    versions = symbol_versions(LINUX)
    assert versions.get("GLIBC"), "no GLIBC versions read: objdump -T found no imports"
    assert too_new(LINUX) == [], f"{LINUX.name} needs {too_new(LINUX)} (newest allowed: GLIBC_2.28)"
    needed = dynamic(LINUX, "NEEDED")
    assert not [n for n in needed if n.startswith(("libstdc++", "libgcc_s"))], needed
    assert "GLIBCXX" not in versions and "CXXABI" not in versions


def test_the_version_check_catches_a_newer_glibc(tmp_path):
    """pthread_once is versioned GLIBC_2.34 in a library linked against this machine's glibc (2.36)."""
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler")
    src = tmp_path / "once.c"
    src.write_text("#include <pthread.h>\nstatic pthread_once_t o = PTHREAD_ONCE_INIT;\nstatic void f(void) {}\n"
                   "int call_once(void) { return pthread_once(&o, f); }\n")
    lib = tmp_path / "libonce.so"
    subprocess.run([cc, "-shared", "-fPIC", "-o", str(lib), str(src)], check=True)
    assert "GLIBC_2.34" in too_new(lib)


def test_linux_plugin_finds_onnxruntime_by_the_packages_soname():
    """libswimkit needs libonnxruntime.so.1 through $ORIGIN; the ONNX Runtime package ships libonnxruntime.so
    whose SONAME is libonnxruntime.so.1, so the library SwimkitLibrary preloads satisfies it (LoadingOrderTests)."""
    assert dynamic(LINUX, "RUNPATH") == ["$ORIGIN"]
    ort = [n for n in dynamic(LINUX, "NEEDED") if "onnxruntime" in n]
    assert ort == ["libonnxruntime.so.1"]
    if not UNITY_ORT.exists():
        pytest.skip("the ONNX Runtime package is unpacked by make unity-test")
    assert dynamic(UNITY_ORT, "SONAME") == ort
    assert too_new(UNITY_ORT) == [], "the ONNX Runtime package's own library needs a newer glibc"


def test_linux_plugin_exports_exactly_the_header():
    exported = sorted({line.split()[-1] for line in objdump("-T", str(LINUX)).splitlines()
                       if " DF " in line and "*UND*" not in line})
    assert exported == header_functions()


def windows_exports(path: Path) -> list:
    out, table = [], False
    for line in objdump("-p", str(path)).splitlines():
        if "[Ordinal/Name Pointer] Table" in line:
            table = True
            continue
        if table:
            m = re.match(r"\s*\[\s*\d+\]\s+(\S+)", line)
            if not m:
                break
            out.append(m.group(1))
    return sorted(out)


def test_windows_plugin_exports_exactly_the_header_and_is_stripped():
    assert windows_exports(WINDOWS) == header_functions()
    sections = objdump("-h", str(WINDOWS))
    assert ".debug" not in sections, "swimkit.dll carries debug sections: strip it"
    imports = re.findall(r"DLL Name: (\S+)", objdump("-p", str(WINDOWS)))
    assert "onnxruntime.dll" in imports
    assert not [i for i in imports if i.lower().startswith(("libstdc++", "libgcc", "libwinpthread"))], imports


MODEL = ROOT / "models" / "five_link" / "direct_distillation.onnx"


@pytest.fixture(scope="module")
def linux_player(tmp_path_factory):
    """<Game>_Data/Plugins with the committed plugin and the ONNX Runtime package's libonnxruntime.so as it
    ships (no libonnxruntime.so.1), and tests/unity/linux_player_load.c built against the header."""
    if not UNITY_ORT.exists():
        pytest.skip("the ONNX Runtime package is unpacked by make unity-test")
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler")
    root = tmp_path_factory.mktemp("player")
    plugins = root / "Game_Data" / "Plugins"
    plugins.mkdir(parents=True)
    shutil.copy(LINUX, plugins / "libswimkit.so")
    shutil.copy(UNITY_ORT, plugins / "libonnxruntime.so")
    exe = root / "linux_player_load"
    subprocess.run([cc, "-O1", f"-I{HEADER.parents[1]}", str(Path(__file__).parent / "linux_player_load.c"),
                    "-o", str(exe), "-ldl"], check=True)
    return exe, plugins


def run_player(linux_player, mode):
    exe, plugins = linux_player
    env = {k: v for k, v in __import__("os").environ.items() if k != "LD_LIBRARY_PATH"}
    return subprocess.run([str(exe), mode, str(plugins), str(MODEL)], capture_output=True, text=True, env=env, timeout=120)


def test_linux_player_layout_loads_through_the_preload_and_exits_cleanly(linux_player):
    """The preload (ONNX Runtime by its path, as SwimkitLibrary does) lets the plugin find the package's
    libonnxruntime.so by its SONAME; after both are unloaded the process exits 0 (a plugin whose static
    destructors outlive its unload crashes here at exit)."""
    r = run_player(linux_player, "preload")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "a swimmer stepped 30 frames" in r.stdout


def test_linux_player_layout_without_the_preload_cannot_find_onnxruntime(linux_player):
    r = run_player(linux_player, "plain")
    assert r.returncode == 3, r.stdout + r.stderr
    assert "libonnxruntime.so.1" in r.stdout


def wine_binary():
    return shutil.which("wine") or shutil.which("wine64") or next(
        (p for p in ("/usr/lib/wine/wine64",) if Path(p).exists()), None)


def test_windows_player_layout_under_wine(tmp_path):
    """The committed swimkit.dll in <Game>_Data/Plugins/x86_64 beside the ONNX Runtime package's
    onnxruntime.dll, with a decoy System32\\onnxruntime.dll (tests/unity/windows_player.sh: the preload
    uses the Plugins copy and runs a controller; without it a plain search never finds that copy)."""
    import tarfile
    gcc, wine = shutil.which("x86_64-w64-mingw32-gcc-posix"), wine_binary()
    tgz = ROOT / "third_party" / "com.github.asus4.onnxruntime-0.4.9.tgz"
    if not gcc or not wine or not tgz.exists():
        pytest.skip("needs mingw-w64 and wine64 (make unity-plugin-windows installs them) and the ONNX Runtime package")
    player = tmp_path / "player"
    plugins = player / "Game_Data" / "Plugins" / "x86_64"
    plugins.mkdir(parents=True)
    with tarfile.open(tgz) as t:
        member = t.getmember("package/Plugins/Windows/x64/onnxruntime.dll")
        (plugins / "onnxruntime.dll").write_bytes(t.extractfile(member).read())
    shutil.copy(WINDOWS, plugins / "swimkit.dll")
    shutil.copy(MODEL, player / MODEL.name)
    shutil.copy(MODEL.with_suffix(".domain"), player / MODEL.with_suffix(".domain").name)
    here = Path(__file__).parent
    subprocess.run([gcc, "-O2", "-static", f"-I{HEADER.parents[1]}", str(here / "windows_player_load.c"),
                    "-o", str(player / "Game.exe")], check=True)
    decoy = tmp_path / "decoy-onnxruntime.dll"
    subprocess.run([gcc, "-O2", "-shared", "-s", str(here / "windows_decoy_ort.c"), "-o", str(decoy)], check=True)
    r = subprocess.run(["bash", str(here / "windows_player.sh"), wine, str(tmp_path / "prefix"), str(player),
                        str(decoy), MODEL.name], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    assert "onnxruntime.dll mapped from C:\\windows\\system32" in r.stdout  # the decoy is there to be avoided
    assert "windows player layout: passed" in r.stdout
