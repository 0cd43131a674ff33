"""The numba cache folder follows the whole solver source (solvers.compile_cache)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numba

from solvers import compile_cache
from solvers.compile_cache import PREFIX, base_folder, prune, source_digest

ROOT = Path(__file__).resolve().parents[1]


def _tree(tmp_path: Path) -> Path:
    root = tmp_path / "pkg"
    (root / "sub").mkdir(parents=True)
    (root / "a.py").write_text("x = 1\n")
    (root / "sub" / "b.py").write_text("y = 2\n")
    (root / "notes.txt").write_text("not source\n")
    return root


def test_digest_changes_with_any_source_file_and_only_with_source(tmp_path):
    root = _tree(tmp_path)
    first = source_digest(root)
    assert source_digest(root) == first and len(first) == compile_cache.DIGEST_CHARS
    (root / "notes.txt").write_text("edited\n")
    assert source_digest(root) == first  # not a .py file
    (root / "sub" / "b.py").write_text("y = 3\n")  # a callee's module changes
    second = source_digest(root)
    assert second != first
    (root / "sub" / "b.py").rename(root / "sub" / "c.py")  # same bytes, new name
    assert source_digest(root) not in (first, second)


def test_base_folder_respects_the_users_cache_dir_and_is_idempotent(tmp_path):
    user = tmp_path / "numba-cache"
    assert base_folder(str(user)) == user
    inherited = user / (PREFIX + "0123456789abcdef")  # a worker process's environment
    assert base_folder(str(inherited)) == user
    assert base_folder(None, tmp_path / "solvers") == tmp_path / "solvers" / "__pycache__"


def test_prune_removes_only_stale_folders_of_other_digests(tmp_path):
    keep, old, fresh = (PREFIX + c * 16 for c in "abc")
    for name in (keep, old, fresh, "unrelated"):
        (tmp_path / name).mkdir()
    day_ago = time.time() - 2 * compile_cache.STALE_SECONDS
    for name in (keep, old, "unrelated"):
        os.utime(tmp_path / name, (day_ago, day_ago))
    assert prune(tmp_path, keep) == [tmp_path / old]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([keep, fresh, "unrelated"])


def test_compiled_functions_cache_in_the_digest_folder():
    from solvers.sph.kernels import kernel_support

    folder = Path(os.environ["NUMBA_CACHE_DIR"])
    assert folder.name == PREFIX + source_digest()
    assert numba.config.CACHE_DIR == str(folder)
    assert Path(kernel_support._cache._cache_path).is_relative_to(folder)


def test_a_worker_process_finds_the_same_folder(tmp_path):
    """Set by the parent, inherited by a child that imports solvers again."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path), PYTHONPATH=str(ROOT))
    code = ("import os, solvers, subprocess, sys; p = os.environ['NUMBA_CACHE_DIR']; "
            "c = subprocess.run([sys.executable, '-c', 'import os, solvers; "
            "print(os.environ[\"NUMBA_CACHE_DIR\"])'], capture_output=True, text=True, "
            "check=True).stdout.strip(); print(p == c, p)")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True).stdout.split()
    assert out[0] == "True"
    assert Path(out[1]) == tmp_path / (PREFIX + source_digest())


_TWIN_MODULE = '''
import numpy as np
from numba import njit, prange
from solvers.compile_cache import twin

def _fill(a):
    for i in prange(a.shape[0]):
        a[i] = 2.0 * i

fill_par = njit(cache=True, parallel=True)(_fill)
fill_serial = twin(_fill, "_serial", cache=True)
fill_plain = njit(cache=True)(_fill)  # what the twin replaces: it shares fill_par's entry
'''

_TWIN_RUN = '''
import sys, numpy as np
sys.path.insert(0, sys.argv[1])
import twinmod as m
for name in ("fill_par", "fill_serial", "fill_plain"):
    f = getattr(m, name)
    a = np.zeros(8)
    f(a)
    assert np.array_equal(a, 2.0 * np.arange(8))
    hits = sum(f.stats.cache_hits.values())
    print(name, f.py_func.__qualname__, hits, len(f.overloads))
'''


def test_a_twin_has_its_own_cache_entry(tmp_path):
    """numba keys its disk cache by qualified name, line and bytecode, not flags:
    a plain dispatcher of the parallel one's function loads the parallel
    machine code (``fill_plain`` hits at once), the twin compiles its own."""
    (tmp_path / "twinmod.py").write_text(_TWIN_MODULE)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=str(ROOT))
    run = tmp_path / "run.py"
    run.write_text(_TWIN_RUN)
    first = subprocess.run([sys.executable, str(run), str(tmp_path)], env=env, check=True,
                           capture_output=True, text=True).stdout.split()
    rows = {first[k]: first[k + 1:k + 4] for k in range(0, len(first), 4)}
    assert rows["fill_par"][1] == "0"  # compiled, saved
    assert rows["fill_serial"][0] == "_fill_serial" and rows["fill_serial"][1] == "0"
    assert rows["fill_plain"][1] == "1"  # the collision the twin avoids
    indexes = sorted(p.name for p in (tmp_path / "cache").rglob("*.nbi"))
    assert len(indexes) == 2 and any("_fill_serial" in n for n in indexes), indexes


def test_every_parallel_multigrid_kernel_has_a_serial_twin():
    from solvers.compile_cache import for_call
    from solvers.elliptic.multigrid import fmg, kernels2d, kernels3d, stencil2d, stencil3d
    from solvers.elliptic.relaxation import kernels2d as r2
    from solvers.elliptic.relaxation import kernels3d as r3

    checked = 0
    for mod in (kernels2d, kernels3d, stencil2d, stencil3d, fmg):
        for name, obj in vars(mod).items():
            if getattr(obj, "targetoptions", {}).get("parallel") and not name.endswith("_par"):
                serial = getattr(mod, name + "_serial")
                assert not serial.targetoptions.get("parallel")
                assert serial.py_func.__qualname__ == obj.py_func.__qualname__ + "_serial"
                assert for_call(obj, False) is serial and for_call(obj, True) is obj
                checked += 1
    assert checked >= 18
    for mod in (r2, r3):  # the serial loop calls the serial kernels only
        scope = mod.relax_loop_serial.py_func.__globals__
        assert scope["jacobi_par"] is mod.jacobi_ser
        assert scope["red_black_par"] is mod.red_black_ser
        assert scope["resnorm_sq_par"] is mod.resnorm_sq_ser
