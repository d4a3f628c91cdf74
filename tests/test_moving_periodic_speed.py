"""The fast centre-row operators of frequency/moving_periodic against a direct computation.

:func:`frequency.moving_periodic._operators_centre` (real planes, one real product with the
cos/sin of the distinct wheel distances, a gather into the blocks) is checked against
:func:`frequency.moving_periodic._operators_all_rows`, the straightforward products
U C W^T of the complex kernels e^{-i beta_n x_j} G(beta_n) over the nodes, of which the row
block n = 0 is the same operator (same nodes, same sleeper transfers): to 1e-10 of each
operator's peak, and so are the sideband transfers and PSDs of the continuous part. The
benchmark is ``benchmarks/bench_moving_periodic.py`` (speed is never asserted).
"""
from __future__ import annotations

import numpy as np
import pytest

from frequency import load_scenario
from frequency import moving_periodic as mp

TOL = 1e-10


@pytest.fixture(scope="module")
def system() -> mp.MovingSystem:
    """The default scenario's E 699 (four wheels) on discrete support."""
    return mp.moving_system(load_scenario("skoda_e699_r65_sb8", ['track.support="discrete"']))


def _reference_centre(sy, om, nharm, outputs, nodes, table):
    """Row block n = 0 of the all-rows products (the direct computation)."""
    p = sy.positions.size
    full = mp._operators_all_rows(sy, om, nharm, outputs, nodes, table)
    out = {}
    for name, parts in full.items():
        a = np.concatenate(parts, axis=0)
        out[name] = [a] if name == "v1" else [a[:, nharm * p:(nharm + 1) * p]]
    return out


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("nharm, tabulated, panel", [(1, True, None), (2, False, None),
                                                     (1, True, 3.0)])
def test_centre_operators_match_the_direct_products(system, nharm, tabulated, panel):
    """Every centre-row operator equals the direct products' to 1e-10 of its peak.

    The coarse panel (3 rad/m, about 500 nodes) puts several frequencies in a kernel chunk.
    """
    sy = system
    om = 2 * np.pi * np.geomspace(2.0, 2000.0, 20)
    outputs = ("M1", "Q1", "v2", "Q2", "a2")
    _, kn, _ = mp.transfer_setup(sy, om, nharm, outputs, panel)
    table = (mp.TransferTable(sy.track, float(np.max(om)) + kn[2] * sy.speed) if tabulated
             else None)
    fast = mp._operators_centre(sy, om, nharm, outputs, kn, table)
    ref = _reference_centre(sy, om, nharm, outputs, kn, table)
    assert set(fast) == set(ref) == {"v1", *outputs}
    for name in ref:
        a, b = fast[name][0], ref[name][0]
        assert a.shape == b.shape
        assert _rel(a, b) < TOL, name


def test_operators_detect_a_wrong_kernel(system):
    """The comparison fails when one support transfer is dropped (Q2 as Q1)."""
    sy = system
    om = 2 * np.pi * np.geomspace(5.0, 500.0, 6)
    _, kn, _ = mp.transfer_setup(sy, om, 1, ("Q1", "Q2"))
    fast = mp._operators_centre(sy, om, 1, ("Q1",), kn, None)
    ref = _reference_centre(sy, om, 1, ("Q2",), kn, None)
    assert _rel(fast["Q1"][0], ref["Q2"][0]) > 1e-3


def test_continuous_part_matches_the_direct_products(system, monkeypatch):
    """Sideband transfers and PSDs at 40 frequencies (tabulated sleeper) to 1e-10."""
    sy = system
    sc = load_scenario("skoda_e699_r65_sb8", ['track.support="discrete"'])
    f = np.geomspace(2.0, 2000.0, 40)
    fast = mp.continuous(sy, sc.roughness, f, 1)
    monkeypatch.setattr(mp, "_operators_centre", _reference_centre)
    ref = mp.continuous(sy, sc.roughness, f, 1)
    for name in mp.OUTPUTS:
        assert _rel(fast.frf[name], ref.frf[name]) < TOL, name
        assert _rel(fast.psd[name], ref.psd[name]) < TOL, name


def test_table_parts_are_its_values(system):
    """TransferTable.parts holds the real and imaginary parts of its values, far ones too."""
    sy = system
    table = mp.TransferTable(sy.track, 3000.0)
    w = np.array([[-2900.0, 10.0, 2999.0], [0.0, 4000.0, -5000.0]])  # the last two beyond
    z = table(w)
    parts = table.parts(w)
    assert parts.shape == w.shape + (6,)
    assert np.array_equal(parts[..., 0::2], z.real) and np.array_equal(parts[..., 1::2], z.imag)
    exact = table._exact(w[1, 1:])
    assert np.array_equal(z[1, 1:], exact)
