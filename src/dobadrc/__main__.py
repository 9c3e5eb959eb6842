"""``python -m dobadrc``: same as the ``dobadrc`` console script."""

from ._entry import run

if __name__ == "__main__":  # not when a spawned process (a Dask worker) re-imports this module
    run()
