"""The contact study's section, rendered from stored cases (no solver runs here).

One table scene x metric x variant (scores from each case's record, KH
self-convergence across the KH levels; the metric names are the keys of
``hydroverify contact --json``), the configuration and why it is the
default, the lattice diagnostics (static-mode omega^2, null test, the
omega^2 scan), the growth fits (window, status), the statuses and run
times, the failure messages, linear theory for the unstable scenes, and
the plots. The same function renders ``hydroverify contact``'s
``contact.md`` and the contact section of ``hydroverify report``; links are
relative to ``out``.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

from problems import get_problem
from problems.diagnostics import self_convergence
from reports.contact.study import LATTICE_METHODS, VARIANTS, StoredRun
from reports.render.convergence import Table

METRICS = {
    "kelvin-helmholtz": (
        ("fit", "growth fit: growth, or no growth (< factor e over the window)"),
        ("growth_rate", "fitted growth rate of the mode amplitude"),
        ("linear_rate", "compressible linear rate of the exact profile"),
        ("growth_ratio", "growth rate / linear rate"),
        ("fit_window", "fitted window [t_lo, t_hi]"),
        ("amplitude_end", "mode amplitude at t_end"),
        ("convergence_order", "amplitude self-convergence order (N/4, N/2, N)")),
    "rayleigh-taylor": (
        ("fit", "growth fit of the signed projection (inviscid)"),
        ("growth_rate", "fitted growth rate"), ("linear_rate", "compressible linear rate"),
        ("growth_ratio", "growth rate / linear rate"), ("fit_window", "fitted window"),
        ("spike_depth_end", "spike depth at t_end")),
    "rayleigh-taylor-viscous": (
        ("fit", "growth fit, with artificial viscosity"), ("growth_rate", "fitted rate"),
        ("linear_rate", "compressible linear rate (inviscid)"),
        ("growth_ratio", "growth rate / linear rate"), ("fit_window", "fitted window"),
        ("spike_depth_end", "spike depth at t_end")),
    "square": (
        ("L1_density_t0", "L1(rho) at t = 0"), ("L1_density_end", "L1(rho) at t_end"),
        ("L1_density_mean", "L1(rho), time mean over [0, t_end]"),
        ("L1_density_max", "L1(rho), largest over [0, t_end]"),
        ("area_end", "area of rho > 2.5 at t_end [0.25]"),
        ("perimeter_end", "its perimeter [2]"),
        ("squareness_end", "squareness [1; unbounded: a jagged contour exceeds it]"),
        ("overlap_t0", "overlap with the exact square at t = 0 [1]"),
        ("overlap_end", "overlap with the exact square at t_end [1]")),
    "square-moving": (
        ("L1_density_end", "L1(rho) at t_end"),
        ("L1_density_mean", "L1(rho), time mean over [0, t_end]"),
        ("squareness_end", "squareness [1]"),
        ("overlap_end", "overlap with the exact square at t_end [1]")),
    "sod": (
        ("blip_end", "max abs(P - P*)/P* near the contact at t_end"),
        ("blip_max", "the same, largest for t >= t_end/2")),
}
"""Scene -> (metric key, meaning): the table's rows and the JSON's keys."""


def scores_by_case(runs) -> dict:
    """{(scene, variant, resolution): scores}, with KH self-convergence added."""
    scores = {(r.problem, r.variant, r.resolution): dict(r.record.get("scores", {}),
                                                          status=r.status,
                                                          wall_seconds=r.record.get(
                                                              "wall_seconds"))
              for r in runs}
    curves: dict = {}
    for r in runs:
        if r.problem == "kelvin-helmholtz" and r.completed and "amplitude" in r.series:
            curves.setdefault(r.variant, {})[r.resolution] = r.series["amplitude"]
    for variant, by_res in curves.items():
        if len(by_res) < 3:
            continue
        conv = self_convergence(by_res)
        key = ("kelvin-helmholtz", variant, max(by_res))
        scores[key]["convergence_differences"] = conv["differences"]
        scores[key]["convergence_order"] = conv["orders"][-1]
    return scores


def scene_metrics(scene: str, scores: dict) -> dict:
    """The metrics of one scene and variant, in table order, plus status and run time."""
    out = {"status": scores.get("status", "not run")}
    for key, _ in METRICS.get(scene, ()):
        out[key] = scores.get(key)
    out["wall_seconds"] = scores.get("wall_seconds")
    return out


def linear_theory(scenes) -> dict:
    """Linear-theory rates of the unstable scenes (compressible, incompressible, sharp)."""
    out = {}
    for scene in scenes:
        theory = _theory(get_problem(scene))
        if theory is not None:  # None: a stable scene
            out[scene] = theory
    return out


@functools.cache
def _theory(problem) -> dict | None:
    g = problem.linear_growth()
    if g is None:
        return None
    return {"rate": g.rate, "cells": g.n, "method": g.method,
            "incompressible_rate": problem.linear_growth(compressible=False).rate,
            "sharp_rate": problem.sharp_rate()}


def _cell(value):
    if isinstance(value, list) and len(value) == 2 and all(isinstance(v, (int, float))
                                                           for v in value):
        return f"{value[0]:g}–{value[1]:g}"
    return value


def _table(study, scores) -> Table:
    res = study.scene_resolutions
    variants = list(study.variants)
    rows = []
    for scene in study.scenes:
        got = {v: scene_metrics(scene, scores.get((scene, v, res[scene]), {}))
               for v in variants}
        meaning = dict(METRICS.get(scene, ()), status="run status",
                       wall_seconds="run time [s] (JIT excluded)")
        for key in got[variants[0]]:
            rows.append({"scene": scene, "metric": key, "meaning": meaning[key],
                         **{v: _cell(got[v][key]) for v in variants}})
    return Table(["scene", "metric", "meaning", *variants], rows,
                 "Contact discontinuities: scene x metric x variant",
                 {v: ".4g" for v in variants})


def contact_section(study, cases, out, heading: str = "##") -> str:
    """Markdown of the study from its stored cases (module notes)."""
    from reports.contact.diagnostics_text import configuration_text, fits_text, lattice_text
    from reports.contact.plots import make_plots
    from reports.render.sections import write_table

    out = Path(out)
    contact = [c for c in cases if c.config.get("kind") == "contact"]
    runs = [StoredRun.from_case(c) for c in contact if c.config["method"] not in
            LATTICE_METHODS]
    lattice = {c.config["method"]: c for c in contact if c.config["method"] in LATTICE_METHODS}
    scores = scores_by_case(runs)
    res = study.scene_resolutions
    t_end = {r.problem: r.record.get("t_end") for r in runs if r.record.get("t_end")}
    lines = [f"{heading} {study.name}", "",
             f"Study resolution N = {study.resolution} (scene resolutions: "
             + ", ".join(f"{k} {v}" for k, v in res.items()) + "); end times "
             + ", ".join(f"{k} {v:g}" for k, v in t_end.items()) + ".", ""]
    lines += configuration_text(study, lattice, heading)
    lines += lattice_text(study, lattice, out, heading)
    theory = linear_theory([s for s in study.scenes if s != "sod"])
    for scene, lt in theory.items():
        lines.append(f"* Linear theory, {scene}: compressible growth rate {lt['rate']:.4f} "
                     f"(incompressible {lt['incompressible_rate']:.4f}, sharp interface "
                     f"{lt['sharp_rate']:.4f}; {lt['cells']} cells).")
    table = _table(study, scores)
    paths = write_table(table, out, "contact")
    lines += ["", table.markdown(), " · ".join(f"[{e}]({p.relative_to(out).as_posix()})"
                                               for e, p in paths.items()), ""]
    lines += fits_text(study, scores)
    lines += ["Statuses other than `ok` are named failures; the message of each:", ""]
    failed = [r for r in runs if r.status != "ok"]
    lines += [f"* {r.problem} / {r.variant} / N{r.resolution}: `{r.status}` {r.message}"
              for r in failed] or ["* none"]
    lines += ["", "Variants: " + "; ".join(
        f"`{v}` = {VARIANTS[v][0]}" + (" + " + ", ".join(f"{k}={x}" for k, x in
                                                         VARIANTS[v][1].items())
                                      + " (Price 2008 switch)" if VARIANTS[v][1] else "")
        for v in study.variants),
              "", f"Total run time of the cases {_total(contact):.1f} s (run times exclude "
              "JIT compilation).", "", f"{heading}# Plots", ""]
    main = [r for r in runs if r.resolution == res.get(r.problem)]
    problems = {s: get_problem(s) for s in study.scenes}
    plots = make_plots(main, problems, theory, out, lattice.get("null-test"))
    for title, file in plots.items():
        lines += [f"{heading}## {title}", "",
                  f"![{title}]({Path(file).relative_to(out).as_posix()})", ""]
    return "\n".join(lines) + "\n"


def _total(cases) -> float:
    walls = [c.record.get("wall_seconds") for c in cases]
    return float(sum(w for w in walls if isinstance(w, (int, float)) and math.isfinite(w)))
