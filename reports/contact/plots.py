"""Plots of the contact study from stored runs (matplotlib, Agg backend; reports only).

Every plot is written to ``out/plots/contact-<name>.png``; ``runs`` are
:class:`reports.contact.study.StoredRun` objects at the scenes' main resolution.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def make_plots(main, problems: dict, theory: dict, out, null_case=None) -> dict:
    """Write every plot that has data; return {title: path}."""
    out = Path(out) / "plots"
    out.mkdir(parents=True, exist_ok=True)
    plots = {}
    for scene in ("kelvin-helmholtz", "rayleigh-taylor", "rayleigh-taylor-viscous"):
        sel = [r for r in main if r.problem == scene and len(r.times)]
        if sel:
            plots[f"{scene} growth"] = _growth(sel, problems[scene], theory, out)
    if null_case is not None and "series:amplitude" in null_case.arrays:
        plots["null test (lattice)"] = _null(null_case, out)
    sel = [r for r in main if r.problem == "square" and "L1_density" in r.series]
    if sel:
        plots["square L1(rho) against t"] = _square_l1(sel, out)
    for scene in ("square", "square-moving", "kelvin-helmholtz"):
        sel = [r for r in main if r.problem == scene and r.snapshots]
        if sel:
            plots[f"{scene} density maps"] = _maps(sel, scene, out)
    for scene in ("rayleigh-taylor", "rayleigh-taylor-viscous"):
        sel = [r for r in main if r.problem == scene and r.snapshots]
        if sel:
            plots[f"{scene} interface"] = _rt_interface(sel, problems[scene], out)
    sel = [r for r in main if r.problem == "sod" and r.snapshots]
    if sel:
        plots["sod pressure at the contact"] = _sod(sel, problems["sod"], out)
    return plots


def _growth(runs, problem, theory, out) -> str:
    """|fit series| against t per variant, its fit window and linear theory through it."""
    fig, ax = plt.subplots(figsize=(7.0, 4.8))
    lt = theory.get(problem.name, {}).get("rate")
    series = problem.fit_series
    lows = []
    for r in runs:
        if series not in r.series:
            continue
        values = np.abs(np.asarray(r.series[series], dtype=float))
        lows.append(np.nanmin(values[values > 0]) if np.any(values > 0) else 1e-4)
        s = r.record.get("scores", {})
        (line,) = ax.semilogy(r.times, values, lw=1.2,
                              label=f"{r.variant}: {s.get('fit', r.status)}"
                              + (f" {s['growth_ratio']:.2f}x" if s.get("fit") == "growth"
                                 else ""))
        window = s.get("fit_window")
        if window:
            ax.axvspan(window[0], window[1], color=line.get_color(), alpha=0.08, lw=0)
            if lt and s.get("fit") == "growth":
                tw = np.linspace(window[0], window[1], 20)
                a0 = math.exp(s["fit_intercept"] + s["growth_rate"] * window[0])
                ax.semilogy(tw, a0 * np.exp(lt * (tw - window[0])), "--",
                            color=line.get_color(), lw=0.9)
    ax.axhline(problem.linear_limit, color="0.5", lw=0.8, ls=":")
    ax.axvline(problem.fit_start, color="0.5", lw=0.8, ls=":")
    if lt:
        ax.plot([], [], "k--", lw=0.9, label=f"linear theory, rate {lt:.3f} (through each "
                "fit window)")
    ax.set_ylim(bottom=max(1e-5, 0.3 * min(lows)) if lows else 1e-4, top=1.0)
    ax.set_xlabel("t")
    ax.set_ylabel(f"|{series}|")
    ax.set_title(f"{problem.name}: {series} (shaded: fit windows; dotted: transient end "
                 "and saturation)", fontsize=8)
    ax.legend(fontsize=6)
    return _save(fig, out / f"contact-{problem.name}-growth.png")


def _null(case, out) -> str:
    """The null test's amplitude over its seed value, with the tolerance band."""
    t = np.asarray(case.arrays["times"], dtype=float)
    a = np.asarray(case.arrays["series:amplitude"], dtype=float)
    s = case.record.get("scores", {})
    fig, ax = plt.subplots(figsize=(6.0, 3.8))
    ax.plot(t, a / a[0], "b.-", ms=3, label=f"{case.config['kernel']}, eta "
            f"{case.config.get('eta')}, {case.config.get('arrangement', 'lattice')}: max "
            f"dev {s.get('null_test_max_deviation', math.nan):.3f}")
    ax.axhspan(0.9, 1.1, color="g", alpha=0.1, label="tolerance (10 %)")
    ax.set_xlabel("t")
    ax.set_ylabel("M(t) / M(0)")
    ax.set_title("Null test: KH seed in a uniform fluid at rest (exact: 1)", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, out / "contact-null-test.png")


def _square_l1(runs, out) -> str:
    """L1(rho) of the square against t per variant, its time mean dashed: the
    density formulations' square oscillates, so one time scores one phase."""
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for r in runs:
        n = min(len(r.times), len(r.series["L1_density"]))
        (line,) = ax.plot(r.times[:n], r.series["L1_density"][:n], lw=1.2,
                          label=f"{r.variant} ({r.status})")
        mean = r.record.get("scores", {}).get("L1_density_mean")
        if mean is not None and math.isfinite(mean):
            ax.axhline(mean, color=line.get_color(), lw=0.8, ls="--")
    ax.set_xlabel("t")
    ax.set_ylabel("L1(rho) against the exact square")
    ax.set_ylim(bottom=0)
    ax.set_title("Square test: L1(rho) over the run (dashed: time means)", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, out / "contact-square-l1.png")


def _maps(runs, scene, out) -> str:
    labels = sorted({lab for r in runs for lab in r.snapshots},
                    key=lambda s: float(s.split("=")[1]))
    if scene == "kelvin-helmholtz":
        labels = [lab for lab in labels if float(lab.split("=")[1]) > 0] or labels
    fig, axes = plt.subplots(len(labels), len(runs), squeeze=False,
                             figsize=(2.4 * len(runs), 2.4 * len(labels)))
    for j, r in enumerate(runs):
        for i, lab in enumerate(labels):
            ax = axes[i, j]
            snap = r.snapshots.get(lab)
            if snap is None:
                ax.set_axis_off()
                ax.set_title(f"{r.variant}\n{lab}: {r.status}", fontsize=6)
                continue
            pos = snap["positions"] % 1.0 if scene.startswith("square") else snap["positions"]
            ax.scatter(pos[:, 0], pos[:, 1], c=snap["density"], s=1.5, cmap="viridis",
                       vmin=np.min(snap["initial_density"]), vmax=np.max(snap["initial_density"]),
                       linewidths=0)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f"{r.variant}\n{lab}", fontsize=6)
    return _save(fig, out / f"contact-{scene}-density.png")


def _rt_interface(runs, problem, out) -> str:
    labels = sorted({lab for r in runs for lab in r.snapshots},
                    key=lambda s: float(s.split("=")[1]))
    fig, axes = plt.subplots(len(labels), len(runs), squeeze=False,
                             figsize=(1.5 * len(runs), 2.6 * len(labels)))
    for j, r in enumerate(runs):
        for i, lab in enumerate(labels):
            ax = axes[i, j]
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f"{r.variant}\n{lab}", fontsize=5)
            snap = r.snapshots.get(lab)
            if snap is None:
                ax.set_axis_off()
                continue
            live = ~snap["boundary"]
            heavy = snap["initial_y"] > problem.profile.y0
            pos = snap["positions"]
            ax.scatter(pos[live, 0], pos[live, 1], c=np.where(heavy[live], 1.0, 0.0), s=1,
                       cmap="coolwarm", linewidths=0)
            ax.set_xlim(0, problem.width)
            ax.set_ylim(0, 1)
            ax.set_aspect("equal")
    return _save(fig, out / f"contact-{problem.name}-interface.png")


def _sod(runs, problem, out) -> str:
    solver = problem.exact_solver()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    t_end = None
    for r in runs:
        lab = max(r.snapshots, key=lambda k: r.snapshots[k]["time"])
        snap = r.snapshots[lab]
        t_end = snap["time"]
        live = ~snap["boundary"]
        x = snap["positions"][live, 0]
        order = np.argsort(x)
        ax.plot(x[order], snap["pressure"][live][order], ".-", ms=2, lw=0.6, label=r.variant)
    if t_end:
        x_c = problem.x0 + solver.u_star * t_end
        xs = np.linspace(x_c - 0.15, x_c + 0.15, 400)
        ax.plot(xs, solver(xs, t_end).pressure, "k-", lw=1, label="exact")
        ax.axvline(x_c, color="0.6", lw=0.8)
        ax.set_xlim(x_c - 0.15, x_c + 0.15)
        ax.set_ylim(0.8 * solver.p_star, 1.25 * solver.p_star)
    ax.set_xlabel("x")
    ax.set_ylabel("P")
    ax.set_title(f"Sod: pressure across the contact, t = {t_end:g}" if t_end else "Sod")
    ax.legend(fontsize=7)
    return _save(fig, out / "contact-sod-pressure.png")


def _save(fig, path) -> str:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return str(path)
