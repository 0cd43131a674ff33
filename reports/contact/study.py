"""The contact study: SPH formulations compared at contact discontinuities.

A study in the result store like every other: its cases (kind ``contact``:
scene x variant x resolution) are run by the sweep, stored, resumed and
re-rendered (:mod:`reports.contact.render`) from the stored data.

Variants: the four formulations and density-energy with artificial
conductivity (Price 2008 switch; ``VARIANTS``). Scenes: Kelvin-Helmholtz,
Rayleigh-Taylor (inviscid, and viscous beside it), the square test at rest
and moving, and the Sod contact (``SCENES``).

Configuration: one kernel, eta and particle arrangement for every scene
(``DEFAULT_KERNEL``, ``DEFAULT_ETA``, ``DEFAULT_ARRANGEMENT``: chosen by
measurement, :mod:`reports.contact.selection`; ``--kernel``, ``--eta``,
``--arrangement`` select others; the 1-d Sod contact is always a lattice).
Two more cases carry the lattice diagnostics of that configuration
(:mod:`reports.contact.lattice`): ``null-test`` (the static-mode omega^2
and the null test) and ``omega2-scan`` (omega^2 over kernels and eta, at
``SCAN_RESOLUTION``, the table the default was chosen from).

Resolution: one N for all scenes -- particles per unit length in the light
fluid for KH, RT and the square (N rounded down to a multiple of 4 there),
4N particle layers in the left half for Sod (rounded up to a multiple of 8).
With ``convergence`` KH also runs at N/4 and N/2 (when N/4 >= 8) for its
self-convergence score.

A case runs through the one SPH runner (``reports.runners.sph.run_scene``
with ``probe=True``): the scene's ``probe`` records a time series at the
scene's output times and its ``probe_scores`` score it (growth rate against
linear theory, square shape, Sod blip; see the scenes in ``problems``).
Stored per case: the record (status, message, cost, conservation, scores)
and the arrays ``times``, ``series:<name>``, ``snap:<label>:<field>`` and
``initial:<field>`` (y, density, boundary).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from reports.contact.arrangements import validate_arrangement
from reports.contact.lattice import SCAN_RESOLUTION
from reports.store.cases import CaseSpec

DEFAULT_KERNEL = "wendland-c6"
DEFAULT_ETA = 2.4
DEFAULT_ARRANGEMENT = "lattice"
KERNEL = DEFAULT_KERNEL  # the name benchmarks import
DEFAULT_RESOLUTION = 64  # issue 9's quick resolution (the report's quick budget too)
SCENES = ("kelvin-helmholtz", "rayleigh-taylor", "rayleigh-taylor-viscous", "square",
          "square-moving", "sod")
GLASS_SCENES = frozenset({"kelvin-helmholtz", "rayleigh-taylor", "rayleigh-taylor-viscous",
                          "square", "square-moving", "kelvin-helmholtz-null"})
"""Scenes that can be set up on a glass (the 2-d ones)."""
VARIANTS = {
    "density-energy": ("density-energy", {}),
    "density-entropy": ("density-entropy", {}),
    "pressure-entropy": ("pressure-entropy", {}),
    "pressure-energy": ("pressure-energy", {}),
    "density-energy+conductivity": ("density-energy", {"conductivity": True}),
}
"""Variant label -> (formulation, SchemeConfig overrides); conductivity uses the switch."""
NULL_SCENE = "kelvin-helmholtz-null"
LATTICE_METHODS = ("null-test", "omega2-scan")
SNAPSHOT_FIELDS = ("positions", "velocities", "density", "pressure", "h", "masses", "time")
BOX_FILL = 2.0
"""The periodic box must hold BOX_FILL pair-list radii (two kernel supports and the skin)."""
PERIODIC_WIDTH = {"kelvin-helmholtz": 1.0, NULL_SCENE: 1.0, "rayleigh-taylor": 0.5,
                  "rayleigh-taylor-viscous": 0.5, "square": 1.0, "square-moving": 1.0}
"""The narrowest periodic width of each 2-d scene (Sod's tube is open along x)."""


def resolutions_for(resolution: int) -> dict:
    """The resolution each scene runs at for a study resolution N (module notes)."""
    if not isinstance(resolution, int) or isinstance(resolution, bool) or resolution < 8:
        raise ValueError(f"resolution must be an integer >= 8; got {resolution!r}")
    square = max(8, 4 * (resolution // 4))
    sod = 8 * math.ceil(4 * resolution / 8)
    return {"kelvin-helmholtz": resolution, "rayleigh-taylor": resolution,
            "rayleigh-taylor-viscous": resolution, "square": square,
            "square-moving": square, "sod": sod, NULL_SCENE: resolution}


def check_support_fits(kernel: str, eta: float | None, resolution: int,
                       width: float = 1.0) -> None:
    """ValueError unless the kernel support fits a periodic ``width`` at ``resolution``.

    The widest spacing is the light fluid's 1/N, h = eta/N there, and the
    periodic width must hold ``BOX_FILL`` pair-list radii (1 + skin) support h.
    """
    from solvers.sph.scheme import SchemeConfig

    scheme = SchemeConfig(kernel=kernel, eta=eta)
    eta2 = scheme.resolved_eta(2)
    need = BOX_FILL * (1.0 + scheme.skin) * scheme.kernel_spec.support * eta2
    if need / resolution >= width:
        raise ValueError(f"kernel {kernel} at eta {eta2:g} does not fit a periodic width "
                         f"{width:g} at resolution {resolution} (its support needs N >= "
                         f"{math.floor(need / width) + 1})")


@dataclass(frozen=True)
class ContactStudy:
    """The contact comparison as a study (module notes).

    Parameters
    ----------
    resolution : int
        N (>= 8).
    variants, scenes : tuple of str
        Subsets of ``VARIANTS`` and ``SCENES``.
    convergence : bool
        Also run KH at N/4 and N/2.
    kernel : str
    eta : float or None
        None: the kernel's default eta.
    arrangement : {"lattice", "glass"}
    t_end : tuple of (scene, float)
        End-time overrides (e.g. short test runs).
    lattice : bool
        Run the lattice diagnostics (null test, omega^2 scan).
    scan_resolution : int
        N of the omega^2 scan.
    """

    resolution: int = DEFAULT_RESOLUTION
    variants: tuple = tuple(VARIANTS)
    scenes: tuple = SCENES
    convergence: bool = True
    kernel: str = DEFAULT_KERNEL
    eta: float | None = DEFAULT_ETA
    arrangement: str = DEFAULT_ARRANGEMENT
    t_end: tuple = field(default=())
    lattice: bool = True
    scan_resolution: int = SCAN_RESOLUTION

    kind = "contact"
    purpose = "contact"

    def __post_init__(self):
        object.__setattr__(self, "variants", tuple(self.variants))
        object.__setattr__(self, "scenes", tuple(self.scenes))
        unknown = [v for v in self.variants if v not in VARIANTS]
        if unknown or not self.variants:
            raise ValueError(f"unknown variant(s) {unknown}; known: {', '.join(VARIANTS)}")
        bad = [s for s in self.scenes if s not in SCENES]
        if bad or not self.scenes:
            raise ValueError(f"unknown scene(s) {bad}; known: {', '.join(SCENES)}")
        validate_arrangement(self.arrangement)
        resolutions_for(self.resolution)
        for scene in self.scenes:
            if scene in PERIODIC_WIDTH:
                check_support_fits(self.kernel, self.eta, self.scene_resolutions[scene],
                                   PERIODIC_WIDTH[scene])

    @property
    def name(self) -> str:
        return "Contact discontinuities: SPH formulations compared"

    @property
    def scene_resolutions(self) -> dict:
        res = resolutions_for(self.resolution)
        return {s: res[s] for s in self.scenes}

    def levels(self, scene: str) -> list[int]:
        """The resolutions a scene runs at (KH: N/4, N/2, N with ``convergence``).

        The coarser KH levels are those at which the kernel support fits.
        """
        if scene == "kelvin-helmholtz" and self.convergence and self.resolution // 4 >= 8:
            out = []
            for n in (self.resolution // 4, self.resolution // 2):
                try:
                    check_support_fits(self.kernel, self.eta, n, PERIODIC_WIDTH[scene])
                    out.append(n)
                except ValueError:
                    pass
            return out + [self.resolution]
        return [resolutions_for(self.resolution)[scene]]

    def arrangement_of(self, scene: str) -> str | None:
        """The arrangement a scene's cases carry (None: the lattice, for Sod)."""
        return self.arrangement if scene in GLASS_SCENES else None

    def specs(self) -> list[CaseSpec]:
        overrides = dict(self.t_end)
        out = [CaseSpec("contact", scene, variant, n, kernel=self.kernel,
                        t_end=overrides.get(scene), eta=self.eta,
                        arrangement=self.arrangement_of(scene))
               for scene in self.scenes for variant in self.variants
               for n in self.levels(scene)]
        if self.lattice:
            out.append(CaseSpec("contact", NULL_SCENE, "null-test", self.resolution,
                                kernel=self.kernel, t_end=overrides.get(NULL_SCENE),
                                eta=self.eta, arrangement=self.arrangement))
            out.append(CaseSpec("contact", NULL_SCENE, "omega2-scan", self.scan_resolution,
                                kernel="all"))
        return out

    def prepare(self, store) -> None:
        """Point the glass cache of this process and its workers at ``store``."""
        import os

        from reports.contact.arrangements import CACHE_VARIABLE

        os.environ[CACHE_VARIABLE] = str(Path(store.root) / "arrangements")

    def section(self, cases, out, heading: str = "##") -> str:
        """The Markdown section rendered from the stored ``cases`` (writes plots, tables)."""
        from reports.contact.render import contact_section

        return contact_section(self, cases, out, heading)


def run_contact_case(spec: CaseSpec) -> dict:
    """Run one contact case through the SPH runner and score it (module notes)."""
    from problems import get_problem
    from reports.contact.arrangements import scene_particles
    from reports.contact.lattice import run_lattice_case
    from reports.runners.sph import run_scene, scheme_for
    from solvers.sph.simulation import OK

    if spec.method in LATTICE_METHODS:
        return run_lattice_case(spec)
    if spec.problem == "pairing":
        from reports.contact.pairing import run_pairing_case

        return run_pairing_case(spec)
    if spec.method not in VARIANTS:
        raise ValueError(f"unknown variant {spec.method!r}; known: {', '.join(VARIANTS)}")
    problem = get_problem(spec.problem)
    if spec.t_end is not None:
        problem = problem.with_t_end(spec.t_end)
    formulation, overrides = VARIANTS[spec.method]
    if spec.eta is not None:
        overrides = {**overrides, "eta": spec.eta}
    scheme = scheme_for(problem, formulation, spec.kernel, **overrides)
    particles, info = scene_particles(problem, spec.resolution, scheme,
                                      spec.arrangement or "lattice")
    run = run_scene(problem, scheme, spec.resolution, probe=True, particles=particles)
    scores = problem.probe_scores(run.times, run.series, run.snapshots, spec.kernel,
                                  spec.resolution, run.status == OK)
    record = {"status": run.status, "message": run.message, "formulation": formulation,
              "wall_seconds": run.wall_seconds, "compile_seconds": run.compile_seconds,
              "n_particles": int(run.sim.n), "steps": int(run.sim.steps),
              "t_end": float(problem.t_end), "time_reached": float(run.sim.time),
              "scheme": scheme.as_dict(), "arrangement": info,
              "conservation": run.conservation, "scores": scores, "errors": {}}
    arrays = {"times": np.asarray(run.times, dtype=float),
              "initial:y": run.particles.positions[:, -1].copy(),
              "initial:boundary": run.particles.boundary.copy()}
    if run.particles.density is not None:
        arrays["initial:density"] = np.asarray(run.particles.density, dtype=float)
    for name, values in run.series.items():
        arrays[f"series:{name}"] = np.asarray(values, dtype=float)
    for label, snap in run.snapshots.items():
        for name in SNAPSHOT_FIELDS:
            arrays[f"snap:{label}:{name}"] = np.asarray(snap[name])
    return {"record": record, "arrays": arrays}


@dataclass
class StoredRun:
    """A contact case read back from the store, shaped for scoring and plots."""

    problem: str
    variant: str
    resolution: int
    status: str
    message: str
    record: dict
    times: np.ndarray
    series: dict
    snapshots: dict

    @property
    def completed(self) -> bool:
        return self.status == "ok"

    @classmethod
    def from_case(cls, case) -> StoredRun:
        """Rebuild the series and snapshots from a stored case's flat arrays."""
        arrays, cfg, rec = case.arrays, case.config, case.record
        series = {k.split(":", 1)[1]: v for k, v in arrays.items() if k.startswith("series:")}
        snaps: dict = {}
        for key, value in arrays.items():
            if key.startswith("snap:"):
                _, label, name = key.split(":", 2)
                snaps.setdefault(label, {})[name] = value
        for snap in snaps.values():
            snap["time"] = float(snap["time"])
            snap["boundary"] = arrays.get("initial:boundary")
            snap["initial_y"] = arrays.get("initial:y")
            snap["initial_density"] = arrays.get("initial:density")
        return cls(cfg["problem"], cfg["method"], int(cfg["resolution"]),
                   str(rec.get("status", "missing")), str(rec.get("message", "")), rec,
                   np.asarray(arrays.get("times", []), dtype=float), series, snaps)
