"""The stiff-cases study of the report (``reports.render.stiff``)."""

import pytest

from reports.render.stiff import COLUMNS, StiffStudy
from reports.report import build_report
from solvers.elliptic import peers
from tests.reports.test_report import _tables


@pytest.fixture(scope="module")
def stiff_section(tmp_path_factory):
    out = tmp_path_factory.mktemp("stiff")
    study = StiffStudy(("high-contrast@contrast=1e8", "anisotropic@eps=1e-4",
                        "rotated-anisotropic"), ("multigrid", "mg-cg", "jacobi", "pyamg-rs"),
                       33)
    md = build_report([study], out, workers=1, progress=False).read_text()
    return out, md


def test_table_has_every_applicable_pair(stiff_section):
    out, md = stiff_section
    assert "## Stiff and extreme elliptic cases (n = 33)" in md
    table = next(t for t in _tables(md) if t[0].startswith("| problem | method | status"))
    head = [c.strip() for c in table[0].strip("|").split("|")]
    assert head == COLUMNS
    rows = [[c.strip() for c in r.strip("|").split("|")] for r in table[2:]]
    pairs = {(r[0], r[1]) for r in rows}
    peer = peers.available()
    assert len(rows) == 3 * 3 - 1 + 3 * peer  # jacobi takes no general stencil
    assert ("rotated-anisotropic", "jacobi") not in pairs
    assert "jacobi on rotated-anisotropic" in md
    if not peer:
        assert "pyamg-rs (PyAMG is not installed)" in md
    by = {(r[0], r[1]): dict(zip(head, r, strict=True)) for r in rows}
    for prob in ("high-contrast@contrast=1e8", "anisotropic@eps=1e-4"):
        for m in ("multigrid", "mg-cg"):
            rec = by[(prob, m)]
            # converged, or stopped at the round-off floor (k = 1e8)
            assert rec["status"] in ("ok", "stagnated (round-off floor)"), rec
            assert float(rec["factor"]) <= 0.2 and float(rec["true error"]) < 1e-6
            assert rec["reference"] == "direct"
    # Jacobi cannot reach 1e-8 on a jump of 1e8 within its budget: it says so
    assert by[("high-contrast@contrast=1e8", "jacobi")]["status"] in ("stagnated", "maxiter")
    assert (out / "tables" / "stiff-cases.csv").stat().st_size > 0
