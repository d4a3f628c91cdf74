"""Soil assumptions of ``railmbs ground-frf`` in the scenario language (bounds, units)."""
from __future__ import annotations

import re

import pydantic
import pytest

import frequency
from frequency.ground.estimation import fit_assumptions
from frequency.ground.halfspace import Soil
from frequency.scenario.ground import FitAssumptionsSection, LayerSection
from railmbs_cli.main import main


def test_defaults_bounds_and_units():
    """Default density 1850 kg/m^3 and a fitted Poisson ratio; bounds refused; units stated."""
    fit = FitAssumptionsSection()
    assert fit.density == 1850.0 and fit.poisson_ratio is None
    for bad in ({"density": 0.0}, {"density": -3.0}, {"poisson_ratio": 0.5},
                {"poisson_ratio": -1.0}, {"unknown": 1.0}):
        with pytest.raises(pydantic.ValidationError):
            FitAssumptionsSection(**bad)
    assert FitAssumptionsSection(poisson_ratio=-0.2).poisson_ratio == -0.2
    for name, f in FitAssumptionsSection.model_fields.items():
        assert re.search(r"\[[^\]]+\]$", f.description or ""), name


def test_assumptions_from_the_scenario_ground_section():
    """The scenario's [ground] soil; nu from c_p when c_p is given; the top layer with a note."""
    sc = frequency.load_scenario("skoda_e699_r65_sb8")
    g = sc.ground
    fit, source, notes = fit_assumptions(g, sc.name)
    assert fit.density == g.density and fit.poisson_ratio == pytest.approx(g.poisson_ratio)
    assert source == f"scenario {sc.name} [ground]" and not notes
    cp = 2.2 * g.shear_wave_speed
    top = LayerSection(shear_wave_speed=g.shear_wave_speed, compression_wave_speed=cp,
                       density=1700.0, thickness=3.0)
    fit, source, notes = fit_assumptions(g.model_copy(update={"layers": [top]}), sc.name)
    # nu from c_p / c_s (closed form): (k^2 - 2) / (2 (k^2 - 1)), k = c_p / c_s
    k2 = 2.2**2
    assert fit.poisson_ratio == pytest.approx((k2 - 2) / (2 * (k2 - 1)), rel=1e-12)
    assert fit.poisson_ratio == pytest.approx(Soil(g.shear_wave_speed, 1700.0,
                                                   compression_wave_speed=cp).nu)
    assert fit.density == 1700.0 and "[[ground.layers]][0]" in source and notes


def test_options_outside_the_bounds_exit_2(tmp_path, capsys):
    """--density / --poisson out of bounds: one line naming the value and the unit, exit 2."""
    args = ["ground-frf", "a.csv", "b.csv", "--distances", "8", "24", "-o", str(tmp_path)]
    assert main([*args, "--density", "-3"]) == 2
    assert "[kg/m^3], got -3.0" in capsys.readouterr().err
    assert main([*args, "--poisson", "0.7"]) == 2
    assert "(-1, 0.5) [-], got 0.7" in capsys.readouterr().err
