"""numba caches that cannot serve stale code (``dobadrc._numba``).

* An index that cannot be unpickled (written by an older dobadrc whose types lived in a module
  since moved) is a cache miss, not a crash.
* Editing a function a cached kernel calls in another module, or a constant that callee
  reads, changes the result in a new process.  numba stamps a cache with the defining file
  alone; :func:`dobadrc._numba.stable_njit` adds the dependency digest.  Independent
  reference: the value each version of the callee computes, written out here (``x * 2 + 1``,
  then ``x * 3 + 1``, then ``x * 3 + 7``); the control is the same caller under plain
  ``numba.njit(cache=True)``, which numba's own stamp leaves stale."""

import pathlib
import subprocess
import sys
import textwrap

import pytest

_MODULE = """
import numba
from dobadrc._numba import stable_njit

@stable_njit(cache=True)
def tolerant(x):
    return 2.0 * x + 1.0

@numba.njit(cache=True)
def plain(x):
    return 2.0 * x + 1.0
"""


def _forge_indexes(folder: pathlib.Path) -> int:
    """Rewrite every cache index in ``folder`` so that its payload names a missing module
    (numba's format: a pickled version, then the pickled ``(stamp, overloads)``)."""
    import pickle

    n = 0
    for index in folder.rglob("*.nbi"):
        with open(index, "rb") as f:
            version = pickle.load(f)
        index.write_bytes(pickle.dumps(version) + b"cno_such_module_dobadrc_test\nThing\n.")
        n += 1
    return n


@pytest.mark.parametrize("name", ["tolerant", "plain"])
def test_an_unreadable_cache_index_is_a_miss(tmp_path, name):
    (tmp_path / "cached_mod.py").write_text(_MODULE)
    env_code = f"import cached_mod; print(cached_mod.{name}(3.0))"
    run = [sys.executable, "-c", env_code]
    env = {"PYTHONPATH": str(tmp_path), "NUMBA_CACHE_DIR": str(tmp_path / "nc"),
           "PATH": "/usr/bin:/bin"}  # fmt: skip
    first = subprocess.run(run, capture_output=True, text=True, cwd=tmp_path, env=env, timeout=300)
    assert first.returncode == 0 and first.stdout.split() == ["7.0"], first.stderr
    assert _forge_indexes(tmp_path / "nc") >= 1
    again = subprocess.run(run, capture_output=True, text=True, cwd=tmp_path, env=env, timeout=300)
    if name == "tolerant":  # compiled anew, the index written again
        assert again.returncode == 0 and again.stdout.split() == ["7.0"], again.stderr
        third = subprocess.run(run, capture_output=True, text=True, cwd=tmp_path, env=env,
                               timeout=300)  # fmt: skip
        assert third.returncode == 0 and third.stdout.split() == ["7.0"], third.stderr
    else:  # the control: numba's own dispatcher fails on the index
        assert again.returncode != 0
        assert "No module named 'no_such_module_dobadrc_test'" in again.stderr


CALLEE = """
import numba
OFFSET = 1.0
@numba.njit
def g(x):
    return x * 2.0 + OFFSET
"""

CALLER = """
import numba
from dobadrc._numba import stable_njit
from callee import g

@stable_njit(cache=True)
def ours(x):
    return g(x)

@numba.njit(cache=True)
def plain(x):
    return g(x)

print(ours(10.0), plain(10.0))
"""


def _run(tmp_path):
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PYTHONPATH": str(tmp_path),
           "PATH": "/usr/bin:/bin"}  # fmt: skip
    out = subprocess.run([sys.executable, str(tmp_path / "caller.py")], env=env, check=True,
                         capture_output=True, text=True, cwd=tmp_path)  # fmt: skip
    return tuple(float(v) for v in out.stdout.split())


def test_an_edited_callee_in_another_module_is_recompiled(tmp_path):
    (tmp_path / "callee.py").write_text(textwrap.dedent(CALLEE))
    (tmp_path / "caller.py").write_text(textwrap.dedent(CALLER))
    assert _run(tmp_path) == (21.0, 21.0)
    assert _run(tmp_path) == (21.0, 21.0)  # from the cache
    (tmp_path / "callee.py").write_text(CALLEE.replace("x * 2.0", "x * 3.0"))
    ours, plain = _run(tmp_path)
    assert ours == 31.0
    assert plain == 21.0  # the control: numba's stamp alone serves the old code
    (tmp_path / "callee.py").write_text(
        CALLEE.replace("x * 2.0", "x * 3.0").replace("OFFSET = 1.0", "OFFSET = 7.0")
    )
    assert _run(tmp_path)[0] == 37.0
