"""Stand-in passage function for the validation tests (no Exudyn).

It imitates :func:`railmbs.simulate.simulate` closely enough to exercise the whole validation
machinery: a profile drawn from the scenario's PSD with ``SeedSequence(seed)``, the roughness seen
by each wheel (delayed by a_i / v, faded in over ``fade`` seconds), the under-wheel records
obtained by filtering it through the frequency-domain FRFs (``kind``: standing load, or the
moving-load prediction that the validation takes as its continuous-support reference), scaled by
1 + ``bias`` and with white noise of relative level ``noise`` (both a number for every quantity
or a mapping quantity -> value; the noise is drawn from the passage's own generator after the
profile), and for ``contact="hertz"`` the contact force clipped at zero (loss of contact).
``sleep`` slows a passage down for the interruption test.
"""
from __future__ import annotations

import functools
import time

import numpy as np

from frequency.roughness import generate_profile, profile_step
from validation.prediction import build_prediction
from validation.records import WHEEL_QUANTITIES, PassageRecord

_CACHE: dict = {}


def cached_prediction(scenario, dt, n_samples, pad_time=6.0, moving=None, **kw):
    """:func:`validation.prediction.build_prediction`, memoised for the tests (same keys)."""
    moving = scenario.track.support == "continuous" if moving is None else moving
    key = (scenario.name, scenario.speed_ms, scenario.roughness.amplitude_scale,
           scenario.track.support, dt, n_samples, moving, pad_time)
    if key not in _CACHE:
        _CACHE[key] = build_prediction(scenario, dt, n_samples, pad_time=pad_time,
                                       moving=moving, **kw)
    return _CACHE[key]


def _per_quantity(x, name):
    if isinstance(x, dict):
        return float(x.get(name, 0.0))
    return float(x)


def standin_passage(scenario, index, seed, contact="linear", defects=None, dt=1.0 / 2000,
                    settle=0.3, duration=1.0, fade=0.1, noise=0.0, bias=0.0, kind="standing",
                    sleep=0.0):
    """One synthetic passage; see the module docstring."""
    v = scenario.speed_ms
    nt = int(round((settle + duration) / dt)) + 1
    pred = cached_prediction(scenario, dt, nt, moving=kind != "standing")
    t = dt * np.arange(nt)
    a = pred.wheel_positions
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    s0 = -a[-1] - 1.0
    prof = generate_profile(scenario.roughness, v * t[-1] + a[-1] + 2.0,
                            profile_step(scenario.roughness), rng, start=s0)
    taper = np.where(t < fade, 0.5 * (1 - np.cos(np.pi * t / fade)), 1.0)
    r = np.stack([prof.at(-ai + v * t) for ai in a], axis=1) * taper[:, None]
    if scenario.simulation.roughness_source == "none":
        r = 0.0 * r
    y = pred.predict(r, kind, list(WHEEL_QUANTITIES))
    static = {"Q": 70e3, "Q1": 30e3, "Q2": 30e3, "v1": 1e-3, "v2": 5e-4, "z": 2e-3,
              "M1": 2e4, "a2": 0.0}
    wheel = {}
    for n, yn in y.items():
        yn = (1.0 + _per_quantity(bias, n)) * yn
        eps = _per_quantity(noise, n)
        if eps:
            yn = yn + eps * yn.std() * rng.standard_normal(yn.shape)
        wheel[n] = static[n] + yn
    if contact == "hertz":
        wheel["Q"] = np.maximum(wheel["Q"], 0.0)
    wheel["r"] = r
    if sleep:
        time.sleep(sleep)
    return PassageRecord(index=index, seed=seed, t=t, t_eval=settle, wheel=wheel, speed=v,
                         wheel_positions=a, static_loads=np.full(a.size, 70e3),
                         info={"contact": contact, "speed": v})


#: the stand-in imitating the moving-load prediction (the continuous-support reference) exactly;
#: 1 s of settling: with the default 0.3 s the start-up transient of the slow vehicle modes
#: lowers sigma_Q in the window by about 1 % (30 ensembles of 158 passages: mean TD/FD 0.989;
#: 0.996 at 2 s, 1.000 at 1 s), enough to fail the 3 % test at the Bonferroni level
STANDIN_SETTLE = 1.0
standin_moving = functools.partial(standin_passage, kind="moving", settle=STANDIN_SETTLE)
