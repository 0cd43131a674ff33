"""Argument checks shared by the exact solutions (``reference`` imports nothing above it)."""

from __future__ import annotations

import math


def positive(value, what: str) -> float:
    """``float(value)``, or a ValueError naming ``what`` unless it is finite and > 0."""
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be a finite number > 0; got {value!r}") from exc
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{what} must be a finite number > 0; got {value!r}")
    return v
