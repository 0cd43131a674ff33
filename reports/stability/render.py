"""The stability section, rendered from stored cases (no solver runs here).

Three parts, each from the cases of its part of :class:`StabilityStudy`:

* the catalogue table, problem x variant x kernel -> status (the verdict:
  a named failure, ``inaccurate`` when a stated bound is missed, or ``ok``),
  the headline score against its stated bound, L1 density, energy drift,
  steps, force evaluations, run time; a detail table per problem with every
  score; the failure messages; density profiles against the exact solutions;
* the Gresho convergence study (``reports.render.sections.convergence_section``
  on the azimuthal velocity);
* the block-step comparison: every time-step scheme with its scores, its
  force evaluations and their ratio to the global step's, and its profile.
"""

from __future__ import annotations

import math
from pathlib import Path

from reports.render.convergence import Table

SCORE_LABELS = {
    "shock_radius": "shock radius (rel.)", "peak_density": "peak ρ (rel.)",
    "post_shock_density": "post-shock ρ (rel.)", "wall_heating_dip": "wall-heating dip",
    "density_L1_rel": "L1 ρ / mean ρ", "pressure_L1_rel": "L1 P / P",
    "energy_drift": "energy drift",
}
GRESHO_FIELDS = ("velocity", "density", "pressure", "internal_energy")


def _rec(case) -> dict:
    return case.record


def _l1(rec, fld):
    return rec.get("errors", {}).get(fld, {}).get("L1")


def _headline(problem: str, rec) -> tuple:
    """(score, value, bound): the problem's first stated bound, else L1 of the density."""
    from problems import get_problem

    acc = rec.get("acceptance") or {}
    bounds = acc.get("bounds") or {}
    order = [k for k in get_problem(problem).acceptance() if k in bounds] or list(bounds)
    if order:
        name = order[0]
        return SCORE_LABELS.get(name, name), acc.get("values", {}).get(name), bounds[name]
    return "L1 ρ", _l1(rec, "density"), None


def _status(rec) -> str:
    verdict = rec.get("verdict") or rec.get("status", "missing")
    missed = (rec.get("acceptance") or {}).get("missed") or []
    if verdict == "inaccurate" and missed:
        return "inaccurate (" + ", ".join(SCORE_LABELS.get(m, m) for m in missed) + ")"
    return verdict


def _kernel(cfg) -> str:
    return cfg.get("kernel") or "cubic-spline"


def catalogue_table(cases) -> Table:
    rows = []
    for c in cases:
        cfg, rec = c.config, _rec(c)
        score, value, bound = _headline(cfg["problem"], rec)
        rows.append({"problem": cfg["problem"], "method": cfg["method"], "kernel": _kernel(cfg),
                     "N": cfg["resolution"], "status": _status(rec), "score": score,
                     "value": value, "bound": bound, "L1 ρ": _l1(rec, "density"),
                     "energy drift": rec.get("conservation", {}).get("energy"),
                     "steps": rec.get("steps"), "force evals": rec.get("force_evaluations"),
                     "time [s]": rec.get("wall_seconds")})
    return Table(["problem", "method", "kernel", "N", "status", "score", "value", "bound",
                  "L1 ρ", "energy drift", "steps", "force evals", "time [s]"], rows,
                 "Stability catalogue: status (named failure, `inaccurate` = a stated bound "
                 "missed, or ok), the headline score against its stated bound, cost",
                 {"N": "d", "steps": "d", "force evals": ".3g", "value": ".3g", "bound": ".3g",
                  "L1 ρ": ".3e", "energy drift": ".2e", "time [s]": ".3g"})


def detail_table(problem, cases) -> Table:
    names = []
    for c in cases:
        names += [k for k in _rec(c).get("scores", {}) if k not in names]
    rows = []
    for c in cases:
        rec = _rec(c)
        row = {"method": c.config["method"], "kernel": _kernel(c.config),
               "N": c.config["resolution"], "status": _status(rec),
               **{SCORE_LABELS.get(k, k): rec.get("scores", {}).get(k) for k in names},
               "L1 ρ": _l1(rec, "density"), "L1 v": _l1(rec, "velocity"),
               "L1 P": _l1(rec, "pressure"),
               "energy drift": rec.get("conservation", {}).get("energy")}
        rows.append(row)
    cols = ["method", "kernel", "N", "status", *(SCORE_LABELS.get(k, k) for k in names),
            "L1 ρ", "L1 v", "L1 P", "energy drift"]
    return Table(cols, rows, f"{problem}: every score (signed relative errors; velocity = "
                 "the scored component)", {"N": "d", **{c: ".3g" for c in cols[4:]}})


def block_table(problem, resolution, cases) -> Table:
    by_scheme = {_rec(c).get("steps_scheme", "global"): c for c in cases}
    base = by_scheme.get("global")
    base_fe = _rec(base).get("force_evaluations") if base else None
    rows = []
    for scheme, c in by_scheme.items():
        rec = _rec(c)
        fe = rec.get("force_evaluations")
        scores = rec.get("scores", {})
        rows.append({"time steps": scheme, "status": _status(rec),
                     "shock radius (rel.)": scores.get("shock_radius"),
                     "peak ρ (rel.)": scores.get("peak_density"),
                     "L1 ρ": _l1(rec, "density"), "L1 v": _l1(rec, "velocity"),
                     "energy drift": rec.get("conservation", {}).get("energy"),
                     "steps": rec.get("steps"), "force evals": fe,
                     "vs global": (fe / base_fe) if fe and base_fe else None,
                     "time [s]": rec.get("wall_seconds")})
    return Table(["time steps", "status", "shock radius (rel.)", "peak ρ (rel.)", "L1 ρ",
                  "L1 v", "energy drift", "steps", "force evals", "vs global", "time [s]"],
                 rows, f"{problem}, N = {resolution}, energy contrast 1e6: time-step schemes "
                 "(force evals: particle force evaluations)",
                 {"steps": "d", "force evals": ".4g", "vs global": ".3f", "time [s]": ".3g",
                  "shock radius (rel.)": ".3g", "peak ρ (rel.)": ".3g", "L1 ρ": ".3e",
                  "L1 v": ".3e", "energy drift": ".2e"})


def _by_key(cases) -> dict:
    return {(c.config["problem"], c.config["method"], c.config["resolution"], _kernel(c.config)):
            c for c in cases}


def stability_section(study, cases, out, heading: str = "##") -> str:
    """Markdown of the study from its stored cases (module notes)."""
    from reports.render.sections import convergence_section, write_table
    from reports.stability.plots import profile_figure

    out = Path(out)
    cases = [c for c in cases if c.config.get("kind") == "stability"]
    stored = _by_key(cases)

    def pick(specs):
        keys = [(s.problem, s.method, s.resolution, s.kernel or "cubic-spline") for s in specs]
        return [stored[k] for k in keys if k in stored]

    def links(paths):
        return " · ".join(f"[{e}]({p.relative_to(out).as_posix()})" for e, p in paths.items())

    lines = [f"{heading} {study.name}", "",
             f"Budget `{study.budget_label}`. Every case ends with a named status or is scored "
             "against its exact solution; a case whose run is `ok` but misses a stated bound "
             "is `inaccurate`. Step budget per case: 200000 steps (`max-steps` beyond). The "
             "pairing and lattice-stability map is not part of this section (it is built "
             "with the lattice ω² test of the contact comparison).", ""]
    if study.plan.note:
        lines += [study.plan.note, ""]
    table_cases = pick(study.table_specs())
    if table_cases:
        table = catalogue_table(table_cases)
        lines += [table.markdown(), links(write_table(table, out, "stability")), ""]
        failed = [c for c in table_cases if _rec(c).get("status") != "ok"]
        lines += ["Named failures:", ""] + [
            f"* {c.config['problem']} / {c.config['method']} / N={c.config['resolution']}: "
            f"`{_rec(c).get('status')}` {_rec(c).get('message', '')}" for c in failed] \
            + (["* none"] if not failed else []) + [""]
        problems = list(dict.fromkeys(c.config["problem"] for c in table_cases))
        details = []
        for i, p in enumerate(problems):
            group = [c for c in table_cases if c.config["problem"] == p]
            t = detail_table(p, group)
            details.append(t.markdown() + links(write_table(t, out, f"stability-{i}")) + "\n")
        lines += ["<details><summary>every score, per problem</summary>", "", *details,
                  "</details>", "", f"{heading}# Profiles against the exact solutions", ""]
        for p in problems:
            group = [c for c in table_cases if c.config["problem"] == p]
            png = profile_figure(p, group, out / "plots" / f"stability-{p}.png")
            if png is not None:
                lines += [f"![{p}]({png.relative_to(out).as_posix()})", ""]
    gresho = pick(study.gresho_specs())
    if gresho:
        lines += [f"{heading}# Gresho-Chan vortex: L1 of the azimuthal velocity against N",
                  "", convergence_section("gresho", gresho, list(GRESHO_FIELDS), out,
                                          "stability-gresho"), ""]
    block = pick(study.block_specs())
    if block:
        lines += [f"{heading}# Individual block time steps on Sedov (energy contrast 1e6)", "",
                  "Global steps (the default); power-of-two block steps without the limiter "
                  "(expected to fail); with the Saitoh & Makino (2009) limiter (factor 4) but "
                  "no wake-up; with the limiter and wake-up. *force evals* counts particle "
                  "force evaluations (the cost a production code pays); *vs global* is their "
                  "ratio to the global step's.", ""]
        for i, (p, n) in enumerate(dict.fromkeys((c.config["problem"], c.config["resolution"])
                                                 for c in block)):
            group = [c for c in block if (c.config["problem"], c.config["resolution"]) == (p, n)]
            t = block_table(p, n, group)
            lines += [t.markdown(), links(write_table(t, out, f"stability-block-{i}")), ""]
            png = profile_figure(p, group, out / "plots" / f"stability-block-{p}-{n}.png")
            if png is not None:
                lines += [f"![{p} block steps]({png.relative_to(out).as_posix()})", ""]
    walls = [_rec(c).get("wall_seconds") for c in cases]
    total = sum(w for w in walls if isinstance(w, (int, float)) and math.isfinite(w))
    lines += [f"Total run time of the stability cases {total:.1f} s (JIT compilation "
              "excluded).", ""]
    return "\n".join(lines) + "\n"
