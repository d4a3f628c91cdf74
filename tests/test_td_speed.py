"""Speed paths of the time-domain model (issue 16) reproduce the plain path.

* rail nodes in blocks of several FE nodes (``railmbs.model.RAIL_BLOCK``): the contact object's
  local layout is checked against the FE node numbers, and a short passage is bitwise equal to
  the one with one Exudyn node per FE node (same system coordinates in the same order);
* the pre-step's early return of :meth:`railmbs.contact.MovingContact.follow` (the wheel
  positions are known in advance) gives the node sets of a full recomputation at every step.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from railmbs.contact import MovingContact


def _contact(block: int, le: float = 0.2, n_el: int = 41) -> MovingContact:
    plan = SimpleNamespace(x0=np.array([3.05, 2.95, 1.0]), speed=10.0, kH=np.ones(3),
                           k_lin=np.ones(3), static_loads=np.ones(3), p_static=np.ones(3),
                           contact="hertz", r_table=np.zeros((4, 3)), h=1e-4)
    track = SimpleNamespace(le=le, phi=0.0, x_nodes=le * np.arange(n_el + 1))
    return MovingContact(plan, track, np.array([0, 1, 2]), n_vehicle=3, block=block)


@pytest.mark.parametrize("block", [2, 3, 4])
def test_blocks_hold_each_wheels_element_and_look_ahead_contiguously(block: int) -> None:
    c = _contact(block)
    assert c.n == 3 + 2 * block * 2 * 3 and len(c.nodes) == 6 and len(set(c.nodes)) == 6
    c.moving = True
    for t in np.arange(0.0, 0.25, 0.0037):
        c.follow(float(t))
        assert c.nodes == sorted(c.nodes)
        # every FE node of the chosen blocks, in order, two coordinates each
        fe = [g for b in c.nodes for g in range(block * b, min(block * b + block, 42))]
        assert [c.loc[g] for g in fe] == list(range(3, 3 + 2 * len(fe), 2))
        for x in c.x0 + c.speed * t:
            e = min(int(x / c.le), 39)
            for k in (e + 1, e + 2):
                assert c.loc[k] == c.loc[e] + 2 * (k - e)


def test_blocks_reject_bad_input() -> None:
    with pytest.raises(ValueError, match="block = 0"):
        _contact(0)
    with pytest.raises(ValueError, match="fewer than 3 nodes per wheel"):
        _contact(8, n_el=20)  # 3 blocks (and a partial one) for 6 needed


@pytest.mark.parametrize("block", [1, 4])
def test_follow_early_return_matches_full_recomputation(block: int) -> None:
    fast, ref = _contact(block), _contact(block)
    fast.moving = ref.moving = True
    h = 1e-4
    changes = 0
    for k in range(1, 2500):
        t = k * h
        ref._t_next = -np.inf  # always recompute
        a, b = fast.follow(t), ref.follow(t)
        assert a == b and fast.nodes == ref.nodes and fast.loc == ref.loc
        changes += a
    assert changes >= 10  # the wheels crossed elements


def test_block_size_does_not_change_a_passage() -> None:
    pytest.importorskip("exudyn")
    import railmbs.model as rm
    from railmbs.plan import make_plan
    from railmbs.simulate import run_passage
    from tests.td_helpers import one_axle

    sc = one_axle(support="discrete", eval_len=1.0)
    plan = make_plan(sc)
    q = {}
    old = rm.RAIL_BLOCK
    try:
        for block in (1, 3):
            rm.RAIL_BLOCK = block
            r = run_passage(sc, plan, record=False, n_steps=600)
            q[block] = np.array(r["model"].mbs.systemData.GetODE2Coordinates())
            assert r["model"].contact.n == r["model"].n_vehicle + (6 if block == 1 else 4 * block)
    finally:
        rm.RAIL_BLOCK = old
    assert np.array_equal(q[1], q[3])
