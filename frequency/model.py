"""Coupled vehicle-track model in the frequency domain (eq. 2.6, 2.9-2.12).

The finite hinged rail on its support (:mod:`frequency.rail`, :mod:`frequency.foundation`), the
vehicles (:mod:`frequency.vehicle`) and the linearised contact (:mod:`frequency.contact`) are
coupled by eq. 2.6, Q = (alpha_w + alpha_r + diag(1 / k_lin))^-1 r, and every other output
follows by chaining (eq. 2.9): Q -> v1, M1, Q1 -> v2, Q2, M2, and z = -alpha_w Q; accelerations
are -w^2 times displacements. The coupling, the roughness phasors exp(-i w a_j / c), the PSDs
S_q = S_xi |(T H) rho|^2 (eq. 2.10-2.12) and the sigma quadrature are those of
:mod:`frequency.coupling`, where the sign conventions are derived (``docs/conventions.md``).
"""
from __future__ import annotations

import dataclasses
import functools
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from frequency import contact as _contact
from frequency import coupling as _coupling
from frequency import discrete_track as _discrete_track
from frequency import quadrature as _quad
from frequency import rail as _rail
from frequency import roughness as _rough
from frequency import sleeper as _sleeper
from frequency import validity as _validity
from frequency import vehicle as _vehicle
from frequency.quantities import info as quantity_info
from frequency.foundation import support_stiffness
from frequency.results import (
    FrequencyResult,
    ModeConvergence,
    Quantity,
    SigmaQuadrature,
)
from frequency.scenario import Scenario

__all__ = ["solve", "frequency_axis", "half_length", "track_receptances", "support_stiffness"]

#: the paper's rail half length (section 2.1.2) [m], kept beyond the outer wheels by ``auto``
PAPER_HALF_LENGTH = 12.12


def frequency_axis(scenario: Scenario) -> np.ndarray:
    """Output grid [Hz] of the ``[frequency]`` section: linear, log or the explicit list."""
    fa = scenario.frequency
    if fa.frequencies is not None:
        return np.asarray(fa.frequencies, dtype=float)
    if fa.spacing == "log":
        return np.geomspace(fa.min_hz, fa.max_hz, fa.count)
    return np.linspace(fa.min_hz, fa.max_hz, fa.count)


def half_length(scenario: Scenario, extent: float) -> float:
    """Rail half length L [m]: given, or ``auto`` = extent/2 + 12.12 m (the paper's L per load)."""
    hl = scenario.track.rail.half_length
    if hl == "auto":
        return 0.5 * extent + PAPER_HALF_LENGTH
    if hl <= 0.5 * extent:
        raise ValueError(
            f"track.rail.half_length = {hl} m must exceed half the wheel extent {0.5 * extent} m"
        )
    return float(hl)


def _check_freqs(f_hz: np.ndarray) -> np.ndarray:
    """41 check frequencies [Hz] of the mode convergence: 40 log-spaced over [f[0], f[-1]]."""
    return np.unique(np.concatenate([np.geomspace(f_hz[0], f_hz[-1], 40), f_hz[[-1]]]))


def frequency_range(scenario: Scenario) -> tuple[float, float]:
    """Frequency range [min_hz, max_hz] of the model [Hz] (modes, sigmas), whatever the grid."""
    fa = scenario.frequency
    return float(fa.min_hz), float(fa.max_hz)


def track_receptances(scenario: Scenario, f_hz: np.ndarray, x: np.ndarray, L: float,
                      modes: int | None = None, sleeper_frf: _sleeper.SleeperFRF | None = None,
                      support_forces: bool = True
                      ) -> tuple[_sleeper.SleeperFRF, _rail.RailFRF]:
    """Sleeper and rail FRFs at frequencies ``f_hz`` [Hz] and wheel positions ``x`` [m].

    Returns ``(sleeper_frf, rail_frf)`` (:class:`frequency.sleeper.SleeperFRF`,
    :class:`frequency.rail.RailFRF`); ``modes`` fixes the number of rail modes. The exact
    discrete track skips the railpad forces at every sleeper with ``support_forces = False``.
    """
    tr = scenario.track
    omega = 2.0 * np.pi * np.asarray(f_hz, dtype=float)
    sl = sleeper_frf if sleeper_frf is not None else _sleeper.converged_sleeper_frf(
        tr, omega, 2.0 * np.pi * _check_freqs(np.asarray(f_hz)))
    d = tr.sleeper.spacing
    N = modes if modes is not None else 16
    k_s = support_stiffness(scenario, omega, sl)
    if tr.support == "continuous":
        return sl, _rail.rail_continuous(tr.rail, L, N, x, omega, k_s, d * k_s)
    xs = _rail.sleeper_positions(L, d, x[0], tr.discrete.wheel_offset)
    if tr.discrete.method == "exact":
        return sl, _discrete_track.rail_discrete_exact(tr.rail, L, x, omega, k_s, xs,
                                                       support_forces)
    return sl, _rail.rail_discrete(tr.rail, L, N, x, omega, k_s, xs)


#: largest number of rail modes ``modes = auto`` tries [-]
MAX_RAIL_MODES = 8192


def _rail_change(scenario: Scenario, fc: np.ndarray, x: np.ndarray, L: float, sl_check: Any,
                 prev: Any, N2: int) -> tuple[Any, float]:
    """Rail FRFs with N2 modes at ``fc`` and their largest relative change from ``prev``."""
    _, cur = track_receptances(scenario, fc, x, L, N2, sl_check)
    change = max(
        _sleeper.relative_change(cur.receptance, prev.receptance),
        _sleeper.relative_change(cur.moment, prev.moment),
        _sleeper.relative_change(cur.seat_force, prev.seat_force),
    )
    return cur, change


#: largest number of rail modes a model is built with at all: past it the input is refused [-]
RAIL_MODES_SIZE_LIMIT = 8192


class ModelSizeError(ValueError):
    """The model would be too large to build; the message gives the estimate and the inputs."""


def _check_model_size(scenario: Scenario, n_modes: int, L: float, n_freq: int,
                      wavelength: float) -> None:
    """Refuse, before any allocation, a rail needing more than ``RAIL_MODES_SIZE_LIMIT`` modes.

    The sine modes must resolve the free bending wavelength at the highest frequency over the
    rail length 2L; the memory estimate counts one complex (n_freq, N) array of the convergence
    check (the solution holds several, on more frequencies).
    """
    if n_modes <= RAIL_MODES_SIZE_LIMIT:
        return
    rail = scenario.track.rail
    gib = 16.0 * n_freq * n_modes / 2**30
    raise ModelSizeError(
        f"track.rail: the bending wavelength at frequency.max_hz = {scenario.frequency.max_hz:g} "
        f"Hz is {wavelength:.3g} m, which needs about {n_modes:.3g} Ritz modes over 2L = "
        f"{2 * L:.4g} m (limit {RAIL_MODES_SIZE_LIMIT}; {gib:.3g} GiB for each array of the "
        f"{n_freq} check frequencies alone): check track.rail.second_moment = "
        f"{rail.second_moment:g} m^4 and track.rail.mass_per_length = "
        f"{rail.mass_per_length:g} kg/m")


def _converged_rail_modes(scenario: Scenario, f_range: np.ndarray, x: np.ndarray, L: float,
                          sl_check: Any) -> ModeConvergence:
    """Number of rail modes for ``modes = auto``, and the convergence reached.

    Starting from N with k_N equal to the free bending wavenumber at the highest frequency, N is
    raised by 25 % until no rail output (receptance, moment, railpad force at every wheel pair)
    changes by more than ``tolerance`` relative to its peak over 41 check frequencies; the larger
    N is returned (with the static correction, the error falls like N^-5, so the returned N is
    well inside the tolerance). At ``MAX_RAIL_MODES`` the loop stops unconverged. A fixed
    ``modes`` is checked against 25 % more modes (reported, not changed). The exact discrete
    track (``track.discrete.method = "exact"``) has no modes: 0, change 0.
    """
    rail = scenario.track.rail
    if scenario.track.support == "discrete" and scenario.track.discrete.method == "exact":
        return ModeConvergence(0, 0.0, rail.tolerance, False)  # no modes: nothing to converge
    fc = _check_freqs(f_range)
    if isinstance(rail.modes, int):
        N = rail.modes
        _, prev = track_receptances(scenario, fc, x, L, N, sl_check)
        _, change = _rail_change(scenario, fc, x, L, sl_check, prev, int(math.ceil(1.25 * N)))
        return ModeConvergence(N, change, rail.tolerance, False)
    kmax = _rail.bending_wavenumber(rail, 2.0 * np.pi * fc[-1])
    N = max(16, int(math.ceil(kmax * 2.0 * L / np.pi)))
    _check_model_size(scenario, N, L, fc.size, 2.0 * np.pi / kmax)
    _, prev = track_receptances(scenario, fc, x, L, N, sl_check)
    while True:
        N2 = int(math.ceil(1.25 * N))
        prev, change = _rail_change(scenario, fc, x, L, sl_check, prev, N2)
        N = N2
        if change < rail.tolerance or N >= MAX_RAIL_MODES:
            return ModeConvergence(N, change, rail.tolerance, True)


@dataclass(frozen=True)
class _Model:
    """Frequency-independent part of a solution (vehicle, contact, rail length, mode counts)."""

    scenario: Scenario
    vm: Any
    loads: np.ndarray
    k_lin: np.ndarray
    kH: float
    L: float
    x: np.ndarray
    rail: ModeConvergence
    sleeper: ModeConvergence

    @property
    def a(self) -> np.ndarray:
        """Wheel positions behind the leading wheel [m]."""
        return self.vm.wheel_positions

    @property
    def sleeper_modes(self) -> int | None:
        """Sleeper sine terms passed to :func:`frequency.sleeper.sleeper_frf` (None: rigid)."""
        return self.sleeper.modes if self.scenario.track.sleeper.model == "ritz_beam" else None


@functools.lru_cache(maxsize=32)
def _sleeper_convergence(track: Any, lo_hz: float, hi_hz: float
                         ) -> tuple[_sleeper.SleeperFRF, ModeConvergence]:
    """Sleeper FRFs at the check frequencies of [lo_hz, hi_hz] and their mode convergence.

    :func:`frequency.sleeper.converged_sleeper_modes` at :func:`_check_freqs`, cached per
    track and frequency range (a pure function of the scenario's ``[track]`` and
    ``[frequency]`` range: solves that differ in vehicle, speed or grid share it); the arrays
    are read-only.
    """
    fc = _check_freqs(np.array([lo_hz, hi_hz]))
    sl, conv = _sleeper.converged_sleeper_modes(track, 2.0 * np.pi * fc)
    for field in dataclasses.fields(sl):
        v = getattr(sl, field.name)
        if isinstance(v, np.ndarray):
            v.flags.writeable = False
    return sl, conv


def _build_model(scenario: Scenario) -> _Model:
    """Vehicle matrices, static loads, k_lin, rail half length and converged mode counts."""
    vm = _vehicle.train_matrices(scenario)
    a = vm.wheel_positions
    lin = _contact.linearise(scenario.contact, _vehicle.static_wheel_loads(vm))
    loads, k_lin, kH = lin.loads, lin.k_lin, lin.hertz_constant
    extent = float(a[-1])
    L = half_length(scenario, extent)
    x = 0.5 * extent - a  # wheel positions on the beam, centred
    f_range = np.asarray(frequency_range(scenario))
    tr = scenario.track
    sl_check, sl_conv = _sleeper_convergence(tr, *frequency_range(scenario))
    rail_conv = _converged_rail_modes(scenario, f_range, x, L, sl_check)
    return _Model(scenario, vm, loads, k_lin, kH, L, x, rail_conv, sl_conv)


def _receptances(model: _Model, f: np.ndarray) -> tuple[Any, Any, np.ndarray, np.ndarray]:
    """Sleeper and rail FRFs, wheel receptance and contact FRF H (eq. 2.6) at ``f`` [Hz]."""
    sl, rl, alpha_w, C = _compliances(model, f, operator=False)
    return sl, rl, alpha_w, np.linalg.inv(C)  # (nf, p, p)


def _compliances(model: _Model, f: np.ndarray, operator: bool
                 ) -> tuple[Any, Any, np.ndarray, np.ndarray]:
    """Sleeper FRF, rail, wheel receptance and the compliance C = H^-1 of eq. 2.6 at ``f``.

    ``operator``: the exact discrete rail as a :class:`frequency.discrete_track.ChainOperator`
    (receptance and a solver for given contact forces, what the phasors need) instead of
    its FRF matrices; other rails are their :class:`frequency.rail.RailFRF` either way.
    """
    omega = 2.0 * np.pi * f
    sc = model.scenario
    tr = sc.track
    sl_full = _sleeper.sleeper_frf(tr, omega, model.sleeper_modes)
    if operator and tr.support == "discrete" and tr.discrete.method == "exact":
        sl = sl_full
        xs = _rail.sleeper_positions(model.L, tr.sleeper.spacing, model.x[0],
                                     tr.discrete.wheel_offset)
        rl: Any = _discrete_track.rail_discrete_operator(
            tr.rail, model.L, model.x, omega, support_stiffness(sc, omega, sl), xs)
    else:
        sl, rl = track_receptances(sc, f, model.x, model.L, model.rail.modes, sl_full,
                                   support_forces=False)
    alpha_w = _vehicle.wheel_receptance(model.vm, omega)
    C = _coupling.wheel_contact_compliance(alpha_w, model.k_lin) + rl.receptance
    return sl, rl, alpha_w, C


def _chain_rules(sl: Any, rl: Any, alpha_w: np.ndarray, omega: np.ndarray
                 ) -> list[tuple[str, str | None, np.ndarray | None]]:
    """Eq. 2.9 as rules, in output order: (name, base, x).

    ``base`` None: the quantity's transfer is the matrix ``x`` (nf, p, p) (``Q``: x None, the
    identity); otherwise it is the scalar ``x`` (nf,) per frequency times the transfer of
    ``base`` (:func:`_derived_rules`). The FRFs and the phasors of the sigma quadrature both
    follow them (a derived phasor is one product per frequency and wheel, not a (p, p)
    product).
    """
    direct: dict[str, np.ndarray | None] = {
        "Q": None, "Q1": rl.seat_force, "v1": rl.receptance, "z": -alpha_w, "M1": rl.moment}
    derived = {name: (base, x) for name, base, x in _derived_rules(sl, omega)}
    rules: list[tuple[str, str | None, np.ndarray | None]] = []
    for name in _OUTPUT_ORDER:
        if name in direct:
            rules.append((name, None, direct[name]))
        elif name in derived:
            rules.append((name, *derived[name]))
    return rules


#: output order of the quantities (those a model does not give are left out)
_OUTPUT_ORDER = ("Q", "Q1", "Q2", "v1", "v2", "z", "M1", "M2_seat", "M2_centre", "a1", "a2", "az")


def _derived_rules(sl: Any, omega: np.ndarray) -> list[tuple[str, str, np.ndarray]]:
    """The quantities that are a scalar per frequency times another: (name, base, x (nf,)).

    Sleeper transfers of the railpad force Q1 and -w^2 of a displacement, in an order where
    each base comes first.
    """
    w2 = -(omega**2)
    rules = [("Q2", "Q1", sl.ground), ("v2", "Q1", sl.W2)]
    if sl.moment_seat is not None and sl.moment_centre is not None:
        rules += [("M2_seat", "Q1", sl.moment_seat), ("M2_centre", "Q1", sl.moment_centre)]
    return rules + [("a1", "v1", w2), ("a2", "v2", w2), ("az", "z", w2)]


def _phasors(model: _Model, f: np.ndarray) -> dict[str, np.ndarray]:
    """Response of every quantity to the common roughness, (T H) rho, shape (nf, p) [unit/m].

    The contact forces H rho by one solve of eq. 2.6 per frequency, the rail's outputs under
    them by :meth:`~frequency.rail.RailFRF.respond` (the exact discrete rail solves its chain
    for them), the derived quantities as a scalar per frequency times their base.
    """
    sl, rl, alpha_w, C = _compliances(model, f, operator=True)
    rho = _coupling.roughness_phasors(f, model.a, model.scenario.speed_ms)
    hr = np.linalg.solve(C, rho[..., None])[..., 0]
    v1, q1, m1 = rl.respond(hr)
    u: dict[str, np.ndarray] = {"Q": hr, "Q1": q1, "v1": v1, "M1": m1,
                                "z": -_coupling.apply_frf(alpha_w, hr)}
    for name, base, x in _derived_rules(sl, 2.0 * np.pi * f):
        u[name] = x[:, None] * u[base]
    return u


def sigma_quadrature(model: _Model, names: list[str],
                     rtol: float = _quad.RTOL) -> tuple[_quad.RoughnessBand, _quad.BandIntegral]:
    """Variances of ``names`` under every wheel by the converged quadrature (eq. 2.10).

    Parameters
    ----------
    model : _Model
        Frequency-independent part of the solution (same modes as the output grid).
    names : list of str
        Quantities, in the order of the returned components.
    rtol : float
        Relative tolerance on every variance [-].

    Returns
    -------
    (RoughnessBand, BandIntegral)
        The band and the integrals; component ``k * p + i`` is quantity ``names[k]`` at wheel i
        [unit^2].
    """
    sc = model.scenario

    def phasors(f: np.ndarray) -> np.ndarray:
        u = _phasors(model, f)
        return np.concatenate([u[n] for n in names], axis=1)

    return _coupling.variance_quadrature(sc.roughness, sc.speed_ms, frequency_range(sc), model.a,
                                         phasors, len(names) * model.a.size, rtol=rtol)


def solve(scenario: Scenario) -> FrequencyResult:
    """Solve the frequency-domain train-track model of a scenario.

    Parameters
    ----------
    scenario : Scenario
        Validated scenario (:func:`frequency.load_scenario`).

    Returns
    -------
    FrequencyResult
        Frequency axis [Hz], FRFs, PSDs and standard deviations of every quantity under every
        wheel, receptances of vehicle, rail and sleeper, static loads, k_lin and mode counts.
    """
    t0 = time.perf_counter()
    f = frequency_axis(scenario)
    c = scenario.speed_ms
    model = _build_model(scenario)
    a = model.a
    sl, rl, alpha_w, H = _receptances(model, f)
    alpha_r = rl.receptance
    S_xi = _rough.temporal_psd(scenario.roughness, f, c)
    rho = _coupling.roughness_phasors(f, a, c)  # (nf, p)
    rules = _chain_rules(sl, rl, alpha_w, 2.0 * np.pi * f)
    names = [name for name, _, _ in rules]
    band, integral = sigma_quadrature(model, names)
    var = integral.value.reshape(len(names), a.size)
    quantities: dict[str, Quantity] = {}
    for k, (name, base, x) in enumerate(rules):
        if base is None:  # T H, with T = the identity for Q
            frf = H if x is None else x @ H
            u = _coupling.apply_frf(frf, rho)
        else:  # a scalar per frequency times the FRF of the base quantity
            assert x is not None
            frf = x[:, None, None] * quantities[base].frf
            u = x[:, None] * quantities[base].phasor
        psd = _coupling.output_psd(S_xi, u)
        qi = quantity_info(name)
        quantities[name] = Quantity(name, qi.unit, qi.description, frf, psd, np.sqrt(var[k]), u)
    rel = integral.relative_error.reshape(len(names), a.size)
    quadrature = SigmaQuadrature(
        band_hz=(band.lo_hz, band.hi_hz),
        roughness_band_hz=(band.roughness_lo_hz, band.roughness_hi_hz),
        points=integral.points, panels=integral.panels, rtol=_quad.RTOL,
        converged=integral.converged,
        sigma_relative_error={n: 0.5 * rel[k] for k, n in enumerate(names)},
    )
    tr = scenario.track
    L, N, loads, k_lin = model.L, model.rail.modes, model.loads, model.k_lin
    n_sl = model.sleeper.modes
    res = FrequencyResult(
        scenario=scenario,
        f_hz=f,
        speed=c,
        wheel_positions=a,
        beam_positions=model.x,
        half_length=L,
        static_loads=loads,
        k_lin=k_lin,
        hertz_constant=model.kH,
        modes={"rail": N, "sleeper": n_sl},
        mode_convergence={"rail": model.rail, "sleeper": model.sleeper},
        quadrature=quadrature,
        roughness_psd=S_xi,
        receptance_wheel=alpha_w,
        receptance_rail=alpha_r,
        sleeper=sl,
        quantities=quantities,
        sleeper_spacing=tr.sleeper.spacing,
        solve_seconds=time.perf_counter() - t0,
    )
    return dataclasses.replace(res, warnings=_validity.result_warnings(res))
