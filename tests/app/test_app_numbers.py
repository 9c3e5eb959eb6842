"""The numbers the tuning page shows, read from its HTML, against an independent source.

The beta interval cell ``(min, max)``: independent reference, the closed loop of the nominal
chain ``beta / s^n`` with the controller designed with ``scale * beta``, its poles from
python-control: stable just inside each shown end, unstable just outside (4 significant
digits shown, so "just" is 0.2 %).  An interval shown with its ends swapped, or one end
taken from another channel, fails.  The plant here is two such chains side by side, so the
plant's loops (the page's default) and the nominal chains are the same loops.
"""

import re

import control
import numpy as np
import pytest

pytest.importorskip("panel")

from dobadrc.app import AppModel  # noqa: E402
from dobadrc.app._numbers import numbers_html  # noqa: E402
from dobadrc.design import design_from_paper  # noqa: E402

BETA = 2.0
CHANNELS = [("a", "dob_adrc", 3), ("b", "roeso_adrc", 4)]


def _abscissa(scheme, n, scale):
    c = design_from_paper(scheme, n, scale * BETA, wn=1.0, zeta=1.0, eps=0.2, eps_on="observer")
    H = c.system().close_loop("u", "u_applied").to_control()[0, 0]  # u = H e
    P = control.ss(control.tf([BETA], [1.0] + [0.0] * n))
    return float(np.max(control.poles(control.feedback(P * H, 1, sign=+1)).real))


def _config():
    # two independent chains in one LTI plant: y_k^(n_k) = BETA u_k
    blocks = [control.ss(control.tf([BETA], [1.0] + [0.0] * n)) for _, _, n in CHANNELS]
    sys = control.append(*blocks)
    channels = [
        {"name": name, "output": k, "input": k, "order": n, "scheme": scheme, "beta": BETA,
         "wn": 1.0, "zeta": 1.0, "eps": 0.2,
         "reference": {"kind": "bezier", "initial": 0.0, "final": 1.0, "t0": 0.1, "tf": 1.0}}
        for k, (name, scheme, n) in enumerate(CHANNELS)
    ]  # fmt: skip
    plant = {"kind": "lti", "A": sys.A.tolist(), "B": sys.B.tolist(), "C": sys.C.tolist(),
             "D": sys.D.tolist()}  # fmt: skip
    return {"t_final": 2.0, "plant": plant, "channel": channels}


@pytest.mark.parametrize("on", ["plant", "nominal chain"])  # the same loops on this plant
def test_the_beta_interval_cells_are_the_loops_stability_ends(on):
    cfg = _config()
    model = AppModel(cfg)
    ev = model.evaluate(cfg)
    assert ev.ok, ev.message
    model.margins(ev, on)
    page = numbers_html(ev, 1)
    for name, scheme, n in CHANNELS:
        row = re.search(rf'id="ise-{name}".*?</tr>', page).group(0)
        lo, hi = (float(v) for v in re.search(r"\(([^,()]+), ([^,()]+)\)</td>", row).groups())
        assert 0 < lo < 1 < hi, row
        assert _abscissa(scheme, n, 1.0) < 0
        for end, inward in ((lo, 1.002), (hi, 1 / 1.002)):
            assert _abscissa(scheme, n, end * inward) < 0, (name, end)
            assert _abscissa(scheme, n, end / inward) > 0, (name, end)


@pytest.mark.parametrize("on", ["plant", "nominal chain"])
def test_the_loop_bode_plot_is_the_loop_the_margins_are_of(on):
    """The loop plot's data against python-control: ``|L| = |P H|`` on the grid, the phase
    that of ``-P H`` (``u = H e``, ``e = y - r``: the loop closes with a minus) up to whole
    turns; and on the page's own curve the shown margins: 0 dB and ``180 + phase`` equal to
    the phase margin at the shown crossover (interpolated on the 300-point grid)."""
    from dobadrc.app._model import OMEGA

    cfg = _config()
    model = AppModel(cfg)
    ev = model.evaluate(cfg)
    model.margins(ev, on)
    for name, scheme, n in CHANNELS:
        a = ev.analysis[name]
        c = design_from_paper(scheme, n, BETA, wn=1.0, zeta=1.0, eps=0.2, eps_on="observer")
        H = c.system().close_loop("u", "u_applied").to_control()[0, 0]
        P = control.tf([BETA], [1.0] + [0.0] * n)
        ref = -np.asarray(control.evalfr(P * H, 1j * OMEGA)).ravel()
        np.testing.assert_allclose(a.loop["mag_db"], 20 * np.log10(np.abs(ref)), atol=1e-7)
        turns = (a.loop["phase_deg"] - np.degrees(np.angle(ref))) / 360.0
        np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)
        m = a.margins
        wc = m["crossover_rad_s"]
        assert abs(np.interp(np.log(wc), np.log(OMEGA), a.loop["mag_db"])) < 0.05
        pm = 180.0 + np.interp(np.log(wc), np.log(OMEGA), a.loop["phase_deg"])
        assert pm == pytest.approx(m["phase_margin_deg"], abs=0.5), (name, pm, m)
