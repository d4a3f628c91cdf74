"""Regenerate the golden run (``tests/golden/*.npz``) after an intentional change of the physics.

Usage::

    python tests/golden/make_golden.py --reason "why the numbers changed" [--only fd|td]

The reason is appended, with the date and the code version, to ``tests/golden/CHANGES.md``.
"""
from __future__ import annotations

import argparse
import datetime
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from cases import FD_FILE, GOLDEN_DIR, TD_FILE, frequency_domain_arrays, time_domain_arrays  # noqa: E402


def main() -> int:
    """Write the golden arrays and log the reason."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reason", required=True, help="why the golden run changes (logged)")
    ap.add_argument("--only", choices=["fd", "td"], help="regenerate one part only")
    args = ap.parse_args()
    parts = []
    if args.only in (None, "fd"):
        np.savez_compressed(FD_FILE, **frequency_domain_arrays())
        parts.append("frequency domain")
    if args.only in (None, "td"):
        np.savez_compressed(TD_FILE, **time_domain_arrays())
        parts.append("time domain")
    rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                         cwd=GOLDEN_DIR).stdout.strip() or "unknown"
    with (GOLDEN_DIR / "CHANGES.md").open("a") as fh:
        fh.write(f"- {datetime.date.today().isoformat()} (on {rev}), {' and '.join(parts)}: "
                 f"{args.reason}\n")
    print(f"wrote {', '.join(parts)} golden arrays; reason logged in CHANGES.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
