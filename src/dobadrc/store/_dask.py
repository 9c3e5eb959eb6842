"""Dask as the scale-out engine of sweeps (optional extra: ``pip install dobadrc[dask]``).

::

    client (run_sweep)                          Dask workers
    ------------------                          ------------
    SweepJob ----- scatter once (broadcast) ---> job (plant compiled on first use, kept)
    chunk i  ----- submit(run_chunk) ---------> job.run(points) on the batch kernel
    store.add <--- rows, as chunks finish ----- (a lost worker's chunks rerun elsewhere)

The client is the only writer of the store: a chunk's rows reach it whole or not at all, so
a worker lost mid-chunk never leaves half a chunk stored; Dask recomputes the chunks of a
lost worker (its ``allowed-failures`` retries).  Each worker process runs one chunk at a time
with ``NUMBA_NUM_THREADS / worker threads`` kernel threads, so ``local:N`` on an N-core
machine runs N single-threaded batch kernels side by side.
"""

from __future__ import annotations

import dataclasses
import logging
import sys
import threading
import uuid

__all__ = ["DaskExecutor", "parse_dask_address"]

_KERNEL_LOCK = threading.Lock()  # one batch kernel at a time per worker process


def parse_dask_address(text: str) -> tuple:
    """``local`` / ``local:N`` -> ``("local", N or None)``; ``tcp://HOST:PORT`` (or another
    Dask scheme) -> ``("address", text)``; anything else raises ``ValueError``."""
    if text == "local" or text.startswith("local:"):
        n = text[6:]
        if not n:
            return ("local", None)
        if not n.isdigit() or int(n) < 1:
            raise ValueError(f"--dask local:N needs N >= 1 workers (got {text!r})")
        return ("local", int(n))
    if "://" in text and text.split("://", 1)[1]:
        return ("address", text)
    raise ValueError(f"--dask must be local, local:N or a scheduler address such as "
                     f"tcp://HOST:8786 (got {text!r})")  # fmt: skip


def run_chunk(job, points):
    """Run one chunk on a worker (module level, so Dask pickles it by reference)."""
    import numba
    from distributed import get_worker

    try:
        per = max(1, numba.config.NUMBA_NUM_THREADS // max(1, get_worker().state.nthreads))
    except ValueError:  # not on a worker (a synchronous test scheduler)
        per = None
    with _KERNEL_LOCK:
        return dataclasses.replace(job, threads=job.threads or per).run(points)


class DaskExecutor:
    """Run a sweep's chunks on a Dask cluster: ``local[:N]`` starts a
    ``distributed.LocalCluster`` of N single-thread worker processes bound to 127.0.0.1
    (default N: the cores), an address connects to a running scheduler.

    Use as a context manager (the local cluster is shut down on leaving), or pass an existing
    ``distributed.Client`` as ``client``.
    """

    def __init__(self, address: str = "local", client=None):
        try:
            from distributed import Client, LocalCluster
        except ImportError:  # pragma: no cover - the extra is in the test extra
            raise ValueError("--dask needs the dask extra: pip install 'dobadrc[dask]'") from None
        self.cluster = None
        if client is not None:
            self.client, self.address = client, "client"
            return
        kind, value = parse_dask_address(address)
        self.address = address
        try:
            if kind == "local":
                import os

                self.cluster = LocalCluster(
                    n_workers=value or os.cpu_count() or 1,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                    silence_logs=logging.ERROR,
                )
                self.client = Client(self.cluster)
            else:
                self.client = Client(value)  # Dask's connect timeout (30 s by default)
        except OSError as exc:
            self.close()
            raise ValueError(f"--dask {address}: cannot reach the scheduler ({exc})") from None

    def workers(self) -> dict:
        """``{worker address: pid}`` of the cluster's workers."""
        import os

        return self.client.run(os.getpid)

    def map(self, job, chunks):
        """Yield ``(index, rows)`` for every chunk as its task finishes (any order)."""
        from distributed import as_completed

        _ship_user_modules()
        remote = self.client.scatter(job, broadcast=True, hash=False)
        tag = uuid.uuid4().hex[:8]
        futures = {
            self.client.submit(run_chunk, remote, part, key=f"dobadrc-chunk-{tag}-{i}",
                               pure=False): i for i, part in enumerate(chunks)
        }  # fmt: skip
        try:
            for fut in as_completed(futures):
                rows = fut.result()
                i = futures[fut]
                fut.release()
                yield i, rows
        finally:
            self.client.cancel(list(futures))

    def close(self) -> None:
        """Close the client and the local cluster it started."""
        for obj in (getattr(self, "client", None), self.cluster):
            if obj is not None:
                try:
                    obj.close()
                except Exception:  # noqa: BLE001 - closing a broken cluster must not mask why
                    pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _ship_user_modules() -> None:
    """Plants loaded from a config's ``file`` live in a module that workers cannot import:
    pickle their functions by value."""
    import cloudpickle

    for name, mod in list(sys.modules.items()):
        if name.startswith("dobadrc_user_"):
            cloudpickle.register_pickle_by_value(mod)
