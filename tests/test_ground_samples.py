"""The bundled ground-frf sample records and the exit codes in every -h.

The samples are synthesised by scenarios/make_ground_records.py from the half-space model with
the soil written in their header; the README's example runs on them from any folder and must
recover that soil.
"""
import json
import re

import pytest

from frequency.ground.measurements import SAMPLE_RECORDS, resolve_record_path
from railmbs_cli.main import build_parser, main


def _true_soil(path):
    head = "".join(line for line in path.read_text().splitlines(True)[:6]
                   if line.startswith("#"))
    return {k: float(v) for k, v in re.findall(r"(\w+) = ([0-9.]+)", head)}


def test_readme_ground_frf_example_recovers_the_soil(tmp_path, monkeypatch, capsys):
    """`railmbs ground-frf ground_near_8m.csv ground_far_24m.csv --distances 8 24`."""
    monkeypatch.chdir(tmp_path)  # not the repository: the names resolve to the package data
    near = resolve_record_path(SAMPLE_RECORDS[0])
    assert near.is_file() and near.parent.name in ("scenarios", "railmbs_scenarios")
    true = _true_soil(near)
    assert true["shear_wave_speed"] == 180 and true["damping_ratio"] == 0.03
    rc = main(["ground-frf", *SAMPLE_RECORDS, "--distances", "8", "24", "-o", "out",
               "--no-figures"])
    assert rc == 0
    console = capsys.readouterr().out
    assert "Rayleigh speed c_R" in console and "m/s" in console
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["soil"]["shear_wave_speed"] == pytest.approx(true["shear_wave_speed"], rel=0.05)
    assert s["estimate"]["speed"] == pytest.approx(true["rayleigh_speed"], rel=0.05)
    assert s["estimate"]["damping_ratio"] == pytest.approx(true["damping_ratio"], rel=0.2)
    assert s["estimate"]["poisson_ratio"] == pytest.approx(true["poisson_ratio"], abs=0.05)


def test_a_local_file_of_a_sample_name_takes_precedence(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / SAMPLE_RECORDS[0]).write_text("time,x\n0,1\n0.1,2\n")
    assert resolve_record_path(SAMPLE_RECORDS[0]).resolve() == tmp_path / SAMPLE_RECORDS[0]
    assert resolve_record_path("other.csv").name == "other.csv"


def test_every_help_lists_the_exit_codes():
    parser = build_parser()
    helps = [parser.format_help()]
    sub = next(a for a in parser._actions if a.dest == "command")
    helps += [p.format_help() for p in sub.choices.values()]
    assert len(helps) >= 7
    for text in helps:
        flat = " ".join(text.split())
        for code in ("0 success", "1 a validation verdict FAIL", "2 bad input",
                     "3 a validation verdict UNRESOLVED", "130 interrupted",
                     "143 terminated"):
            assert code in flat, code
