"""The PlatformIO package of ``core/``: what ``pio pkg pack core`` puts in it, and the LICENSE."""

from __future__ import annotations

import json
import tarfile
from pathlib import Path

from cfql.mcu import library

REPO = Path(__file__).resolve().parents[2]
CORE = REPO / "core"


def packed_names(tmp: Path) -> list[str]:
    """The files of the package, chosen by PlatformIO's own packer from ``library.json``.

    ``pio pkg pack`` first validates the manifest, and its license check downloads the SPDX
    license list, which an offline CI machine cannot; the file selection and the tarball below
    are PlatformIO's own code (``PackagePacker.create_tarball``) run without that download.
    """
    from platformio.package.manifest.parser import ManifestParserFactory
    from platformio.package.pack import PackagePacker

    packer = PackagePacker(str(CORE))
    packer.manifest_parser = ManifestParserFactory.new_from_dir(str(CORE))
    manifest = packer.manifest_parser.as_dict()
    out = packer.create_tarball(str(CORE), str(tmp / "cfql.tar.gz"), manifest)
    with tarfile.open(out) as tar:
        members = tar.getmembers()
    assert all(m.isfile() for m in members)  # No symlinks that would dangle once unpacked.
    return sorted(m.name for m in members)


def test_packed_file_list(tmp_path: Path) -> None:
    names = packed_names(tmp_path)
    expected = {"LICENSE", "README.md", "keywords.txt", "library.json", "library.properties"}
    for sub in ("include", "src", "examples"):
        expected |= {p.relative_to(CORE).as_posix() for p in (CORE / sub).rglob("*") if p.is_file()}
    assert set(names) == expected
    assert not any(n.startswith(("fuzz/", "tests/", "scripts/")) for n in names)
    assert "CMakeLists.txt" not in names
    assert "include/cfql.h" in names and "examples/Navigation/Navigation.ino" in names
    assert len(names) < 60  # Not the fuzz corpus's ~1700 files.


def test_library_json_metadata() -> None:
    meta = json.loads((CORE / "library.json").read_text())
    assert meta["version"] == library.version()
    assert meta["license"] == "MIT"
    assert meta["repository"]["url"].startswith("https://")
    assert meta["homepage"].startswith("https://")
    assert meta["authors"] and all(a.get("name") for a in meta["authors"])
    assert meta["headers"] == ["cfql.h"]
    for ex in meta["examples"]:
        for f in ex["files"]:
            assert (CORE / ex["base"] / f).is_file(), f


def test_license_files() -> None:
    text = (REPO / "LICENSE").read_text()
    assert text.startswith("MIT License") and "cfql developers" in text
    # The package carries its own copy (a symlink would dangle once packed): keep them equal.
    assert (CORE / "LICENSE").read_bytes() == (REPO / "LICENSE").read_bytes()
