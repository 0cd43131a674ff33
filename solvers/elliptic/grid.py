"""Vertex-centred grid problems and the common solver result.

Convention: the discrete problem is ``L u = f`` where ``L`` is the 5-point
(2-d) or 7-point (3-d) approximation of ``div(k grad u)`` (``k = 1`` by
default), so the classical Jacobi sweep for ``k = 1`` in 2-d reads
``u_ij <- (u_{i-1,j} + u_{i+1,j} + u_{i,j-1} + u_{i,j+1})/4 - h^2 f_ij/4``.

A grid has ``n`` points per side counting the boundary, spacing
``h = 1/(n - 1)`` on the unit box, and arrays are indexed ``u[i, j]`` (``i``
along x, ``j`` along y).

Boundary kinds:

* ``"dirichlet"``: the boundary nodes hold fixed values (``boundary``); the
  unknowns are the interior nodes.
* ``"periodic"``: all ``n`` nodes per side are unknowns and node ``n`` wraps
  onto node ``0`` (period ``n h``; the periodic catalogue problems use
  ``h = 1/n``).
* ``"neumann"``: zero normal flux; all nodes are unknowns and the stencil
  mirrors across the boundary (ghost ``u_{-1} = u_1``). This is the
  finite-volume operator on half/quarter boundary cells divided by the cell
  volume, so it is symmetric in the inner product weighted by ``weights``.
  A prescribed flux ``g`` can be put into ``f`` as ``-2 g/h`` on that side.

Periodic and Neumann problems are singular (constants are in the null space):
the source must have zero weighted mean and solutions are returned with zero
weighted mean.

``k`` may be nodal and isotropic, shape ``(n,)*dim``, or diagonal anisotropic,
shape ``(dim,) + (n,)*dim`` (one nodal coefficient per axis). Face values are
harmonic means of the two nodes, see ``face_coefficients``.

A general operator (a full tensor ``K``, e.g. rotated anisotropy, whose
mixed derivatives need the corner neighbours) is given instead as
``stencil``: ``S[s, idx]`` of shape ``(3**dim,) + (n,)*dim``, so that
``(L u)_idx = sum_s S[s, idx] u[idx + offset_s]`` with offset
``(s // 3 - 1, s % 3 - 1)`` in 2-d and ``(s // 9 - 1, (s // 3) % 3 - 1,
s % 3 - 1)`` in 3-d (``STENCIL_OFFSETS``), the ``1/h^2`` included. It must
be symmetric with a negative centre, on Dirichlet or periodic grids; rows of
Dirichlet boundary nodes are ignored.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

BOUNDARY_KINDS = ("dirichlet", "periodic", "neumann")
BC_CODE = {"dirichlet": 0, "periodic": 1, "neumann": 2}
MIN_POINTS = 3
STENCIL_SYMMETRY_RTOL = 1e-12
"""Relative tolerance of the symmetry check of a general stencil."""


def stencil_offsets(dim: int) -> np.ndarray:
    """(3**dim, dim) offsets of the entries of a general ``stencil``."""
    r = (-1, 0, 1)
    if dim == 2:
        return np.array([(a, b) for a in r for b in r])
    return np.array([(a, b, c) for a in r for b in r for c in r])


@dataclass(frozen=True, eq=False)
class GridProblem:
    """A discrete elliptic problem ``div(k grad u) = f`` on a vertex-centred grid.

    Parameters
    ----------
    f : ndarray
        Source on the full grid, shape ``(n,)*dim`` with ``dim`` 2 or 3.
    h : float
        Grid spacing.
    bc : str
        One of ``BOUNDARY_KINDS``.
    boundary : ndarray or None
        Full-grid array whose boundary entries hold the Dirichlet values
        (interior entries ignored). Required for ``"dirichlet"``.
    k : ndarray or None
        Nodal coefficient ``k > 0`` on the full grid; face values are harmonic
        means of the two nodes. ``None`` means ``k = 1``.
    exact : ndarray or None
        The exact continuous solution sampled on the grid, when known.
    name : str
        Label used in reports.
    stencil : ndarray or None
        A general symmetric operator instead of ``k`` (module notes).
    """

    f: np.ndarray
    h: float
    bc: str = "dirichlet"
    boundary: np.ndarray | None = None
    k: np.ndarray | None = None
    exact: np.ndarray | None = None
    name: str = ""
    stencil: np.ndarray | None = None
    cache: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self):
        validate(self)

    @property
    def dim(self) -> int:
        """Number of space dimensions (2 or 3)."""
        return self.f.ndim

    @property
    def n(self) -> int:
        """Grid points per side (boundary included)."""
        return self.f.shape[0]

    @property
    def bc_code(self) -> int:
        """Integer boundary flag passed to the numba kernels (``BC_CODE``)."""
        return BC_CODE[self.bc]

    @property
    def singular(self) -> bool:
        """True for periodic and Neumann problems (constant null space)."""
        return self.bc != "dirichlet"

    def face_coefficients(self) -> np.ndarray | None:
        """Harmonic-mean face coefficients, shape ``(dim,) + (n,)*dim``, or None.

        ``kf[a][idx]`` is the coefficient of the face between node ``idx`` and
        its neighbour ``idx + e_a`` (wrapping for periodic; the last face along
        ``a`` is unused otherwise). Cached on the instance.
        """
        if self.k is None:
            return None
        if "faces" not in self.cache:
            self.cache["faces"] = _harmonic_faces(self.k, self.dim, self.bc)
        return self.cache["faces"]

    def weights(self) -> np.ndarray:
        """Inner-product weights: 0 on Dirichlet boundary nodes, 1 interior,
        ``2**-b`` on Neumann nodes lying on ``b`` boundary planes. The operator
        is self-adjoint in ``sum(w a b)``."""
        if "weights" not in self.cache:
            self.cache["weights"] = _weights(self.n, self.dim, self.bc)
        return self.cache["weights"]

    def initial_guess(self, x0: np.ndarray | None = None) -> np.ndarray:
        """A fresh full-grid iterate: ``x0`` (validated, copied) or zeros,
        with the Dirichlet boundary values imposed."""
        shape = self.f.shape
        if x0 is None:
            u = np.zeros(shape)
        else:
            x0 = np.asarray(x0, dtype=float)
            if x0.shape != shape:
                raise ValueError(f"x0 has shape {x0.shape}; the grid needs {shape}")
            if not np.all(np.isfinite(x0)):
                raise ValueError("x0 contains NaN or infinite values")
            u = np.array(x0, dtype=np.float64, order="C")
        if self.bc == "dirichlet":
            impose_boundary(u, self.boundary)
        return u


@dataclass
class SolveResult:
    """What every elliptic method returns.

    Attributes
    ----------
    u : ndarray
        Solution on the full grid, boundary included, indexed ``u[i, j]``.
    iterations : int
        Sweeps or cycles performed (0 for direct methods, which solve in one go).
    residual_history : ndarray
        ``||f - L u||_2`` after each iteration (entry 0 is the initial guess).
    converged : bool
        Whether the stopping rule was met (never True when ``maxiter`` ran out).
    stop_reason : str
        Human-readable reason, e.g. ``"step < atol"`` or ``"maxiter reached"``.
    status : str
        ``"converged"``, ``"maxiter"``, ``"stagnated"`` or ``"diverged"``
        (``stopping.STATUSES``); direct methods report ``"converged"``.
    factor : float or None
        Measured convergence factor: the mean residual reduction per
        iteration, ``(r_k / r_0)^(1/k)`` over the whole run (None for direct
        methods and runs of zero iterations).
    wall_seconds : float
        Wall time of the solve, excluding JIT compilation where measurable.
    true_error_max : float or None
        max |u - u_discrete_exact| when the exact discrete solution is known.
    method : str
    info : dict
        Method-specific extras (omega used, cycle type, mean removed, ...).
    """

    u: np.ndarray
    iterations: int
    residual_history: np.ndarray
    converged: bool
    stop_reason: str
    wall_seconds: float
    true_error_max: float | None = None
    method: str = ""
    info: dict = field(default_factory=dict)
    status: str = ""
    factor: float | None = None


def impose_boundary(u: np.ndarray, boundary: np.ndarray) -> None:
    """Copy the boundary entries of ``boundary`` into ``u`` in place."""
    for axis in range(u.ndim):
        lo = [slice(None)] * u.ndim
        lo[axis] = 0
        u[tuple(lo)] = boundary[tuple(lo)]
        lo[axis] = -1
        u[tuple(lo)] = boundary[tuple(lo)]


def validate(p: GridProblem) -> None:
    """Check a GridProblem; raise ValueError saying what is wrong."""
    f = p.f
    if (not isinstance(f, np.ndarray) or f.dtype != np.float64
            or not f.flags.c_contiguous):
        raise ValueError("f must be a C-contiguous float64 ndarray "
                         "(use np.ascontiguousarray(f, float))")
    if f.ndim not in (2, 3):
        raise ValueError(f"f must be 2-d or 3-d, got {f.ndim}-d")
    n = f.shape[0]
    if any(s != n for s in f.shape):
        raise ValueError("the grid must have n points on every side; "
                         f"got shape {f.shape}")
    if n < MIN_POINTS:
        raise ValueError(f"grid too small: n = {n}; "
                         f"need n >= {MIN_POINTS} points per side")
    if not np.all(np.isfinite(f)):
        raise ValueError("f contains NaN or infinite values")
    if not (np.isfinite(p.h) and p.h > 0):
        raise ValueError(f"h must be a positive finite number, got {p.h!r}")
    if p.bc not in BOUNDARY_KINDS:
        raise ValueError(f"unknown boundary kind {p.bc!r}; "
                         f"allowed: {', '.join(BOUNDARY_KINDS)}")
    if p.bc == "dirichlet":
        if p.boundary is None:
            raise ValueError("a Dirichlet problem needs 'boundary' "
                             "(full-grid array of boundary values)")
        _check_array("boundary", p.boundary, f.shape)
    if p.k is not None:
        k = p.k
        if (not isinstance(k, np.ndarray) or k.dtype != np.float64
                or not k.flags.c_contiguous):
            raise ValueError("k must be a C-contiguous float64 ndarray")
        if k.shape not in (f.shape, (f.ndim,) + f.shape):
            raise ValueError(
                f"k has shape {k.shape}; allowed: {f.shape} (isotropic) or "
                f"{(f.ndim,) + f.shape} (one coefficient per axis)")
        if not np.all(np.isfinite(k)) or np.any(k <= 0):
            raise ValueError("k must be finite and > 0 everywhere")
    if p.stencil is not None:
        _check_stencil(p)
    if p.exact is not None:
        _check_array("exact", p.exact, f.shape)


def _check_stencil(p):
    S, dim = p.stencil, p.f.ndim
    if p.k is not None:
        raise ValueError("give either k or stencil, not both")
    if p.bc == "neumann":
        raise ValueError("a general stencil is supported on dirichlet and periodic grids "
                         "(the Neumann mirror of corner couplings is not defined here)")
    want = (3 ** dim,) + p.f.shape
    if (not isinstance(S, np.ndarray) or S.dtype != np.float64
            or not S.flags.c_contiguous or S.shape != want):
        raise ValueError(f"stencil must be a C-contiguous float64 array of shape {want}")
    if not np.all(np.isfinite(S)):
        raise ValueError("stencil contains NaN or infinite values")
    inner = (slice(1, -1),) * dim if p.bc == "dirichlet" else (slice(None),) * dim
    centre = S[(3 ** dim) // 2]
    if np.any(centre[inner] >= 0):
        raise ValueError("stencil centre must be < 0 at every unknown (L-form)")
    offs = stencil_offsets(dim)
    scale = float(np.max(np.abs(centre[inner])))
    n = p.n
    for s, o in enumerate(offs):
        opp = 3 ** dim - 1 - s  # the offset -o
        if s >= opp:
            continue
        if p.bc == "periodic":
            mine = S[s]
            theirs = np.roll(S[opp], shift=tuple(-int(x) for x in o), axis=tuple(range(dim)))
        else:  # pairs of interior nodes idx, idx + o
            lo = [max(1, 1 - int(x)) for x in o]
            hi = [min(n - 1, n - 1 - int(x)) for x in o]
            mine = S[s][tuple(slice(a, b) for a, b in zip(lo, hi))]
            theirs = S[opp][tuple(slice(a + int(x), b + int(x))
                                  for a, b, x in zip(lo, hi, o))]
        if np.any(np.abs(mine - theirs) > STENCIL_SYMMETRY_RTOL * scale):
            raise ValueError("stencil is not symmetric (coupling of a node to its "
                             f"neighbour at offset {tuple(int(x) for x in o)} differs "
                             "from the neighbour's back)")


def _check_array(name, a, shape):
    if not isinstance(a, np.ndarray) or a.shape != shape:
        got = getattr(a, "shape", type(a).__name__)
        raise ValueError(f"{name} has shape {got}; the grid needs {shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains NaN or infinite values")


def _harmonic_faces(k, dim, bc):
    per_axis = k if k.ndim == dim + 1 else np.broadcast_to(k, (dim,) + k.shape)
    faces = np.empty((dim,) + k.shape[-dim:])
    for a in range(dim):
        ka = per_axis[a]
        # neighbour idx + e_a (wraps: used only if periodic)
        kb = np.roll(ka, -1, axis=a)
        faces[a] = 2.0 * ka * kb / (ka + kb)
    return np.ascontiguousarray(faces)


def _weights(n, dim, bc):
    w1 = np.ones(n)
    if bc == "dirichlet":
        w1[0] = w1[-1] = 0.0
    elif bc == "neumann":
        w1[0] = w1[-1] = 0.5
    w = w1
    for _ in range(dim - 1):
        w = np.multiply.outer(w, w1)
    return np.ascontiguousarray(w)
