"""SWIFT's snapshot layout: group attributes, unit attributes and the box placement.

What each reader needs (read from swiftsimio 12.4, yt 4.4 and pynbody 2.8)
--------------------------------------------------------------------------
* **swiftsimio** reads ``Units`` (exactly the five ``Unit ... in cgs (U_x)``
  attributes, each a length-1 array), ``Header`` (``Time``, ``Dimension``,
  ``Redshift``, ``Scale-factor`` as length-1 arrays; ``BoxSize`` (3,);
  ``NumPart_ThisFile``), the per-dataset ``U_M/U_L/U_t/U_I/U_T exponent``
  and ``a-scale exponent`` attributes, ``Cosmology`` (``Cosmological run``),
  and the strings of ``Code`` and ``HydroScheme`` as fixed-length bytes.
* **yt**'s SWIFT frontend is chosen by ``Header/Code == b"SWIFT"``; it reads
  ``Units``, ``Header`` (``BoxSize`` as the domain ``[0, BoxSize)``,
  ``Dimension``, ``Time``), ``Policy/cosmological integration``,
  ``Parameters/InitialConditions:periodic`` (all axes periodic or none),
  ``HydroScheme`` and ``SubgridScheme``. Its particle index is 3-d only
  (``Dimension`` 1 or 2 fails with an IndexError), so ``Header/Dimension``
  is 3 and 1-d/2-d data sit on the mid-plane of the padded axes; the
  problem's dimension is ``HydroScheme/Dimension`` (SWIFT's key for the
  hydro dimension). yt 4.4 calls ``float()`` on the length-1 arrays, which
  numpy >= 2.4 refuses: it reads SWIFT's own snapshots (and these) with
  numpy < 2.4 only.
* **pynbody** recognises SWIFT by a ``Policy`` group, reads units from
  ``InternalCodeUnits``, ``Cosmology/Cosmological run`` and requires
  ``Header/Dimension == 3``.

Units: the problems are dimensionless, so every unit is stated as 1 in cgs
(``U_M`` = 1 g, ``U_L`` = 1 cm, ``U_t`` = 1 s): every reader shows the
problem's own numbers (with cgs labels). The exponents follow the problem's
dimension: density is M L^-dim, pressure M L^(2-dim) t^-2, the entropy
function A = P / rho^gamma has M^(1-gamma) L^(2-dim+dim*gamma) t^-2.
"""

from __future__ import annotations

import math
import time as _time

import numpy as np

SWIFT_TYPE_COUNT = 7
"""Particle types in a SWIFT header (gas is type 0)."""
UNIT_KEYS = ("Unit mass in cgs (U_M)", "Unit length in cgs (U_L)", "Unit time in cgs (U_t)",
             "Unit current in cgs (U_I)", "Unit temperature in cgs (U_T)")
LAYOUT_TAG = "hydroverify-swift-1"
"""``Code/Layout``: the version of this layout (our reader dispatches on it)."""

# (U_M, U_L, U_t) exponents; "dim" and "gamma" are filled in per snapshot.
_EXPONENTS = {
    "Coordinates": lambda d, g: (0, 1, 0),
    "Velocities": lambda d, g: (0, 1, -1),
    "Masses": lambda d, g: (1, 0, 0),
    "SmoothingLengths": lambda d, g: (0, 1, 0),
    "Densities": lambda d, g: (1, -d, 0),
    "InternalEnergies": lambda d, g: (0, 2, -2),
    "Pressures": lambda d, g: (1, 2 - d, -2),
    "Entropies": lambda d, g: (1 - g, 2 - d + d * g, -2),
    "ParticleIDs": lambda d, g: (0, 0, 0),
    "Boundary": lambda d, g: (0, 0, 0),
}

DESCRIPTIONS = {
    "Coordinates": "Positions in [0, BoxSize) per axis: the problem's coordinates plus "
                   "Header/Shift (1-d/2-d data on the mid-plane of the padded axes)",
    "Velocities": "Peculiar velocities (zero along padded axes)",
    "Masses": "Particle masses",
    "SmoothingLengths": "Smoothing lengths h (kernel support = HydroScheme/Kernel support "
                        "[h] times h)",
    "Densities": "SPH densities",
    "InternalEnergies": "Specific internal energies u",
    "Pressures": "Pressures used in the equation of motion",
    "Entropies": "Entropy function A = P / rho^gamma (the evolved variable)",
    "ParticleIDs": "Unique particle identifiers",
    "Boundary": "1 for fixed-state boundary particles (not scored), 0 otherwise",
}


def b(text) -> np.bytes_:
    """A fixed-length byte string (what SWIFT writes and swiftsimio decodes)."""
    return np.bytes_(str(text).encode("utf-8"))


def one(value, dtype=np.float64) -> np.ndarray:
    """A length-1 array, SWIFT's shape for scalar attributes."""
    return np.array([value], dtype=dtype)


def dataset_attributes(name: str, dim: int, gamma: float, description: str | None = None
                       ) -> dict:
    """SWIFT's unit and description attributes of one particle dataset."""
    m, length, t = _EXPONENTS.get(name, lambda d, g: (0, 0, 0))(dim, gamma)
    return {
        "U_M exponent": one(m), "U_L exponent": one(length), "U_t exponent": one(t),
        "U_I exponent": one(0.0), "U_T exponent": one(0.0),
        "a-scale exponent": one(0.0), "h-scale exponent": one(0.0),
        "Conversion factor to CGS (not including cosmological corrections)": one(1.0),
        "Conversion factor to physical CGS (including cosmological corrections)": one(1.0),
        "Value stored as physical": one(1, np.int32),
        "Property can be converted to comoving": one(0, np.int32),
        "Description": b(description or DESCRIPTIONS.get(name, name)),
    }


def place_in_box(positions, box_lo, box_hi, periodic) -> tuple[np.ndarray, np.ndarray,
                                                                 np.ndarray]:
    """Coordinates in ``[0, BoxSize)`` on three axes, the box and the shift.

    Parameters
    ----------
    positions : ndarray, shape (N, dim)
        The problem's coordinates.
    box_lo, box_hi : array_like, shape (dim,)
        The problem's domain; along a periodic axis the period.
    periodic : array_like of bool, shape (dim,)

    Returns
    -------
    coords : ndarray, shape (N, 3)
        ``positions + shift`` (periodic axes wrapped into the period), every
        finite value in ``[0, BoxSize)``; padded axes on their mid-plane.
    box : ndarray, shape (3,)
        ``BoxSize`` per axis; an open axis grows to hold every particle,
        padded axes take the largest extent.
    shift : ndarray, shape (3,)
        Added to the problem's coordinates (``Header/Shift``, SWIFT's sign).
    """
    pos = np.asarray(positions, dtype=np.float64)
    n, dim = pos.shape
    lo = np.asarray(box_lo, dtype=np.float64).reshape(dim)
    hi = np.asarray(box_hi, dtype=np.float64).reshape(dim)
    per = np.asarray(periodic, dtype=bool).reshape(dim)
    coords = np.zeros((n, 3))
    box = np.zeros(3)
    shift = np.zeros(3)
    for k in range(dim):
        x = pos[:, k]
        finite = x[np.isfinite(x)]
        if per[k]:
            start, length = lo[k], hi[k] - lo[k]
            c = np.mod(x - start, length)
            c[c >= length] = 0.0  # -tiny mod L rounds to L
        else:  # an open axis grows to hold every (finite) particle
            start = min(lo[k], finite.min()) if finite.size else lo[k]
            length = (max(hi[k], finite.max()) if finite.size else hi[k]) - start
            c = x - start
            if finite.size and c[np.isfinite(c)].max() >= length:
                length = float(np.nextafter(c[np.isfinite(c)].max(), np.inf))
        coords[:, k] = c
        box[k] = length
        shift[k] = -start
    pad = box[:dim].max() if dim else 1.0
    for k in range(dim, 3):
        box[k] = pad
        shift[k] = 0.5 * pad
        coords[:, k] = 0.5 * pad
    return coords, box, shift


def header_attrs(n: int, time: float, box, shift, dim: int) -> dict:
    """``Header``: SWIFT's keys plus the GADGET ones (counts, mass table, files)."""
    counts = np.zeros(SWIFT_TYPE_COUNT, dtype=np.int64)
    counts[0] = n
    low = (counts & 0xFFFFFFFF).astype(np.uint32)
    high = (counts >> 32).astype(np.uint32)
    return {
        "Code": b("SWIFT"),  # the layout: yt picks its SWIFT frontend on this
        "BoxSize": np.asarray(box, dtype=np.float64),
        "Shift": np.asarray(shift, dtype=np.float64),
        "Dimension": one(3, np.int32),
        "Time": one(time), "Redshift": one(0.0), "Scale-factor": one(1.0),
        "NumPart_ThisFile": counts, "NumPart_Total": low, "NumPart_Total_HighWord": high,
        "CanHaveTypes": (counts > 0).astype(np.int32),
        "NumPartTypes": one(SWIFT_TYPE_COUNT, np.int32),
        "MassTable": np.zeros(SWIFT_TYPE_COUNT),
        "InitialMassTable": np.zeros(SWIFT_TYPE_COUNT),
        "NumFilesPerSnapshot": one(1, np.int32), "ThisFile": one(0, np.int32),
        "Virtual": one(0, np.int32), "Flag_Entropy_ICs": one(0, np.int32),
        "OutputType": b("FullVolume"), "SelectOutput": b("Default"),
        "Snapshot date": b(_time.strftime("%H:%M:%S %Y-%m-%d GMT", _time.gmtime())),
        "RunName": b(f"hydroverify {dim}-d run"),
    }


def units_attrs() -> dict:
    """``Units`` / ``InternalCodeUnits``: every unit is 1 in cgs (module notes)."""
    return {key: one(1.0) for key in UNIT_KEYS}


def cosmology_attrs() -> dict:
    """``Cosmology`` of a non-cosmological run."""
    return {"Cosmological run": one(0, np.int32), "Redshift": one(0.0),
            "Scale-factor": one(1.0)}


def policy_attrs(requires) -> dict:
    """``Policy``: integer flags (scalars, which every reader's ``int()`` accepts)."""
    req = set(requires or ())
    return {"cosmological integration": np.int32(0), "hydro": np.int32("hydro" in req),
            "self gravity": np.int32(0), "external gravity": np.int32("gravity" in req),
            "steal": np.int32(0), "keep": np.int32(0), "block": np.int32(0),
            "cpu tight": np.int32(0), "mpi": np.int32(0), "numa affinity": np.int32(0),
            "hydrodynamics": np.int32("hydro" in req)}


def parameter_attrs(periodic_all: bool, shift, scheme: dict, t_end, problem: dict) -> dict:
    """``Parameters``: SWIFT's ``Section:key`` strings, and the problem's own."""
    out = {"InitialConditions:periodic": b(int(periodic_all)),
           "InitialConditions:shift": b(", ".join(f"{s:.17g}" for s in shift)),
           "TimeIntegration:time_end": b("" if t_end is None else f"{t_end:.17g}")}
    for key, name in (("courant", "CFL_condition"), ("eta", "resolution_eta"),
                      ("alpha", "viscosity_alpha"), ("beta", "viscosity_beta"),
                      ("h_tolerance", "h_tolerance"),
                      ("h_max_iterations", "max_ghost_iterations")):
        if scheme.get(key) is not None:
            out[f"SPH:{name}"] = b(scheme[key])
    for key, value in _flat(problem):
        out[f"Problem:{key}"] = b(value)
    return out


def hydro_scheme_attrs(scheme: dict, gamma: float, dim: int) -> dict:
    """``HydroScheme``: formulation, kernel, eta, gamma, alpha, beta and the rest."""
    from solvers.sph.formulations import get_formulation
    from solvers.sph.kernels import get_kernel

    form = get_formulation(scheme["formulation"])
    kernel = get_kernel(scheme["kernel"])
    eta = scheme.get("eta") or kernel.default_eta
    ball = {1: 2.0, 2: math.pi, 3: 4.0 * math.pi / 3.0}[dim]
    viscosity = bool(scheme.get("viscosity", True))
    alpha = float(scheme.get("alpha", 0.0)) if viscosity else 0.0
    return {
        "Scheme": b(f"{form.name} SPH (hydroverify; smooths {form.smooths}, evolves "
                    f"{form.evolves})"),
        "Formulation": b(form.name), "Evolved thermodynamic variable": b(form.evolves),
        "Smoothed quantity": b(form.smooths),
        "Kernel function": b(kernel.name), "Kernel description": b(kernel.description),
        "Kernel support [h]": one(kernel.support), "Kernel eta": one(eta),
        "Kernel target N_ngb": one(ball * (kernel.support * eta) ** dim),
        "Dimension": one(dim, np.int32), "Adiabatic index": one(gamma),
        "CFL parameter": one(scheme.get("courant", math.nan)),
        "Viscosity Model": b("signal-velocity artificial viscosity (GADGET-2 eq. 9-10), "
                             "constant alpha" if viscosity else "none"),
        "Alpha viscosity": one(alpha), "Alpha viscosity (min)": one(alpha),
        "Alpha viscosity (max)": one(alpha),
        "Beta viscosity": one(float(scheme.get("beta", 0.0)) if viscosity else 0.0),
        "Viscosity decay length [internal units]": one(0.0),
        "Balsara switch": b(scheme.get("balsara")),
        "Conductivity": one(int(bool(scheme.get("conductivity"))), np.int32),
        "Smoothing length convergence criterion": one(scheme.get("h_tolerance", math.nan)),
    }


def code_attrs(versions: dict, source_hash: str) -> dict:
    """``Code``: who wrote the file and the source hash that keys the result store."""
    return {"Code": b("hydroverify"), "Code Version": b(versions.get("hydroverify", "")),
            "Source hash": b(source_hash), "Layout": b(LAYOUT_TAG),
            "Git Revision": b(versions.get("git_commit", "unknown")),
            "Git Branch": b("unknown"), "Git Date": b("unknown"),
            "Compiler Name": b("numba"), "Compiler Version": b(versions.get("numba", "")),
            "MPI library": b("none"), "FFTW library version": b("none"),
            "GSL library version": b("none"), "HDF5 library version": b(_hdf5_version()),
            **{f"{k} version": b(v) for k, v in versions.items() if k != "git_commit"}}


def _hdf5_version() -> str:
    import h5py

    return h5py.version.hdf5_version


def _flat(tree, prefix=""):
    for key, value in (tree or {}).items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            yield from _flat(value, f"{name}/")
        else:
            yield name, value
