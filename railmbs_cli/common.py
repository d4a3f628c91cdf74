"""Arguments shared by the sub-commands (scenario, --set, -o)."""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import TypeAlias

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


def out_dir(args: argparse.Namespace, scenario_name: str, suffix: str) -> Path:
    """The output directory chosen by ``-o`` or the default ``out/<scenario>-<suffix>``."""
    return args.out if args.out is not None else Path("out") / f"{scenario_name}-{suffix}"
