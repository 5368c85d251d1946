"""A minimal terminal progress bar on stderr (silent when stderr is not a terminal)."""

from __future__ import annotations

import sys
import time

__all__ = ["ProgressBar"]


class ProgressBar:
    """``with ProgressBar("simulate") as bar: bar(0.5)``; draws only on a TTY unless forced."""

    def __init__(self, label: str, *, stream=None, enabled: bool | None = None, width: int = 30) -> None:
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.width = width
        self.t0 = time.perf_counter()
        self._last = -1

    def __call__(self, fraction: float) -> None:
        if not self.enabled:
            return
        pct = int(max(0.0, min(1.0, fraction)) * 100)
        if pct == self._last:
            return
        self._last = pct
        filled = pct * self.width // 100
        el = time.perf_counter() - self.t0
        self.stream.write(f"\r{self.label:<22} [{'#' * filled}{'.' * (self.width - filled)}] {pct:3d}% {el:6.1f}s")
        self.stream.flush()

    def __enter__(self) -> "ProgressBar":
        self(0.0)
        return self

    def __exit__(self, *exc) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
