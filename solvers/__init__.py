"""Compiled solvers: SPH (:mod:`solvers.sph`) and elliptic (:mod:`solvers.elliptic`).

numba's cache is pointed at a folder keyed by the whole solver source before
any compiled function is defined (:mod:`solvers.compile_cache`).
"""

from solvers.compile_cache import configure as _configure_compile_cache

_configure_compile_cache()
