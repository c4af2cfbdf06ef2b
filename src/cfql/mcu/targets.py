"""The one home of every MCU build fact: the parts, their limits, the AVR flags, the profiles.

Everything that builds the C core for an AVR part reads this module: the MCU benchmark
(:mod:`cfql.mcu.measure`, ``bench/run_bench.py``, ``bench/Makefile``), the integer-only proof
(``core/scripts/avr_check.py``), the processor-in-the-loop builds (:mod:`cfql.mcu.pil`), the
precision-cost sweep (:mod:`cfql.tradeoff`) and the core's CMake file (through the generated
``core/cmake/cfql_profiles.cmake``, which ``tests/bench/test_targets.py`` keeps in sync).

From a shell or a Makefile::

    python3 -m cfql.mcu.targets mcus            # the benchmarked MCUs, one line
    python3 -m cfql.mcu.targets clock           # the benchmark's MCU clock, Hz
    python3 -m cfql.mcu.targets avr-cflags      # the AVR compiler flags (no -mmcu)
    python3 -m cfql.mcu.targets avr-ldflags     # the AVR linker flags (no -mmcu)
    python3 -m cfql.mcu.targets defines PROFILE # a profile's -D options
    python3 -m cfql.mcu.targets cmake           # the text of core/cmake/cfql_profiles.cmake
"""

from __future__ import annotations

import sys
from dataclasses import dataclass


@dataclass(frozen=True)
class Board:
    """How the Arduino IDE builds for a part: its board id, clock (Hz), extra build properties,
    and whether the Navigation sketch's motor driver on it can reverse (an H-bridge with
    direction pins; without them a negative wheel command coasts, as the sketch writes)."""

    fqbn: str
    clock_hz: int
    prefs: tuple[tuple[str, str], ...] = ()
    reverses: bool = True


@dataclass(frozen=True)
class Mcu:
    """One AVR part (datasheet figures).

    Attributes:
        name: The ``-mmcu`` / simavr name.
        title: The name as the datasheet writes it (for tables and messages).
        flash_bytes: Program flash, bytes.
        ram_bytes: SRAM, bytes (static data and the stack share it).
        max_clock_hz: The fastest clock the part is rated for, Hz.
        hardware_multiplier: Whether the core has ``mul`` (without it a run-time product is a
            libgcc call, which the integer-only proof looks for).
        board: The Arduino board the processor-in-the-loop builds use, if any.
    """

    name: str
    title: str
    flash_bytes: int
    ram_bytes: int
    max_clock_hz: int
    hardware_multiplier: bool
    board: Board | None = None


#: Every part the project builds for. The stock Arduino core's only ATtiny85 board is the Gemma
#: (8 MHz); a bare chip programmed over ISP has all 8 KB of flash, which the whole robot needs.
MCUS: dict[str, Mcu] = {
    "atmega328p": Mcu("atmega328p", "ATmega328P", 32768, 2048, 20_000_000, True,
                      Board("arduino:avr:uno", 16_000_000)),
    "attiny85": Mcu("attiny85", "ATtiny85", 8192, 512, 20_000_000, False,
                    Board("arduino:avr:gemma", 8_000_000, (("upload.maximum_size", "8192"),),
                          reverses=False)),
    "attiny45": Mcu("attiny45", "ATtiny45", 4096, 256, 20_000_000, False),
}
#: The MCUs of the benchmark (``bench/results/mcu.json``), in the order of its tables.
BENCH_MCUS: tuple[str, ...] = ("atmega328p", "attiny85", "attiny45")
#: The MCUs of the integer-only proof: one without a hardware multiplier (a product or a
#: quotient shows as a libgcc call), one with it (gcc silently uses ``mul``).
PROOF_MCUS: tuple[str, ...] = ("attiny85", "atmega328p")
#: The MCU whose figures are the headline ones (the Arduino Uno's).
HEADLINE_MCU = "atmega328p"
#: The small part the default controller must fit (a bare chip, 8 KB).
SMALL_MCU = "attiny85"
#: The smallest part: the one the ``TINY_PROFILE`` build is for.
TINY_MCU = "attiny45"
#: The MCUs the processor-in-the-loop runs support (those with an Arduino board).
PIL_MCUS: tuple[str, ...] = tuple(m for m, v in MCUS.items() if v.board is not None)
#: The clock of the benchmark's emulated MCUs (cycles are converted to µs with it), Hz.
BENCH_CLOCK_HZ = 16_000_000

#: avr-gcc compile flags of every AVR build (``-mmcu``, ``-I`` and ``-D`` options aside):
#: size-optimised, warnings are errors, one section per function and object so the linker
#: drops what an image does not call.
AVR_CFLAGS: tuple[str, ...] = ("-std=c99", "-Os", "-Wall", "-Wextra", "-Werror",
                               "-ffunction-sections", "-fdata-sections")
#: avr-gcc link flags of every AVR image (``-mmcu`` aside).
AVR_LDFLAGS: tuple[str, ...] = ("-Os", "-Wl,--gc-sections")
#: The flag a profile with ``lto`` adds to compiling and linking (as the Arduino IDE links).
LTO_FLAG = "-flto"


@dataclass(frozen=True)
class Profile:
    """A named build of the core: its ``-D`` options (``NAME=VALUE``) and whether it uses LTO.

    Every profile with ``same_outputs`` gives the default's outputs bit for bit (the benchmark
    checks it); one without leaves a layer out, so its navigation differs.
    """

    name: str
    defines: tuple[str, ...]
    lto: bool
    doc: str
    same_outputs: bool = True

    def cflags(self) -> list[str]:
        """The profile's extra compile flags: ``-D`` options, then ``-flto`` if it uses LTO."""
        return [f"-D{d}" for d in self.defines] + ([LTO_FLAG] if self.lto else [])


_SIZE = ("CFQL_PROFILE_SIZE=1",)
_FIXED = (*_SIZE, "CFQL_FIXED_BEHAVIOURS=1")
#: The build profiles of the CFQL learner and controller (``mcu.json``'s ``profiles``).
PROFILES: dict[str, Profile] = {
    "default": Profile("default", (), False, "fewest cycles (cfql/common.h)"),
    "size": Profile("size", _SIZE, False, "the CFQL learner's size profile (cfql/common.h)"),
    "fixed": Profile("fixed", _FIXED, False, "the size profile with the behaviours' parameters "
                                             "fixed at compile time (cfql/behaviours.h)"),
    "fixed-lto": Profile("fixed-lto", _FIXED, True, "the fixed profile linked with -flto, as "
                                                    "the Arduino IDE links"),
    "tiny": Profile("tiny", (*_FIXED, "CFQL_EXPLORE=0"), True,
                    "the fixed-lto profile without the explore layer (cfql/behaviours.h), "
                    "without which the controller does not fit a 4 KB part",
                    same_outputs=False),
}
#: The profile of a configuration's build for ``TINY_MCU`` (the smallest that fits it).
TINY_PROFILE = "tiny"
#: The option that fixes the behaviours' parameters; a core test that sets them does not
#: apply to a build with it (core/CMakeLists.txt leaves those tests out).
FIXED_BEHAVIOURS_DEFINE = _FIXED[-1]


def mcu(name: str) -> Mcu:
    """The part called ``name``; a ``KeyError`` naming the known ones otherwise."""
    try:
        return MCUS[name]
    except KeyError:
        raise KeyError(f"unknown MCU {name!r} (known: {', '.join(MCUS)})") from None


def profile(name: str) -> Profile:
    """The profile called ``name``; a ``KeyError`` naming the known ones otherwise."""
    try:
        return PROFILES[name]
    except KeyError:
        raise KeyError(f"unknown build profile {name!r} (known: {', '.join(PROFILES)})") from None


def with_profile(defines: list[str] | tuple[str, ...], name: str) -> list[str]:
    """``defines`` (``NAME=VALUE``) with the profile's options on top: an option both set
    takes the profile's value."""
    own = profile(name).defines
    names = {d.split("=")[0] for d in own}
    return [d for d in defines if d.split("=")[0] not in names] + list(own)


def cmake_text() -> str:
    """The generated ``core/cmake/cfql_profiles.cmake`` (profiles as CMake lists)."""
    lines = ["# Generated by `python3 -m cfql.mcu.targets cmake` from src/cfql/mcu/targets.py:",
             "# do not edit by hand (tests/bench/test_targets.py checks it is in sync).",
             f'set(CFQL_FIXED_BEHAVIOURS_DEFINE "{FIXED_BEHAVIOURS_DEFINE}")']
    for p in PROFILES.values():
        var = "CFQL_PROFILE_" + p.name.upper().replace("-", "_") + "_DEFINES"
        lines.append(f'set({var} "{";".join(p.defines)}")')
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Print one fact (see the module docstring); exit 2 on an unknown request."""
    args = sys.argv[1:] if argv is None else argv
    facts = {"mcus": lambda: " ".join(BENCH_MCUS), "clock": lambda: str(BENCH_CLOCK_HZ),
             "avr-cflags": lambda: " ".join(AVR_CFLAGS),
             "avr-ldflags": lambda: " ".join(AVR_LDFLAGS), "cmake": lambda: cmake_text().rstrip()}
    if len(args) == 2 and args[0] == "defines" and args[1] in PROFILES:
        print(" ".join(f"-D{d}" for d in PROFILES[args[1]].defines))
        return 0
    if len(args) != 1 or args[0] not in facts:
        print(f"cfql.mcu.targets: expected one of {', '.join(facts)} or 'defines PROFILE' "
              f"(profiles: {', '.join(PROFILES)}); got {' '.join(args) or 'nothing'}",
              file=sys.stderr)
        return 2
    print(facts[args[0]]())
    return 0


if __name__ == "__main__":
    sys.exit(main())
