"""numba's on-disk cache, keyed by the whole solver source.

numba keys a cached function by the source of its own file only. When a
function it calls lives in another module and changes (a ``git pull`` in an
editable install, a local edit), the caller's cached machine code is still
loaded, with the old callee compiled into it: wrong numbers, or a crash when
an argument's meaning changed (seen here: a segfault in the 3-d relaxation
loop after an edit to ``solvers/elliptic/stencil.py``).

So the cache lives in a folder named after a digest of every ``.py`` file
under ``solvers/``: any change to the solver source selects a fresh folder,
and an unchanged source finds its cache again. The folder sits under
``NUMBA_CACHE_DIR`` when the user set it, else in ``solvers/__pycache__``
(or the user's cache directory when the package folder is read-only).
Folders of other digests not used for a day are removed.

:func:`configure` runs when ``solvers`` is imported, before any compiled
function is defined. It sets ``NUMBA_CACHE_DIR`` (numba re-reads its
configuration from the environment when it compiles, and worker processes
inherit it) and, only if numba is already imported, its ``config.CACHE_DIR``.
It does not import numba.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import sys
import time
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
PREFIX = "hydroverify-"
DIGEST_CHARS = 16
STALE_SECONDS = 86400.0  # other digests' folders older than this are removed
_FOLDER = re.compile(rf"^{PREFIX}[0-9a-f]{{{DIGEST_CHARS}}}$")


def source_digest(root: Path = PACKAGE_DIR) -> str:
    """Hex digest of the relative paths and bytes of every ``.py`` file under ``root``."""
    sha = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        sha.update(path.relative_to(root).as_posix().encode())
        sha.update(b"\0")
        sha.update(path.read_bytes())
        sha.update(b"\0")
    return sha.hexdigest()[:DIGEST_CHARS]


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(folder, os.W_OK)


def base_folder(env_value: str | None, package_dir: Path = PACKAGE_DIR) -> Path:
    """Where the digest folders live.

    ``env_value`` is ``NUMBA_CACHE_DIR`` as found; a value that already names
    a digest folder (inherited by a worker process) gives its parent.
    """
    if env_value:
        base = Path(env_value)
        return base.parent if _FOLDER.match(base.name) else base
    in_tree = package_dir / "__pycache__"
    if _writable(in_tree):
        return in_tree
    return Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "hydroverify"


def prune(base: Path, keep: str, older_than: float = STALE_SECONDS) -> list[Path]:
    """Remove the digest folders under ``base`` other than ``keep`` unused for
    ``older_than`` seconds; returns those removed (best effort)."""
    removed = []
    now = time.time()
    try:
        entries = list(base.iterdir())
    except OSError:
        return removed
    for entry in entries:
        if entry.name == keep or not _FOLDER.match(entry.name) or not entry.is_dir():
            continue
        try:
            if now - entry.stat().st_mtime > older_than:
                shutil.rmtree(entry)
                removed.append(entry)
        except OSError:
            continue
    return removed


def configure() -> Path:
    """Point numba's cache at this source's digest folder; returns the folder."""
    base = base_folder(os.environ.get("NUMBA_CACHE_DIR"))
    name = PREFIX + source_digest()
    folder = base / name
    try:
        folder.mkdir(parents=True, exist_ok=True)
        os.utime(folder)  # marks it in use for prune()
    except OSError:
        pass  # numba then finds no writable cache and compiles without one
    os.environ["NUMBA_CACHE_DIR"] = str(folder)
    config = sys.modules.get("numba.core.config")
    if config is not None:
        config.CACHE_DIR = str(folder)
    prune(base, name)
    return folder


def twin(py_func, suffix: str, replace: dict | None = None, **options):
    """Compile ``py_func`` with ``options`` under a cache name of its own.

    numba keys its on-disk cache by the function's qualified name, line and
    bytecode, not by its flags: a serial and a ``parallel=True`` dispatcher
    of one function share one entry, so the one compiled second loads the
    first one's machine code from then on (measured: the serial dispatcher
    of a prange loop ran on two threads, the parallel one on one). The twin
    is a copy of the function whose qualified name ends in ``suffix``.

    Parameters
    ----------
    py_func : function
        The Python source function (not a dispatcher).
    suffix : str
        Appended to its name and qualified name, e.g. ``"_serial"``.
    replace : dict, optional
        Global names the twin resolves to other objects (a serial driver
        loop calling the serial twins of its kernels); the twin reads a copy
        of the module's globals taken now, so make it after everything it uses.
    **options
        ``numba.njit`` options (``cache=True`` for a cached twin).

    Returns
    -------
    numba dispatcher
    """
    import types

    from numba import njit

    scope = py_func.__globals__ if not replace else {**py_func.__globals__, **replace}
    clone = types.FunctionType(py_func.__code__, scope,
                               py_func.__name__ + suffix, py_func.__defaults__,
                               py_func.__closure__)
    clone.__qualname__ = py_func.__qualname__ + suffix
    clone.__module__ = py_func.__module__
    clone.__doc__ = py_func.__doc__
    return njit(**options)(clone)


_SERIAL_TWINS: dict = {}  # parallel dispatcher -> its serial twin, filled at import


def serial_twin(dispatcher):
    """The serial twin (:func:`twin`, suffix ``_serial``) of a ``parallel=True``
    dispatcher whose calls take a ``par`` flag, registered for :func:`for_call`."""
    serial = twin(dispatcher.py_func, "_serial", cache=True)
    _SERIAL_TWINS[dispatcher] = serial
    return serial


def for_call(dispatcher, par) -> object:
    """``dispatcher`` for a parallel call, its :func:`serial_twin` for a serial one
    (a serial call of the parallel dispatcher would compile its parallel regions)."""
    return dispatcher if par else _SERIAL_TWINS[dispatcher]
