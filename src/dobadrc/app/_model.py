"""What the tuning page computes, without the page: a configuration in, an evaluation out.

The page's state *is* a configuration dict (the TOML of ``dobadrc run``): every widget edits
one key of it, :meth:`AppModel.evaluate` builds the scenario from it exactly as ``dobadrc
run`` does (same parser, the plant built once at start), and "Export" writes it.  So the ISE
the page shows is the ISE ``dobadrc run`` gives for the exported file.

::

    widgets --edit--> config dict --scenario_from_config--> Scenario --simulate--> result
                          |                                    |
                          +--> TOML (export)                   +--> per channel: controller
                                                                     -> Bode, margins, interval
"""

from __future__ import annotations

import copy
import json
import math
import time
from dataclasses import dataclass, field

import numpy as np

from .._toml import dumps
from ..config._parser import scenario_from_config
from ..simulation import simulate

__all__ = ["MARGINS_ON", "AppModel", "ChannelAnalysis", "Evaluation"]

#: Bode grid [rad/s]
OMEGA = np.logspace(-2, 3, 300)


@dataclass
class ChannelAnalysis:
    """One channel's linear analysis.

    ``bode``: label -> magnitude [dB] on :data:`OMEGA` of the nominal chain ``e^(n) = beta u
    + xi`` (``e/xi``, the disturbance estimate ``z/xi`` and its residual where the scheme has
    them); ``margins``: the numbers of :class:`~dobadrc.analysis.LoopMargins` and the
    beta-scale interval, of the loop on the plant or on the nominal chain as ``"on"`` says
    (``None`` where a margin does not exist; the sampled loop's when the channel is sampled).
    """

    bode: dict
    margins: dict | None = None
    #: the loop the margins are of, on :data:`OMEGA`: ``{"mag_db", "phase_deg"}`` of
    #: ``L(j w)`` (``L(exp(j w Ts))`` for a sampled channel, NaN above its Nyquist
    #: frequency), the phase unwrapped and placed so that ``180 + phase`` at the crossover is
    #: the phase margin; ``None`` until the margins are computed
    loop: dict | None = None


@dataclass
class Evaluation:
    """One evaluation of a configuration (what the page shows)."""

    config: dict
    ok: bool
    message: str = ""
    ise: dict = field(default_factory=dict)
    stable: bool | None = None
    status: str = ""
    run_time_s: float = math.nan
    signals: dict = field(default_factory=dict)
    analysis: dict = field(default_factory=dict)
    result: object = None

    def csv(self) -> str:
        """The recorded response as CSV (``SimulationResult.to_csv``; empty when refused)."""
        return self.result.to_csv() if self.result is not None else ""


def _db(values) -> np.ndarray:
    with np.errstate(divide="ignore"):
        return 20.0 * np.log10(np.abs(values))


def _bode(controller) -> dict:
    s = 1j * OMEGA
    out = {"e/xi": _db(controller.e_xi()(s))}
    if hasattr(controller, "z_xi"):
        z = controller.z_xi()(s)
        out["z/xi (estimate)"] = _db(z)
        res = controller.residual_xi()(s) if hasattr(controller, "residual_xi") else 1.0 - z
        out["residual"] = _db(res)
    return out


#: the numbers of :class:`~dobadrc.analysis.LoopMargins` the page shows
SHOWN = ("gain_margin_lower", "gain_margin_upper", "phase_margin_deg", "crossover_rad_s",
         "delay_margin_s", "disk_margin")  # fmt: skip


def _shown(m, beta_min, beta_max) -> dict:
    return {**{k: getattr(m, k) for k in SHOWN}, "beta_scale_min": beta_min,
            "beta_scale_max": beta_max}  # fmt: skip


def _loop_bode(L, crossover) -> dict:
    """``{"mag_db", "phase_deg"}`` of the loop gain ``L`` on :data:`OMEGA` (see
    :attr:`ChannelAnalysis.loop`; ``crossover`` [rad/s] or ``None``)."""
    v = L(OMEGA)
    mag = _db(v)
    with np.errstate(invalid="ignore"):
        phase = np.degrees(np.unwrap(np.angle(v)))
    if L.Ts is not None:
        above = OMEGA > np.pi / L.Ts
        mag[above] = np.nan
        phase[above] = np.nan
    ok = np.isfinite(phase)
    if np.any(ok):
        at = phase[ok][0] if crossover is None else np.interp(crossover, OMEGA[ok], phase[ok])
        phase -= 360.0 * np.ceil(at / 360.0)  # the reference point's phase in (-360, 0]
    return {"mag_db": mag, "phase_deg": phase}


def _margins(channel, controller) -> tuple:
    from ..analysis import beta_interval, loop_gain, loop_margins
    from ..design import discretize_controller

    dc = None
    if channel.sample_time is not None:
        dc = discretize_controller(controller, channel.sample_time, channel.discretization)
    L = loop_gain(controller, dc, channel.delay)
    m = loop_margins(L)
    iv = beta_interval(controller, dc, channel.delay)
    return _shown(m, iv["beta_scale_min"], iv["beta_scale_max"]), _loop_bode(L, m.crossover_rad_s)


def _plant_margins(scenario, name: str) -> tuple:
    """The margins of channel ``name``'s loop on the plant itself, the other loops closed,
    linearised at the operating point (what ``dobadrc robust --config F --margins`` gives),
    with the beta-scale interval they imply (``s`` in ``(1/gm_upper, 1/gm_lower)``: the
    controller's gain goes as ``1/s``), and the loop's Bode data."""
    from ..analysis import loop_margins
    from ..analysis._plant_loops import plant_loop_gain

    L = plant_loop_gain(scenario, name)
    m = loop_margins(L)
    lo, hi = m.gain_margin_upper, m.gain_margin_lower
    shown = _shown(m, None if lo is None else 1.0 / lo, None if hi is None else 1.0 / hi)
    return shown, _loop_bode(L, m.crossover_rad_s)


#: what the page's margins are of: the loop on the plant (the default), or on the nominal
#: chain ``e^(n) = beta u + xi`` (the design's own loop)
MARGINS_ON = ("plant", "nominal chain")


class AppModel:
    """The page's computation for one plant.

    Parameters
    ----------
    config : dict
        The starting configuration (TOML-shaped, as :func:`~dobadrc.load_config` reads).
    base_dir : str
        Folder a ``kind = "python"`` plant's ``file`` is relative to.  The plant is built
        (its file imported) once, here; the page never changes ``[plant]``.
    """

    def __init__(self, config: dict, base_dir: str = "."):
        self.config = copy.deepcopy(config)
        self.base_dir = base_dir
        self.plant = scenario_from_config(self.config, base_dir).plant
        self._margins = {}

    def scenario(self, config: dict):
        """The scenario of ``config`` on this model's plant (``[plant]`` is ignored)."""
        cfg = {**config, "plant": self.config["plant"]}
        return scenario_from_config(cfg, self.base_dir, plant=self.plant)

    def evaluate(self, config: dict) -> Evaluation:
        """Simulate ``config`` (fast engine, recorded) and draw every channel's Bode data
        (the margins come separately: :meth:`margins`).

        A configuration the parser refuses is an evaluation with ``ok = False`` and the
        parser's one-line message, never an exception.
        """
        config = copy.deepcopy(config)
        try:
            sc = self.scenario(config)
        except ValueError as exc:
            return Evaluation(config, False, str(exc))
        t0 = time.perf_counter()
        res = simulate(sc)
        run_time = time.perf_counter() - t0
        ev = Evaluation(config, True, ise={n: res.ISE(n) for n in sc.channel_names},
                        stable=bool(res.stable), status=res.status, run_time_s=run_time,
                        result=res)  # fmt: skip
        ev.signals = res.signals()
        for name, ch in zip(sc.channel_names, sc.channels, strict=True):
            ev.analysis[name] = ChannelAnalysis(_bode(ch.design()))
        return ev

    def margins(self, ev: Evaluation, on: str = "plant") -> None:
        """Fill in the margins and beta interval of every channel of ``ev``: of its loop on
        the plant, the others closed (``on = "plant"``; cached per configuration), or on its
        nominal chain (``"nominal chain"``; cached per channel: moving one channel's slider
        recomputes only that channel).  A plant loop that cannot be linearised (no operating
        point) falls back to the nominal chain, and the entry says so (``"on"``)."""
        if on not in MARGINS_ON:
            raise ValueError(f"margins on: one of {', '.join(MARGINS_ON)} (got {on!r})")
        sc = ev.result.scenario
        whole = json.dumps(ev.config["channel"], sort_keys=True, default=str)
        for k, (name, ch) in enumerate(zip(sc.channel_names, sc.channels, strict=True)):
            key = json.dumps(ev.config["channel"][k], sort_keys=True, default=str)
            if on == "plant":
                key = f"plant {name} {whole}"
            if key not in self._margins:
                try:
                    if on == "plant":
                        try:
                            (m, bode), of = _plant_margins(sc, name), "plant"
                        except ValueError as exc:
                            (m, bode), of = _margins(ch, ch.design()), f"nominal chain ({exc})"
                    else:
                        (m, bode), of = _margins(ch, ch.design()), "nominal chain"
                    self._margins[key] = ({**m, "on": of}, bode)
                except (ValueError, np.linalg.LinAlgError) as exc:
                    self._margins[key] = ({"error": str(exc)}, None)
                if len(self._margins) > 512:
                    self._margins.pop(next(iter(self._margins)))
            ev.analysis[name].margins, ev.analysis[name].loop = self._margins[key]

    def toml(self, config: dict) -> str:
        """``config`` as the TOML file ``dobadrc run`` accepts."""
        return dumps({**config, "plant": self.config["plant"]})
