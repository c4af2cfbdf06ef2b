"""The build caches are checked before use (hardening round 2, classes 5 and 15).

A foreign, truncated or corrupted firmware image, a FIFO, a symlink, a directory or an invalid
``firmware.json`` in ``$CFQL_CACHE_DIR`` is rebuilt, never loaded (libsimavr would crash the
process with SIGSEGV, a FIFO would hang it); a cache that cannot be rebuilt is one line naming
the cache, exit 2. The same reader guards the best-table JSON cache and the trade-off build
folder. Every test uses a private cache folder.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import struct
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest
from tests.reliability.conftest import REPO

from cfql.mcu import cache as C

ELF_SPEC = C.Spec(1 << 20, C.EM_AVR)
REF = str(REPO / "arenas" / "reference.toml")


def _avr_elf(size: int = 4096) -> bytes:
    """A minimal well-formed 32-bit little-endian AVR ELF padded to ``size`` bytes: the header,
    a section name table at 52 and two section headers (the null one and that table) at 64."""
    img = bytearray(size)
    img[:7] = b"\x7fELF\x01\x01\x01"
    names = b"\0.shstrtab\0"
    img[52:52 + len(names)] = names
    struct.pack_into("<HH", img, 18, C.EM_AVR, 0)
    struct.pack_into("<I", img, 32, 64)  # e_shoff
    struct.pack_into("<HHH", img, 46, 40, 2, 1)  # e_shentsize, e_shnum, e_shstrndx
    struct.pack_into("<10I", img, 64 + 40, 1, 3, 0, 0, 52, len(names), 0, 0, 1, 0)
    return bytes(img)


# --- the reader and the ELF check -------------------------------------------------------------


def test_a_fifo_is_refused_at_once_not_read(tmp_path: Path) -> None:
    fifo = tmp_path / "firmware.elf"
    os.mkfifo(fifo)
    t0 = time.monotonic()
    with pytest.raises(C.BadEntry, match="not a regular file"):
        C.read_regular(fifo, 1 << 20)
    assert time.monotonic() - t0 < 1.0


def test_symlinks_directories_and_big_files_are_refused(tmp_path: Path) -> None:
    real = tmp_path / "real"
    real.write_bytes(b"x" * 10)
    link = tmp_path / "link"
    link.symlink_to(real)
    with pytest.raises(C.BadEntry, match="cannot be opened"):
        C.read_regular(link, 100)
    with pytest.raises(C.BadEntry, match="not a regular file"):
        C.read_regular(tmp_path, 100)
    with pytest.raises(C.BadEntry, match="at most 5"):
        C.read_regular(real, 5)
    assert C.read_regular(real, 10) == b"x" * 10


def test_elf_check_refuses_foreign_truncated_and_garbage_images() -> None:
    good = _avr_elf()
    assert C.elf_problem(good, C.EM_AVR, 1 << 20) is None
    host = Path(sys.executable).resolve().read_bytes()
    assert "class" in C.elf_problem(host, C.EM_AVR, 1 << 30)  # 64-bit host binary
    true = Path("/bin/true").read_bytes()
    assert C.elf_problem(true, C.EM_AVR, 1 << 20) is not None
    assert C.elf_problem(true, C.host_machine(), 1 << 20) is None
    assert "magic" in C.elf_problem(b"\0" * 100, C.EM_AVR, 1 << 20)
    assert "size" in C.elf_problem(good[:40], C.EM_AVR, 1 << 20)
    # Section table claimed past the end: a truncated image.
    cut = bytearray(good)
    cut[32:36] = (len(good) - 10).to_bytes(4, "little")
    cut[46:48] = (40).to_bytes(2, "little")
    cut[48:50] = (3).to_bytes(2, "little")
    assert "truncated" in C.elf_problem(bytes(cut), C.EM_AVR, 1 << 20)
    # Header fine, section table zeroed (libelf then hands simavr a NULL name: SIGSEGV).
    zeroed = bytearray(good)
    zeroed[64:144] = bytes(80)
    assert "name table" in C.elf_problem(bytes(zeroed), C.EM_AVR, 1 << 20)
    wrong = bytearray(good)
    wrong[18:20] = (62).to_bytes(2, "little")
    assert "machine 62" in C.elf_problem(bytes(wrong), C.EM_AVR, 1 << 20)


# --- a checked entry with a stand-in build ------------------------------------------------------


def _entry(tmp_path: Path) -> tuple[Path, Callable[[], dict[str, bytes]], list[int]]:
    """A cache root, a getter of the entry ``kind/key`` and the count of builds made."""
    builds: list[int] = []
    specs = {"firmware.elf": ELF_SPEC, "firmware.json": C.Spec(1024)}

    def build(tmp: Path) -> None:
        builds.append(1)
        (tmp / "firmware.elf").write_bytes(_avr_elf())
        (tmp / "firmware.json").write_text('{"fqbn": "x"}')

    def get() -> dict[str, bytes]:
        return C.checked_entry(tmp_path, "kind", "key", specs, build)

    return tmp_path / "kind" / "key", get, builds


def _flip(p: Path) -> None:
    b = bytearray(p.read_bytes())
    b[100] ^= 0xFF
    p.write_bytes(bytes(b))


def _replace(p: Path, how: str) -> None:
    p.unlink()
    if how == "fifo":
        os.mkfifo(p)
    elif how == "symlink":
        p.symlink_to("/bin/true")
    elif how == "directory":
        p.mkdir()


BAD_CASES: dict[str, Callable[[Path], None]] = {
    "foreign ELF": lambda e: shutil.copyfile("/bin/true", e / "firmware.elf"),
    "truncated ELF": lambda e: (e / "firmware.elf").write_bytes(_avr_elf()[:30]),
    "flipped byte": lambda e: _flip(e / "firmware.elf"),
    "FIFO": lambda e: _replace(e / "firmware.elf", "fifo"),
    "symlink": lambda e: _replace(e / "firmware.elf", "symlink"),
    "directory": lambda e: _replace(e / "firmware.elf", "directory"),
    "invalid firmware.json": lambda e: (e / "firmware.json").write_text("{bad"),
    "firmware.json a directory": lambda e: _replace(e / "firmware.json", "directory"),
    "manifest of the old format": lambda e: (e / C.MANIFEST).write_text("ok\n"),
    "manifest missing": lambda e: (e / C.MANIFEST).unlink(),
    "entry a symlink": lambda e: (shutil.rmtree(e), e.symlink_to(e.parent)),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_a_bad_entry_is_rebuilt(case: str, tmp_path: Path) -> None:
    entry, get, builds = _entry(tmp_path)
    first = get()
    assert len(builds) == 1 and get() == first and len(builds) == 1  # a hit reads, not builds
    BAD_CASES[case](entry)
    t0 = time.monotonic()
    again = get()
    assert time.monotonic() - t0 < 2.0
    assert len(builds) == 2, "the bad entry was used, not rebuilt"
    assert again == first
    assert C.load_entry(entry, {"firmware.elf": ELF_SPEC, "firmware.json": C.Spec(1024)})
    assert not [p for p in entry.parent.iterdir() if p.name != "key"], "leftovers"


def test_an_unwritable_cache_is_one_error_naming_it(tmp_path: Path) -> None:
    root = tmp_path / "not-a-dir"
    root.write_text("a file where the cache should be")
    with pytest.raises(C.CacheError) as err:
        C.checked_entry(root, "kind", "key", {"f": C.Spec(10)}, lambda tmp: None)
    msg = str(err.value)
    assert str(root / "kind" / "key") in msg and "cache" in msg and "\n" not in msg


def test_a_build_making_a_bad_file_is_refused(tmp_path: Path) -> None:
    def build(tmp: Path) -> None:
        shutil.copyfile("/bin/true", tmp / "firmware.elf")

    with pytest.raises(C.CacheError, match="fresh build fails its check"):
        C.checked_entry(tmp_path, "kind", "key", {"firmware.elf": ELF_SPEC}, build)
    assert not (tmp_path / "kind" / "key").exists()


# --- the trade-off build folder (make fills it) ------------------------------------------------


def _machine(rel: str) -> int | None:
    return C.EM_AVR if rel.endswith(".elf") else None


@pytest.mark.parametrize("case", ["flipped byte", "foreign ELF", "unlisted file", "FIFO",
                                  "symlink", "no manifest"])
def test_a_tampered_build_folder_is_removed_before_make(case: str, tmp_path: Path) -> None:
    folder = tmp_path / "mcu" / "k"
    (folder / "avr").mkdir(parents=True)
    (folder / "avr" / "fw.elf").write_bytes(_avr_elf())
    (folder / "harness").write_bytes(b"host tool")
    C.record_tree(folder, _machine, 1 << 20)
    C.check_tree(folder, _machine, 1 << 20)
    assert (folder / "avr" / "fw.elf").is_file(), "a good folder is kept"
    elf = folder / "avr" / "fw.elf"
    {"flipped byte": lambda: _flip(elf),
     "foreign ELF": lambda: shutil.copyfile("/bin/true", elf),
     "unlisted file": lambda: (folder / "avr" / "planted.elf").write_bytes(_avr_elf()),
     "FIFO": lambda: os.mkfifo(folder / "avr" / "fifo"),
     "symlink": lambda: (folder / "avr" / "link.elf").symlink_to(elf),
     "no manifest": lambda: (folder / C.MANIFEST).unlink()}[case]()
    C.check_tree(folder, _machine, 1 << 20)
    assert not folder.exists(), "the tampered folder was kept"
    assert list((tmp_path / "mcu").iterdir()) == []


def test_trade_off_core_module_is_rebuilt_when_corrupted(tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    from cfql.tradeoff import cores

    monkeypatch.setenv("CFQL_TRADEOFF_BUILD", str(tmp_path))
    defines = {"CFQL_TEST_CACHE_PROBE": 1}
    so = cores.build_core(defines)
    good = so.read_bytes()
    shutil.copyfile("/bin/true", so)
    again = cores.build_core(defines)
    assert again == so and so.read_bytes() != Path("/bin/true").read_bytes()
    assert C.elf_problem(so.read_bytes(), C.host_machine(), cores.MAX_SO_BYTES) is None
    assert len(so.read_bytes()) == len(good)


# --- the best-table JSON cache ------------------------------------------------------------------


def _tiny_search(cache: Path) -> dict:
    from cfql.benchmark import best_table as B
    from cfql.benchmark import suite

    arenas = [suite.arena(B.training_arenas()[0])]
    rounds = (B.Round(keep=0, poses=1, steps=5),)
    cands = np.array([[0, 0], [50, 50], [50, -50]], dtype=np.int16)
    return B.cached_search("constant", arenas, rounds, 0, candidates=cands, cache_dir=cache)


@pytest.mark.parametrize("case", ["invalid JSON", "FIFO", "directory", "truncated"])
def test_a_bad_best_table_entry_is_recomputed(case: str, tmp_path: Path) -> None:
    from cfql.fileio import dumps_json

    first = _tiny_search(tmp_path)
    (path,) = (tmp_path / "best-table").iterdir()
    text = path.read_bytes()
    path.unlink()
    if case == "invalid JSON":
        path.write_text("{bad")
    elif case == "FIFO":
        os.mkfifo(path)
    elif case == "directory":
        path.mkdir()
    else:
        path.write_bytes(text[: len(text) // 2])
    t0 = time.monotonic()
    again = _tiny_search(tmp_path)
    assert time.monotonic() - t0 < 30
    assert dumps_json(again) == dumps_json(first)


# --- the real firmware cache: navigate --mcu (needs avr-gcc, arduino-builder, simavr) ----------


@pytest.fixture(scope="module")
def pil_env(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """A private ``CFQL_CACHE_DIR`` for this module's firmware tests."""
    root = tmp_path_factory.mktemp("pil_cache")
    old = os.environ.get("CFQL_CACHE_DIR")
    os.environ["CFQL_CACHE_DIR"] = str(root)
    yield root
    if old is None:
        os.environ.pop("CFQL_CACHE_DIR", None)
    else:
        os.environ["CFQL_CACHE_DIR"] = old


def _firmware_entries(root: Path) -> list[Path]:
    return sorted(p for p in (root / "pil-firmware").iterdir() if not p.name.startswith("."))


def _spoil_all(root: Path, case: str) -> None:
    """Spoil every firmware entry (the key follows the library sources: whichever the next
    build uses is spoiled)."""
    for entry in _firmware_entries(root):
        BAD_CASES[case](entry)


def _cli(*args: str, env: dict[str, str], timeout: float = 120) -> subprocess.CompletedProcess:
    full = {**os.environ, **env, "PYTHONPATH": str(REPO / "src")}
    return subprocess.run([sys.executable, "-m", "cfql", *args], capture_output=True, text=True,
                          env=full, timeout=timeout, cwd=str(REPO))


@pytest.mark.mcu
@pytest.mark.parametrize("case", ["foreign ELF", "truncated ELF", "flipped byte", "FIFO",
                                  "symlink", "directory", "invalid firmware.json",
                                  "firmware.json a directory", "manifest of the old format"])
def test_a_bad_firmware_entry_is_rebuilt_and_runs(case: str, pil_env: Path) -> None:
    from cfql.controller import component_seeds
    from cfql.mcu.pil import McuRobot, build_firmware

    fw = build_firmware("atmega328p")
    _spoil_all(pil_env, case)
    fw2 = build_firmware("atmega328p")
    # A rebuild is not byte-identical (the build folder's name is in the debug sections): the
    # entry must be whole again, and what is loaded is what the cache now holds.
    assert fw2.elf.read_bytes() == fw2.image
    assert C.elf_problem(fw2.image, C.EM_AVR, 1 << 22) is None
    assert C.load_entry(fw2.elf.parent, {"firmware.elf": C.Spec(1 << 22, C.EM_AVR),
                                         "firmware.json": C.Spec(1 << 16)})
    assert (fw2.flash_bytes, fw2.ram_bytes) == (fw.flash_bytes, fw.ram_bytes)
    with McuRobot(fw2, component_seeds(0)) as robot:
        (left, right), behaviour, cycles = robot.step(np.array([100, 100, 500, 500]))
    assert cycles > 0 and 0 <= behaviour < 4


@pytest.mark.mcu
def test_a_foreign_image_given_directly_is_refused_not_loaded(tmp_path: Path,
                                                              pil_env: Path) -> None:
    from cfql.controller import component_seeds
    from cfql.mcu.pil import Firmware, McuRobot, PilError

    fake = tmp_path / "firmware.elf"
    shutil.copyfile("/bin/true", fake)
    fw = Firmware("atmega328p", 16_000_000, fake, "arduino:avr:uno", 1, 1)
    with pytest.raises(PilError, match="ELF class") as err:
        McuRobot(fw, component_seeds(0))
    assert "\n" not in str(err.value) and str(tmp_path) in str(err.value)


@pytest.mark.mcu
def test_an_image_for_a_bigger_part_is_refused_not_loaded(pil_env: Path) -> None:
    """The ATmega328P's image given as the ATtiny85's made libsimavr abort (SIGABRT)."""
    import dataclasses

    from cfql.controller import component_seeds
    from cfql.mcu.pil import McuRobot, PilError, build_firmware

    big = build_firmware("atmega328p")
    wrong = dataclasses.replace(build_firmware("attiny85"), image=big.image)
    if C.avr_footprint(big.image)[0] <= 8192:
        pytest.skip("the ATmega328P image fits the ATtiny85's flash")
    with pytest.raises(PilError, match="more than the attiny85's"):
        McuRobot(wrong, component_seeds(0))


def test_what_c_code_prints_during_the_load_is_captured(capfd: pytest.CaptureFixture[str]
                                                       ) -> None:
    """libsimavr's loader reports some failures itself with perror() (``empty.elf: Success``):
    the load runs with fd 1 and 2 sent to a temporary file, the lines kept for the error."""
    import ctypes

    from cfql.mcu.pil import _quiet_fds

    libc = ctypes.CDLL(None)
    with _quiet_fds() as said:
        libc.perror(b"empty.elf")
        os.write(1, b"stray line on stdout\n")
    print("after")
    out, err = capfd.readouterr()
    assert out == "after\n" and err == ""
    assert said[0].startswith("empty.elf:") and said[1] == "stray line on stdout"


@pytest.mark.mcu
def test_a_corrupted_harness_library_is_rebuilt(pil_env: Path) -> None:
    from cfql.mcu import pil

    so = pil.harness_library()
    shutil.copyfile("/bin/true", so)
    again = pil.harness_library().read_bytes()
    assert again != Path("/bin/true").read_bytes()
    assert C.elf_problem(again, C.host_machine(), pil.MAX_SO_BYTES) is None


@pytest.mark.mcu
@pytest.mark.parametrize("case", ["foreign ELF", "FIFO"])
def test_navigate_mcu_with_a_bad_cache_runs_without_a_signal(case: str, pil_env: Path,
                                                             tmp_path: Path) -> None:
    """The real CLI: a foreign image (libsimavr's SIGSEGV before) or a FIFO (a hang before) in
    the cache is rebuilt; the run equals the host's and nothing stray is printed."""
    from cfql.mcu.pil import build_firmware

    build_firmware("atmega328p")
    _spoil_all(pil_env, case)
    out = tmp_path / "run"
    proc = _cli("navigate", "--mcu", "atmega328p", "--arena", REF, "--start", "0",
                "--max-steps", "30", "--out", str(out), env={"CFQL_CACHE_DIR": str(pil_env)},
                timeout=120)
    assert proc.returncode == 0, (proc.returncode, proc.stderr[-2000:])
    assert proc.returncode != -signal.SIGSEGV
    assert proc.stderr == ""
    assert len(proc.stdout.splitlines()) == 2
    run = json.loads((out / "run.json").read_text())
    assert run["mcu"]["host_equal"] is True and run["steps"] == 30


@pytest.mark.mcu
def test_navigate_mcu_with_an_unusable_cache_is_one_line_naming_it(tmp_path: Path) -> None:
    cache = tmp_path / "cache-is-a-file"
    cache.write_text("not a folder")
    out = tmp_path / "run"
    proc = _cli("navigate", "--mcu", "atmega328p", "--arena", REF, "--start", "0",
                "--max-steps", "5", "--out", str(out), env={"CFQL_CACHE_DIR": str(cache)})
    lines = proc.stderr.splitlines()
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert len(lines) == 1 and lines[0].startswith("cfql: error:"), proc.stderr
    assert str(cache) in lines[0] and "cache" in lines[0]
    assert "--out" not in lines[0] and "Traceback" not in proc.stderr
    assert not out.exists()


@pytest.mark.mcu
def test_trade_off_mcu_build_folder_tampered_is_rebuilt_not_run(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """``cfql tradeoff``'s benchmark firmware: make would take a planted image for up to date
    and the harness would run it; the folder is rebuilt and gives the same figures."""
    from cfql.tradeoff import cost
    from cfql.tradeoff.grid import Config

    monkeypatch.setenv("CFQL_TRADEOFF_BUILD", str(tmp_path))
    cfg = Config("default")
    first = cost._mcu_figures(cfg)
    (elf,) = (tmp_path / "mcu").glob("*/avr/atmega328p/fw_cfql.elf")
    shutil.copyfile("/bin/true", elf)
    again = cost._mcu_figures(cfg)
    assert C.elf_problem(elf.read_bytes(), C.EM_AVR, cost.MAX_BUILD_FILE_BYTES) is None
    for mcu in ("atmega328p",):
        for name in ("cfql", "controller_cfql"):
            a, b = first[mcu][name], again[mcu][name]
            assert b["host_bit_exact"] is True
            assert (a["cycles_per_step_max"], a["flash_bytes"]) == (
                b["cycles_per_step_max"], b["flash_bytes"])
