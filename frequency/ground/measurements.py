"""Reading measured vibration records (CSV, WAV, NumPy .npy) with clear one-line errors.

* **CSV** (``.csv``, ``.txt``): a header row; a ``time`` column [s] gives the sampling rate (it
  must be uniformly spaced and increasing), otherwise ``fs`` must be given. The signal column is
  ``column`` or the first column that is not ``time``. A file whose first row is numbers has no
  header: its columns are numbered from 0 and ``fs`` must be given.
* **WAV**: rate from the file; integer samples are scaled to [-1, 1) then multiplied by
  ``scale`` (the calibration, e.g. (m/s^2) per full scale); the channel is ``column`` (index).
* **.npy**: a 1-D array (``fs`` required), a 2-D array [time, signal], or [time, signals...] with
  the signal chosen by ``column`` (index, 1 = the first signal).

Every problem raises :class:`RecordError` (a ``ValueError``) naming the file.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["Record", "RecordError", "read_record", "check_pair", "resolve_record_path",
           "SAMPLE_RECORDS"]

#: the bundled sample records (package data of ``railmbs_scenarios``, synthesised by
#: ``scenarios/make_ground_records.py`` from the half-space model; true soil in their header)
SAMPLE_RECORDS = ("ground_near_8m.csv", "ground_far_24m.csv")


class RecordError(ValueError):
    """A record cannot be read or used (one-line cause naming the file)."""


@dataclass(frozen=True)
class Record:
    """A uniformly sampled signal.

    Attributes
    ----------
    data : ndarray, shape (n,)
        Samples [unit of the record, e.g. m/s^2].
    fs : float
        Sampling rate [Hz].
    name : str
        Source (file name and column).
    """

    data: np.ndarray
    fs: float
    name: str = "record"

    @property
    def duration(self) -> float:
        """Record length n / fs [s]."""
        return self.data.size / self.fs


def resolve_record_path(path: str | Path) -> Path:
    """The file a record argument names: the path itself, or a bundled sample record.

    A name of :data:`SAMPLE_RECORDS` that is not a file in the current folder is read from the
    installed package data, so ``railmbs ground-frf ground_near_8m.csv ground_far_24m.csv``
    runs from any directory.
    """
    p = Path(path)
    if not p.exists() and p.name == str(path) and p.name in SAMPLE_RECORDS:
        from frequency.scenario import bundled_dir

        return bundled_dir() / p.name
    return p


def _rate_from_time(t: np.ndarray, where: str) -> float:
    if t.size < 2 or np.any(~np.isfinite(t)):
        raise RecordError(f"{where}: time column must be finite with >= 2 samples")
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise RecordError(f"{where}: time column is not strictly increasing")
    mean = (t[-1] - t[0]) / (t.size - 1)
    if np.max(np.abs(dt - mean)) > 1e-3 * mean:
        raise RecordError(f"{where}: time column is not uniformly sampled "
                          f"(steps {dt.min():.6g} .. {dt.max():.6g} s)")
    return float(1.0 / mean)


def _merge_rate(fs_file: float | None, fs: float | None, where: str,
                source: str = "time column") -> float:
    given = fs_file if fs_file is not None else fs
    if given is None:
        raise RecordError(f"{where}: no time column; give the sampling rate (fs [Hz])")
    if fs_file is not None and fs is not None and abs(fs_file - fs) > 1e-3 * fs:
        raise RecordError(f"{where}: the {source} gives {fs_file:.6g} Hz but fs = {fs:.6g} Hz "
                          "(leave fs out)")
    rate = float(given)
    if not (np.isfinite(rate) and rate > 0):
        raise RecordError(f"{where}: sampling rate must be > 0 [Hz], got {rate}")
    return rate


def _read_csv(p: Path, fs: float | None, column: str | int | None
              ) -> tuple[np.ndarray, float, str]:
    with p.open(newline="") as fh:
        rows = list(csv.reader(row for row in fh if row.strip() and not row.startswith("#")))
    if len(rows) < 2:
        raise RecordError(f"{p}: CSV needs a header row and data rows")
    header = [h.strip() for h in rows[0]]
    body = rows[1:]
    try:
        [float(h) for h in header]
    except ValueError:
        pass
    else:  # the first row is data: no header, columns by index
        header, body = [str(i) for i in range(len(header))], rows
    try:
        table = np.array([[float(v) for v in row] for row in body], dtype=float)
    except ValueError as exc:
        raise RecordError(f"{p}: non-numeric value in the data rows ({exc})") from None
    if table.ndim != 2 or table.shape[1] != len(header):
        raise RecordError(f"{p}: rows do not all have {len(header)} columns")
    lower = [h.lower() for h in header]
    t_idx = lower.index("time") if "time" in lower else None
    if column is None:
        cands = [i for i in range(len(header)) if i != t_idx]
        if not cands:
            raise RecordError(f"{p}: no signal column besides 'time'")
        idx = cands[0]
    elif isinstance(column, int):
        if not 0 <= column < len(header):
            raise RecordError(f"{p}: no column {column} (columns 0..{len(header) - 1})")
        idx = column
    elif column in header:
        idx = header.index(column)
    else:
        raise RecordError(f"{p}: no column {column!r} (columns: {', '.join(header)})")
    fs_file = _rate_from_time(table[:, t_idx], str(p)) if t_idx is not None else None
    return table[:, idx], _merge_rate(fs_file, fs, str(p)), f"{p.name}:{header[idx]}"


def _read_wav(p: Path, fs: float | None, column: str | int | None, scale: float
              ) -> tuple[np.ndarray, float, str]:
    from scipy.io import wavfile

    try:
        rate, data = wavfile.read(p)
    except (ValueError, OSError) as exc:
        raise RecordError(f"{p}: not a readable WAV file ({exc})") from None
    if np.issubdtype(data.dtype, np.integer):
        info = np.iinfo(data.dtype)
        data = (data.astype(float) - (info.max + info.min + 1) / 2) / (info.max + 1 - (
            info.max + info.min + 1) / 2)
    data = np.asarray(data, dtype=float)
    if data.ndim == 2:
        ch = 0 if column is None else int(column)
        if ch >= data.shape[1]:
            raise RecordError(f"{p}: channel {ch} requested, file has {data.shape[1]}")
        data = data[:, ch]
    return data * scale, _merge_rate(float(rate), fs, str(p), "WAV header"), p.name


def _read_npy(p: Path, fs: float | None, column: str | int | None
              ) -> tuple[np.ndarray, float, str]:
    try:
        arr = np.load(p, allow_pickle=False)
    except (ValueError, OSError) as exc:
        raise RecordError(f"{p}: not a readable .npy file ({exc})") from None
    arr = np.asarray(arr, dtype=float)
    if arr.ndim == 1:
        return arr, _merge_rate(None, fs, str(p)), p.name
    if arr.ndim == 2 and arr.shape[1] >= 2:
        if column is None and arr.shape[1] > 2:
            raise RecordError(f"{p}: {arr.shape[1]} columns [time, {arr.shape[1] - 1} signals]: "
                              f"choose the signal with column (1..{arr.shape[1] - 1})")
        idx = 1 if column is None else int(column)
        if not 1 <= idx < arr.shape[1]:
            raise RecordError(f"{p}: no signal column {idx} (1..{arr.shape[1] - 1}; 0 is time)")
        return arr[:, idx], _merge_rate(_rate_from_time(arr[:, 0], str(p)), fs, str(p)), p.name
    raise RecordError(f"{p}: expected a 1-D array or 2-D [time, signal...], got {arr.shape}")


def read_record(path: str | Path, fs: float | None = None, column: str | int | None = None,
                scale: float = 1.0) -> Record:
    """Read one record from a CSV, WAV or .npy file.

    Parameters
    ----------
    path : str or Path
        File; the suffix selects the reader (.csv/.txt, .wav, .npy).
    fs : float, optional
        Sampling rate [Hz]; required without a time column, checked against it otherwise.
    column : str or int, optional
        Signal column (CSV name or index; WAV channel; .npy column).
    scale : float
        Calibration factor applied to the samples [unit per file unit].

    Returns
    -------
    Record

    Raises
    ------
    RecordError
        Missing file, unknown format, bad time axis, rate conflict, NaN/inf or too few samples.
    """
    p = Path(path)
    if not p.is_file():
        raise RecordError(f"record file not found: {p}")
    if not (np.isfinite(scale) and scale != 0):
        raise RecordError(f"scale = {scale}: the calibration factor [unit per file unit] must be "
                          "finite and non-zero (--scale)")
    suffix = p.suffix.lower()
    if suffix in (".csv", ".txt"):
        data, rate, name = _read_csv(p, fs, column)
    elif suffix == ".wav":
        data, rate, name = _read_wav(p, fs, column, scale)
        scale = 1.0
    elif suffix == ".npy":
        data, rate, name = _read_npy(p, fs, column)
    else:
        raise RecordError(f"{p}: unknown record format {suffix!r} (use .csv, .wav or .npy)")
    data = np.asarray(data, dtype=float) * scale
    if data.size < 16:
        raise RecordError(f"{p}: only {data.size} samples")
    bad = ~np.isfinite(data)
    if np.any(bad):
        raise RecordError(f"{p}: {int(bad.sum())} NaN/inf samples (first at index "
                          f"{int(np.argmax(bad))}); clean or cut the record")
    return Record(data=data, fs=rate, name=name)


def check_pair(x: Record, y: Record) -> None:
    """Require two records to share sampling rate and length, and be finite.

    Raises
    ------
    RecordError
    """
    for rec in (x, y):
        if np.any(~np.isfinite(rec.data)):
            raise RecordError(f"{rec.name}: NaN/inf samples")
    if abs(x.fs - y.fs) > 1e-9 * x.fs:
        raise RecordError(f"records have different sampling rates: {x.name} {x.fs:.6g} Hz, "
                          f"{y.name} {y.fs:.6g} Hz (resample one of them)")
    if x.data.size != y.data.size:
        raise RecordError(f"records have different lengths: {x.name} {x.data.size}, "
                          f"{y.name} {y.data.size} samples (they must be simultaneous)")
