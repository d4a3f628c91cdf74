"""Entry point of the ``railmbs`` console script.

Sub-commands are registered in :data:`COMMANDS` as ``name -> module``; each module provides
``add_parser(subparsers)`` (building its argparse sub-parser) and ``run(args) -> int``.
"""
from __future__ import annotations

import argparse
import importlib
import sys
from types import ModuleType

#: sub-command name -> module implementing it (imported only when needed)
COMMANDS: dict[str, str] = {
    "frf": "railmbs_cli.frf_cmd",
    "sweep": "railmbs_cli.sweep_cmd",
    "simulate": "railmbs_cli.simulate_cmd",
    "validate": "railmbs_cli.validate_cmd",
    "ground": "railmbs_cli.ground_cmd",
    "ground-frf": "railmbs_cli.ground_frf_cmd",
}


def _available() -> dict[str, ModuleType]:
    mods = {}
    for name, modname in COMMANDS.items():
        try:
            mods[name] = importlib.import_module(modname)
        except ModuleNotFoundError as exc:  # a sub-command not built yet, or its extra missing
            if exc.name == modname:
                continue
            raise
    return mods


def build_parser() -> argparse.ArgumentParser:
    """Return the top-level argument parser with every available sub-command."""
    parser = argparse.ArgumentParser(
        prog="railmbs",
        description="Railway track and ground-borne vibration (frequency domain, time domain, "
        "validation).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for mod in _available().values():
        mod.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the process exit code (0 success, 2 bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except BrokenPipeError:  # output piped into `head` and closed: not an error of the run
        sys.stderr.close()
        return 0
    except (ValueError, TypeError, FileNotFoundError) as exc:
        # every input problem of the project subclasses ValueError/TypeError with a one-line cause
        print(f"railmbs {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
