"""The comparison study: every scheme on every case, continuous and sampled, with and
without input limits, plus a beta-scale sweep.

Matching rule (the same for every plant): each scheme is built from the case's
``(wn, zeta, eps)`` (:func:`~dobadrc.design.design_from_paper`), so all share the controller
poles ``q(s; wn)`` and the observer bandwidth ``wn/eps``; LESO-ADRC's observer has one pole
more at that bandwidth, and PID (n <= 2 only) places the poles of ROESO-ADRC's loop
``p_o p_c`` (with back-calculation anti-windup, tracking time ``sqrt(T_i T_d)``).  Equal
tracking and observer bandwidths is how engineers compare ADRC designs (Gao 2003): equal
noise sensitivity at high frequency, equal speed, so the differences are what the
structure does with the disturbance.

Limits: the limited variants clip each channel's total input at
``|u_hold| + limit_fraction (peak - |u_hold|)``, with ``peak`` the largest and ``u_hold`` the
final input of the continuous, unlimited DOB+ADRC run of that case: the holding input (the
crane's E1 carries about 619 V of its 641 V peak just to hold the load) stays available and
``1 - limit_fraction`` (20 %) of the transient headroom is taken away, so a limit acts on
every plant whatever its units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..._vocabulary import COMPARED_SCHEMES
from ...simulation import simulate
from ...studies import grid_points, run_sweep
from ._cases import CASES, CompareCase, case_by_name, config_case

__all__ = ["CompareSettings", "Variant", "compare", "variants", "beta_interval"]

COLUMNS = (
    "plant", "scheme", "variant", "sample_time", "limited", "channel", "input", "order",
    "ISE", "IAE", "rms_input", "peak_input", "limit", "status", "stable", "beta_min_stable",
    "beta_max_stable",
)  # fmt: skip


@dataclass(frozen=True)
class Variant:
    """How the controllers run: continuous, or sampled at ``sample_time`` [s]; limited or not."""

    label: str
    sample_time: float | None
    limited: bool


@dataclass(frozen=True)
class CompareSettings:
    """What the study runs (``[compare]`` table of ``dobadrc compare --config``)."""

    plants: tuple = tuple(c.name for c in CASES)
    schemes: tuple = COMPARED_SCHEMES
    sample_times: tuple = (1e-3, 5e-3)
    discretization: str = "tustin"
    limit_fraction: float = 0.8
    beta_scales: tuple = field(default_factory=lambda: tuple(np.geomspace(0.1, 10.0, 41)))
    engine: str = "fast"
    #: cases beside the built-in ones: the loop of a ``dobadrc run`` config (``config_case``)
    cases: tuple = ()

    def case(self, name: str) -> CompareCase:
        """The case ``name``: one of :attr:`cases` or a built-in one."""
        return case_by_name(name, self.cases)

    def __post_init__(self):
        from ...design import DISCRETIZATIONS
        from ...design import SCHEMES as KNOWN

        for p in self.plants:
            self.case(p)
        if not self.plants:
            raise ValueError("compare plants: give at least one")
        for s in self.schemes:
            if s not in KNOWN:
                raise ValueError(f"compare schemes: unknown {s!r} (known: {', '.join(KNOWN)})")
        if not self.schemes or len(set(self.schemes)) != len(self.schemes):
            raise ValueError("compare schemes: give each scheme once, at least one")
        for ts in self.sample_times:
            if not (isinstance(ts, (int, float)) and math.isfinite(ts) and 1e-6 <= ts <= 1.0):
                raise ValueError(f"compare sample_times must be in [1e-6, 1] s (got {ts!r})")
        if self.discretization not in DISCRETIZATIONS:
            raise ValueError(f"compare discretization must be one of {', '.join(DISCRETIZATIONS)}")
        if not 0.0 < self.limit_fraction <= 1.0:
            raise ValueError(f"compare limit_fraction must be in (0, 1] ({self.limit_fraction!r})")
        b = np.asarray(self.beta_scales, dtype=float)
        if b.ndim != 1 or b.size < 1 or not np.all(np.isfinite(b)) or np.any(b <= 0):
            raise ValueError("compare beta_scales must be numbers > 0")
        if self.engine not in ("fast", "reference"):
            raise ValueError(f"compare engine must be fast or reference ({self.engine!r})")


def variants(settings: CompareSettings) -> list[Variant]:
    """Continuous, then each sample time unlimited, then each sample time limited."""
    out = [Variant("continuous", None, False)]
    m = settings.discretization
    for limited in (False, True):
        for ts in settings.sample_times:
            tag = f"{m}_{ts * 1e3:g}ms" + ("_limited" if limited else "")
            out.append(Variant(tag, float(ts), limited))
    return out


def beta_interval(betas, stable) -> tuple[float, float]:
    """The contiguous stable beta scales around 1: ``(lowest, highest)``; NaN if 1 is not."""
    betas = np.asarray(betas, dtype=float)
    stable = np.asarray(stable, dtype=bool)
    order = np.argsort(betas)
    betas, stable = betas[order], stable[order]
    k = int(np.argmin(np.abs(np.log(betas))))
    if not stable[k]:
        return math.nan, math.nan
    lo = hi = k
    while lo > 0 and stable[lo - 1]:
        lo -= 1
    while hi < betas.size - 1 and stable[hi + 1]:
        hi += 1
    return float(betas[lo]), float(betas[hi])


def _limits(case, fraction):
    """Per channel: ``|u_hold| + fraction (peak - |u_hold|)`` of the continuous DOB+ADRC run."""
    res = simulate(case.build("dob_adrc"))
    sig = res.signals()
    out = []
    for name in res.channel_names:
        u = np.abs(sig[f"{name}.input"])
        out.append(float(u[-1] + fraction * (np.max(u) - u[-1])))
    return tuple(out)


def _scenario(case, scheme, variant: Variant, limits, method):
    sc = case.build(scheme)
    if variant.sample_time is None:
        return sc
    chans = tuple(
        ch.replace(
            sample_time=variant.sample_time,
            discretization=method,
            limit=lim if variant.limited else None,
        )
        for ch, lim in zip(sc.channels, limits, strict=True)
    )
    return sc.replace(channels=chans)


@dataclass
class CompareResult:
    """Rows of ``compare.csv``, the continuous traces for the figures, what was skipped."""

    settings: CompareSettings
    rows: list
    traces: dict
    skipped: list


def compare(settings: CompareSettings | None = None, log=print) -> CompareResult:
    """Run the study; ``log`` receives one line per case."""
    settings = settings or CompareSettings()
    rows, traces, skipped = [], {}, []
    var = variants(settings)
    for name in settings.plants:
        case = settings.case(name)
        orders = case.orders()
        limits = _limits(case, settings.limit_fraction)
        for scheme in settings.schemes:
            if scheme == "pid" and max(orders) > 2:
                skipped.append(
                    (name, scheme, f"PID pole placement exists for n <= 2 (orders {orders})")
                )
                continue
            base = case.build(scheme)
            sweep = run_sweep(
                base, grid_points([scheme], settings.beta_scales), settings.engine,
                progress=False,
            )  # fmt: skip
            b_lo, b_hi = beta_interval([r["beta_scale"] for r in sweep],
                                       [r["stable"] for r in sweep])  # fmt: skip
            for v in var:
                sc = _scenario(case, scheme, v, limits, settings.discretization)
                res = simulate(sc, settings.engine)
                if v.label == "continuous":
                    traces[(name, scheme)] = res.signals()
                m = res.metrics()
                for k, (ch, lim) in enumerate(zip(sc.channel_names, limits, strict=True)):
                    mc = m[ch]
                    rows.append(dict(
                        plant=name, scheme=scheme, variant=v.label,
                        sample_time=v.sample_time if v.sample_time else 0.0,
                        limited=v.limited, channel=ch,
                        input=sc.plant.inputs[sc.channels[k].input], order=orders[k],
                        ISE=mc["ISE"],
                        IAE=mc.get("IAE", math.nan), rms_input=mc.get("rms_input", math.nan),
                        peak_input=mc.get("peak_input", math.nan),
                        limit=lim if v.limited else math.nan, status=res.status,
                        stable=res.stable, beta_min_stable=b_lo, beta_max_stable=b_hi,
                    ))  # fmt: skip
        log(f"compare: {name} done")
    return CompareResult(settings, rows, traces, skipped)


_CONFIG_KEYS = {
    "plants": "a list of plant names",
    "schemes": "a list of scheme names",
    "sample_times": "a list of sample times [s]",
    "discretization": "a discretisation name",
    "limit_fraction": "a number in (0, 1]",
    "beta_scales": "a list of beta scales > 0",
    "engine": "fast or reference",
}


def settings_from_config(path: str) -> CompareSettings:
    """:class:`CompareSettings` from the ``[compare]`` table of a TOML file.

    A file that is also a loop (``[plant]`` and ``[[channel]]``, as ``dobadrc run`` reads
    them) adds that loop as a case, and the study runs on it alone unless ``plants`` says
    otherwise.  Keys (all optional): ``plants``, ``schemes``, ``sample_times`` [s],
    ``discretization``, ``limit_fraction``, ``beta_scales``, ``engine``; each is checked with
    its name in the error.
    """
    from ..._toml import read_toml

    doc = read_toml(path)
    table = doc.get("compare")
    changes = {}
    if "plant" in doc or "channel" in doc:  # a loop: the study runs on it
        user = config_case(path)
        changes = {"cases": (user,), "plants": (user.name,)}
        table = {} if table is None else table
    if not isinstance(table, dict):
        raise ValueError(f"config file {path}: needs a [compare] table, or a loop ([plant] "
                         "and [[channel]] as dobadrc run reads them)")  # fmt: skip
    for key, value in table.items():
        if key not in _CONFIG_KEYS:
            raise ValueError(
                f"config [compare]: unknown key {key!r} (known: {', '.join(_CONFIG_KEYS)})"
            )
        want_list = key in ("plants", "schemes", "sample_times", "beta_scales")
        want_str = key in ("plants", "schemes", "discretization", "engine")
        items = value if want_list else [value]
        if want_list and not isinstance(value, list):
            raise ValueError(f"config [compare] {key} must be {_CONFIG_KEYS[key]} (got {value!r})")
        for v in items:
            ok = (
                isinstance(v, str)
                if want_str
                else (isinstance(v, (int, float)) and not isinstance(v, bool))
            )
            if not ok:
                raise ValueError(
                    f"config [compare] {key} must be {_CONFIG_KEYS[key]} (got {value!r})"
                )
        changes[key] = tuple(value) if want_list else value
    try:
        return CompareSettings(**changes)
    except ValueError as exc:
        raise ValueError(f"config [compare]: {exc}") from None
