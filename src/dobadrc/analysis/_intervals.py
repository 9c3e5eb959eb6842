"""Controller-beta stability intervals (issue 12): the largest interval of beta scales s
around 1 (controller designed with ``s * beta``, plant unchanged; the paper's eq 35 sweep)
for which the loop on the nominal chain stays stable.

Every scheme's classical controller is ``beta_c u = -C(s) e`` with ``C`` independent of
``beta_c`` (eq 10; the DO and LESO alike), so designing with ``s * beta`` multiplies the loop
gain by ``k = 1/s``: the closed loop is ``A(k) = A_L - k B_L C_L``, affine in ``k``.

The ends are the gains where ``1 + k L`` changes stability nearest to ``k = 1``
(:func:`gain_interval`), found from two independent sets of candidates (the frequency
domain and the eigenvalues), each end bisected on the closed loop's eigenvalues to 1e-12
relative, reported from the stable side and confirmed on both sides
(``dobadrc.analysis._crossings``); the gain margins are the same numbers.
"""

from __future__ import annotations

from ._crossings import stability_limits
from ._loop_gain import as_loop_gain
from ._margins import loop_gain

__all__ = ["beta_interval", "gain_interval"]


def gain_interval(L) -> tuple:
    """``(k_lower, k_upper)``: the stability boundaries of ``1 + k L`` nearest to ``k = 1``
    on each side (``None`` where the loop is stable to 0 or to infinity), each from the
    stable side; the same computation as the gain margins of
    :func:`~dobadrc.analysis.loop_margins` (``dobadrc.analysis._crossings``).

    ``L``: a :class:`~dobadrc.analysis.LoopGain` or a SISO python-control system.
    """
    lower, upper = stability_limits(as_loop_gain(L))
    return (None if lower is None else lower.k), (None if upper is None else upper.k)


def beta_interval(controller, discrete=None, delay: bool = False) -> dict:
    """The beta-scale interval of ``controller`` on its nominal chain.

    Parameters
    ----------
    controller : ROESOADRC, DOBADRC, LESOADRC or PID
        Designed with the true ``beta`` (scale 1).
    discrete : DiscreteSystem, optional
        Its sampled form (``discretize_controller``) for the sampled-data loop.
    delay : bool
        One sample of computational delay.

    Returns
    -------
    dict
        ``beta_scale_min``, ``beta_scale_max`` (``None`` where unbounded: the loop is stable
        for every smaller / larger scale), and the loop-gain factors ``k_upper``, ``k_lower``
        they come from (``s = 1 / k``).

    Examples
    --------
    >>> from dobadrc.design import DOBADRC, tuning_from_paper
    >>> r = beta_interval(DOBADRC(4, 1.0, tuning_from_paper(4, 1.0, 1.0, eps=0.2)))
    >>> bool(r["beta_scale_min"] < 1.0 < r["beta_scale_max"])
    True
    """
    lower, upper = gain_interval(loop_gain(controller, discrete, delay))
    return {
        "beta_scale_min": None if upper is None else 1.0 / float(upper),
        "beta_scale_max": None if lower is None else 1.0 / float(lower),
        "k_lower": None if lower is None else float(lower),
        "k_upper": None if upper is None else float(upper),
    }
