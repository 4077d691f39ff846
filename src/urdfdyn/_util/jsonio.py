"""JSON with one rule for numbers JSON cannot hold.

JSON has no NaN or infinity. Everywhere urdfdyn writes JSON (check and inspect reports, bench
results, trajectory metadata), a non-finite float becomes the string Python's ``float()`` reads
back: ``"nan"``, ``"inf"`` or ``"-inf"``. numpy scalars and arrays become plain numbers and lists.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

__all__ = ["to_jsonable", "dumps"]


def to_jsonable(value: Any) -> Any:
    """``value`` with numpy types made plain and non-finite floats made strings (see module)."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        number = float(value)
        return number if math.isfinite(number) else str(number)
    return value


def dumps(value: Any, *, indent: int | None = 2) -> str:
    """``json.dumps`` of :func:`to_jsonable` ``(value)``; never writes NaN or Infinity tokens."""
    return json.dumps(to_jsonable(value), indent=indent, ensure_ascii=False, allow_nan=False)
