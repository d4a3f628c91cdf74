"""Warnings where linear theory or the numerics of a frequency-domain result are doubtful.

:func:`result_warnings` returns one line per doubt (each starts with ``warning:``-free text; the
CLI prefixes ``warning``); they are stored in :attr:`frequency.results.FrequencyResult.warnings`
and in ``summary.json`` ``warnings``, for ``railmbs frf`` and every ``railmbs sweep`` case:

* **Linearity**: sigma_Q / Q_static above ``LINEARITY_SIGMA_RATIO`` = 0.5. Source: the linearity
  study (``railmbs validate --study linearity``, :mod:`validation.linearity`; figures in
  ``docs/validation.md``): one_axle_uic60, Hertz against linear contact on the same profiles,
  |sigma_Q,Hertz / sigma_Q,linear - 1| within its ``validity_tolerance`` (5 %) at 10, 20 and
  30 m/s up to sigma_Q / Q_static = 0.50 (largest deviation 1.2 %, 30 m/s); first beyond it at
  0.75 (30 m/s, -7.8 %), 0.84 (20 m/s, -6.9 %) and 1.2 (10 m/s, -6.1 %). That ratio measures the
  variance only: loss of contact, which changes the peaks first, is the next warning.
* **Loss of contact**: the Gaussian probability P(Q < 0) = Phi(-Q_static / sigma_Q)
  (:func:`frequency.contact.gaussian_loss_fraction`) above ``LOSS_PROBABILITY`` (1e-3, i.e.
  Q_static < 3.09 sigma_Q): the linear contact would pull on the rail, which the Hertz contact
  cannot.
* **Band**: the roughness band c / wavelength_max .. c / wavelength_min runs past the frequency
  range [min_hz, max_hz]: the sigmas leave out the roughness outside it.
* **Modes**: the rail or sleeper Ritz modes did not converge to their ``tolerance``
  (``modes = auto`` stopped at its cap, or a fixed ``modes`` changes the outputs by more than the
  tolerance when refined).
* **Quadrature**: the sigma quadrature stopped before its tolerance.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from frequency.contact import gaussian_loss_fraction

__all__ = ["result_warnings", "LINEARITY_SIGMA_RATIO", "LOSS_PROBABILITY"]

#: sigma_Q / Q_static up to which the linearity study shows Hertz and linear contact within 5 %
#: at every speed studied (10-30 m/s: within 1.2 % up to 0.50, -7.8 % at 0.75; docs/validation.md)
LINEARITY_SIGMA_RATIO = 0.5
#: largest Gaussian probability of a tensile linear contact force, P(Q < 0) [-]
LOSS_PROBABILITY = 1e-3


def _wheels(mask: np.ndarray) -> str:
    idx = np.flatnonzero(mask) + 1
    return ("wheel " if idx.size == 1 else "wheels ") + ", ".join(str(i) for i in idx)


def result_warnings(res: Any) -> list[str]:
    """Warnings of a :class:`frequency.results.FrequencyResult` (one line each).

    Parameters
    ----------
    res : FrequencyResult
        A solution with its quadrature and mode convergence.

    Returns
    -------
    list of str
        Human-readable lines naming the quantity, the value with its unit and the threshold.
    """
    sc = res.scenario
    out: list[str] = list(sc.input_warnings())  # inputs outside their typical range
    q0 = np.asarray(res.static_loads, dtype=float)
    sq = np.asarray(res.sigma("Q"), dtype=float)
    ratio = sq / q0
    worst = int(np.argmax(ratio))
    if np.any(ratio > LINEARITY_SIGMA_RATIO):
        out.append(
            f"sigma_Q / Q_static = {ratio[worst]:.3g} at wheel {worst + 1} (sigma_Q = "
            f"{sq[worst] / 1e3:.4g} kN, Q_static = {q0[worst] / 1e3:.4g} kN) exceeds "
            f"{LINEARITY_SIGMA_RATIO:g}, beyond which the linearity study (docs/validation.md) "
            f"does not show Hertz and linear contact within 5 %: linear theory is doubtful "
            f"({_wheels(ratio > LINEARITY_SIGMA_RATIO)})")
    p_loss = np.asarray(gaussian_loss_fraction(q0, np.where(sq > 0, sq, np.nan)), dtype=float)
    p_loss = np.nan_to_num(p_loss, nan=0.0)
    if np.any(p_loss > LOSS_PROBABILITY):
        w = int(np.argmax(p_loss))
        out.append(
            f"P(Q < 0) = Phi(-Q_static / sigma_Q) = {p_loss[w]:.2g} at wheel {w + 1} "
            f"(Q_static / sigma_Q = {q0[w] / sq[w]:.3g}) exceeds {LOSS_PROBABILITY:g}: the "
            f"linear contact probably separates (loss of contact, not in the linear model; "
            f"{_wheels(p_loss > LOSS_PROBABILITY)})")
    quad = res.quadrature
    if quad is not None:
        r_lo, r_hi = quad.roughness_band_hz
        f_lo, f_hi = float(sc.frequency.min_hz), float(sc.frequency.max_hz)
        if r_hi <= f_lo or r_lo >= f_hi:
            out.append(
                f"roughness band {r_lo:.4g}..{r_hi:.4g} Hz (c / wavelength_max .. "
                f"c / wavelength_min) does not overlap the frequency range {f_lo:g}..{f_hi:g} Hz: "
                f"every sigma is 0")
        else:
            if r_hi > f_hi:
                out.append(
                    f"roughness band runs to {r_hi:.4g} Hz (c / wavelength_min), past "
                    f"frequency.max_hz = {f_hi:g} Hz: the sigmas leave out the roughness above "
                    f"{f_hi:g} Hz (raise frequency.max_hz to {r_hi:.4g} Hz)")
            if r_lo < f_lo:
                out.append(
                    f"roughness band starts at {r_lo:.4g} Hz (c / wavelength_max), below "
                    f"frequency.min_hz = {f_lo:g} Hz: the sigmas leave out the roughness below "
                    f"{f_lo:g} Hz (lower frequency.min_hz to {r_lo:.4g} Hz)")
        if not quad.converged:
            out.append(
                f"sigma quadrature stopped at {quad.points} points before its tolerance "
                f"{quad.rtol:g} on sigma^2 (estimated relative error of sigma up to "
                f"{quad.max_sigma_relative_error:.2g})")
    for part, m in res.mode_convergence.items():
        if not m.converged:
            how = ("modes = auto stopped at" if m.auto else "the fixed number of modes")
            out.append(
                f"{part} Ritz modes not converged: {how} {m.modes}; one more refinement changes "
                f"the {part} outputs by {m.change:.2g} of their peak (> track.{part}.tolerance "
                f"= {m.tolerance:g})")
    return out
