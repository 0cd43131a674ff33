"""Elliptic problems of the catalogue.

Public API
----------
laplace_box(n) -> GridProblem
    The classic Laplace box with n points per side (u[:, -1] = 1, 0 elsewhere).
PROBLEMS : Catalogue (a dict)
    name -> problem object (``build(n)``, ``params()``, ``reference()``, ...);
    see ``problems.elliptic.boxes``. It also resolves parameter variants
    ``"name@key=value[,key=value]"`` (``VARIANT_PARAMETERS``), e.g.
    ``"anisotropic@eps=1e-4"`` or ``"high-contrast@contrast=1e8"``: the same
    problem with those parameters (validated), named by the full string.
    Iteration lists the base problems only.
exact_discrete(grid_problem, remove_mean=False) -> ndarray
"""

from solvers.elliptic.grid import GridProblem

from .boxes import PARAMETERS, EllipticProblem, LaplaceBox, catalogue
from .discrete import exact_discrete

VARIANT_PARAMETERS = tuple(PARAMETERS)


class Catalogue(dict):
    """The elliptic catalogue: a dict that also resolves ``name@key=value`` variants."""

    def variant(self, key: str):
        """The problem ``key`` names (a base name or a variant), else ValueError."""
        if dict.__contains__(self, key):
            return dict.__getitem__(self, key)
        base, sep, spec = str(key).partition("@")
        if not sep or not dict.__contains__(self, base):
            raise ValueError(f"unknown elliptic problem {key!r}; known: {', '.join(self)} "
                             "(and variants such as anisotropic@eps=1e-4)")
        problem = dict.__getitem__(self, base)
        changes = {}
        for item in spec.split(","):
            name, eq, value = item.partition("=")
            name = name.strip()
            if not eq or name not in VARIANT_PARAMETERS:
                raise ValueError(f"bad variant {item!r} of {base}: give key=value with key "
                                 f"one of {', '.join(VARIANT_PARAMETERS)}")
            if getattr(problem, "coefficient", None) not in PARAMETERS[name]:
                raise ValueError(f"{base} has no parameter {name!r} (it applies to "
                                 f"{' and '.join(PARAMETERS[name])} coefficients)")
            try:
                changes[name] = int(value) if name == "cells" else float(value)
            except ValueError:
                raise ValueError(f"variant {item!r}: {value!r} is not a number") from None
        return problem.with_options(name=str(key), **changes)

    def __getitem__(self, key):
        try:
            return self.variant(key)
        except ValueError as exc:
            raise KeyError(str(exc)) from None

    def __contains__(self, key) -> bool:
        try:
            self.variant(key)
        except ValueError:
            return False
        return True

    def get(self, key, default=None):
        return self[key] if key in self else default


PROBLEMS = Catalogue(catalogue())


def laplace_box(n: int) -> GridProblem:
    """The Laplace box GridProblem with n points per side."""
    return PROBLEMS["laplace-box"].build(n)


__all__ = ["PROBLEMS", "Catalogue", "VARIANT_PARAMETERS", "laplace_box", "exact_discrete",
           "EllipticProblem", "LaplaceBox"]
