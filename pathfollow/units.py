"""Units of speeds and frequencies: models compute in rad/s; engineers read rev/min and Hz.

Examples
--------
>>> import numpy as np
>>> import pathfollow as pf
>>> print(round(pf.units.from_rad_per_s(2 * np.pi, "Hz"), 12), round(pf.units.to_rad_per_s(60.0, "rpm"), 6))
1.0 6.283185
"""

from __future__ import annotations

import numpy as np

from .errors import InvalidInputError

__all__ = ["SPEED_UNITS", "FREQUENCY_UNITS", "from_rad_per_s", "to_rad_per_s"]

SPEED_UNITS = {"rad/s": 1.0, "rpm": 60 / (2 * np.pi), "Hz": 1 / (2 * np.pi)}
"""Factors from rad/s to each unit (``rpm``: revolutions per minute)."""
FREQUENCY_UNITS = {"rad/s": 1.0, "Hz": 1 / (2 * np.pi), "rpm": 60 / (2 * np.pi)}


def _factor(unit: str) -> float:
    if unit not in SPEED_UNITS:
        raise InvalidInputError(f"unknown unit {unit!r}; choose one of {', '.join(SPEED_UNITS)}")
    return SPEED_UNITS[unit]


def from_rad_per_s(values, unit: str):
    """``values`` (rad/s) in ``unit`` ("rad/s", "rpm" or "Hz")."""
    return np.asarray(values) * _factor(unit)


def to_rad_per_s(values, unit: str):
    """``values`` given in ``unit`` in rad/s."""
    return np.asarray(values) / _factor(unit)
