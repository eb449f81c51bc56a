"""Checks of scalar arguments shared by the public functions (one message style everywhere)."""

from __future__ import annotations

import math

import numpy as np

#: Most worker processes any function starts (a machine has few cores; more only cost memory and start-up).
MAX_JOBS = 32


def positive_int(name: str, value, at_most: int | None = None) -> int:
    """``value`` as an ``int`` if it is a positive integer (not a bool), at most ``at_most``; else ``ValueError``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    if at_most is not None and value > at_most:
        raise ValueError(f"{name} must be at most {at_most}, got {value!r}")
    return int(value)


def jobs(value) -> int:
    """A number of worker processes: a positive integer, at most :data:`MAX_JOBS`."""
    return positive_int("jobs", value, MAX_JOBS)


def positive_float(name: str, value) -> float:
    """``value`` as a ``float`` if it is a finite number > 0, else ``ValueError`` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    return float(value)


def finite_float(name: str, value) -> float:
    """``value`` as a ``float`` if it is a finite real number, else ``ValueError`` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return float(value)


__all__ = ["MAX_JOBS", "finite_float", "jobs", "positive_float", "positive_int"]
