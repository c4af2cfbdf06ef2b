"""Every example sketch compiles with the Arduino IDE's build engine (arduino-builder), from the
library as the repository holds it (``core/`` linked into a sketchbook's ``libraries/``) and from
its ZIP (installed into a fresh sketchbook), and fits its board; the build options are one file
for C and C++, and a build whose C and C++ files disagree on them does not link."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import tomllib
import zipfile
from pathlib import Path

import pytest

from cfql.mcu import arduino, library
from cfql.mcu import targets as T

REPO = Path(__file__).resolve().parents[2]

#: (example, board): every example on the board it is meant for.
BUILDS = [
    ("ObstacleAvoidance", "arduino:avr:uno"),
    ("Navigation", "arduino:avr:uno"),
    ("LearnedPolicy", "arduino:avr:uno"),
    ("TinyObstacleAvoidance", "arduino:avr:gemma"),
]
#: The options of the Gemma build of Navigation: the size profile with fixed behaviours and
#: without the explore layer (the wall follower), which does not fit there (cfql/behaviours.h).
GEMMA_DEFINES = T.PROFILES[T.TINY_PROFILE].defines
#: The Gemma's program storage (what its bootloader leaves of the ATtiny85's 8 KB).
GEMMA_FLASH = 5310


@pytest.fixture(scope="module")
def repo_libraries(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A sketchbook whose ``libraries/cfql`` is the repository's ``core/`` itself (a link to it),
    as a user installs the library from a clone."""
    libs = tmp_path_factory.mktemp("repo_sketchbook") / "libraries"
    libs.mkdir()
    (libs / "cfql").symlink_to(REPO / "core", target_is_directory=True)
    return libs


def copied_library(tmp_path: Path, options: str) -> Path:
    """A sketchbook with a copy of the repository's ``core/`` whose ``cfql/options.h`` holds
    ``options`` (the lines a user uncomments), as a user sets the options; its ``libraries/``."""
    libs = tmp_path / "sketchbook" / "libraries"
    shutil.copytree(REPO / "core", libs / "cfql",
                    ignore=shutil.ignore_patterns("fuzz", "tests", "scripts"))
    opt = libs / "cfql" / "include" / "cfql" / "options.h"
    text = opt.read_text()
    end = "#endif /* CFQL_OPTIONS_H */"
    assert end in text
    opt.write_text(text.replace(end, options + "\n" + end))
    return libs


def test_every_example_is_built() -> None:
    examples = sorted(p.name for p in (REPO / "core" / "examples").iterdir() if p.is_dir())
    assert examples == sorted({name for name, _ in BUILDS})


@pytest.mark.parametrize("layout", ["repository", "zip"])
@pytest.mark.parametrize(("example", "fqbn"), BUILDS)
def test_example_compiles_and_fits(
    example: str, fqbn: str, layout: str, request: pytest.FixtureRequest, tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    libs = request.getfixturevalue(
        "repo_libraries" if layout == "repository" else "sketchbook_libraries")
    sketchbook_libraries = libs
    sketch = libs / "cfql" / "examples" / example
    b = arduino.compile_sketch(sketch, fqbn, libs, tmp_path / "build")
    with capsys.disabled():
        ram_max = f" of {b.ram_max}" if b.ram_max else ""
        print(f"\n  {example} for {fqbn} ({layout}): flash {b.flash_bytes} of {b.flash_max} B, "
              f"RAM {b.ram_bytes}{ram_max} B")
    assert b.elf.is_file()
    assert 0 < b.flash_bytes <= b.flash_max
    if b.ram_max is not None:
        assert 0 < b.ram_bytes <= b.ram_max
    # The IDE's library discovery resolved `#include <cfql.h>` to the sketchbook's library and
    # compiled the core from it.
    build = tmp_path / "build"
    found = json.loads((build / "includes.cache").read_text())
    assert {"Include": "cfql.h", "Includepath": str(sketchbook_libraries / "cfql" / "src")} in [
        {"Include": e["Include"], "Includepath": e["Includepath"]} for e in found]
    objects = {p.name for p in (build / "libraries" / "cfql").rglob("*.o")}
    assert {"robot_cfql.c.o", "cfql.c.o", "options.c.o"} <= objects


def test_a_sketch_that_does_not_fit_fails(sketchbook_libraries: Path, tmp_path: Path) -> None:
    """The whole robot with the default options does not fit the 5310 bytes the Gemma's
    bootloader leaves: the build must fail, which is what makes every fit above a check."""
    sketch = sketchbook_libraries / "cfql" / "examples" / "Navigation"
    with pytest.raises(arduino.ArduinoBuildError, match="arduino-builder failed"):
        arduino.compile_sketch(sketch, "arduino:avr:gemma", sketchbook_libraries, tmp_path / "b")


def test_navigation_fits_a_bare_attiny85(
    sketchbook_libraries: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    sketch = sketchbook_libraries / "cfql" / "examples" / "Navigation"
    b = arduino.compile_sketch(sketch, "arduino:avr:gemma", sketchbook_libraries, tmp_path / "b",
                               {"upload.maximum_size": "8192"})
    with capsys.disabled():
        print(f"\n  Navigation for a bare ATtiny85 (arduino:avr:gemma, 8 KB): flash "
              f"{b.flash_bytes} of {b.flash_max} B, RAM {b.ram_bytes} B")
    assert GEMMA_FLASH < b.flash_bytes <= 8192
    assert b.ram_bytes < 512


def test_the_options_file_builds_c_and_cpp_alike(
    sketchbook_libraries: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The size profile with the behaviours' parameters fixed and without the explore layer,
    set in the library's cfql/options.h (the docs' recipe), builds the sketch (C++) and the core
    (C) with the same options: the image is the one that every file given the same -D flags
    gives, and the whole robot, linked with the IDE's -flto, fits the Gemma's 5310 bytes."""
    sketch = sketchbook_libraries / "cfql" / "examples" / "Navigation"
    bare = {"upload.maximum_size": "8192"}  # The fit to the Gemma is checked last.
    flags = arduino.compile_sketch(sketch, "arduino:avr:gemma", sketchbook_libraries,
                                   tmp_path / "flags", bare, defines=GEMMA_DEFINES)
    lines = "\n".join(f"#define {d.replace('=', ' ')}" for d in GEMMA_DEFINES)
    libs = copied_library(tmp_path, lines)
    b = arduino.compile_sketch(libs / "cfql" / "examples" / "Navigation", "arduino:avr:gemma",
                               libs, tmp_path / "file", bare)
    with capsys.disabled():
        print(f"\n  Navigation for arduino:avr:gemma, size profile, fixed behaviours, no "
              f"explore layer: flash "
              f"{b.flash_bytes} of {b.flash_max} B, RAM {b.ram_bytes} B")
    assert (b.flash_bytes, b.ram_bytes) == (flags.flash_bytes, flags.ram_bytes)
    assert b.flash_bytes <= GEMMA_FLASH
    assert b.ram_bytes < 256


def test_c_and_cpp_files_that_disagree_on_the_options_do_not_link(
    sketchbook_libraries: Path, tmp_path: Path
) -> None:
    """The old recipe, -D flags in compiler.c.extra_flags only, gave the sketch (C++) the default
    struct layouts and the core (C) the fixed ones (259 B of RAM instead of 175 B, and a fixed
    field that could still be set). It must not link, and the error names the options the
    sketch saw."""
    sketch = sketchbook_libraries / "cfql" / "examples" / "Navigation"
    prefs = {"compiler.c.extra_flags": " ".join(f"-D{d}" for d in GEMMA_DEFINES),
             "upload.maximum_size": "8192"}
    with pytest.raises(arduino.ArduinoBuildError,
                       match="undefined reference to `cfql_options_size0_fixed0_qbits16"):
        arduino.compile_sketch(sketch, "arduino:avr:gemma", sketchbook_libraries, tmp_path / "b",
                               prefs)


def test_the_options_check_costs_no_flash_and_no_ram(
    sketchbook_libraries: Path, tmp_path: Path
) -> None:
    """The whole robot builds to the same flash and RAM with the options check as without it
    (CFQL_OPTIONS_NO_CHECK), and the check is in the image's symbols but in no loaded section."""
    sketch = sketchbook_libraries / "cfql" / "examples" / "Navigation"
    with_check = arduino.compile_sketch(sketch, "arduino:avr:uno", sketchbook_libraries,
                                        tmp_path / "with")
    without = arduino.compile_sketch(sketch, "arduino:avr:uno", sketchbook_libraries,
                                     tmp_path / "without", defines=("CFQL_OPTIONS_NO_CHECK",))
    assert (with_check.flash_bytes, with_check.ram_bytes) == (without.flash_bytes,
                                                              without.ram_bytes)
    symbols = subprocess.run(["avr-nm", str(with_check.elf)], capture_output=True, text=True,
                             check=True).stdout
    assert " A cfql_options_size0_fixed0_qbits16_qshift10_spin1_sched0" in symbols
    assert "cfql_options_" not in subprocess.run(
        ["avr-nm", str(without.elf)], capture_output=True, text=True, check=True).stdout
    sections = subprocess.run(["avr-objdump", "-h", str(with_check.elf)], capture_output=True,
                              text=True, check=True).stdout
    flags = sections[sections.index(".debug_cfql_options"):].splitlines()[1]
    assert "ALLOC" not in flags and "LOAD" not in flags


SETS_A_FIXED_FIELD = """#include <cfql.h>
cfql_robot_cfql_t robot;
void setup() {
    cfql_robot_cfql_params_t p = cfql_robot_cfql_default_params();
    p.avoid_level = 60;  /* A behaviour parameter: compile-time with CFQL_FIXED_BEHAVIOURS. */
    cfql_robot_cfql_init(&robot, &p);
}
void loop() {}
"""


def test_a_fixed_field_cannot_be_set_when_the_options_file_fixes_it(tmp_path: Path) -> None:
    """With CFQL_FIXED_BEHAVIOURS in cfql/options.h the sketch sees the core's params type, so
    setting a fixed field is a compile error (with the old recipe it compiled and was ignored);
    the same sketch compiles with the default options."""
    sketch = tmp_path / "SetsAFixedField"
    sketch.mkdir()
    (sketch / "SetsAFixedField.ino").write_text(SETS_A_FIXED_FIELD)
    default = copied_library(tmp_path / "default", "")
    arduino.compile_sketch(sketch, "arduino:avr:uno", default, tmp_path / "b0")
    fixed = copied_library(tmp_path / "fixed", "#define CFQL_FIXED_BEHAVIOURS 1")
    with pytest.raises(arduino.ArduinoBuildError, match=r"p\.avoid_level = 60"):
        arduino.compile_sketch(sketch, "arduino:avr:uno", fixed, tmp_path / "b1")


def _policy_rows() -> dict[str, list[list[int]]]:
    """The tables of the LearnedPolicy example's policy.h, as ``cfql export`` wrote them."""
    text = (REPO / "core" / "examples" / "LearnedPolicy" / "policy.h").read_text()
    tables = {}
    for name, body in re.findall(r"cfql_policy_(\w+)_q\[9\]\[3\][^=]*= \{(.*?)\};", text, re.S):
        tables[name] = [[int(v) for v in re.findall(r"(\d+)u", row)]
                        for row in re.findall(r"\{([^{}]*)\}", body)]
    return tables


def test_the_shipped_policy_is_what_cfql_export_writes() -> None:
    """LearnedPolicy's policy.h is byte for byte the header `cfql export` writes for its tables
    (a CFQL policy learned with the fig8 actions): the sketch reads the exporter's format, with
    its fixed point (CFQL_POLICY_Q_SHIFT) and action set (CFQL_POLICY_SPIN)."""
    import numpy as np

    from cfql.policy import Policy, c_header

    text = (REPO / "core" / "examples" / "LearnedPolicy" / "policy.h").read_text()
    tables = {k: np.array(v, dtype=np.uint16) for k, v in _policy_rows().items()}
    assert c_header(Policy("cfql", tables, {"actions": "fig8"})) == text
    assert "#define CFQL_POLICY_Q_SHIFT 10" in text and "#define CFQL_POLICY_SPIN 1" in text


def test_learned_policy_loads_from_flash_at_every_q_value_width(
    sketchbook_libraries: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """LearnedPolicy builds with 16-bit and with 8-bit q-values (set in cfql/options.h), its
    exported tables stay in flash (.text, not copied to RAM), and the 8-bit build's learner is
    the 27 bytes of q-values smaller."""
    sketch = sketchbook_libraries / "cfql" / "examples" / "LearnedPolicy"
    wide = arduino.compile_sketch(sketch, "arduino:avr:uno", sketchbook_libraries,
                                  tmp_path / "q16")
    libs = copied_library(tmp_path, "#define CFQL_CFQL_Q_BITS 8\n#define CFQL_Q_SHIFT 4")
    narrow = arduino.compile_sketch(libs / "cfql" / "examples" / "LearnedPolicy",
                                    "arduino:avr:uno", libs, tmp_path / "q8")
    with capsys.disabled():
        print(f"\n  LearnedPolicy for arduino:avr:uno: 16-bit q-values flash {wide.flash_bytes} B, "
              f"RAM {wide.ram_bytes} B; 8-bit {narrow.flash_bytes} B, RAM {narrow.ram_bytes} B")
    assert wide.ram_bytes - narrow.ram_bytes == 27
    for b in (wide, narrow):
        table = subprocess.run(["avr-objdump", "-t", str(b.elf)], capture_output=True,
                               text=True, check=True).stdout
        for name in ("avoid", "seek"):
            line = next(x for x in table.splitlines() if f"cfql_policy_{name}_q" in x)
            assert " .text\t" in line, line  # In flash: 27 words of PROGMEM.
            assert int(line.split("\t")[1].split()[0], 16) == 54
    # The 8-bit build shifts the avoid table right until its largest value fits a byte; the
    # greedy choice of every rule of the shipped policy survives that.
    avoid = _policy_rows()["avoid"]
    shift = 0
    while max(map(max, avoid)) >> shift > 255:
        shift += 1
    def greedy(rows: list[list[int]]) -> list[int]:
        return [row.index(max(row)) for row in rows]
    assert greedy([[v >> shift for v in row] for row in avoid]) == greedy(avoid)


def test_library_properties_follow_the_specification(assembled: tuple[Path, Path]) -> None:
    folder, _ = assembled
    props = library.read_properties(folder / "library.properties")
    for key in ("name", "version", "author", "maintainer", "sentence", "paragraph", "category",
                "url", "architectures", "includes"):
        assert props.get(key), key
    assert props["includes"] == "cfql.h"
    assert (folder / "src" / props["includes"]).is_file()  # A header named after the library.
    # The project and where to reach it (its issue tracker; no personal address). Only official
    # Arduino libraries may name a maintainer starting with "Arduino".
    pyproject = tomllib.loads((REPO / "pyproject.toml").read_text())
    assert pyproject["project"]["urls"]["Issues"] in props["maintainer"]
    assert not props["maintainer"].lower().startswith("arduino")
    assert props["url"].startswith("https://")
    assert props["category"] in {"Display", "Communication", "Signal Input/Output", "Sensors",
                                 "Device Control", "Timing", "Data Storage", "Data Processing",
                                 "Other"}
    assert props["version"] == pyproject["project"]["version"]
    for name in ("README.md", "LICENSE", "keywords.txt"):
        assert (folder / name).is_file(), name
    # Every header is reachable from src/ (the only folder the IDE puts on the include path).
    for h in (REPO / "core" / "include" / "cfql").glob("*.h"):
        assert (folder / "src" / "cfql" / h.name).read_bytes() == h.read_bytes()
    # The examples use AVR headers and registers (<avr/eeprom.h>, <avr/pgmspace.h>, GPIOR0), so
    # the library says it is for AVR boards, and PlatformIO's manifest says the same.
    assert props["architectures"] == "avr"
    sketches = "".join(p.read_text() for p in (REPO / "core" / "examples").rglob("*.ino"))
    assert "<avr/" in sketches
    meta = json.loads((REPO / "core" / "library.json").read_text())
    assert (meta["platforms"], meta["frameworks"]) == ("atmelavr", "arduino")
    # keywords.txt: NAME<TAB>KEYWORD1|KEYWORD2|LITERAL1 lines only.
    for line in (folder / "keywords.txt").read_text().splitlines():
        if line and not line.startswith("#"):
            assert re.fullmatch(r"\w+\t(KEYWORD1|KEYWORD2|LITERAL1)", line), line


def test_zip_is_the_library_folder_and_reproducible(
    assembled: tuple[Path, Path], tmp_path: Path
) -> None:
    folder, zip_path = assembled
    with zipfile.ZipFile(zip_path) as z:
        names = z.namelist()
    on_disk = sorted("cfql/" + p.relative_to(folder).as_posix()
                     for p in folder.rglob("*") if p.is_file())
    assert sorted(names) == on_disk
    assert not any(n.startswith(("cfql/fuzz", "cfql/tests", "cfql/scripts")) for n in names)
    _, again = library.assemble(tmp_path)
    assert again.read_bytes() == zip_path.read_bytes()


def test_the_repository_folder_is_a_library() -> None:
    """core/ as git holds it is an Arduino 1.5-format library (library.properties beside src/,
    the headers the IDE needs in src/) without a second copy of any header: core/src/cfql.h and
    core/src/cfql/*.h each forward, in one #include, to their namesake in core/include/."""
    tracked = subprocess.run(["git", "ls-files", "core/src", "core/include"], cwd=REPO,
                             capture_output=True, text=True, check=True).stdout.split()
    headers = sorted(Path(p).name for p in tracked if p.startswith("core/include/cfql/"))
    assert "options.h" in headers
    forwarders = sorted(Path(p).name for p in tracked if p.startswith("core/src/cfql/"))
    assert forwarders == headers  # Every header, committed: a new one needs its forwarder.
    pairs = [("core/src/cfql.h", "../include/cfql.h")]
    pairs += [(f"core/src/cfql/{h}", f"../../include/cfql/{h}") for h in headers]
    for fwd, target in pairs:
        includes = re.findall(r"^#include (.*)$", (REPO / fwd).read_text(), re.M)
        assert includes == [f'"{target}"'], fwd
        assert (REPO / fwd).parent.joinpath(target).resolve().is_file(), fwd
    assert (REPO / "core" / "library.properties").is_file()


def test_library_json_passes_platformio_s_schema() -> None:
    """PlatformIO's own manifest schema accepts core/library.json (every field but the license,
    whose check downloads SPDX's list, which this offline machine cannot), and the manifest
    agrees with library.properties and with the examples on disk."""
    from platformio.package.exception import ManifestValidationError
    from platformio.package.manifest.parser import ManifestParserFactory
    from platformio.package.manifest.schema import ManifestSchema

    core = REPO / "core"
    manifest = ManifestParserFactory.new_from_dir(str(core)).as_dict()
    try:
        ManifestSchema().load_manifest(manifest)
    except ManifestValidationError as exc:
        assert set(exc.messages) == {"license"}, exc.messages
        assert exc.messages["license"] == ["Could not load SPDX licenses for validation"]
    props = library.read_properties(core / "library.properties")
    assert manifest["name"] == props["name"] and manifest["version"] == props["version"]
    assert (core / manifest["build"]["srcDir"] / "cfql.h").is_file()
    assert (core / manifest["build"]["includeDir"] / "cfql.h").is_file()
    examples = {e["name"]: e for e in json.loads((core / "library.json").read_text())["examples"]}
    assert sorted(examples) == sorted(p.name for p in (core / "examples").iterdir())
    for name, e in examples.items():
        on_disk = sorted(p.name for p in (core / e["base"]).iterdir())
        assert sorted(e["files"]) == on_disk, name


def test_library_is_single_sourced() -> None:
    """No second copy of the C sources in git: core/ holds the only one."""
    tracked = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True,
                             check=True).stdout.split()
    names = {Path(p).name for p in tracked if p.startswith("core/src/") and p.endswith(".c")}
    copies = [p for p in tracked if Path(p).name in names and not p.startswith("core/src/")]
    assert copies == []


def test_the_docs_give_the_measured_attiny85_size_and_the_working_recipe() -> None:
    """The library README gives the whole controller's ATtiny85 flash as bench/results/mcu.json
    has it (it said "about 6.8 KB" where docs/firmware.md said 7150 B), and no page recommends
    options in compiler.c.extra_flags alone (the recipe that built C and C++ differently)."""
    mcu = json.loads((REPO / "bench" / "results" / "mcu.json").read_text())
    flash = mcu["attiny85"]["controller_cfql"]["flash_bytes"]
    readme = (REPO / "core" / "README.md").read_text()
    tiny = readme[readme.index("### Wiring: Navigation on a bare ATtiny85"):]
    tiny = tiny[:tiny.index("\n### ", 1)]
    assert f"{flash} B" in tiny and "KB, more" not in tiny
    pages = [REPO / "README.md", REPO / "core" / "README.md", *(REPO / "docs").glob("*.md")]
    for page in pages:
        text = page.read_text()
        assert not re.search(r"compiler\.c\.extra_flags=-DCFQL", text), page.name
