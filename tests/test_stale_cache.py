"""A numba cache index that cannot be unpickled (written by an older dobadrc whose types
lived in a module since moved) is a cache miss, not a crash (``dobadrc._numba``)."""

import pathlib
import subprocess
import sys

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
