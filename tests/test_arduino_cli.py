"""``cfql arduino`` writes the library folder and its ZIP, as ``make arduino`` assembles them."""

from __future__ import annotations

import zipfile
from pathlib import Path

from cfql.cli import main
from cfql.mcu import library


def test_writes_the_folder_and_the_zip_of_the_library(tmp_path: Path, capsys) -> None:
    out = tmp_path / "ard"
    assert main(["arduino", "--out", str(out)]) == 0
    ref_folder, ref_zip = library.assemble(tmp_path / "ref")
    zip_path = out / ref_zip.name
    assert zip_path.read_bytes() == ref_zip.read_bytes()
    names = zipfile.ZipFile(zip_path).namelist()
    assert "cfql/src/cfql.h" in names and "cfql/library.properties" in names
    assert any(n.startswith("cfql/examples/Navigation/") for n in names)
    assert "cfql/examples/LearnedPolicy/policy.h" in names
    # The options file and the options check are in the library; the ZIP's src/ holds the real
    # headers, not the repository's forwarders to include/.
    assert {"cfql/src/cfql/options.h", "cfql/src/options.c"} <= set(names)
    core = library.core_dir()
    assert (out / "cfql/src/cfql.h").read_bytes() == (core / "include/cfql.h").read_bytes()
    for h in (core / "include/cfql").glob("*.h"):
        assert (out / "cfql/src/cfql" / h.name).read_bytes() == h.read_bytes()
    for rel in library.library_files():
        assert (out / "cfql" / rel).read_bytes() == (ref_folder / rel).read_bytes()


def test_an_unwritable_out_is_one_line_and_writes_nothing(tmp_path: Path, capsys) -> None:
    target = tmp_path / "file"
    target.write_text("mine")
    assert main(["arduino", "--out", str(target)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--out" in err[0]
    assert target.read_text() == "mine"
