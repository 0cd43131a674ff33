"""Sweeps: declare cases (in code or TOML), run the unfinished ones, store each result.

Public API
----------
expand(block) -> list[CaseSpec]
    One block = ``kind``, ``problems`` (or ``problem``), ``methods`` (or
    ``formulations``), ``resolutions``, and optionally ``kernels``,
    ``tolerances``, ``stop``, ``t_end``: the cartesian product of the lists.
    A method that is not ours may name an external solver
    (``module:function``, ``file.py:function`` or an entry point;
    :mod:`reports.external`).
load_toml(path) -> list[CaseSpec]
    A TOML file of ``[[sweep]]`` blocks (see ``expand``)::

        [[sweep]]
        kind = "sph"
        problems = ["sod"]
        formulations = ["density-energy", "pressure-entropy"]
        resolutions = [80, 160, 320]

        [[sweep]]
        kind = "elliptic"
        problems = ["laplace-box"]
        methods = ["cg", "multigrid"]
        resolutions = [65]
        tolerances = [1e-4, 1e-8]

run_sweep(specs, store, runner=run_case_config, workers=None, scheduler=None,
          progress=True, connect_timeout=30.0, retry_failed=False) -> SweepSummary
    Runs every case whose key is not yet in the store, most expensive first,
    on a local process pool (one worker per core by default; ``workers=1``
    runs in this process) or on a Dask distributed cluster (``scheduler`` =
    its address). The parent writes each result to the store as soon as it
    arrives, so a killed sweep keeps every finished case and a re-run skips
    them. A progress bar (tqdm, on stderr) shows cases done, failed and the
    time left.

Faults
------
* A corrupt or truncated case file is reported (a
  :class:`reports.HydroverifyWarning` naming it) and its case run again.
* A transient failure (``cases.TRANSIENT_ERRORS``: out of memory, disk,
  files; a runner that raises; a worker process that dies) is reported and
  not stored, so the next sweep runs the case again; ``retry_failed``
  also re-runs stored cases whose status is not ``ok``.
* A result that cannot be written to the store is written to a rescue store
  in the temporary folder, and the warning says where.
* Pool workers exit when the parent dies (``PR_SET_PDEATHSIG`` on Linux,
  and a watchdog thread on the parent pid everywhere), so a SIGKILLed sweep
  leaves neither workers nor the resource tracker behind.
* An interrupt (Ctrl-C) cancels the cases not started and propagates;
  everything finished is stored.
provenance() -> dict
    Code version, package versions, machine and git commit, stored with
    every case.
"""

from __future__ import annotations

import itertools
import os
import tempfile
import threading
import time
import tomllib
import warnings
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path

from reports import HydroverifyWarning
from reports.store.cases import CaseSpec, code_version, run_case_config
from reports.store.store import ResultStore, case_key

_BLOCK_KEYS = {"kind", "problem", "problems", "method", "methods", "formulation",
               "formulations", "resolutions", "kernels", "tolerances", "stop", "t_end"}


def _as_list(block, *names):
    for name in names:
        if name in block:
            value = block[name]
            return list(value) if isinstance(value, (list, tuple)) else [value]
    return None


def expand(block: dict) -> list[CaseSpec]:
    """Cartesian product of one sweep block (see module notes)."""
    unknown = set(block) - _BLOCK_KEYS
    if unknown:
        raise ValueError(f"unknown sweep key(s) {sorted(unknown)}; known: {sorted(_BLOCK_KEYS)}")
    kind = block.get("kind")
    problems = _as_list(block, "problems", "problem")
    methods = _as_list(block, "methods", "formulations", "method", "formulation")
    resolutions = _as_list(block, "resolutions")
    for what, value in (("kind", kind), ("problems", problems), ("methods/formulations",
                                                                  methods),
                        ("resolutions", resolutions)):
        if not value:
            raise ValueError(f"a sweep block needs {what!r}; got block {block}")
    kernels = _as_list(block, "kernels") or [None]
    tolerances = _as_list(block, "tolerances") or [None]
    externals = {m: _external(kind, m) for m in methods}
    specs = []
    for prob, meth, kern, tol, res in itertools.product(problems, methods, kernels,
                                                        tolerances, resolutions):
        specs.append(CaseSpec(kind=kind, problem=prob, method=meth, resolution=res,
                              kernel=kern, tol=None if tol is None else float(tol),
                              stop=block.get("stop"), t_end=block.get("t_end"),
                              external=externals[meth]))
    return specs


def _external(kind, method) -> str | None:
    """``CaseSpec.external`` of a method that is not one of ours (None if ours)."""
    from reports.external import GROUPS, resolve

    if kind not in GROUPS or not isinstance(method, str):
        return None
    if kind == "sph":
        from solvers.sph.formulations import FORMULATIONS as known
    else:
        from solvers.elliptic.methods import METHODS as known
    return None if method in known else resolve(method, kind)


def load_toml(path) -> list[CaseSpec]:
    """Read a sweep file of ``[[sweep]]`` blocks."""
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"sweep file {path}: invalid TOML ({exc})") from None
    except OSError as exc:
        raise ValueError(f"sweep file {path}: cannot read ({exc.strerror})") from None
    blocks = data.get("sweep")
    if not isinstance(blocks, list) or not blocks:
        raise ValueError(f"sweep file {path}: needs at least one [[sweep]] block")
    return [spec for block in blocks for spec in expand(block)]


def provenance() -> dict:
    """What produced a result: code version, versions, machine, git commit."""
    from reports.environment import machine, versions

    v = versions()
    return {"code_version": code_version(), "versions": v, "machine": machine(),
            "git_commit": v.get("git_commit", "unknown")}


@dataclass
class SweepSummary:
    """What a sweep did: keys by case, and which ran now, were skipped or failed."""

    keys: dict = field(default_factory=dict)  # CaseSpec -> key
    ran: list = field(default_factory=list)
    skipped: list = field(default_factory=list)
    failed: list = field(default_factory=list)
    corrupt: list = field(default_factory=list)  # (spec, file) recomputed
    transient: list = field(default_factory=list)  # (spec, reason): not stored
    retried: list = field(default_factory=list)
    rescued: list = field(default_factory=list)  # (spec, path) written elsewhere
    wall_seconds: float = 0.0


def _cost(spec: CaseSpec) -> float:
    """Rough relative cost, to start the expensive cases first."""
    if spec.kind == "sph":
        return float(spec.resolution) ** 2
    return float(spec.resolution) ** 2 * 1e-3


# Thread pools of numba and of the BLAS behind numpy, read when a worker starts:
# pool workers must not oversubscribe the cores (BLAS threads spinning against
# each other made a 129^2 CG solve 50x slower in a 2-worker pool).
THREAD_VARIABLES = ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                    "MKL_NUM_THREADS")


@contextmanager
def _worker_threads(threads: int):
    """Set the thread variables while the pool's workers are spawned."""
    saved = {k: os.environ.get(k) for k in THREAD_VARIABLES}
    os.environ.update({k: str(threads) for k in THREAD_VARIABLES})
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


class _Progress:
    def __init__(self, total: int, enabled: bool):
        self.bar = None
        self.failed = 0
        if enabled and total:
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="case", dynamic_ncols=True, smoothing=0.1)
            self.bar.set_postfix(done=0, failed=0)

    def update(self, ok: bool) -> None:
        self.failed += 0 if ok else 1
        if self.bar is not None:
            self.bar.set_postfix(done=self.bar.n + 1, failed=self.failed, refresh=False)
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run_sweep(specs, store, runner=run_case_config, workers: int | None = None,
              scheduler: str | None = None, progress: bool = True,
              connect_timeout: float = 30.0, retry_failed: bool = False) -> SweepSummary:
    """Run the cases of ``specs`` that ``store`` does not hold yet (see module notes).

    Parameters
    ----------
    specs : iterable of CaseSpec
    store : ResultStore or path
    runner : callable
        ``runner(config) -> {"record": dict, "arrays": dict}``; must be
        importable by name in worker processes (a module-level function).
        ``"transient": True`` in its answer keeps the result out of the store.
    workers : int or None
        Local pool size (default: one per core); 1 runs in this process.
    scheduler : str or None
        Address of a Dask distributed scheduler (``tcp://host:8786``).
    progress : bool
        Show the progress bar.
    connect_timeout : float
        Seconds to wait for the Dask scheduler.
    retry_failed : bool
        Also run again the stored cases whose status is not ``ok``.

    Returns
    -------
    SweepSummary
    """
    t0 = time.perf_counter()
    store = store if isinstance(store, ResultStore) else ResultStore(store)
    prov = provenance()
    version = prov["code_version"]
    summary = SweepSummary()
    todo = []
    for spec in dict.fromkeys(specs):  # unique, in order
        key = case_key(spec.config(), version)
        summary.keys[spec] = key
        if store.path(key).exists():
            if store.has(key):
                if retry_failed and store.get(key).record.get("status") != "ok":
                    summary.retried.append(spec)
                    todo.append(spec)
                else:
                    summary.skipped.append(spec)
                continue
            summary.corrupt.append((spec, str(store.path(key))))
            warnings.warn(f"store file {store.path(key)} is corrupt or truncated; running "
                          f"{spec.label()} again", HydroverifyWarning, stacklevel=2)
        todo.append(spec)
    todo.sort(key=_cost, reverse=True)
    bar = _Progress(len(todo), progress)

    def record(spec, out) -> None:
        rec = out["record"]
        if out.get("transient"):
            _transient(summary, spec, rec.get("status", "a transient failure"))
            bar.update(False)
            return
        key = summary.keys[spec]
        try:
            store.put(key, spec.config(), rec, prov, out.get("arrays"))
        except OSError as exc:
            rescue = ResultStore(Path(tempfile.gettempdir()) / "hydroverify-rescue")
            path = rescue.put(key, spec.config(), rec, prov, out.get("arrays"))
            summary.rescued.append((spec, str(path)))
            warnings.warn(f"could not write {spec.label()} to the store "
                          f"({exc.strerror or exc}); wrote it to {path}",
                          HydroverifyWarning, stacklevel=2)
        ok = rec.get("status") == "ok"
        summary.ran.append(spec)
        if not ok:
            summary.failed.append(spec)
        bar.update(ok)

    def failed(spec, exc) -> None:
        _transient(summary, spec, f"{type(exc).__name__}: {exc}")
        bar.update(False)

    try:
        if not todo:
            pass
        elif scheduler is not None:
            _run_dask(todo, runner, scheduler, record, failed, connect_timeout)
        else:
            n = workers if workers is not None else (os.cpu_count() or 1)
            if n < 1:
                raise ValueError(f"workers must be >= 1; got {n}")
            if n == 1 or len(todo) == 1:
                for spec in todo:
                    try:
                        out = runner(spec.config())
                    except Exception as exc:  # a runner's own failure: not a result
                        failed(spec, exc)
                        continue
                    record(spec, out)
            else:
                _run_pool(todo, runner, min(n, len(todo)), record, failed, summary)
    finally:
        bar.close()
    summary.wall_seconds = time.perf_counter() - t0
    return summary


def _transient(summary, spec, reason: str) -> None:
    summary.transient.append((spec, reason))
    warnings.warn(f"{spec.label()} failed transiently ({reason}); not stored, it runs "
                  "again next time", HydroverifyWarning, stacklevel=3)


class SweepAborted(RuntimeError):
    """The pool broke (a worker died): the finished cases are stored, the rest are not."""


def _run_pool(todo, runner, n, record, failed, summary):
    threads = max(1, (os.cpu_count() or 1) // n)
    ctx = get_context("spawn")  # numba's threading layers are not fork-safe
    pool = ProcessPoolExecutor(max_workers=n, mp_context=ctx, initializer=_worker_init,
                               initargs=(os.getpid(),))
    try:
        with _worker_threads(threads):  # workers are spawned at the first submit
            pending = {pool.submit(runner, spec.config()): spec for spec in todo}
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                spec = pending.pop(fut)
                try:
                    out = fut.result()
                except BrokenProcessPool:
                    lost = [spec, *pending.values()]
                    raise SweepAborted(
                        f"a worker process died while the sweep ran (killed by the "
                        f"system, out of memory?); {len(summary.ran)} finished case(s) "
                        f"are stored, {len(lost)} are not: run the same command again "
                        "to resume") from None
                except Exception as exc:
                    failed(spec, exc)
                    continue
                record(spec, out)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


PARENT_POLL_SECONDS = 0.5


def _worker_init(parent_pid: int) -> None:
    """In each pool worker: exit when the parent dies (module notes)."""
    try:  # Linux: the kernel sends SIGKILL when the parent exits
        import ctypes
        import signal

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)

    def watch() -> None:
        while True:
            if os.getppid() != parent_pid:
                os._exit(1)
            time.sleep(PARENT_POLL_SECONDS)

    threading.Thread(target=watch, name="hydroverify-parent-watch", daemon=True).start()


def _run_dask(todo, runner, address, record, failed, timeout):
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise ValueError("--scheduler needs dask distributed: pip install "
                         "'hydroverify[cluster]'") from None
    try:
        client = Client(address, timeout=timeout)
    except (OSError, TimeoutError) as exc:
        raise ValueError(f"cannot connect to the Dask scheduler at {address!r}: {exc}") from None
    with client:
        futures = {client.submit(runner, spec.config(), pure=False): spec for spec in todo}
        for fut in as_completed(list(futures)):
            try:
                out = fut.result()
            except Exception as exc:  # a lost worker or a runner that raised
                failed(futures[fut], exc)
                continue
            record(futures[fut], out)
