"""Loop margins of a controller on its nominal chain, continuous or sampled (issue 12).

The loop is broken at the plant input, with ``u = -C(s) e`` (so ``C = -H`` for the design's
``u = H(s) e``, :meth:`e_to_u`)::

    r=0 --(+)--> [ C(s) ] --u--> [ P(s) = beta / s^n ] --e--+
          ^-                                                 |
          +--------------------------------------------------+

    L(s) = P(s) C(s)          (z = exp(j w Ts) and the ZOH chain for a sampled loop)

These loops are conditionally stable (the chain has n poles at s = 0), so a gain margin has
two sides: ``gain_margin_lower`` (the largest factor k < 1 on L at which the closed loop is
unstable) and ``gain_margin_upper`` (the smallest k > 1), each from the exact crossing gains
``k = -1 / L(jw)`` at the phase crossovers (``Im L(jw) = 0``, polynomial roots for a
continuous loop), ``None`` where there is none.  Phase margin: the smallest over all gain
crossovers (``|L(jw)| = 1``), ``crossover_rad_s`` where it occurs; delay margin: the smallest
``PM [rad] / w`` over them.  Disk margin (balanced, skew 0; Seiler, Packard and Gahinet,
"An introduction to disk margins", IEEE CSM 2020): ``alpha = 1 / max_w |S(jw) - 1/2|``, with
the gain range ``[(2 - alpha)/(2 + alpha), (2 + alpha)/(2 - alpha)]`` and phase
``+-2 atan(alpha/2)`` it guarantees.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ._crossings import _grid, real_frequencies, roots_on_grid, stability_limits
from ._loop_gain import LoopGain, as_loop_gain

__all__ = ["LoopGain", "LoopMargins", "chain_and_controller", "loop_gain", "loop_margins"]


@dataclass(frozen=True)
class LoopMargins:
    """Margins of one loop (see module docstring); gains are factors on ``L``, not dB."""

    gain_margin_lower: float | None
    gain_margin_upper: float | None
    phase_margin_deg: float | None
    crossover_rad_s: float | None
    delay_margin_s: float | None
    disk_margin: float
    disk_gain_range: tuple
    disk_phase_deg: float
    gain_crossovers_rad_s: tuple
    phase_crossovers_rad_s: tuple
    sample_time: float | None = None
    gain_margin_lower_rad_s: float | None = None
    gain_margin_upper_rad_s: float | None = None

    def to_dict(self) -> dict:
        """JSON-ready (tuples as lists)."""
        d = asdict(self)
        for k, v in d.items():
            if isinstance(v, tuple):
                d[k] = list(v)
        return d


def _closed_u_applied(disc, delay: bool):
    """``(A, B, C, D)`` from e to the applied input of a discrete controller whose
    ``u_applied`` input is its own output (one sample later with ``delay``)."""
    Phi, G, Cx, D = disc.Phi, disc.Gamma, disc.C[0], disc.D[0]
    ge, gu, de, du = G[:, 0], G[:, 1], D[0], D[1]
    m = Phi.shape[0]
    if not delay:
        A = Phi + np.outer(gu, Cx) / (1.0 - du)
        B = ge + gu * de / (1.0 - du)
        return A, B, Cx / (1.0 - du), de / (1.0 - du)
    A = np.zeros((m + 1, m + 1))  # state (x, u_previous)
    A[:m, :m], A[:m, m] = Phi, gu
    A[m, :m], A[m, m] = Cx, du
    B = np.concatenate([ge, [de]])
    C = np.zeros(m + 1)
    C[m] = 1.0
    return A, B, C, 0.0


def _series(p, c):
    """``p`` after ``c`` (SISO state spaces as tuples): ``y = P(C(e))``."""
    Ap, Bp, Cp, Dp = p
    Ac, Bc, Cc, Dc = c
    n, m = Ap.shape[0], Ac.shape[0]
    A = np.block([[Ap, np.outer(Bp, Cc)], [np.zeros((m, n)), Ac]])
    B = np.concatenate([Bp * Dc, Bc])
    C = np.concatenate([Cp, Dp * Cc])
    return A, B, C, Dp * Dc


def chain_and_controller(controller, discrete=None, delay: bool = False):
    """``(P, H, Ts)``: the nominal chain ``beta / s^n`` (ZOH-sampled when ``discrete`` is
    given) and the controller from e to the applied input, ``u = H e`` (``u_applied = u``,
    one sample later with ``delay``), as SISO state-space tuples ``(A, B, C, D)``."""
    n, beta = controller.n, controller.beta
    c_e = np.zeros(n)
    c_e[0] = 1.0
    if discrete is None:
        sysc = controller.system().close_loop("u", "u_applied")  # inputs (e,), u = H e
        iu = sysc.index("u")
        H = (sysc.A, sysc.B[:, 0], sysc.C[iu], float(sysc.D[iu, 0]))
        A, b = np.eye(n, k=1), np.zeros(n)
        b[-1] = beta
        return (A, b, c_e, 0.0), H, None
    from ..design.discrete._controller import chain_zoh

    Phi, gam = chain_zoh(n, discrete.Ts)
    return (Phi, beta * gam, c_e, 0.0), _closed_u_applied(discrete, delay), discrete.Ts


def loop_gain(controller, discrete=None, delay: bool = False) -> LoopGain:
    """``L = P C`` of ``controller`` on its chain ``beta / s^n`` (see module docstring).

    Parameters
    ----------
    controller : ROESOADRC, DOBADRC, LESOADRC or PID
    discrete : DiscreteSystem, optional
        The sampled controller (``discretize_controller``); then ``L(z)`` with the ZOH chain.
    delay : bool
        One sample of computational delay in the sampled loop.
    """
    P, (A, B, C, D), Ts = chain_and_controller(controller, discrete, delay)
    return LoopGain(*_series(P, (A, -B, C, -D)), Ts)  # C = -H


def _disk(L: LoopGain, w) -> float:
    if L.Ts is not None:  # the grid stops short of the Nyquist frequency: evaluate it too
        w = np.append(w, math.pi / L.Ts)
    g = np.abs(1.0 / (1.0 + L(w)) - 0.5)
    i = int(np.argmax(g))
    lo, hi = w[max(i - 1, 0)], w[min(i + 1, w.size - 1)]
    from scipy import optimize

    res = optimize.minimize_scalar(lambda x: -abs(1.0 / (1.0 + L(x)) - 0.5), bounds=(lo, hi),
                                   method="bounded", options={"xatol": 1e-12 * hi})  # fmt: skip
    return 1.0 / max(g[i], -res.fun)


def loop_margins(L) -> LoopMargins:
    """Margins of the loop gain ``L`` (:func:`loop_gain`, :func:`plant_loop_gain`, a
    :class:`LoopGain`, or a SISO python-control ``StateSpace`` / ``TransferFunction``); see
    the module docstring.  The gain margins are the ends of :func:`gain_interval` (one
    computation, ``dobadrc.analysis._crossings``), each reported from the stable side and
    with the frequency ``gain_margin_*_rad_s`` where ``L = -1 / k``.

    Examples
    --------
    >>> from dobadrc.design import ROESOADRC, tuning_from_paper
    >>> c = ROESOADRC(2, 1.0, tuning_from_paper(2, 1.0, 1.0, eps=0.2))
    >>> m = loop_margins(loop_gain(c))
    >>> round(m.phase_margin_deg, 2), round(m.gain_margin_lower, 4), m.gain_margin_upper
    (52.75, 0.122, None)
    """
    L = as_loop_gain(L)
    lower, upper = stability_limits(L)  # the one computation beta_interval uses too
    w = _grid(L)
    wpc = [x for x in real_frequencies(L, w) if complex(L(x)).real < 0]
    wgc = roots_on_grid(lambda x: np.log(np.abs(L(x))), w)
    pm = [(180.0 + math.degrees(np.angle(L(x)))) % 360.0 for x in wgc]
    pm = [p - 360.0 if p > 180.0 else p for p in pm]
    i = int(np.argmin(pm)) if pm else None
    dm = [math.radians(p) / x for p, x in zip(pm, wgc, strict=True) if p > 0]
    alpha = _disk(L, w)
    if alpha < 2:
        rng = ((2 - alpha) / (2 + alpha), (2 + alpha) / (2 - alpha))
    else:
        rng = (0.0, math.inf)
    return LoopMargins(
        gain_margin_lower=None if lower is None else lower.k,
        gain_margin_upper=None if upper is None else upper.k,
        phase_margin_deg=pm[i] if pm else None,
        crossover_rad_s=float(wgc[i]) if pm else None,
        delay_margin_s=min(dm) if dm else None,
        disk_margin=alpha,
        disk_gain_range=rng,
        disk_phase_deg=math.degrees(2 * math.atan(alpha / 2)),
        gain_crossovers_rad_s=tuple(float(w) for w in wgc),
        phase_crossovers_rad_s=tuple(float(w) for w in wpc),
        sample_time=L.Ts,
        gain_margin_lower_rad_s=None if lower is None else lower.omega_rad_s,
        gain_margin_upper_rad_s=None if upper is None else upper.omega_rad_s,
    )
