"""Arguments shared by the sub-commands (scenario, --set, -o)."""
from __future__ import annotations

import argparse
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeAlias

#: exit codes of every sub-command (also in the README and ``railmbs -h``): success, a verdict
#: FAIL (``validate``), bad input (one line on stderr), a verdict UNRESOLVED (``validate``),
#: interrupted (Ctrl-C), terminated (SIGTERM)
EXIT_OK, EXIT_FAIL, EXIT_BAD_INPUT, EXIT_UNRESOLVED = 0, 1, 2, 3
EXIT_INTERRUPTED, EXIT_TERMINATED = 130, 143

#: the object ``parser.add_subparsers()`` returns, passed to each command's ``add_parser``
Subparsers: TypeAlias = "argparse._SubParsersAction[argparse.ArgumentParser]"


def add_scenario_args(p: argparse.ArgumentParser, default_out: str) -> None:
    """Add ``SCENARIO``, ``--set path=value`` and ``-o OUTDIR`` to a sub-parser."""
    p.add_argument(
        "scenario", nargs="?", default=None,
        help="scenario TOML file or bundled name (default: scenarios/skoda_e699_r65_sb8.toml)",
    )
    p.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="PATH=VALUE",
        help="override a scenario field, e.g. --set track.railpad.stiffness=2e8 (repeatable)",
    )
    p.add_argument("-o", "--out", default=None, type=Path,
                   help=f"output directory (default: out/<scenario>-{default_out})")


def _number_type(kind: type, low: float, inclusive: bool, unit: str) -> Callable[[str], Any]:
    """An argparse ``type=``: a number of ``kind`` above ``low`` (one-line error otherwise)."""
    def check(text: str) -> Any:
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{text!r} is not {'an integer' if kind is int else 'a number'}") from None
        if not math.isfinite(value) or (value < low if inclusive else value <= low):
            rel = ">=" if inclusive else ">"
            shown = f"{text} {unit}" if unit else text
            raise argparse.ArgumentTypeError(f"{shown} must be {rel} {low:g}")
        return value

    return check


def int_at_least(low: int) -> Callable[[str], int]:
    """Argparse type: an integer >= ``low``."""
    return _number_type(int, low, True, "")


def positive_float(unit: str = "") -> Callable[[str], float]:
    """Argparse type: a finite number > 0 (``unit`` such as ``"m/s"`` is named in the error)."""
    return _number_type(float, 0.0, False, unit)


class OutputDirError(ValueError):
    """The output folder cannot be used (a file, below a file, or not writable)."""


def out_dir(args: argparse.Namespace, scenario_name: str, suffix: str) -> Path:
    """The output directory chosen by ``-o`` or the default ``out/<scenario>-<suffix>``, created.

    Raises
    ------
    OutputDirError
        The folder names an existing file, lies below a file, or cannot be created or written.
    """
    out = args.out if args.out is not None else Path("out") / f"{scenario_name}-{suffix}"
    return ensure_out_dir(out)


def ensure_out_dir(out: Path, option: str = "-o") -> Path:
    """Create the output folder ``out`` and check that files can be written into it.

    Checked before any computation, so that a bad ``-o`` costs nothing and leaves nothing behind.
    """
    if out.exists() and not out.is_dir():
        raise OutputDirError(f"{option} {out}: is a file, not a folder")
    for parent in out.parents:
        if parent.exists() and not parent.is_dir():
            raise OutputDirError(f"{option} {out}: {parent} is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputDirError(f"{option} {out}: cannot create the folder ({exc.strerror})") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise OutputDirError(f"{option} {out}: the folder is not writable")
    return out
