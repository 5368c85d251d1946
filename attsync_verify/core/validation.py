"""Validation of scalar inputs shared by every public entry point (one implementation each)."""

from __future__ import annotations

import numbers

import numpy as np

from ..errors import ConfigError

__all__ = ["positive_number"]


def positive_number(value: object, name: str) -> float:
    """``value`` as a positive finite float, or a :class:`~attsync_verify.errors.ConfigError`
    whose message names ``name`` and the value.

    Parameters
    ----------
    value : object
        a real number (int, float, numpy scalar or 0-d array); booleans and strings are refused.
    name : str
        how the message names the field, e.g. ``"dt"``, ``"`k_v`"`` or ``"[delay] T"``.

    Returns
    -------
    float

    Raises
    ------
    ConfigError
        "NAME must be a number", "NAME must be finite" or "NAME must be positive", with the value.

    Examples
    --------
    >>> positive_number(0.5, "dt")
    0.5
    >>> positive_number(-1, "[delay] T")
    Traceback (most recent call last):
    ...
    attsync_verify.errors.ConfigError: [delay] T must be positive, got -1
    """
    from ..limits import clip

    a = value
    if isinstance(a, np.ndarray) and a.ndim == 0:
        a = a[()]
    if isinstance(a, (bool, np.bool_)) or not isinstance(a, numbers.Real):
        raise ConfigError(f"{name} must be a number, got {clip(value)}")
    try:
        v = float(a)
    except OverflowError:  # an integer beyond float64
        v = float("inf")
    if not np.isfinite(v):
        raise ConfigError(f"{name} must be finite, got {clip(value)}")
    if v <= 0:
        raise ConfigError(f"{name} must be positive, got {clip(value)}")
    return v
