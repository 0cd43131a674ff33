"""Diagnostics of the contact scenes: mode amplitudes, growth fits, square shape, Sod blip.

* :func:`mode_amplitude` -- McNally, Lyra & Passy (2012, eq. 9-12): with
  d_i = exp(-k |y_i - y_I|) (y_I the nearest interface), s_i = v_y sin(k x_i) d_i,
  c_i = v_y cos(k x_i) d_i, the amplitude M = 2 sqrt(S^2 + C^2) / D where S,
  C, D are the volume-weighted sums sum V_i s_i etc. (V_i = m_i/rho_i, the
  particle estimate of the integrals their grid sums approximate). For the
  seed v_y = A sin(k x) on rows of evenly spaced particles, M = A exactly.
* :func:`mode_projection` -- the signed counterpart, 2 C / D (or 2 S / D): the
  projection of v_y on cos(k x) (or sin(k x)) with the same weights. An
  oscillation changes its sign; a growing mode keeps it.
* :func:`fit_growth_rate` -- least-squares slope of ln M over a time window.
* :func:`growth_fit` -- the fit that cannot be fooled: after the transient
  (``t >= t_start``), before saturation (``M < linear_limit``), on the
  longest run of samples over which M rises strictly and stays above
  ``FIT_FLOOR`` times its initial value; a run that rises by less than a
  factor e over that window is ``no growth`` and gets no rate. The floor
  matters: an oscillation of the seed, M0 |cos w t|, rises by an arbitrary
  factor from its zeros, but by at most 1/FIT_FLOOR = 2 < e from the floor,
  so a standing lattice oscillation is never reported as growth.
* :func:`self_convergence` -- mean |M_N - M_2N| over time between successive
  resolutions, and the observed order log2 of their ratio.
* :func:`density_grid`, :func:`threshold_shape` -- the SPH density
  sum_j m_j W(|x - x_j|, h_j) on a periodic grid, and the area and perimeter
  of its {rho > threshold} region (contourpy marching squares), with
  ``squareness`` = (P - P_circle)/(P_square - P_circle) at the measured area
  (1 for a square, 0 for a circle of the same area; unbounded above, since a
  jagged contour is longer than the square's) and, given the exact region,
  ``overlap`` = |R & Q| / |R | Q| (intersection over union: 1 for the exact
  square, 0 when disjoint; a bounded measure of shape and position together).
* :func:`pressure_blip` -- max |P - P*|/P* within ``reach`` smoothing lengths
  of the exact contact.
"""

from __future__ import annotations

import math

import contourpy
import numpy as np
from scipy.spatial import cKDTree

from solvers.sph.kernels import get_kernel, kernel_values

MIN_FIT_POINTS = 3
FIT_FLOOR = 0.5
"""The fit window may only start where M >= FIT_FLOOR * M(t = 0) (module notes)."""
MIN_GROWTH = 1.0
"""Least rise of ln M over the fit window for a rate to be reported (a factor e)."""
GROWTH = "growth"
NO_GROWTH = "no growth"


def mode_amplitude(positions, vy, volumes, k: float, interfaces,
                   period_y: float | None = 1.0) -> float:
    """The McNally et al. (2012) mode amplitude (module notes).

    Parameters
    ----------
    positions : ndarray (N, 2)
    vy : ndarray (N,)
    volumes : ndarray (N,)
        Particle volumes m/rho (weights of the integrals).
    k : float
        Wavenumber along x; also the decay rate of the weight away from the interface.
    interfaces : sequence of float
        Unperturbed interface heights.
    period_y : float or None
        Period along y (distances wrap), or None.
    """
    pos = np.asarray(positions, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 2:
        raise ValueError(f"positions must be (N, 2); got {pos.shape}")
    vy, vol = np.asarray(vy, dtype=float), np.asarray(volumes, dtype=float)
    if vy.shape != (len(pos),) or vol.shape != (len(pos),):
        raise ValueError("vy and volumes must have one entry per particle")
    if not (k > 0) or len(interfaces) == 0:
        raise ValueError("k must be > 0 and at least one interface given")
    w = vol * np.exp(-k * _interface_distance(pos[:, 1], interfaces, period_y))
    s = np.sum(w * vy * np.sin(k * pos[:, 0]))
    c = np.sum(w * vy * np.cos(k * pos[:, 0]))
    return 2.0 * math.hypot(s, c) / np.sum(w)


def mode_projection(positions, vy, volumes, k: float, interfaces,
                    period_y: float | None = 1.0, phase: str = "cos") -> float:
    """Signed projection 2 sum w v_y cos(k x) / sum w (``phase`` "cos" or "sin").

    Same weights as :func:`mode_amplitude`; for the seed v_y = A cos(k x) on
    evenly spaced rows it is A.
    """
    if phase not in ("cos", "sin"):
        raise ValueError(f"phase must be 'cos' or 'sin'; got {phase!r}")
    pos = np.asarray(positions, dtype=float)
    w = np.asarray(volumes, dtype=float) * np.exp(-k * _interface_distance(
        pos[:, 1], interfaces, period_y))
    f = np.cos(k * pos[:, 0]) if phase == "cos" else np.sin(k * pos[:, 0])
    return float(2.0 * np.sum(w * np.asarray(vy, dtype=float) * f) / np.sum(w))


def _interface_distance(y, interfaces, period_y) -> np.ndarray:
    dist = np.full(len(y), np.inf)
    for yi in interfaces:
        d = np.abs(y - yi)
        if period_y is not None:
            d = np.minimum(d, period_y - d % period_y)
        dist = np.minimum(dist, d)
    return dist


def growth_fit(times, amplitudes, t_start: float, linear_limit: float,
               min_points: int = MIN_FIT_POINTS) -> dict:
    """Exponential growth on the admissible window of a time series (module notes).

    Parameters
    ----------
    times, amplitudes : sequence of float
        The series, starting at t = 0 (its first value is the seed amplitude).
    t_start : float
        End of the initial transient: the window starts no earlier.
    linear_limit : float
        Saturation: the window ends before the first sample with M >= this.
    min_points : int
        Fewest samples a window may have.

    Returns
    -------
    dict
        ``status`` (``GROWTH`` or ``NO_GROWTH``), ``rate`` (NaN unless
        growth), ``window`` ([t_lo, t_hi] of the chosen samples, or None),
        ``points``, ``growth`` (ln of the rise over the window), ``r2``,
        ``intercept`` (of ln M = rate t + intercept), and ``reason`` (why no
        growth).
    """
    t = np.asarray(times, dtype=float)
    a = np.asarray(amplitudes, dtype=float)
    out = {"status": NO_GROWTH, "rate": math.nan, "window": None, "points": 0,
           "growth": math.nan, "r2": math.nan, "intercept": math.nan, "reason": ""}
    if t.size < 2 or a.size != t.size or not (np.isfinite(a[0]) and a[0] > 0):
        out["reason"] = "no series (or a non-positive first value)"
        return out
    floor = FIT_FLOOR * a[0]
    ok = np.isfinite(a) & (t >= t_start) & (a >= floor)
    saturated = np.nonzero(np.isfinite(a) & (a >= linear_limit))[0]
    if saturated.size:
        ok[saturated[0]:] = False
    best = None  # (points, growth, lo, hi) of the longest strictly rising run
    i = 0
    while i < t.size:
        if not ok[i]:
            i += 1
            continue
        j = i
        while j + 1 < t.size and ok[j + 1] and a[j + 1] > a[j]:
            j += 1
        run = (j - i + 1, math.log(a[j] / a[i]), i, j)
        if best is None or run[:2] > best[:2]:
            best = run
        i = j + 1
    if best is None or best[0] < min_points:
        out["reason"] = (f"fewer than {min_points} rising samples after t = {t_start:g} "
                         f"above {FIT_FLOOR:g} of the seed and below {linear_limit:g}")
        if best is not None:
            out.update(window=[float(t[best[2]]), float(t[best[3]])], points=best[0],
                       growth=best[1])
        return out
    _, growth, lo, hi = best
    sel = slice(lo, hi + 1)
    fit = fit_growth_rate(t[sel], a[sel], (t[lo], t[hi]))
    out.update(window=[float(t[lo]), float(t[hi])], points=hi - lo + 1, growth=growth,
               r2=fit["r2"], intercept=fit.get("intercept", math.nan))
    if growth < MIN_GROWTH:
        out["reason"] = (f"rises by a factor {math.exp(growth):.3g} < e over "
                         f"[{t[lo]:g}, {t[hi]:g}]")
        return out
    out.update(status=GROWTH, rate=fit["rate"])
    return out


def fit_growth_rate(times, amplitudes, window) -> dict:
    """Exponential growth rate from ln M over ``window`` = (t_lo, t_hi).

    Returns a dict with ``rate`` (NaN when fewer than ``MIN_FIT_POINTS``
    positive points lie in the window), ``points``, ``window`` and ``r2``.
    """
    t = np.asarray(times, dtype=float)
    a = np.asarray(amplitudes, dtype=float)
    lo, hi = window
    sel = (t >= lo) & (t <= hi) & np.isfinite(a) & (a > 0)
    out = {"window": [float(lo), float(hi)], "points": int(sel.sum()), "rate": math.nan,
           "r2": math.nan}
    if out["points"] < MIN_FIT_POINTS:
        return out
    slope, intercept = np.polyfit(t[sel], np.log(a[sel]), 1)
    resid = np.log(a[sel]) - (slope * t[sel] + intercept)
    total = np.sum((np.log(a[sel]) - np.mean(np.log(a[sel]))) ** 2)
    out["rate"] = float(slope)
    out["intercept"] = float(intercept)
    out["r2"] = float(1.0 - np.sum(resid**2) / total) if total > 0 else math.nan
    return out


def self_convergence(curves: dict) -> dict:
    """Differences of amplitude curves between successive resolutions.

    ``curves`` maps resolution -> amplitudes at common output times (NaN
    where a run stopped early). Returns resolutions, mean |difference| of
    each successive pair and the observed orders ln(d_i/d_{i+1})/ln(N_{i+1}/N_i).
    """
    res = sorted(curves)
    diffs = []
    for a, b in zip(res[:-1], res[1:]):
        ca, cb = np.asarray(curves[a], dtype=float), np.asarray(curves[b], dtype=float)
        if ca.shape != cb.shape:
            raise ValueError("amplitude curves must share their output times")
        ok = np.isfinite(ca) & np.isfinite(cb)
        diffs.append(float(np.mean(np.abs(ca[ok] - cb[ok]))) if ok.any() else math.nan)
    orders = []
    for i in range(len(diffs) - 1):
        d1, d2 = diffs[i], diffs[i + 1]
        ratio = res[i + 2] / res[i + 1]
        orders.append(math.log(d1 / d2) / math.log(ratio) if d1 > 0 and d2 > 0 else math.nan)
    return {"resolutions": [int(r) for r in res], "differences": diffs, "orders": orders}


def density_grid(positions, masses, h, kernel: str, cells: int, offset=(0.0, 0.0)) -> np.ndarray:
    """SPH density sum_j m_j W(|x - x_j|, h_j) at the centres of a cells x cells grid
    of the periodic unit box, shifted by ``offset`` (e.g. an advection)."""
    pos = np.asarray(positions, dtype=float) % 1.0
    centres = (np.arange(cells) + 0.5) / cells
    gx, gy = np.meshgrid(centres, centres, indexing="ij")
    grid = np.column_stack(((gx.ravel() + offset[0]) % 1.0, (gy.ravel() + offset[1]) % 1.0))
    support = get_kernel(kernel).support
    reach = support * float(np.max(h))
    if reach >= 0.5:
        raise ValueError("smoothing lengths too large for the periodic unit box")
    tree_p = cKDTree(pos, boxsize=1.0)
    tree_g = cKDTree(grid, boxsize=1.0)
    # query_ball_tree keeps pairs at zero distance (sparse_distance_matrix drops them).
    lists = tree_g.query_ball_tree(tree_p, reach)
    rows = np.repeat(np.arange(len(grid)), [len(near) for near in lists])
    cols = np.fromiter((j for near in lists for j in near), dtype=np.int64, count=rows.size)
    d = grid[rows] - pos[cols]
    d -= np.round(d)  # minimal image in the unit box
    w, _ = kernel_values(kernel, np.hypot(d[:, 0], d[:, 1]), np.asarray(h, dtype=float)[cols], 2)
    rho = np.bincount(rows, weights=np.asarray(masses, dtype=float)[cols] * w,
                      minlength=len(grid))
    return rho.reshape(cells, cells)


def threshold_shape(rho_grid, threshold: float, exact=None) -> dict:
    """Area, perimeter and squareness of {rho > threshold} on the unit-box grid.

    ``exact`` (a boolean grid of the same shape, the region the threshold
    should give) adds ``overlap``, the intersection over union (module notes).
    """
    cells = rho_grid.shape[0]
    centres = (np.arange(cells) + 0.5) / cells
    gen = contourpy.contour_generator(centres, centres, rho_grid.T)
    lines = gen.lines(threshold)
    perimeter = float(sum(np.sum(np.hypot(*np.diff(line, axis=0).T)) for line in lines))
    area = float(np.mean(rho_grid > threshold))
    p_circle = 2.0 * math.sqrt(math.pi * area)
    p_square = 4.0 * math.sqrt(area)
    squareness = (perimeter - p_circle) / (p_square - p_circle) if area > 0 else math.nan
    out = {"area": area, "perimeter": perimeter, "squareness": float(squareness),
           "pieces": len(lines)}
    if exact is not None:
        region, exact = rho_grid > threshold, np.asarray(exact, dtype=bool)
        if exact.shape != region.shape:
            raise ValueError(f"exact region has shape {exact.shape}; the grid is "
                             f"{region.shape}")
        union = np.count_nonzero(region | exact)
        out["overlap"] = (float(np.count_nonzero(region & exact) / union) if union
                          else math.nan)
    return out


def pressure_blip(x, pressure, h, x_contact: float, p_star: float, reach: float = 3.0) -> float:
    """max |P - P*|/P* over particles within ``reach`` h of the contact (module notes)."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return math.nan
    h_c = float(np.asarray(h)[np.argmin(np.abs(x - x_contact))])
    near = np.abs(x - x_contact) < reach * h_c
    if not near.any():
        return math.nan
    return float(np.max(np.abs(np.asarray(pressure)[near] - p_star)) / p_star)


def penetration(y_now, y_start, y0: float) -> dict:
    """RT interface: how far heavy fluid (started above y0) fell below it and light rose above."""
    y_now, y_start = np.asarray(y_now, dtype=float), np.asarray(y_start, dtype=float)
    heavy, light = y_start > y0, y_start <= y0
    return {"spike_depth": float(y0 - np.min(y_now[heavy])) if heavy.any() else math.nan,
            "bubble_height": float(np.max(y_now[light]) - y0) if light.any() else math.nan}
