"""The paper's closed loop on the crane (eq 29-33): two decoupled SISO loops, feedforward,
disturbances, and the metrics of eq 34.

::

    y1* (Bezier) --> [ E2* = y1*''/beta11* ] --(+)--> E2 --(+ xi_ex1)--> +---------+
    e1 = y1 - y1* -> [ controller n = 2   ] --u1--^                      |  crane  |--> q
    y2* (Bezier) --> [ E1* = y2*''''/beta22*] -(+)--> E1 --(+ xi_ex2)--> | + motors|
    e2 = y2 - y2* -> [ controller n = 4   ] --u2--^                      +---------+
                 y1 = M(0)[1] q, y2 = M(0)[3] q  (flat outputs, eq 24)

:func:`build_run` turns a :class:`~dobadrc.simulation.scenario.Scenario` and a scheme into the
arrays of the compiled kernel; :func:`simulate` runs one (``engine="fast"`` is the compiled
Dormand-Prince integrator, ``"reference"`` is scipy's DOP853 on the same right-hand side)
and returns a :class:`SimulationResult`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..design import SCHEMES, make_controller
from ..plants import PARAM_NAMES, end_effector, flat_output_rows, input_gains, rest_pose
from ..plants.crane import P_G, P_K, P_KM1, P_KM2, P_LC2, P_M2, P_RT
from ..trajectory import bezier_psi_coefficients
from . import kernel as K
from .metrics import tracking_metrics
from .scenario import Scenario

__all__ = ["RunSetup", "SimulationResult", "build_run", "simulate", "ENGINES"]

ENGINES = ("fast", "reference")
STATUS_TEXT = {
    K.STATUS_OK: "completed",
    K.STATUS_NONFINITE: "non-finite state (NaN or inf)",
    K.STATUS_DIVERGED: "state left the sane range (|x| > 100 m or |angle| > pi)",
    K.STATUS_STEPSIZE: "step size underflow (blow-up)",
    K.STATUS_MAXSTEPS: "too many integration steps",
}


@dataclass
class RunSetup:
    """Everything the kernel needs for one run, plus the design objects for post-processing."""

    scenario: Scenario
    scheme: str
    controllers: tuple  # (y1 controller, y2 controller) design objects
    systems: tuple  # their LinearSystem realisations
    betas: tuple  # controller input gains used (scaled)
    p: np.ndarray
    cv: np.ndarray
    g: np.ndarray
    s0: np.ndarray
    breaks: np.ndarray
    t_out: np.ndarray
    psi: tuple  # (c0, c2, c4) psi, psi'', psi'''' coefficients
    q_final: np.ndarray
    y_final: tuple
    active: np.ndarray  # indices of the states that are in use
    discrete: tuple | None = None  # sampled mode: (y1, y2) DiscreteSystem
    dv: np.ndarray | None = None  # sampled mode: packed discrete matrices

    @property
    def sampled(self) -> bool:
        """Whether the controllers are sampled-data ones."""
        return self.discrete is not None


def _pack(cv, lin, offs, nmax):
    A_off, be_off, bu_off, c_off, d_off, n_off = offs
    n = lin.nstates
    if n > nmax:
        raise ValueError(f"controller with {n} states exceeds the kernel's {nmax} slots")
    iu = lin.index("u")
    if lin.D[iu, 1] != 0.0:
        raise ValueError("controller has feedthrough from u_applied (algebraic loop)")
    A = np.zeros((nmax, nmax))
    A[:n, :n] = lin.A
    cv[A_off : A_off + nmax * nmax] = A.ravel()
    cv[be_off : be_off + n] = lin.B[:, 0]
    cv[bu_off : bu_off + n] = lin.B[:, 1]
    cv[c_off : c_off + n] = lin.C[iu]
    cv[d_off] = lin.D[iu, 0]
    cv[n_off] = n


@functools.lru_cache(maxsize=256)
def _controller(scheme, n, beta, channel, eps_on):
    """Design object and realisation (cached: sweeps reuse the same designs)."""
    c = make_controller(scheme, n, beta, channel.tuning(n, eps_on))
    return c, c.system()


@functools.lru_cache(maxsize=64)
def _nominal_model(nominal, target):
    """Gains, flat-output rows, final pose and flat-output targets of the nominal model."""
    r1, r3 = flat_output_rows(nominal)
    q_f = rest_pose(nominal, *target)
    return input_gains(nominal), r1, r3, q_f, (float(r1 @ q_f), float(r3 @ q_f))


def _globals(sc: Scenario) -> np.ndarray:
    """The kernel's global vector: timing, disturbance, motor model, divergence bounds."""
    g = np.zeros(K.NG)
    g[K.G_T0], g[K.G_TF] = sc.t0, sc.tf
    g[K.G_INJECT] = K.INJECT_FORCE if sc.disturbance == "force" else K.INJECT_VOLTAGE
    g[K.G_MOTORS] = sc.motor_model
    g[K.G_XMAX], g[K.G_THMAX] = 100.0, np.pi
    if sc.sample_time is not None:
        g[K.G_SAMPLED], g[K.G_TS] = 1.0, sc.sample_time
        g[K.G_EMAX1], g[K.G_EMAX2] = sc.voltage_limit or (np.inf, np.inf)
        g[K.G_RATE1], g[K.G_RATE2] = sc.rate_limit or (np.inf, np.inf)
        g[K.G_DELAY] = 1.0 if sc.delay else 0.0
        g[K.G_OBS_CMD] = 1.0 if sc.observer_input == "command" else 0.0
    if sc.disturbance == "none":
        g[K.G_DIST] = K.DIST_NONE
    elif sc.waveform == "spec":
        # SPEC section 2: xi_ex1 = 10 w(t) + 5 [t >= 5], xi_ex2 = w(t) + 0.5 [t >= 5]
        g[K.G_DIST] = K.DIST_SPEC
        g[K.G_AMP1], g[K.G_STEP1], g[K.G_AMP2], g[K.G_STEP2] = 10.0, 5.0, 1.0, 0.5
        g[K.G_TSTEP] = 5.0
    elif sc.waveform == "sine":
        g[K.G_DIST] = K.DIST_SINE
        g[K.G_AMP1], g[K.G_AMP2] = sc.sine_amplitude
        g[K.G_OMEGA] = sc.sine_omega
    else:
        n = int(np.ceil(sc.T / sc.table_dt)) + 1
        tt = np.arange(n) * sc.table_dt
        try:
            xi = np.asarray(sc.disturbance_function(tt), dtype=float)
        except Exception as exc:  # a user function: report, do not hide
            raise ValueError(f"disturbance_function failed on an array of times: {exc}") from exc
        if xi.shape != (2, n) or not np.all(np.isfinite(xi)):
            raise ValueError(
                f"disturbance_function(t) must return finite (xi1, xi2) arrays of "
                f"shape (2, {n}) for t of shape ({n},); got shape {xi.shape}"
            )
        g[K.G_DIST] = K.DIST_TABLE
        g[K.G_TAB_DT], g[K.G_TAB_N] = sc.table_dt, n
        g = np.concatenate([g, xi[0], xi[1]])
    return g


def build_run(scenario: Scenario, scheme: str, crane=None) -> RunSetup:
    """Kernel arrays for ``scheme`` (``"roeso_adrc"`` or ``"dob_adrc"``) on ``scenario``.

    ``crane`` overrides the simulated plant's parameters (the controllers keep using
    ``scenario.nominal``).
    """
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {', '.join(SCHEMES)} (got {scheme!r})")
    sc = scenario
    plant = crane if crane is not None else sc.crane
    motors = sc.motor_model
    gains, r1, r3, q_f, y_f = _nominal_model(sc.nominal, sc.target)
    if motors:
        b1, b2 = gains["beta11_star"], gains["beta22_star"]
    else:  # force/torque inputs: y1'' = F, y2'''' = beta22 tau (eq 25)
        b1, b2 = 1.0, gains["beta22"]
    b1, b2 = b1 * sc.beta_scale, b2 * sc.beta_scale
    c1, l1 = _controller(scheme, 2, b1, sc.y1, sc.eps_on)
    c2, l2 = _controller(scheme, 4, b2, sc.y2, sc.eps_on)
    cv = np.zeros(K.NCV)
    _pack(cv, l1, (K.CV_A1, K.CV_B1E, K.CV_B1U, K.CV_C1, K.CV_D1, K.CV_N1), K.NC1)
    _pack(cv, l2, (K.CV_A2, K.CV_B2E, K.CV_B2U, K.CV_C2, K.CV_D2, K.CV_N2), K.NC2)
    cv[K.CV_FF1], cv[K.CV_FF2] = 1.0 / b1, 1.0 / b2
    cv[K.CV_R1 : K.CV_R1 + 3] = r1
    cv[K.CV_R3 : K.CV_R3 + 3] = r3
    cv[K.CV_Y1I], cv[K.CV_Y1F], cv[K.CV_Y2I], cv[K.CV_Y2F] = 0.0, y_f[0], 0.0, y_f[1]
    g = _globals(sc)
    c = bezier_psi_coefficients(4)
    psi = (c, np.polyder(c, 2), np.polyder(c, 4))
    breaks = {0.0, sc.t0, sc.tf, sc.T}
    if g[K.G_DIST] == K.DIST_SPEC and g[K.G_TSTEP] < sc.T:
        breaks.add(float(g[K.G_TSTEP]))
    dt = sc.solver.output_dt
    t_out = np.arange(0.0, sc.T + 0.5 * dt, dt)
    t_out[-1] = min(t_out[-1], sc.T)
    active = np.concatenate(
        [
            np.arange(8 if motors == 2 else 6),
            K.S_C1 + np.arange(l1.nstates),
            K.S_C2 + np.arange(l2.nstates),
        ]
    )
    setup = RunSetup(
        sc,
        scheme,
        (c1, c2),
        (l1, l2),
        (b1, b2),
        plant.to_array(),
        cv,
        g,
        np.zeros(K.NS),
        np.array(sorted(b for b in breaks if b <= sc.T)),
        t_out,
        psi,
        q_f,
        y_f,
        active,
    )
    if sc.sample_time is not None:
        setup.discrete = _discrete_pair(
            scheme, b1, b2, sc.y1, sc.y2, sc.eps_on, sc.sample_time, sc.discretization
        )
        setup.dv = pack_discrete(*setup.discrete)
    return setup


@functools.lru_cache(maxsize=256)
def _discrete_pair(scheme, b1, b2, ch1, ch2, eps_on, Ts, method):
    from ..design.discrete import discretize_controller

    c1, _ = _controller(scheme, 2, b1, ch1, eps_on)
    c2, _ = _controller(scheme, 4, b2, ch2, eps_on)
    return discretize_controller(c1, Ts, method), discretize_controller(c2, Ts, method)


def pack_discrete(d1, d2) -> np.ndarray:
    """Pack two discrete controllers into the kernel's ``dv`` vector (layout ``DV_*``)."""
    dv = np.zeros(K.NDV)
    slots = (
        (d1, K.NC1, (K.DV_P1, K.DV_G1, K.DV_C1, K.DV_D1)),
        (d2, K.NC2, (K.DV_P2, K.DV_G2, K.DV_C2, K.DV_D2)),
    )
    for d, nmax, (P_, G_, C_, D_) in slots:
        n = d.nstates
        if n > nmax:
            raise ValueError(f"discrete controller with {n} states exceeds {nmax} slots")
        if d.D[0, 1] >= 1.0:
            raise ValueError("discrete controller has an algebraic-loop gain D_u >= 1")
        Phi = np.zeros((nmax, nmax))
        Phi[:n, :n] = d.Phi
        dv[P_ : P_ + nmax * nmax] = Phi.ravel()
        dv[G_ : G_ + 2 * n] = d.Gamma.ravel()
        dv[C_ : C_ + n] = d.C[0]
        dv[D_ : D_ + 2] = d.D[0]
    return dv


@dataclass
class SimulationResult:
    """Outcome of one closed-loop run.

    Attributes
    ----------
    scheme : str
    engine : str
    status : str
        ``"completed"`` or the reason the run was stopped early.
    t_end : float
        Time reached [s].
    ISE_y1, ISE_y2 : float
        Integral square tracking errors over ``[0, t_end]`` (eq 34).
    stable : bool
        Completed, and the closed loop linearised at its operating point (the rest pose with
        the target flat outputs, see :func:`operating_point`) has all eigenvalues in the open
        left half-plane (``spectral_abscissa < 0``; for sampled-data loops the abscissa is
        ``log(spectral radius)/Ts`` of the discrete closed loop).
    reached_target : bool
        End effector within 1 cm of the target at ``T``.
    t, states : numpy.ndarray or None
        Recorded samples (``None`` when not recorded).
    """

    setup: RunSetup
    engine: str
    status: str
    t_end: float
    final_state: np.ndarray
    t: np.ndarray | None = None
    states: np.ndarray | None = None
    n_rhs: int = 0
    spectral_abscissa: float = float("nan")
    holds: np.ndarray | None = None  # sampled mode: per sample (E1, E2, u1_cmd, u2_cmd)

    @property
    def scheme(self) -> str:
        """Scheme name."""
        return self.setup.scheme

    @property
    def completed(self) -> bool:
        """Whether the integration reached ``T``."""
        return self.status == "completed"

    @property
    def ISE_y1(self) -> float:
        """ISE of y1 (eq 34)."""
        return float(self.final_state[K.S_ISE1])

    @property
    def ISE_y2(self) -> float:
        """ISE of y2 (eq 34)."""
        return float(self.final_state[K.S_ISE2])

    @property
    def end_effector_error(self) -> float:
        """Distance of the end effector from the target at the end [m]."""
        X, Y = end_effector(self.setup.p, self.final_state[:3])
        return float(np.hypot(X - self.setup.scenario.target[0], Y - self.setup.scenario.target[1]))

    @property
    def reached_target(self) -> bool:
        """Completed with the end effector within 1 cm of the target."""
        return self.completed and self.end_effector_error < 0.01

    @property
    def stable(self) -> bool:
        """Completed and locally asymptotically stable at the operating point."""
        return self.completed and bool(self.spectral_abscissa < 0.0)

    def summary(self) -> dict:
        """JSON-ready record of this run (the ``summary.json`` entry)."""
        d = {
            "ISE_y1": self.ISE_y1,
            "ISE_y2": self.ISE_y2,
            "stable": self.stable,
            "reached_target": self.reached_target,
            "status": self.status,
            "t_end": self.t_end,
            "end_effector_error_m": self.end_effector_error,
            "spectral_abscissa": self.spectral_abscissa,
            "beta_scale": self.setup.scenario.beta_scale,
            "engine": self.engine,
        }
        if self.states is not None:
            sig = self.signals()
            for ch, (e, v) in {"y1": ("e1", "E2"), "y2": ("e2", "E1")}.items():
                for k, val in tracking_metrics(sig["t"], sig[e], sig[v]).items():
                    d[f"{k}_{ch}"] = val
        sc = self.setup.scenario
        if self.setup.sampled:
            d.update(
                sample_time=sc.sample_time,
                discretization=sc.discretization,
                voltage_limit=list(sc.voltage_limit) if sc.voltage_limit else None,
                rate_limit=list(sc.rate_limit) if sc.rate_limit else None,
                delay=sc.delay,
                observer_input=sc.observer_input,
            )
        return d

    def signals(self) -> dict:
        """Named time series from the recorded states (requires ``record=True``).

        Keys: ``t`` [s]; ``y1, y2, y1_ref, y2_ref, e1, e2`` (flat-output units); ``E1, E2``
        (applied inputs, V; N m / N without motors), ``E1_ff, E2_ff`` (feedforward), ``u1,
        u2`` (controller commands), ``x, th1, th2`` [m, rad]; ``X, Y`` end effector [m];
        controller estimates ``y1_<name>``, ``y2_<name>`` (``z`` for ROESO-ADRC, ``z_do`` and
        ``zeta_hat`` for DOB+ADRC); ``xi1_true`` (the lumped disturbance of the y1 channel,
        ``e1'' - beta11* u1``, exact from the model) and ``xi2_true`` (``e2'''' - beta22* u2``,
        with ``e2''''`` by numerical differentiation of the exact ``e2''``).
        """
        if self.states is None:
            raise ValueError("this run was not recorded (use record=True)")
        st = self.setup
        n = self.t.size
        out = {k: np.empty(n) for k in ("e1", "e2", "u1", "u2", "E1", "E2", "F", "tau")}
        ds = np.empty(K.NS)
        y2dd = np.empty(n)
        e1dd = np.empty(n)
        refs = np.empty((n, 4))
        cv = st.cv.copy()
        Ts = st.scenario.sample_time
        for k in range(n):
            t, s = self.t[k], self.states[k]
            if st.sampled:
                j = min(int(np.floor(t / Ts + 1e-9)), self.holds.shape[0] - 1)
                cv[K.CV_HOLD1], cv[K.CV_HOLD2] = self.holds[j, 0], self.holds[j, 1]
            e1, e2, u1, u2, E1, E2, F, tau = K.loop_signals(t, s, st.p, cv, st.g, *st.psi)
            for name, v in zip(
                ("e1", "e2", "u1", "u2", "E1", "E2", "F", "tau"),
                (e1, e2, u1, u2, E1, E2, F, tau),
                strict=True,
            ):
                out[name][k] = v
            refs[k] = K.references(t, cv, st.g, *st.psi)
            K.loop_rhs(t, s, ds, st.p, cv, st.g, *st.psi)
            qdd = ds[3:6]
            e1dd[k] = st.cv[K.CV_R1 : K.CV_R1 + 3] @ qdd - refs[k, 1]
            y2dd[k] = st.cv[K.CV_R3 : K.CV_R3 + 3] @ qdd
        out["t"] = self.t
        out["y1_ref"], out["y2_ref"] = refs[:, 0], refs[:, 2]
        q = self.states[:, :3]
        out["y1"] = q @ st.cv[K.CV_R1 : K.CV_R1 + 3]
        out["y2"] = q @ st.cv[K.CV_R3 : K.CV_R3 + 3]
        out["E2_ff"] = st.cv[K.CV_FF1] * refs[:, 1]
        out["E1_ff"] = st.cv[K.CV_FF2] * refs[:, 3]
        out["x"], out["th1"], out["th2"] = q[:, 0], q[:, 1], q[:, 2]
        out["X"], out["Y"] = end_effector(st.p, q)
        realisations = st.discrete if st.sampled else st.systems  # (C, D) of the estimates
        for ch, lin, off, e, u in (
            ("y1", realisations[0], K.S_C1, "e1", "u1"),
            ("y2", realisations[1], K.S_C2, "e2", "u2"),
        ):
            xc = self.states[:, off : off + lin.nstates]
            w = np.column_stack([out[e], out[u]])
            est = xc @ lin.C.T + w @ lin.D.T
            for j, name in enumerate(lin.outputs[1:], start=1):
                out[f"{ch}_{name.split('_', 1)[1] if name.startswith('in_') else name}"] = est[:, j]
        out["xi1_true"] = e1dd - st.betas[0] * out["u1"]
        e2dd = y2dd - np.gradient(np.gradient(out["y2_ref"], self.t), self.t)
        out["xi2_true"] = np.gradient(np.gradient(e2dd, self.t), self.t) - st.betas[1] * out["u2"]
        return out

    def plot(self, fig=None, label=None):
        """Outputs with references, tracking errors and applied voltages (3 x 2 panels)."""
        from .plotting import plot_tracking

        return plot_tracking([self], [label or self.scheme], fig=fig)


def operating_point(setup: RunSetup):
    """The rest state the loop should settle at, or ``None`` if none exists.

    The plant (true parameters) rests where the flat outputs equal their targets
    (``r1 . q = y1f``, ``r3 . q = y2f``, nominal rows) and the unactuated link balances;
    the inputs are the holding inputs; each controller sits in a steady state of its
    ``u_applied = u`` loop with ``e = 0`` producing exactly that input.
    """
    from scipy.optimize import brentq

    from ..plants import CraneParams, holding_inputs

    p = setup.p
    r1, r3 = setup.cv[K.CV_R1 : K.CV_R1 + 3], setup.cv[K.CV_R3 : K.CV_R3 + 3]
    y1f, y2f = setup.y_final
    bgk = p[P_M2] * p[P_G] * p[P_LC2] / p[P_K]  # m2 g lc2 / k

    def pose(th2):
        th1 = th2 - bgk * np.sin(th2)
        x = (y1f - r1[1] * th1 - r1[2] * th2) / r1[0]
        return np.array([x, th1, th2])

    def resid(th2):
        return r3 @ pose(th2) - y2f

    th2_0 = setup.q_final[2]
    grid = np.linspace(th2_0 - 0.5, th2_0 + 0.5, 201)
    r = r3 @ pose(grid) - y2f
    idx = np.nonzero(np.sign(r[:-1]) != np.sign(r[1:]))[0]
    if idx.size == 0:
        return None
    k = idx[np.argmin(np.abs(grid[idx] - th2_0))]
    q = pose(brentq(resid, grid[k], grid[k + 1], xtol=1e-14))
    hold = holding_inputs(CraneParams(**dict(zip(PARAM_NAMES, p, strict=True))), q)
    motors = int(setup.g[K.G_MOTORS])
    u1, u2 = (hold["E2"], hold["E1"]) if motors else (hold["F"], hold["tau"])
    s = np.zeros(K.NS)
    s[:3] = q
    if motors == 2:
        s[6], s[7] = hold["tau"] / p[P_KM1], hold["F"] * p[P_RT] / p[P_KM2]  # i = T/k_m
    for lin, off, u in ((setup.systems[0], K.S_C1, u1), (setup.systems[1], K.S_C2, u2)):
        iu = lin.index("u")
        c = lin.C[iu]
        M = np.vstack([lin.A + np.outer(lin.B[:, 1], c), c[None, :]])
        rhs = np.zeros(lin.nstates + 1)
        rhs[-1] = u
        s[off : off + lin.nstates] = np.linalg.lstsq(M, rhs, rcond=None)[0]
    return s


def operating_point_abscissa(setup: RunSetup) -> float:
    """Largest real part of the closed-loop eigenvalues at :func:`operating_point`.

    The Jacobian is taken by central differences of the kernel's right-hand side (same
    code as the simulation) with the disturbance off and after the reference has settled;
    ``inf`` when no operating point exists.  Sampled-data loops use
    :func:`sampled_operating_point_abscissa` (``log(spectral radius) / Ts``).
    """
    s = operating_point(setup)
    if s is None:
        return float("inf")
    if setup.sampled:
        return sampled_operating_point_abscissa(setup, s)
    g = setup.g.copy()
    g[K.G_DIST] = K.DIST_NONE
    t = setup.scenario.tf + 1.0
    J = K.loop_jacobian(t, s, setup.active, setup.p, setup.cv, g, *setup.psi)
    if not np.all(np.isfinite(J)):
        return float("nan")
    return float(np.max(np.linalg.eigvals(J).real))


def sampled_operating_point_abscissa(setup: RunSetup, s_op: np.ndarray) -> float:
    """``log(rho) / Ts`` of the sampled-data loop linearised at the operating point.

    The plant (held inputs) is linearised by central differences of the kernel RHS and
    discretised exactly (ZOH, matrix exponential); with the discrete controllers, the
    optional one-sample delay and the algebraic loop through ``D`` it forms the discrete
    closed loop, whose spectral radius ``rho`` must be < 1 (negative return value).
    """
    from scipy.linalg import expm

    sc = setup.scenario
    Ts = sc.sample_time
    g = setup.g.copy()
    g[K.G_DIST] = K.DIST_NONE
    motors = int(g[K.G_MOTORS])
    idx = np.arange(8 if motors == 2 else 6)
    cv = setup.cv.copy()
    # holding inputs at the operating point: the controllers' steady outputs
    d1, d2 = setup.discrete
    x1 = s_op[K.S_C1 : K.S_C1 + setup.systems[0].nstates]
    x2 = s_op[K.S_C2 : K.S_C2 + setup.systems[1].nstates]
    hold = []
    for lin, x in ((setup.systems[0], x1), (setup.systems[1], x2)):
        hold.append(lin.C[lin.index("u")] @ x)  # continuous steady state gives the same u
    cv[K.CV_HOLD2], cv[K.CV_HOLD1] = hold[0], hold[1]
    t = sc.tf + 1.0
    A = K.loop_jacobian(t, s_op, idx, setup.p, cv, g, *setup.psi)
    n = idx.size
    f1 = np.empty(K.NS)
    f2 = np.empty(K.NS)
    B = np.empty((n, 2))  # columns: E2 (y1 channel), E1 (y2 channel)
    for col, slot in enumerate((K.CV_HOLD2, K.CV_HOLD1)):
        h = 1e-6 * max(1.0, abs(cv[slot]))
        cp, cm = cv.copy(), cv.copy()
        cp[slot] += h
        cm[slot] -= h
        K.loop_rhs(t, s_op, f1, setup.p, cp, g, *setup.psi)
        K.loop_rhs(t, s_op, f2, setup.p, cm, g, *setup.psi)
        B[:, col] = (f1[idx] - f2[idx]) / (2 * h)
    M = expm(np.block([[A, B], [np.zeros((2, n + 2))]]) * Ts)
    Phi, Gam = M[:n, :n], M[:n, n:]
    C = np.zeros((2, n))
    C[0, :3] = cv[K.CV_R1 : K.CV_R1 + 3]
    C[1, :3] = cv[K.CV_R3 : K.CV_R3 + 3]
    ctrls = (d1, d2)
    m1, m2 = d1.nstates, d2.nstates
    delay = sc.delay
    N = n + m1 + m2 + (2 if delay else 0)
    Acl = np.zeros((N, N))
    off = (n, n + m1)
    pend = (n + m1 + m2, n + m1 + m2 + 1)
    for ch, d in enumerate(ctrls):
        o, m = off[ch], d.nstates
        de, du = d.D[0, 0], d.D[0, 1]
        # u_cmd = cx . x + ce . x_p (+ du * p with delay), u_app = u_cmd or p
        row_cmd = np.zeros(N)
        if delay:
            row_cmd[o : o + m] = d.C[0]
            row_cmd[:n] = de * C[ch]
            row_cmd[pend[ch]] = du
            row_app = np.zeros(N)
            row_app[pend[ch]] = 1.0
        else:
            g_ = 1.0 / (1.0 - du)
            row_cmd[o : o + m] = g_ * d.C[0]
            row_cmd[:n] = g_ * de * C[ch]
            row_app = row_cmd
        row_obs = row_cmd if sc.observer_input == "command" else row_app
        Acl[:n] += np.outer(Gam[:, ch], row_app)
        Acl[o : o + m, o : o + m] += d.Phi
        Acl[o : o + m, :n] += np.outer(d.Gamma[:, 0], C[ch])
        Acl[o : o + m] += np.outer(d.Gamma[:, 1], row_obs)
        if delay:
            Acl[pend[ch]] = row_cmd
    Acl[:n, :n] += Phi
    if not np.all(np.isfinite(Acl)):
        return float("nan")
    rho = float(np.max(np.abs(np.linalg.eigvals(Acl))))
    return float(np.log(rho) / Ts) if rho > 0 else -float("inf")


def finish(setup, engine, code, t_end, s_final, t=None, states=None, n_rhs=0, message=None):
    """Wrap a finished integration into a :class:`SimulationResult` (stability included)."""
    status = message or STATUS_TEXT.get(int(code), f"status {code}")
    res = SimulationResult(
        setup, engine, status, float(t_end), np.asarray(s_final).copy(), t, states, int(n_rhs)
    )
    res.spectral_abscissa = operating_point_abscissa(setup)
    if states is not None and not res.completed:
        keep = t <= t_end
        res.t, res.states = t[keep], states[keep]
    return res


def _run_fast(setup: RunSetup, record: bool, rtol, atol):
    # a batch of one: single runs and batch members go through the same compiled code
    res = run_fast_batch([setup], record, rtol, atol)[0]
    return res


def n_samples(setup: RunSetup) -> int:
    """Number of controller samples over ``[0, T)``."""
    return int(np.ceil(setup.scenario.T / setup.scenario.sample_time - 1e-9))


def run_fast_batch(setups, record: bool, rtol, atol):
    """Integrate several runs in one parallel kernel call (continuous or sampled-data)."""
    ref = setups[0]
    for s in setups[1:]:  # shared (global) arrays must agree
        if not (np.array_equal(s.breaks, ref.breaks) and np.array_equal(s.g, ref.g)):
            raise ValueError("batch members must share timing, disturbance and sampling settings")
    B = len(setups)
    P = np.stack([s.p for s in setups])
    CV = np.stack([s.cv for s in setups])
    S0 = np.stack([s.s0 for s in setups])
    status = np.zeros(B, dtype=np.int64)
    t_reached = np.zeros(B)
    S_final = np.zeros((B, K.NS))
    n_rhs = np.zeros(B, dtype=np.int64)
    OUT = np.zeros((B, ref.t_out.size if record else 0, K.NS))
    max_steps = ref.scenario.solver.max_steps
    holds = None
    if ref.sampled:
        DV = np.stack([s.dv for s in setups])
        holds = np.zeros((B, n_samples(ref), 4))
        K.integrate_sampled_batch(
            S0,
            ref.breaks,
            ref.t_out,
            P,
            CV,
            ref.g,
            *ref.psi,
            rtol,
            atol,
            max_steps,
            OUT,
            DV,
            holds,
            status,
            t_reached,
            S_final,
            n_rhs,
        )
    else:
        K.integrate_batch(
            S0,
            ref.breaks,
            ref.t_out,
            P,
            CV,
            ref.g,
            *ref.psi,
            rtol,
            atol,
            max_steps,
            OUT,
            status,
            t_reached,
            S_final,
            n_rhs,
        )
    out = []
    for b, s in enumerate(setups):
        res = finish(
            s,
            "fast",
            status[b],
            t_reached[b],
            S_final[b],
            s.t_out if record else None,
            OUT[b] if record else None,
            n_rhs[b],
        )
        if holds is not None:
            res.holds = holds[b]
        out.append(res)
    return out


def _run_reference_sampled(setup: RunSetup, record: bool, rtol, atol):
    """Sampled-data reference: the public :class:`DiscreteController` objects step per sample,
    scipy's DOP853 integrates the plant between samples (same RHS, inputs held)."""
    import math

    from scipy.integrate import solve_ivp

    from ..design.discrete import DiscreteController

    sc = setup.scenario
    Ts = sc.sample_time
    vl = sc.voltage_limit or (math.inf, math.inf)
    rl = sc.rate_limit or (math.inf, math.inf)
    ctrl = [
        DiscreteController(d, delay=sc.delay, observer_input=sc.observer_input)
        for d in setup.discrete
    ]
    cv = setup.cv.copy()
    counter = [0]

    def f(t, s):
        ds = np.empty(K.NS)
        K.loop_rhs(t, s, ds, setup.p, cv, setup.g, *setup.psi)
        counter[0] += 1
        return ds

    s = setup.s0.copy()
    t_out = setup.t_out
    states = np.full((t_out.size, K.NS), np.nan) if record else None
    nk = n_samples(setup)
    holds = np.zeros((nk, 4))
    E_prev = [0.0, 0.0]  # (E2, E1) applied at the previous sample
    r1, r3 = cv[K.CV_R1 : K.CV_R1 + 3], cv[K.CV_R3 : K.CV_R3 + 3]
    breaks = setup.breaks
    for k in range(nk):
        tk, t_next = k * Ts, min((k + 1) * Ts, sc.T)
        y1s, y1s2, y2s, y2s4 = K.references(tk, cv, setup.g, *setup.psi)
        e = (r1 @ s[:3] - y1s, r3 @ s[:3] - y2s)
        ff = (cv[K.CV_FF1] * y1s2, cv[K.CV_FF2] * y2s4)  # (E2*, E1*)
        s = s.copy()  # the controller slots carry x_k over [t_k, t_k+1), as in the kernel
        s[K.S_C1 : K.S_C1 + ctrl[0].x.size] = ctrl[0].x
        s[K.S_C2 : K.S_C2 + ctrl[1].x.size] = ctrl[1].x
        lim = (vl[1], vl[0])
        rate = (rl[1], rl[0])
        E = [0.0, 0.0]
        cmds = [0.0, 0.0]
        for ch in range(2):  # ch 0: y1 -> E2, ch 1: y2 -> E1
            lo = max(-lim[ch], E_prev[ch] - rate[ch] * Ts) - ff[ch]
            hi = min(lim[ch], E_prev[ch] + rate[ch] * Ts) - ff[ch]
            c = ctrl[ch]
            if c.delay:
                u_app = min(max(c.pending, lo), hi)
                cmds[ch] = c.step(e[ch], u_applied=u_app)
            else:
                cmds[ch] = c.step(e[ch], u_min=lo, u_max=hi)
                u_app = c.u_prev
            E[ch] = ff[ch] + u_app
        E_prev = E
        cv[K.CV_HOLD2], cv[K.CV_HOLD1] = E[0], E[1]
        holds[k] = (E[1], E[0], cmds[1], cmds[0])
        inner = [tk] + [b for b in breaks if tk < b < t_next] + [t_next]
        for a, b in zip(inner[:-1], inner[1:], strict=True):
            sol = solve_ivp(
                f, (a, b), s, method="DOP853", rtol=rtol, atol=atol, dense_output=record
            )
            if record:
                m = (t_out >= a) & (t_out <= b) if a == 0.0 else (t_out > a) & (t_out <= b)
                if np.any(m):
                    states[m] = sol.sol(t_out[m]).T
            s = sol.y[:, -1]
            bad = (
                not np.all(np.isfinite(s))
                or abs(s[0]) > setup.g[K.G_XMAX]
                or max(abs(s[1]), abs(s[2])) > setup.g[K.G_THMAX]
            )
            if sol.status == -1 or bad:
                res = finish(
                    setup, "reference", K.STATUS_DIVERGED, sol.t[-1], s, t_out, states, counter[0]
                )
                res.holds = holds
                return res
    res = finish(setup, "reference", K.STATUS_OK, sc.T, s, t_out, states, counter[0])
    res.holds = holds
    return res


def _run_reference(setup: RunSetup, record: bool, rtol, atol):
    from scipy.integrate import solve_ivp

    if setup.sampled:
        return _run_reference_sampled(setup, record, rtol, atol)

    args = (setup.p, setup.cv, setup.g, *setup.psi)
    counter = [0]

    def f(t, s):
        ds = np.empty(K.NS)
        K.loop_rhs(t, s, ds, *args)
        counter[0] += 1
        return ds

    thmax, xmax = setup.g[K.G_THMAX], setup.g[K.G_XMAX]

    def bound(t, s):
        return min(thmax - abs(s[1]), thmax - abs(s[2]), xmax - abs(s[0]))

    bound.terminal = True
    s = setup.s0.copy()
    t_out = setup.t_out
    states = np.full((t_out.size, K.NS), np.nan) if record else None
    for a, b in zip(setup.breaks[:-1], setup.breaks[1:], strict=True):
        with np.errstate(all="ignore"):
            sol = solve_ivp(
                f,
                (a, b),
                s,
                method="DOP853",
                rtol=rtol,
                atol=atol,
                dense_output=record,
                events=bound,
            )
        t_end = sol.t[-1]
        if record:
            m = (t_out >= a) & (t_out <= t_end) if a == 0.0 else (t_out > a) & (t_out <= t_end)
            if np.any(m):
                states[m] = sol.sol(t_out[m]).T
        s = sol.y[:, -1]
        if sol.status == -1 or not np.all(np.isfinite(s)):
            return finish(
                setup,
                "reference",
                K.STATUS_STEPSIZE,
                t_end,
                s,
                t_out,
                states,
                counter[0],
                message=f"integration failed: {sol.message}",
            )
        if sol.status == 1:
            return finish(
                setup, "reference", K.STATUS_DIVERGED, t_end, s, t_out, states, counter[0]
            )
    return finish(setup, "reference", K.STATUS_OK, setup.breaks[-1], s, t_out, states, counter[0])


def simulate(
    scenario: Scenario | None = None,
    scheme: str = "dob_adrc",
    engine: str = "fast",
    record: bool = True,
    rtol: float | None = None,
    atol: float | None = None,
    crane=None,
) -> SimulationResult:
    """Simulate one closed-loop run.

    Parameters
    ----------
    scenario : Scenario, optional
        Defaults to SPEC's default scenario.
    scheme : {"roeso_adrc", "dob_adrc"}
    engine : {"fast", "reference"}
        Compiled Dormand-Prince 5(4) (default) or scipy's DOP853 on the same right-hand side.
    record : bool
        Keep the sampled time series (``scenario.solver.output_dt``).
    rtol, atol : float, optional
        Override the scenario's tolerances.
    crane : CraneParams, optional
        Simulated plant parameters (the controllers keep the nominal model).

    Returns
    -------
    SimulationResult
        An unstable or diverging run is returned with ``stable=False`` and the reason in
        ``status``; it never raises for that.
    """
    scenario = scenario or Scenario()
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {', '.join(ENGINES)} (got {engine!r})")
    setup = build_run(scenario, scheme, crane)
    rtol = scenario.solver.rtol if rtol is None else rtol
    atol = scenario.solver.atol if atol is None else atol
    run = _run_fast if engine == "fast" else _run_reference
    return run(setup, record, rtol, atol)
