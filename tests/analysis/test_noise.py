"""Noise to input and error (issue 12): the H2 noise gain of the sampled loop against a long
simulation with white noise (within its statistical error) and against the impulse
response's energy; the high-frequency gain against python-control's ``-C S`` of a loop built
here with ``control.feedback``."""

import control
import numpy as np
import pytest

from dobadrc.analysis import noise_transfers, rms_input
from dobadrc.cli import main
from dobadrc.design import design_from_paper, discretize_controller


def _pc_loop(c, Ts=None, method="tustin"):
    """u/n of u = H (e + n), e = P u, from python-control (independent construction)."""
    P = control.ss(control.tf([c.beta], [1.0] + [0.0] * c.n))
    if Ts is None:
        H = c.system().close_loop("u", "u_applied").to_control()[0, 0]
    else:
        P = control.c2d(P, Ts, "zoh")
        K = discretize_controller(c, Ts, method).to_control()[0, :]
        H = control.feedback(K, np.array([[0.0], [1.0]]), sign=+1)[0, 0]
    return control.feedback(H, P, sign=+1)  # u = H (P u + n)


@pytest.mark.parametrize(("scheme", "n"), [("roeso_adrc", 2), ("dob_adrc", 2), ("dob_adrc", 4)])
def test_high_frequency_gain_is_the_controllers_direct_term(scheme, n):
    c = design_from_paper(scheme, n, 2.0, wn=1.0, zeta=1.0, eps=0.2)
    nt = noise_transfers(c)
    ref = abs(_pc_loop(c)(1j * 1e8))
    assert nt.high_frequency_gain() == pytest.approx(ref, rel=1e-6)
    w = np.array([0.1, 1.0, 10.0])
    np.testing.assert_allclose(np.abs(nt.response("to_input", w)), np.abs(_pc_loop(c)(1j * w)),
                               rtol=1e-9)  # fmt: skip
    assert nt.h2_input() == float("inf")  # biproper C: white noise needs infinite effort


@pytest.mark.parametrize(("scheme", "n", "Ts"), [("roeso_adrc", 2, 0.01), ("dob_adrc", 4, 0.01)])
def test_h2_noise_gain_matches_a_long_noisy_simulation(scheme, n, Ts):
    c = design_from_paper(scheme, n, 2.0, wn=1.0, zeta=1.0, eps=0.2)
    d = discretize_controller(c, Ts, "tustin")
    sigma = 0.003
    rms = rms_input(c, sigma, d)
    G = _pc_loop(c, Ts)
    # the impulse response's energy: sum g_k^2 (python-control), the H2 norm's definition
    t, g = control.impulse_response(G, T=np.arange(20000) * Ts)
    assert rms / sigma == pytest.approx(np.sqrt(np.sum((np.squeeze(g) * Ts) ** 2)), rel=1e-6)
    N, batches = 100_000, 20
    noise = np.random.default_rng(7).normal(0.0, sigma, N)
    u = np.squeeze(control.forced_response(G, T=np.arange(N) * Ts, U=noise).outputs)
    ms = (u[2000:].reshape(batches, -1) ** 2).mean(axis=1)  # batch means of u^2
    se = ms.std(ddof=1) / np.sqrt(batches)
    assert abs(ms.mean() - rms**2) < 4 * se  # within the statistical error (4 sigma)
    assert se / rms**2 < 0.02  # and that error is small enough to mean something


def test_robust_noise_flags(tmp_path, capsys):
    base = ["robust", "--order", "2", "--wn", "1", "--zeta", "1", "--eps", "0.2", "--scheme",
            "roeso_adrc", "--beta", "2"]  # fmt: skip
    assert main([*base, "--noise", "--sample-time", "0.01", "--noise-sigma", "0.01", "--json",
                 "--png", str(tmp_path / "n.png")]) == 0  # fmt: skip
    import json

    d = json.loads(capsys.readouterr().out)
    c = design_from_paper("roeso_adrc", 2, 2.0, wn=1.0, zeta=1.0, eps=0.2)
    ref = rms_input(c, 0.01, discretize_controller(c, 0.01, "tustin"))
    assert d["rms_input"] == pytest.approx(ref, rel=1e-12)
    # C(inf) = lambda_1 gamma_1 + lambda_0 + gamma_0 = 10 * 2 + 25 + 1 = 46 (the s -> inf limit
    # of the sympy derivation of eq 3, 7 in tests/design); the input is C(inf) / beta = 23
    assert d["noise_to_input_hf_gain"] == pytest.approx(23.0, rel=1e-9)
    assert (tmp_path / "n.png").stat().st_size > 10_000
    assert main([*base, "--noise-sigma", "0.01"]) == 2
    assert "--sample-time" in capsys.readouterr().err


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_h2_norms_against_their_definitions(seed):
    # continuous: ||G||_2^2 = (1/pi) int_0^inf |G(jw)|^2 dw (Parseval), by quadrature; sampled:
    # sum_k g_k^2 of the impulse response g_0 = D, g_k = C A^(k-1) B, iterated here
    from scipy import integrate

    from dobadrc.analysis import LoopGain, NoiseTransfers

    rng = np.random.default_rng(seed)
    n = 4
    Ac = rng.normal(size=(n, n)) - 3.0 * np.eye(n)  # Hurwitz (eigenvalues shifted left)
    assert np.max(np.linalg.eigvals(Ac).real) < 0
    B, C = rng.normal(size=n), rng.normal(size=n)
    G = LoopGain(Ac, B, C, 0.0)
    val, _ = integrate.quad(lambda w: abs(G(w)) ** 2, 0, np.inf, limit=500, epsabs=1e-14)
    assert NoiseTransfers(G, G).h2_input() == pytest.approx(np.sqrt(val / np.pi), rel=1e-7)
    Ad = Ac / (1.1 * np.max(np.abs(np.linalg.eigvals(Ac))))  # Schur stable
    D = 0.3
    Gd = LoopGain(Ad, B, C, D, 0.01)
    energy, v = D * D, B.copy()
    for _ in range(20000):
        energy += float(C @ v) ** 2
        v = Ad @ v
    assert NoiseTransfers(Gd, Gd).h2_input() == pytest.approx(np.sqrt(energy), rel=1e-10)
