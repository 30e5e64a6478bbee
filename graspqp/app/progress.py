"""The progress bar of a multi-trial run: :mod:`tqdm`, on a terminal only.

The bar is one line on stderr, ``[######--------] 2/5 trials    1.3 s``, redrawn on every
advance and erased when the run ends. It is drawn only when stderr is a terminal and
``--quiet`` is not given, and only for more than one trial; otherwise nothing is written
and tqdm is not even imported (so piped output and reports carry no control characters).
"""

from __future__ import annotations

import argparse
from typing import Any, TextIO

__all__ = ["Progress", "progress_enabled", "BAR_WIDTH"]

#: Characters of the bar itself.
BAR_WIDTH = 30


class Progress:
    """A one-line tqdm bar on ``stream`` counting ``total`` items; silent when disabled.

    Args:
        total: items to count.
        stream: where the bar is drawn (stderr).
        enabled: draw at all (see :func:`progress_enabled`); a single item never gets a bar.
        label: what is counted, after the count.
    """

    def __init__(self, total: int, stream: TextIO, enabled: bool, label: str = "trials") -> None:
        self.total = total
        self.enabled = enabled and total > 1
        self._bar: Any = None
        if self.enabled:
            self._bar = _make_bar(total, stream, label)

    def advance(self, count: int = 1) -> None:
        """Count ``count`` more items done (never past ``total``) and redraw."""
        if self._bar is not None:
            self._bar.update(min(count, self.total - self._bar.n))

    def close(self) -> None:
        """Erase the bar (the summary that follows takes its place)."""
        if self._bar is not None:
            self._bar.close()


def _make_bar(total: int, stream: TextIO, label: str) -> Any:
    from tqdm import tqdm

    class TrialBar(tqdm):  # type: ignore[misc, valid-type]
        # No monitor thread: the bar is redrawn on every advance, and a command
        # should leave no thread behind.
        monitor_interval = 0

    return TrialBar(
        total=total,
        file=stream,
        desc=label,
        bar_format=f"[{{bar:{BAR_WIDTH}}}] {{n_fmt}}/{{total_fmt}} {{desc}}  {{elapsed_s:5.1f}} s",
        ascii="-#",
        leave=False,
        mininterval=0,
        miniters=1,
    )


def progress_enabled(args: argparse.Namespace, stream: TextIO) -> bool:
    """Draw a bar: not ``--quiet`` and ``stream`` is a terminal."""
    return not args.quiet and hasattr(stream, "isatty") and stream.isatty()
