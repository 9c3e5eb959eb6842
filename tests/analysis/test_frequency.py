"""Frequency-response objects and the Fig. 2 sensitivities."""

import numpy as np
import pytest

from dobadrc.analysis import disturbance_sensitivities, fig2, frequency_grid
from dobadrc.design import tuning_from_paper


def test_sensitivity_identities_and_limits():
    t = tuning_from_paper(4, 1.0, 1.0, eps=0.2)
    w = frequency_grid(1e-3, 1e3, 300)
    fr = disturbance_sensitivities(4, t, w)
    L = fr.responses["L"]
    np.testing.assert_allclose(fr.responses["one_minus_L"], 1 - L, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(fr.responses["L_one_minus_L"], L * (1 - L), rtol=1e-10, atol=1e-16)
    # "improved by a factor of two" in dB (eq 15 vs eq 6): exactly 2x the dB of 1 - L
    np.testing.assert_allclose(
        fr.magnitude_db("one_minus_L_squared"),
        2 * fr.magnitude_db("one_minus_L"),
        rtol=1e-10,
        atol=1e-9,
    )
    # L(0) = 1, 1-L ~ s/lambda_0 * lambda_1 at low frequency (analytic first-order term)
    assert abs(abs(L[0]) - 1) < 1e-5 and abs(L[0] - 1) < 1e-2
    lam = t.lambdas
    assert abs(fr.responses["one_minus_L"][0]) == pytest.approx(w[0] * lam[1] / lam[0], rel=1e-3)
    # high frequency: L rolls off as lambda_0 / w^n
    assert abs(L[-1]) == pytest.approx(lam[0] / w[-1] ** 4, rel=1e-3)
    assert np.all(np.isfinite(fr.phase_deg("L")))


def test_dob_loop_rejects_better_at_low_frequency():
    t = tuning_from_paper(4, 1.0, 1.0, eps=0.2)
    fr = disturbance_sensitivities(4, t, np.array([1e-2, 1e-1]))
    assert np.all(fr.magnitude_db("e_xi_dobadrc") < fr.magnitude_db("e_xi_roeso") - 10)


def test_plot_and_fig2_render():
    t = tuning_from_paper(4, 1.0, 1.0, eps=0.2)
    fr = disturbance_sensitivities(4, t, frequency_grid(1e-2, 1e2, 50))
    fig = fr.plot(phase=True)
    assert len(fig.axes) == 2 and len(fig.axes[0].lines) == 6
    fig = fig2()
    assert len(fig.axes) == 3 and all(len(ax.lines) == 6 for ax in fig.axes)
    # readable (issue 10): legends at 8 pt or more and a y label on every panel
    for ax in fig.axes:
        assert ax.get_ylabel() == "magnitude [dB]"
        assert min(t.get_fontsize() for t in ax.get_legend().get_texts()) >= 8


def test_bode_figure_keeps_its_x_label_inside():
    t = tuning_from_paper(2, 1.0, 1.0, eps=0.2)
    fig = disturbance_sensitivities(2, t, frequency_grid(1e-2, 1e2, 20)).plot()
    fig.canvas.draw()
    box = fig.axes[0].xaxis.label.get_window_extent()
    assert box.y0 >= 0 and box.x0 >= 0 and box.x1 <= fig.bbox.width


@pytest.mark.parametrize("args", [(0, 1, 10), (1, 1, 10), (1, 10, 1), (float("nan"), 1, 3)])
def test_bad_grid(args):
    with pytest.raises(ValueError):
        frequency_grid(*args)
