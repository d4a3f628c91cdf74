"""A discrete-support window too short for the comparison's end guard: one line, exit 2."""
from __future__ import annotations

from pathlib import Path

import pytest

from railmbs_cli.main import main


def test_too_short_evaluation_window_names_the_key(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    """0.8 m at 20 m/s is 0.04 s: less than the 0.05 s end guard plus a 0.03 s bay (1.6 m)."""
    rc = main(["validate", "--support", "discrete", "--passages", "2", "--discrete-passages",
               "2", "--set", "simulation.evaluation_length=0.8", "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert "simulation.evaluation_length = 0.8 m" in err[-1]
    assert "simulation.evaluation_length > 1.6 m" in err[-1]
    assert "Traceback" not in "\n".join(err)
    assert not (tmp_path / "out" / "validation.json").exists()
