"""The stability study: SPH on stiff and extreme scenes, as a study in the result store.

Cases (kind ``stability``) are problem x variant x resolution (x kernel):
the variant is a formulation, optionally followed by a time-step scheme of
``STEP_VARIANTS`` (``density-energy+block+limiter``). They run through the
one SPH runner (``reports.runners.sph.run_scene``) with a step budget
(``MAX_STEPS``: a run that would need more ends ``max-steps``, never hangs),
are stored and resumed like every other case, and the section is rendered
from the stored data (:mod:`reports.stability.render`).

Budgets (:data:`BUDGETS`, quick and ``--full``)
-------------------------------------------------
The quick budget (about a minute of CPU on two cores) runs the 3-d blast at
N = 16 only, which does not resolve its shell, and leaves the 3-d implosion to
``--full`` (N = 24): at the N <= 16 a quick budget affords, the spherical Noh
shell does not form (measured at N = 16: post-shock density -66 %, shock
radius +40 %, 160 s of CPU).

* the catalogue table: Sedov 2-d/3-d, Noh 2-d/3-d, the extreme states and the
  Gresho vortex, for the formulations each budget lists;
* the Gresho convergence study (L1 of v_phi against N, observed orders),
  with a Wendland kernel beside M4 (the kernel matters there: Dehnen & Aly
  2012);
* the block-step comparison on Sedov with an energy contrast of 1e6: global
  steps, block steps without the limiter, with the limiter but no wake-up,
  and with both, with the force evaluations each needs.

Not here: the pairing and lattice-stability map (issue 11 item 4) is built
with the lattice omega^2 test of the contact issue.

Stored per case: the record (status, verdict, scores, acceptance, errors,
cost, force evaluations, conservation) and the arrays ``coord`` (radius, or
x in 1-d), ``density``, ``velocity`` (the scored component), ``pressure`` of
the live particles.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from reports.store.cases import CaseSpec

FORMULATIONS = ("density-energy", "density-entropy", "pressure-entropy", "pressure-energy")
MAX_STEPS = 200_000
"""Step budget of one case: beyond it the run ends with ``max-steps``."""


def step_variants() -> dict:
    """Time-step scheme label -> ``BlockSteps`` options (None: the global step)."""
    from solvers.sph.block_steps import BlockSteps

    return {"global": None,
            "block": BlockSteps(limiter=None, wakeup=False),
            "block+limiter-no-wakeup": BlockSteps(limiter=4.0, wakeup=False),
            "block+limiter": BlockSteps(limiter=4.0, wakeup=True)}


STEP_LABELS = ("global", "block", "block+limiter-no-wakeup", "block+limiter")


def parse_variant(label: str) -> tuple[str, str]:
    """``"<formulation>[+<step scheme>]"`` -> (formulation, step scheme label)."""
    for form in FORMULATIONS:
        if label == form:
            return form, "global"
        if label.startswith(form + "+") and label[len(form) + 1:] in STEP_LABELS:
            return form, label[len(form) + 1:]
    raise ValueError(f"unknown stability variant {label!r}: a formulation "
                     f"({', '.join(FORMULATIONS)}), optionally +{'|+'.join(STEP_LABELS[1:])}")


@dataclass(frozen=True)
class Budget:
    """What one budget runs (module notes)."""

    table: tuple  # (problem, resolution, formulations, kernels)
    gresho: tuple  # resolutions of the convergence study
    gresho_runs: tuple  # (formulation, kernel)
    block: tuple  # (problem, resolution) of the block-step comparison
    note: str = ""  # what the budget leaves out, for the section


_TUBES = ("strong-shock-1e6", "strong-shock-1e10", "near-vacuum", "vacuum-u20",
          "cold-collision")

BUDGETS = {
    "quick": Budget(
        table=(("sedov-2d", 32, FORMULATIONS, ("cubic-spline",)),
               ("sedov-3d", 16, ("density-energy", "pressure-energy"), ("cubic-spline",)),
               ("noh-2d", 24, ("density-energy", "pressure-energy"), ("cubic-spline",)),
               *((t, 200, FORMULATIONS, ("cubic-spline",)) for t in _TUBES),
               ("contact-1e3", 64, FORMULATIONS, ("cubic-spline",))),
        gresho=(16, 32),
        gresho_runs=(("density-energy", "cubic-spline"), ("pressure-energy", "cubic-spline"),
                     ("density-energy", "wendland-c4")),
        block=(("sedov-2d", 32),),
        note=("Quick budget: the 3-d blast runs at N = 16, which does not resolve its shell "
              "(read its row as a stability check, not an accuracy one); the 3-d Noh "
              "implosion runs with `--full` only (N = 24): at N = 16 its shell does not form "
              "(post-shock density -66 %, shock radius +40 %, measured), and N = 24 costs "
              "tens of CPU minutes.")),
    "full": Budget(
        table=(("sedov-2d", 128, FORMULATIONS, ("cubic-spline", "wendland-c4")),
               ("sedov-3d", 32, FORMULATIONS, ("cubic-spline",)),
               ("noh-2d", 64, FORMULATIONS, ("cubic-spline", "wendland-c4")),
               ("noh-3d", 24, ("density-energy", "pressure-energy"), ("cubic-spline",)),
               *((t, 800, FORMULATIONS, ("cubic-spline", "wendland-c4")) for t in _TUBES),
               ("contact-1e3", 256, FORMULATIONS, ("cubic-spline", "wendland-c4"))),
        gresho=(16, 32, 64, 128),
        gresho_runs=tuple((f, k) for f in FORMULATIONS for k in ("cubic-spline",
                                                                   "wendland-c4")),
        block=(("sedov-2d", 128), ("sedov-3d", 32))),
}


@dataclass(frozen=True)
class StabilityStudy:
    """The stability study at a budget (module notes).

    Parameters
    ----------
    budget : {"quick", "full"} or Budget
    t_end : tuple of (problem, float)
        End-time overrides (short test runs).
    parts : tuple of str
        Any of "table", "gresho", "block".
    """

    budget: str = "quick"
    t_end: tuple = field(default=())
    parts: tuple = ("table", "gresho", "block")

    kind = "stability"
    purpose = "stability"

    def __post_init__(self):
        if not isinstance(self.budget, Budget) and self.budget not in BUDGETS:
            raise ValueError(f"unknown budget {self.budget!r}; known: {', '.join(BUDGETS)}")
        bad = [p for p in self.parts if p not in ("table", "gresho", "block")]
        if bad or not self.parts:
            raise ValueError(f"unknown part(s) {bad}; known: table, gresho, block")

    @property
    def name(self) -> str:
        return "Stability: stiff and extreme SPH scenes"

    @property
    def plan(self) -> Budget:
        """The :class:`Budget` in force."""
        return self.budget if isinstance(self.budget, Budget) else BUDGETS[self.budget]

    @property
    def budget_label(self) -> str:
        return self.budget if isinstance(self.budget, str) else "custom"

    def _spec(self, problem, variant, n, kernel) -> CaseSpec:
        return CaseSpec("stability", problem, variant, n, kernel=kernel,
                        t_end=dict(self.t_end).get(problem))

    def table_specs(self) -> list[CaseSpec]:
        b = self.plan
        return [self._spec(p, f, n, k) for p, n, forms, kernels in b.table
                for f in forms for k in kernels] if "table" in self.parts else []

    def gresho_specs(self) -> list[CaseSpec]:
        b = self.plan
        return [self._spec("gresho", f, n, k) for f, k in b.gresho_runs for n in b.gresho] \
            if "gresho" in self.parts else []

    def block_specs(self) -> list[CaseSpec]:
        b = self.plan
        return [self._spec(p, "density-energy" if s == "global" else f"density-energy+{s}", n,
                           "cubic-spline")
                for p, n in b.block for s in STEP_LABELS] if "block" in self.parts else []

    def specs(self) -> list[CaseSpec]:
        return list(dict.fromkeys(self.table_specs() + self.gresho_specs()
                                  + self.block_specs()))

    def section(self, cases, out, heading: str = "##") -> str:
        """The Markdown section rendered from the stored ``cases`` (writes plots, tables)."""
        from reports.stability.render import stability_section

        return stability_section(self, cases, out, heading)


def run_stability_case(spec: CaseSpec) -> dict:
    """Run one stability case through the SPH runner and score it (module notes)."""
    from problems import get_problem
    from reports.runners.sph import run_scene, scheme_for
    from reports.scoring import acceptance, problem_scores, sph_errors, verdict
    from solvers.sph.block_steps import force_evaluations

    formulation, steps = parse_variant(spec.method)
    problem = get_problem(spec.problem)
    if spec.t_end is not None:
        problem = problem.with_t_end(spec.t_end)
    overrides = {"block_steps": step_variants()[steps]}
    scheme = scheme_for(problem, formulation, spec.kernel, **overrides)
    run = run_scene(problem, scheme, spec.resolution, max_steps=MAX_STEPS)
    sim, boundary = run.sim, run.particles.boundary
    errors = sph_errors(problem, sim, boundary)
    scores = problem_scores(problem, sim, boundary)
    flat = {**{f: d["L1"] for f, d in errors.items()}, **scores}
    check = acceptance(problem, flat, run.conservation)
    record = {"status": run.status, "verdict": verdict(run.status, check),
              "message": run.message, "formulation": formulation, "steps_scheme": steps,
              "wall_seconds": run.wall_seconds, "compile_seconds": run.compile_seconds,
              "n_particles": int(sim.n), "live_particles": int(np.count_nonzero(~boundary)),
              "steps": int(sim.steps), "force_evaluations": force_evaluations(sim),
              "t_end": float(problem.t_end), "time_reached": float(sim.time),
              "h": 1.0 / spec.resolution, "conservation": run.conservation,
              "scheme": scheme.as_dict(), "errors": errors, "scores": scores,
              "acceptance": check}
    live = ~np.asarray(boundary, dtype=bool)
    pos = sim.positions()
    coord = pos[:, 0] if problem.dim == 1 else np.linalg.norm(pos, axis=1)
    arrays = {"coord": coord[live].copy(), "density": sim.rho[live].copy(),
              "velocity": problem.velocity_component(pos, sim.velocities())[live].copy(),
              "pressure": sim.pressure[live].copy()}
    return {"record": record, "arrays": arrays}
