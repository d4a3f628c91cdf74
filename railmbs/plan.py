"""Passage plan: every number a time-domain run needs, resolved from a scenario (no Exudyn).

:func:`make_plan` turns the ``[simulation]`` section's ``auto`` values into numbers, checks them
(one-line :class:`PlanError`, a ``ValueError``) and precomputes the roughness seen by every wheel on
the time grid. Layout along the FE track (coordinate x from 0 at the near end)::

    | end zone | margin | last wheel ... leading wheel -> run D = settle + evaluation |
                                                                   | margin | end zone |

The roughness is defined in the coordinate s = x - x_lead0 (distance ahead of the leading wheel's
start position), generated over s in [-a_p - 1, D + 1] from a seeded ``SeedSequence``: a longer
track (extra length split between both ends) sees the same profile at the same time, so results
can be compared like for like. Wheel j runs at s_j(t) = -a_j + v t and sees the rail profile
there (so the leading wheel's profile delayed by a_j / v) plus its own wheel flat, if any. The
random or sinusoidal part fades in over ``fade_length`` (cosine taper in time) so that the static
equilibrium at t = 0 is exact and no start-up transient reaches the evaluation window.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from frequency import contact as fcontact
from frequency.defects import dipped_joint_profile, validate_defect, wheel_flat_profile
from frequency.roughness import ProfileLines, generate_profile, profile_lines, profile_step
from frequency.vehicle import static_wheel_loads, train_matrices, wheel_radii
from frequency.scenario.simulation import Defect
from railmbs.rail_fe import bending_wavelength, element_length, rail_properties

if TYPE_CHECKING:
    from frequency.scenario import Scenario
    from frequency.scenario.simulation import DippedJoint, WheelFlat
    from frequency.vehicle import VehicleMatrices
    from railmbs.rail_fe import RailProperties

__all__ = ["PlanError", "PassagePlan", "make_plan", "round_step", "profile_span",
           "passage_profile_lines"]


class PlanError(ValueError):
    """Parameters that make the passage impossible or inaccurate (one-line cause)."""


def round_step(h: float) -> float:
    """Largest 1, 2 or 5 x 10^k not above ``h`` [s]."""
    k = math.floor(math.log10(h))
    for m in (5.0, 2.0, 1.0):
        if m * 10.0**k <= h * (1 + 1e-12):
            return m * 10.0**k
    return 10.0**k


@dataclass
class PassagePlan:
    """Resolved numerical plan of one passage (all SI).

    Attributes
    ----------
    speed : float
        Train speed v [m/s].
    h : float
        Time step [s].
    n_steps : int
        Number of time steps [-].
    t_eval : float
        Start of the evaluation window [s] (it ends at ``n_steps * h``).
    f_max, f_contact : float
        Highest frequency of interest and contact frequency [Hz].
    le : float
        Target rail element length [m].
    track_length, end_zone, end_damping, margin : float
        [m, m, N s/m^2, m].
    x0 : ndarray, shape (p,)
        Wheel positions at t = 0 along the track [m].
    a : ndarray, shape (p,)
        Wheel distances behind the leading wheel [m].
    static_loads, kH, k_lin, p_static : ndarray, shape (p,)
        Static wheel loads [N], Hertz constants [N/m^1.5], linear stiffnesses [N/m] and static
        penetrations [m].
    contact : str
        ``hertz`` or ``linear``.
    r_table : ndarray, shape (n_steps + 2, p)
        Roughness (plus defects) under each wheel at t_n = n h [m], positive upward.
    rail_profile_s, rail_profile_z : ndarray
        The rail profile (without wheel flats and fade-in) in s [m] and its height [m].
    recorded_x : ndarray
        Requested track coordinates of recorded sleepers [m].
    sleeper_shift : float
        Track coordinate of a sleeper (discrete support) [m].
    local_compliance : bool
        Contact with the element's local compliance under the load (see :mod:`railmbs.contact`);
        False only to measure what it removes.
    warnings : list of str
        Settings that make the result doubtful (one line each; also in ``summary.json``).
    """

    speed: float
    h: float
    n_steps: int
    t_eval: float
    f_max: float
    f_contact: float
    le: float
    track_length: float
    end_zone: float
    end_damping: float
    margin: float
    x0: np.ndarray
    a: np.ndarray
    static_loads: np.ndarray
    kH: np.ndarray
    k_lin: np.ndarray
    p_static: np.ndarray
    contact: str
    r_table: np.ndarray
    rail_profile_s: np.ndarray
    rail_profile_z: np.ndarray
    recorded_x: np.ndarray
    sleeper_shift: float
    newton_tolerance: float
    spectral_radius: float
    seed: int | np.random.SeedSequence
    vehicle: VehicleMatrices = field(repr=False)
    rail: RailProperties = field(repr=False)
    local_compliance: bool = True
    warnings: list[str] = field(default_factory=list)

    @property
    def end_time(self) -> float:
        """Simulated time [s]."""
        return self.n_steps * self.h

    @property
    def t(self) -> np.ndarray:
        """Time grid t_n = n h, n = 0..n_steps [s]."""
        return self.h * np.arange(self.n_steps + 1)


def _defects(scenario: Scenario, defects: Sequence[dict[str, Any] | WheelFlat | DippedJoint] | None
             ) -> list[WheelFlat | DippedJoint]:
    from pydantic import TypeAdapter, ValidationError

    items = list(scenario.simulation.defects) if defects is None else list(defects)
    ta = TypeAdapter(Defect)
    out = []
    for d in items:
        if isinstance(d, dict):
            try:
                d = ta.validate_python(d)
            except ValidationError as exc:
                e = exc.errors()[0]
                loc = ".".join(str(p) for p in e["loc"])
                raise PlanError(f"defect {dict(d)!r}: {loc}: {e['msg']}") from None
        out.append(d)
    return out


def make_plan(scenario: Scenario, seed: int | np.random.SeedSequence | None = None,
              contact: str | None = None,
              defects: Sequence[dict[str, Any] | WheelFlat | DippedJoint] | None = None
              ) -> PassagePlan:
    """Resolve and check the numerical plan of a passage.

    Parameters
    ----------
    scenario : Scenario
        Validated scenario.
    seed : int or numpy.random.SeedSequence, optional
        Roughness seed (default ``simulation.seed``): an int n means ``SeedSequence(n)``; a
        ``SeedSequence`` (e.g. a spawned child) is used as it is.
    contact : {"hertz", "linear"}, optional
        Contact law (default ``simulation.contact``).
    defects : list of dict or defect models, optional
        Replace ``simulation.defects``.

    Raises
    ------
    PlanError
        Step too coarse for the contact or f_max, track shorter than the vehicle plus the run,
        impossible defects.
    """
    sim = scenario.simulation
    if seed is None:
        seed = sim.seed
    elif not isinstance(seed, np.random.SeedSequence):
        seed = int(seed)
    contact = sim.contact if contact is None else contact
    if contact not in ("hertz", "linear"):
        raise PlanError(f"contact must be 'hertz' or 'linear', got {contact!r}")
    v = scenario.speed_ms
    vm = train_matrices(scenario)
    a = np.asarray(vm.wheel_positions, dtype=float)
    loads = np.asarray(static_wheel_loads(vm), dtype=float)
    lin = fcontact.linearise(scenario.contact, loads)
    k_lin, kH = lin.k_lin, lin.hertz_constants
    p_static = fcontact.hertz_approach(kH, loads)

    props = rail_properties(scenario)
    f_max = float(scenario.frequency.max_hz if sim.max_frequency == "auto" else sim.max_frequency)
    warnings: list[str] = []
    le, _ = _element_length(scenario, props, f_max, warnings)
    m_w = float(np.min(np.diag(vm.M)[vm.wheel_dofs]))
    # rail mass against the wheel in the contact resonance: the rail over a tenth of the bending
    # wavelength at f_max (the element of the 10-per-wavelength rule), not the element mass: a
    # finer mesh does not change the physical contact resonance (measured: h = 1e-4 s at
    # l_e = 0.10 m gives the sleeper-passing lines within 1.4 % of h = 2e-5 s)
    m_r = props.m * bending_wavelength(props.EI, props.m, f_max) / 10.0
    w_c = math.sqrt(float(np.max(k_lin)) * (1.0 / m_w + 1.0 / m_r))
    f_contact = w_c / (2.0 * math.pi)
    h_auto = round_step(min(1.0 / (20.0 * f_max), 1.0 / (5.0 * f_contact)))
    h = h_auto if sim.time_step == "auto" or sim.time_step is None else float(sim.time_step)
    if h > 1.0 / (2.5 * f_contact):
        raise PlanError(
            f"time step {h:g} s is too coarse for the contact: the wheel-rail contact resonance "
            f"f_contact = {f_contact:.0f} Hz (k_lin = {np.max(k_lin):.3g} N/m against wheel and "
            f"rail-element masses) needs h <= {1.0 / (2.5 * f_contact):.3g} s"
        )
    if h > 1.0 / (4.0 * f_max):
        raise PlanError(f"time step {h:g} s is too coarse for f_max = {f_max:g} Hz: needs h <= "
                        f"{1.0 / (4.0 * f_max):.3g} s")

    L_veh = float(a[-1])
    run = sim.settle_length + sim.evaluation_length
    ez = sim.end_zone_length
    margin = sim.end_margin
    need = 2.0 * (ez + margin) + L_veh + run
    L = need if sim.track_length == "auto" else float(sim.track_length)
    if L < need - 1e-9:
        raise PlanError(
            f"track length {L:g} m is shorter than needed: 2 x (end zone {ez:g} m + margin "
            f"{margin:g} m) + vehicle {L_veh:g} m + run {run:g} m (settle + evaluation) = "
            f"{need:g} m"
        )
    extra = 0.5 * (L - need)
    x_lead0 = ez + margin + extra + L_veh
    if scenario.track.support == "discrete":
        # sleepers sit on rail nodes (x = k le): the track is shifted by less than one element so
        # that a sleeper lies exactly wheel_offset behind the leading wheel's start (until issue
        # 11 the sleepers were snapped to the nearest node instead)
        x_s = x_lead0 - scenario.track.discrete.wheel_offset
        delta = (-x_s) % le
        if delta > le - 1e-9 * le:
            delta = 0.0
        x_lead0 += delta
        if extra < delta:
            L += delta - extra  # the far end keeps its end zone and margin
    x0 = x_lead0 - a
    c_end = (2.0 * props.m * 2.0 * math.pi * 200.0 if sim.end_zone_damping == "auto"
             else float(sim.end_zone_damping))

    T = run / v
    n_steps = int(math.ceil(T / h - 1e-9))
    _check_size(L, le, n_steps)
    t_eval = sim.settle_length / v
    t = h * np.arange(n_steps + 2)
    s_w = -a[None, :] + v * t[:, None]  # (nt, p) position of each wheel in s

    # rail profile in s
    dx = profile_step(scenario.roughness)
    s_start, s_len = profile_span(scenario, h)
    if sim.roughness_source == "psd":
        ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
        rng = np.random.default_rng(ss)
        prof = generate_profile(scenario.roughness, s_len, dx, rng, start=s_start)
        ps, pz = prof.x, prof.z
    else:
        ps = s_start + dx * np.arange(int(math.ceil(s_len / dx)) + 1)
        if sim.roughness_source == "sine":
            pz = sim.sine_amplitude * np.sin(2.0 * np.pi * ps / sim.sine_wavelength)
        else:
            pz = np.zeros_like(ps)
    if sim.roughness_source == "sine":  # exact values, no interpolation error
        r = sim.sine_amplitude * np.sin(2.0 * np.pi * s_w / sim.sine_wavelength)
    else:
        r = np.interp(s_w, ps, pz)
    fade = sim.fade_length
    if fade > 0:
        tr = np.clip(v * t / fade, 0.0, 1.0)
        r = r * (0.5 * (1.0 - np.cos(np.pi * tr)))[:, None]

    radii = wheel_radii(scenario)
    for dfc in _defects(scenario, defects):
        try:
            validate_defect(dfc, radii, run_length=run)
        except ValueError as exc:
            raise PlanError(str(exc)) from None
        if dfc.kind == "wheel_flat":
            j = dfc.wheel - 1
            r[:, j] += wheel_flat_profile(v * t, dfc.length, radii[j], dfc.phase, dfc.shape)
        else:
            r += dipped_joint_profile(s_w, dfc.depth, dfc.length, dfc.position)

    if sim.recorded_sleepers is None:
        rec_s = np.array([sim.settle_length + max(0.0, 0.5 * (sim.evaluation_length - L_veh))])
    else:
        rec_s = np.asarray(sim.recorded_sleepers, dtype=float)
        bad = rec_s[(rec_s + x_lead0 < ez) | (rec_s + x_lead0 > L - ez)]
        if bad.size:
            raise PlanError(f"recorded sleeper at {bad[0]:g} m lies outside the track between "
                            f"the end zones")
    shift = (x_lead0 - scenario.track.discrete.wheel_offset)
    return PassagePlan(
        speed=v, h=h, n_steps=n_steps, t_eval=t_eval, f_max=f_max, f_contact=f_contact, le=le,
        track_length=L, end_zone=ez, end_damping=c_end, margin=margin, x0=x0, a=a,
        static_loads=loads, kH=kH, k_lin=k_lin, p_static=p_static, contact=contact, r_table=r,
        rail_profile_s=ps, rail_profile_z=pz, recorded_x=rec_s + x_lead0, sleeper_shift=shift,
        newton_tolerance=sim.newton_tolerance, spectral_radius=sim.spectral_radius, seed=seed,
        vehicle=vm, rail=props, warnings=warnings,
    )


def profile_span(scenario: Scenario, h: float) -> tuple[float, float]:
    """Start and length [m] of a passage's rail profile in s (distance ahead of the lead wheel).

    From 1 m behind the last wheel's start to 1 m past the leading wheel's end of the run
    (settle + evaluation) plus two time steps ``h`` [s] at the train speed.
    """
    sim = scenario.simulation
    L_veh = float(train_matrices(scenario).wheel_positions[-1])
    run = sim.settle_length + sim.evaluation_length
    return -L_veh - 1.0, L_veh + run + 2.0 + scenario.speed_ms * 2 * h


def passage_profile_lines(scenario: Scenario, h: float) -> ProfileLines:
    """Spectral lines of the random rail profile of a passage with time step ``h`` [s].

    The lines :func:`frequency.roughness.generate_profile` draws for :func:`make_plan`
    (:func:`profile_span`, :func:`frequency.roughness.profile_step`).
    """
    return profile_lines(scenario.roughness, profile_span(scenario, h)[1],
                         profile_step(scenario.roughness))


#: elements per bending wavelength at f_max at which the moving contact's element-passing lines are
#: converged (issue 11, ``docs/time_domain.md``); the default of ``elements_per_wavelength``
CONVERGED_ELEMENTS_PER_WAVELENGTH = 20.0


#: largest rail FE model and number of time steps a passage is built with [-]
MAX_RAIL_ELEMENTS = 20_000
MAX_TIME_STEPS = 5_000_000


def _check_size(track_length: float, le: float, n_steps: int) -> None:
    """Refuse, before anything is built, a passage past :data:`MAX_RAIL_ELEMENTS` or steps.

    The estimate names the rail elements (2 DOF per node, Hermite beam) and the time steps, and
    the settings that set them, so that a unit slip (a rail 1e10 times too flexible, a time step
    1e6 times too small) costs a line instead of the machine's memory.
    """
    n_el = int(math.ceil(track_length / le))
    if n_el > MAX_RAIL_ELEMENTS:
        raise PlanError(
            f"the rail model would have {n_el} elements ({2 * (n_el + 1)} rail DOF; limit "
            f"{MAX_RAIL_ELEMENTS}): element length {le:.3g} m over {track_length:.4g} m of track; "
            "check track.rail.second_moment, track.rail.mass_per_length, "
            "simulation.element_length and simulation.elements_per_wavelength")
    if n_steps > MAX_TIME_STEPS:
        raise PlanError(
            f"the passage would take {n_steps} time steps (limit {MAX_TIME_STEPS}): check "
            "simulation.time_step, simulation.evaluation_length and the speed")


def _element_length(scenario: Scenario, props: RailProperties, f_max: float,
                    warnings: list[str]) -> tuple[float, float]:
    """Rail element length [m] and the rule's length [m]; refuse or warn on coarse meshes.

    Rule (``docs/time_domain.md``): the bending wavelength of the free rail at f_max divided by
    ``elements_per_wavelength`` (default 20), on discrete support the spacing divided into the
    next whole number of elements. A given ``element_length`` coarser than a quarter of that
    wavelength is refused (:class:`PlanError`); coarser than the rule, or altered to fit the
    spacing, it is used with a warning naming the setting and the length used.
    """
    sim = scenario.simulation
    lam = bending_wavelength(props.EI, props.m, f_max)
    le_rule = element_length(props, f_max, sim.elements_per_wavelength)
    discrete = scenario.track.support == "discrete"
    d = float(scenario.track.sleeper.spacing)
    if sim.element_length == "auto":
        le = le_rule
        if sim.elements_per_wavelength < CONVERGED_ELEMENTS_PER_WAVELENGTH:
            warnings.append(
                f"simulation.elements_per_wavelength = {sim.elements_per_wavelength:g} "
                f"(l_e = {le_rule:.3g} m) is below {CONVERGED_ELEMENTS_PER_WAVELENGTH:g}: "
                f"element-passing lines at v/l_e are not converged")
    else:
        le = float(sim.element_length)
        if le > lam / 4.0 * (1 + 1e-9):
            raise PlanError(
                f"simulation.element_length = {le:g} m is too coarse: fewer than 4 rail elements "
                f"per bending wavelength ({lam:.3g} m at f_max = {f_max:g} Hz) need "
                f"element_length <= {lam / 4.0:.3g} m (auto: {le_rule:.3g} m)")
        if le > le_rule * (1 + 1e-9):
            warnings.append(
                f"simulation.element_length = {le:g} m is coarser than the mesh rule "
                f"({le_rule:.3g} m: {sim.elements_per_wavelength:g} elements per bending "
                f"wavelength at f_max = {f_max:g} Hz): element-passing lines at v/l_e are "
                f"not converged")
    if discrete:
        n_sub = max(1, math.ceil(d / le - 1e-9))
        le_d = d / n_sub
        if sim.element_length != "auto" and abs(le_d - le) > 1e-9 * le:
            warnings.append(
                f"simulation.element_length = {le:g} m is not a divisor of the sleeper spacing "
                f"{d:g} m: using {le_d:.6g} m ({n_sub} elements per bay)")
        le = le_d
    return le, le_rule
