"""Moving-load receptance of the infinite rail on the continuous support (numpy/scipy only).

The paper's FRFs (eq. 2.3-2.6) treat the wheel load as standing still while the roughness moves
past. In reality the load moves at the train speed v. This module computes the steady-state
response of the infinite Rayleigh beam on the frequency-dependent continuous foundation k_f(w) of
:mod:`frequency.model` to a harmonic load convected at speed v, so that the validation report can
separate the load-motion effect from numerical differences.

Derivation and conventions
--------------------------
(:class:`ContinuousFoundation`, :class:`ModalSleeper` and their factories live in
:mod:`frequency.foundation` and :mod:`frequency.sleeper`; they are re-exported here.)
Fixed frame x (along the direction of travel), time t, exp(+i w t). The rail obeys

    E I w'''' - rho I w_tt'' + m w_tt + [k_f * w] = P delta(x - v t) exp(i W t),

where ``[k_f * w]`` is the foundation acting in the fixed frame, k_f(w) = k1*/(1 + k1* d W2(w)) per
metre of rail (railpad k1* = k1 + i w b1 per metre, in series with the sleeper receptance W2 per
rail-seat force, as in :func:`frequency.model.track_receptances`). Writing fields as the double
Fourier integral of exp(i(w t - k x)) (waves with k > 0 travel in +x, ahead of the load), the
dynamic stiffness is

    D(k, w) = E I k^4 - rho I w^2 k^2 - m w^2 + k_f(w),

and the load's transform is 2 pi P delta(w - W - k v). A component of wavenumber k therefore passes
a fixed point of the rail at the Doppler-shifted frequency

    w = W + k v

(with the opposite spatial sign convention exp(i(w t + k x)) this reads w = W - k v). The contact
point, which moves with the load, sees the frequency W (the roughness frequency 2 pi v / lambda).
In the moving coordinate xi = x - v t the steady state is w(xi) exp(i W t) with

    alpha_v(W; xi) = 1/(2 pi) int_{-inf}^{inf} exp(-i k xi) / D(k, W + k v) dk     [m/N].

For v -> 0 this is the standing-load receptance of the infinite beam. Any other quantity of the
track at the moving point follows from its fixed-frame transfer T(w) per unit rail deflection
(railpad force per seat d k_f, sleeper deflection d k_f W2, ...): the integrand is multiplied by
T(W + k v); the rail bending moment M = -E I w'' has T = E I k^2. A real system has
k_f(-w) = conj(k_f(w)); the sleeper receptance is evaluated at negative frequencies this way.

Numerics
--------
Composite Gauss-Legendre quadrature in k on fine panels up to a few times the largest
characteristic wavenumber (free bending wavenumber at the largest frequency reached, foundation
wavenumber), graded panels beyond, and the analytic tail of the leading term
T_inf/((E I - rho I v^2) k^4) beyond the last panel. The sleeper receptance is evaluated exactly at
any frequency from the state-space modal form of the Ritz sleeper matrices (no interpolation).
:func:`moving_receptance_residues` is an independent evaluation by the residue theorem for
foundations that are rational in w (Kelvin foundation, rigid sleeper layer), used by the tests.

References
----------
.. [1] Fryba, L. (1999). Vibration of Solids and Structures under Moving Loads, 3rd ed., Thomas
       Telford, ch. 16-17 (beam on elastic foundation under moving harmonic load).
.. [2] Mead, D. J. & Mallik, A. K. (1976). An approximate method of predicting the response of
       periodically supported beams subjected to random convected loading. J. Sound Vib. 47,
       457-471.
.. [3] Nordborg, A. (1998). Vertical rail vibrations: noise and structure-borne sound generated
       by a moving harmonic load. Acta Acustica 84, 280-288.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

import numpy as np
from numpy.typing import ArrayLike

from frequency import bay as _bay
from frequency import coupling as _coupling
from frequency.foundation import ContinuousFoundation, continuous_foundation
from frequency.sleeper import ModalSleeper, modal_sleeper
from frequency import contact as _contact
from frequency import roughness as _rough
from frequency import vehicle as _vehicle

if TYPE_CHECKING:
    from frequency.scenario import Rail, Scenario

#: ``weights(om, k)``: per output name the fixed-frame transfer T on the (nc, nk) grid, or None
#: for the rail deflection itself
Weights = Callable[[np.ndarray, np.ndarray], dict[str, np.ndarray | None]]

__all__ = [
    "ModalSleeper",
    "modal_sleeper",
    "ContinuousFoundation",
    "continuous_foundation",
    "moving_receptance",
    "moving_receptance_residues",
    "MovingTrackFRF",
    "moving_track_frf",
    "coupled_frf",
    "load_motion_effect",
]


# ------------------------------------------------------------------------------- quadrature
def _rail_props(rail: Rail) -> tuple[float, float, float]:
    b = _bay.beam_section(rail)
    return b.EI, b.rhoI, b.m


def _k_nodes(EI: float, m: float, k_static: float, omega_max: float, panel: float | None,
             order: int = 8) -> tuple[np.ndarray, np.ndarray, float]:
    """Quadrature nodes and weights on k >= 0 and the cut-off wavenumber."""
    k_free = _bay.free_wavenumber(EI, m, omega_max)
    k_found = _bay.foundation_wavenumber(EI, k_static)
    kc = max(k_free, k_found, 1.0)
    K1 = 6.0 * kc
    h = panel if panel is not None else min(0.1, 0.04 * kc)
    edges = [np.linspace(0.0, K1, int(np.ceil(K1 / h)) + 1)]
    edges.append(np.geomspace(K1, 40.0 * K1, 120)[1:])
    e = np.concatenate(edges)
    xg, wg = np.polynomial.legendre.leggauss(order)
    a, b = e[:-1, None], e[1:, None]
    k = (0.5 * (b - a) * xg + 0.5 * (a + b)).ravel()
    w = (0.5 * (b - a) * wg).ravel()
    return k, w, float(e[-1])


def _integrate(rail: Rail, kf: Callable[[np.ndarray], np.ndarray], omega: ArrayLike,
               speed: float, offsets: ArrayLike, weights: Weights, panel: float | None = None,
               chunk: int = 16) -> dict[str, np.ndarray]:
    """Core quadrature: for each output, 1/(2 pi) int T(W + k v, k) exp(-i k xi) / D dk.

    ``weights(om, k)`` returns ``{name: T or None}`` (None: the rail deflection) evaluated on the
    (nc, nk) grid of fixed-frame frequencies ``om``; ``kf`` is evaluated once per chunk.
    """
    EI, rhoI, m = _rail_props(rail)
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    xi = np.asarray(offsets, dtype=float)
    xshape = xi.shape
    xi = xi.ravel()
    k_static = float(np.real(kf(np.array([0.0])))[0])
    om_max = float(np.max(np.abs(omega)))
    kpos, wpos, Kend = _k_nodes(EI, m, max(k_static, 1.0), max(om_max, 1.0), panel)
    k = np.concatenate([-kpos[::-1], kpos])
    wk = np.concatenate([wpos[::-1], wpos])
    phase = np.exp(-1j * np.outer(k, xi))  # (nk, nx)
    out: dict[str, list[np.ndarray]] = {}
    for s in range(0, omega.size, chunk):
        om = omega[s:s + chunk, None] + k[None, :] * speed  # (nc, nk)
        D = EI * k**4 - rhoI * om**2 * k**2 - m * om**2 + kf(om)
        g = wk / D
        for name, T in weights(om, k).items():
            gi = g if T is None else g * T
            out.setdefault(name, []).append(gi @ phase)
    EIe = EI - rhoI * speed**2
    at0 = np.isclose(xi, 0.0)
    res = {}
    for name, parts in out.items():
        a = np.concatenate(parts, axis=0) / (2.0 * np.pi)
        # analytic tail beyond Kend of the leading term (offset 0; oscillatory tails negligible)
        if name == "M1":
            a[:, at0] += EI / (np.pi * EIe * Kend)
        elif name == "v1":
            a[:, at0] += 1.0 / (3.0 * np.pi * EIe * Kend**3)
        res[name] = a.reshape(omega.shape + xshape)
    return res


def moving_receptance(rail: Rail, kf: Callable[[np.ndarray], np.ndarray], omega: ArrayLike,
                      speed: float, offsets: ArrayLike = 0.0,
                      transfer: Callable[[np.ndarray], np.ndarray] | None = None,
                      moment: bool = False, panel: float | None = None,
                      chunk: int = 16) -> np.ndarray:
    """Moving-load receptance alpha_v(W; xi) of the infinite beam on a continuous foundation.

    Parameters
    ----------
    rail : Rail
        Scenario rail section (E I, m, rho I; ``beam = "euler"`` drops the rotary inertia).
    kf : callable
        Foundation stiffness per metre of rail k_f(w) [N/m^2] for real w of any sign.
    omega : array_like (nf,)
        Frequencies W seen at the moving load [rad/s].
    speed : float
        Load speed v [m/s] (0: standing load).
    offsets : float or array_like
        Response points xi relative to the load, positive ahead of it [m]; any shape.
    transfer : callable, optional
        Fixed-frame transfer T(w) of the output per unit rail deflection (default: 1, the rail
        deflection itself).
    moment : bool, optional
        Output the rail bending moment M = -E I w'' (T = E I k^2) [N m/N].
    panel : float, optional
        Width of the fine quadrature panels [rad/m] (default: min(0.1, 0.04 k_c)).
    chunk : int, optional
        Frequencies evaluated at once (memory).

    Returns
    -------
    ndarray, shape (nf,) + shape(offsets)
        Output per unit load amplitude [m/N] (or [unit/N] with ``transfer``).
    """
    EI = rail.youngs_modulus * rail.second_moment
    if moment:
        def weights(om: np.ndarray, k: np.ndarray) -> dict[str, np.ndarray | None]:
            return {"M1": EI * k**2}
        name = "M1"
    elif transfer is not None:
        def weights(om: np.ndarray, k: np.ndarray) -> dict[str, np.ndarray | None]:
            return {"T": transfer(om)}
        name = "T"
    else:
        def weights(om: np.ndarray, k: np.ndarray) -> dict[str, np.ndarray | None]:
            return {"v1": None}
        name = "v1"
    return _integrate(rail, kf, omega, speed, offsets, weights, panel, chunk)[name]


def moving_receptance_residues(rail: Rail, omega: ArrayLike, speed: float, k1: float, b1: float,
                               k2: float | None = None, b2: float = 0.0,
                               ms: float = 0.0) -> np.ndarray:
    """Moving-load point receptance by the residue theorem (independent evaluation).

    For a foundation rational in w, 1/D(k, W + k v) is a rational function of k; closing the
    contour in the upper half plane (the integrand decays like k^-4)
    alpha_v = i sum_{Im k_r > 0} N(k_r)/P'(k_r).

    Parameters
    ----------
    rail : Rail
        Scenario rail section.
    omega : array_like
        Frequencies W [rad/s].
    speed : float
        Load speed v [m/s].
    k1, b1 : float
        Railpad (or single-layer Kelvin foundation) per metre of rail [N/m^2, N s/m^2].
    k2, b2, ms : float, optional
        Ballast per metre [N/m^2, N s/m^2] under a rigid sleeper mass per metre ms [kg/m], in
        series with the pad: 1/k_f = 1/k1* + 1/(k2 + i w b2 - ms w^2). ``k2=None``: Kelvin only.

    Returns
    -------
    ndarray
        alpha_v(W; 0) [m/N].
    """
    EI, rhoI, m = _rail_props(rail)
    P = np.polynomial.Polynomial
    out = []
    for W in np.atleast_1d(np.asarray(omega, dtype=float)):
        om = P([W, speed])  # w = W + k v as a polynomial in k
        kk = P([0, 1])
        beam = EI * kk**4 - rhoI * om**2 * kk**2 - m * om**2
        p1 = k1 + 1j * b1 * om
        if k2 is None:
            num, den = P([1.0]), beam + p1
        else:
            p2 = k2 + 1j * b2 * om - ms * om**2
            num = p1 + p2
            den = beam * (p1 + p2) + p1 * p2
        roots = den.roots()
        dden = den.deriv()
        up = roots[roots.imag > 0]
        out.append(1j * np.sum(num(up) / dden(up)))
    return np.array(out)


# ------------------------------------------------------------------------------- coupled FRFs
@dataclass(frozen=True)
class MovingTrackFRF:
    """Track responses under moving (or standing, v = 0) wheels of an infinite continuous track.

    Attributes
    ----------
    omega : ndarray (nf,)
        Frequencies at the wheels [rad/s].
    speed : float
        Load speed [m/s].
    outputs : dict
        name -> (nf, p, p): output at wheel i per unit contact force at wheel j; names
        ``v1`` [m/N], ``Q1`` [N/N], ``v2`` [m/N], ``Q2`` [N/N], ``M1`` [N m/N], ``a2``
        [m/s^2/N] (the sleeper layer's acceleration at the fixed point under the wheel).
    """

    omega: np.ndarray
    speed: float
    outputs: dict


def moving_track_frf(scenario: Scenario, f_hz: ArrayLike, speed: float | None = None,
                     beam_positions: ArrayLike | None = None,
                     outputs: Sequence[str] = ("v1", "Q1", "v2", "Q2", "M1"),
                     panel: float | None = None,
                     foundation: ContinuousFoundation | None = None) -> MovingTrackFRF:
    """Under-wheel track FRFs of the infinite continuous track, loads moving at ``speed``.

    Parameters
    ----------
    scenario : Scenario
        Validated scenario (its track is smeared to the continuous support).
    f_hz : array_like
        Frequencies at the wheels [Hz].
    speed : float, optional
        Load speed [m/s]; default the scenario's; 0 gives the standing infinite beam.
    beam_positions : array_like, optional
        Wheel coordinates along the track, positive in the direction of travel [m]; default
        ``-a_i`` from the train.
    outputs : sequence of str
        Quantities to compute.
    panel : float, optional
        Fine quadrature panel width [rad/m].
    foundation : ContinuousFoundation, optional
        Precomputed support.
    """
    v = scenario.speed_ms if speed is None else float(speed)
    omega = 2.0 * np.pi * np.asarray(f_hz, dtype=float)
    if beam_positions is None:
        beam_positions = -_vehicle.train_matrices(scenario).wheel_positions
    x = np.asarray(beam_positions, dtype=float)
    xi = x[:, None] - x[None, :]  # response i relative to load j, positive ahead
    fd = foundation if foundation is not None else continuous_foundation(scenario.track)
    EI = scenario.track.rail.youngs_modulus * scenario.track.rail.second_moment

    cache: dict[str, np.ndarray] = {}

    # the sleeper receptance and k_f are evaluated once per quadrature chunk
    def kf(om: np.ndarray) -> np.ndarray:
        W2 = fd.sleeper.W2(om)
        k = fd.kf(om, W2)
        cache["om"], cache["W2"], cache["kf"] = om, W2, k
        return k

    def weights(om: np.ndarray, k: np.ndarray) -> dict[str, np.ndarray | None]:
        w: dict[str, np.ndarray | None] = {}
        if cache.get("om") is not om:
            kf(om)
        W2, kfo = cache["W2"], cache["kf"]
        for name in outputs:
            if name == "v1":
                w[name] = None
            elif name == "M1":
                w[name] = EI * k**2
            elif name in ("Q1", "v2", "Q2"):
                w[name] = fd.transfer(name, om, W2=W2, kf=kfo)
            elif name == "a2":  # sleeper acceleration (fixed frame) at the wheel's position
                w[name] = -(om**2) * fd.transfer("v2", om, W2=W2, kf=kfo)
            else:
                raise KeyError(f"no moving-load FRF for {name!r}")
        return w

    res = _integrate(scenario.track.rail, kf, omega, v, xi, weights, panel)
    return MovingTrackFRF(omega=omega, speed=v, outputs=res)


def coupled_frf(scenario: Scenario, f_hz: ArrayLike, speed: float | None = None,
                panel: float | None = None,
                outputs: Sequence[str] = ("Q", "v1", "Q1", "v2", "Q2", "M1", "z"),
                track: MovingTrackFRF | None = None) -> dict[str, np.ndarray]:
    """Coupled roughness-to-output FRFs (eq. 2.6, 2.9) with the moving-load receptance.

    Q = (alpha_w + alpha_v + diag(1/k_lin))^-1 r as in :mod:`frequency.model`, with the rail
    receptance replaced by the moving-load receptance of the infinite continuous track.

    Parameters
    ----------
    scenario : Scenario
        Validated scenario.
    f_hz : array_like
        Frequencies [Hz].
    speed : float, optional
        Load speed [m/s] (default the scenario's; 0: standing infinite track).
    panel : float, optional
        Quadrature panel width [rad/m].
    outputs : sequence of str
        Quantities (``Q``, ``z``, and the track outputs of :func:`moving_track_frf`).
    track : MovingTrackFRF, optional
        Precomputed track FRFs at ``f_hz``.

    Returns
    -------
    dict
        name -> (nf, p, p) complex FRF, output at wheel i per unit roughness at wheel j [unit/m].
    """
    omega = 2.0 * np.pi * np.asarray(f_hz, dtype=float)
    vm = _vehicle.train_matrices(scenario)
    k_lin = _contact.linearise(scenario.contact, _vehicle.static_wheel_loads(vm)).k_lin
    names = [n for n in outputs if n not in ("Q", "z")]
    if "v1" not in names:
        names.append("v1")
    tr = track if track is not None else moving_track_frf(scenario, f_hz, speed, outputs=names,
                                                          panel=panel)
    alpha_w = _vehicle.wheel_receptance(vm, omega)
    H = _coupling.contact_force_frf(alpha_w, tr.outputs["v1"], k_lin)
    out = {}
    for n in outputs:
        if n == "Q":
            out[n] = H
        elif n == "z":
            out[n] = -alpha_w @ H
        else:
            out[n] = tr.outputs[n] @ H
    return out


def load_motion_effect(scenario: Scenario, f_hz: ArrayLike | None = None,
                       speeds: Sequence[float] | None = None,
                       outputs: Sequence[str] = ("Q", "v1", "Q1", "v2", "Q2"),
                       weight: Callable[[np.ndarray], np.ndarray] | None = None,
                       panel: float | None = None) -> dict[float, dict[str, dict[str, float]]]:
    """Size of the load-motion effect: moving against standing load on the same infinite track.

    Parameters
    ----------
    scenario : Scenario
        Validated scenario.
    f_hz : array_like, optional
        Frequencies [Hz] (default 1..min(500, scenario max) Hz, 400 points).
    speeds : sequence of float, optional
        Speeds [m/s] (default: the scenario's).
    outputs : sequence of str
        Quantities.
    weight : callable, optional
        Band weight w(f) applied to the PSDs before integration (e.g. the evaluation window).
    panel : float, optional
        Quadrature panel width [rad/m].

    Returns
    -------
    dict
        Per speed [m/s]: per quantity ``sigma_ratio`` (moving/standing, leading wheel),
        ``max_frf_change`` (largest |H_v/H_0 - 1| over frequency) and ``f_max_change_hz``.
    """
    if f_hz is None:
        f_hz = np.linspace(1.0, min(500.0, scenario.frequency.max_hz), 400)
    f_hz = np.asarray(f_hz, dtype=float)
    speeds = [scenario.speed_ms] if speeds is None else list(speeds)
    a = _vehicle.train_matrices(scenario).wheel_positions
    fd = continuous_foundation(scenario.track)
    base_names = [n for n in outputs if n not in ("Q", "z")]
    standing = None
    out = {}
    for v in speeds:
        S = _rough.temporal_psd(scenario.roughness, f_hz, v)
        if weight is not None:
            S = S * weight(f_hz)
        rho = _coupling.roughness_phasors(f_hz, a, v)
        tr0 = moving_track_frf(scenario, f_hz, 0.0, outputs=base_names + ["v1"], panel=panel,
                               foundation=fd) if standing is None else standing
        standing = tr0
        trv = moving_track_frf(scenario, f_hz, v, outputs=base_names + ["v1"], panel=panel,
                               foundation=fd)
        H0 = coupled_frf(scenario, f_hz, 0.0, outputs=outputs, track=tr0)
        Hv = coupled_frf(scenario, f_hz, v, outputs=outputs, track=trv)
        per = {}
        for n in outputs:
            u0 = _coupling.apply_frf(H0[n], rho)[:, :1]
            uv = _coupling.apply_frf(Hv[n], rho)[:, :1]
            s0 = np.sqrt(np.trapezoid(_coupling.output_psd(S, u0)[:, 0], f_hz))
            sv = np.sqrt(np.trapezoid(_coupling.output_psd(S, uv)[:, 0], f_hz))
            u0, uv = u0[:, 0], uv[:, 0]
            ch = np.abs(uv / np.where(u0 == 0, np.nan, u0) - 1.0)
            i = int(np.nanargmax(ch))
            per[n] = {"sigma_ratio": float(sv / s0), "max_frf_change": float(ch[i]),
                      "f_max_change_hz": float(f_hz[i])}
        out[float(v)] = per
    return out
