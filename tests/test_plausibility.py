"""Input bounds: hard bounds refuse, typical ranges warn, bundled scenarios are typical."""
from __future__ import annotations

import pytest

from frequency import load_scenario
from frequency.scenario.plausibility import TYPICAL_RANGES, range_warnings
from frequency.scenario import ScenarioError, bundled_scenarios


@pytest.mark.parametrize("path", bundled_scenarios(), ids=lambda p: p.stem)
def test_bundled_scenarios_are_typical(path):
    assert load_scenario(path).input_warnings() == []


@pytest.mark.parametrize("override, key", [
    ("track.rail.second_moment=1e-4", "track.rail.second_moment"),
    # N/mm given as if N/m: a unit slip
    ("track.railpad.stiffness_per_length=217", "track.railpad.stiffness_per_length"),
    ("roughness.amplitude_scale=1e4", "roughness.amplitude_scale"),
    ("speed_kmh=450", "speed_kmh"),
    ("track.sleeper.spacing=1.5", "track.sleeper.spacing"),
])
def test_unusual_value_warns_naming_key_value_and_unit(override, key):
    w = load_scenario(None, [override]).input_warnings()
    assert len(w) == 1 and w[0].startswith(f"{key} = ")
    rng = next(r for r in TYPICAL_RANGES if r.pattern == key)
    assert f"[{rng.unit}] is outside the typical range" in w[0]


def test_train_vehicle_keys_match_list_patterns():
    sc = load_scenario("train_e699_wagons", ["train.units.1.vehicle.axle_mass=9000"])
    assert sc.input_warnings() == [
        "train.units.1.vehicle.axle_mass = 9000 [kg] is outside the typical range 250..2000 [kg] "
        "(half a wheelset, 0.5-4 t per wheelset (Knothe & Grassie 1993))"
    ]


def test_range_warnings_accepts_a_plain_mapping():
    assert range_warnings({"speed": 500.0, "track": {"rail": {"density": 7850}}}) == [
        "speed = 500 [m/s] is outside the typical range 1..97.3 [m/s] "
        "(TSI: 350 km/h highest service speed)"]


@pytest.mark.parametrize("override, needle", [
    ("speed_kmh=5000", "speed_kmh: Input should be less than or equal to 612"),
    ("track.sleeper.spacing=100", "track.sleeper.spacing: Input should be less than or equal to 2"),
    ("track.discrete.wheel_offset=-0.1", "wheel_offset = -0.1 m must lie in [0, track.sleeper"),
    ("track.discrete.wheel_offset=0.6", "wheel_offset = 0.6 m must lie in [0, track.sleeper"),
    ("speed_kmh=true", "speed_kmh: Input should be a valid number (got True)"),
    ('track.rail.youngs_modulus="2.1e11"', "track.rail.youngs_modulus: Input should be a valid "
     "number (got '2.1e11')"),
    ("frequency.count=2048.0", "frequency.count: Input should be a valid integer"),
])
def test_hard_bounds_and_strict_types_refuse(override, needle):
    with pytest.raises(ScenarioError) as err:
        load_scenario(None, [override])
    assert needle in str(err.value) and "\n" not in str(err.value)
