"""Package metadata: SPDX license, license file, URLs, classifiers, abi3 extensions, data files."""

from __future__ import annotations

import tomllib
from pathlib import Path

import cfql
import cfql.sim

REPO = Path(__file__).resolve().parents[1]


def test_metadata_is_complete() -> None:
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    assert project["license"] == "MIT"  # An SPDX expression, not the deprecated table.
    for name in project["license-files"]:
        assert "MIT License" in (REPO / name).read_text()
    assert {"Homepage", "Source", "Issues"} <= set(project["urls"])
    assert any(c.startswith("Programming Language :: Python :: 3.11")
               for c in project["classifiers"])
    assert not any(c.startswith("License ::") for c in project["classifiers"])  # PEP 639.
    assert project["version"] == cfql.__version__
    extras = project["optional-dependencies"]["test"]
    assert any(e.startswith("jsonschema") for e in extras)


def test_extensions_use_the_stable_abi_and_the_wheel_says_so() -> None:
    for folder in (Path(cfql.__file__).parent, Path(cfql.sim.__file__).parent):
        built = sorted(p.name for p in folder.glob("_*.so"))
        assert built and all(name.endswith(".abi3.so") for name in built), built
    assert '"py_limited_api": "cp311"' in (REPO / "setup.py").read_text()


def test_schemas_ship_as_package_data() -> None:
    data = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert "schemas/*.json" in data["package-data"]["cfql"]
    assert "recursive-include src/cfql/schemas *.json" in (REPO / "MANIFEST.in").read_text()
