"""Optional dependencies: plotting, GIF writing and the Gymnasium environments.

The core, the simulator, the learners and the experiments need only NumPy, SciPy and cffi.
Figures and pictures need ``matplotlib`` and Pillow (``pip install cfql[plot]``; Pillow alone,
for trajectory pictures and GIF replays: ``cfql[gif]``), the Gymnasium environments need
``gymnasium`` (``pip install cfql[gym]``); ``pip install cfql[all]`` installs every extra.
A feature whose dependency is missing raises :class:`DependencyNotInstalled` saying which
extra to install, as Gymnasium does for its own optional dependencies.
"""

from __future__ import annotations

import importlib
from types import ModuleType

#: Import name -> (distribution, extra of cfql that installs it).
EXTRAS: dict[str, tuple[str, str]] = {
    "matplotlib": ("matplotlib", "plot"),
    "PIL": ("Pillow", "plot"),
    "gymnasium": ("gymnasium", "gym"),
}


class DependencyNotInstalled(ImportError):
    """An optional dependency of the requested feature is not installed."""


def require(module: str, feature: str) -> ModuleType:
    """Import ``module`` (a key of :data:`EXTRAS`, or a submodule of one) for ``feature``.

    Raises:
        DependencyNotInstalled: With the ``pip install cfql[...]`` line that fixes it.
    """
    top = module.split(".")[0]
    dist, extra = EXTRAS[top]
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name != top:
            raise  # The package is there but something else is missing: not the extra's fault.
        raise DependencyNotInstalled(
            f"{feature} needs {dist}, which is not installed: pip install cfql[{extra}]"
        ) from exc
