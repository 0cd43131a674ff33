"""Profile plots of the stability study: particle values against the exact solution.

One panel per case: the scored field (density; the azimuthal velocity for
the Gresho vortex) of every live particle against radius (x in 1-d), with
the exact solution at the case's final time as a line.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from reports.render.plots import DPI, plt

FIELD_OF = {"gresho": ("velocity", "v_φ")}
MAX_POINTS = 20000


def profile_figure(problem_name: str, cases, path) -> Path | None:
    """The figure of one problem's cases (None when no case stored its particles)."""
    from problems import get_problem

    cases = [c for c in cases if "coord" in c.arrays]
    if not cases:
        return None
    problem = get_problem(problem_name)
    field, label = FIELD_OF.get(problem_name, ("density", "ρ"))
    ncol = min(4, len(cases))
    nrow = math.ceil(len(cases) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 3.0 * nrow), squeeze=False)
    ref = problem.reference()
    for ax, case in zip(axes.ravel(), cases):
        coord = np.asarray(case.arrays["coord"])
        values = np.asarray(case.arrays[field])
        if coord.size > MAX_POINTS:  # thin the scatter, evenly
            keep = np.linspace(0, coord.size - 1, MAX_POINTS).astype(int)
            coord, values = coord[keep], values[keep]
        ax.plot(coord, values, ".", ms=1.5, alpha=0.6, label="SPH")
        t = case.record.get("time_reached") or 0.0
        lo, hi = (float(coord.min()), float(coord.max())) if coord.size else (0.0, 1.0)
        if problem.dim > 1:
            lo = 0.0
        grid = np.linspace(lo, hi, 2000)
        if ref is not None and t > 0:
            exact = ref(grid if problem.dim == 1 else grid, t)
            ax.plot(grid, getattr(exact, field), "k-", lw=1, label="exact")
        cfg = case.config
        kern = "" if cfg.get("kernel") in (None, "cubic-spline") else f", {cfg['kernel']}"
        ax.set_title(f"{cfg['method']}{kern}\nN={cfg['resolution']}: "
                     f"{case.record.get('verdict', case.record.get('status'))}", fontsize=8)
        ax.set_xlabel("x" if problem.dim == 1 else "r")
        ax.set_ylabel(label)
        ax.tick_params(labelsize=7)
    for ax in axes.ravel()[len(cases):]:
        ax.set_visible(False)
    fig.suptitle(f"{problem_name} at t = {cases[0].record.get('t_end', 0):.4g}", fontsize=10)
    # A fixed layout: tight_layout costs more than the drawing for a grid of panels.
    fig.subplots_adjust(left=0.08 / ncol ** 0.5, right=0.98, bottom=0.16 / nrow ** 0.5,
                        top=1.0 - 0.2 / nrow, wspace=0.35, hspace=0.6)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path
