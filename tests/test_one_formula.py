"""One formula, one place: each physical relation is written once (issue 9), and is right.

The grep part reads the code of the packages (docstrings and comments removed) and finds each
consolidated relation in exactly its owning module; the rest checks the owners against closed
forms and checks the deliberate copies (the Hertz law inside the Exudyn user functions) against
the one formula.
"""
from __future__ import annotations

import ast
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from frequency import contact as fc
from frequency import coupling as cp
from frequency import foundation as fnd
from frequency import load_scenario
from frequency import roughness as rgh
from frequency import sleeper as fsl
from frequency import vehicle as fv

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("frequency", "railmbs", "validation", "railmbs_cli")

#: relation -> (regular expression on the unparsed code, the one module allowed to hold it)
FORMULAS = {
    "support law k*/(1 + k* d W2)": (r"1(\.0)? \+ [\w.]+( \* [\w.]+)* \* [\w.]*W2\b",
                                     "frequency/foundation.py"),
    "eq. 2.6 inv(alpha_w + alpha_r + diag(1/k_lin))": (r"diag\(1(\.0)? /", "frequency/coupling.py"),
    "FRF times inputs per frequency": (r"einsum\('fij,fj->fi'", "frequency/coupling.py"),
    "roughness phasors exp(-i w a_j / c)": (r"exp\(-[12]j \*[^)]*\[None, :\] /",
                                            "frequency/coupling.py"),
    "eq. 2.10 S_xi |u|^2": (r"\[:, None\] \* np\.abs\([\w.]+\) \*\* 2", "frequency/coupling.py"),
    "eq. 2.10 cross-PSD S_xi u u^H": (r"np\.conj\(\w+\[:, None, :\]\)", "frequency/coupling.py"),
    "sigma quadrature over the roughness band": (r"(?<!def )integrate_band\(",
                                                 "frequency/coupling.py"),
    "static-load override": (r"contact\.static_load is not None", "frequency/contact.py"),
    "Hertz linearisation 1.5 kH^(2/3) F^(1/3)": (r"1\.5 \* kH \*\* \(2\.0 / 3\.0\)",
                                                 "frequency/contact.py"),
    "kH from a linear stiffness": (r"/ 1\.5\) \*\* 1\.5", "frequency/contact.py"),
    "profile step rule": (r"wavelength_min / (16|SAMPLES_PER_WAVELENGTH_MIN)",
                          "frequency/roughness.py"),
    "profile period rule": (r"4(\.0)? \* [\w.]*wavelength_max", "frequency/roughness.py"),
    "profile FFT length": (r"np\.log2\(period / dx", "frequency/roughness.py"),
    "free bending wavenumber (m w^2 / EI)^(1/4)": (r"\*\* 2 / [\w.]*EI\) \*\* 0\.25",
                                                  "frequency/bay.py"),
    "foundation wavenumber (k / EI)^(1/4)": (r"\(\w+ / [\w.]*EI\) \*\* 0\.25", "frequency/bay.py"),
    "static sleeper receptance seat K^-1 seat": (r"seat @ np\.linalg\.solve\([\w.]*K, [\w.]*seat\)",
                                                 "frequency/sleeper.py"),
}


def _code(path: Path) -> str:
    """Source of ``path`` without comments and docstrings (``ast.unparse`` normal form)."""
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if not (isinstance(body, list) and body and isinstance(body[0], ast.Expr)):
            continue
        first = body[0].value
        if isinstance(first, ast.Constant) and isinstance(first.value, str):
            body[0] = ast.Pass()
    return ast.unparse(tree)


@pytest.fixture(scope="module")
def sources() -> dict[str, str]:
    return {str(p.relative_to(ROOT)): _code(p) for pkg in PACKAGES
            for p in sorted((ROOT / pkg).rglob("*.py"))}


@pytest.mark.parametrize("relation", list(FORMULAS))
def test_each_formula_is_written_once(relation: str, sources: dict[str, str]) -> None:
    pattern, owner = FORMULAS[relation]
    hits = [f for f, code in sources.items() for _ in re.finditer(pattern, code)]
    assert hits == [owner], f"{relation}: found in {hits}, expected once in {owner}"


def test_the_grep_sees_a_copy() -> None:
    """The search finds a copy written in another style (the test would fail on a duplicate)."""
    pattern = FORMULAS["support law k*/(1 + k* d W2)"][0]
    copy = ast.unparse(ast.parse("kf = k1s / (1.0 + k1s * d * sl.W2)"))
    assert re.search(pattern, copy)
    assert re.search(FORMULAS["eq. 2.6 inv(alpha_w + alpha_r + diag(1/k_lin))"][0],
                     ast.unparse(ast.parse("H = np.linalg.inv(A + np.diag(1 / k)[None])")))


# --------------------------------------------------------------------------- foundation
def test_in_series_is_springs_in_series() -> None:
    k = np.array([2e8 + 3e4j, 1e9])
    W2 = np.array([1e-9 - 2e-10j, 4e-9])
    assert np.allclose(fnd.in_series(k, W2), 1.0 / (1.0 / k + W2), rtol=1e-14)
    assert np.allclose(fnd.in_series(k, W2, 0.6), 1.0 / (1.0 / k + 0.6 * W2), rtol=1e-14)


def test_support_laws_agree_and_match_the_static_closed_form() -> None:
    sc = load_scenario("one_axle_uic60", ['track.support="continuous"'])
    tr = sc.track
    d = tr.sleeper.spacing
    kp, cp_ = tr.railpad.per_seat(d)
    omega = 2.0 * np.pi * np.geomspace(2.0, 800.0, 9)
    sl = fsl.sleeper_frf(tr, omega, 12 if tr.sleeper.model == "ritz_beam" else None)
    kf_model = fnd.support_stiffness(sc, omega, sl)
    # the same law by hand, per metre: 1/k_f = d/k* + d W2
    assert np.allclose(kf_model, 1.0 / (d / (kp + 1j * omega * cp_) + d * sl.W2), rtol=1e-12)
    # the modal (any-frequency) foundation of the moving-load models gives the same k_f
    fd = fnd.continuous_foundation(tr, 12)
    assert np.allclose(fd.kf(omega), kf_model, rtol=1e-6)
    assert np.allclose(fd.transfer("Q1", omega), d * kf_model, rtol=1e-6)
    # static: k1/(1 + k1 d W2(0)), W2(0) from the dynamic solve at a tiny frequency
    W20 = fsl.sleeper_frf(tr, np.array([1e-6]), None).W2[0].real
    assert fnd.static_stiffness(tr) == pytest.approx(1.0 / (d / kp + d * W20), rel=1e-9)
    disc = load_scenario("one_axle_uic60", ['track.support="discrete"'])
    Ks = fnd.support_stiffness(disc, omega, sl)
    assert np.allclose(Ks, 1.0 / (1.0 / (kp + 1j * omega * cp_) + sl.W2), rtol=1e-12)


# --------------------------------------------------------------------------- coupling
def test_contact_force_frf_solves_the_contact_equations() -> None:
    rng = np.random.default_rng(3)
    nf, p = 4, 3
    aw = rng.normal(size=(nf, p, p)) + 1j * rng.normal(size=(nf, p, p))
    ar = rng.normal(size=(nf, p, p)) + 1j * rng.normal(size=(nf, p, p))
    k = np.array([1e9, 2e9, 1.5e9])
    H = cp.contact_force_frf(aw * 1e-9, ar * 1e-9, k)
    r = rng.normal(size=p)
    for i in range(nf):  # Q / k = z - v1 + r, z = -alpha_w Q, v1 = alpha_r Q
        Q = H[i] @ r
        assert np.allclose(Q / k, -(aw[i] * 1e-9) @ Q - (ar[i] * 1e-9) @ Q + r, rtol=1e-10)
    one = cp.contact_force_frf(np.full((1, 1, 1), 2e-9), np.full((1, 1, 1), 3e-9), [1e9])
    assert one[0, 0, 0] == pytest.approx(1.0 / (2e-9 + 3e-9 + 1e-9), rel=1e-14)


def test_phasors_and_psds() -> None:
    f = np.array([1.0, 10.0, 100.0])
    a = np.array([0.0, 2.5, 17.5])
    rho = cp.roughness_phasors(f, a, 25.0)
    assert np.allclose(rho[:, 0], 1.0) and np.allclose(np.abs(rho), 1.0)
    assert np.allclose(np.angle(rho[0, 1]), -2 * np.pi * 1.0 * 2.5 / 25.0)
    S = np.array([1e-8, 2e-9, 3e-10])
    u = cp.apply_frf(np.broadcast_to(np.eye(3), (3, 3, 3)), rho)
    C = cp.cross_psd(S, u)
    assert np.allclose(C, np.conj(np.swapaxes(C, 1, 2)))  # Hermitian, rank one
    assert np.allclose(np.linalg.matrix_rank(C, tol=1e-20), 1)
    assert np.allclose(np.diagonal(C, axis1=1, axis2=2).real, cp.output_psd(S, u))
    assert np.allclose(cp.output_psd(S, u), S[:, None])


def test_variance_quadrature_of_a_unit_response_is_the_profile_variance() -> None:
    sc = load_scenario("one_axle_uic60")
    c = 30.0
    band, integral = cp.variance_quadrature(
        sc.roughness, c, (1e-3, 1e5), np.array([0.0, 2.5]),
        lambda f: np.ones((f.size, 2), dtype=complex), 2)
    # int S(f/c)/c df over the band = int S(F) dF = the profile variance
    assert np.allclose(integral.value, rgh.profile_variance(sc.roughness), rtol=1e-4)
    assert band.lo_hz == pytest.approx(c / sc.roughness.wavelength_max)


# --------------------------------------------------------------------------- contact
def test_linearisation_closed_forms_and_override() -> None:
    sc = load_scenario("one_axle_uic60")
    loads = fv.static_wheel_loads(sc)
    lin = fc.linearise(sc.contact, loads)
    kH = lin.hertz_constants
    assert np.allclose(lin.k_lin, 1.5 * kH ** (2 / 3) * loads ** (1 / 3), rtol=1e-13)
    # k_lin is the slope of the Hertz law at the static load
    y0 = fc.hertz_approach(kH, loads)
    assert np.allclose(fc.hertz_force(kH, y0), loads, rtol=1e-13)
    dy = 1e-6 * y0
    slope = (fc.hertz_force(kH, y0 + dy) - fc.hertz_force(kH, y0 - dy)) / (2 * dy)
    assert np.allclose(slope, lin.k_lin, rtol=1e-8)
    assert fc.hertz_force(kH, -1e-6)[0] == 0.0
    over = load_scenario("one_axle_uic60", ["contact.static_load=50000.0"])
    lo = fc.linearise(over.contact, loads)
    assert np.all(lo.loads == 50e3)
    assert np.all(fv.contact_static_loads(over) == 50e3)
    assert np.allclose(lo.k_lin, fc.linear_stiffness(lo.hertz_constant, 50e3), rtol=1e-14)


def test_kh_from_a_given_linear_stiffness_linearises_back() -> None:
    sc = load_scenario("one_axle_uic60")
    contact = sc.contact.model_copy(update={"linear_stiffness": 1.2e9, "hertz_constant": None,
                                            "geometry": None})
    loads = np.array([60e3, 80e3])
    lin = fc.linearise(contact, loads)
    assert np.all(lin.k_lin == 1.2e9)
    assert np.allclose(fc.linear_stiffness(lin.hertz_constants, loads), 1.2e9, rtol=1e-13)


def _contact(kH: np.ndarray, c: float) -> object:
    """A MovingContact of two wheels on a short rail with a constant local compliance c."""
    from railmbs.contact import MovingContact

    plan = SimpleNamespace(x0=np.array([2.05, 1.0]), speed=10.0, kH=kH, k_lin=np.ones(2),
                           static_loads=np.ones(2), p_static=np.ones(2), contact="hertz",
                           r_table=np.zeros((4, 2)), h=1e-4)
    track = SimpleNamespace(le=0.2, phi=0.0, x_nodes=0.2 * np.arange(41))
    mc = MovingContact(plan, track, np.array([0, 1]), n_vehicle=2)
    mc.c_tab = np.full(mc.n_ctab + 1, c)
    mc._prepare_scalars()
    return mc


def test_time_domain_hertz_copies_match_the_one_formula() -> None:
    """The Exudyn-side Hertz law (vector and scalar user-function forms) is the Hertz law."""
    kH = np.array([9.4e10, 1.1e11])
    pen = np.array([5e-5, 8e-5])
    mc: object = _contact(kH, 0.0)
    F, k = mc.law(pen)  # type: ignore[attr-defined]
    assert np.allclose(F, fc.hertz_force(kH, pen), rtol=1e-14)
    assert np.allclose(k, fc.linear_stiffness(kH, F), rtol=1e-12)
    # with a local compliance in series (a rail element's size): F = hertz(delta - c F)
    c = 1e-11
    mc = _contact(kH, c)
    Fs, ks = mc.series_law(pen, np.full(2, c))  # type: ignore[attr-defined]
    assert np.allclose(Fs, fc.hertz_force(kH, pen - c * Fs), rtol=1e-9)
    kl = fc.linear_stiffness(kH, Fs)
    assert np.allclose(ks, kl / (1.0 + kl * c), rtol=1e-9)
    # scalar form of the user functions: rail at rest, wheel displaced by pen, no roughness
    q = [0.0] * mc.n  # type: ignore[attr-defined]
    for j in range(2):
        q[mc._wz[j]] = float(pen[j])  # type: ignore[attr-defined]
        _, _, Fj, kj = mc._wheel(j, 0.0, q, [0.0, 0.0], mc.loc)  # type: ignore[attr-defined]
        assert Fj == pytest.approx(Fs[j], rel=1e-12) and kj == pytest.approx(ks[j], rel=1e-12)


# --------------------------------------------------------------------------- roughness, wheels
def test_generator_owns_its_lines() -> None:
    sc = load_scenario("one_axle_uic60")
    r = sc.roughness
    dx = rgh.profile_step(r)
    assert dx == min(r.wavelength_min / 16.0, 0.01)
    prof = rgh.generate_profile(r, 30.0, dx, np.random.default_rng(1))
    lines = rgh.profile_lines(r, 30.0, dx)
    assert prof.lines == lines
    n = lines.n
    assert n & (n - 1) == 0 and n * dx >= max(30.0, 4.0 * r.wavelength_max)
    assert np.sum(lines.powers(r)) == pytest.approx(rgh.profile_variance(r), rel=1e-4)


def test_plan_and_validation_use_the_same_profile_lines() -> None:
    from railmbs.plan import make_plan, passage_profile_lines

    sc = load_scenario("one_axle_uic60", ["simulation.evaluation_length=1.0",
                                          "simulation.settle_length=2.0"])
    plan = make_plan(sc)
    lines = passage_profile_lines(sc, plan.h)
    dx = plan.rail_profile_s[1] - plan.rail_profile_s[0]
    assert dx == pytest.approx(lines.dx, rel=1e-12)
    ss = np.random.SeedSequence(sc.simulation.seed)
    from railmbs.plan import profile_span

    s0, length = profile_span(sc, plan.h)
    prof = rgh.generate_profile(sc.roughness, length, lines.dx, np.random.default_rng(ss),
                                start=s0)
    assert prof.lines == lines
    assert np.array_equal(prof.z, plan.rail_profile_z)


def test_bending_wavenumbers() -> None:
    from frequency import bay
    from railmbs.rail_fe import bending_wavelength

    EI, m, w = 6.4e6, 60.0, 2.0 * np.pi * 300.0
    k = bay.free_wavenumber(EI, m, w)
    assert EI * k**4 == pytest.approx(m * w**2, rel=1e-14)  # the Euler beam's dispersion
    assert bending_wavelength(EI, m, 300.0) == pytest.approx(2.0 * np.pi / k, rel=1e-15)
    assert bay.foundation_wavenumber(EI, 1e8) ** 4 * EI == pytest.approx(1e8, rel=1e-14)


def test_wheel_radii_follow_the_vehicles() -> None:
    for name in ("one_axle_uic60", "skoda_e699_r65_sb8"):
        sc = load_scenario(name)
        radii = fv.wheel_radii(sc)
        assert radii.size == fv.train_matrices(sc).wheel_dofs.size
        expect = [veh.wheel_radius for veh, _ in sc.vehicles()]
        assert set(radii.tolist()) == set(expect)
