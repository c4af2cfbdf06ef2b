"""Processor in the loop: the Navigation sketch, built for a real MCU, drives the simulated robot.

``cfql navigate --mcu atmega328p`` (or ``attiny85``) compiles ``core/examples/Navigation`` with the
Arduino IDE's build engine for that MCU (with ``CFQL_PIL``, which replaces only the sketch's wait
for the next 32 ms period by one write to ``GPIOR0``), loads the image into libsimavr, and closes
the loop with the simulator, one control step per period:

1. the simulator's four readings become voltages on the ADC inputs of the sketch's pin map, so the
   sketch's ``analogRead()`` returns them exactly;
2. the emulated MCU runs the sketch's ``loop()`` until it ends its period;
3. the wheel commands are read back from the motor pins: duty cycle from the Timer0 compare
   registers (or the pin level after ``analogWrite(pin, 0)``), direction from the H-bridge pins;
   the active behaviour, which no pin shows, is read from the sketch's ``nav_robot.behaviour``;
4. the simulator moves the robot.

The three PRNG seeds reach the sketch in its EEPROM record (``"CFQL"`` + three little-endian
uint32), the same seeds :class:`cfql.controller.RobotBatch` derives from the run seed, so a
processor-in-the-loop run can be compared with the host run bit for bit; every step is also
checked against a host controller fed the same readings (``mcu.host_equal``).

Only the CFQL robot runs on the MCU: it is integer only, so the MCU and the host compute the same
bits; the QL and FQL robots use float, which the MCU computes differently.

Builds are cached under ``$CFQL_CACHE_DIR`` (default ``~/.cache/cfql``), keyed by the hash of
every input (sources, board, clock, tool versions). Nothing cached is trusted
(:mod:`cfql.mcu.cache`): every file is read only if it is a regular file, the firmware must be
a whole AVR ELF image and the harness a whole host ELF library, and each must have the SHA-256
recorded when it was built; a bad entry is rebuilt. libsimavr then loads a private copy of the
checked bytes, with its output sent to a temporary file, so a stray line of it never reaches
the terminal (it ends an error message instead, when the load fails).
"""

from __future__ import annotations

import contextlib
import ctypes
import dataclasses
import functools
import hashlib
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cfql.mcu import arduino, library
from cfql.mcu import cache as C
from cfql.mcu import targets as T

#: One control period of the sketch and the simulator, seconds.
PERIOD_S = 0.032
_HARNESS_C = Path(__file__).with_name("pil_harness.c")
_BEHAVIOURS = ("wander", "seek", "stop", "avoid")


#: How one MCU is built: its board, default clock, and extra build properties.
Target = T.Board
#: ``--mcu`` choices: the parts of :mod:`cfql.mcu.targets` with an Arduino board.
TARGETS: dict[str, Target] = {m: b for m, v in T.MCUS.items() if (b := v.board) is not None}
MCU_CHOICES = ("host", *TARGETS)
#: Clocks the Arduino AVR core's timing code supports (it divides F_CPU by 1 MHz), and the
#: fastest these parts are rated for, Hz.
CLOCK_RANGE_HZ = (1_000_000, min(T.MCUS[m].max_clock_hz for m in TARGETS))


class PilError(RuntimeError):
    """The tools are missing, a build failed, or the firmware misbehaved (one-line message)."""


#: Largest firmware image accepted from the cache, bytes (the parts have at most 32 KB of
#: flash; an ELF with symbols and debug sections stays well below this).
MAX_ELF_BYTES = 4 << 20
#: Largest harness library and firmware description accepted from the cache, bytes.
MAX_SO_BYTES = 16 << 20
MAX_META_BYTES = 64 << 10
_FIRMWARE_FILES = {"firmware.elf": C.Spec(MAX_ELF_BYTES, C.EM_AVR),
                   "firmware.json": C.Spec(MAX_META_BYTES)}
_HARNESS_FILES = {"libcfql_pil.so": C.Spec(MAX_SO_BYTES, C.host_machine())}


def cache_root() -> Path:
    """``$CFQL_CACHE_DIR``, else ``$XDG_CACHE_HOME/cfql``, else ``~/.cache/cfql``."""
    return C.cache_root()


def _tool_version(cmd: list[str]) -> str:
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, check=False)
    except OSError:
        return "missing"
    return (out.stdout + out.stderr).strip()


def _cached_build(kind: str, key: str, specs: dict[str, C.Spec], build: Any
                  ) -> tuple[Path, dict[str, bytes]]:
    """``cache/kind/key/`` and its checked files, made by ``build(tmp_dir)`` when missing or
    bad (:func:`cfql.mcu.cache.checked_entry`).

    Raises:
        PilError: The cache cannot be written or checked (the message names the cache).
    """
    try:
        files = C.checked_entry(cache_root(), kind, key, specs, build)
    except C.CacheError as exc:
        raise PilError(str(exc)) from None
    return cache_root() / kind / key, files


def harness_library() -> Path:
    """The compiled harness (a shared library on libsimavr), built once per source hash and
    checked (a whole host ELF library with its recorded SHA-256) at every call."""
    src = _HARNESS_C.read_bytes()
    key = hashlib.sha256(src + _tool_version(["gcc", "--version"]).encode()).hexdigest()[:32]
    inc = ["-I/usr/include/simavr"]
    if shutil.which("pkg-config"):
        cflags = subprocess.run(["pkg-config", "--cflags", "simavr"], capture_output=True,
                                text=True)
        if cflags.returncode == 0 and cflags.stdout.strip():
            inc = cflags.stdout.split()

    def build(tmp: Path) -> None:
        cmd = ["gcc", "-std=gnu99", "-O2", "-Wall", "-Wextra", "-Werror", "-shared", "-fPIC", *inc,
               str(_HARNESS_C), "-o", str(tmp / "libcfql_pil.so"), "-lsimavr", "-lelf"]
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True)
        except OSError as exc:
            raise PilError(f"cannot run gcc to build the simavr harness: {exc}") from None
        if proc.returncode != 0:
            last = (proc.stderr.strip().splitlines() or ["?"])[-1]
            raise PilError(f"{_HARNESS_C}: build failed (needs libsimavr-dev, libelf-dev): {last}")

    return _cached_build("pil-harness", key, _HARNESS_FILES, build)[0] / "libcfql_pil.so"


@dataclass(frozen=True)
class Firmware:
    """A Navigation sketch built for one MCU and clock (see :func:`build_firmware`)."""

    mcu: str
    clock_hz: int
    elf: Path
    fqbn: str
    flash_bytes: int
    ram_bytes: int
    #: The image's bytes as checked when it was taken from the cache (empty: check ``elf``
    #: when it is loaded).
    image: bytes = dataclasses.field(default=b"", repr=False, compare=False)


def _tree_digest(files: dict[str, Path]) -> str:
    h = hashlib.sha256()
    for rel in sorted(files):
        h.update(rel.encode() + b"\0" + files[rel].read_bytes() + b"\0")
    return h.hexdigest()


def build_firmware(mcu: str, clock_hz: int | None = None, sketch: Path | None = None) -> Firmware:
    """Build ``sketch`` (default: the library's own Navigation example) for ``mcu`` with
    ``CFQL_PIL``, from the library as a user installs it (a sketchbook ``libraries/cfql``).

    Raises:
        PilError: Unknown MCU, missing tools, or the sketch does not build or fit.
    """
    if mcu not in TARGETS:
        raise PilError(f"no MCU target {mcu!r} (choose from {', '.join(TARGETS)})")
    target = TARGETS[mcu]
    clock = int(clock_hz or target.clock_hz)
    if not CLOCK_RANGE_HZ[0] <= clock <= CLOCK_RANGE_HZ[1]:
        raise PilError(f"clock {clock} Hz: must be in {CLOCK_RANGE_HZ[0]}..{CLOCK_RANGE_HZ[1]}")
    missing = arduino.available()
    if missing:
        raise PilError(missing)
    try:
        lib_files = library.library_files()
    except library.LibraryError as exc:
        raise PilError(str(exc)) from None
    sketch_files = (
        {} if sketch is None
        else {p.relative_to(sketch).as_posix(): p for p in sorted(sketch.rglob("*")) if p.is_file()}
    )
    prefs = {**dict(target.prefs), "build.f_cpu": f"{clock}L"}
    ident = json.dumps([mcu, target.fqbn, prefs, _tool_version(["arduino-builder", "-version"]),
                        _tool_version(["avr-gcc", "--version"])])
    key = hashlib.sha256(
        (ident + _tree_digest(lib_files) + _tree_digest(sketch_files)).encode()
    ).hexdigest()[:32]

    def build(tmp: Path) -> None:
        libs = tmp / "libraries"
        try:
            folder, _ = library.assemble(libs)
        except library.LibraryError as exc:
            raise PilError(str(exc)) from None
        for z in libs.glob("*.zip"):
            z.unlink()
        src = folder / "examples" / "Navigation"
        if sketch is not None:
            src = tmp / "sketch" / "Navigation"
            shutil.copytree(sketch, src)
        try:
            b = arduino.compile_sketch(src, target.fqbn, libs, tmp / "build", prefs, ("CFQL_PIL",))
        except arduino.ArduinoBuildError as exc:
            raise PilError(str(exc)) from None
        shutil.copyfile(b.elf, tmp / "firmware.elf")
        meta = {"fqbn": b.fqbn, "flash_bytes": b.flash_bytes, "ram_bytes": b.ram_bytes}
        (tmp / "firmware.json").write_text(json.dumps(meta, indent=1) + "\n")
        shutil.rmtree(tmp / "build", ignore_errors=True)
        shutil.rmtree(libs, ignore_errors=True)
        shutil.rmtree(tmp / "sketch", ignore_errors=True)

    specs = _FIRMWARE_FILES
    where, files = _cached_build("pil-firmware", key, specs, build)
    meta = _firmware_meta(files["firmware.json"])
    if meta is None:
        # Checked bytes that do not describe a build: written by something else. Rebuild once.
        C.discard(where)
        where, files = _cached_build("pil-firmware", key, specs, build)
        meta = _firmware_meta(files["firmware.json"])
        if meta is None:
            raise PilError(f"firmware cache {where}: firmware.json does not describe the build")
    return Firmware(mcu, clock, where / "firmware.elf", meta["fqbn"], meta["flash_bytes"],
                    meta["ram_bytes"], files["firmware.elf"])


def _firmware_meta(data: bytes) -> dict[str, Any] | None:
    """``firmware.json``'s fields when they are what a build writes, else None."""
    try:
        meta = json.loads(data)
    except ValueError:
        return None
    if not isinstance(meta, dict) or not isinstance(meta.get("fqbn"), str):
        return None
    sizes = [meta.get("flash_bytes"), meta.get("ram_bytes")]
    if not all(type(v) is int and 0 <= v <= MAX_ELF_BYTES for v in sizes):
        return None
    return meta


@functools.lru_cache(maxsize=1)
def _load_harness() -> ctypes.CDLL:
    path = harness_library()
    try:
        data = C.check_file(path, _HARNESS_FILES["libcfql_pil.so"])
    except C.BadEntry as exc:
        raise PilError(f"firmware cache {path.parent}: {exc}") from None
    # The dynamic loader maps the file it is given: give it a private copy of the checked
    # bytes, so a cache changed after the check cannot reach it.
    copy = C.private_copy(data, ".so", "firmware", path.parent, beside=path.parent.parent)
    try:
        dll = ctypes.CDLL(str(copy))
    except OSError as exc:
        raise PilError(f"{path}: cannot load the simavr harness ({exc})") from None
    finally:
        copy.unlink(missing_ok=True)
    dll.pil_open.restype = ctypes.c_void_p
    dll.pil_open.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_uint32, ctypes.c_char_p,
                             ctypes.c_uint32]
    dll.pil_error.restype = ctypes.c_char_p
    dll.pil_error.argtypes = [ctypes.c_void_p]
    dll.pil_close.argtypes = [ctypes.c_void_p]
    dll.pil_step.restype = ctypes.c_int
    dll.pil_step.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_uint16),
                             ctypes.POINTER(ctypes.c_int16), ctypes.POINTER(ctypes.c_uint8),
                             ctypes.POINTER(ctypes.c_uint64), ctypes.c_uint64]
    dll.pil_stack_peak.restype = ctypes.c_long
    dll.pil_stack_peak.argtypes = [ctypes.c_void_p]
    return dll


def eeprom_record(seeds: tuple[int, int, int]) -> bytes:
    """The sketch's seed record: ``b"CFQL"`` + (wander, avoid, seek) as little-endian uint32."""
    return b"CFQL" + struct.pack("<3I", *seeds)


class McuRobot:
    """The firmware in an emulated MCU, stepped one control period at a time.

    Args:
        firmware: A :func:`build_firmware` image.
        seeds: The (wander, avoid, seek) PRNG seeds written to the EEPROM record.
    """

    def __init__(self, firmware: Firmware, seeds: tuple[int, int, int]) -> None:
        self._dll = _load_harness()
        self.firmware = firmware
        self._h = None
        image = firmware.image
        try:
            if not image:
                image = C.check_file(firmware.elf, _FIRMWARE_FILES["firmware.elf"])
            elif why := C.elf_problem(image, C.EM_AVR, MAX_ELF_BYTES):
                raise C.BadEntry(f"{firmware.elf.name}: {why}")
        except C.BadEntry as exc:
            raise PilError(f"{firmware.elf.parent}: {exc}") from None
        part = T.MCUS[firmware.mcu] if firmware.mcu in TARGETS else None
        if part is None:
            raise PilError(f"no MCU target {firmware.mcu!r} (choose from {', '.join(TARGETS)})")
        flash, ram, flash_end = C.avr_footprint(image)
        if flash_end > part.flash_bytes or ram > part.ram_bytes:
            # libsimavr aborts or crashes on an image built for a bigger part.
            raise PilError(f"{firmware.elf}: needs {max(flash, flash_end)} B flash and {ram} B "
                           f"static RAM, more than the {firmware.mcu}'s {part.flash_bytes} / "
                           f"{part.ram_bytes} B (an image for another MCU?)")
        ee = eeprom_record(seeds)
        copy = C.private_copy(image, ".elf", "firmware", firmware.elf.parent)
        try:
            with _quiet_fds() as said:
                self._h = self._dll.pil_open(str(copy).encode(), firmware.mcu.encode(),
                                             firmware.clock_hz, ee, len(ee))
        finally:
            copy.unlink(missing_ok=True)
        if not self._h:
            raise PilError("the simavr harness is out of memory")
        err = self._dll.pil_error(self._h).decode().replace(str(copy), firmware.elf.name)
        if err:
            self.close()
            extra = f" ({said[-1]})" if said else ""
            raise PilError(f"{firmware.elf}: {err}{extra}")
        self._sensors = (ctypes.c_uint16 * 4)()
        self._wheels = (ctypes.c_int16 * 2)()
        self._behaviour = ctypes.c_uint8()
        self._cycles = ctypes.c_uint64()
        period_cycles = int(round(PERIOD_S * firmware.clock_hz))
        # A step may overrun its period, but not by 20 periods: that is a hung firmware.
        self._max_cycles = max(20 * period_cycles, 2_000_000)

    def step(self, sensors: np.ndarray) -> tuple[tuple[int, int], int, int]:
        """One period: ``sensors`` (4 readings) in; ``((left, right), behaviour, cycles)`` out."""
        self._sensors[:] = [int(v) for v in sensors]
        rc = self._dll.pil_step(self._h, self._sensors, self._wheels,
                                ctypes.byref(self._behaviour), ctypes.byref(self._cycles),
                                self._max_cycles)
        if rc != 0:
            raise PilError(f"{self.firmware.elf}: {self._dll.pil_error(self._h).decode()}")
        return ((int(self._wheels[0]), int(self._wheels[1])), int(self._behaviour.value),
                int(self._cycles.value))

    def stack_peak_bytes(self) -> int:
        """The deepest the stack has reached so far, bytes."""
        return int(self._dll.pil_stack_peak(self._h))

    def close(self) -> None:
        """Free the emulated MCU."""
        if self._h:
            self._dll.pil_close(self._h)
            self._h = None

    def __enter__(self) -> McuRobot:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@contextlib.contextmanager
def _quiet_fds() -> Iterator[list[str]]:
    """Send what C code writes to fd 1 and 2 to a temporary file for the block; yields a list
    that then holds the non-empty lines written (libsimavr prints some load errors itself)."""
    said: list[str] = []
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    with tempfile.TemporaryFile() as sink:
        try:
            saved = [os.dup(1), os.dup(2)]
        except OSError:  # A closed fd 1 or 2: nothing to keep quiet.
            yield said
            return
        try:
            os.dup2(sink.fileno(), 1)
            os.dup2(sink.fileno(), 2)
            yield said
        finally:
            libc_flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
            sink.seek(0)
            text = sink.read(1 << 16).decode(errors="replace")
            said.extend(line.strip() for line in text.splitlines() if line.strip())


def libc_flush() -> None:
    """Flush C stdio buffers (a line printed by C code reaches its fd before it is restored)."""
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def mcu_summary(firmware: Firmware, cycles: list[int], stack_peak: int) -> dict[str, Any]:
    """The ``run.json`` ``mcu`` block. ``cycles`` of the first step hold reset and ``setup()``,
    so the step statistics use steps 1.. (step 0 alone when the run has one step)."""
    steady = cycles[1:] or cycles
    median = float(np.median(steady))
    period_cycles = PERIOD_S * firmware.clock_hz
    return {
        "name": firmware.mcu,
        "board": firmware.fqbn,
        "clock_hz": firmware.clock_hz,
        "period_s": PERIOD_S,
        "cycles": {"median": median, "max": int(max(steady))},
        "setup_cycles": int(cycles[0]),
        "busy_share": round(median / period_cycles, 6),
        "busy_share_max": round(max(steady) / period_cycles, 6),
        "flash_bytes": firmware.flash_bytes,
        "ram_bytes": firmware.ram_bytes,
        "peak_stack_bytes": stack_peak,
    }
