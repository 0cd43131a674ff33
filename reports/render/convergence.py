"""Convergence tables: observed orders, fitted order, Richardson extrapolation, GCI.

Public API
----------
observed_orders(h, e) -> list[float | None]
    ``p_i = ln(e_{i-1}/e_i) / ln(h_{i-1}/h_i)`` between successive entries
    (None for the first entry and where an error is zero or not finite).
fitted_order(h, e) -> float | None
    Least-squares slope of ``ln e`` against ``ln h``.
gci(h, f, safety=1.25) -> GCIResult
    Roache's grid convergence index from three grids, finest first, with the
    apparent order from Celik et al. (2008), eq. 3-4 (fixed-point iteration
    for non-constant refinement ratios; the sign ``s`` covers oscillatory
    convergence).
Table
    Columns and rows with ``markdown()``, ``csv()`` and ``latex()`` (booktabs).
convergence_table(series, fields, norms, caption) -> Table
gci_table(series, quantities, caption) -> Table

Definitions (``h1 < h2 < h3``, values ``f1, f2, f3``, ``r21 = h2/h1``,
``r32 = h3/h2``, ``Fs`` the safety factor)::

    extrapolated = (r21^p f1 - f2) / (r21^p - 1)
    gci_fine     = Fs |(f1 - f2)/f1| / (r21^p - 1)     # GCI_12, fine pair
    gci_coarse   = Fs |(f2 - f3)/f2| / (r32^p - 1)     # GCI_23, coarse pair
    asymptotic_ratio = gci_coarse / (r21^p gci_fine)   # ~1 in the asymptotic range

All GCIs are fractions (0.01 = 1 %).

A GCI row is only trustworthy in the asymptotic range. :func:`gci_table`
says "not asymptotic" (column ``asymptotic``) when the asymptotic ratio lies
outside ``ASYMPTOTIC_RATIO`` = [0.9, 1.1], or, for a quantity with a known
limit, when the extrapolated value is farther from it than
``EXTRAPOLATION_GAIN`` times the finest value's error (Richardson did not
remove at least half of the error). For a known limit of 0 (an error norm)
only the second test applies: the GCIs are relative to f, so their ratio is
r^-p there even in the asymptotic range. Example: the report's L1 errors of Sod
have the exact limit 0, yet three resolutions extrapolate them to
0.0007-0.001 with asymptotic ratios 0.57-0.62: not asymptotic.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field

GCI_SAFETY_FACTOR = 1.25
"""Roache's safety factor for a three-grid study."""
ASYMPTOTIC_RATIO = (0.9, 1.1)
"""Asymptotic ratios inside this interval count as the asymptotic range."""
EXTRAPOLATION_GAIN = 0.5
"""With a known limit: |extrapolated - exact| <= this * |f1 - exact| to count as asymptotic."""

_MAX_ITER = 200
_ORDER_TOL = 1e-12


def _positive_finite(x) -> bool:
    return x is not None and math.isfinite(x) and x > 0


def _check_h(h):
    h = [float(v) for v in h]
    if any(not _positive_finite(v) for v in h):
        raise ValueError(f"grid spacings must be finite and > 0; got {h}")
    return h


def observed_orders(h, e) -> list:
    """Observed order between each entry and the previous one (see module notes)."""
    h = _check_h(h)
    if len(h) != len(e):
        raise ValueError(f"{len(h)} spacings but {len(e)} errors")
    out = [None]
    for (h1, e1), (h2, e2) in zip(zip(h, e), zip(h[1:], e[1:])):
        if not (_positive_finite(e1) and _positive_finite(e2)) or h1 == h2:
            out.append(None)
        else:
            out.append(math.log(e1 / e2) / math.log(h1 / h2))
    return out


def fitted_order(h, e) -> float | None:
    """Least-squares order: slope of ln e on ln h over the usable entries."""
    h = _check_h(h)
    pts = [(math.log(a), math.log(b)) for a, b in zip(h, e) if _positive_finite(b)]
    if len(pts) < 2:
        return None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    if sxx == 0.0:
        return None
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx


@dataclass(frozen=True)
class GCIResult:
    """Result of :func:`gci` (fractions, not per cent; NaN where undefined)."""

    order: float
    extrapolated: float
    gci_fine: float
    gci_coarse: float
    asymptotic_ratio: float
    r21: float
    r32: float
    convergence: str
    """``monotonic``, ``oscillatory``, ``divergent`` or ``indeterminate``."""
    relative_error: float = math.nan
    """``e_a21 = |(f1 - f2)/f1|``."""
    extrapolated_relative_error: float = math.nan
    """``e_ext21 = |(f_ext - f1)/f_ext|``."""

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def _apparent_order(r21, r32, eps21, eps32):
    s = 1.0 if eps32 / eps21 > 0 else -1.0
    ratio = abs(eps32 / eps21)
    if r21 == r32:  # q(p) = 0
        return abs(math.log(ratio)) / math.log(r21)
    p = abs(math.log(ratio)) / math.log(r21)  # constant-ratio start
    for _ in range(_MAX_ITER):
        num, den = r21**p - s, r32**p - s
        if num <= 0 or den <= 0:
            return math.nan
        p_new = abs(math.log(ratio) + math.log(num / den)) / math.log(r21)
        if abs(p_new - p) < _ORDER_TOL * max(1.0, p):
            return p_new
        p = p_new
    return math.nan


def gci(h, f, safety: float = GCI_SAFETY_FACTOR) -> GCIResult:
    """Grid convergence index of three solutions, finest first (see module notes).

    Parameters
    ----------
    h : sequence of 3 floats
        Representative grid spacings, finest first (``h1 < h2 < h3``).
    f : sequence of 3 floats
        The quantity on each grid.
    safety : float
        Safety factor Fs (1.25 for three grids, Roache).

    Returns
    -------
    GCIResult
    """
    h = _check_h(h)
    if len(h) != 3 or len(f) != 3:
        raise ValueError(f"gci needs exactly three spacings and three values; got "
                         f"{len(h)} and {len(f)}")
    if not h[0] < h[1] < h[2]:
        raise ValueError(f"spacings must be finest first and strictly increasing; got {h}")
    f1, f2, f3 = (float(v) for v in f)
    if not all(math.isfinite(v) for v in (f1, f2, f3)):
        raise ValueError(f"values must be finite; got {list(f)}")
    if not (math.isfinite(safety) and safety > 0):
        raise ValueError(f"safety factor must be > 0; got {safety}")
    r21, r32 = h[1] / h[0], h[2] / h[1]
    eps21, eps32 = f2 - f1, f3 - f2
    nan = math.nan
    if eps21 == 0.0 or eps32 == 0.0:
        return GCIResult(nan, nan, nan, nan, nan, r21, r32, "indeterminate")
    ratio = eps21 / eps32
    kind = "oscillatory" if ratio < 0 else ("monotonic" if ratio < 1 else "divergent")
    p = _apparent_order(r21, r32, eps21, eps32)
    if not math.isfinite(p) or p <= 0:
        return GCIResult(p, nan, nan, nan, nan, r21, r32, kind)
    a21, a32 = r21**p, r32**p
    ext = (a21 * f1 - f2) / (a21 - 1.0)
    ea21 = abs(eps21 / f1) if f1 != 0 else nan
    ea32 = abs(eps32 / f2) if f2 != 0 else nan
    fine = safety * ea21 / (a21 - 1.0)
    coarse = safety * ea32 / (a32 - 1.0)
    ratio_asym = coarse / (a21 * fine) if fine > 0 else nan
    eext = abs((ext - f1) / ext) if ext != 0 else nan
    return GCIResult(p, ext, fine, coarse, ratio_asym, r21, r32, kind, ea21, eext)


# -- tables ---------------------------------------------------------------------------


def _cell(v, spec):
    if v is None:
        return "–"
    if isinstance(v, str):
        return v
    if isinstance(v, float) and not math.isfinite(v):
        return "nan"
    return format(v, spec)


@dataclass
class Table:
    """A table with typed cells; ``formats`` gives a format spec per column."""

    columns: list
    rows: list
    caption: str = ""
    formats: dict = field(default_factory=dict)

    def _text_rows(self):
        return [[_cell(row.get(c), self.formats.get(c, ".4g")) for c in self.columns]
                for row in self.rows]

    def markdown(self) -> str:
        """GitHub-flavoured Markdown (caption as a bold line above)."""
        out = [f"**{self.caption}**", ""] if self.caption else []
        out.append("| " + " | ".join(self.columns) + " |")
        out.append("|" + "|".join("---" for _ in self.columns) + "|")
        out += ["| " + " | ".join(r) + " |" for r in self._text_rows()]
        return "\n".join(out) + "\n"

    def csv(self) -> str:
        """CSV with full-precision numbers (repr), empty for missing values."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(self.columns)
        for row in self.rows:
            w.writerow(["" if row.get(c) is None else row.get(c) for c in self.columns])
        return buf.getvalue()

    def latex(self) -> str:
        """A booktabs ``tabular`` (needs ``\\usepackage{booktabs}``)."""
        def esc(s) -> str:
            return (str(s).replace("\\", r"\textbackslash{}").replace("_", r"\_")
                    .replace("%", r"\%").replace("&", r"\&").replace("#", r"\#")
                    .replace("–", "--").replace("∞", r"$\infty$"))
        lines = [r"\begin{table}", r"\centering"]
        if self.caption:
            lines.append(r"\caption{" + esc(self.caption) + "}")
        lines.append(r"\begin{tabular}{l" + "r" * (len(self.columns) - 1) + "}")
        lines += [r"\toprule", " & ".join(esc(c) for c in self.columns) + r" \\", r"\midrule"]
        lines += [" & ".join(esc(c) for c in r) + r" \\" for r in self._text_rows()]
        lines += [r"\bottomrule", r"\end{tabular}", r"\end{table}"]
        return "\n".join(lines) + "\n"


NORM_LABELS = {"L1": "L1", "L2": "L2", "Linf": "L∞"}


def convergence_table(series, fields, norms=("L1", "L2", "Linf"), caption="") -> Table:
    """One row per resolution; per field and norm the error and the observed order.

    ``series`` is a list of dicts, coarsest first, each with ``resolution``,
    ``h`` and ``errors`` = {field: {norm: value}}. A last row ``fit`` holds
    the least-squares order of each column.
    """
    series = sorted(series, key=lambda s: -s["h"])
    columns = ["N", "h"]
    formats = {"N": "d", "h": ".4g"}
    rows = [{"N": s["resolution"], "h": s["h"]} for s in series]
    fit = {"N": "fit", "h": None}
    hs = [s["h"] for s in series]
    for fld in fields:
        for norm in norms:
            col = f"{fld} {NORM_LABELS[norm]}"
            pcol = f"p({fld} {NORM_LABELS[norm]})"
            columns += [col, pcol]
            formats[col], formats[pcol] = ".3e", ".2f"
            errs = [s["errors"].get(fld, {}).get(norm) for s in series]
            for row, e, p in zip(rows, errs, observed_orders(hs, errs)):
                row[col], row[pcol] = e, p
            fit[pcol] = fitted_order(hs, errs)
    return Table(columns, rows + [fit], caption, formats)


def asymptotic_verdict(g: GCIResult, f1: float, exact: float | None) -> str:
    """"asymptotic", or "not asymptotic (<why>)" (module notes)."""
    lo, hi = ASYMPTOTIC_RATIO
    why = []
    r = g.asymptotic_ratio
    # With the limit 0 the relative GCIs scale with f itself, so the ratio is
    # r^-p even in the asymptotic range: there the extrapolation decides.
    if exact != 0.0 and not (math.isfinite(r) and lo <= r <= hi):
        why.append(f"ratio {r:.3g} outside [{lo:g}, {hi:g}]")
    if exact is not None and math.isfinite(g.extrapolated):
        err_fine, err_ext = abs(f1 - exact), abs(g.extrapolated - exact)
        if err_ext > EXTRAPOLATION_GAIN * err_fine:
            why.append(f"extrapolation {g.extrapolated:.3g} vs limit {exact:.3g}")
    return "asymptotic" if not why else "not asymptotic (" + "; ".join(why) + ")"


def gci_table(series, quantities, caption="") -> Table:
    """GCI of each quantity over the three finest entries of ``series``.

    ``quantities`` maps a label to ``(getter, exact)``: ``getter(entry)``
    returns the value on one grid, ``exact`` is the known limit or None
    (``exact`` may also be a callable of the finest entry, for a limit that
    depends on the case, e.g. the time it reached). The ``asymptotic``
    column is :func:`asymptotic_verdict`.
    """
    fine = sorted(series, key=lambda s: s["h"])[:3]
    columns = ["quantity", "N (fine→coarse)", "f1", "f2", "f3", "p", "extrapolated",
               "exact", "GCI fine", "GCI coarse", "asym. ratio", "convergence", "asymptotic"]
    formats = {"f1": ".8g", "f2": ".8g", "f3": ".8g", "p": ".3f", "extrapolated": ".8g",
               "exact": ".8g", "GCI fine": ".3e", "GCI coarse": ".3e", "asym. ratio": ".3f"}
    rows = []
    if len(fine) < 3:
        return Table(columns, rows, caption, formats)
    hs = [s["h"] for s in fine]
    for label, (getter, exact) in quantities.items():
        if callable(exact):
            exact = exact(fine[0])
        vals = [getter(s) for s in fine]
        row = {"quantity": label, "N (fine→coarse)": ", ".join(str(s["resolution"]) for s in fine),
               "f1": vals[0], "f2": vals[1], "f3": vals[2], "exact": exact}
        if any(v is None or not math.isfinite(v) for v in vals):
            row["convergence"] = "missing value"
        else:
            g = gci(hs, vals)
            row.update({"p": g.order, "extrapolated": g.extrapolated, "GCI fine": g.gci_fine,
                        "GCI coarse": g.gci_coarse, "asym. ratio": g.asymptotic_ratio,
                        "convergence": g.convergence,
                        "asymptotic": asymptotic_verdict(g, vals[0], exact)})
        rows.append(row)
    return Table(columns, rows, caption, formats)
