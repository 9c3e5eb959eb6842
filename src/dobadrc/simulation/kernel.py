"""The compiled closed loop: one right-hand side and an adaptive Dormand-Prince 5(4) integrator.

Everything is plain arrays so that numba compiles it (``cache=True``) and a batch runs in
parallel with ``prange``.  The plant functions are the very ones of
:mod:`dobadrc.plants.crane` (compiled here, not rewritten).

State vector (``NS = 22`` entries, unused slots stay 0)::

    0..5   x, th1, th2, x', th1', th2'     plant [m, rad, m/s, rad/s]
    6..7   i1, i2                          armature currents [A] (motor model 2 only)
    8..11  controller of y1 (<= 4 states)  12..19 controller of y2 (<= 8 states)
    20,21  ISE_y1, ISE_y2                  running integrals of e^2 (eq 34)

Per-run controller vector ``cv`` (layout ``CV_*``): both channels' matrices
``x_c' = A x_c + b_e e + b_u u_applied``, ``u = c . x_c + d e``, feedforward gains
``1/beta*``, flat-output rows and reference end values.  Global vector ``g`` (``G_*``):
reference timing, disturbance settings and the motor model.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..design.discrete import solve_limited
from ..plants.crane import crane_accelerations, motor_forces

NC1, NC2 = 4, 8
S_C1, S_C2, S_ISE1, S_ISE2, NS = 8, 12, 20, 21, 22

CV_A1 = 0
CV_B1E = CV_A1 + NC1 * NC1
CV_B1U = CV_B1E + NC1
CV_C1 = CV_B1U + NC1
CV_D1 = CV_C1 + NC1
CV_A2 = CV_D1 + 1
CV_B2E = CV_A2 + NC2 * NC2
CV_B2U = CV_B2E + NC2
CV_C2 = CV_B2U + NC2
CV_D2 = CV_C2 + NC2
CV_FF1 = CV_D2 + 1  # 1 / beta11* used by the feedforward of y1 (input E2)
CV_FF2 = CV_FF1 + 1  # 1 / beta22* (input E1)
CV_R1 = CV_FF2 + 1  # 3 entries: y1 = r1 . q
CV_R3 = CV_R1 + 3  # 3 entries: y2 = r3 . q
CV_Y1I, CV_Y1F, CV_Y2I, CV_Y2F = CV_R3 + 3, CV_R3 + 4, CV_R3 + 5, CV_R3 + 6
CV_N1, CV_N2 = CV_Y2F + 1, CV_Y2F + 2  # number of states in use (<= NC1, NC2)
CV_HOLD1, CV_HOLD2 = CV_N2 + 1, CV_N2 + 2  # sampled mode: held E1, E2 (written per sample)
NCV = CV_HOLD2 + 1

# discrete controllers (sampled mode), per run: Phi, Gamma (columns e, u_applied), C, D
DV_P1 = 0
DV_G1 = DV_P1 + NC1 * NC1
DV_C1 = DV_G1 + 2 * NC1
DV_D1 = DV_C1 + NC1
DV_P2 = DV_D1 + 2
DV_G2 = DV_P2 + NC2 * NC2
DV_C2 = DV_G2 + 2 * NC2
DV_D2 = DV_C2 + NC2
NDV = DV_D2 + 2

G_T0, G_TF, G_DIST, G_AMP1, G_STEP1, G_AMP2, G_STEP2, G_TSTEP, G_MOTORS = range(9)
G_XMAX, G_THMAX, G_INJECT, G_OMEGA, G_TAB_DT, G_TAB_N = range(9, 15)
# sampled-data settings: sample time, voltage limits (E1, E2), rate limits, flags
G_SAMPLED, G_TS, G_EMAX1, G_EMAX2, G_RATE1, G_RATE2, G_DELAY, G_OBS_CMD = range(15, 23)
NG = 23  # a disturbance table (xi1 samples, then xi2 samples) may follow at g[NG:]
# waveform (g[G_DIST]) and injection point (g[G_INJECT])
DIST_NONE, DIST_SPEC, DIST_SINE, DIST_TABLE = 0, 1, 2, 3
INJECT_VOLTAGE, INJECT_FORCE = 0, 1

_jit = numba.njit(cache=True, fastmath=False, error_model="numpy")
_jit_inline = numba.njit(cache=True, fastmath=False, error_model="numpy", inline="always")
_acc = _jit_inline(crane_accelerations)
_limited = _jit_inline(solve_limited)
_motor = _jit_inline(motor_forces)


@_jit_inline
def horner(c, x):
    """Polynomial value, coefficients highest first."""
    r = 0.0
    for k in range(c.size):
        r = r * x + c[k]
    return r


@_jit_inline
def disturbance(t, g):
    """Exogenous disturbances ``(xi_ex1, xi_ex2)`` at time ``t`` [s].

    SPEC section 2 waveform, a sine ``(A1, A2) sin(omega t)``, or a uniformly sampled table
    (cubic Catmull-Rom interpolation, constant beyond its ends).
    """
    mode = g[G_DIST]
    if mode == DIST_NONE:
        return 0.0, 0.0
    if mode == DIST_SINE:
        w = math.sin(g[G_OMEGA] * t)
        return g[G_AMP1] * w, g[G_AMP2] * w
    if mode == DIST_TABLE:
        n = int(g[G_TAB_N])
        x = t / g[G_TAB_DT]
        i = int(math.floor(x))
        if i < 0:
            i, x = 0, 0.0
        if i > n - 2:
            i, x = n - 2, n - 1.0
        u = x - i
        out1 = 0.0
        out2 = 0.0
        for ch in range(2):
            base = NG + ch * n
            p0 = g[base + max(i - 1, 0)]
            p1 = g[base + i]
            p2 = g[base + i + 1]
            p3 = g[base + min(i + 2, n - 1)]
            v = p1 + 0.5 * u * (
                p2
                - p0
                + u * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + u * (3.0 * (p1 - p2) + p3 - p0))
            )
            if ch == 0:
                out1 = v
            else:
                out2 = v
        return out1, out2
    w = math.exp(-(math.sin(0.2 * t) ** 2)) * math.sin(4.0 * t) * math.cos(t)
    step = 1.0 if t >= g[G_TSTEP] else 0.0
    return g[G_AMP1] * w + g[G_STEP1] * step, g[G_AMP2] * w + g[G_STEP2] * step


@_jit_inline
def references(t, cv, g, c0, c2, c4):
    """``(y1*, y1*'', y2*, y2*'''')`` of the Bezier blend at ``t``."""
    t0, tf = g[G_T0], g[G_TF]
    T = tf - t0
    tau = (t - t0) / T
    inside = 1.0
    if tau <= 0.0:
        tau, inside = 0.0, 0.0
    elif tau >= 1.0:
        tau, inside = 1.0, 0.0
    psi = horner(c0, tau)
    psi2 = inside * horner(c2, tau) / (T * T)
    psi4 = inside * horner(c4, tau) / (T * T * T * T)
    d1 = cv[CV_Y1F] - cv[CV_Y1I]
    d2 = cv[CV_Y2F] - cv[CV_Y2I]
    return cv[CV_Y1I] + d1 * psi, d1 * psi2, cv[CV_Y2I] + d2 * psi, d2 * psi4


@_jit_inline
def loop_signals(t, s, p, cv, g, c0, c2, c4):
    """Tracking errors, controller commands and applied inputs at ``(t, s)``.

    Returns ``(e1, e2, u1, u2, E1, E2, F_ext, tau_ext)``: u1 drives y1 through E2 (cart motor),
    u2 drives y2 through E1 (joint motor); E includes the feedforward and, in voltage mode,
    the disturbance.
    """
    y1s, y1s2, y2s, y2s4 = references(t, cv, g, c0, c2, c4)
    y1 = cv[CV_R1] * s[0] + cv[CV_R1 + 1] * s[1] + cv[CV_R1 + 2] * s[2]
    y2 = cv[CV_R3] * s[0] + cv[CV_R3 + 1] * s[1] + cv[CV_R3 + 2] * s[2]
    e1 = y1 - y1s
    e2 = y2 - y2s
    if g[G_SAMPLED] != 0.0:  # zero-order hold: inputs fixed over the sample
        E1, E2 = cv[CV_HOLD1], cv[CV_HOLD2]
        u1 = E2 - cv[CV_FF1] * y1s2
        u2 = E1 - cv[CV_FF2] * y2s4
    else:
        n1, n2 = int(cv[CV_N1]), int(cv[CV_N2])
        u1 = cv[CV_D1] * e1
        for i in range(n1):
            u1 += cv[CV_C1 + i] * s[S_C1 + i]
        u2 = cv[CV_D2] * e2
        for i in range(n2):
            u2 += cv[CV_C2 + i] * s[S_C2 + i]
        E2 = cv[CV_FF1] * y1s2 + u1
        E1 = cv[CV_FF2] * y2s4 + u2
    xi1, xi2 = disturbance(t, g)
    F_ext, tau_ext = 0.0, 0.0
    if g[G_INJECT] == INJECT_FORCE or g[G_MOTORS] == 0:
        F_ext, tau_ext = xi1, xi2
        if g[G_MOTORS] == 0:  # no motors: the commands are the force and torque themselves
            F_ext += E2
            tau_ext += E1
    else:
        E2 += xi1
        E1 += xi2
    return e1, e2, u1, u2, E1, E2, F_ext, tau_ext


@_jit
def loop_rhs(t, s, ds, p, cv, g, c0, c2, c4):
    """Closed-loop right-hand side: writes ``ds = f(t, s)``."""
    e1, e2, u1, u2, E1, E2, F_ext, tau_ext = loop_signals(t, s, p, cv, g, c0, c2, c4)
    motors = int(g[G_MOTORS])
    Qx, Q1, Jx, J1, di1, di2 = _motor(p, s[3], s[4], E1, E2, s[6], s[7], F_ext, tau_ext, motors)
    xdd, th1dd, th2dd = _acc(p, s[1], s[2], s[3], s[4], s[5], Qx, Q1, Jx, J1)
    ds[0], ds[1], ds[2] = s[3], s[4], s[5]
    ds[3], ds[4], ds[5] = xdd, th1dd, th2dd
    ds[6], ds[7] = di1, di2
    # controllers (observers read the applied input error u: no limits here)
    n1, n2 = int(cv[CV_N1]), int(cv[CV_N2])
    for i in range(NC1):
        ds[S_C1 + i] = 0.0
    for i in range(NC2):
        ds[S_C2 + i] = 0.0
    if g[G_SAMPLED] != 0.0:  # discrete controllers: their states change at samples only
        n1, n2 = 0, 0
    for i in range(n1):
        acc = cv[CV_B1E + i] * e1 + cv[CV_B1U + i] * u1
        for j in range(n1):
            acc += cv[CV_A1 + i * NC1 + j] * s[S_C1 + j]
        ds[S_C1 + i] = acc
    for i in range(n2):
        acc = cv[CV_B2E + i] * e2 + cv[CV_B2U + i] * u2
        for j in range(n2):
            acc += cv[CV_A2 + i * NC2 + j] * s[S_C2 + j]
        ds[S_C2 + i] = acc
    ds[S_ISE1] = e1 * e1
    ds[S_ISE2] = e2 * e2


@_jit
def loop_jacobian(t, s, idx, p, cv, g, c0, c2, c4):
    """Central-difference Jacobian of :func:`loop_rhs` over the states ``idx``."""
    m = idx.size
    J = np.empty((m, m))
    f1 = np.empty(NS)
    f2 = np.empty(NS)
    sp = s.copy()
    for col in range(m):
        i = idx[col]
        h = 1e-6 * max(1.0, abs(s[i]))
        sp[i] = s[i] + h
        loop_rhs(t, sp, f1, p, cv, g, c0, c2, c4)
        sp[i] = s[i] - h
        loop_rhs(t, sp, f2, p, cv, g, c0, c2, c4)
        sp[i] = s[i]
        for row in range(m):
            J[row, col] = (f1[idx[row]] - f2[idx[row]]) / (2.0 * h)
    return J


# ---------------------------------------------------------------- Dormand-Prince 5(4)
# Butcher tableau (Dormand & Prince 1980) and Shampine's 4th-order dense output
# (Hairer, Norsett & Wanner, Solving ODEs I, sec. II.6; same numbers as scipy's RK45).
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0],
        [1 / 5, 0.0, 0.0, 0.0, 0.0],
        [3 / 40, 9 / 40, 0.0, 0.0, 0.0],
        [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
    ]
)
_B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
_E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
_P = np.array(
    [
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]
)

STATUS_OK, STATUS_NONFINITE, STATUS_DIVERGED, STATUS_STEPSIZE, STATUS_MAXSTEPS = 0, 1, 2, 3, 4


@_jit
def _diverged(s, g):
    for i in range(NS):
        if not math.isfinite(s[i]):
            return STATUS_NONFINITE
    if abs(s[0]) > g[G_XMAX] or abs(s[1]) > g[G_THMAX] or abs(s[2]) > g[G_THMAX]:
        return STATUS_DIVERGED
    return STATUS_OK


@_jit
def _initial_step(s, f0, rtol, atol, span):
    d0 = 0.0
    d1 = 0.0
    for i in range(NS):
        sc = atol + rtol * abs(s[i])
        d0 += (s[i] / sc) ** 2
        d1 += (f0[i] / sc) ** 2
    d0 = math.sqrt(d0 / NS)
    d1 = math.sqrt(d1 / NS)
    h = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    return min(h, span)


@_jit
def advance(
    t, t_end, h, s, K, tmp, snew, t_out, out, k_out, p, cv, g, c0, c2, c4, rtol, atol, steps_left
):
    """Dormand-Prince 5(4) steps from ``t`` to ``t_end``; ``K[0]`` must hold ``f(t, s)``.

    ``s`` is advanced in place; dense-output samples ``t_out[k_out:] <= t_end`` go to
    ``out``.  Returns ``(status, t, h_next, k_out, n_rhs, n_steps)``.
    """
    n_rhs = 0
    n_steps = 0
    n_out = out.shape[0]
    while t < t_end:
        if n_steps >= steps_left:
            return STATUS_MAXSTEPS, t, h, k_out, n_rhs, n_steps
        if h < 1e-12 * max(1.0, abs(t)):
            return STATUS_STEPSIZE, t, h, k_out, n_rhs, n_steps
        last = False
        h_try = h
        if t + h >= t_end:
            h = t_end - t
            last = True
        for st in range(1, 6):
            for i in range(NS):
                acc = s[i]
                for j in range(st):
                    acc += h * _A[st, j] * K[j, i]
                tmp[i] = acc
            loop_rhs(t + _C[st] * h, tmp, K[st], p, cv, g, c0, c2, c4)
        for i in range(NS):
            acc = s[i]
            for j in range(6):
                acc += h * _B[j] * K[j, i]
            snew[i] = acc
        loop_rhs(t + h, snew, K[6], p, cv, g, c0, c2, c4)
        n_rhs += 6
        err = 0.0
        for i in range(NS):
            e = 0.0
            for j in range(7):
                e += _E[j] * K[j, i]
            sc = atol + rtol * max(abs(s[i]), abs(snew[i]))
            err += (h * e / sc) ** 2
        err = math.sqrt(err / NS)
        if not math.isfinite(err):
            err = 1e10
        if err <= 1.0:
            t_new = t_end if last else t + h
            while k_out < n_out and t_out[k_out] <= t_new:
                th = (t_out[k_out] - t) / h
                for i in range(NS):
                    acc = 0.0
                    for j in range(7):
                        q = 0.0
                        pw = 1.0
                        for m in range(4):
                            pw *= th
                            q += _P[j, m] * pw
                        acc += K[j, i] * q
                    out[k_out, i] = s[i] + h * acc
                k_out += 1
            t = t_new
            for i in range(NS):
                s[i] = snew[i]
                K[0, i] = K[6, i]
            n_steps += 1
            status = _diverged(s, g)
            if status != STATUS_OK:
                return status, t, h, k_out, n_rhs, n_steps
            fac = 5.0 if err == 0.0 else min(5.0, max(0.2, 0.9 * err ** (-0.2)))
            # a step cut short by t_end keeps the proposal of the step it would have been
            h = (h_try if last and h < h_try else h) * (fac if not last else 1.0)
        else:
            h *= max(0.2, 0.9 * err ** (-0.2))
    return STATUS_OK, t, h, k_out, n_rhs, n_steps


@_jit
def segment(
    t, t_end, h, s, K, tmp, snew, t_out, out, k_out, p, cv, g, c0, c2, c4, rtol, atol, steps_left
):
    """Integrate a smooth stretch ``[t, t_end]``: fresh ``f(t, s)``, then :func:`advance`.

    ``h <= 0`` asks for a new initial step; otherwise the proposal ``h`` is carried on (the
    sampled driver keeps it across samples).  Returns like :func:`advance` (``n_rhs``
    includes the fresh evaluation).
    """
    loop_rhs(t, s, K[0], p, cv, g, c0, c2, c4)
    if h <= 0.0:
        h = _initial_step(s, K[0], rtol, atol, t_end - t)
    status, t, h, k_out, nr, ns = advance(
        t,
        t_end,
        h,
        s,
        K,
        tmp,
        snew,
        t_out,
        out,
        k_out,
        p,
        cv,
        g,
        c0,
        c2,
        c4,
        rtol,
        atol,
        steps_left,
    )
    return status, t, h, k_out, nr + 1, ns


@_jit
def _record_start(t, s, t_out, out, k_out):
    while k_out < out.shape[0] and t_out[k_out] <= t:
        out[k_out, :] = s
        k_out += 1
    return k_out


@_jit
def integrate(s0, t_breaks, t_out, p, cv, g, c0, c2, c4, rtol, atol, max_steps, out):
    """Integrate the loop from ``t_breaks[0]`` to ``t_breaks[-1]`` (restarting at each break).

    ``out`` (len(t_out), NS) receives dense-output samples (pass a (0, NS) array to skip).
    Returns ``(status, t_reached, s_final, n_rhs, n_steps)``.
    """
    s = s0.copy()
    K = np.empty((7, NS))
    tmp = np.empty(NS)
    snew = np.empty(NS)
    n_rhs = 0
    n_steps = 0
    t = t_breaks[0]
    status = _diverged(s, g)
    if status != STATUS_OK:
        return status, t, s, n_rhs, n_steps
    k_out = _record_start(t, s, t_out, out, 0)
    for seg in range(t_breaks.size - 1):
        t_end = t_breaks[seg + 1]
        status, t, h, k_out, nr, ns = segment(
            t,
            t_end,
            0.0,
            s,
            K,
            tmp,
            snew,
            t_out,
            out,
            k_out,
            p,
            cv,
            g,
            c0,
            c2,
            c4,
            rtol,
            atol,
            max_steps - n_steps,
        )
        n_rhs += nr
        n_steps += ns
        if status != STATUS_OK:
            return status, t, s, n_rhs, n_steps
    return STATUS_OK, t, s, n_rhs, n_steps


@_jit
def integrate_sampled(
    s0, t_breaks, t_out, p, cv_in, g, c0, c2, c4, rtol, atol, max_steps, out, dv, holds
):
    """Sampled-data run: discrete controllers at ``t_k = k Ts`` through a zero-order hold.

    At each ``t_k``: the errors ``e_k`` and the feedforward ``E*_k`` are evaluated, each
    channel solves ``u_cmd = C x + D [e_k; u_app]`` with ``u_app`` the command limited to the
    voltage and rate limits (exactly, through ``D``), the total ``E = E*_k + u_app`` is held
    until ``t_{k+1}``, and ``x <- Phi x + Gamma [e_k; u_obs]`` with ``u_obs`` the applied
    input (or the command, ``g[G_OBS_CMD]``).  With ``g[G_DELAY]`` the feedback command of
    ``t_k`` is applied from ``t_{k+1}``.  The plant, continuous disturbances and ISE are
    integrated by DP5(4) between samples (and at ``t_breaks``).  ``holds[k]`` receives
    ``(E1, E2, u1_cmd, u2_cmd)``.  Returns ``(status, t_reached, s_final, n_rhs, n_steps)``.
    """
    cv = cv_in.copy()
    s = s0.copy()
    K = np.empty((7, NS))
    tmp = np.empty(NS)
    snew = np.empty(NS)
    n_rhs = 0
    n_steps = 0
    t = t_breaks[0]
    T = t_breaks[t_breaks.size - 1]
    Ts = g[G_TS]
    n1, n2 = int(cv[CV_N1]), int(cv[CV_N2])
    x1 = np.zeros(NC1)
    x2 = np.zeros(NC2)
    xn1 = np.zeros(NC1)
    xn2 = np.zeros(NC2)
    pend1 = 0.0
    pend2 = 0.0
    Eprev1 = 0.0
    Eprev2 = 0.0
    status = _diverged(s, g)
    if status != STATUS_OK:
        return status, t, s, n_rhs, n_steps
    k_out = _record_start(t, s, t_out, out, 0)
    h = 0.0
    nb = 1
    k = 0
    while t < T:
        tk = t
        y1s, y1s2, y2s, y2s4 = references(tk, cv, g, c0, c2, c4)
        e1 = cv[CV_R1] * s[0] + cv[CV_R1 + 1] * s[1] + cv[CV_R1 + 2] * s[2] - y1s
        e2 = cv[CV_R3] * s[0] + cv[CV_R3 + 1] * s[1] + cv[CV_R3 + 2] * s[2] - y2s
        ff2 = cv[CV_FF1] * y1s2  # E2* (y1 channel)
        ff1 = cv[CV_FF2] * y2s4  # E1* (y2 channel)
        # channel y1 -> E2 (limit G_EMAX2, rate G_RATE2); channel y2 -> E1
        b1 = dv[DV_D1] * e1
        for i in range(n1):
            b1 += dv[DV_C1 + i] * x1[i]
        b2 = dv[DV_D2] * e2
        for i in range(n2):
            b2 += dv[DV_C2 + i] * x2[i]
        lo1 = max(-g[G_EMAX2], Eprev2 - g[G_RATE2] * Ts) - ff2
        hi1 = min(g[G_EMAX2], Eprev2 + g[G_RATE2] * Ts) - ff2
        lo2 = max(-g[G_EMAX1], Eprev1 - g[G_RATE1] * Ts) - ff1
        hi2 = min(g[G_EMAX1], Eprev1 + g[G_RATE1] * Ts) - ff1
        if g[G_DELAY] != 0.0:
            ua1 = min(max(pend1, lo1), hi1)
            ua2 = min(max(pend2, lo2), hi2)
            uc1 = b1 + dv[DV_D1 + 1] * ua1
            uc2 = b2 + dv[DV_D2 + 1] * ua2
            pend1, pend2 = uc1, uc2
        else:
            uc1, ua1 = _limited(b1, dv[DV_D1 + 1], lo1, hi1)
            uc2, ua2 = _limited(b2, dv[DV_D2 + 1], lo2, hi2)
        cv[CV_HOLD2] = ff2 + ua1
        cv[CV_HOLD1] = ff1 + ua2
        Eprev2, Eprev1 = cv[CV_HOLD2], cv[CV_HOLD1]
        if k < holds.shape[0]:
            holds[k, 0], holds[k, 1], holds[k, 2], holds[k, 3] = (
                cv[CV_HOLD1],
                cv[CV_HOLD2],
                uc2,
                uc1,
            )
        uo1 = uc1 if g[G_OBS_CMD] != 0.0 else ua1
        uo2 = uc2 if g[G_OBS_CMD] != 0.0 else ua2
        for i in range(n1):
            acc = dv[DV_G1 + 2 * i] * e1 + dv[DV_G1 + 2 * i + 1] * uo1
            for j in range(n1):
                acc += dv[DV_P1 + i * NC1 + j] * x1[j]
            xn1[i] = acc
        for i in range(n2):
            acc = dv[DV_G2 + 2 * i] * e2 + dv[DV_G2 + 2 * i + 1] * uo2
            for j in range(n2):
                acc += dv[DV_P2 + i * NC2 + j] * x2[j]
            xn2[i] = acc
        # the recorded state carries the controller state of the current sample
        for i in range(n1):
            s[S_C1 + i] = x1[i]
            x1[i] = xn1[i]
        for i in range(n2):
            s[S_C2 + i] = x2[i]
            x2[i] = xn2[i]
        k += 1
        t_next = min(k * Ts, T)
        if t_next <= tk:
            t_next = T
        while t < t_next:
            while nb < t_breaks.size - 1 and t_breaks[nb] <= t:
                nb += 1
            t_seg = min(t_next, t_breaks[nb]) if nb < t_breaks.size else t_next
            status, t, h, k_out, nr, ns = segment(
                t,
                t_seg,
                h,
                s,
                K,
                tmp,
                snew,
                t_out,
                out,
                k_out,
                p,
                cv,
                g,
                c0,
                c2,
                c4,
                rtol,
                atol,
                max_steps - n_steps,
            )
            n_rhs += nr
            n_steps += ns
            if status != STATUS_OK:
                return status, t, s, n_rhs, n_steps
    return STATUS_OK, t, s, n_rhs, n_steps


@numba.njit(cache=True, parallel=True)
def integrate_sampled_batch(
    S0,
    t_breaks,
    t_out,
    P,
    CV,
    g,
    c0,
    c2,
    c4,
    rtol,
    atol,
    max_steps,
    OUT,
    DV,
    HOLDS,
    status,
    t_reached,
    S_final,
    n_rhs,
):
    """``integrate_sampled`` for every row of ``P``/``CV``/``DV`` in parallel."""
    for b in numba.prange(P.shape[0]):
        st, tr, sf, nr, _ = integrate_sampled(
            S0[b],
            t_breaks,
            t_out,
            P[b],
            CV[b],
            g,
            c0,
            c2,
            c4,
            rtol,
            atol,
            max_steps,
            OUT[b],
            DV[b],
            HOLDS[b],
        )
        status[b] = st
        t_reached[b] = tr
        S_final[b, :] = sf
        n_rhs[b] = nr


@numba.njit(cache=True, parallel=True)
def integrate_batch(
    S0,
    t_breaks,
    t_out,
    P,
    CV,
    g,
    c0,
    c2,
    c4,
    rtol,
    atol,
    max_steps,
    OUT,
    status,
    t_reached,
    S_final,
    n_rhs,
):
    """Run ``integrate`` for every row of ``P``/``CV`` in parallel (``prange``)."""
    for b in numba.prange(P.shape[0]):
        st, tr, sf, nr, _ = integrate(
            S0[b], t_breaks, t_out, P[b], CV[b], g, c0, c2, c4, rtol, atol, max_steps, OUT[b]
        )
        status[b] = st
        t_reached[b] = tr
        S_final[b, :] = sf
        n_rhs[b] = nr
