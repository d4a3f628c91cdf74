"""Versions of Python and of the libraries a validation run used (recorded in its report)."""
from __future__ import annotations

import importlib.metadata as md
import platform

__all__ = ["PACKAGES", "software_versions"]

#: distributions whose versions are recorded (None when not installed)
PACKAGES = ("railmbs", "numpy", "scipy", "exudyn", "dask", "distributed", "matplotlib",
            "pydantic", "xarray")


def software_versions() -> dict[str, str | None]:
    """Versions of Python, the platform and :data:`PACKAGES` [-]."""
    out: dict[str, str | None] = {"python": platform.python_version(),
                                  "platform": platform.platform()}
    for pkg in PACKAGES:
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = None
    return out
