"""Coupled vehicle-track model in the frequency domain (eq. 2.6, 2.9-2.12).

Sign conventions (``docs/conventions.md``): displacements down, forces in compression, roughness
r up. With the wheel receptance alpha_w (displacement per downward force), the rail receptance
alpha_r and the contact spring k_lin, the contact force vector obeys
Q / k_lin = z - v1 + r, z = -alpha_w Q, v1 = alpha_r Q, hence (eq. 2.6 in physical receptances)

    Q = (alpha_w + alpha_r + diag(1 / k_lin))^-1 r.

The paper's minus signs in (2.6) hold for its own sign of W_z (wheel receptance to the contact
force). Every other output follows by chaining (eq. 2.9): Q -> v1, M1, Q1 -> v2, Q2, M2, and
z = -alpha_w Q; accelerations are -w^2 times displacements.

Roughness: wheel j runs a_j behind the leading wheel and sees r_j(t) = r_1(t - a_j/c), so
r_j(w) = exp(-i w a_j / c) r_1(w). The roughness cross-PSD matrix (2.11-2.12) is therefore
S_xi R with R_jk = exp(-i w (a_j - a_k)/c) (the paper prints the opposite sign, which belongs to
the exp(-i w t) / conjugate-first convention); R = rho rho^H is of rank one, and the PSD matrix of
any output (2.10) is S_q = S_xi (W rho)(W rho)^H, one-sided per Hz; sigma^2 = int S_q df.
"""
from __future__ import annotations

import math
import time

import numpy as np

from frequency import contact as _contact
from frequency import rail as _rail
from frequency import roughness as _rough
from frequency import sleeper as _sleeper
from frequency import vehicle as _vehicle
from frequency.results import FrequencyResult, Quantity, QUANTITY_INFO
from frequency.scenario import Scenario

__all__ = ["solve", "frequency_axis", "half_length", "track_receptances", "support_stiffness"]

#: the paper's rail half length (section 2.1.2) [m], kept beyond the outer wheels by ``auto``
PAPER_HALF_LENGTH = 12.12


def frequency_axis(scenario: Scenario) -> np.ndarray:
    """Frequency axis [Hz] of the ``[frequency]`` section."""
    fa = scenario.frequency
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
    return np.unique(np.concatenate([np.geomspace(f_hz[0], f_hz[-1], 40), f_hz[[-1]]]))


def track_receptances(scenario: Scenario, f_hz: np.ndarray, x: np.ndarray, L: float,
                      modes: int | None = None, sleeper_frf: _sleeper.SleeperFRF | None = None
                      ) -> tuple[_sleeper.SleeperFRF, _rail.RailFRF]:
    """Sleeper and rail FRFs at frequencies ``f_hz`` [Hz] and wheel positions ``x`` [m].

    Returns ``(sleeper_frf, rail_frf)`` (:class:`frequency.sleeper.SleeperFRF`,
    :class:`frequency.rail.RailFRF`); ``modes`` fixes the number of rail modes.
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
    return sl, _rail.rail_discrete(tr.rail, L, N, x, omega, k_s, xs)


def support_stiffness(scenario: Scenario, omega: np.ndarray,
                      sl: _sleeper.SleeperFRF) -> np.ndarray:
    """Railpad in series with the sleeper: the support of the rail [N/m^2 or N/m], (nf,).

    Continuous support: k_f = k1* / (1 + k1* d W2) per metre of rail, k1* = k1 + i w b1 per
    metre; discrete support: K_s = k* / (1 + k* W2) per rail seat, k* = k + i w b per seat
    (``docs/frequency_model.md``, Rail). ``sl`` is the :class:`frequency.sleeper.SleeperFRF` at
    the angular frequencies ``omega`` [rad/s].
    """
    tr = scenario.track
    d = tr.sleeper.spacing
    kp, cp = tr.railpad.per_seat(d)
    kstar_seat = kp + 1j * omega * cp
    if tr.support == "continuous":
        kstar = kstar_seat / d  # per metre of rail
        return kstar / (1.0 + kstar * d * sl.W2)
    return kstar_seat / (1.0 + kstar_seat * sl.W2)


def _converged_rail_modes(scenario: Scenario, f_hz: np.ndarray, x: np.ndarray, L: float,
                          sl_check: _sleeper.SleeperFRF) -> int:
    """Number of rail modes for ``modes = auto``.

    Starting from N with k_N equal to the free bending wavenumber at the highest frequency, N is
    raised by 25 % until no rail output (receptance, moment, railpad force at every wheel pair)
    changes by more than ``tolerance`` relative to its peak over 41 check frequencies; the larger
    N is returned (with the static correction, the error falls like N^-5, so the returned N is
    well inside the tolerance).
    """
    rail = scenario.track.rail
    if isinstance(rail.modes, int):
        return rail.modes
    fc = _check_freqs(f_hz)
    kmax = _rail.bending_wavenumber(rail, 2.0 * np.pi * fc[-1])
    N = max(16, int(math.ceil(kmax * 2.0 * L / np.pi)))
    _, prev = track_receptances(scenario, fc, x, L, N, sl_check)
    while True:
        N2 = int(math.ceil(1.25 * N))
        _, cur = track_receptances(scenario, fc, x, L, N2, sl_check)
        change = max(
            _sleeper.relative_change(cur.receptance, prev.receptance),
            _sleeper.relative_change(cur.moment, prev.moment),
            _sleeper.relative_change(cur.seat_force, prev.seat_force),
        )
        N, prev = N2, cur
        if change < rail.tolerance or N >= 8192:
            return N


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
    omega = 2.0 * np.pi * f
    c = scenario.speed_ms
    vm = _vehicle.train_matrices(scenario)
    a = vm.wheel_positions
    p = a.size
    loads = _vehicle.contact_static_loads(scenario, vm)
    k_lin = _contact.linear_stiffnesses(scenario.contact, loads)
    kH = _contact.hertz_constant(scenario.contact, float(loads.mean()))
    extent = float(a[-1])
    L = half_length(scenario, extent)
    x = 0.5 * extent - a  # wheel positions on the beam, centred
    # sleeper: converged on check frequencies, then on the full axis
    fc = _check_freqs(f)
    tr = scenario.track
    sl_check = _sleeper.converged_sleeper_frf(tr, 2.0 * np.pi * fc, 2.0 * np.pi * fc)
    n_sl = sl_check.modes
    sl_full = _sleeper.sleeper_frf(tr, omega, n_sl if tr.sleeper.model == "ritz_beam" else None)
    N = _converged_rail_modes(scenario, f, x, L, sl_check)
    sl, rl = track_receptances(scenario, f, x, L, N, sl_full)

    alpha_w = _vehicle.wheel_receptance(vm, omega)
    alpha_r = rl.receptance
    H = np.linalg.inv(alpha_w + alpha_r + np.diag(1.0 / k_lin)[None])  # (nf, p, p)

    w2 = -(omega**2)[:, None, None]
    seat = rl.seat_force
    transfer = {
        "Q": np.broadcast_to(np.eye(p), H.shape),
        "Q1": seat,
        "Q2": sl.ground[:, None, None] * seat,
        "v1": alpha_r,
        "v2": sl.W2[:, None, None] * seat,
        "z": -alpha_w,
        "M1": rl.moment,
    }
    if sl.moment_seat is not None and sl.moment_centre is not None:
        transfer["M2_seat"] = sl.moment_seat[:, None, None] * seat
        transfer["M2_centre"] = sl.moment_centre[:, None, None] * seat
    transfer["a1"] = w2 * alpha_r
    transfer["a2"] = w2 * transfer["v2"]
    transfer["az"] = w2 * transfer["z"]

    S_xi = _rough.temporal_psd(scenario.roughness, f, c)
    rho = np.exp(-1j * omega[:, None] * a[None, :] / c)  # (nf, p)
    quantities = {}
    for name, T in transfer.items():
        frf = T @ H
        u = np.einsum("fij,fj->fi", frf, rho)
        psd = S_xi[:, None] * np.abs(u) ** 2
        sigma = np.sqrt(np.trapezoid(psd, f, axis=0))
        unit, desc = QUANTITY_INFO[name]
        quantities[name] = Quantity(name, unit, desc, frf, psd, sigma, u)
    return FrequencyResult(
        scenario=scenario,
        f_hz=f,
        speed=c,
        wheel_positions=a,
        beam_positions=x,
        half_length=L,
        static_loads=loads,
        k_lin=k_lin,
        hertz_constant=kH,
        modes={"rail": N, "sleeper": n_sl},
        roughness_psd=S_xi,
        receptance_wheel=alpha_w,
        receptance_rail=alpha_r,
        sleeper=sl,
        quantities=quantities,
        sleeper_spacing=tr.sleeper.spacing,
        solve_seconds=time.perf_counter() - t0,
    )
