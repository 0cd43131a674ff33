"""Sections of the verification report, rendered from stored cases.

Every function takes ``CaseRecord`` objects (``reports.store``) of one study,
writes its tables (Markdown, CSV, LaTeX) and plots (PNG) under ``out``, and
returns the Markdown text for ``index.md``. Nothing here runs a solver: every
number shown comes from the stored cases.

Public API
----------
group_series(cases) -> dict[tuple, list[dict]]
convergence_section(title, cases, fields, out, stem) -> str
gci_section(title, cases, quantities, out, stem) -> str
work_precision_section(title, points, out, stem, ylabel) -> str
profile_section(problem, cases, out, stem) -> str
summary_tables(cases) -> list[Table]
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from reports.render.convergence import Table, convergence_table, gci_table, observed_orders
from reports.render.work_precision import work_precision_table

FIELD_SYMBOLS = {"density": "ρ", "velocity": "v", "pressure": "P", "internal_energy": "u",
                 "u": "u"}
PROFILE_POINTS = 2000


def write_table(table: Table, out: Path, stem: str) -> dict:
    """Write ``stem``.md/.csv/.tex under ``out/tables``; returns the paths."""
    folder = Path(out) / "tables"
    folder.mkdir(parents=True, exist_ok=True)
    paths = {}
    for ext, text in (("md", table.markdown()), ("csv", table.csv()), ("tex", table.latex())):
        path = folder / f"{stem}.{ext}"
        path.write_text(text, encoding="utf-8")
        paths[ext] = path
    return paths


def _links(paths: dict, out: Path) -> str:
    return " · ".join(f"[{ext}]({Path(p).relative_to(out).as_posix()})"
                      for ext, p in paths.items())


def _entry(case) -> dict:
    rec = case.record
    return {"resolution": case.config["resolution"], "h": rec.get("h"),
            "errors": rec.get("errors", {}), "record": rec, "config": case.config,
            "arrays": case.arrays}


def group_series(cases) -> dict:
    """Cases that differ only in resolution, keyed by the rest of their config."""
    groups: dict = {}
    for case in cases:
        key = tuple(sorted((k, v) for k, v in case.config.items() if k != "resolution"))
        groups.setdefault(key, []).append(case)
    return {k: sorted(v, key=lambda c: c.config["resolution"]) for k, v in groups.items()}


def _method_label(config) -> str:
    label = config["method"]
    if config.get("kernel") not in (None, "cubic-spline"):
        label += f" ({config['kernel']})"
    if config.get("tol") is not None:
        label += f", tol {config['tol']:g}"
    return label


def convergence_section(title, cases, fields, out, stem, show_fields=None) -> str:
    """Convergence tables (one per method and field) and the log–log plot."""
    from reports.render.plots import plot_convergence

    out = Path(out)
    lines, parts = [], []
    show_fields = list(show_fields or fields[:1])
    for i, group in enumerate(group_series(cases).values()):
        label = _method_label(group[0].config)
        ok = [c for c in group if c.record.get("status") == "ok"]
        failed = [c for c in group if c.record.get("status") != "ok"]
        parts.append(f"#### {title} — {label}\n")
        if failed:
            parts.append("Not converged or failed (excluded from the orders): " + ", ".join(
                f"N={c.config['resolution']}: `{c.record.get('status')}`" for c in failed) + "\n")
        series = [_entry(c) for c in ok if c.record.get("h")]
        if len(series) < 2:
            parts.append("Fewer than two successful resolutions: no order.\n")
            continue
        hidden = []
        for fld in fields:
            table = convergence_table(series, [fld], caption=f"{title}, {label}: {fld}")
            paths = write_table(table, out, f"{stem}-{i}-{fld}")
            block = table.markdown() + "\n" + _links(paths, out) + "\n"
            (parts if fld in show_fields else hidden).append(block)
        if hidden:
            parts.append("<details><summary>other fields: " + ", ".join(
                f for f in fields if f not in show_fields) + "</summary>\n\n" + "\n".join(hidden)
                + "\n</details>\n")
        key_field = fields[0]
        lines.append((label, [s["resolution"] for s in series],
                      [s["errors"].get(key_field, {}).get("L1") for s in series]))
    text = [f"### Convergence: {title}\n"]
    if lines:
        png = plot_convergence(lines, out / "plots" / f"{stem}-convergence.png",
                               f"{title}: L1 error of {fields[0]}", f"L1 error ({fields[0]})",
                               slopes=(0.5, 1, 2))
        text.append(f"![{title} convergence]({png.relative_to(out).as_posix()})\n")
    return "\n".join(text + parts)


def gci_section(title, cases, quantities, out, stem) -> str:
    """Richardson extrapolation and GCI over the three finest resolutions, per method.

    ``quantities``: label -> (getter(entry) -> value, exact-or-None).
    """
    rows, columns, formats = [], None, None
    for group in group_series(cases).values():
        ok = [_entry(c) for c in group if c.record.get("status") == "ok" and c.record.get("h")]
        table = gci_table(ok, quantities)
        columns, formats = ["method"] + table.columns, table.formats
        for row in table.rows:
            rows.append({"method": _method_label(group[0].config), **row})
    if not rows:
        return f"### Richardson extrapolation and GCI: {title}\n\nFewer than three " \
               "successful resolutions per method: no GCI.\n"
    table = Table(columns, rows, f"{title}: Richardson extrapolation and GCI (Fs = 1.25, "
                  "three finest resolutions)", formats)
    paths = write_table(table, Path(out), f"{stem}-gci")
    return (f"### Richardson extrapolation and GCI: {title}\n\n" + table.markdown() + "\n"
            + _links(paths, Path(out)) + "\n")


def work_precision_section(title, points, out, stem, ylabel) -> str:
    """The work–precision plot and its table (Pareto-optimal points marked)."""
    from reports.render.plots import plot_work_precision

    out = Path(out)
    head = f"### Work–precision: {title}\n"
    if not points:
        return head + "\nNo successful case with a positive error and time.\n"
    png = plot_work_precision(points, out / "plots" / f"{stem}-work-precision.png",
                              f"{title}", ylabel)
    table = work_precision_table(points, f"{title}: {ylabel} against wall time")
    paths = write_table(table, out, f"{stem}-work-precision")
    return (head + f"\n![{title} work–precision]({png.relative_to(out).as_posix()})\n\n"
            + f"<details><summary>points ({len(points)})</summary>\n\n" + table.markdown()
            + "\n</details>\n\n" + _links(paths, out) + "\n")


def profile_section(problem, cases, out, stem) -> str:
    """Finest successful case per method against the exact solution (1-d SPH)."""
    from reports.render.plots import plot_profiles

    out = Path(out)
    ref = problem.reference()
    text = [f"### Profiles against the exact solution: {problem.name}\n"]
    for group in group_series(cases).values():
        label = _method_label(group[0].config)
        withdata = [c for c in group if "x" in c.arrays]
        if not withdata:
            text.append(f"{label}: no final state stored (statuses: "
                        + ", ".join(f"N={c.config['resolution']} `{c.record.get('status')}`"
                                    for c in group) + ")\n")
            continue
        case = withdata[-1]
        t = case.record["time_reached"]
        x = case.arrays["x"]
        xe = np.linspace(problem.domain[0], problem.domain[1], PROFILE_POINTS, endpoint=False)
        exact = ref(xe, t)
        fields = {f: case.arrays[f] for f in ("density", "velocity", "pressure",
                                               "internal_energy")}
        png = plot_profiles(x, fields, {f: getattr(exact, f) for f in fields},
                            out / "plots" / f"{stem}-{case.config['method']}-profile.png",
                            f"{problem.name}, {label}, N = {case.config['resolution']}, "
                            f"t = {t:.4g}, status {case.record.get('status')}", exact_x=xe)
        text.append(f"![{problem.name} {label} profile]({png.relative_to(out).as_posix()})\n")
    return "\n".join(text)


def _err(rec, fld, norm):
    return rec.get("errors", {}).get(fld, {}).get(norm)


def summary_tables(cases) -> list:
    """One row per case: status, key errors, observed order, time (SPH and elliptic).

    Other kinds (the contact study) have tables of their own and are left out.
    """
    cases = [c for c in cases if c.config["kind"] in ("sph", "elliptic")]
    orders = {}
    for group in group_series(cases).values():
        kind = group[0].config["kind"]
        fld, norm = ("density", "L1") if kind == "sph" else ("u", "L2")
        ok = [c for c in group if c.record.get("h")]
        errs = [_err(c.record, fld, norm) for c in ok]
        for c, p in zip(ok, observed_orders([c.record["h"] for c in ok], errs)):
            orders[id(c)] = p
    sph_rows, ell_rows = [], []
    for case in sorted(cases, key=lambda c: (c.config["kind"], c.config["problem"],
                                             c.config["method"], c.config.get("tol") or 0,
                                             c.config["resolution"])):
        cfg, rec = case.config, case.record
        base = {"problem": cfg["problem"], "method": _method_label(cfg), "N": cfg["resolution"],
                "status": rec.get("status", "missing"), "time [s]": rec.get("wall_seconds"),
                "p": orders.get(id(case))}
        if cfg["kind"] == "sph":
            sph_rows.append({**base, "L1 ρ": _err(rec, "density", "L1"),
                             "L1 v": _err(rec, "velocity", "L1"),
                             "L1 P": _err(rec, "pressure", "L1"), "steps": rec.get("steps")})
        else:
            ell_rows.append({**base, "L2 u": _err(rec, "u", "L2"),
                             "L∞ u": _err(rec, "u", "Linf"),
                             "max err vs discrete": rec.get("true_error_max"),
                             "iterations": rec.get("iterations")})
    fmt = {"time [s]": ".3g", "p": ".2f", "N": "d", "steps": "d", "iterations": "d"}
    sph = Table(["problem", "method", "N", "status", "L1 ρ", "L1 v", "L1 P", "p", "steps",
                 "time [s]"], sph_rows, "SPH cases (p: observed order of L1 ρ against the "
                "previous resolution)", {**fmt, "L1 ρ": ".3e", "L1 v": ".3e", "L1 P": ".3e"})
    ell = Table(["problem", "method", "N", "status", "L2 u", "L∞ u", "max err vs discrete",
                 "p", "iterations", "time [s]"], ell_rows, "Elliptic cases (errors against "
                "the exact continuous solution; p: observed order of L2 u)",
                {**fmt, "L2 u": ".3e", "L∞ u": ".3e", "max err vs discrete": ".3e"})
    return [t for t in (sph, ell) if t.rows]
