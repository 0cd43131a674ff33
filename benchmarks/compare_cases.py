"""Compare the error columns of two ``data/cases.csv`` files (before / after a change).

Usage::

    python -m benchmarks.compare_cases BEFORE.csv AFTER.csv [--columns density_L1,...]

Rows are matched on the identifying columns both files have (``problem``,
``method``, ``kernel``, ``tol``, ``resolution``); every column ending in
``_L1``, ``_L2``, ``_Linf`` or starting with ``conservation_`` is compared.
Prints, per column, the largest relative change |after - before| / |before|
and the case it occurs in, then the largest over all columns.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys

KEYS = ("kind", "problem", "method", "kernel", "tol", "resolution")


def _rows(path: str) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _is_error_column(name: str) -> bool:
    return name.endswith(("_L1", "_L2", "_Linf")) or name.startswith("conservation_")


def compare(before: list[dict], after: list[dict], columns=None) -> dict:
    """``{column: (largest relative change, case key)}`` over the matched rows."""
    keys = [k for k in KEYS if before and k in before[0] and after and k in after[0]]
    index = {tuple(r[k] for k in keys): r for r in before}
    cols = columns or sorted(c for c in (after[0] if after else {})
                             if _is_error_column(c) and before and c in before[0])
    worst = {}
    for row in after:
        key = tuple(row[k] for k in keys)
        old = index.get(key)
        if old is None:
            continue
        for c in cols:
            try:
                a, b = float(row[c]), float(old[c])
            except (KeyError, ValueError):
                continue
            if not (math.isfinite(a) and math.isfinite(b)):
                continue
            rel = abs(a - b) / abs(b) if b != 0 else (0.0 if a == 0 else math.inf)
            if rel >= worst.get(c, (-1.0, None))[0]:
                worst[c] = (rel, key)
    return worst


def main(argv=None) -> int:
    """Print the comparison."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--columns", default=None)
    args = ap.parse_args(argv)
    cols = args.columns.split(",") if args.columns else None
    worst = compare(_rows(args.before), _rows(args.after), cols)
    for c, (rel, key) in sorted(worst.items()):
        print(f"{c:28s} {rel:10.3e}  at {key}")
    errors = {c: v for c, v in worst.items() if not c.startswith("conservation_")}
    if errors:
        c, (rel, key) = max(errors.items(), key=lambda kv: kv[1][0])
        print(f"largest relative change of an error column: {rel:.3e} ({c} at {key})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
