"""myodyn from Python: motion capture + force plates -> joint torques, reactions, muscle forces.

The analysis is the Rust library ``myodyn_analysis`` (the same code the ``myodyn`` command
line runs); this package binds it.  Entry points:

* :func:`run` -- run a study (a study file or a dict of the same schema), optionally on an
  in-memory :class:`Trial`; returns :class:`Results`.
* :func:`read_c3d`, :func:`read_trc`, :func:`read_sto` -- read motion-capture files into numpy.
* :func:`batch` -- one template study over the trials of a manifest, in parallel, each trial
  isolated (``myodyn batch``); :func:`merge` combines the shards of a cluster run.
* :class:`MyodynError` (an ``Exception``) carries the library's message; warnings of a run are
  issued as :class:`MyodynWarning` through :mod:`warnings`.

SI units and radians throughout, except where a function says it keeps the file's units
(:func:`read_c3d` keeps ``POINT:UNITS``, as ezc3d does).
"""

from __future__ import annotations

import json
import os
import warnings as _warnings
from pathlib import Path

import numpy as np

from . import _myodyn
from ._myodyn import MyodynError, MyodynWarning

__version__ = _myodyn.__version__

__all__ = [
    "run",
    "Results",
    "Trial",
    "read_c3d",
    "read_trc",
    "read_sto",
    "batch",
    "merge",
    "MyodynError",
    "MyodynWarning",
    "__version__",
]

_LENGTH_TO_M = {"mm": 1e-3, "millimeter": 1e-3, "millimeters": 1e-3, "cm": 1e-2, "centimeter": 1e-2,
                "centimeters": 1e-2, "m": 1.0, "meter": 1.0, "meters": 1.0, "metre": 1.0, "metres": 1.0}


def read_c3d(path):
    """Read a C3D file (Intel, DEC or MIPS; integer or float data).

    Returns a dict:

    * ``points``: float64 array, frames x markers x 3, in the file's ``POINT:UNITS``
      (``point_units``), NaN where a point is invalid (residual < 0);
    * ``residuals``: frames x markers (-1 where invalid);
    * ``labels``, ``descriptions``, ``point_rate`` (Hz), ``point_units``, ``first_frame``;
    * ``analogs``: analog samples x channels, ``(raw - OFFSET) * SCALE * GEN_SCALE`` as ezc3d;
      ``analog_labels``, ``analog_units``, ``analog_rate`` (Hz);
    * ``platforms``: one dict per FORCE_PLATFORM entry with ``force`` (N), ``moment`` (about
      the centre of the working surface, N x point unit, e.g. N*mm), ``cop`` (point unit),
      ``free_moment`` (about the CoP, N x point unit), each analog samples x 3 in the lab
      frame -- the values of ``ezc3d.c3d(path, extract_forceplat_data=True)`` (its ``force``,
      ``moment``, ``center_of_pressure``, ``Tz``, transposed) -- plus ``type``, ``corners``
      (4 x 3), ``origin``, ``channels`` (1-based), ``cal_matrix`` (type 4), ``unit_force``,
      ``unit_moment``, ``unit_position``.  Where Fz = 0 the CoP is NaN;
    * ``events``: list of ``(time_s, context, label)``;
    * ``parameters``: ``{group: {name: value}}`` (strings as a list of str, numbers as a
      scalar or a flat list);
    * ``warnings``: what the reader had to assume or skip.

    Raises :class:`MyodynError` naming the file and what is wrong.
    """
    return _myodyn.read_c3d(os.fspath(path))


def read_trc(path):
    """Read a TRC marker file.

    Returns a dict: ``points`` (frames x markers x 3, **metres**, NaN where missing),
    ``labels``, ``time`` (s), ``frame_numbers``, ``rate`` (Hz), ``units`` (``"m"``) and
    ``file_units`` (the unit written in the file).
    """
    return _myodyn.read_trc(os.fspath(path))


def read_sto(path):
    """Read an OpenSim .sto/.mot file: a dict of column -> 1-D float64 array, ``time`` first.

    Values are as written in the file (no degree conversion).
    """
    return _myodyn.read_sto(os.fspath(path))


class Trial:
    """An in-memory trial that replaces the files a study names.

    Parameters
    ----------
    markers : array, frames x markers x 3, optional
        Marker positions in ``units``, lab frame (NaN where missing).
    labels : list of str
        Marker labels (one per marker), as the study's ``[markers]`` section names them.
    rate : float
        Marker sampling rate, Hz (frame i is at time i / rate).
    units : str
        Length unit of ``markers``: ``"mm"`` (default), ``"cm"`` or ``"m"``.
    grf : dict, optional
        ``{name: {"time": (n,), "force": (n, 3), "cop": (n, 3), "free_moment": (n, 3)}}``
        per foot or plate, N, m, N*m, lab frame, all sampled at the same times.  For
        ``builtin = "leg3"`` one entry (it acts on the study's ``[forces] segment``; its
        columns take the study's ``prefix``; ``free_moment`` is used about the plane's normal).
        For OpenSim models ``name`` is the column prefix the ExternalLoads file names
        (``force_identifier``, e.g. ``"ground_force"`` -> ``ground_force_vx`` ...,
        ``ground_force_px`` ..., and ``ground_torque_x`` ...).
    time : 1-D array, optional
        Time of each marker frame, s (strictly increasing); default frame i at i / rate.
    coordinates : dict, optional
        ``{column: 1-D array}`` as in an OpenSim .mot, ``time`` included, SI (radians, m).
        OpenSim models only.

    Supported: ``builtin = "leg3"`` (markers + grf) and OpenSim models (coordinates or
    markers, + grf).  Other models raise :class:`MyodynError`.
    """

    def __init__(self, markers=None, labels=None, rate=None, units="mm", grf=None, coordinates=None, time=None):
        self.markers = None
        self.time = None
        self.labels = None
        self.rate = None
        self.units = units
        self.grf = None
        self.coordinates = None
        if markers is not None:
            m = np.ascontiguousarray(markers, dtype=np.float64)
            if m.ndim != 3 or m.shape[2] != 3:
                raise MyodynError(f"Trial markers: expected an array of frames x markers x 3, got shape {m.shape}")
            if labels is None or len(labels) != m.shape[1]:
                raise MyodynError(f"Trial labels: expected {m.shape[1]} marker labels (one per marker of markers), got "
                                  f"{'none' if labels is None else len(labels)}")
            if rate is None or not np.isfinite(rate) or rate <= 0:
                raise MyodynError(f"Trial rate: expected the marker sampling rate in Hz (> 0), got {rate!r}")
            if str(units).lower() not in _LENGTH_TO_M:
                raise MyodynError(f"Trial units: expected 'mm', 'cm' or 'm', got {units!r}")
            if np.isinf(m).any():
                f, k, _ = np.argwhere(np.isinf(m))[0]
                raise MyodynError(f"Trial markers: marker '{labels[k]}' is infinite at frame {f} (use NaN for a missing sample)")
            self.markers, self.labels, self.rate = m, [str(x) for x in labels], float(rate)
            if time is not None:
                t = np.ascontiguousarray(time, dtype=np.float64)
                if t.shape != (m.shape[0],):
                    raise MyodynError(f"Trial time: expected {m.shape[0]} values (one per marker frame), got shape {t.shape}")
                if not np.isfinite(t).all() or (np.diff(t) <= 0).any():
                    raise MyodynError("Trial time: expected finite, strictly increasing times (s)")
                self.time = t
        elif time is not None:
            raise MyodynError("Trial time: the times of marker frames need markers")
        if grf is not None:
            if not isinstance(grf, dict) or not grf:
                raise MyodynError("Trial grf: expected a dict {name: {'time', 'force', 'cop', 'free_moment'}}")
            self.grf = {}
            for name, g in grf.items():
                if not isinstance(g, dict):
                    raise MyodynError(f"Trial grf['{name}']: expected a dict with 'time', 'force', 'cop', 'free_moment'")
                unknown = set(g) - {"time", "force", "cop", "free_moment"}
                if unknown:
                    raise MyodynError(f"Trial grf['{name}']: unknown keys {sorted(unknown)}; expected 'time', 'force', 'cop', 'free_moment'")
                if "time" not in g:
                    raise MyodynError(f"Trial grf['{name}']: 'time' (s) is missing")
                t = np.ascontiguousarray(g["time"], dtype=np.float64)
                if t.ndim != 1 or len(t) < 2:
                    raise MyodynError(f"Trial grf['{name}'] time: expected a 1-D array of at least 2 samples, got shape {t.shape}")
                out = {"time": t}
                for key in ("force", "cop", "free_moment"):
                    if key not in g or g[key] is None:
                        if key == "free_moment":
                            continue
                        raise MyodynError(f"Trial grf['{name}']: '{key}' is missing")
                    a = np.ascontiguousarray(g[key], dtype=np.float64)
                    if a.shape != (len(t), 3):
                        raise MyodynError(f"Trial grf['{name}'] {key}: expected shape ({len(t)}, 3) (samples x 3), got {a.shape}")
                    out[key] = a
                self.grf[str(name)] = out
        if coordinates is not None:
            if "time" not in coordinates:
                raise MyodynError("Trial coordinates: the 'time' column (s) is missing")
            cols = {}
            n = None
            for k, v in coordinates.items():
                a = np.ascontiguousarray(v, dtype=np.float64)
                if a.ndim != 1:
                    raise MyodynError(f"Trial coordinates['{k}']: expected a 1-D array, got shape {a.shape}")
                if n is not None and len(a) != n:
                    raise MyodynError(f"Trial coordinates['{k}']: {len(a)} values, the other columns have {n}")
                n = len(a)
                cols[str(k)] = a
            self.coordinates = cols
        if self.markers is None and self.grf is None and self.coordinates is None:
            raise MyodynError("Trial: give markers (with labels and rate), coordinates, and/or grf")

    def _to_native(self):
        d = {}
        if self.markers is not None:
            d.update(markers=self.markers, labels=self.labels, rate=self.rate, scale=_LENGTH_TO_M[str(self.units).lower()], time=self.time)
        if self.grf is not None:
            d["grf"] = self.grf
        if self.coordinates is not None:
            d["coordinates"] = self.coordinates
        return d

    def __repr__(self):
        parts = []
        if self.markers is not None:
            parts.append(f"{self.markers.shape[1]} markers x {self.markers.shape[0]} frames at {self.rate} Hz ({self.units})")
        if self.grf is not None:
            parts.append(f"grf {list(self.grf)}")
        if self.coordinates is not None:
            parts.append(f"{len(self.coordinates) - 1} coordinates")
        return f"Trial({', '.join(parts)})"


class Results:
    """The outputs of one run, in memory.

    Attributes
    ----------
    tables : dict
        Table name (the CSV file's stem, e.g. ``"joint_moments"``) -> dict of column -> 1-D
        numpy array (``time`` included; text columns, e.g. ``muscle_status``'s ``status``, as
        lists of str).
    summary : dict
        ``summary.json``.
    warnings : list of str
        The run's warnings (also issued as :class:`MyodynWarning`).
    frame_status : dict or None
        The per-frame status table (``muscle_status.csv``) when the run has one, else None.
    files : dict
        File name -> bytes, every file the run wrote (the CLI's files, byte for byte).
    report : str
        The lines the command line prints.
    family : str
        The model family (``leg3``, ``body12``, ``body44``, ``body44_legs``, ``osim``).
    out : pathlib.Path or None
        Where the files were written when ``out=`` was given.
    """

    def __init__(self, raw, out=None):
        self.files = raw["files"]
        self.tables = raw["tables"]
        self.warnings = list(raw["warnings"])
        self.report = raw["report"]
        self.family = raw["family"]
        self.out = None if out is None else Path(out)
        self.summary = json.loads(self.files["summary.json"]) if "summary.json" in self.files else {}
        self.frame_status = self.tables.get("muscle_status")

    def table(self, name):
        """The table ``name`` as a pandas DataFrame (pandas must be installed)."""
        if name not in self.tables:
            raise MyodynError(f"no table '{name}' in this run; its tables are: {', '.join(self.tables)}")
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise MyodynError("Results.table needs pandas (pip install pandas); Results.tables has the same data as numpy arrays") from e
        return pd.DataFrame(self.tables[name])

    def write(self, dir):
        """Write every file of the run into ``dir`` (created if needed), byte for byte as the CLI writes them.

        Returns the list of paths written.
        """
        d = Path(dir)
        d.mkdir(parents=True, exist_ok=True)
        written = []
        for name, data in self.files.items():
            p = d / name
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(data)
            written.append(p)
        return written

    def __repr__(self):
        return f"<myodyn.Results {self.family}: {len(self.tables)} tables ({', '.join(self.tables)}), {len(self.warnings)} warnings>"


def run(study, out=None, trial=None):
    """Run a study, as ``myodyn run STUDY --out OUT`` does.

    Parameters
    ----------
    study : str, os.PathLike or dict
        A study file (TOML; relative paths in it are relative to its folder), or a dict of the
        same schema (relative paths relative to the current directory).
    out : str or os.PathLike, optional
        Also write the files there (all or nothing, as the CLI); by default the run goes to a
        private temporary folder that is removed afterwards.
    trial : Trial, optional
        An in-memory trial replacing the files the study names (leg3 and OpenSim models).

    Returns
    -------
    Results

    Raises :class:`MyodynError` with the library's message; the GIL is released while the
    analysis runs.
    """
    if trial is not None and not isinstance(trial, Trial):
        raise MyodynError(f"run: trial must be a myodyn.Trial, got {type(trial).__name__}")
    native = None if trial is None else trial._to_native()
    outp = None if out is None else os.fspath(out)
    if isinstance(study, dict):
        try:
            text = json.dumps(study, default=_json_default, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise MyodynError(f"study dict: {e}") from e
        raw = _myodyn._run(None, text, outp, native)
    elif isinstance(study, (str, os.PathLike)):
        raw = _myodyn._run(os.fspath(study), None, outp, native)
    else:
        raise MyodynError(f"run: study must be a path to a study file or a dict, got {type(study).__name__}")
    res = Results(raw, out)
    for w in res.warnings:
        _warnings.warn(w, MyodynWarning, stacklevel=2)
    return res


def _json_default(o):
    if isinstance(o, os.PathLike):
        return os.fspath(o)
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"a value of type {type(o).__name__} cannot be part of a study")


def batch(manifest, out, jobs=None, shard=None, *, max_failed_frames=0.5, timeout_s=None,
          retry_failed=False):
    """Run a batch, as ``myodyn batch MANIFEST --out OUT`` does (see docs/BATCH.md).

    Parameters
    ----------
    manifest : str, os.PathLike or dict
        A manifest file (TOML: ``template`` and ``[[trial]]`` entries; relative paths in it are
        relative to its folder), or a dict of the same schema (relative paths relative to the
        current directory).
    out : str or os.PathLike
        The batch folder: ``trials/<id>/``, ``dataset/`` (CSV and Parquet),
        ``batch_report.json``, ``shards/``.
    jobs : int, optional
        Threads running trials; default all cores.
    shard : str or (int, int), optional
        ``"I/N"`` or ``(I, N)``: run the I-th (0-based) of N parts, trial k in part k mod N.
        Default: from ``SLURM_ARRAY_TASK_ID``/``SLURM_ARRAY_TASK_COUNT`` or
        ``JOB_COMPLETION_INDEX``/``MYODYN_SHARDS`` when set, else the whole manifest.
    max_failed_frames : float
        A trial whose static optimization fails in more than this fraction of its frames
        fails (default 0.5).
    timeout_s : float, optional
        Per-trial time limit, s.
    retry_failed : bool
        Re-run trials that failed before with the same inputs (finished trials with the same
        inputs are always reused).

    Returns
    -------
    dict
        The batch report (``batch_report.json``: ``trials``, ``succeeded``, ``failed`` as a
        list of ``{id, error}``, ``warnings`` per trial, ``elapsed_s``, ``myodyn_version``,
        ``manifest_hash``, ...).  With a shard of several parts, that shard's report
        (``shards/<I>-of-<N>.json``); :func:`merge` then gives the batch report.

    A failed trial does not raise: it is in ``failed`` and issued as a :class:`MyodynWarning`.
    Raises :class:`MyodynError` when the batch as a whole cannot run (unreadable manifest,
    bad arguments).  The GIL is released while the trials run.
    """
    outp = os.fspath(out)
    if shard is not None and not isinstance(shard, str):
        try:
            i, n = shard
            shard = f"{int(i)}/{int(n)}"
        except (TypeError, ValueError) as e:
            raise MyodynError(f"batch: shard must be 'I/N' or (I, N), got {shard!r}") from e
    if jobs is not None:
        if isinstance(jobs, bool) or not isinstance(jobs, (int, np.integer)) or jobs < 1:
            raise MyodynError(f"batch: jobs must be a whole number >= 1 (or None for all cores), got {jobs!r}")
        jobs = int(jobs)
    kw = dict(jobs=jobs, shard=shard, max_failed_frames=float(max_failed_frames),
              timeout_s=None if timeout_s is None else float(timeout_s), retry_failed=bool(retry_failed))
    if isinstance(manifest, dict):
        text = _toml_text(manifest)
        report, failed = _myodyn._batch(outp, None, text, **kw)
    elif isinstance(manifest, (str, os.PathLike)):
        report, failed = _myodyn._batch(outp, os.fspath(manifest), None, **kw)
    else:
        raise MyodynError(f"batch: manifest must be a path to a manifest file or a dict, got {type(manifest).__name__}")
    for tid, err in failed:
        _warnings.warn(f"trial {tid} failed: {err}", MyodynWarning, stacklevel=2)
    return json.loads(report)


def merge(out):
    """Combine the shard reports of ``out/shards/`` into ``out/dataset/`` and
    ``out/batch_report.json`` (``myodyn batch --merge OUT``); returns the batch report."""
    return json.loads(_myodyn._merge(os.fspath(out)))


def _toml_text(d):
    """A manifest dict as TOML text (the library parses the same text a file would hold)."""
    def key(k):
        k = str(k)
        return k if k.replace("_", "").replace("-", "").isalnum() else json.dumps(k)

    def value(v):
        v = _json_default(v) if isinstance(v, (os.PathLike, np.generic, np.ndarray)) else v
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            if isinstance(v, float) and not np.isfinite(v):
                raise MyodynError(f"batch: manifest dict: {v} is not a TOML value")
            return repr(v)
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{" + ", ".join(f"{key(k)} = {value(x)}" for k, x in v.items()) + "}"
        raise MyodynError(f"batch: manifest dict: a value of type {type(v).__name__} cannot be part of a manifest")

    lines = []
    trials = d.get("trial", d.get("trials", []))
    for k, v in d.items():
        if k in ("trial", "trials"):
            continue
        lines.append(f"{key(k)} = {value(v)}")
    for t in trials:
        lines.append("[[trial]]")
        for k, v in t.items():
            lines.append(f"{key(k)} = {value(v)}")
    return "\n".join(lines) + "\n"
