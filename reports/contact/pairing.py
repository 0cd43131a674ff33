"""The pairing and lattice-stability map as a study of the report (issue 11, item 4).

Cases (kind ``contact``, problem ``pairing``, method ``<dim>d``, resolution
the lattice cells per side, ``kernel``, ``eta``): one
:func:`problems.arrangements.pairing.pairing_cell` each, stored like every
case. The section plots, per dimension, the smallest pair distance after
the relaxation (over the mean spacing) and the lattice's restoring omega^2
(in units of (c k)^2) against eta for every kernel, and tabulates them.
At the quick budget cells whose work (particles x neighbours) exceeds
``QUICK_WORK`` are left out and listed (the large-eta 3-d cells cost up to
an hour each); ``--full`` runs them all.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from reports.store.cases import CaseSpec

QUICK_WORK = 1.5e5
"""Largest particles x neighbours of a quick-budget cell."""


@dataclass(frozen=True)
class PairingStudy:
    """Every kernel x eta x dimension of the map (module notes)."""

    full: bool = False

    kind = "pairing"  # its cases are contact-kind cases (problem "pairing")
    purpose = "pairing"
    problem = "pairing"

    @property
    def name(self) -> str:
        return "Pairing and lattice stability map"

    def cells(self) -> tuple[list, list]:
        """(kept, skipped) lists of (kernel, eta, dim)."""
        from problems.arrangements.pairing import DIMS, ETAS, work
        from solvers.sph.kernels import KERNELS

        kept, skipped = [], []
        for dim in DIMS:
            for kernel in KERNELS:
                for eta in ETAS:
                    heavy = not self.full and work(kernel, eta, dim) > QUICK_WORK
                    (skipped if heavy else kept).append((kernel, eta, dim))
        return kept, skipped

    def specs(self) -> list[CaseSpec]:
        from problems.arrangements.pairing import cells_for

        return [CaseSpec("contact", "pairing", f"{dim}d", cells_for(k, eta, dim), kernel=k,
                         eta=eta) for k, eta, dim in self.cells()[0]]

    def prepare(self, store) -> None:
        """Nothing to prepare."""

    def section(self, cases, out, heading: str = "##") -> str:
        """The map: plot and table from the stored cases."""
        from reports.render.convergence import Table
        from reports.render.sections import write_table

        out = Path(out)
        rows = []
        for c in cases:
            r = c.record.get("pairing")
            if r is None:
                rows.append({"kernel": c.config["kernel"], "eta": c.config["eta"],
                             "dim": int(c.config["method"][0]),
                             "status": c.record.get("status")})
            else:
                rows.append({**r, "status": c.record.get("status")})
        text = [f"{heading} {self.name}", "",
                "Each cell relaxes a jittered (0.1 spacing) periodic cubic lattice for up to "
                "200 damped SPH steps at uniform pressure and reports the smallest pair "
                "distance over the mean spacing (below 0.5: **paired**), and the static "
                "mode test's omega^2 of the unjittered lattice for the box's longest wave, "
                "in units of (c_T k)^2 with c_T^2 = P/rho (transverse in 2-d/3-d, "
                "continuum 0; longitudinal in 1-d, continuum 1). Expectation (Dehnen & Aly "
                "2012): B-splines pair beyond some eta, Wendland kernels never.", ""]
        paired = sorted({(r["kernel"], r["dim"]) for r in rows if r.get("paired")})
        first = {}
        for r in sorted((r for r in rows if r.get("paired")), key=lambda r: r["eta"]):
            first.setdefault((r["kernel"], r["dim"]), r["eta"])
        text.append("Measured: " + ("; ".join(f"{k} pairs in {d}-d from eta {first[(k, d)]:g}"
                                                for k, d in paired) or "no cell paired")
                    + ". Kernels that never paired: " + ", ".join(sorted(
                        {r["kernel"] for r in rows} - {k for k, _ in paired})) + ".\n")
        if rows:
            png = _plot(rows, out / "plots" / "pairing-map.png")
            text.append(f"![pairing map]({png.relative_to(out).as_posix()})\n")
        table = Table(["kernel", "dim", "eta", "cells", "min_pair", "paired", "omega2",
                       "steps", "status"],
                      sorted(rows, key=lambda r: (r["dim"], r["kernel"], r["eta"])),
                      "Pairing map (min_pair in mean spacings; omega2 in (c k)^2)",
                      {"eta": "g", "min_pair": ".3f", "omega2": ".3g", "cells": "d",
                       "dim": "d", "steps": "d"})
        paths = write_table(table, out, "pairing-map")
        text.append("<details><summary>table</summary>\n\n" + table.markdown()
                    + "\n</details>\n\n" + " · ".join(
                        f"[{e}]({p.relative_to(out).as_posix()})" for e, p in paths.items())
                    + "\n")
        skipped = self.cells()[1]
        if skipped:
            text.append(f"Left out at the quick budget ({len(skipped)} cells with particles x "
                        f"neighbours > {QUICK_WORK:.2g}; `--full` runs them): "
                        + ", ".join(f"{k} {e:g} {d}-d" for k, e, d in skipped) + ".\n")
        return "\n".join(text)


def run_pairing_case(spec) -> dict:
    """One cell of the map (``CaseSpec("contact", "pairing", "<dim>d", cells, ...)``)."""
    from problems.arrangements.pairing import pairing_cell

    dim = int(spec.method[0])
    r = pairing_cell(spec.kernel, spec.eta, dim, cells=spec.resolution)
    return {"record": {"status": r.relax_status, "pairing": r.as_dict(), "errors": {}},
            "arrays": {}}


def _plot(rows, path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    dims = sorted({r["dim"] for r in rows})
    kernels = sorted({r["kernel"] for r in rows})
    fig, axes = plt.subplots(2, len(dims), figsize=(4.2 * len(dims), 6.4), squeeze=False)
    for j, dim in enumerate(dims):
        for kernel in kernels:
            pts = sorted((r["eta"], r.get("min_pair", math.nan), r.get("omega2", math.nan))
                         for r in rows if r["dim"] == dim and r["kernel"] == kernel)
            if not pts:
                continue
            eta, dmin, w2 = zip(*pts)
            style = "-" if kernel.startswith("wendland") else "--"
            axes[0, j].plot(eta, dmin, style, marker="o", ms=3, label=kernel)
            axes[1, j].plot(eta, w2, style, marker="o", ms=3, label=kernel)
        axes[0, j].axhline(0.5, color="0.5", lw=0.8, ls=":")
        axes[0, j].set_title(f"{dim}-d: smallest pair distance", fontsize=9)
        axes[0, j].set_ylim(0, 1.1)
        axes[1, j].axhline(0.0 if dim > 1 else 1.0, color="0.5", lw=0.8, ls=":")
        axes[1, j].set_title(f"{dim}-d: lattice omega^2 / (c k)^2", fontsize=9)
        axes[1, j].set_yscale("symlog", linthresh=1e-4)
        axes[1, j].set_xlabel("eta")
    axes[0, 0].set_ylabel("min pair distance / spacing")
    axes[0, 0].legend(fontsize=6)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
