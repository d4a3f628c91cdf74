"""Entry point of the ``railmbs`` console script.

Sub-commands are registered in :data:`COMMANDS` as ``name -> module``; each module provides
``add_parser(subparsers)`` (building its argparse sub-parser) and ``run(args) -> int``, which
parses, calls the library and prints. Every start builds every sub-parser, so a command module
imports the project (numpy, scipy, pydantic, matplotlib) inside ``run``: ``railmbs -h`` stays
at about 0.2 s instead of 1.5 s. Exit codes: :mod:`railmbs_cli.common` (``EXIT_*``).
"""
from __future__ import annotations

import argparse
import importlib
import signal
import sys
from types import FrameType, ModuleType

from railmbs_cli.common import EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_OK, EXIT_TERMINATED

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


#: the exit codes as ``railmbs -h`` and every command's ``-h`` state them (also in the README)
EXIT_CODES_HELP = (
    "exit codes: 0 success; 1 a validation verdict FAIL (validate); 2 bad input (one line on "
    "stderr naming the key, option or file, the value and the unit); 3 a validation verdict "
    "UNRESOLVED (validate: the ensemble cannot resolve a quantity; the report lists the passages "
    "that would); 130 interrupted (Ctrl-C); 143 terminated (SIGTERM)."
)


def build_parser() -> argparse.ArgumentParser:
    """Return the top-level argument parser with every available sub-command.

    Every parser's epilog lists the exit codes (:data:`EXIT_CODES_HELP`).
    """
    parser = argparse.ArgumentParser(
        prog="railmbs",
        description="Railway track and ground-borne vibration (frequency domain, time domain, "
        "validation).",
        epilog=EXIT_CODES_HELP,
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for mod in _available().values():
        mod.add_parser(sub)
    for p in sub.choices.values():
        p.epilog = f"{p.epilog} {EXIT_CODES_HELP}" if p.epilog else EXIT_CODES_HELP
    return parser


class Terminated(KeyboardInterrupt):
    """SIGTERM received: unwinds like Ctrl-C (workers ended, nothing half-written)."""


def on_sigterm(signum: int, frame: FrameType | None) -> None:
    """SIGTERM handler: raise :class:`Terminated` in the main thread."""
    raise Terminated()


def _one_line(exc: BaseException) -> str:
    """The message of ``exc`` on one line (a multi-line cause is joined with ``; ``)."""
    text = str(exc).strip() or type(exc).__name__
    return "; ".join(line.strip() for line in text.splitlines() if line.strip())


def _os_error(exc: OSError) -> str:
    """One line for a file-system error, naming the file and the cause."""
    where = f"{exc.filename}: " if exc.filename else ""
    return f"{where}{exc.strerror or _one_line(exc)}"


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the process exit code.

    0 success, 1 a verdict FAIL and 3 UNRESOLVED (``validate``), 2 bad input (one line on stderr
    naming the key, option or file, the value and the unit), 130 interrupted (Ctrl-C), 143
    terminated (SIGTERM).
    """
    from frequency.outputs import set_command_line

    parser = build_parser()
    args = parser.parse_args(argv)
    previous = signal.signal(signal.SIGTERM, on_sigterm)
    # the provenance of every file written: the command as typed
    set_command_line(["railmbs", *(sys.argv[1:] if argv is None else argv)])
    try:
        return int(args.func(args) or EXIT_OK)
    except BrokenPipeError:  # output piped into `head` and closed: not an error of the run
        sys.stderr.close()
        return EXIT_OK
    except Terminated:
        print(f"railmbs {args.command}: terminated (SIGTERM)", file=sys.stderr)
        return EXIT_TERMINATED
    except KeyboardInterrupt:
        print(f"railmbs {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (ValueError, TypeError) as exc:
        # every input problem of the project subclasses ValueError/TypeError with a one-line cause
        print(f"railmbs {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:  # a file that cannot be read or written (missing, a folder, no access)
        print(f"railmbs {args.command}: error: {_os_error(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    finally:
        signal.signal(signal.SIGTERM, previous)
        set_command_line(None)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
