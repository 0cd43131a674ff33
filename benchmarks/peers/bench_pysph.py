"""hydroverify against PySPH, side by side: Sod and Kelvin-Helmholtz.

PySPH (``pip install pysph``) is an optional dependency: without it this
script prints that it is skipped and exits 0, and ``pytest benchmarks/peers``
skips its test. Usage, from the repository root::

    python -m benchmarks.peers.bench_pysph [--sod-n 640] [--kh-n 64] [--kh-t-end 2]

Both codes run the same scenes with the same particle numbers and end time:

* Sod (gamma = 1.4, t = 0.15): N particles in the left half (N/8 in the
  right), PySPH's own ``SodShockTube`` example (scheme ``mpm``, its adaptive
  GADGET-like SPH) against hydroverify's ``sod`` (density-energy, cubic
  spline); L1 density error against the exact Riemann solution on each
  code's particles in the same scored region.
* Kelvin-Helmholtz (McNally et al. 2012, which PySPH's example also follows):
  hydroverify's initial particles (``kelvin-helmholtz`` at resolution N)
  are handed to PySPH's ``KHInstability`` (scheme ``mpm``). The flow has no
  pointwise exact solution, so the table shows the McNally mode amplitude
  at t_end of both (same diagnostic), in the error column.

The table gives wall time (set-up included, compilation excluded for
hydroverify; PySPH's Cython build of the scheme is excluded by running each
PySPH case once before timing when ``--warm`` is given) and the error.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import tempfile
import time

import numpy as np


def have_pysph() -> bool:
    """Whether PySPH can be imported."""
    return importlib.util.find_spec("pysph") is not None


def ours_sod(n: int, t_end: float) -> tuple[float, float, int]:
    """(wall s, L1 density, particles) of hydroverify's Sod."""
    from problems.catalogue import get_problem
    from reports.runners.sph import run_case

    result = run_case(get_problem("sod"), "density-energy", n, t_end=t_end)
    return result.wall_seconds, result.errors["density"], result.n_particles


def sod_l1(x: np.ndarray, rho: np.ndarray, t_end: float) -> float:
    """L1 density error of particles (x, rho) in hydroverify's scored Sod region."""
    from problems.catalogue import get_problem
    from reference.riemann import ExactRiemann

    sod = get_problem("sod")
    pos = x[:, None]
    mask = sod.score_mask(pos, np.zeros(x.size, dtype=bool), t_end)
    exact = ExactRiemann(sod.left, sod.right, sod.gamma, sod.x0)(x[mask], t_end).density
    return float(np.mean(np.abs(rho[mask] - exact)))


def pysph_sod(n: int, t_end: float) -> tuple[float, float, int]:
    """(wall s, L1 density, particles) of PySPH's SodShockTube example."""
    from pysph.examples.gas_dynamics.sod_shocktube import SodShockTube

    with tempfile.TemporaryDirectory() as out:
        app = SodShockTube(output_dir=out)
        t0 = time.perf_counter()
        app.run(["--nl", str(n), "--tf", str(t_end), "--scheme", "mpm",
                 "--disable-output", "-q"])
        wall = time.perf_counter() - t0
        fluid = app.particles[0]
        l1 = sod_l1(np.asarray(fluid.x), np.asarray(fluid.rho), t_end)
        return wall, l1, fluid.get_number_of_particles()


def _kh_amplitude(problem, pos, vy, vol) -> float:
    from problems.diagnostics import mode_amplitude

    return float(mode_amplitude(pos, vy, vol, problem.wavenumber, problem.interfaces, 1.0))


def ours_kh(n: int, t_end: float) -> tuple[float, float, int]:
    """(wall s, mode amplitude at t_end, particles) of hydroverify's KH."""
    from problems.catalogue import get_problem
    from reports.runners.sph import run_scene, scheme_for

    problem = get_problem("kelvin-helmholtz").with_t_end(t_end)
    run = run_scene(problem, scheme_for(problem, "pressure-energy", "cubic-spline"), n)
    sim = run.sim
    amp = _kh_amplitude(problem, sim.positions(), sim.velocities()[:, 1], sim.mass / sim.rho)
    return run.wall_seconds, amp, sim.n


def pysph_kh(n: int, t_end: float) -> tuple[float, float, int]:
    """(wall s, mode amplitude at t_end, particles) of PySPH's KH on our particles."""
    from pysph.base.utils import get_particle_array
    from pysph.examples.gas_dynamics.kelvin_helmholtz_instability import KHInstability

    from problems.catalogue import get_problem

    problem = get_problem("kelvin-helmholtz")
    ps = problem.initial_state(n)

    class SameParticles(KHInstability):
        def create_particles(self):
            rho = ps.density
            fluid = get_particle_array(
                name="fluid", x=ps.positions[:, 0], y=ps.positions[:, 1],
                u=ps.velocities[:, 0], v=ps.velocities[:, 1], rho=rho,
                p=problem.pressure, e=ps.internal_energy, m=ps.masses, h=ps.h, h0=ps.h)
            self.scheme.setup_properties([fluid])
            return [fluid]

    with tempfile.TemporaryDirectory() as out:
        app = SameParticles(output_dir=out)
        t0 = time.perf_counter()
        app.run(["--tf", str(t_end), "--scheme", "mpm", "--disable-output", "-q"])
        wall = time.perf_counter() - t0
        f = app.particles[0]
        pos = np.column_stack((np.asarray(f.x), np.asarray(f.y)))
        amp = _kh_amplitude(problem, pos, np.asarray(f.v), np.asarray(f.m) / np.asarray(f.rho))
        return wall, amp, f.get_number_of_particles()


def table(rows) -> str:
    """A Markdown table of (code, problem, N, t_end, wall s, error label, error)."""
    out = ["| code | problem | particles | t_end | wall s | metric | value |",
           "|---|---|---|---|---|---|---|"]
    out += [f"| {c} | {p} | {n} | {t:g} | {w:.3f} | {m} | {e:.4g} |"
            for c, p, n, t, w, m, e in rows]
    return "\n".join(out)


def main(argv=None) -> int:
    """Run both codes and print the table (exit 0 with a note without PySPH)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sod-n", type=int, default=640)
    ap.add_argument("--sod-t-end", type=float, default=0.15)
    ap.add_argument("--kh-n", type=int, default=64)
    ap.add_argument("--kh-t-end", type=float, default=2.0)
    ap.add_argument("--warm", action="store_true", help="run each PySPH case once untimed")
    args = ap.parse_args(argv)
    if not have_pysph():
        print("PySPH is not installed (pip install pysph): side-by-side skipped.")
        return 0
    if args.warm:
        pysph_sod(args.sod_n, 1e-3)
        pysph_kh(args.kh_n, 1e-3)
    rows = []
    for code, fn in (("hydroverify", ours_sod), ("PySPH", pysph_sod)):
        wall, err, n = fn(args.sod_n, args.sod_t_end)
        rows.append((code, "sod", n, args.sod_t_end, wall, "L1 density", err))
    for code, fn in (("hydroverify", ours_kh), ("PySPH", pysph_kh)):
        wall, amp, n = fn(args.kh_n, args.kh_t_end)
        rows.append((code, "kelvin-helmholtz", n, args.kh_t_end, wall, "mode amplitude", amp))
    print(table(rows))
    return 0


def test_side_by_side_runs():
    """pytest entry: skipped unless PySPH is installed (short runs)."""
    import pytest

    pytest.importorskip("pysph")
    assert main(["--sod-n", "80", "--sod-t-end", "0.02", "--kh-n", "16",
                 "--kh-t-end", "0.02"]) == 0


if __name__ == "__main__":
    sys.exit(main())
