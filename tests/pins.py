"""Pinned numbers: exact on the platform that made them, within measured bounds elsewhere.

Why two tiers: the last bits of a run depend on the machine, not only on the code.  The
setup's linear algebra (controller realisations, input gains, the rest state, the
eigenvalues) goes through OpenBLAS, which picks its kernels by CPU (``Haswell`` on an AMD
EPYC with AVX2, ``SkylakeX`` on an Intel Xeon with AVX-512: other summation orders, other FMA
use).  An adaptive integrator turns a one-ulp change of a gain into another step sequence, so
a completed run's ``n_rhs`` and its ISEs' last digits move; a run that leaves its bounds has
grown exponentially and carries the change along.  Measured on the crane pins
(``tests/data/crane_pins.json``, made on an AMD EPYC, against ``crane_pins_intel.json``, made
on an Intel Xeon with AVX-512 with the same code and packages, and against this machine's
OpenBLAS ``Sandybridge`` kernels forced with ``OPENBLAS_CORETYPE``):

========================================  =================  ============================
quantity                                  largest change     bound used across machines
========================================  =================  ============================
ISE of a completed run (rtol 1e-8)        6.5e-9 relative    1e-7 relative
``n_rhs`` of a completed run              0.22 %             1 %
time a diverging run left its bounds      0.33 %             2 %
ISE of a diverging run                    84 %               not compared
spectral abscissa                         2.4e-10 1/s        1e-7 relative, 1e-7 1/s
stability verdict, status, onset Ts       none               exact (onset: 1e-6)
========================================  =================  ============================

(the spectral abscissa, from the loop assembled of the plant's Jacobian and the controllers'
matrices, between OpenBLAS kernels; Intel's file holds the abscissas of the earlier
whole-loop difference Jacobian, which moved by up to 4.2e-4 1/s between kernels and lie
within 3.4e-4 1/s of today's: ``test_two_platforms_agree_within_the_cross_platform_bounds``.)

On the platform that made a file (:func:`numerics_platform` equal to the file's
``"platform"``) the pins are exact: ``n_rhs`` equal, ISEs to 1e-9, as before this split.
Re-pinning (``tests/data/make_crane_pins.py``) records the platform it ran on.
"""

from __future__ import annotations

import json
import math
import pathlib
import platform

import pytest

DATA = pathlib.Path(__file__).parent / "data"

#: cross-platform bounds (table above: the measured largest change, then a margin of 5 to 400)
ISE_REL = 1e-7
N_RHS_REL = 1e-2
T_LEFT_REL = 2e-2
ABSCISSA_TOL = 1e-7  # relative, and absolute in 1/s


def numerics_platform() -> str:
    """What decides the last bits of a run here: CPU, libm, packages, SIMD and BLAS kernels."""
    import llvmlite.binding as llvm
    import numba
    import numpy
    import scipy
    import scipy.linalg  # noqa: F401  (loads scipy's OpenBLAS, so that it is listed)
    import threadpoolctl

    try:
        from numpy._core._multiarray_umath import __cpu_features__ as feats
    except ImportError:  # pragma: no cover - another numpy layout: no SIMD detail
        feats = {}
    simd = ",".join(
        k for k in ("X86_V4", "X86_V3", "AVX512F", "AVX2", "FMA3", "ASIMD") if feats.get(k)
    )
    blas = sorted(
        f"{i['internal_api']} {i.get('version')} {i.get('architecture')}"
        for i in threadpoolctl.threadpool_info()
        if i["user_api"] == "blas"
    )
    return "; ".join(
        [
            f"{platform.machine()} {llvm.get_host_cpu_name()}",
            "libc " + " ".join(platform.libc_ver()),
            f"numpy {numpy.__version__} ({simd})",
            f"scipy {scipy.__version__}",
            f"numba {numba.__version__}",
            "blas " + " | ".join(blas),
        ]
    )


def load(name: str) -> dict:
    """The pin file ``tests/data/<name>``, with ``"exact"`` set when it was made here."""
    data = json.loads((DATA / name).read_text())
    data["exact"] = data.get("platform") == numerics_platform()
    return data


def kind(status: str) -> str:
    """The status without its parenthesis (the bounds are named by the plant)."""
    return status.split(" (")[0]


def _abscissa_close(a, b, rel, abs_=1e-12):
    if a is None or b is None:
        return a is b
    if math.isinf(a) or math.isinf(b) or math.isnan(a) or math.isnan(b):
        return (math.isinf(a) and math.isinf(b)) or (math.isnan(a) and math.isnan(b))
    return a == pytest.approx(b, rel=rel, abs=abs_)


def check(got: dict, pin: dict, exact: bool, where: str = "", sampled: bool = False) -> None:
    """Assert that the run ``got`` reproduces ``pin`` (both dicts of the pin file's keys).

    ``exact``: the same platform (``n_rhs`` equal, ISEs to 1e-9); otherwise the bounds of the
    module docstring.  Keys missing from ``pin`` are not compared.
    """
    ctx = (where, got)
    if "status" in pin:
        assert kind(got["status"]) == kind(pin["status"]), ctx
    if "stable" in pin:
        assert got["stable"] == pin["stable"], ctx
    completed = kind(pin.get("status", "completed")) == "completed"
    if exact:
        if "n_rhs" in pin:
            assert got["n_rhs"] == pin["n_rhs"], ctx
        if "t_end" in pin:
            assert got["t_end"] == pytest.approx(pin["t_end"], rel=1e-12), ctx
        for k in ("ISE_y1", "ISE_y2"):
            if k in pin:
                assert got[k] == pytest.approx(pin[k], rel=1e-9), (k, *ctx)
        if "spectral_abscissa" in pin:
            # sampled loops' output rows are central differences of h: 1e-7
            rel = 1e-7 if sampled else 1e-9
            a, b = got["spectral_abscissa"], pin["spectral_abscissa"]
            assert _abscissa_close(a, b, rel), ("spectral_abscissa", *ctx)
        return
    if "n_rhs" in pin and completed:
        assert got["n_rhs"] == pytest.approx(pin["n_rhs"], rel=N_RHS_REL), ctx
    if "t_end" in pin:
        assert got["t_end"] == pytest.approx(
            pin["t_end"], rel=1e-12 if completed else T_LEFT_REL
        ), ctx
    if completed:
        for k in ("ISE_y1", "ISE_y2"):
            if k in pin:
                assert got[k] == pytest.approx(pin[k], rel=ISE_REL), (k, *ctx)
    if "spectral_abscissa" in pin:
        a, b = got["spectral_abscissa"], pin["spectral_abscissa"]
        assert _abscissa_close(a, b, ABSCISSA_TOL, ABSCISSA_TOL), ("spectral_abscissa", *ctx)
