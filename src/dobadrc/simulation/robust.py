"""Stability intervals of a configured loop (any plant, linearised at its operating point):
the beta scale of every channel's controller, or the scale of one plant parameter (issue 12).

The loop's local stability at scale ``s`` is the sign of the spectral abscissa of the loop
linearised at its operating point (:func:`~dobadrc.simulation.stability.spectral_abscissa`,
continuous or sampled).  From ``s = 1`` (which must be stable) the scale is stepped
geometrically outward (ratio ``1 + step``, default 0.5 %) until the loop is unstable or the
bound (``1e-3`` / ``1e3``) is reached, and the crossing is bisected to ``rtol`` (1e-10).  A
window of instability narrower than one step can be missed, and the ends are only as sharp as
the finite-difference Jacobian (on the crane its abscissa is noisy at ~1e-4 1/s, which puts
the ends within ~1e-5 relative); on the nominal chain :func:`dobadrc.analysis.beta_interval`
is exact.  A scale at which the operating point does not exist counts as unstable.  These
are local (small-signal) intervals: a large transient can leave the region of attraction
earlier, which only a simulated sweep shows (``dobadrc sweep``).
"""

from __future__ import annotations

import math

from .arrays import build
from .stability import spectral_abscissa
from .sweep import SweepPoint, point_scenario

__all__ = ["beta_scale_interval", "param_scale_interval", "scale_interval"]


def scale_interval(stable, lo=1e-3, hi=1e3, step=5e-3, rtol=1e-10) -> tuple:
    """``(s_min, s_max)`` around 1 of ``stable(s)`` (``None``: stable up to the bound)."""
    if not stable(1.0):
        raise ValueError("the loop is unstable at scale 1 (its operating point)")
    ends = []
    for direction, bound in ((-1, lo), (1, hi)):
        ratio = (1.0 + step) ** direction
        inside = 1.0
        while True:
            s = inside * ratio
            if (direction < 0 and s < bound) or (direction > 0 and s > bound):
                ends.append(None)
                break
            if not stable(s):
                good, bad = inside, s  # bisect between the stable and the unstable scale
                while abs(bad - good) > rtol * max(good, bad):
                    mid = 0.5 * (good + bad)
                    good, bad = (mid, bad) if stable(mid) else (good, mid)
                ends.append(0.5 * (good + bad))
                break
            inside = s
    return ends[0], ends[1]


def _stable(scenario) -> bool:
    a = spectral_abscissa(build(scenario))
    return bool(a < 0) and not math.isnan(a)


def beta_scale_interval(scenario, **kw) -> dict:
    """Beta-scale interval of ``scenario`` (every channel's controller designed with
    ``s * beta``, the plant unchanged), linearised at the operating point."""
    lo, hi = scale_interval(lambda s: _stable(scenario.with_channels(beta_scale=s)), **kw)
    return {"beta_scale_min": lo, "beta_scale_max": hi}


def param_scale_interval(scenario, name: str, **kw) -> dict:
    """Interval of the scale of plant parameter ``name`` (the simulated plant's; the
    controllers keep their model) for which the linearised loop is stable."""
    p0 = float(scenario.plant_params()[scenario.plant.param_index(name)])
    if p0 == 0.0:
        raise ValueError(f"plant parameter {name!r} is 0: a scale of it is meaningless")

    def stable(s):
        return _stable(point_scenario(scenario, SweepPoint(None, 1.0, {name: s * p0})))

    lo, hi = scale_interval(stable, **kw)
    return {"param": name, "nominal": p0, "scale_min": lo, "scale_max": hi}
