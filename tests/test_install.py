"""A plain (non-editable) install runs the README's commands from any directory.

Builds the wheel from this checkout, installs it with ``--no-deps`` into a fresh virtual environment
that sees the test environment's packages (numpy, scipy, Exudyn, ...) but not its editable
``railmbs`` (no network needed), then runs ``railmbs frf`` and a two-passage serial
``railmbs validate`` from an empty directory.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _run(cmd: list[str], cwd: Path, env: dict[str, str] | None = None,
         timeout: float = 600) -> subprocess.CompletedProcess[str]:
    return subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Bin folder of a fresh venv holding the wheel built from this checkout."""
    tmp = tmp_path_factory.mktemp("install")
    # build from a copy: setuptools' build/ folder must not land in (or come from) the checkout
    src = tmp / "src"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        ".git", ".ci", "build", "out", "*.egg-info", "__pycache__", ".venv", "venv"))
    dist = tmp / "dist"
    r = _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
              "--quiet", "-w", str(dist), str(src)], cwd=tmp)
    assert r.returncode == 0, r.stderr[-3000:]
    wheels = list(dist.glob("railmbs-*.whl"))
    assert len(wheels) == 1, wheels
    env_dir = tmp / "venv"
    venv.create(env_dir, with_pip=False)
    py = env_dir / "bin" / "python"
    site = Path(_run([str(py), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                     cwd=tmp).stdout.strip())
    # the test environment's packages as a plain path entry: its .pth files (the editable
    # install's finder among them) are not processed, so only the wheel provides railmbs
    paths = {sysconfig.get_path("purelib"), sysconfig.get_path("platlib")}
    (site / "test_environment.pth").write_text("\n".join(sorted(paths)) + "\n")
    r = _run([str(py), "-m", "pip", "install", "--no-deps", "--no-index", "--ignore-installed",
              "--quiet", str(wheels[0])], cwd=tmp)
    assert r.returncode == 0, r.stderr[-3000:]
    return env_dir / "bin"


def _clean_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["MPLBACKEND"] = "Agg"
    return env


def test_wheel_ships_every_package_and_the_scenarios(installed: Path, tmp_path: Path) -> None:
    code = (
        "import importlib, json, pkgutil, railmbs_scenarios\n"
        "from frequency.scenario import bundled_scenarios\n"
        "import frequency, railmbs, validation, railmbs_cli\n"
        "mods = [m.name for p in (frequency, railmbs, validation, railmbs_cli)\n"
        "        for m in pkgutil.walk_packages(p.__path__, p.__name__ + '.')]\n"
        "[importlib.import_module(m) for m in mods]\n"
        "print(frequency.__file__); print(len(mods))\n"
        "print(json.dumps([p.name for p in bundled_scenarios()]))\n"
    )
    r = _run([str(installed / "python"), "-c", code], cwd=tmp_path, env=_clean_env())
    assert r.returncode == 0, r.stderr[-3000:]
    where, n_mods, names = r.stdout.strip().splitlines()
    assert Path(where).is_relative_to(installed.parent), where  # the wheel, not the checkout
    assert int(n_mods) > 40
    expected = sorted(p.name for p in (ROOT / "scenarios").glob("*.toml"))
    assert json.loads(names) == expected


def test_readme_commands_after_plain_install(installed: Path, tmp_path: Path) -> None:
    env = _clean_env()
    r = _run([str(installed / "railmbs"), "frf", "-o", "out/frf"], cwd=tmp_path, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    summary = json.loads((tmp_path / "out/frf/summary.json").read_text())
    assert summary["scenario"]
    r = _run([str(installed / "railmbs"), "validate", "-o", "out/validate", "--passages", "2",
              "--discrete-passages", "2", "--executor", "serial", "--no-progress"],
             cwd=tmp_path, env=env)
    # two passages cannot resolve the acceptance: a verdict (0 PASS, 1 FAIL, 3 UNRESOLVED)
    assert r.returncode in (0, 1, 3), r.stderr[-3000:]
    assert "Traceback" not in r.stderr
    report = json.loads((tmp_path / "out/validate/validation.json").read_text(),
                        parse_constant=lambda c: None)
    assert report
    assert (tmp_path / "out/validate/report.html").is_file()
    # the README's ground-frf example on the bundled sample records (package data)
    r = _run([str(installed / "railmbs"), "ground-frf", "ground_near_8m.csv",
              "ground_far_24m.csv", "--distances", "8", "24", "-o", "out/ground-frf",
              "--no-figures"], cwd=tmp_path, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    assert json.loads((tmp_path / "out/ground-frf/summary.json").read_text())["soil"]
