"""Names that moved out of the package's top level: each still resolves, with a
``DeprecationWarning`` that names where it lives now (private module)."""

from __future__ import annotations

import warnings
from typing import Any

#: Old top-level name → the module that holds it now.
MOVED = {
    "PARAMETER_NAMES": "paper",
    "POINT_NAMES": "paper",
    "LIMIT_NAMES": "paper",
    "STROKE_LIMITS": "paper",
}


def __getattr__(name: str) -> Any:
    """The package's module ``__getattr__`` (PEP 562): a moved name, with a warning."""
    if name in MOVED:
        import importlib

        where = MOVED[name]
        warnings.warn(
            f"hydroarm.{name} is deprecated: use hydroarm.{where}.{name}", DeprecationWarning, stacklevel=2
        )
        return getattr(importlib.import_module(f"hydroarm.{where}"), name)
    raise AttributeError(f"module 'hydroarm' has no attribute {name!r}")
