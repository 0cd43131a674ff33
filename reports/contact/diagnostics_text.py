"""Text blocks of the contact section: the configuration and why, the lattice
diagnostics, the growth fits. Everything comes from stored cases."""

from __future__ import annotations

import math

from reports.contact.lattice import OMEGA2_FRACTION, SCAN
from reports.render.convergence import Table


def _default(study) -> bool:
    from reports.contact.study import DEFAULT_ARRANGEMENT, DEFAULT_ETA, DEFAULT_KERNEL

    return (study.kernel, study.eta, study.arrangement) == (DEFAULT_KERNEL, DEFAULT_ETA,
                                                            DEFAULT_ARRANGEMENT)


def configuration_text(study, lattice: dict, heading: str) -> list[str]:
    """The configuration, and the measurement it was chosen by."""
    from reports.contact.selection import RULE, choose, glass_note
    from solvers.sph.scheme import SchemeConfig

    scheme = SchemeConfig(kernel=study.kernel, eta=study.eta)
    eta = scheme.resolved_eta(2)
    lines = [f"{heading}# Configuration", "",
             f"Kernel `{study.kernel}`, eta = {eta:g} ({scheme.neighbour_number(2):.0f} "
             f"neighbours in 2-d), arrangement `{study.arrangement}` for every 2-d scene "
             "(the 1-d Sod contact is a lattice). `hydroverify run <scene> --kernel "
             f"{study.kernel} --eta {eta:g}` runs the same configuration.", ""]
    scan = lattice.get("omega2-scan")
    if not _default(study):
        lines += ["This is not the default configuration (chosen with `--kernel`, `--eta` "
                  "or `--arrangement`).", ""]
    if scan is not None and scan.record.get("status") == "ok":
        sigma2 = scan.record["scores"]["sigma2_kh"]
        choice, _ = choose(scan.record["scan"], sigma2)
        said = (f"`{choice[0]}` at eta {choice[1]:g}" if choice else "no candidate")
        lines += [f"The default is chosen by measurement, by the rule: {RULE}. Applied to "
                  f"the omega^2 scan below and the recorded null tests "
                  f"(`reports/contact/selection.py`) it picks {said}. " + glass_note(), ""]
    return lines


def lattice_text(study, lattice: dict, out, heading: str) -> list[str]:
    """The static-mode omega^2, the null test, and the omega^2 scan table."""
    from reports.render.sections import write_table

    lines = [f"{heading}# Lattice diagnostics", ""]
    null = lattice.get("null-test")
    if null is None:
        lines += ["No null-test case (`--no-lattice`, or not run yet).", ""]
    elif null.record.get("status") not in ("ok",) and "scores" not in null.record:
        lines += [f"The null-test case failed: `{null.record.get('status')}`.", ""]
    else:
        s = null.record["scores"]
        bound = OMEGA2_FRACTION * s["sigma2_kh"]
        lines += [
            f"* Static transverse mode (k = 4 pi, displacement along y, N = "
            f"{null.config['resolution']}): omega^2_lattice = {s['omega2']:.4g} on the "
            f"uniform fluid's arrangement (|omega^2| {'<=' if abs(s['omega2']) <= bound else '>'}"
            f" {OMEGA2_FRACTION:g} sigma^2_KH = {bound:.3g}). On the KH scene's own "
            f"arrangement at rest, weighted as the KH mode diagnostic: omega^2 = "
            f"{s['omega2_kh_scene']:.4g} with density-energy (the spurious surface "
            "tension of its density-smoothed contacts) and "
            f"{s.get('omega2_kh_scene_pressure', math.nan):.4g} with pressure-energy. "
            f"sigma^2_KH = {s['sigma2_kh']:.4g}, sigma^2_RT = {s['sigma2_rt']:.4g}.",
            f"* Null test (uniform fluid at rest with the KH seed, density-energy, to t = "
            f"{null.record.get('time_reached', math.nan):g}, status "
            f"`{null.record.get('status')}`): the largest |M(t)/M(0) - 1| is "
            f"{s['null_test_max_deviation']:.4f} -- **{s['null_test']}** (tolerance "
            "0.1).", ""]
    scan = lattice.get("omega2-scan")
    if scan is not None and scan.record.get("status") == "ok":
        rows = scan.record["scan"]
        etas = sorted({r["eta"] for r in rows})
        bound = OMEGA2_FRACTION * scan.record["scores"]["sigma2_kh"]
        table_rows = []
        for kernel in SCAN:
            row = {"kernel": kernel}
            for r in rows:
                if r["kernel"] == kernel:
                    w2 = r["omega2"]
                    mark = " ✓" if isinstance(w2, float) and abs(w2) <= bound else ""
                    row[f"{r['eta']:g}"] = f"{w2:.3g}{mark}"
            table_rows.append(row)
        table = Table(["kernel", *[f"{e:g}" for e in etas]], table_rows,
                      f"omega^2 of the uniform rows against eta (N = "
                      f"{scan.config['resolution']}; ✓: |omega^2| <= {bound:.3g})")
        paths = write_table(table, out, "contact-omega2-scan")
        lines += [table.markdown(), " · ".join(f"[{e}]({p.relative_to(out).as_posix()})"
                                               for e, p in paths.items()), ""]
    return lines


def fits_text(study, scores: dict) -> list[str]:
    """One line per growth fit: status, window, growth factor, why no growth."""
    res = study.scene_resolutions
    lines = []
    for scene in study.scenes:
        if scene not in ("kelvin-helmholtz", "rayleigh-taylor", "rayleigh-taylor-viscous"):
            continue
        for variant in study.variants:
            s = scores.get((scene, variant, res[scene]))
            if not s or "fit" not in s:
                continue
            w = s.get("fit_window")
            where = f"[{w[0]:g}, {w[1]:g}]" if w else "no window"
            grew = s.get("fit_growth_factor")
            text = (f"* {scene} / {variant}: **{s['fit']}** on `{s.get('fit_series')}`, "
                    f"window {where}")
            if isinstance(grew, float) and math.isfinite(grew):
                text += f", rise x{grew:.3g}"
            if s["fit"] == "growth":
                text += f", rate {s['growth_rate']:.4g} = {s['growth_ratio']:.3f} x linear"
            elif s.get("fit_reason"):
                text += f" ({s['fit_reason']})"
            lines.append(text + ".")
    if lines:
        lines = ["Growth fits (after the transient, below saturation, on the longest "
                 "strictly rising run above half the seed; less than a factor e is no "
                 "growth):", "", *lines, ""]
    return lines
