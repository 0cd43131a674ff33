"""``hydroverify contact --json``: the study as one JSON object, from the stored cases.

Schema::

    {"resolution", "kernel", "eta", "arrangement",
     "lattice": {"omega2", "sigma2_kh", "sigma2_rt", "null_test_max_deviation",
                 "omega2_kh_scene", "omega2_kh_scene_pressure", "null_test"},
     "variants": {VARIANT: {SCENE: {"status", <metric>: value, ..., "wall_seconds"}}}}

The metrics of each scene are the rows of the Markdown table, under the
same names (:data:`reports.contact.render.METRICS`): for the growth scenes
``fit``, ``growth_rate``, ``linear_rate``, ``growth_ratio``, ``fit_window``
and the rest. ``eta`` is the eta in force (the kernel's default when none
was given): ``hydroverify run SCENE --kernel KERNEL --eta ETA`` runs the same
configuration. NaN becomes null.
"""

from __future__ import annotations

import math

LATTICE_KEYS = ("omega2", "sigma2_kh", "sigma2_rt", "null_test_max_deviation",
                "omega2_kh_scene", "omega2_kh_scene_pressure", "null_test")


def _clean(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, list):
        return [_clean(v) for v in value]
    return value


def contact_json(study, cases) -> dict:
    """The JSON object of the study (module notes)."""
    from reports.contact.render import scene_metrics, scores_by_case
    from reports.contact.study import LATTICE_METHODS, StoredRun
    from solvers.sph.scheme import SchemeConfig

    contact = [c for c in cases if c.config.get("kind") == "contact"]
    runs = [StoredRun.from_case(c) for c in contact if c.config["method"] not in
            LATTICE_METHODS]
    scores = scores_by_case(runs)
    null = next((c for c in contact if c.config["method"] == "null-test"), None)
    lattice = {k: None for k in LATTICE_KEYS}
    if null is not None:
        got = null.record.get("scores", {})
        lattice.update({k: _clean(got.get(k)) for k in LATTICE_KEYS})
    res = study.scene_resolutions
    variants = {v: {scene: {k: _clean(x) for k, x in scene_metrics(
        scene, scores.get((scene, v, res[scene]), {})).items()} for scene in study.scenes}
        for v in study.variants}
    eta = SchemeConfig(kernel=study.kernel, eta=study.eta).resolved_eta(2)
    return {"resolution": study.resolution, "kernel": study.kernel, "eta": eta,
            "arrangement": study.arrangement, "lattice": lattice, "variants": variants}
