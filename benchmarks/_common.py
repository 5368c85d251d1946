"""What every benchmark prints beside its ratios (imported by the scripts in this folder)."""

from __future__ import annotations

import os


def load_average() -> str:
    """The machine's load averages and CPU count, in words (timings are only comparable within a run)."""
    try:
        la = os.getloadavg()
        return f"load average {la[0]:.1f} / {la[1]:.1f} / {la[2]:.1f} on {os.cpu_count()} CPUs"
    except OSError:
        return "load average unavailable"
