"""Shared pieces of the radial stability scenes: lattices, references, radial profiles, shocks.

* :func:`centred_lattice` -- a cubic lattice of ``n`` cells per unit length
  whose cell corners sit on the origin, clipped to a box or a ball.
* :class:`RadialReference` -- ``ref(x, t)`` from a radial exact solution
  (``reference.sedov``, ``reference.noh``, ``reference.gresho``): fields at the
  particles' radii, the velocity as the component the scene scores.
* :func:`radial_velocity`, :func:`azimuthal_velocity` -- components about the
  origin.
* :func:`radial_profile` -- mean of a field in radial bins (the profile the
  shock is located on and the plots show).
* :func:`locate_shock` -- the shock radius on a binned density profile: the
  first radius outward of the density peak where the profile falls to half
  way between the peak and the exact density ahead of the shock (the
  half-height point of a smoothed jump sits on the jump), linearly
  interpolated between bins. It refuses (NaN) when the peak does not rise a
  quarter of the exact jump above the density ahead: there is no shock to
  locate then.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

SHOCK_PEAK_FRACTION = 0.25
"""A shock is located only where the binned peak exceeds the density ahead of the
shock by at least this fraction of the exact jump."""
BIN_FRACTION = 0.5
"""Radial bin width of the blast and implosion profiles, in lattice spacings."""


def centred_lattice(n: int, dim: int, extent: float, shape: str = "box") -> np.ndarray:
    """Cubic lattice points with spacing 1/n and a cell corner at the origin.

    Parameters
    ----------
    n : int
        Cells per unit length.
    dim : int
    extent : float
        Half-width of the box, or radius of the ball.
    shape : {"box", "ball"}
        Keep the points with max |x_a| < extent, or with |x| < extent.
    """
    k = math.ceil(extent * n) + 1
    axis = (np.arange(-k, k) + 0.5) / n
    grid = np.stack(np.meshgrid(*([axis] * dim), indexing="ij"), axis=-1).reshape(-1, dim)
    if shape == "box":
        keep = np.all(np.abs(grid) < extent, axis=1)
    elif shape == "ball":
        keep = np.linalg.norm(grid, axis=1) < extent
    else:
        raise ValueError(f"unknown lattice shape {shape!r}; known: box, ball")
    return np.ascontiguousarray(grid[keep])


def radial_velocity(positions, velocities) -> np.ndarray:
    """v . r_hat about the origin (0 at the origin)."""
    pos = np.asarray(positions, dtype=float)
    vel = np.asarray(velocities, dtype=float)
    r = np.linalg.norm(pos, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.sum(pos * vel, axis=1) / r
    return np.where(r > 0.0, out, 0.0)


def azimuthal_velocity(positions, velocities) -> np.ndarray:
    """(x v_y - y v_x) / r about the origin in the x-y plane (0 at the origin)."""
    pos = np.asarray(positions, dtype=float)
    vel = np.asarray(velocities, dtype=float)
    r = np.hypot(pos[:, 0], pos[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        out = (pos[:, 0] * vel[:, 1] - pos[:, 1] * vel[:, 0]) / r
    return np.where(r > 0.0, out, 0.0)


@dataclass(frozen=True)
class RadialFields:
    """Reference fields at points: what ``scoring.sph_errors`` reads."""

    density: np.ndarray
    velocity: np.ndarray
    pressure: np.ndarray
    internal_energy: np.ndarray


class RadialReference:
    """``ref(x, t)`` of a radial exact solution about the origin.

    ``x`` is (N, dim) (or radii, (N,)); the result's ``velocity`` is the
    component the solution defines (radial for Sedov and Noh, azimuthal for
    Gresho), which is the component the scene's ``velocity_component`` scores.
    """

    def __init__(self, solution) -> None:
        self.solution = solution

    def __call__(self, x, t: float) -> RadialFields:
        x = np.asarray(x, dtype=float)
        r = np.linalg.norm(x, axis=1) if x.ndim == 2 else np.abs(x)
        sol = self.solution.radial(r, t)
        return RadialFields(sol.density, sol.velocity, sol.pressure, sol.internal_energy)


def radial_profile(r, values, edges) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(bin centres, mean of ``values`` per bin, counts); NaN in empty bins."""
    r = np.asarray(r, dtype=float)
    values = np.asarray(values, dtype=float)
    edges = np.asarray(edges, dtype=float)
    counts = np.histogram(r, edges)[0]
    sums = np.histogram(r, edges, weights=values)[0]
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
    return 0.5 * (edges[1:] + edges[:-1]), mean, counts


def locate_shock(centres, profile, ahead: float, jump: float) -> tuple[float, float]:
    """(shock radius, peak of the profile) on a binned density profile (module notes).

    Parameters
    ----------
    centres, profile : ndarray
        Bin centres and the binned density (NaN for empty bins).
    ahead : float
        Exact density just ahead of the shock.
    jump : float
        Exact density jump at the shock (post-shock minus ahead), > 0.

    Returns
    -------
    (radius, peak) : tuple of float
        radius is NaN when no shock can be located.
    """
    ok = np.isfinite(profile)
    if not np.any(ok):
        return math.nan, math.nan
    c, p = np.asarray(centres)[ok], np.asarray(profile)[ok]
    k = int(np.argmax(p))
    peak = float(p[k])
    if peak < ahead + SHOCK_PEAK_FRACTION * jump:
        return math.nan, peak
    level = 0.5 * (peak + ahead)
    for i in range(k, c.size - 1):
        if p[i] >= level > p[i + 1]:
            w = (p[i] - level) / (p[i] - p[i + 1])
            return float(c[i] + w * (c[i + 1] - c[i])), peak
    return math.nan, peak


def deposit_weights(r, h: float, dim: int) -> np.ndarray:
    """Cubic-spline weights W(r, h) normalised to sum 1 (a kernel-smoothed point)."""
    from solvers.sph.kernels import kernel_values

    w, _ = kernel_values("cubic-spline", np.asarray(r, dtype=float), h, dim)
    total = float(np.sum(w))
    if not total > 0.0:
        raise ValueError("the deposition kernel covers no particle")
    return w / total
