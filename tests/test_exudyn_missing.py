"""Without Exudyn the time-domain commands stop at once with one line naming the install."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

import railmbs
from railmbs_cli.main import main

_find_spec = importlib.util.find_spec


@pytest.fixture
def no_exudyn(monkeypatch: pytest.MonkeyPatch) -> None:
    """``importlib.util.find_spec('exudyn')`` finds nothing (every other module as before)."""
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "exudyn" else _find_spec(name, *a))


@pytest.mark.parametrize("argv", [["simulate"], ["validate"],
                                  ["validate", "--study", "linearity", "--support", "scenario"]])
def test_time_domain_commands_name_the_missing_exudyn(no_exudyn: None, argv: list[str],
                                                      tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    rc = main([*argv, "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and "needs Exudyn" in err[0] and "pip install 'exudyn" in err[0], err
    assert not (tmp_path / "out" / "validation.json").exists()


def test_require_exudyn_passes_when_installed() -> None:
    railmbs.require_exudyn()  # the test environment has it (a dependency of railmbs)
    with pytest.raises(ValueError, match="needs Exudyn"):
        with pytest.MonkeyPatch.context() as m:
            m.setattr(importlib.util, "find_spec", lambda name, *a: None)
            railmbs.require_exudyn()
