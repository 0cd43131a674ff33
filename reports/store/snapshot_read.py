"""Read a gas snapshot in any layout this suite meets: ours (old and new), SWIFT, GADGET-2.

:func:`read_snapshot` returns one dict whatever the layout:

* ``layout``: ``"hydroverify-swift-1"`` (ours, SWIFT's layout),
  ``"hydroverify-gadget"`` (ours before it: GADGET names, ``Header/Dimension``
  scalar, coordinates as given), ``"swift"`` (a SWIFT output) or
  ``"gadget"`` (GADGET-2 HDF5 or compatible);
* ``particles``: datasets under SWIFT's names (``Coordinates``,
  ``Velocities``, ``Masses``, ``SmoothingLengths``, ``Densities``,
  ``InternalEnergies``, ``Pressures``, ``Entropies``, ``ParticleIDs``, and any
  others as stored); older or GADGET names are mapped (``Density`` ->
  ``Densities``, ...); ``Masses`` comes from ``MassTable`` when the file
  has no per-particle masses. ``Coordinates`` and ``Velocities`` are in the
  problem's coordinates (``Header/Shift`` subtracted) with ``dim`` columns
  when the dimension is known, else all three;
* ``dim`` (int or None), ``time``, ``shift`` (3,), ``box`` (3,) or None,
  ``gamma`` (the file's adiabatic index, or None), ``header``,
  ``hydro_scheme``, ``code`` (attribute dicts, strings decoded), and
  ``scores``, ``config``, ``versions`` (our JSON dicts; ``{}`` for other
  codes).

Multi-file snapshots (``NumFilesPerSnapshot`` > 1, parts named
``<base>.<i>.hdf5``) are read whole from any of their parts. Cosmological
runs are refused (their coordinates and velocities need the scale factor).
A file that cannot be read gives a ``ValueError`` naming it and why.
"""

from __future__ import annotations

import json
import os
import re

import h5py
import numpy as np

from reports.store.swift_layout import LAYOUT_TAG

ALIASES = {
    "SmoothingLength": "SmoothingLengths", "Hsml": "SmoothingLengths",
    "Density": "Densities", "Rho": "Densities",
    "InternalEnergy": "InternalEnergies", "Pressure": "Pressures",
    "Entropy": "Entropies", "Mass": "Masses", "Velocity": "Velocities",
    "Coordinate": "Coordinates", "ParticleID": "ParticleIDs",
}
"""Dataset names of other layouts -> SWIFT's names."""
DICT_GROUPS = ("Scores", "Config", "Versions")
_PART = re.compile(r"\.(\d+)\.hdf5$")


def read_snapshot(path) -> dict:
    """Read one snapshot (module notes); ValueError naming the file if it cannot."""
    path = os.fspath(path)
    if os.path.isdir(path):
        raise ValueError(f"snapshot {path!r} is a folder; give the HDF5 file")
    if not os.path.isfile(path):
        raise ValueError(f"snapshot {path!r}: no such file")
    try:
        with h5py.File(path, "r") as f:
            head = _attrs(f, "Header")
            nfiles = int(_scalar(head.get("NumFilesPerSnapshot", 1)))
            parts = _parts(path, nfiles)
            first = _read_one(f, path)
        rest = []
        for part in parts:
            if os.path.abspath(part) == os.path.abspath(path):
                continue
            with h5py.File(part, "r") as g:
                rest.append(_read_one(g, part))
    except OSError as exc:
        raise ValueError(f"snapshot {path!r} is not a readable HDF5 file ({exc})") from None
    if rest:
        order = sorted([first, *rest], key=lambda s: s["this_file"])
        for name in first["particles"]:
            first["particles"][name] = np.concatenate([s["particles"][name] for s in order])
    first.pop("this_file")
    _to_problem_coordinates(first)
    return first


def _parts(path: str, nfiles: int) -> list[str]:
    if nfiles <= 1:
        return [path]
    if not _PART.search(path):
        raise ValueError(f"snapshot {path!r} is one of {nfiles} files, but its name does "
                         "not end in .<i>.hdf5, so its other parts cannot be found")
    parts = [_PART.sub(f".{i}.hdf5", path) for i in range(nfiles)]
    missing = [p for p in parts if not os.path.isfile(p)]
    if missing:
        raise ValueError(f"snapshot {path!r}: part(s) {', '.join(missing)} of {nfiles} "
                         "are missing")
    return parts


def _read_one(f, path: str) -> dict:
    if "Header" not in f:
        raise ValueError(f"snapshot {path!r} has no Header group: not a SWIFT, GADGET or "
                         "hydroverify snapshot")
    if "PartType0" not in f or "Coordinates" not in f["PartType0"]:
        raise ValueError(f"snapshot {path!r} has no gas particles (PartType0/Coordinates)")
    header = _attrs(f, "Header")
    code = _attrs(f, "Code") if "Code" in f else {}
    hydro = _attrs(f, "HydroScheme") if "HydroScheme" in f else {}
    if code.get("Layout") == LAYOUT_TAG:
        layout = LAYOUT_TAG
    elif "Policy" in f or header.get("Code") == "SWIFT":
        layout = "swift"
    elif {"Scores", "Config", "Versions"} <= set(f):
        layout = "hydroverify-gadget"
    else:
        layout = "gadget"
    _refuse_cosmological(f, header, path)
    particles = {}
    for name, dataset in f["PartType0"].items():
        if isinstance(dataset, h5py.Dataset):
            particles[ALIASES.get(name, name)] = dataset[()]
    n = particles["Coordinates"].shape[0]
    if "Masses" not in particles:
        table = np.atleast_1d(header.get("MassTable", [np.nan]))
        particles["Masses"] = np.full(n, float(table[0]))
    dim = _dimension(layout, header, hydro)
    gamma = hydro.get("Adiabatic index")
    dicts = {name.lower(): (json.loads(_json_text(f[name])) if name in f else {})
             for name in DICT_GROUPS}
    box = header.get("BoxSize")
    box = None if box is None else np.resize(np.asarray(box, dtype=float), 3)
    return {"layout": layout, "path": path, "particles": particles, "dim": dim,
            "time": float(_scalar(header.get("Time", np.nan))),
            "shift": np.resize(np.asarray(header.get("Shift", [0.0, 0.0, 0.0]),
                                          dtype=float), 3),
            "box": box, "gamma": None if gamma is None else float(_scalar(gamma)),
            "header": header, "hydro_scheme": hydro, "code": code,
            "this_file": int(_scalar(header.get("ThisFile", 0))), **dicts}


def _dimension(layout, header, hydro) -> int | None:
    if layout == LAYOUT_TAG or (layout == "swift" and "Dimension" in hydro):
        return int(_scalar(hydro["Dimension"]))
    if "Dimension" in header:
        return int(_scalar(header["Dimension"]))
    return None


def _refuse_cosmological(f, header, path) -> None:
    cosmo = _attrs(f, "Cosmology") if "Cosmology" in f else {}
    params = _attrs(f, "Parameters") if "Parameters" in f else {}
    flags = [cosmo.get("Cosmological run"), params.get("ComovingIntegrationOn")]
    comoving = any(v is not None and _truthy(v) for v in flags)
    if comoving or float(_scalar(header.get("Redshift", 0.0)) or 0.0) != 0.0:
        raise ValueError(f"snapshot {path!r} is from a cosmological run (comoving "
                         "coordinates); hydroverify scores non-cosmological test problems")


def _to_problem_coordinates(snap: dict) -> None:
    parts = snap["particles"]
    dim = snap["dim"] or 3
    if snap["layout"] in (LAYOUT_TAG, "swift"):
        parts["Coordinates"] = parts["Coordinates"] - snap["shift"][: parts[
            "Coordinates"].shape[1]]
    for name in ("Coordinates", "Velocities"):
        if name in parts and parts[name].ndim == 2:
            parts[name] = parts[name][:, :dim]


def _attrs(f, name) -> dict:
    return {key: _plain(value) for key, value in f[name].attrs.items()}


def _plain(value):
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.generic):
        return value.item()
    return value


def _scalar(value):
    """A length-1 array (SWIFT) or a scalar (GADGET) as a Python scalar."""
    arr = np.asarray(value)
    if arr.size != 1:
        raise ValueError(f"expected one value, got {arr.size}")
    return arr.reshape(()).item()


def _truthy(value) -> bool:
    try:
        return bool(int(float(_scalar(value))))
    except (TypeError, ValueError):
        return False


def _json_text(group) -> str:
    value = group.attrs["json"] if "json" in group.attrs else group["json"][()]
    return value.decode() if isinstance(value, bytes) else str(value)


def is_ours(snap: dict) -> bool:
    """Whether hydroverify wrote the snapshot (either of its layouts)."""
    return snap["layout"] in (LAYOUT_TAG, "hydroverify-gadget")


def problem_name(snap: dict) -> str | None:
    """The problem recorded in our metadata, or None."""
    name = snap.get("config", {}).get("problem")
    return name if isinstance(name, str) else None


__all__ = ["read_snapshot", "is_ours", "problem_name", "ALIASES"]
