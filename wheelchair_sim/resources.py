"""Where the shipped URDF and configuration files are.

From a source checkout they are the repository's top-level ``urdf/`` and ``configs/``; after
``pip install .`` they are copies inside the package (``wheelchair_sim/data/``, see setup.py).
"""
from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def data_dir(name: str) -> Path:
    """The folder ``urdf`` or ``configs``, installed copy first, then the source checkout."""
    for candidate in (_PACKAGE / "data" / name, _PACKAGE.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(
        f"wheelchair_sim data folder {name!r} not found in {_PACKAGE / 'data'} or {_PACKAGE.parent}"
    )


def urdf_path(filename: str = "wheelchair.urdf") -> Path:
    """A URDF shipped with the package (default: the wheelchair)."""
    return data_dir("urdf") / filename


def config_path(relative: str) -> Path:
    """A file under ``configs/``, e.g. ``config_path("worlds/corridor.yaml")``."""
    return data_dir("configs") / relative
