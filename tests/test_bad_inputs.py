"""The bad-input campaign: every bad input is refused with one line and exit 2, never a traceback.

Each case runs the CLI in-process (``railmbs_cli.main.main``) in an empty folder and states its
expected outcome:

* ``error``: exit code 2, exactly one line on stderr, naming the key/option/file (``needle``);
* ``warning``: exit code 0, a ``warning`` line on stderr naming the key (``needle``);
* ``ok``: exit code 0 and no warning (a legal value at the edge of its range);
* ``run``: exit code 0, warnings allowed (legal, but the physics may be doubtful).

Nothing may be half-written: an ``error`` leaves no output files behind.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest

from railmbs_cli.main import main


@dataclass(frozen=True)
class Case:
    """One campaign entry: the command line, the expected outcome and what stderr must name."""

    argv: tuple[str, ...]
    expect: str  # "error" | "warning" | "ok" | "run"
    needle: str = ""


def _frf(*sets: str, expect: str = "error", needle: str = "") -> Case:
    """``railmbs frf`` on the default scenario with ``--set`` overrides."""
    argv: list[str] = ["frf", "-o", "out", "--no-figures"]
    for s in sets:
        argv += ["--set", s]
    return Case(tuple(argv), expect, needle or sets[0].split("=")[0])


# -- scenario keys: negative, zero, non-finite, bool and string where a positive number belongs ----
_POSITIVE_KEYS = [
    "speed_kmh", "vehicle.axle_mass", "vehicle.body_mass", "vehicle.bogie_mass",
    "vehicle.wheel_radius", "vehicle.primary.stiffness", "vehicle.secondary.stiffness",
    "vehicle.body_pitch_inertia", "vehicle.bogie_pitch_inertia", "vehicle.bogie_base",
    "vehicle.axle_base", "contact.hertz_constant", "track.rail.youngs_modulus",
    "track.rail.second_moment", "track.rail.mass_per_length", "track.rail.density",
    "track.railpad.stiffness_per_length", "track.ballast.stiffness_per_sleeper_length",
    "track.sleeper.spacing", "track.sleeper.length", "track.sleeper.rail_seat_distance",
    "track.sleeper.youngs_modulus", "track.sleeper.second_moment", "track.sleeper.area",
    "track.sleeper.density", "roughness.wavelength_min", "roughness.wavelength_max",
    "roughness.amplitude_scale", "frequency.max_hz", "frequency.min_hz",
]
_NONNEGATIVE_KEYS = [
    "vehicle.primary.damping", "vehicle.secondary.damping", "track.railpad.damping_per_length",
    "track.ballast.damping_per_sleeper_length", "track.sleeper.layer_width",
    "track.sleeper.layer_height", "track.sleeper.layer_density", "track.sleeper.shear_stiffness",
]
CASES: dict[str, Case] = {}
for _k in _POSITIVE_KEYS:
    CASES[f"{_k}=-1"] = _frf(f"{_k}=-1")
    CASES[f"{_k}=0"] = _frf(f"{_k}=0")
    CASES[f"{_k}=true"] = _frf(f"{_k}=true")
    CASES[f"{_k}=string"] = _frf(f'{_k}="1e3"')
for _k in _POSITIVE_KEYS[:10] + _NONNEGATIVE_KEYS:
    CASES[f"{_k}=nan"] = _frf(f"{_k}=nan")
    CASES[f"{_k}=inf"] = _frf(f"{_k}=inf")
for _k in _NONNEGATIVE_KEYS:
    CASES[f"{_k}=-1"] = _frf(f"{_k}=-1")
    # legal; it may warn (zero damping can let the contact separate)
    CASES[f"{_k}=0 runs"] = _frf(f"{_k}=0", expect="run")

CASES.update({
    # physically impossible combinations and values
    "speed 5000 km/h": _frf("speed_kmh=5000"),
    "sleeper spacing 100 m": _frf("track.sleeper.spacing=100"),
    "wheel_offset negative": _frf("track.discrete.wheel_offset=-0.1"),
    "wheel_offset beyond spacing": _frf("track.discrete.wheel_offset=0.7"),
    "wheel_offset = spacing": _frf("track.discrete.wheel_offset=0.6"),
    "wheel_offset mid-span ok": _frf("track.discrete.wheel_offset=0.3", expect="ok"),
    "poisson 0.5": _frf("contact.geometry.poisson_ratio=0.5", 'contact.hertz_constant=0',
                        needle="contact"),
    "seat beyond sleeper": _frf("track.sleeper.rail_seat_distance=3.0",
                                needle="rail_seat_distance"),
    "wavelength band inverted": _frf("roughness.wavelength_min=40", needle="wavelength_min"),
    "frequency band inverted": _frf("frequency.min_hz=600", needle="min_hz"),
    "frequency count 2.5": _frf("frequency.count=2.5", needle="frequency.count"),
    "frequency count 3": _frf("frequency.count=3", needle="frequency.count"),
    "support unknown": _frf('track.support="floating"', needle="track.support"),
    "sleeper model unknown": _frf('track.sleeper.model="steel"', needle="track.sleeper.model"),
    "rail beam unknown": _frf('track.rail.beam="timoshenko"', needle="track.rail.beam"),
    "rail modes 0": _frf("track.rail.modes=0", needle="track.rail.modes"),
    "rail tolerance 1": _frf("track.rail.tolerance=1", needle="track.rail.tolerance"),
    "half_length too short": _frf("track.rail.half_length=0.5", needle="half_length"),
    "speed and speed_kmh": _frf("speed=20", needle="speed"),
    "unknown key": _frf("track.rail.colour=1", needle="track.rail.colour"),
    "unknown section": _frf("wagon.mass=1", needle="wagon"),
    "speed as list": _frf("speed_kmh=[1, 2]", needle="speed_kmh"),
    "section as number": _frf("track.rail=5", needle="track.rail"),
    # model size estimated before anything is allocated
    "rail second moment 1e-20": _frf("track.rail.second_moment=1e-20", needle="track.rail"),
    "rail modes 1e5": _frf("track.rail.modes=100000", needle="track.rail.modes"),
    "simulate rail 1e-20": Case(("simulate", "-o", "out", "--no-progress", "--set",
                                 "track.rail.second_moment=1e-20"), "error", "rail model"),
    "simulate time step 1e-9": Case(("simulate", "-o", "out", "--no-progress", "--set",
                                     "simulation.time_step=1e-9"), "error", "time steps"),
    # typical-range warnings: legal, unusual values run with a warning
    "second moment 1e-4 warns": _frf("track.rail.second_moment=1e-4", expect="warning"),
    "pad stiffness unit slip warns": _frf("track.railpad.stiffness_per_length=217",
                                          expect="warning"),
    "speed 450 km/h warns": _frf("speed_kmh=450", expect="warning"),
    "amplitude x1e4 warns": _frf("roughness.amplitude_scale=1e4", expect="warning"),
    # --set syntax
    "--set without =": _frf("track.rail.density", needle="--set"),
    "--set =5": _frf("=5", needle="--set"),
    "--set list index": Case(("frf", "train_e699_wagons", "-o", "out", "--set",
                              "train.units.9.count=1"), "error", "train.units"),
    "--set through a number": _frf("speed_kmh.x=1", needle="speed_kmh"),
    # files
    "scenario missing": Case(("frf", "nonexistent.toml", "-o", "out"), "error",
                             "nonexistent.toml"),
    "scenario bundled name unknown": Case(("frf", "no_such_scenario", "-o", "out"), "error",
                                          "no_such_scenario"),
    "scenario is a folder": Case(("frf", ".", "-o", "out"), "error", "."),
    "scenario binary": Case(("frf", "binary.toml", "-o", "out"), "error", "binary.toml"),
    "scenario empty": Case(("frf", "empty.toml", "-o", "out"), "error", "empty.toml"),
    "scenario bad TOML": Case(("frf", "bad.toml", "-o", "out"), "error", "bad.toml"),
    "-o is a file": Case(("frf", "-o", "afile"), "error", "-o afile"),
    "-o below a file": Case(("frf", "-o", "afile/sub"), "error", "-o afile/sub"),
    "-o unwritable": Case(("frf", "-o", "/proc/railmbs-test"), "error", "-o /proc/railmbs-test"),
    "ground -o is a file": Case(("ground", "-o", "afile"), "error", "-o afile"),
    "simulate -o is a file": Case(("simulate", "-o", "afile", "--no-progress"), "error",
                                  "-o afile"),
    # sweep options
    "sweep count 0": Case(("sweep", "-o", "out", "--param", "speed_kmh=10:20:0"), "error",
                          "--param"),
    "sweep no values": Case(("sweep", "-o", "out", "--param", "speed_kmh="), "error", "--param"),
    "sweep bad executor": Case(("sweep", "-o", "out", "--executor", "threads"), "error",
                               "--executor"),
    "sweep workers 0": Case(("sweep", "-o", "out", "--executor", "process", "--workers", "0"),
                            "error", "--workers"),
    "sweep scheduler not dask": Case(("sweep", "-o", "out", "--executor", "process",
                                      "--scheduler", "tcp://127.0.0.1:8786"), "error",
                                     "--scheduler"),
    "sweep no =": Case(("sweep", "-o", "out", "--param", "speed_kmh"), "error", "--param"),
    "sweep unknown key": Case(("sweep", "-o", "out", "--param", "track.colour=1,2"), "error",
                              "track.colour"),
    "sweep bad value": Case(("sweep", "-o", "out", "--param", "speed_kmh=-10,20"), "error",
                            "speed_kmh"),
    "sweep bad range": Case(("sweep", "-o", "out", "--param", "speed_kmh=a:b:3"), "error",
                            "--param"),
    # validate options (refused before anything runs)
    "validate passages 0": Case(("validate", "-o", "out", "--passages", "0"), "error",
                                "--passages"),
    "validate passages -3": Case(("validate", "-o", "out", "--passages", "-3"), "error",
                                 "--passages"),
    "validate discrete passages 0": Case(("validate", "-o", "out", "--discrete-passages", "0"),
                                         "error", "--discrete-passages"),
    "validate workers 0": Case(("validate", "-o", "out", "--workers", "0"), "error",
                               "--workers"),
    "validate speeds -10": Case(("validate", "-o", "out", "--study", "linearity", "--speeds",
                                 "-10"), "error", "--speeds"),
    "validate scales 0": Case(("validate", "-o", "out", "--study", "linearity", "--scales", "0"),
                              "error", "--scales"),
    "validate -o is a file": Case(("validate", "-o", "afile"), "error", "-o afile"),
    # simulate options
    "simulate seed -1": Case(("simulate", "-o", "out", "--seed", "-1", "--no-progress"), "error",
                             "--seed"),
    "simulate defect unknown": Case(("simulate", "-o", "out", "--defect", "crack:length=1",
                                     "--no-progress"), "error", "--defect"),
    "simulate defect negative": Case(("simulate", "-o", "out", "--defect",
                                      "wheel_flat:length=-0.05", "--no-progress"), "error",
                                     "length"),
    # ground section
    "ground distances negative": Case(("ground", "-o", "out", "--set", "ground.distances=[-8]"),
                                      "error", "ground.distances"),
    "ground poisson 0.5": Case(("ground", "-o", "out", "--set", "ground.poisson_ratio=0.5"),
                               "error", "ground.poisson_ratio"),
    "ground density 0": Case(("ground", "-o", "out", "--set", "ground.density=0"), "error",
                             "ground.density"),
    "ground cs negative": Case(("ground", "-o", "out", "--set", "ground.shear_wave_speed=-180"),
                               "error", "ground.shear_wave_speed"),
})
_GF = ("ground-frf", "near.npy", "far.npy", "--distances", "8", "24", "--fs", "500", "-o", "out",
       "--no-figures")
CASES.update({
    "ground-frf same file twice": Case(("ground-frf", "near.npy", "near.npy", "--distances", "8",
                                        "24", "--fs", "500", "-o", "out"), "error", "identical"),
    "ground-frf missing record": Case(("ground-frf", "nope.csv", "far.npy", "--distances", "8",
                                       "24", "-o", "out"), "error", "nope.csv"),
    "ground-frf 3-column npy": Case(("ground-frf", "three.npy", "far.npy", "--distances", "8",
                                     "24", "-o", "out"), "error", "choose the signal"),
    "ground-frf scale nan": Case(_GF + ("--scale", "nan"), "error", "--scale"),
    "ground-frf wav with --fs": Case(("ground-frf", "a.wav", "a.wav", "--distances", "8", "24",
                                      "--fs", "400", "-o", "out"), "error", "WAV header"),
    "ground-frf coherence 0": Case(_GF + ("--coherence-min", "0"), "error", "coherence"),
    "ground-frf fmin >= fmax": Case(_GF + ("--fmin", "50", "--fmax", "20"), "error", "fmin"),
    "ground-frf fmax > Nyquist": Case(_GF + ("--fmax", "400"), "error", "fmax"),
    "ground-frf n < 0": Case(_GF + ("--n", "-0.5"), "error", "n"),
    "ground-frf density < 0": Case(_GF + ("--density", "-1"), "error", "density"),
    "ground-frf poisson 0.5": Case(_GF + ("--poisson", "0.5"), "error", "oisson"),
})


def _prepare(folder: Path) -> None:
    """Files the cases refer to: a plain file, broken TOML files, records."""
    import numpy as np
    from scipy.io import wavfile

    x = np.random.default_rng(1).standard_normal((4000, 3))
    np.save(folder / "near.npy", x[:, 0])
    np.save(folder / "far.npy", 0.3 * x[:, 1])
    np.save(folder / "three.npy", x)
    wavfile.write(folder / "a.wav", 500, (1000 * x[:, 0]).astype(np.int16))
    (folder / "afile").write_text("not a folder\n")
    (folder / "binary.toml").write_bytes(bytes(range(256)) * 4)
    (folder / "empty.toml").write_text("")
    (folder / "bad.toml").write_text("[track\nrail = 1\n")


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input(name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                   capsys: pytest.CaptureFixture[str]) -> None:
    case = CASES[name]
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    _prepare(tmp_path)
    before = {p for p in tmp_path.rglob("*")}
    try:
        rc = main(list(case.argv))
    except SystemExit as exc:  # argparse refusing an option: exit 2 with usage + one error line
        rc = int(exc.code or 0)
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    if case.expect == "error":
        assert rc == 2, f"exit {rc}, stderr: {err[-500:]}"
        # argparse prints a usage block first; the cause is the last line
        assert not [ln for ln in lines if not ln.startswith(("usage:", " "))][1:], err
        assert case.needle in lines[-1], lines[-1]
        assert {p for p in tmp_path.rglob("*") if p.is_file()} <= before, "half-written output"
    elif case.expect == "warning":
        assert rc == 0, err[-500:]
        warnings = [ln for ln in lines if "warning" in ln]
        assert warnings and any(case.needle in w for w in warnings), err
    elif case.expect == "run":
        assert rc == 0, err[-500:]
    else:
        assert rc == 0, err[-500:]
        assert not [ln for ln in lines if "warning" in ln], err


def test_campaign_size() -> None:
    """The issue asks for at least 150 cases, each class of input represented."""
    assert len(CASES) >= 150
    kinds = {c.argv[0] for c in CASES.values()}
    assert kinds == {"frf", "sweep", "validate", "simulate", "ground", "ground-frf"}
    assert {c.expect for c in CASES.values()} == {"error", "warning", "ok", "run"}


def test_headerless_text_record_is_read_by_column_index(tmp_path: Path) -> None:
    """A plain column of numbers (.txt) is data, not a header row; its columns are numbered."""
    import numpy as np

    from frequency.ground.measurements import read_record

    x = np.random.default_rng(2).standard_normal((300, 2))
    np.savetxt(tmp_path / "rec.txt", x, delimiter=",")
    rec = read_record(tmp_path / "rec.txt", fs=100.0, column=1)
    assert rec.data.size == 300 and np.allclose(rec.data, x[:, 1])
    assert read_record(tmp_path / "rec.txt", fs=100.0).data[0] == pytest.approx(x[0, 0])
