"""A terminal progress bar on stderr (tqdm), silent when stderr is not a terminal.

>>> import io
>>> with ProgressBar("demo", stream=io.StringIO()) as bar:  # not a terminal: draws nothing
...     bar(0.5)
"""

from __future__ import annotations

import sys
from typing import TextIO

__all__ = ["ProgressBar"]

#: the bar counts thousandths of the work, so fractions from any callback map onto it
STEPS = 1000


class ProgressBar:
    """``with ProgressBar("simulate") as bar: bar(0.5)``: a tqdm bar; ``bar(f, note)`` moves it to the
    fraction ``f`` of the work (never backwards) and shows ``note`` (e.g. the claim running). Draws
    only on a TTY unless ``enabled`` says otherwise."""

    def __init__(self, label: str, *, stream: TextIO | None = None, enabled: bool | None = None,
                 width: int = 30) -> None:
        from tqdm import tqdm  # type: ignore[import-untyped]  # no type information (types-tqdm: not installed)

        self.stream = stream if stream is not None else sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self._bar = tqdm(total=STEPS, desc=f"{label:<22}", file=self.stream, disable=not self.enabled, leave=True,
                         mininterval=0.1,
                         bar_format=f"{{desc}} |{{bar:{width}}}| {{percentage:3.0f}}% {{elapsed}}{{postfix}}")

    def __call__(self, fraction: float, note: str | None = None) -> None:
        if not self.enabled:
            return
        n = int(round(max(0.0, min(1.0, float(fraction))) * STEPS))
        if note is not None:
            self._bar.set_postfix_str(note, refresh=False)
        if n > self._bar.n:
            self._bar.update(n - self._bar.n)
        elif note is not None:
            self._bar.refresh()

    def __enter__(self) -> ProgressBar:
        self(0.0)
        return self

    def __exit__(self, *exc: object) -> None:
        self._bar.close()
