"""Compile a sketch as the Arduino IDE does, with its build engine ``arduino-builder``.

Debian ships the engine (``arduino-builder``) and the Arduino AVR core (``arduino-core-avr``);
:func:`compile_sketch` runs them on a sketch folder with a sketchbook ``libraries/`` folder and
reads the flash and RAM the engine prints. The engine itself fails a sketch that does not fit
the board's flash (or RAM); :func:`compile_sketch` raises :class:`ArduinoBuildError` then.

Debian 12's ``arduino-core-avr`` 1.8.7 expects a newer avr-gcc than Debian's 5.4, whose
``<float.h>`` lacks ``DECIMAL_DIG`` in C++11, so the core's ``WString.cpp`` does not compile;
every build here passes ``-DDECIMAL_DIG=__DECIMAL_DIG__`` (the compiler's own value) to C++.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

HARDWARE = Path("/usr/share/arduino/hardware")
TOOLS = Path("/usr/share/arduino-builder")
#: Works around Debian's avr-gcc 5.4 with arduino-core-avr 1.8.7 (see the module docstring).
CXX_COMPAT_FLAGS = "-DDECIMAL_DIG=__DECIMAL_DIG__"

_FLASH_RE = re.compile(r"Sketch uses (\d+) bytes .*?Maximum is (\d+) bytes")
_RAM_RE = re.compile(r"Global variables use (\d+) bytes(?: .*?Maximum is (\d+) bytes)?")


class ArduinoBuildError(RuntimeError):
    """arduino-builder is missing, or it failed on the sketch (its last lines are the message)."""


@dataclass(frozen=True)
class SketchBuild:
    """One compiled sketch.

    Attributes:
        elf: The linked image (``build_dir/NAME.ino.elf``).
        fqbn: Board it was built for, e.g. ``arduino:avr:uno``.
        flash_bytes: Program storage used (.text + .data), as the IDE prints it.
        flash_max: The board's program storage.
        ram_bytes: Static RAM used (.data + .bss).
        ram_max: The board's RAM, when the board definition states it (else ``None``).
        log: The engine's output.
    """

    elf: Path
    fqbn: str
    flash_bytes: int
    flash_max: int
    ram_bytes: int
    ram_max: int | None
    log: str


def available() -> str | None:
    """``None`` when arduino-builder and the AVR core are installed, else what is missing."""
    if shutil.which("arduino-builder") is None:
        return "arduino-builder is not installed (Debian: apt-get install arduino-builder)"
    if not (HARDWARE / "arduino" / "avr" / "boards.txt").is_file():
        return "the Arduino AVR core is not installed (Debian: apt-get install arduino-core-avr)"
    return None


def compile_sketch(
    sketch: Path,
    fqbn: str,
    libraries: Path,
    build_dir: Path,
    prefs: dict[str, str] | None = None,
    defines: tuple[str, ...] = (),
) -> SketchBuild:
    """Compile ``sketch`` (a folder holding ``NAME.ino``) for the board ``fqbn``.

    Args:
        sketch: The sketch folder.
        fqbn: Fully qualified board name, e.g. ``arduino:avr:uno``, ``arduino:avr:gemma``.
        libraries: A sketchbook ``libraries/`` folder (the cfql library installed in it).
        build_dir: Build folder (created; reused builds are incremental).
        prefs: Extra build properties, e.g. ``{"build.f_cpu": "1000000L"}``.
        defines: Preprocessor definitions for the sketch, the library and the core
            (``"CFQL_PIL"``).

    Raises:
        ArduinoBuildError: The engine is missing, or the sketch did not compile or fit.
    """
    missing = available()
    if missing:
        raise ArduinoBuildError(missing)
    ino = sketch / f"{sketch.name}.ino"
    if not ino.is_file():
        raise ArduinoBuildError(f"{sketch}: no {ino.name} in the sketch folder")
    build_dir.mkdir(parents=True, exist_ok=True)
    dflags = " ".join(f"-D{d}" for d in defines)
    all_prefs = {
        "compiler.cpp.extra_flags": f"{CXX_COMPAT_FLAGS} {dflags}".strip(),
        "compiler.c.extra_flags": dflags,
        **(prefs or {}),
    }
    cmd = [
        "arduino-builder", "-compile", "-logger", "human",
        "-hardware", str(HARDWARE), "-hardware", str(TOOLS), "-tools", str(TOOLS),
        "-libraries", str(libraries), "-fqbn", fqbn, "-build-path", str(build_dir),
    ]
    for key, value in all_prefs.items():
        cmd += ["-prefs", f"{key}={value}"]
    cmd.append(str(ino))
    proc = subprocess.run(cmd, capture_output=True, text=True)
    log = proc.stdout + proc.stderr
    if proc.returncode != 0:
        tail = " | ".join(line for line in log.strip().splitlines()[-3:])
        raise ArduinoBuildError(f"{ino}: arduino-builder failed for {fqbn}: {tail}")
    flash = _FLASH_RE.search(log)
    ram = _RAM_RE.search(log)
    elf = build_dir / f"{ino.name}.elf"
    if flash is None or ram is None or not elf.is_file():
        raise ArduinoBuildError(f"{ino}: arduino-builder printed no size for {fqbn}")
    return SketchBuild(
        elf=elf,
        fqbn=fqbn,
        flash_bytes=int(flash.group(1)),
        flash_max=int(flash.group(2)),
        ram_bytes=int(ram.group(1)),
        ram_max=int(ram.group(2)) if ram.group(2) else None,
        log=log,
    )
