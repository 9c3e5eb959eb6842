"""The plants of the comparison study, each a scenario factory ``scheme -> Scenario``.

Every case is a rest-to-rest move with a load step after it, on a plant of the library,
controlled at the order its input-to-output relative degree gives (see each plant's
docstring for ``beta``).  The crane is the paper's scenario (SPEC section 2, force
injection).  Tunings are the paper's ``(wn [rad/s], zeta, eps)``; every scheme is built from
them at matched bandwidth (:func:`~dobadrc.design.design_from_paper`).

=========  =====  ======================  ================  ===========================
case       n      beta                    (wn, zeta, eps)   move, load step
=========  =====  ======================  ================  ===========================
crane      2, 4   eq 25, 28 (Table I)     SPEC section 2    SPEC section 2
pendulum   2      1/(m l^2) = 4           (6, 1, 0.2)       0 -> 1 rad in 0.6 s, 0.3 N m
dc_motor   3      K/(J L) = 2             (4, 1, 0.2)       0 -> 1 rad in 3.2 s, 0.02 N m
two_mass   4      k/(J1 J2) = 25000       (10, 1, 0.1)      0 -> 1 rad in 3 s, 0.1 N m
chain2     2      1                       (2, 1, 0.2)       0 -> 1 in 3.2 s, xi step 1
=========  =====  ======================  ================  ===========================
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ...disturbances import StepDisturbance
from ...loop import Channel, Scenario
from ...plants import chain, dc_motor, pendulum, two_mass
from ...references import RestToRest

__all__ = ["CASES", "CompareCase", "case_by_name", "config_case"]


@dataclass(frozen=True)
class CompareCase:
    """One plant of the study: ``build(scheme)`` gives its continuous, unlimited scenario."""

    name: str
    build: Callable[[str], Scenario]
    description: str

    def orders(self) -> tuple[int, ...]:
        """The channel orders n (PID pole placement needs every n <= 2)."""
        return tuple(ch.order for ch in self.build("dob_adrc").channels)


def _single(plant, n, beta, tuning, move, load, t_final, name):
    t0, t1 = move

    def build(scheme: str) -> Scenario:
        ch = Channel(
            0, 0, order=n, scheme=scheme, beta=beta, tuning=tuning,
            reference=RestToRest(0.0, 1.0, t0, t1),
        )  # fmt: skip
        return Scenario(plant, [ch], [load], t_final=t_final, name=f"{name}/{scheme}")

    return build


def _crane(scheme: str) -> Scenario:
    from ..crane import CraneScenario

    return CraneScenario().to_scenario(scheme)


CASES = (
    CompareCase("crane", _crane, "the paper's flexible crane (SPEC section 2)"),
    CompareCase(
        "pendulum",
        _single(pendulum(), 2, 4.0, (6.0, 1.0, 0.2), (0.5, 1.1), StepDisturbance(1, 0.3, 3.5), 5.0,
                "pendulum"),
        "pendulum with friction, torque input (n = 2)",
    ),
    CompareCase(
        "dc_motor",
        _single(dc_motor(), 3, 2.0, (4.0, 1.0, 0.2), (0.5, 3.7), StepDisturbance(1, 0.02, 5.0), 8.0,
                "dc_motor"),
        "DC motor with inductance, voltage input, position output (n = 3)",
    ),
    CompareCase(
        "two_mass",
        _single(two_mass(), 4, 25000.0, (10.0, 1.0, 0.1), (0.5, 3.5),
                StepDisturbance(1, 0.1, 5.0), 8.0, "two_mass"),
        "two-mass drive, flexible shaft, load position (n = 4)",
    ),
    CompareCase(
        "chain2",
        _single(chain(2), 2, 1.0, (2.0, 1.0, 0.2), (0.5, 3.7), StepDisturbance(1, 1.0, 5.0), 8.0,
                "chain2"),
        "the nominal chain e'' = u + xi (n = 2)",
    ),
)  # fmt: skip


def case_by_name(name: str, extra=()) -> CompareCase:
    """The case called ``name`` among ``extra`` (a config's loop) and the built-in ones
    (one-line error listing the known ones otherwise)."""
    for c in (*extra, *CASES):
        if c.name == name:
            return c
    known = ", ".join(c.name for c in (*extra, *CASES))
    raise ValueError(f"unknown plant {name!r} (known: {known})")


def config_case(path: str) -> CompareCase:
    """The loop of a ``dobadrc run`` config as a case: its plant, channels, references and
    disturbances, run continuous and unlimited (the study adds the sampled and limited
    variants itself).  Named after the config's ``name`` (or the file), prefixed
    ``config_`` where that is a built-in case's name."""
    import os

    from ..._toml import read_toml
    from ...config import scenario_from_config

    data = {k: v for k, v in read_toml(path).items() if k != "compare"}  # the study's table
    sc = scenario_from_config(data, os.path.dirname(os.path.abspath(path)))
    name = sc.name or os.path.splitext(os.path.basename(path))[0]
    if any(c.name == name for c in CASES):
        name = f"config_{name}"

    def build(scheme: str) -> Scenario:
        base = sc.with_scheme(scheme)
        # the study's base: continuous, unlimited and noiseless (it adds the sampled and
        # limited variants itself; the noise of a run is not the schemes' structure)
        chans = tuple(ch.replace(sample_time=None, limit=None, rate_limit=None, delay=False,
                                 noise=None) for ch in base.channels)  # fmt: skip
        return base.replace(channels=chans, name=f"{name}/{scheme}")

    return CompareCase(name, build, f"the loop of {os.path.basename(path)}")
