"""Studies: a sweep of cases and the report section that shows it.

A study has ``kind``, ``name``, ``specs()`` (its cases, :class:`CaseSpec`) and
``section(cases, out)`` (Markdown rendered from the stored cases, writing its
tables and plots under ``out``). ``report``, ``converge``, ``work-precision``
and ``elliptic --convergence/--work-precision`` all run studies through the
same sweep and render them the same way; the contact study
(:class:`reports.contact.ContactStudy`) and the stability study
(:class:`reports.stability.StabilityStudy`) follow the same interface.

Public API
----------
Study
    SPH or elliptic: ``problem``, ``methods``, ``resolutions``, ``tolerances``
    (elliptic iterative methods; direct methods always run once with no
    tolerance), ``purpose`` ("convergence": a resolution sweep;
    "tolerance": an elliptic tolerance sweep at one size), ``kernel`` (SPH),
    or an explicit ``cases`` tuple (a TOML sweep); ``externals`` pairs a
    method name with its ``CaseSpec.external`` for a user's scheme or solver
    (:mod:`reports.external`).
studies_from_specs(specs) -> list[Study]
    Group the cases of a TOML sweep into studies (one per kind and problem).
run_studies(studies, store, ...) -> list[(study, cases)]
    Run every study's unfinished cases in one sweep and read them back.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from reports.scoring import FIELDS_BY_KIND
from reports.store.cases import CaseSpec

WP_TOLERANCES = (1e-2, 1e-4, 1e-6, 1e-8, 1e-10)
"""The relative-residual tolerances of an elliptic work-precision sweep."""
CONVERGENCE_RTOL = 1e-10
"""Tolerance of the iterative solves of an elliptic discretisation-error study."""


@dataclass(frozen=True)
class Study:
    """An SPH or elliptic sweep and how the report shows it (module notes)."""

    kind: str
    problem: str
    methods: tuple = ()
    resolutions: tuple = ()
    tolerances: tuple = (None,)
    purpose: str = "convergence"
    title: str = ""
    kernel: str | None = None
    cases: tuple = ()
    externals: tuple = ()

    @property
    def name(self) -> str:
        return self.title or self.problem

    def specs(self) -> list[CaseSpec]:
        """The cases: explicit ones, or methods x tolerances x resolutions."""
        if self.cases:
            return list(self.cases)
        from solvers.elliptic.methods import DIRECT_METHODS

        out = []
        external = dict(self.externals)
        for m in self.methods:
            direct = self.kind == "elliptic" and m in DIRECT_METHODS
            for t in ((None,) if direct else self.tolerances):
                out += [CaseSpec(self.kind, self.problem, m, n, kernel=self.kernel, tol=t,
                                 external=external.get(m)) for n in self.resolutions]
        return out

    def section(self, cases, out) -> str:
        """The study's Markdown section from its stored cases (tables, plots under out)."""
        from problems import get_problem
        from reports.render.sections import (
            convergence_section,
            gci_section,
            profile_section,
            work_precision_section,
        )
        from reports.render.work_precision import points_from_cases

        stem = _stem(self.name)
        text = [f"## {self.name}\n"]
        if self.kind == "sph":
            fields = FIELDS_BY_KIND["sph"]
            text.append(convergence_section(self.name, cases, fields, out, stem))
            text.append(gci_section(self.name, cases, {
                "L1 density error": (lambda s: s["errors"]["density"]["L1"], 0.0),
                "L1 pressure error": (lambda s: s["errors"]["pressure"]["L1"], 0.0)},
                out, stem))
            text.append(work_precision_section(
                self.name, points_from_cases(cases, "density", "L1"), out, stem,
                "L1 density error"))
            problem = get_problem(self.problem)
            if problem.dim == 1 and problem.reference() is not None:
                text.append(profile_section(problem, cases, out, stem))
        elif self.purpose == "convergence":
            text.append(convergence_section(self.name, cases, ["u"], out, stem))
            exact = next((c.record.get("u_centre_exact") for c in cases
                          if c.record.get("u_centre_exact") is not None), None)
            text.append(gci_section(self.name, cases, {
                "u at the centre": (lambda s: s["record"].get("u_centre"), exact),
                "L2 error of u": (lambda s: s["errors"].get("u", {}).get("L2"), 0.0)},
                out, stem))
            text.append(work_precision_section(
                self.name, points_from_cases(cases, "u", "L2"), out, stem,
                "L2 error of u (vs exact continuous)"))
        else:
            text.append(work_precision_section(
                self.name, points_from_cases(cases, "true_error_max", None), out, stem,
                "max error vs exact discrete solution"))
        return "\n".join(text)


def studies_from_specs(specs) -> list[Study]:
    """Group TOML sweep cases into studies (one per kind and problem)."""
    groups: dict = {}
    for spec in specs:
        groups.setdefault((spec.kind, spec.problem), []).append(spec)
    out = []
    for (kind, problem), group in groups.items():
        one_size = len({s.resolution for s in group}) == 1
        purpose = "tolerance" if one_size and kind == "elliptic" else "convergence"
        out.append(Study(kind, problem, purpose=purpose, cases=tuple(group)))
    return out


def run_studies(studies, store, workers=None, scheduler=None, progress=True,
                retry_failed: bool = False) -> tuple:
    """Run all studies' unfinished cases in one sweep; return (summary, [(study, cases)]).

    Every case is first checked to fit in memory (:func:`reports.resources.check_spec`:
    a ValueError before anything runs). A case that failed transiently is not in
    the store and is left out of its study's cases (the summary lists it).
    """
    from reports.resources import check_spec
    from reports.store.sweep import run_sweep

    specs = [s for study in studies for s in study.specs()]
    for spec in dict.fromkeys(specs):
        check_spec(spec)
    summary = run_sweep(specs, store, workers=workers, scheduler=scheduler, progress=progress,
                        retry_failed=retry_failed)
    missing = {spec for spec, _ in summary.transient}
    return summary, [(study, [store.get(summary.keys[s]) for s in study.specs()
                              if s not in missing]) for study in studies]


def _stem(text: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in text).strip("-")


def write_single(study, cases, out, suffix: str) -> Path:
    """Write one study's section as ``out/<problem>-<suffix>.md``; return the path."""
    out = Path(out)
    path = out / f"{study.problem}-{suffix}.md"
    path.write_text(study.section(cases, out), encoding="utf-8")
    return path
