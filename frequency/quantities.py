"""The quantity vocabulary of every railmbs output: names, SI units, meanings, column names.

One registry (:data:`QUANTITIES`) serves the frequency domain (:mod:`frequency.results`), the
time domain (:mod:`railmbs.results`) and the validation: every file, table and figure looks the
unit and the description of a quantity up here. Signs follow ``docs/conventions.md`` (forces
positive in compression, displacements positive downward, roughness upward).

Naming of wheels and columns (the same in frequency- and time-domain files):

* the dimension ``wheel`` of every netCDF/xarray dataset has the integer coordinate 1..p (1 the
  leading wheel; ``input_wheel`` likewise for FRFs), the recorded sleepers of a passage the
  integer coordinate ``sleeper`` 1..n. Integers select and align without string parsing
  (``ds.sel(wheel=1)``, ``fd.sigma_Q - td.sigma_Q``) and are native netCDF.
* a CSV column is ``<quantity>_w<wheel> [<unit>]`` (``Q_w1 [N]``, ``Q1_w2 [N]``) under a wheel and
  ``<quantity>_s<sleeper> [<unit>]`` at a recorded sleeper. The letter ``w``/``s`` keeps the
  wheel number apart from the digit of the quantity name (``Q1`` railpad force: ``Q1_w2`` is
  unambiguous where ``Q1_2`` was not). Every column carries its unit in brackets, the axis
  included (``f [Hz]``, ``t [s]``).
* PSD units are written ``N^2/Hz``, ``(N m)^2/Hz``, ``(m/s^2)^2/Hz`` (:func:`psd_unit`).
"""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["QuantityInfo", "QUANTITIES", "COMPARED", "info", "unit", "description", "psd_unit",
           "column", "wheel_column", "sleeper_column", "wheel_coordinate"]


@dataclass(frozen=True)
class QuantityInfo:
    """One entry of the registry.

    Attributes
    ----------
    name : str
        Short name used in every file (``Q``, ``Q1``, ``v2``, ...).
    unit : str
        SI unit (``N``, ``m``, ``N m``, ``m/s^2``).
    description : str
        Meaning, "under the wheel" for under-wheel records.
    """

    name: str
    unit: str
    description: str


def _entries(*rows: tuple[str, str, str]) -> dict[str, QuantityInfo]:
    return {n: QuantityInfo(n, u, d) for n, u, d in rows}


#: every quantity of every output: name -> :class:`QuantityInfo`
QUANTITIES: dict[str, QuantityInfo] = _entries(
    ("Q", "N", "dynamic wheel-rail contact force (compression positive)"),
    ("Q1", "N", "railpad force per rail seat under the wheel"),
    ("Q2", "N", "force into the ground (ballast springs and dampers) under the half sleeper"),
    ("v1", "m", "rail deflection under the wheel (downward positive)"),
    ("v2", "m", "sleeper deflection at the rail seat under the wheel"),
    ("z", "m", "wheel-centre displacement (downward positive)"),
    ("M1", "N m", "rail bending moment under the wheel (sagging positive)"),
    ("M2_seat", "N m", "sleeper bending moment at the rail seat"),
    ("M2_centre", "N m", "sleeper bending moment at the sleeper centre"),
    ("a1", "m/s^2", "rail acceleration under the wheel"),
    ("a2", "m/s^2", "sleeper acceleration at the rail seat under the wheel"),
    ("az", "m/s^2", "wheel-centre acceleration"),
    ("r", "m", "roughness plus defects seen by the wheel (upward positive)"),
)

#: under-wheel quantities both domains give, compared by the validation
COMPARED: tuple[str, ...] = ("Q", "Q1", "Q2", "v1", "v2", "z", "M1", "a2")


def info(name: str) -> QuantityInfo:
    """The registry entry of ``name``.

    Raises
    ------
    KeyError
        ``name`` is not a railmbs quantity (the message lists the known ones).
    """
    try:
        return QUANTITIES[name]
    except KeyError:
        raise KeyError(f"unknown quantity {name!r}; known: {', '.join(QUANTITIES)}") from None


def unit(name: str) -> str:
    """SI unit of quantity ``name`` (``"N"`` for ``Q``)."""
    return info(name).unit


def description(name: str) -> str:
    """Meaning of quantity ``name``."""
    return info(name).description


def psd_unit(u: str) -> str:
    """Unit of a one-sided PSD per Hz of a signal in unit ``u``: ``N`` -> ``N^2/Hz``.

    A compound unit is parenthesised (``N m`` -> ``(N m)^2/Hz``, ``m/s^2`` -> ``(m/s^2)^2/Hz``).
    """
    simple = u.isalpha()
    return f"{u}^2/Hz" if simple else f"({u})^2/Hz"


def column(label: str, u: str) -> str:
    """A CSV column name with its unit: ``column("f", "Hz")`` -> ``"f [Hz]"``."""
    return f"{label} [{u}]"


def wheel_column(name: str, wheel: int, u: str | None = None) -> str:
    """CSV column of ``name`` under wheel ``wheel`` (1-based): ``Q_w1 [N]``.

    ``u`` replaces the registry unit (``psd_unit(unit(name))`` for a PSD table).
    """
    return column(f"{name}_w{wheel}", unit(name) if u is None else u)


def sleeper_column(name: str, sleeper: int, u: str | None = None) -> str:
    """CSV column of ``name`` at recorded sleeper ``sleeper`` (1-based): ``Q1_s1 [N]``."""
    return column(f"{name}_s{sleeper}", unit(name) if u is None else u)


def wheel_coordinate(p: int) -> list[int]:
    """The ``wheel`` (and ``input_wheel``) coordinate of a dataset with ``p`` wheels: 1..p."""
    return list(range(1, p + 1))
