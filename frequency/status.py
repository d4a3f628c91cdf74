"""Status lines of the long-running commands: one line on stderr per phase.

``railmbs validate`` spends tens of seconds after its passages in the prediction, the comparison,
the figures and the report; :func:`status` tells the user which phase runs, with the time since
the process started, so a quiet terminal never means a hung run. Lines go to stderr (the results
on stdout stay clean for piping).
"""
from __future__ import annotations

import sys
import time

__all__ = ["status", "tqdm_disable"]

_T0 = time.perf_counter()


def status(message: str, enabled: bool = True) -> None:
    """Print ``[  12.3 s] message`` on stderr (flushed) when ``enabled``."""
    if enabled:
        print(f"[{time.perf_counter() - _T0:7.1f} s] {message}", file=sys.stderr, flush=True)


def tqdm_disable(requested: bool) -> bool | None:
    """The ``disable`` argument of a tqdm bar: a bar on a terminal only, none when not requested.

    tqdm redraws a bar with carriage returns; written to a file or pipe (CI logs) every redraw
    and the closing line land one after the other, so the bar appears printed twice. ``None``
    lets tqdm disable itself when stderr is not a terminal (tqdm's documented behaviour).
    """
    return None if requested else True
