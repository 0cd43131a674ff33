"""The problem catalogue: one name -> problem registry over every family.

Each family module exposes a ``PROBLEMS`` dict (name -> problem object).
Every problem follows the :class:`problems.base.Problem` protocol: ``name``,
``dim``, ``requires`` (frozenset of physics names), ``gamma`` and ``t_end``
(None for elliptic problems), ``description``, ``params()`` (a
JSON-serialisable dict of its parameters), and optional capabilities with
defaults.
"""

from __future__ import annotations

from importlib import import_module

from problems.base import Problem

FAMILY_MODULES = ("problems.riemann", "problems.elliptic", "problems.contact",
                  "problems.stability")


def all_problems() -> dict[str, Problem]:
    """Return the merged registry, name -> problem, in catalogue order."""
    merged: dict = {}
    for modname in FAMILY_MODULES:
        family = import_module(modname).PROBLEMS
        clash = set(family) & set(merged)
        if clash:
            raise RuntimeError(f"problem names registered twice: {sorted(clash)}")
        merged.update(family)
    return merged


def get_problem(name: str) -> Problem:
    """Look a problem up by name; ValueError lists the known names."""
    problems = all_problems()
    try:
        return problems[name]
    except KeyError:
        raise ValueError(
            f"unknown problem {name!r}; known problems: {', '.join(problems)}"
        ) from None


def describe(problem) -> dict:
    """The JSON record ``hydroverify list --json`` prints for a problem."""
    return {
        "name": problem.name,
        "dim": problem.dim,
        "gamma": problem.gamma,
        "t_end": problem.t_end,
        "requires": sorted(problem.requires),
        "parameters": problem.params(),
        "description": problem.description,
    }
