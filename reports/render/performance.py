"""The report's performance section: SPH step cost against N, serial and threaded.

Rendered from :class:`reports.performance.StepCost` records: a benchmark
JSON (``hydroverify report --performance FILE``; ``python -m
benchmarks.sph_scaling --json FILE`` writes one) or, without one, the quick
sweep of :func:`reports.performance.sweep` run by the report itself.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (backend first)

from reports.render.convergence import Table  # noqa: E402

DPI = 110


def plot_scaling(records, path) -> Path:
    """µs per particle-step against N on log-x axes, one line per (config, threads)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    keys = sorted({(r.dim, r.kernel, r.eta, r.threads) for r in records})
    for i, (dim, kernel, eta, threads) in enumerate(keys):
        pts = sorted((r.n, r.us_wall) for r in records
                     if (r.dim, r.kernel, r.eta, r.threads) == (dim, kernel, eta, threads))
        style = "o-" if threads == 1 else "s--"
        ax.semilogx([p[0] for p in pts], [p[1] for p in pts], style,
                    color=f"C{(i // 2) % 10}",
                    label=f"{dim}-d {kernel} η={eta:g}, {threads} thread"
                          + ("s" if threads > 1 else ""))
    ax.set_xlabel("particles N")
    ax.set_ylabel("µs per particle-step (wall)")
    ax.set_ylim(bottom=0)
    ax.set_title("SPH step cost (mean over steps, rebuilds included)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def scaling_table(records) -> Table:
    """One row per record: N, threads, µs per particle-step (CPU and wall), ns/neighbour."""
    rows = [{"config": f"{r.dim}-d {r.kernel} η={r.eta:g}", "N": r.n, "threads": r.threads,
             "neighbours": r.neighbours, "µs/step CPU": r.us_cpu, "µs/step wall": r.us_wall,
             "ns/neighbour CPU": r.ns_per_neighbour_cpu,
             "ns/neighbour wall": r.ns_per_neighbour_wall, "rebuilds": r.rebuilds,
             "steps": r.steps, "load": r.load_average}
            for r in sorted(records, key=lambda r: (r.dim, r.kernel, r.eta, r.threads, r.n))]
    cols = ["config", "N", "threads", "neighbours", "µs/step CPU", "µs/step wall",
            "ns/neighbour CPU", "ns/neighbour wall", "rebuilds", "steps", "load"]
    fmt = {"neighbours": ".1f", "µs/step CPU": ".3g", "µs/step wall": ".3g",
           "ns/neighbour CPU": ".3g", "ns/neighbour wall": ".3g", "load": ".2f"}
    return Table(cols, rows, "SPH step cost per particle (pressure-entropy, jittered "
                 "periodic lattice, random velocities 0.1)", fmt)


def performance_section(records, out, source: str) -> str:
    """Markdown of the performance section; writes its plot and tables under ``out``."""
    from reports.render.sections import write_table

    out = Path(out)
    if not records:
        return "## Performance\n\nNo step-cost records.\n"
    plot = plot_scaling(records, out / "plots" / "performance-scaling.png")
    table = scaling_table(records)
    paths = write_table(table, out, "performance")
    links = " · ".join(f"[{e}]({p.relative_to(out).as_posix()})" for e, p in paths.items())
    return ("## Performance\n\n"
            f"Source: {source}. CPU is the calling thread's CPU time (one thread; "
            "little disturbed by other load), wall is elapsed time (the only clock "
            "that shows what threads gain); `load` is the 1-minute load average "
            "when measured. Compilation is excluded (loops loaded from cache first).\n\n"
            f"![step cost against N]({plot.relative_to(out).as_posix()})\n\n"
            + targets_markdown(records) + "\n"
            + table.markdown() + "\n" + links + "\n")


def targets_markdown(records) -> str:
    """Issue 10's step-cost targets, each met / missed / not measured, from the records."""
    from reports.performance import measured_under_load, target_verdicts

    lines = ["**Targets (issue 10; serial on a quiet machine)**", ""]
    lines += [f"* {v['target']}: {v['measured']} — **{v['verdict']}**"
              for v in target_verdicts(records)]
    if measured_under_load(records):
        lines += ["", "Some points were measured with the load average above the cores: "
                      "their wall times and speed-ups overstate the cost, so these "
                      "verdicts are not a quiet machine's."]
    return "\n".join(lines) + "\n"
