"""Channel groups: MIMO loops decoupled through a known input gain matrix (the paper's
future work: flat MIMO systems).

A group ties m channels (outputs ``y_i`` of orders ``n_i``) to the m plant inputs they name,
with the model ``y_i^(n_i) = (B_hat u)_i + f_hat_i + xi_i``::

            v_1 = controller_1(e_1) --+                        +--> u_1 --+
            ...                       +--> u = B_hat^-1 (v - f_hat) ...    +--> plant
            v_m = controller_m(e_m) --+                        +--> u_m --+

so that each output sees its own chain ``e_i^(n_i) = v_i + xi_i`` (the coupling that
``B_hat`` does not capture is part of ``xi_i``, which the channel's observer estimates).
Each channel is designed as a SISO loop with its ``beta`` (any nonzero scale ``d_i``): it
sends ``u_i = v_i / d_i`` and its observer reads that, and the group mixes the channels'
totals (feedforward included) with ``M = B_hat^-1 diag(d)``.  With ``B_hat = diag(d)``,
``M`` is exactly the identity and the group is, bit for bit, the SISO channels.

``B_hat`` and ``f_hat`` are constant here; a ``B_hat`` that depends on the references or
the estimates (a unicycle, a robot arm), dynamic extension and input limits on a group are
not implemented yet.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ChannelGroup", "check_groups", "input_mixing"]

#: a ``B_hat`` with a condition number above this is refused as singular
MAX_CONDITION = 1e12


@dataclass(frozen=True)
class ChannelGroup:
    """Channels decoupled through ``B_hat`` (module docstring).

    Parameters
    ----------
    channels : tuple of str
        The group's channels by name, in the order of ``B_hat``'s rows.
    B_hat : array_like
        ``m x m`` input gain matrix: row i is the gain of the group's inputs (the channels'
        ``input`` indices, in the same order) in ``y_i^(n_i)``.
    f_hat : array_like, optional
        A known constant drift in ``y_i^(n_i)`` (``m`` numbers; default zeros).
    """

    channels: tuple
    B_hat: object
    f_hat: object = None

    def __post_init__(self):
        names = tuple(str(c) for c in self.channels)
        if not names or len(set(names)) != len(names):
            raise ValueError(f"group channels must be distinct names (got {self.channels!r})")
        m = len(names)
        B = np.array(self.B_hat, dtype=float)
        if B.shape != (m, m) or not np.all(np.isfinite(B)):
            raise ValueError(f"group B_hat must be a finite {m} x {m} matrix (got shape "
                             f"{B.shape})")  # fmt: skip
        cond = np.linalg.cond(B)
        if not cond < MAX_CONDITION:
            raise ValueError(f"group B_hat is singular (condition number {cond:.3g}): these "
                             "inputs cannot decouple these outputs")  # fmt: skip
        f = np.zeros(m) if self.f_hat is None else np.array(self.f_hat, dtype=float).ravel()
        if f.shape != (m,) or not np.all(np.isfinite(f)):
            raise ValueError(f"group f_hat must be {m} finite numbers")
        object.__setattr__(self, "channels", names)
        object.__setattr__(self, "B_hat", B)
        object.__setattr__(self, "f_hat", f)


def input_mixing(scenario):
    """``(mix, offset)``: plant inputs ``u = mix @ totals + offset`` from the channels'
    totals (feedforward plus feedback, each channel's own input units), ``mix`` of shape
    ``(nu, nch)``; ``None`` for a scenario without groups (each total drives its input)."""
    groups = scenario.groups
    if not groups:
        return None
    names = list(scenario.channel_names)
    nu, nch = scenario.plant.nu, len(names)
    mix = np.zeros((nu, nch))
    offset = np.zeros(nu)
    for c, ch in enumerate(scenario.channels):
        mix[ch.input, c] = 1.0
    for g in groups:
        idx = [names.index(n) for n in g.channels]
        inputs = [scenario.channels[c].input for c in idx]
        d = np.array([_design_beta(scenario.channels[c]) for c in idx])
        block = np.linalg.solve(g.B_hat, np.diag(d))  # B_hat^-1 diag(d); = I for diag(d)
        for i, c in enumerate(idx):
            mix[inputs, c] = block[:, i]
        offset[inputs] = -np.linalg.solve(g.B_hat, g.f_hat)
    return mix, offset


def _design_beta(ch) -> float:
    return float(ch.controller.beta if ch.controller is not None else ch.beta)


def check_groups(scenario) -> None:
    """Refuse groups that name unknown channels, share a channel, or hold a limited one."""
    names = list(scenario.channel_names)
    seen = set()
    for g in scenario.groups:
        if not isinstance(g, ChannelGroup):
            raise ValueError("scenario groups must be ChannelGroup objects")
        for n in g.channels:
            if n not in names:
                raise ValueError(f"group channel {n!r} is not a channel (known: "
                                 f"{', '.join(names)})")  # fmt: skip
            if n in seen:
                raise ValueError(f"channel {n!r} is in two groups")
            seen.add(n)
            ch = scenario.channels[names.index(n)]
            if ch.limit is not None or ch.rate_limit is not None:
                raise ValueError(f"group channel {n!r}: input limits act on plant inputs, and "
                                 "a group's channels drive virtual ones (not implemented for "
                                 "groups yet)")  # fmt: skip
