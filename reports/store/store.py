"""The results store: one small HDF5 file per finished case, written atomically.

Design (why it survives SIGKILL)
--------------------------------
A store is a folder. Each finished case is the file ``cases/<key>.h5`` holding
one group ``/<key>``; ``key`` is a hash of the case's full configuration and
the code version (:func:`case_key`). A case file is written through
:func:`reports.store.atomic.atomic_h5`: a temporary name in the same folder,
flushed and fsync'ed, then renamed over its final name with ``os.replace``
(atomic on POSIX), and the folder is fsync'ed. A kill
at any moment therefore leaves either the complete file or none (plus, at
worst, a stray ``*.tmp`` that is ignored and cleaned up). The folder listing
is the index, so there is no second file that could disagree with it. One
shared HDF5 file written in place would not give this: HDF5 has no journal,
and a kill during a write can corrupt the whole file and every case in it.
:meth:`ResultStore.consolidate` writes all cases into one HDF5 file (one group
per case) for users, through the same writer.

What is stored and how it is read
---------------------------------
Per case: ``config`` (the case configuration), ``record`` (status, errors,
timings, ...), ``provenance`` (code version, versions of the packages,
machine, git commit), each as a JSON string attribute, and numeric arrays
(final-state profiles) as datasets in ``arrays/``. Reading parses JSON with
``json.loads`` and accepts only numeric datasets: nothing is unpickled or
evaluated. A file that cannot be read raises :class:`StoreError` (a
``ValueError``) naming the file; :meth:`ResultStore.load_all` collects such
files apart and still returns every good case.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import tempfile
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from reports import HydroverifyWarning
from reports.store.atomic import atomic_h5

FORMAT = "hydroverify-case-1"
CASE_SUFFIX = ".h5"
_KEY_CHARS = frozenset("0123456789abcdef")


class StoreError(ValueError):
    """A store file is corrupt, truncated or not a hydroverify case file."""


def _canonical(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=_json_default,
                      allow_nan=True)


def _json_default(obj):
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return float(obj)
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (set, frozenset)):
        return sorted(obj)
    raise TypeError(f"not JSON-serialisable: {type(obj).__name__}")


def case_key(config: dict, code_version: str) -> str:
    """The 24-hex-digit key of a case: sha256 of its canonical config and code version."""
    text = _canonical({"config": config, "code_version": code_version})
    return hashlib.sha256(text.encode()).hexdigest()[:24]


@dataclass
class CaseRecord:
    """One stored case."""

    key: str
    config: dict
    record: dict
    provenance: dict
    arrays: dict = field(default_factory=dict)


class ResultStore:
    """A folder of per-case HDF5 files (see module notes).

    Parameters
    ----------
    root : path
        The store folder (created if missing).
    writable : bool
        Check up front that new cases can be written (a read-only store is
        refused with :class:`StoreError`, before any case runs).
    """

    def __init__(self, root, writable: bool = True):
        self.root = Path(root)
        self.cases_dir = self.root / "cases"
        if self.root.exists() and not self.root.is_dir():
            raise StoreError(f"store {str(self.root)!r} is a file, not a folder")
        try:
            self.cases_dir.mkdir(parents=True, exist_ok=True)
            if writable:
                fd, probe = tempfile.mkstemp(prefix=".probe-", suffix=".tmp",
                                             dir=self.cases_dir)
                os.close(fd)
                os.unlink(probe)
        except OSError as exc:
            raise StoreError(f"store {str(self.root)!r} is not writable "
                             f"({exc.strerror or exc}); choose another --out") from None
        for stray in self.cases_dir.glob("*.tmp"):  # left by a killed writer
            try:
                stray.unlink()
            except OSError:
                pass
        self.strays: list[Path] = []

    def path(self, key: str) -> Path:
        if not (isinstance(key, str) and key and set(key) <= _KEY_CHARS):
            raise ValueError(f"invalid case key {key!r}: expected lowercase hex digits")
        return self.cases_dir / f"{key}{CASE_SUFFIX}"

    def keys(self) -> list[str]:
        """Keys of every case file present (readable or not), sorted.

        Anything else in ``cases/`` (a file or folder whose name is not
        ``<hex key>.h5``) is skipped, with one warning per new stray
        (:class:`reports.HydroverifyWarning`), and listed in ``strays``.
        """
        keys = []
        for p in self.cases_dir.iterdir():
            name = p.name
            key = name[: -len(CASE_SUFFIX)] if name.endswith(CASE_SUFFIX) else ""
            if key and set(key) <= _KEY_CHARS and p.is_file():
                keys.append(key)
            elif not (name.startswith(".") and name.endswith(".tmp")) and p not in self.strays:
                self.strays.append(p)
                warnings.warn(f"skipping {p}: not a case file of this store (expected "
                              f"<hex key>{CASE_SUFFIX})", HydroverifyWarning, stacklevel=2)
        return sorted(keys)

    def has(self, key: str) -> bool:
        """Whether a complete, readable case file exists for ``key``."""
        if not self.path(key).exists():
            return False
        try:
            self.get(key)
        except StoreError:
            return False
        return True

    def put(self, key: str, config: dict, record: dict, provenance: dict,
            arrays: dict | None = None) -> Path:
        """Write one case atomically (``atomic.atomic_h5``)."""
        final = self.path(key)
        arrays = {name: np.asarray(values) for name, values in (arrays or {}).items()}
        for name, values in arrays.items():
            if values.dtype.kind not in "fiub":
                raise ValueError(f"array {name!r} has dtype {values.dtype}; only "
                                 "numeric arrays are stored")
        with atomic_h5(final) as fh:
            _write_case(fh, CaseRecord(key, config, record, provenance, arrays))
        return final

    def get(self, key: str) -> CaseRecord:
        """Read one case; :class:`StoreError` if the file is unreadable."""
        return read_case_file(self.path(key), key)

    def load_all(self) -> tuple[list[CaseRecord], list[tuple[str, str]]]:
        """Every readable case, and ``(file, reason)`` for every unreadable one."""
        good, bad = [], []
        for key in self.keys():
            try:
                good.append(self.get(key))
            except StoreError as exc:
                bad.append((str(self.path(key)), str(exc)))
        return good, bad

    def consolidate(self, path, keys=None) -> Path:
        """Write the given (default: all readable) cases into one HDF5 file."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        cases, _ = self.load_all()
        if keys is not None:
            wanted = set(keys)
            cases = [c for c in cases if c.key in wanted]
        with atomic_h5(path) as fh:
            fh.attrs["format"] = "hydroverify-results-1"
            for case in cases:
                _write_case(fh, case)
        return path


def _write_case(fh, case: CaseRecord) -> None:
    """One case as the group ``/<key>`` (JSON attributes, numeric ``arrays/``)."""
    grp = fh.create_group(case.key)
    grp.attrs["format"] = FORMAT
    grp.attrs["config"] = _canonical(case.config)
    grp.attrs["record"] = _canonical(case.record)
    grp.attrs["provenance"] = _canonical(case.provenance)
    arr = grp.create_group("arrays")
    for name, values in case.arrays.items():
        arr.create_dataset(name, data=values)


def _json_attr(grp, name: str, where: str) -> dict:
    if name not in grp.attrs:
        raise StoreError(f"{where}: attribute {name!r} is missing")
    raw = grp.attrs[name]
    if isinstance(raw, bytes):
        raw = raw.decode("utf-8")
    if not isinstance(raw, str):
        raise StoreError(f"{where}: attribute {name!r} is not a JSON string")
    try:
        value = json.loads(raw)
    except json.JSONDecodeError as exc:
        raise StoreError(f"{where}: attribute {name!r} is not valid JSON ({exc})") from None
    if not isinstance(value, dict):
        raise StoreError(f"{where}: attribute {name!r} is not a JSON object")
    return value


def read_case_file(path, key: str | None = None) -> CaseRecord:
    """Read a case file; :class:`StoreError` naming the file if it is unreadable."""
    path = Path(path)
    where = f"store file {path}"
    try:
        fh = h5py.File(path, "r")
    except (OSError, ValueError) as exc:
        raise StoreError(f"{where} is corrupt or truncated and cannot be opened ({exc}); "
                         "delete it to run that case again") from None
    try:
        with fh:
            names = list(fh.keys())
            if key is None:
                if len(names) != 1:
                    raise StoreError(f"{where}: expected one case group, found {names}")
                key = names[0]
            if key not in fh:
                raise StoreError(f"{where}: group {key!r} is missing (found {names})")
            grp = fh[key]
            fmt = grp.attrs.get("format")
            fmt = fmt.decode() if isinstance(fmt, bytes) else fmt
            if fmt != FORMAT:
                raise StoreError(f"{where}: format {fmt!r} is not {FORMAT!r}")
            config = _json_attr(grp, "config", where)
            record = _json_attr(grp, "record", where)
            provenance = _json_attr(grp, "provenance", where)
            arrays = {}
            for name, ds in grp.get("arrays", {}).items():
                if not isinstance(ds, h5py.Dataset) or ds.dtype.kind not in "fiub":
                    raise StoreError(f"{where}: array {name!r} is not numeric")
                arrays[name] = ds[()]
    except StoreError:
        raise
    except (OSError, KeyError, ValueError, RuntimeError) as exc:
        raise StoreError(f"{where} is corrupt or truncated ({type(exc).__name__}: {exc}); "
                         "delete it to run that case again") from None
    return CaseRecord(key, config, record, provenance, arrays)


def finite_or_none(x) -> float | None:
    """A float for JSON records: NaN/inf become None (JSON has no NaN)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None
