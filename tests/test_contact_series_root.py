"""The scalar Hertz-in-series root of the contact user functions against an independent solve."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

import frequency
from railmbs.contact import hertz_series_root
from railmbs.rail_fe import local_compliance, rail_properties

KH = 1.0e11  # [N/m^1.5]; a 0.46 m wheel on UIC60 is about 9e10


def _p_ref(dl: float, cl: float) -> float:
    """The approach p solving p + cl kH p^1.5 = dl, by bracketing (Brent), to rounding."""
    return brentq(lambda p: p + cl * KH * p**1.5 - dl, 0.0, dl, xtol=1e-22, rtol=1e-15)


@pytest.mark.parametrize("dl", [1e-6, 2e-5, 1e-4, 3e-4])
@pytest.mark.parametrize("cl", [0.0, 1e-12, 1e-11, 1e-10])
def test_root_solves_the_series_law(dl: float, cl: float) -> None:
    """Within the meshes the plan accepts (l_e <= lambda / 4: cl <= ~1e-10 m/N), to 1e-7 in p."""
    s = hertz_series_root(dl, cl, KH)
    assert s * s == pytest.approx(_p_ref(dl, cl), rel=1e-7)
    if cl > 0.0:  # the force of the law is the force through the compliance
        assert KH * s**3 == pytest.approx((dl - s * s) / cl, rel=1e-6)


def test_root_is_exact_to_rounding_on_the_default_mesh() -> None:
    """Default mesh (l_e = 0.1 m, UIC60): cl <= 8.2e-13 m/N; the root to 1e-14 up to 3x static."""
    props = rail_properties(frequency.load_scenario("one_axle_uic60"))
    cl = float(np.max(local_compliance(props, 0.1, np.linspace(0.0, 1.0, 21))))
    assert 1e-13 < cl < 1e-12
    for dl in (1e-5, 1e-4, 3e-4):
        assert hertz_series_root(dl, cl, KH) ** 2 == pytest.approx(_p_ref(dl, cl), rel=1e-14)


def test_root_is_not_converged_far_outside_its_range() -> None:
    """The test can fail: at cl kH sqrt(dl) ~ 1.7 two Newton steps from the start are not enough."""
    assert abs(hertz_series_root(3e-4, 1e-9, KH) ** 2 / _p_ref(3e-4, 1e-9) - 1.0) > 1e-2


def test_root_without_compliance_is_the_square_root() -> None:
    assert hertz_series_root(4e-4, 0.0, KH) == np.sqrt(4e-4)
