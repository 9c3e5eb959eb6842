"""Processor-in-the-loop on the host: the sampled-data simulation with every channel's
controller exported as C, compiled, and stepped in place of the Python one.

::

    plant (scipy DOP853 between samples)  <--- u held ---  [ compiled NAME_step_bounded ]
        |                                                          ^
        +---- y(t_k) ---> e_k = y - r ------------------------------+

The reference engine calls the compiled ``NAME_step_bounded`` at every sample with the
bounds it computes for the total input (magnitude and rate limits minus the feedforward),
exactly where it would call :meth:`~dobadrc.design.DiscreteController.step`.
"""

from __future__ import annotations

import os

from ..loop import build
from ..simulation import simulate
from ..simulation._reference_engine import discrete_controllers
from ._export import export_c, load_c_controller

__all__ = ["channel_c_name", "compare_pil", "export_loop_controllers", "simulate_pil"]


def channel_c_name(scenario, c: int) -> str:
    """C prefix of channel ``c``'s controller: ``dobadrc_<scheme>_<channel name>``."""
    ch = scenario.channels[c]
    scheme = ch.design().scheme
    label = "".join(ch_ if ch_.isalnum() else "_" for ch_ in (ch.name or f"ch{c}"))
    return f"dobadrc_{scheme}_{label}"


def _comment(scenario, c, controller, dc) -> str:
    ch = scenario.channels[c]
    return (
        f"{controller!r}\n"
        f"channel {ch.name or c} of the loop '{scenario.name or scenario.plant.name}' "
        f"(plant {scenario.plant.name}), beta scale {ch.beta_scale!r}\n"
        f"sample time {dc.Ts!r} s, discretisation {ch.discretization}\n"
        "exported for processor-in-the-loop: the loop's limits act on the total input\n"
        "(feedforward included) and reach the controller through NAME_step_bounded"
    )


def export_loop_controllers(scenario, out_dir: str, real: str = "double") -> list:
    """Export every channel's sampled controller of ``scenario`` into ``out_dir``; returns
    ``[(name, c_path, nstates), ...]`` per channel."""
    setup = build(scenario)
    if not setup.sampled:
        raise ValueError("processor-in-the-loop needs a sampled-data loop (a sample time)")
    out = []
    for c, (dc, ctrl) in enumerate(
        zip(discrete_controllers(setup), setup.controllers, strict=True)
    ):
        name = channel_c_name(scenario, c)
        _, src = export_c(dc, out_dir, name, comment=_comment(scenario, c, ctrl, dc), real=real)
        out.append((name, src, dc.system.nstates))
    return out


def simulate_pil(scenario, out_dir: str, real: str = "double", *, record: bool = True):
    """Export, compile and run the loop with its C controllers (reference engine).

    Returns ``(result, sources)``: the :class:`~dobadrc.simulation.SimulationResult` and the
    paths of the generated ``.c`` files.
    """
    exported = export_loop_controllers(scenario, out_dir, real)
    ts = scenario.sample_time
    ctrls = [load_c_controller(src, name, n, real=real, Ts=ts) for name, src, n in exported]
    res = simulate(scenario, "reference", record=record, controllers=ctrls)
    return res, [os.path.abspath(src) for _, src, _ in exported]


def compare_pil(scenario, out_dir: str, real: str = "double", *, record: bool = False):
    """The loop with its compiled C controllers next to the same loop with the Python ones,
    both on the reference engine.

    Returns ``(record, result)``: ``{"sources", "real", "status_c", "status_python",
    "ISE_c", "ISE_python", "max_relative_ISE_difference"}`` (ISE per channel name) and the
    :class:`~dobadrc.simulation.SimulationResult` of the C run (recorded if ``record``).
    """
    res_c, sources = simulate_pil(scenario, out_dir, real, record=record)
    res_py = simulate(scenario, "reference", record=False)
    names = [ch.name or str(c) for c, ch in enumerate(scenario.channels)]
    ise_c = {k: res_c.ISE(c) for c, k in enumerate(names)}
    ise_py = {k: res_py.ISE(c) for c, k in enumerate(names)}
    rel = max(abs(ise_c[k] - ise_py[k]) / abs(ise_py[k]) if ise_py[k] else abs(ise_c[k])
              for k in names)  # fmt: skip
    return {
        "sources": sources,
        "real": real,
        "status_c": res_c.status,
        "status_python": res_py.status,
        "ISE_c": ise_c,
        "ISE_python": ise_py,
        "max_relative_ISE_difference": rel,
    }, res_c
