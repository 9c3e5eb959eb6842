"""Sweeps on Dask (issue 13): a LocalCluster of two worker processes gives exactly the rows
of the in-process sweep, through the library and through ``dobadrc sweep --dask ADDRESS``,
and a worker killed in the middle of a sweep loses and duplicates nothing.

Reference: the in-process sweep of the same points (the fast engine's runs are independent
of how they are chunked, so the rows must agree exactly)."""

import os
import signal

import pytest

distributed = pytest.importorskip("distributed")

from dobadrc.cli import main  # noqa: E402
from dobadrc.config import load_config  # noqa: E402
from dobadrc.store import DaskExecutor, open_store  # noqa: E402
from dobadrc.studies import grid_points, run_sweep  # noqa: E402

from .test_store import _argv, _rows  # noqa: E402


@pytest.fixture(scope="module")
def cluster():
    with DaskExecutor("local:2") as ex:  # the LocalCluster path of the command line
        yield ex


def _points(sc):
    return grid_points(["roeso_adrc", "dob_adrc"], [0.5 + 0.02 * k for k in range(40)],
                       {"m": [0.9, 1.1]}, plant=sc.plant)  # fmt: skip


def test_two_workers_give_the_in_process_rows_and_survive_a_killed_worker(
    cluster, pendulum_config, tmp_path
):
    sc = load_config(str(pendulum_config))
    pts = _points(sc)
    ref = run_sweep(sc, pts, progress=False, chunk=10)

    killed = []

    class KillOneWorker:  # the executor, with one worker SIGKILLed after the first chunk
        def map(self, job, chunks):
            for n, item in enumerate(cluster.map(job, chunks)):
                if n == 0:
                    killed.append(sorted(cluster.workers().values())[0])
                    os.kill(killed[0], signal.SIGKILL)
                yield item

    store_path = tmp_path / "s.sqlite"
    with open_store(str(store_path)) as store:
        rows = run_sweep(sc, pts, progress=False, chunk=10, store=store, executor=KillOneWorker())
    assert rows == ref  # every row, exactly, in the order of the points
    assert killed and killed[0] not in cluster.workers().values()  # it died (and was replaced)
    stored = _rows(store_path)  # asserts: no duplicates
    assert len(stored) == len(pts) == 160
    assert sorted(r["ISE_th"] for r in stored.values()) == sorted(r["ISE_th"] for r in ref)


def test_command_line_on_a_running_scheduler(cluster, pendulum_config, tmp_path, capsys):
    address = cluster.client.scheduler.address
    assert address.startswith("tcp://127.0.0.1:")
    assert main(_argv(pendulum_config, tmp_path / "a.sqlite", tmp_path / "a")) == 0
    assert main(_argv(pendulum_config, tmp_path / "b.sqlite", tmp_path / "b", "0.5:1.5:10",
                      "--dask", address, "--chunk", "7")) == 0  # fmt: skip
    a = (tmp_path / "a" / "sweep.csv").read_bytes()
    assert a == (tmp_path / "b" / "sweep.csv").read_bytes()
    assert _rows(tmp_path / "a.sqlite") == _rows(tmp_path / "b.sqlite")
    assert "100 computed and committed" in capsys.readouterr().out
    import dask

    with dask.config.set({"distributed.comm.timeouts.connect": "2s"}):
        assert main(_argv(pendulum_config, tmp_path / "c.sqlite", tmp_path / "c", "1.0",
                          "--dask", "tcp://127.0.0.1:1")) == 2  # fmt: skip
    assert "cannot reach the scheduler" in capsys.readouterr().err
