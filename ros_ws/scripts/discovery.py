"""Find the plug-in modules of the workspace packages (``<package>.<kind>.<name>``)."""
from __future__ import annotations

import importlib
import pkgutil

PACKAGES = ("tail_dynamics", "tail_control", "tail_drivers", "legged_sim")


def discover(kind: str, exclude: set[str]) -> dict[str, str]:
    """Map name -> module path of every ``<package>.<kind>.<name>`` module, less ``exclude``."""
    found = {}
    for pkg in PACKAGES:
        try:
            container = importlib.import_module(f"{pkg}.{kind}")
        except ModuleNotFoundError:
            continue
        for info in pkgutil.iter_modules(container.__path__):
            if info.name not in exclude and not info.name.startswith("_"):
                found[info.name] = f"{pkg}.{kind}.{info.name}"
    return found
