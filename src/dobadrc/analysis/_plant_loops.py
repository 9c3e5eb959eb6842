"""Loop margins of one channel of a configured plant, linearised at its operating point, the
other loops closed (issue 12, item 1 on plants).

Scaling channel ``c``'s controller gain by ``k`` (its beta by ``1/k``) changes only the plant
input ``u_c``, so the linearised closed loop is affine and of rank one in ``k``::

    A(k) = A_0 + k b c'        (A_0: the loop with channel c's output disconnected)

which is ``1 + k L_c(s) = 0`` with the loop gain broken at that plant input
``L_c(s) = -c' (s I - A_0)^-1 b``.  ``A_0`` and ``b c'`` come from two linearisations
(``k = 1`` and ``k = 2``) of the engine's own right-hand side; the affinity and the rank are
checked (a relative residual above 1e-6 is refused).  A sampled loop is the same in ``z``:
``A`` is the closed loop's transition matrix over one sample (ZOH plant, discrete controllers,
delay), and ``L_c(z)`` its loop gain.
"""

from __future__ import annotations

import numpy as np

from ..loop import build
from ..loop._stability import linearised_loop
from ._margins import LoopGain, loop_margins

__all__ = ["plant_loop_gain", "plant_loop_margins"]


def _scaled(scenario, c, k):
    chans = list(scenario.channels)
    chans[c] = chans[c].replace(beta_scale=chans[c].beta_scale / k)
    return scenario.replace(channels=tuple(chans))


def plant_loop_gain(scenario, channel: str) -> LoopGain:
    """``L_c`` of ``channel`` (module docstring) as a :class:`~dobadrc.analysis.LoopGain`."""
    names = list(scenario.channel_names)
    if channel not in names:
        raise ValueError(f"unknown channel {channel!r}; known: {', '.join(names)}")
    c = names.index(channel)
    lin = [linearised_loop(build(_scaled(scenario, c, k))) for k in (1.0, 2.0, 0.5)]
    if any(x is None for x in lin):
        raise ValueError("the loop has no operating point (rest state) to linearise at")
    J = [x[0] for x in lin]
    Ts = lin[0][1]
    M = J[1] - J[0]
    scale = max(float(np.max(np.abs(M))), 1e-300)
    if np.max(np.abs(J[0] - 0.5 * M - J[2])) > 1e-6 * scale:
        raise ValueError(f"channel {channel}: the loop is not affine in its gain")
    U, S, Vt = np.linalg.svd(M)
    if S.size > 1 and S[1] > 1e-6 * S[0]:
        raise ValueError(f"channel {channel}: the gain enters with rank > 1")
    return LoopGain(J[0] - M, U[:, 0] * S[0], -Vt[0], 0.0, Ts)


def plant_loop_margins(scenario, channel: str):
    """:func:`~dobadrc.analysis.loop_margins` of :func:`plant_loop_gain`."""
    return loop_margins(plant_loop_gain(scenario, channel))
