"""Particle arrangements of the contact scenes: lattices, and relaxed glasses cached in the store.

``lattice`` is each scene's own lattice (``problem.initial_state``).
``glass`` relaxes a random equal-mass start to the scene's density
(:func:`problems.arrangements.glass.relax`, with the run's kernel and eta)
and builds the scene on it (``problem.initial_state(resolution,
positions=...)``). A glass is made once per configuration -- scene and its
parameters, resolution, kernel, eta, relaxation settings -- and code
version, and kept as one HDF5 file ``<key>.h5`` in the folder named by the
environment variable ``HYDROVERIFY_ARRANGEMENTS`` (the contact study sets it
to ``<store>/arrangements``, so worker processes find it; written through
the store's atomic writer). Without it, or on a Dask worker that cannot
see that folder, the glass is made again (the relaxation is deterministic:
the same glass).
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import h5py

ARRANGEMENTS = ("lattice", "glass")
CACHE_VARIABLE = "HYDROVERIFY_ARRANGEMENTS"
RELAX_SEED = 0


def validate_arrangement(name) -> str:
    """``name`` if it is a known arrangement, else ValueError listing them."""
    if name not in ARRANGEMENTS:
        raise ValueError(f"unknown arrangement {name!r}; known: {', '.join(ARRANGEMENTS)}")
    return name


def glass_config(problem, resolution: int, scheme) -> dict:
    """Everything a glass depends on (hashed, with the code version, into its key)."""
    from problems.arrangements import glass

    return {"problem": problem.name, "params": problem.params(), "resolution": int(resolution),
            "kernel": scheme.kernel, "eta": float(scheme.resolved_eta(problem.dim)),
            "noise_tolerance": glass.NOISE_TOLERANCE, "damping": glass.DAMPING,
            "max_steps": glass.MAX_STEPS, "seed": RELAX_SEED}


def glass_key(config: dict) -> str:
    from reports.store.cases import code_version

    text = json.dumps({"config": config, "code_version": code_version()}, sort_keys=True,
                      default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def scene_particles(problem, resolution: int, scheme, arrangement: str = "lattice",
                    cache_dir=None) -> tuple:
    """(ParticleSet, info) of a scene on ``arrangement`` (module notes).

    ``info`` says what was used: ``arrangement``, and for a glass its
    ``noise``, ``relax_steps``, ``converged``, ``cached`` and ``key``.
    """
    validate_arrangement(arrangement)
    if arrangement == "lattice":
        return problem.initial_state(resolution), {"arrangement": "lattice"}
    positions, info = glass_positions(problem, resolution, scheme, cache_dir)
    return problem.initial_state(resolution, positions=positions), info


def glass_positions(problem, resolution: int, scheme, cache_dir=None) -> tuple:
    """The relaxed positions of a scene's glass, from the cache or made now."""
    from problems.arrangements.glass import relax

    config = glass_config(problem, resolution, scheme)
    key = glass_key(config)
    folder = cache_dir if cache_dir is not None else os.environ.get(CACHE_VARIABLE)
    path = Path(folder) / f"{key}.h5" if folder else None
    if path is not None and path.exists():
        try:
            with h5py.File(path, "r") as fh:
                info = json.loads(fh.attrs["info"])
                return fh["positions"][()], {**info, "cached": True}
        except (OSError, KeyError, ValueError):
            pass  # unreadable: make it again and replace it
    start, target = problem.relaxation_start(resolution, seed=RELAX_SEED)
    result = relax(start, target, scheme)
    info = {"arrangement": "glass", "key": key, "noise": result.noise,
            "noise_all": result.noise_all, "relax_steps": result.steps,
            "converged": result.converged, "relax_status": result.status}
    if path is not None:
        from reports.store.atomic import atomic_h5

        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_h5(path) as fh:
            fh.create_dataset("positions", data=result.positions)
            fh.create_dataset("noise_history", data=result.noise_history)
            fh.attrs["info"] = json.dumps(info)
            fh.attrs["config"] = json.dumps(config, sort_keys=True, default=str)
    return result.positions, {**info, "cached": False}
