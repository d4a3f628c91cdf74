"""Number formatting of the console tables and reports: one rule for every output.

* :func:`fmt_number`: four significant digits, trailing zeros kept (``34.40``, ``0.1163``),
  plain notation for ``1e-3 <= |x| < 1e6`` and scientific (``1.570e-05``) outside;
* :func:`fmt_range`: an interval ``lo .. hi`` in the same notation for both ends;
* :func:`display_unit`: the unit a table shows an SI quantity in (``kN`` for ``N``, ``mm`` for
  ``m``), so a column of forces or deflections reads without exponents;
* :func:`plural`: ``1 wheel``, ``4 wheels``.
"""
from __future__ import annotations

import math

__all__ = ["fmt_number", "fmt_range", "fmt_seconds", "display_unit", "plural"]

#: SI unit -> (display unit, factor SI -> display)
_DISPLAY: dict[str, tuple[str, float]] = {
    "N": ("kN", 1e-3),
    "m": ("mm", 1e3),
    "N m": ("kN m", 1e-3),
    "Pa": ("MPa", 1e-6),
}


def _plain(x: float) -> bool:
    return x == 0.0 or 1e-3 <= abs(x) < 1e6


def _digits_after_point(x: float, digits: int) -> int:
    if x == 0.0:
        return digits - 1
    return max(digits - 1 - math.floor(math.log10(abs(x))), 0)


def fmt_number(x: float | None, unit: str = "", digits: int = 4) -> str:
    """``x`` with ``digits`` significant digits (see the module docstring); ``-`` for None.

    Infinite and NaN values print as ``inf``, ``-inf`` and ``nan``.
    """
    if x is None:
        return "-"
    v = float(x)
    if not math.isfinite(v):
        s = "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    elif _plain(v):
        s = f"{v:.{_digits_after_point(v, digits)}f}"
    else:
        s = f"{v:.{digits - 1}e}"
    return f"{s} {unit}" if unit else s


def fmt_range(lo: float, hi: float, unit: str = "", digits: int = 4) -> str:
    """Interval ``lo .. hi`` with both ends in the same notation (scientific if either needs it).

    A narrow interval gets more digits (up to 8) until its two ends print differently.
    """
    for d in range(digits, 9):
        if all(math.isfinite(v) and _plain(v) for v in (lo, hi)):
            a, b = fmt_number(lo, digits=d), fmt_number(hi, digits=d)
        else:
            a, b = f"{lo:.{d - 1}e}", f"{hi:.{d - 1}e}"
        if a != b or lo == hi:
            break
    s = f"{a} .. {b}"
    return f"{s} {unit}" if unit else s


def fmt_seconds(t: float) -> str:
    """A wall time: ``0.31 s``, ``12.4 s``, ``258 s`` (three significant digits, at most 0 dp)."""
    if t < 10:
        return f"{t:.2f} s"
    if t < 100:
        return f"{t:.1f} s"
    return f"{t:.0f} s"


def display_unit(unit: str) -> tuple[str, float]:
    """The unit a table shows an SI quantity of ``unit`` in, and the factor SI -> display."""
    return _DISPLAY.get(unit, (unit, 1.0))


def plural(n: int, word: str, plural_word: str | None = None) -> str:
    """``"1 wheel"``, ``"4 wheels"`` (``plural_word`` for irregular plurals)."""
    return f"{n} {word if n == 1 else (plural_word or word + 's')}"
