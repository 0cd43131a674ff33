"""HDF5 snapshots in SWIFT's layout, written atomically; read back in any layout.

Layout (``Code/Layout`` = ``hydroverify-swift-1``)
-------------------------------------------------
* ``PartType0/``: SWIFT's dataset names: ``Coordinates``, ``Velocities``
  (N, 3), ``Masses``, ``SmoothingLengths``, ``Densities``,
  ``InternalEnergies``, ``Pressures``, ``ParticleIDs`` (uint64, 0 .. N-1
  unless given), ``Entropies`` (the entropy function A, written by the
  formulations that evolve it: the evolved values, not a recomputation),
  plus any ``extra_datasets`` (first axis N; ``Boundary`` for runs). Every
  dataset carries SWIFT's unit attributes (``U_M exponent``, ...,
  ``a-scale exponent``, conversion factors) and a ``Description``.
* ``Coordinates`` lie in ``[0, BoxSize)`` on each axis: the problem's
  coordinates plus ``Header/Shift`` (periodic axes wrapped into the period;
  an open axis grows to hold every particle; 1-d/2-d data sit on the
  mid-plane of the padded axes). NaN coordinates of a blown-up run stay NaN.
* Groups ``Header``, ``Units`` and ``InternalCodeUnits`` (every unit 1 in
  cgs, so readers show the problem's own numbers), ``Cosmology``
  (``Cosmological run`` = 0), ``Policy``, ``Parameters``, ``SubgridScheme``
  (empty), ``HydroScheme`` (formulation, kernel, eta, gamma, alpha, beta,
  the problem's dimension, ...) and ``Code`` (``Source hash`` =
  :func:`reports.store.cases.code_version`): see
  :mod:`reports.store.swift_layout` for what each reader requires.
* ``Scores``, ``Config``, ``Versions``: attribute ``json`` holds the whole dict
  as a JSON string (the lossless copy :func:`read_snapshot` returns; a
  ``json`` dataset instead when it exceeds ``ATTRIBUTE_LIMIT`` bytes); the
  leaves are also flat attributes (nested keys joined by ``/``).

swiftsimio, yt (its SWIFT frontend) and pynbody load these files with no
extra arguments (``tests/reports/test_readers.py``).
:func:`read_snapshot` (:mod:`reports.store.snapshot_read`) reads this
layout, the GADGET-style layout written before it, SWIFT's and GADGET-2's.

Atomicity: written through :func:`reports.store.atomic.atomic_h5` (temporary
file, fsync, ``os.replace``); on any error the temporary file is removed and
an existing target is left untouched.
"""

from __future__ import annotations

import json
import os
from numbers import Integral, Real
from pathlib import Path

import numpy as np

from reports.store import swift_layout as swift
from reports.store.atomic import atomic_h5

PARTICLE_GROUP = "PartType0"
STANDARD_FIELDS = ("Coordinates", "Velocities", "Masses", "SmoothingLengths", "Densities",
                   "InternalEnergies", "Pressures", "ParticleIDs", "Entropies")
DICT_GROUPS = ("Scores", "Config", "Versions")
ATTRIBUTE_LIMIT = 60_000
"""Bytes above which a JSON copy goes into a ``json`` dataset, not an attribute."""
DEFAULT_SCHEME = {"formulation": "density-energy", "kernel": "cubic-spline"}


def write_snapshot(path, *, positions, velocities, masses, h, density, internal_energy,
                   pressure, ids=None, time: float, box_size, dim: int,
                   extra_datasets: dict | None = None, scores: dict, config: dict,
                   versions: dict, box_lo=None, periodic=None, gamma: float = 5.0 / 3.0,
                   scheme: dict | None = None, entropy=None, requires=(),
                   source_hash: str | None = None, problem_params: dict | None = None,
                   t_end: float | None = None) -> str:
    """Write one snapshot atomically in SWIFT's layout (module notes); return the path.

    Parameters
    ----------
    path : str or os.PathLike
        Target file; its directory must exist.
    positions, velocities : array_like, shape (N, dim)
        In the problem's coordinates.
    masses, h, density, internal_energy, pressure : array_like, shape (N,)
        NaN and infinite values are written as they are (a blown-up run's
        final state is still worth keeping).
    ids : array_like of int, shape (N,), optional
        Particle ids (default 0 .. N-1).
    time : float
    box_size : float or sequence of ``dim`` floats
        Domain extent per axis (a scalar means the same on every axis).
    dim : int
        1, 2 or 3; the number of columns of ``positions``.
    extra_datasets : dict of name -> array_like with first axis N, optional
        Further per-particle datasets in ``PartType0`` (names must not clash).
    scores, config, versions : dict
        JSON-serialisable dicts (NaN allowed).
    box_lo : sequence of ``dim`` floats, optional
        Lower corner of the domain (default 0).
    periodic : sequence of ``dim`` bools, optional
        Periodic axes (default none): positions are wrapped into the period.
    gamma : float
        Adiabatic index (``HydroScheme/Adiabatic index``; entropy units).
    scheme : dict, optional
        ``SchemeConfig.as_dict()`` (``HydroScheme``, ``Parameters``).
    entropy : array_like, shape (N,), optional
        The evolved entropy function A (``Entropies``).
    requires : iterable of str
        The problem's physics (``Policy``).
    source_hash : str, optional
        ``Code/Source hash`` (default :func:`reports.store.cases.code_version`).
    problem_params : dict, optional
        The problem's parameters (``Parameters/Problem:*``).
    t_end : float, optional
        The run's end time (``Parameters/TimeIntegration:time_end``).

    Raises
    ------
    ValueError
        For inconsistent shapes, a bad dimension, a non-serialisable dict or a
        name clash; no file is created or changed then.
    """
    dim = _dimension(dim)
    fields = _particle_fields(positions, velocities, masses, h, density, internal_energy,
                              pressure, ids, entropy, dim)
    n = fields["Masses"].shape[0]
    extras = _extra_fields(extra_datasets, n)
    if isinstance(time, bool) or not isinstance(time, Real):
        raise ValueError(f"time must be a real number; got {time!r}")
    lo, hi, per = _domain(box_size, box_lo, periodic, dim)
    coords, box, shift = swift.place_in_box(fields.pop("Coordinates"), lo, hi, per)
    fields = {"Coordinates": coords, **fields,
              "Velocities": _pad3(fields.pop("Velocities"))}
    texts = {name: _json(value, name) for name, value in
             zip(DICT_GROUPS, (scores, config, versions))}
    if source_hash is None:
        from reports.store.cases import code_version

        source_hash = code_version()
    scheme = {**DEFAULT_SCHEME, **(scheme or {})}
    groups = {
        "Header": swift.header_attrs(n, float(time), box, shift, dim),
        "Units": swift.units_attrs(), "InternalCodeUnits": swift.units_attrs(),
        "Cosmology": swift.cosmology_attrs(), "Policy": swift.policy_attrs(requires),
        "Parameters": swift.parameter_attrs(bool(np.all(per)), shift, scheme, t_end,
                                            problem_params),
        "HydroScheme": swift.hydro_scheme_attrs(scheme, float(gamma), dim),
        "Code": swift.code_attrs(versions, source_hash), "SubgridScheme": {},
    }
    target = os.fspath(path)
    # 1.8 format: dense attribute storage, so large configs fit.
    with atomic_h5(target, libver=("v108", "v110")) as f:
        _write_contents(f, groups, fields, extras, texts, dim, float(gamma))
    return target


def read_snapshot(path) -> dict:
    """Read a snapshot in any supported layout (:mod:`reports.store.snapshot_read`)."""
    from reports.store.snapshot_read import read_snapshot as read

    return read(path)


# -- validation -------------------------------------------------------------------


def _dimension(dim) -> int:
    if isinstance(dim, bool) or not isinstance(dim, Integral) or dim not in (1, 2, 3):
        raise ValueError(f"dim must be 1, 2 or 3; got {dim!r}")
    return int(dim)


def _particle_fields(positions, velocities, masses, h, density, internal_energy, pressure,
                     ids, entropy, dim) -> dict:
    pos = np.asarray(positions, dtype=np.float64)
    if pos.ndim != 2 or pos.shape[1] != dim:
        raise ValueError(f"positions must have shape (N, {dim}); got {pos.shape}")
    n = pos.shape[0]
    vel = np.asarray(velocities, dtype=np.float64)
    if vel.shape != (n, dim):
        raise ValueError(f"velocities must have shape ({n}, {dim}); got {vel.shape}")
    fields = {"Coordinates": pos, "Velocities": vel}
    named = [("Masses", masses), ("SmoothingLengths", h), ("Densities", density),
             ("InternalEnergies", internal_energy), ("Pressures", pressure)]
    if entropy is not None:
        named.append(("Entropies", entropy))
    for name, values in named:
        arr = np.asarray(values, dtype=np.float64)
        if arr.shape != (n,):
            raise ValueError(f"{name} must have shape ({n},); got {arr.shape}")
        fields[name] = arr
    if ids is None:
        fields["ParticleIDs"] = np.arange(n, dtype=np.uint64)
    else:
        arr = np.asarray(ids)
        if arr.shape != (n,) or not np.issubdtype(arr.dtype, np.integer) or np.any(arr < 0):
            raise ValueError(f"ids must be {n} non-negative integers; got shape {arr.shape}, "
                             f"dtype {arr.dtype}")
        fields["ParticleIDs"] = arr.astype(np.uint64)
    return fields


def _extra_fields(extra_datasets, n) -> dict:
    extras = {}
    for name, values in (extra_datasets or {}).items():
        if not isinstance(name, str) or not name or "/" in name:
            raise ValueError(f"extra dataset names must be non-empty strings without '/'; "
                             f"got {name!r}")
        if name in STANDARD_FIELDS:
            raise ValueError(f"extra dataset {name!r} clashes with a standard field")
        arr = np.asarray(values)
        if arr.ndim == 0 or arr.shape[0] != n:
            raise ValueError(f"extra dataset {name!r} must have first axis {n}; got "
                             f"shape {arr.shape}")
        extras[name] = arr
    return extras


def _domain(box_size, box_lo, periodic, dim) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    size = np.asarray(box_size, dtype=np.float64).reshape(-1)
    if size.size == 1:
        size = np.repeat(size, dim)
    if size.size != dim or not np.all(np.isfinite(size)) or np.any(size <= 0):
        raise ValueError(f"box_size must be one or {dim} finite values > 0; got {box_size!r}")
    lo = np.zeros(dim) if box_lo is None else np.asarray(box_lo, dtype=np.float64).reshape(-1)
    if lo.size != dim or not np.all(np.isfinite(lo)):
        raise ValueError(f"box_lo must be {dim} finite values; got {box_lo!r}")
    per = np.zeros(dim, dtype=bool) if periodic is None else np.asarray(periodic, dtype=bool)
    if per.shape != (dim,):
        raise ValueError(f"periodic must be {dim} booleans; got {periodic!r}")
    return lo, lo + size, per


def _json(value, name) -> str:
    if not isinstance(value, dict):
        raise ValueError(f"{name.lower()} must be a dict; got {type(value).__name__}")
    try:
        return json.dumps(value, sort_keys=True, default=_json_default)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name.lower()} is not JSON-serialisable: {exc}") from exc


def _json_default(obj):
    """numpy scalars and arrays become plain Python numbers and lists."""
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"object of type {type(obj).__name__} is not JSON-serialisable")


# -- writing ----------------------------------------------------------------------


def _write_contents(f, groups, fields, extras, texts, dim, gamma) -> None:
    for name, attrs in groups.items():
        group = f.create_group(name)
        for key, value in attrs.items():
            group.attrs[key] = value
    particles = f.create_group(PARTICLE_GROUP)
    for name, data in {**fields, **extras}.items():
        dataset = particles.create_dataset(name, data=data)
        for key, value in swift.dataset_attributes(name, dim, gamma).items():
            dataset.attrs[key] = value
    for name in DICT_GROUPS:
        group = f.create_group(name)
        if len(texts[name].encode()) < ATTRIBUTE_LIMIT:
            group.attrs["json"] = texts[name]
        else:  # HDF5 compact attributes hold at most 64 KiB
            group.create_dataset("json", data=texts[name])
        for key, value in _flatten(json.loads(texts[name])):
            group.attrs[key] = value


def _flatten(tree, prefix=""):
    """(key, attribute value) for the leaves; lists of numbers become arrays."""
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if name == "json":
            name = "json_"  # never shadow the lossless copy
        if isinstance(value, dict):
            yield from _flatten(value, f"{name}/")
        elif value is None:
            yield name, "null"
        elif isinstance(value, (bool, int, float, str)):
            yield name, value
        elif isinstance(value, list) and value and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            yield name, np.asarray(value, dtype=np.float64)
        else:
            yield name, json.dumps(value)


def _pad3(arr) -> np.ndarray:
    out = np.zeros((arr.shape[0], 3), dtype=np.float64)
    out[:, : arr.shape[1]] = arr
    return out


def write_run_snapshot(directory, problem, run, record: dict, versions: dict) -> str:
    """Write a run's final state, scores and configuration as one HDF5 file.

    ``run`` is a :class:`reports.runners.sph.SceneRun`, ``record`` the run's
    JSON record (``RunResult.as_json()``).
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / (f"{record['problem']}_{record['formulation']}_{record['kernel']}"
                        f"_N{record['resolution']}.hdf5")
    sim, particles = run.sim, run.particles
    config = {"problem": problem.name, "parameters": problem.params(),
              "scheme": record["scheme"], "resolution": record["resolution"],
              "t_end": record["t_end"]}
    scores = {key: record[key] for key in ("status", "steps", "wall_seconds",
                                           "compile_seconds", "errors", "conservation",
                                           "probes") if key in record}
    return write_snapshot(
        path, positions=sim.positions(), velocities=sim.velocities(), masses=sim.mass,
        h=sim.h, density=sim.rho, internal_energy=sim.internal_energy(),
        pressure=sim.pressure, time=sim.time,
        entropy=sim.e.copy() if sim.evolve_entropy else None,
        box_size=(particles.box_hi - particles.box_lo), box_lo=particles.box_lo,
        periodic=particles.periodic, gamma=problem.gamma, scheme=record["scheme"],
        requires=problem.requires, problem_params=problem.params(), t_end=record["t_end"],
        dim=sim.dim, extra_datasets={"Boundary": particles.boundary.astype(np.int8)},
        scores=scores, config=config, versions=versions)
