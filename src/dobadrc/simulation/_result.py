"""The outcome of one closed-loop run: status, stability, per-channel metrics and labelled
signals, with ``.plot()`` and ``.to_pandas()``."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._metrics import tracking_metrics
from ._specs import SPEC_NAMES, response_specs

__all__ = ["SimulationResult"]


@dataclass
class SimulationResult:
    """One run.

    Attributes
    ----------
    setup : RunSetup
        The packed scenario (``setup.scenario`` is what was simulated).
    engine : str
        The engine that actually ran: ``"fast"`` or ``"reference"``.
    status : str
        ``"completed"`` or why the run stopped early.
    t_end : float
        Time reached [s].
    final_state : numpy.ndarray
        Closed-loop state at ``t_end`` (layout: :mod:`dobadrc.loop._arrays`).
    t, states : numpy.ndarray or None
        Recorded samples (``record=True``).
    n_rhs : int
        Right-hand-side evaluations.
    spectral_abscissa : float
        Of the loop linearised at its operating point (:mod:`~dobadrc.loop._stability`).
    holds : numpy.ndarray or None
        Sampled mode: per sample and channel, the held total input and the command.
    tail_t, tail_states : numpy.ndarray or None
        The samples of the last 10 % of the run (recorded also when ``record=False``), from
        which the ``tracked`` verdict is judged (:mod:`~dobadrc.simulation._tracking`).
    """

    setup: object
    engine: str
    status: str
    t_end: float
    final_state: np.ndarray
    t: np.ndarray | None = None
    states: np.ndarray | None = None
    n_rhs: int = 0
    spectral_abscissa: float = float("nan")
    holds: np.ndarray | None = None
    tail_t: np.ndarray | None = None
    tail_states: np.ndarray | None = None

    @property
    def scenario(self):
        """The simulated scenario."""
        return self.setup.scenario

    @property
    def channel_names(self) -> tuple:
        """Channel labels."""
        return self.scenario.channel_names

    @property
    def completed(self) -> bool:
        """Whether the integration reached ``t_final``."""
        return self.status == "completed"

    @property
    def stable(self) -> bool:
        """Completed and the loop linearised at its operating point (the final state of the
        run) asymptotically stable: a small-signal verdict (see :attr:`tracked`)."""
        return self.completed and bool(self.spectral_abscissa < 0.0)

    @property
    def tracked(self) -> bool:
        """Completed, and every channel's ``|e|`` within its band over the last 10 % of the
        run: the large-signal verdict (:mod:`~dobadrc.simulation._tracking`)."""
        return all(d["tracked"] for d in self.tracking().values())

    def tracking(self) -> dict:
        """Per channel ``{"tracked", "band", "tail_max_error"}``
        (:func:`~dobadrc.simulation.tracking`)."""
        if getattr(self, "_tracking", None) is None:
            from ._tracking import tracking

            E = None
            if self.tail_states is not None and self.tail_t.size:
                E = self._walk(self.tail_t, self.tail_states)[2]
            object.__setattr__(self, "_tracking", tracking(self, self.tail_t, E))
        return self._tracking

    def ISE(self, channel) -> float:
        """Integral of ``e^2`` over ``[0, t_end]`` of a channel (name or index; eq 34).

        Never negative: the integrator's error on this state is bounded by the tolerances,
        and a value below 0 (a run whose error is all but zero) is reported as 0."""
        c = self._index(channel)
        return max(0.0, float(self.final_state[self.setup.run.off[-1] + c]))

    def _index(self, channel) -> int:
        if isinstance(channel, str):
            try:
                return self.channel_names.index(channel)
            except ValueError:
                raise ValueError(
                    f"unknown channel {channel!r}; known: {', '.join(self.channel_names)}"
                ) from None
        return int(channel)

    def metrics(self) -> dict:
        """Per channel: ``ISE``, the ``tracked`` verdict, and with recorded signals ``IAE``,
        ``ITAE``, ``peak_error``, ``final_error``, ``peak_input``, ``rms_input`` (effort) and
        the response specifications ``overshoot``, ``rise_time_s``, ``settling_time_s``,
        ``steady_state_error``, ``input_total_variation``
        (:func:`~dobadrc.simulation.response_specs`, as ``control.step_info`` defines them)."""
        out = {}
        sig = self.signals() if self.states is not None else None
        for c, name in enumerate(self.channel_names):
            d = {"ISE": self.ISE(c)}
            if sig is not None and sig["t"].size > 1:
                e = sig[f"{name}.e"]
                d.update(tracking_metrics(sig["t"], e, sig[f"{name}.input"]))
                d["final_error"] = float(e[-1])
                d.update(response_specs(sig["t"], sig[f"{name}.y"], sig[f"{name}.r"],
                                        u=sig[f"{name}.input"]))  # fmt: skip
            d.update(self.tracking()[name])
            out[name] = d
        return out

    def specs(self) -> dict:
        """Per channel the response specifications :data:`~dobadrc.simulation.SPEC_NAMES`
        (:func:`~dobadrc.simulation.response_specs`) from the recorded samples, read off the
        loop's outputs, references and applied inputs only (what a sweep row carries);
        every value ``None`` for a run that did not complete (a partial response has no
        settling time) or was not recorded."""
        none = dict.fromkeys(SPEC_NAMES)
        if not self.completed or self.states is None or self.t.size < 2:
            return {name: dict(none) for name in self.channel_names}
        U, Y, _, _, R, _ = self._walk(self.t, self.states)
        out = {}
        for c, (name, ch) in enumerate(zip(self.channel_names, self.scenario.channels,
                                           strict=True)):  # fmt: skip
            out[name] = response_specs(self.t, Y[:, ch.output], R[:, c], u=U[:, ch.input])
        return out

    def summary(self) -> dict:
        """JSON-ready record (``summary.json`` of ``dobadrc run``)."""
        return {
            "status": self.status,
            "stable": self.stable,
            "stable_means": "the loop linearised at the final state is stable (small signal)",
            "tracked": self.tracked,
            "spectral_abscissa": self.spectral_abscissa,
            "engine": self.engine,
            "t_end": self.t_end,
            "n_rhs": self.n_rhs,
            "channels": self.metrics(),
            **({"groups": [_group_summary(g) for g in self.scenario.groups]}
               if self.scenario.groups else {}),
        }  # fmt: skip

    def _walk(self, t, states):
        """``(U, Y, E, V, R, RN)`` along the samples ``(t, states)`` of this run: plant
        inputs and outputs, per channel error, feedback command, reference and its n-th
        derivative (the compiled loop walks them, or its Python source)."""
        from ..loop._rhs import (
            init_modes,
            loop_rhs_py,
            loop_signals,
            make_view_py,
            make_work,
            sc_reference,
        )

        st = self.setup
        sc = st.scenario
        pl = sc.plant
        ks = pl.kernels()
        n = t.size
        nch = st.nch
        w = make_work(st.shared, st.run.ns)
        U, Y = np.empty((n, pl.nu)), np.empty((n, pl.ny))
        E, V, R, RN = (np.empty((n, nch)) for _ in range(4))
        Ts = sc.sample_time
        if ks is not None:  # the compiled loop walks the trajectory
            holds = self.holds if st.sampled else np.zeros((1, nch, 1))
            loop_signals(t, states, holds, float(Ts) if st.sampled else 0.0, ks[0],
                         ks[1], st.shared, st.run, w, (U, Y, E, V, R, RN))  # fmt: skip
        else:  # the same source in Python, sample by sample
            view = make_view_py(st.shared, st.run, w)
            for k in range(n):
                tk, s = t[k], states[k]
                if st.sampled:
                    j = min(int(np.floor(tk / Ts + 1e-9)), self.holds.shape[0] - 1)
                    w.held[:] = self.holds[j, :, 0]
                loop_rhs_py(float(tk), s, np.empty(s.size), pl.f_into, pl.h_into, view)
                if view.nlim != 0 and init_modes.py_func(view):  # the sample's saturation
                    loop_rhs_py(float(tk), s, np.empty(s.size), pl.f_into, pl.h_into, view)
                U[k], Y[k], E[k], V[k] = w.u, w.y, w.e, w.v
                R[k], RN[k] = np.array([sc_reference(st, tk, c, v=view) for c in range(nch)]).T
        return U, Y, E, V, R, RN

    def signals(self) -> dict:
        """Named time series (requires ``record=True``).

        Keys: ``t`` [s]; every plant state and input by its name; per channel ``<name>.y``,
        ``.r``, ``.e`` (output units), ``.u`` (feedback command), ``.ff`` (feedforward
        ``ff r^(n)``), ``.command`` (what the controller sends: ``.ff + .u``, after the
        limits in sampled runs), ``.input`` (the plant input the channel drives, as applied:
        disturbances injected there included) and the controller's estimates
        ``.<estimate>`` (e.g. ``.z``, ``.z_do``, ``.zeta_hat``).
        """
        if self.states is None:
            raise ValueError("this run was not recorded (use record=True)")
        U, Y, E, V, R, RN = self._walk(self.t, self.states)
        st = self.setup
        sc = st.scenario
        pl = sc.plant
        out = {"t": self.t}
        for i, name in enumerate(pl.states):
            out[name] = self.states[:, i]
        for i, name in enumerate(pl.inputs):
            out[name] = U[:, i]
        real = st.discrete if st.sampled else st.systems
        for c, (name, ch) in enumerate(zip(self.channel_names, sc.channels, strict=True)):
            out[f"{name}.y"] = Y[:, ch.output]
            out[f"{name}.r"] = R[:, c]
            out[f"{name}.e"] = E[:, c]
            out[f"{name}.u"] = V[:, c]
            out[f"{name}.ff"] = st.run.ff[c] * RN[:, c]
            out[f"{name}.command"] = out[f"{name}.ff"] + V[:, c]
            out[f"{name}.input"] = U[:, ch.input]
            if st.shared.n_kind[c] != 0:
                out[f"{name}.noise"] = _noise_signal(st, c, self.t)
            lin = real[c]
            xc = self.states[:, st.run.off[c] : st.run.off[c + 1]]
            est = xc @ lin.C.T + np.column_stack([E[:, c], V[:, c]]) @ lin.D.T
            for j, en in enumerate(lin.outputs[1:], start=1):
                out[f"{name}.{en.split('_', 1)[1] if en.startswith('in_') else en}"] = est[:, j]
        return out

    def to_csv(self) -> str:
        """The signals as CSV text: a header of signal names (``t`` first), one row per
        recorded sample, every value as ``repr`` (round-trips exactly); names quoted where they
        hold a comma, a quote or a line break (``dobadrc._csv``)."""
        from .. import _csv

        sig = self.signals()
        return _csv.table(list(sig), np.column_stack(list(sig.values())).tolist())

    def to_pandas(self):
        """The signals as a :class:`pandas.DataFrame` indexed by time (needs pandas)."""
        import pandas as pd

        sig = self.signals()
        t = sig.pop("t")
        return pd.DataFrame(sig, index=pd.Index(t, name="t"))

    def plot(self, fig=None, label=None):
        """Output with reference, tracking error and applied input of every channel."""
        from ._plotting import plot_channels

        return plot_channels([self], [label or self.engine], fig=fig)


def _noise_signal(setup, c, t):
    """The noise added to channel ``c``'s measurement at the samples ``t``: on a sampled
    channel the draw of the sample in force (before the quantiser), on a continuous one
    ``n(t)`` (:mod:`dobadrc.noise`)."""
    from ..noise import NOISE_SAMPLED, measured

    sh = setup.shared
    kind, (dt, _), (off, n) = sh.n_kind[c], sh.n_par[c], sh.n_tab[c]
    if kind == NOISE_SAMPLED:
        j = np.minimum(np.floor(t / dt + 1e-9).astype(np.int64), n - 1)
        return sh.tables[off + j]
    return np.array([measured(0.0, tk, 0, kind, dt, 0.0, sh.tables, off, n) for tk in t])


def _group_summary(g) -> dict:
    """A channel group in ``summary.json``: its channels, ``B_hat`` and ``B_hat``'s smallest
    singular value (constant over the run: the distance to the singular matrices)."""
    return {
        "channels": list(g.channels),
        "B_hat": g.B_hat.tolist(),
        "f_hat": g.f_hat.tolist(),
        "B_hat_min_singular_value": float(np.linalg.svd(g.B_hat, compute_uv=False)[-1]),
    }
