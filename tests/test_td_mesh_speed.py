"""The default time-domain mesh and step at speed (the element-passing frequency v/l_e).

The mesh rule (``railmbs.plan``, ``docs/time_domain.md`` "Mesh rule") does not depend on the
speed: l_e = lambda(f_max)/20, on discrete support the sleeper spacing divided into the next whole
number of elements. At 40 m/s the default l_e = 0.1 m puts v/l_e = 400 Hz inside the compared band
of the bundled scenarios (f_max = 500 Hz); the two-axle wagon's failed verdict there was first
ascribed to it. Measured instead (same roughness realisation, the records over the evaluation
window, band-limited to f_max): halving l_e changes Q by 0.008 % and M1 by 0.10 %, halving h
changes Q by 0.25 % and M1 by 0.11 %, against tolerances of 2 % and 3 %; the failure was the
comparison's band limit at the record's end (``validation.periodic.end_guard``).

Fast tests: the plan's default mesh against hand-computed numbers (bending wavelength of the free
rail, sleeper spacing) and the warning / refusal for a coarser explicit ``element_length``.
Slow tests: the same passage at the default mesh, at l_e / 2 and at h / 2.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import frequency
from railmbs.plan import PlanError, make_plan
from validation.pipeline import _with_support
from validation.policy import TOLERANCES


def _scenario(name: str, speed: float, *over: str, support: str = "discrete"):
    sc = _with_support(frequency.load_scenario(name, list(over)), support)
    return sc.model_copy(update={"speed": float(speed)})


# UIC60 (E I = 2.1e11 x 3.038e-5 N m^2, m = 60.21 kg/m) at f_max = 500 Hz:
# lambda = 2 pi (E I / (m w^2))^(1/4) = 2 pi (6.3798e6 / (60.21 x 3141.59^2))^(1/4) = 2.0225 m
LAMBDA_UIC60 = 2.0 * math.pi * (2.1e11 * 3.038e-5 / (60.21 * (2.0 * math.pi * 500.0) ** 2)) ** 0.25


@pytest.mark.parametrize("speed", [10.0, 22.2, 40.0, 60.0])
def test_default_mesh_is_the_rule_at_every_speed(speed):
    """l_e = lambda/20 = 0.1011 m (continuous), 0.6 m / 6 = 0.1 m (discrete), at any speed."""
    assert LAMBDA_UIC60 == pytest.approx(2.0225, abs=1e-4)
    cont = make_plan(_scenario("two_axle_uic60", speed, support="continuous"))
    assert cont.le == pytest.approx(LAMBDA_UIC60 / 20.0, rel=1e-12)
    disc = make_plan(_scenario("two_axle_uic60", speed))
    assert math.ceil(0.6 / (LAMBDA_UIC60 / 20.0)) == 6
    assert disc.le == pytest.approx(0.1, rel=1e-12)
    assert disc.h == 1e-4 and not disc.warnings and not cont.warnings


def test_coarser_element_length_warns_and_too_coarse_is_refused():
    """A coarser explicit ``element_length`` is warned; coarser than lambda/4 refused.

    0.12 m (the rule: 0.1011 m): a warning naming the key, the value and the rule's length;
    0.11 m: also not a divisor of the spacing (6 per bay used); 0.55 m > lambda/4 = 0.506 m.
    """
    p = make_plan(_scenario("two_axle_uic60", 40.0, "simulation.element_length=0.12"))
    assert p.le == pytest.approx(0.12)
    assert any("simulation.element_length = 0.12 m is coarser than the mesh rule (0.101 m"
               in w for w in p.warnings), p.warnings
    p = make_plan(_scenario("two_axle_uic60", 40.0, "simulation.element_length=0.11"))
    assert p.le == pytest.approx(0.6 / 6)  # not a divisor: 6 per bay, warned
    assert any("not a divisor of the sleeper spacing 0.6 m: using 0.1 m" in w
               for w in p.warnings), p.warnings
    ok = make_plan(_scenario("two_axle_uic60", 40.0, "simulation.element_length=0.1"))
    assert not ok.warnings  # at the rule: no warning
    with pytest.raises(PlanError, match=r"simulation.element_length = 0.55 m is too coarse.*"
                                        r"element_length <= 0.506 m"):
        make_plan(_scenario("two_axle_uic60", 40.0, "simulation.element_length=0.55"))


def _band_limited(x: np.ndarray, dt: float, f_max: float) -> np.ndarray:
    """Records (n, p) less their mean with every FFT bin above f_max [Hz] removed."""
    X = np.fft.rfft(x - x.mean(axis=0), axis=0)
    X[np.fft.rfftfreq(x.shape[0], dt) > f_max] = 0.0
    return np.fft.irfft(X, x.shape[0], axis=0)


def _differences(name: str, speed: float, *over: str) -> dict[str, float]:
    """Same-seed passage with ``over`` against the default, per quantity [-].

    The rms difference over the window, band-limited to 500 Hz, over the default's rms.
    """
    from validation.passages import td_passage

    ref = td_passage(_scenario(name, speed), 0, 7)
    new = td_passage(_scenario(name, speed, *over), 0, 7)
    step = int(round(ref.dt / new.dt))
    w = ref.window
    out = {}
    for q in ("Q", "Q1", "Q2", "v1", "M1", "a2"):
        a = _band_limited(ref.wheel[q][w], ref.dt, 500.0)
        b = _band_limited(new.wheel[q][::step][w], ref.dt, 500.0)
        out[q] = float(np.sqrt(np.sum((a - b) ** 2) / np.sum(a**2)))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("over", ["simulation.element_length=0.05", "simulation.time_step=5e-5"])
def test_two_axle_40_default_mesh_and_step_converged(over):
    """Two-axle wagon, discrete, 40 m/s (v/l_e = 400 Hz in the band): converged mesh and step.

    l_e / 2 or h / 2 changes every compared quantity by less than a sixth of its
    same-realisation tolerance (measured: l_e / 2 Q 0.008 %, M1 0.10 %; h / 2 Q 0.25 %,
    M1 0.11 %, a2 0.33 %).
    """
    diff = _differences("two_axle_uic60", 40.0, over)
    bad = {q: round(d, 5) for q, d in diff.items() if d > TOLERANCES[q].rms / 6.0}
    assert not bad, (over, bad)
