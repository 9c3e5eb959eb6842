"""`dobadrc design` and the baseline options of `bode`/`discrete`: JSON contract with values
checked against independent computations, one-line errors with exit status 2."""

import csv
import json

import control
import numpy as np
import pytest

from dobadrc.cli import main


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_leso_json_contract_and_values(capsys):
    d = _json(capsys, ["design", "--scheme", "leso_adrc", "--order", "1", "--beta", "2",
                       "--wc", "1", "--wo", "4", "--json"])  # fmt: skip
    for k in ("e_to_u_num", "e_to_u_den", "closed_loop_poly", "state_space"):
        assert k in d
    # hand derivation for n = 1: l = (8, 16), k0 = 1; R = s k0 - l2 = s - 16,
    # u/e = (R s - G p_o)/(beta (p_o + R)) = (-(l2 + k0 l1) s - k0 l2)/(2 (s^2 + 9 s))
    np.testing.assert_allclose(d["e_to_u_num"], [-12.0, -8.0])
    np.testing.assert_allclose(d["e_to_u_den"], [1.0, 9.0, 0.0])
    # separation: (s + 1)(s + 4)^2
    np.testing.assert_allclose(d["closed_loop_poly"], np.poly([-1, -4, -4]), rtol=1e-14)
    ss = d["state_space"]
    assert ss["inputs"] == ["e", "u_applied"] and ss["outputs"][0] == "u"
    # the state space with u_applied = u is the printed transfer function (python-control)
    A, B, C, D = (np.array(ss[k]) for k in "ABCD")
    Acl = A + np.outer(B[:, 1], C[0])  # D[0, 1] = 0
    tf = control.ss2tf(Acl, B[:, [0]], C[[0]], D[[0]][:, [0]])
    np.testing.assert_allclose(tf(2j), np.polyval(d["e_to_u_num"], 2j) / np.polyval(
        d["e_to_u_den"], 2j), rtol=1e-12)  # fmt: skip


@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc", "pid"])
def test_paper_schemes_json_close_the_loop_as_stated(capsys, scheme):
    d = _json(capsys, ["design", "--scheme", scheme, "--order", "2", "--beta", "3",
                       "--wn", "1", "--zeta", "1", "--eps", "0.5", "--json"])  # fmt: skip
    # the nominal loop e'' = beta u: s^2 den - beta num is the printed closed-loop polynomial
    cl = np.polysub(np.polymul([1, 0, 0], d["e_to_u_den"]), 3.0 * np.array(d["e_to_u_num"]))
    np.testing.assert_allclose(cl, d["closed_loop_poly"], rtol=1e-12, atol=1e-12)
    p_o, p_c = [1, 4, 4], [1, 2, 1]  # eq 16-17: q(s; 2), q(s; 1)
    want = np.polymul(p_o, p_c) if scheme != "dob_adrc" else np.polymul(p_o, np.polymul(p_o, p_c))
    np.testing.assert_allclose(d["closed_loop_poly"], want, rtol=1e-12)
    assert d["closed_loop_stable"] is True


def test_readable_summary(capsys):
    assert main(["design", "--scheme", "pid", "--order", "2", "--beta", "2", "--kp", "1",
                 "--ki", "0.5", "--kd", "0.2", "--tf", "0.1"]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert "H(s) = (-3 s^2 - 10.5 s - 5) / (s^2 + 10 s)" in out
    assert "UNSTABLE" in out  # s^4 + 10 s^3 + 6 s^2 + 21 s + 10 has a right-half-plane pair


@pytest.mark.parametrize(
    "args, msg",
    [
        (["--scheme", "leso_adrc", "--order", "2", "--beta", "1"], "needs a tuning"),
        (["--scheme", "leso_adrc", "--order", "2", "--beta", "1", "--wc", "1"], "go together"),
        (["--scheme", "leso_adrc", "--order", "2", "--beta", "1", "--wc", "1", "--wo", "0"],
         "wo must be > 0"),
        (["--scheme", "leso_adrc", "--order", "0", "--beta", "1", "--wc", "1", "--wo", "2"],
         "order must be an integer >= 1"),
        (["--scheme", "mpc", "--order", "2", "--beta", "1"], "invalid choice"),
        (["--scheme", "roeso_adrc", "--order", "2", "--beta", "1", "--kp", "1"], "pid only"),
        (["--scheme", "pid", "--order", "3", "--beta", "1", "--wc", "1", "--wo", "2"],
         "n = 1 or 2 only"),
        (["--scheme", "dob_adrc", "--order", "2", "--beta", "0", "--wc", "1", "--wo", "2"],
         "beta must be nonzero"),
    ],
)  # fmt: skip
def test_bad_inputs_one_line_exit_2(capsys, args, msg):
    assert main(["design", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert msg in err and len(err.splitlines()) == 1


def test_bode_leso_column(tmp_path):
    path = tmp_path / "b.csv"
    assert main(["bode", "--order", "2", "--wn", "1", "--zeta", "1", "--eps", "0.2",
                 "--scheme", "leso_adrc", "--wc", "1", "--wo", "5", "--omega", "0.1,1,10",
                 "--csv", str(path)]) == 0  # fmt: skip
    rows = list(csv.DictReader(path.open()))
    assert list(rows[0])[-1] == "e_xi_leso_dB"
    # independent: e/xi of the LESO loop on e'' = u + xi from python-control's interconnection
    s = control.tf("s")
    l1, l2, l3 = 15.0, 75.0, 125.0  # (s + 5)^3
    k0, k1 = 1.0, 2.0  # (s + 1)^2
    # Laplace: xhat = (sI - A + l c)^-1 (l e + b u); u = -(k0 x1 + k1 x2 + x3) (beta = 1)
    A = np.array([[-l1, 1, 0], [-l2, 0, 1], [-l3, 0, 0]])
    Be, Bu = np.array([l1, l2, l3]), np.array([0.0, 1.0, 0.0])
    K = -np.array([[k0, k1, 1.0]])
    H = control.ss2tf(control.ss(A + np.outer(Bu, K), Be[:, None], K, [[0.0]]))  # u_app = u
    exi = 1 / (s**2 - H)
    for r in rows:
        w = float(r["omega_rad_s"])
        ref = 20 * np.log10(abs(exi(1j * w)))
        assert float(r["e_xi_leso_dB"]) == pytest.approx(ref, abs=1e-8)


def test_discrete_accepts_the_baselines(capsys):
    d = _json(capsys, ["discrete", "--order", "2", "--wn", "4", "--zeta", "1", "--eps", "0.1",
                       "--scheme", "pid", "--discretization", "tustin", "--max-stable-ts",
                       "--json"])  # fmt: skip
    r = _json(capsys, ["discrete", "--order", "2", "--wn", "4", "--zeta", "1", "--eps", "0.1",
                       "--scheme", "roeso_adrc", "--discretization", "tustin",
                       "--max-stable-ts", "--json"])  # fmt: skip
    # Tustin maps equal transfer functions to equal ones: PID on p_o p_c = ROESO-ADRC (eq 10)
    assert d["max_stable_sample_time"] == pytest.approx(r["max_stable_sample_time"], rel=1e-5)


def test_version_matches_the_package_metadata(capsys):
    from importlib.metadata import version

    import dobadrc

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"dobadrc {dobadrc.__version__}"
    assert dobadrc.__version__ == version("dobadrc")
