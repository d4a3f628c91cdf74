"""Scenario language: validation errors name key path, value and unit; overrides; bundled files."""
import math
import typing
from pathlib import Path

import numpy as np
import pytest
from pydantic import BaseModel

from frequency import scenario as scn
from frequency.scenario import ScenarioError, load_scenario, read_toml, scenario_from_dict


def _default():
    return read_toml(scn.default_scenario_path())


def _err(data) -> str:
    with pytest.raises(ScenarioError) as exc:
        scenario_from_dict(data)
    return str(exc.value)


def test_default_scenario_readings_of_table_2_1():
    sc = load_scenario()
    assert sc.speed_ms == pytest.approx(76.0 / 3.6)
    k, c = sc.track.railpad.per_seat(sc.track.sleeper.spacing)
    assert k == pytest.approx(130.2e6)  # 217 MN/m^2 per metre of rail x 0.6 m
    assert c == pytest.approx(3.7e4 * 0.6)
    kb, cb = sc.track.ballast.per_seat(0.6, 1.3)  # per metre of sleeper x l/2
    assert kb == pytest.approx(49.4e6 * 1.3)
    assert sc.track.sleeper.mass_per_length == pytest.approx(0.0465 * 2400 + 0.55 * 0.45 * 1700)


@pytest.mark.parametrize(
    "mutate, path, fragment",
    [
        (lambda d: d["track"]["rail"].update(foo=1.0), "track.rail.foo", "unknown key"),
        (lambda d: d["vehicle"].update(axle_mass=-5.0), "vehicle.axle_mass", "[kg]"),
        (lambda d: d["vehicle"].update(body_mass=math.nan), "vehicle.body_mass", "finite"),
        (lambda d: d["track"]["railpad"].update(stiffness=1e8), "track.railpad",
         "stiffness [N/m] | stiffness_per_length [N/m^2]"),
        (lambda d: d.pop("track"), "track", "missing"),
        (lambda d: d["track"].pop("ballast"), "track.ballast", "missing"),
        (lambda d: d["track"]["railpad"].update(stiffness_per_length=-2.0),
         "track.railpad.stiffness_per_length", "[N/m^2]"),
        (lambda d: d["roughness"]["components"][0].update(exponent="x"),
         "roughness.components.0.exponent", "number"),
        (lambda d: d["vehicle"].update(type="five_axle"), "vehicle", "one_axle"),
        (lambda d: d["vehicle"]["primary"].update(stiffness=0.0), "vehicle.primary.stiffness",
         "[N/m]"),
        (lambda d: d.update(speed=10.0), "(top level)", "speed [m/s] or speed_kmh"),
        (lambda d: d["frequency"].update(min_hz=600.0), "frequency", "min_hz"),
    ],
)
def test_bad_scenarios_name_the_exact_key(mutate, path, fragment):
    d = _default()
    mutate(d)
    msg = _err(d)
    assert f"{path}:" in msg, msg
    assert fragment in msg, msg
    assert "\n" not in msg  # a one-line cause


def test_error_states_value_and_unit():
    d = _default()
    d["track"]["railpad"] = {"stiffness": -5.0, "damping": 1.0}
    msg = _err(d)
    assert "track.railpad.stiffness" in msg and "-5.0" in msg and "[N/m]" in msg


def test_ballast_forms_are_converted_consistently():
    d = _default()
    per_sleeper = scenario_from_dict(d).track.ballast.per_seat(0.6, 1.3)
    d["track"]["ballast"] = {"stiffness": per_sleeper[0], "damping": per_sleeper[1]}
    assert scenario_from_dict(d).track.ballast.per_seat(0.6, 1.3) == pytest.approx(per_sleeper)
    d["track"]["ballast"] = {"stiffness_per_length": per_sleeper[0] / 0.6,
                             "damping_per_length": per_sleeper[1] / 0.6}
    assert scenario_from_dict(d).track.ballast.per_seat(0.6, 1.3) == pytest.approx(per_sleeper)


def test_overrides_set_any_field_and_reject_bad_values():
    sc = load_scenario(overrides=["track.support=discrete", "track.railpad.damping_per_length=0",
                                  "frequency.count=64"])
    assert sc.track.support == "discrete" and sc.frequency.count == 64
    with pytest.raises(ScenarioError, match=r"track\.rail\.modes"):
        load_scenario(overrides=["track.rail.modes=0"])
    with pytest.raises(ScenarioError, match="path=value"):
        load_scenario(overrides=["track.rail.modes"])


def test_missing_file_is_a_value_error(tmp_path):
    with pytest.raises(ValueError, match="not found"):
        load_scenario(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("speed = [")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load_scenario(bad)


@pytest.mark.parametrize("path", scn.bundled_scenarios(), ids=lambda p: p.stem)
def test_bundled_scenarios_load_and_solve(path):
    from frequency import solve

    sc = load_scenario(path, overrides=["frequency.count=64"])
    res = solve(sc)
    assert np.all(np.isfinite(res.sigma("Q"))) and np.all(res.sigma("Q") > 0)
    assert res.static_loads.size == res.n_wheels


def _models(root):
    seen, todo = set(), [root]
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        for f in m.model_fields.values():
            for a in _flatten(f.annotation):
                if isinstance(a, type) and issubclass(a, BaseModel):
                    todo.append(a)
    return seen


def _flatten(ann):
    out = [ann]
    for a in typing.get_args(ann):
        out += _flatten(a)
    return out


def test_every_numeric_field_states_its_unit():
    missing = []
    for m in _models(scn.Scenario):
        for name, f in m.model_fields.items():
            kinds = set(_flatten(f.annotation))
            if kinds & {float, int} and name not in ("count",):
                if "[" not in (f.description or ""):
                    missing.append(f"{m.__name__}.{name}")
    assert not missing, missing


def test_scenario_reference_doc_is_up_to_date():
    from frequency.scenario.reference import reference_markdown

    doc = (Path(__file__).resolve().parents[1] / "docs" / "scenario_reference.md").read_text()
    assert doc.strip() == reference_markdown().strip(), (
        "regenerate: python -m frequency.scenario.reference > docs/scenario_reference.md")


def test_ballast_per_sleeper_length_needs_sleeper_length_at_read_time():
    with pytest.raises(ScenarioError, match=r"track: ballast\.stiffness_per_sleeper_length .* "
                                            r"needs sleeper\.length \[m\]"):
        load_scenario("one_axle_uic60", ["track.ballast={stiffness_per_sleeper_length=6e7}"])
