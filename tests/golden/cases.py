"""The golden run: what is computed, shared by the generator and the test.

Every bundled scenario in the frequency domain on a fixed log grid, continuous and discrete support;
three short seeded time-domain passages (one axle continuous/linear, one axle discrete/Hertz, the
10-DOF E 699 discrete/Hertz). A change of the physics shows as a difference against the stored
arrays; an intentional change regenerates them with ``python tests/golden/make_golden.py --reason``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from frequency import load_scenario, solve
from frequency.scenario import bundled_scenarios

GOLDEN_DIR = Path(__file__).resolve().parent
FD_FILE = GOLDEN_DIR / "frequency_domain.npz"
TD_FILE = GOLDEN_DIR / "time_domain.npz"

#: the fixed frequency grid of the frequency-domain golden run
FD_GRID = ["frequency.min_hz=1.0", "frequency.max_hz=500.0", "frequency.count=32",
           'frequency.spacing="log"']
SUPPORTS = ("continuous", "discrete")

#: relative tolerance of the frequency-domain comparison (to each array's largest magnitude)
FD_RTOL = 1e-12
#: relative tolerance of the time-domain comparison (to each record's largest magnitude): the
#: Newton tolerance of the passage is far tighter, so this admits only floating-point reordering
TD_RTOL = 1e-6
#: short passages: settle 2 m, evaluate 1 m, end zones 4 m, margin 3 m
TD_SHORT = ["simulation.evaluation_length=1.0", "simulation.settle_length=2.0",
            "simulation.end_zone_length=4.0", "simulation.end_margin=3.0"]
TD_CASES: dict[str, tuple[str, list[str], str]] = {
    "one_axle_continuous_linear": ("one_axle_uic60", ['track.support="continuous"'], "linear"),
    "one_axle_discrete_hertz": ("one_axle_uic60", ['track.support="discrete"'], "hertz"),
    "e699_discrete_hertz": ("skoda_e699_r65_sb8", ['track.support="discrete"'], "hertz"),
}
TD_SEED = 20261215
#: every n-th time sample is stored
TD_STRIDE = 5


def frequency_domain_arrays() -> dict[str, np.ndarray]:
    """FRFs, PSDs and sigmas of every bundled scenario on :data:`FD_GRID`, keyed ``case/item``.

    Stored per quantity: the FRF columns for roughness at the first and the last wheel, the FRF
    diagonal, the PSD and the sigma; per case: the rail, wheel and sleeper receptances, the static
    loads and the linearised contact stiffnesses.
    """
    out: dict[str, np.ndarray] = {}
    for path in bundled_scenarios():
        for support in SUPPORTS:
            sc = load_scenario(path, FD_GRID + [f'track.support="{support}"'])
            res = solve(sc)
            case = f"{path.stem}/{support}"
            out[f"{case}/f_hz"] = res.f_hz
            out[f"{case}/receptance_rail"] = res.receptance_rail
            out[f"{case}/receptance_wheel"] = res.receptance_wheel
            out[f"{case}/receptance_sleeper"] = res.receptance_sleeper()
            out[f"{case}/static_loads"] = res.static_loads
            out[f"{case}/k_lin"] = res.k_lin
            for name in res.names:
                q = res.quantity(name)
                out[f"{case}/{name}/frf_first"] = q.frf[:, :, 0]
                out[f"{case}/{name}/frf_last"] = q.frf[:, :, -1]
                out[f"{case}/{name}/frf_diag"] = np.diagonal(q.frf, axis1=1, axis2=2)
                out[f"{case}/{name}/psd"] = q.psd
                out[f"{case}/{name}/sigma"] = q.sigma
    return out


def time_domain_arrays() -> dict[str, np.ndarray]:
    """Wheel records of the short seeded passages of :data:`TD_CASES`, keyed ``case/quantity``."""
    from railmbs.simulate import simulate  # Exudyn: imported only when the TD part runs

    out: dict[str, np.ndarray] = {}
    for case, (scenario, overrides, contact) in TD_CASES.items():
        sc = load_scenario(scenario, TD_SHORT + overrides)
        res = simulate(sc, seed=TD_SEED, contact=contact, progress=False)
        out[f"{case}/t"] = res.t[::TD_STRIDE]
        for name, rec in res.wheel.items():
            out[f"{case}/{name}"] = np.asarray(rec)[::TD_STRIDE]
    return out
