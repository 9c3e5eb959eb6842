"""LTI plants whose entries are expressions of named physical parameters
(:mod:`dobadrc.plants._lti_expr`).

Independent references: the same plant with its numeric matrices through
:meth:`dobadrc.Plant.from_lti` (the run must agree), and the matrices written out by hand at
perturbed parameters (the linearisation must be them).
"""

import numpy as np
import pytest

from dobadrc import Channel, Plant, RestToRest, Scenario, simulate
from dobadrc.config import scenario_from_config
from dobadrc.loop import SolverSettings, build
from dobadrc.loop._stability import plant_linearisation

M, K, C = 0.5, 200.0, 2.0


def _table(A, B=None, **extra):
    return {"kind": "lti", "A": A, "B": B or [[0], ["1/m"]], "C": [[1, 0]],
            "params": {"m": M, "k": K, "c": C}, **extra}  # fmt: skip


def _config(plant):
    ch = {"name": "x", "order": 2, "beta": 1 / M, "wn": 40.0, "zeta": 1.0, "eps": 0.25,
          "reference": {"final": 0.01, "t0": 0.0, "tf": 0.5}}  # fmt: skip
    return {"t_final": 2.0, "plant": plant, "channel": [ch],
            "solver": {"rtol": 1e-10, "atol": 1e-12}}  # fmt: skip


def test_expressions_run_as_the_numeric_realisation():
    sc = scenario_from_config(_config(_table([[0, 1], ["-k/m", "-c/m"]],
                                             states=["x", "v"], inputs=["force"])))  # fmt: skip
    assert sc.plant.param_names == ("m", "k", "c") and sc.plant.compiled
    assert sc.plant.states == ("x", "v") and sc.plant.inputs == ("force",)
    numeric = Plant.from_lti((np.array([[0, 1], [-K / M, -C / M]]), np.array([[0], [1 / M]]),
                              np.array([[1.0, 0.0]]), np.zeros((1, 1))))  # fmt: skip
    ch = Channel(
        output=0,
        input=0,
        order=2,
        scheme="dob_adrc",
        beta=1 / M,
        tuning=(40.0, 1.0, 0.25),
        reference=RestToRest(0.0, 0.01, t0=0.0, tf=0.5),
    )
    ref = simulate(Scenario(numeric, [ch], [], t_final=2.0,
                            solver=SolverSettings(rtol=1e-10, atol=1e-12)))  # fmt: skip
    got = simulate(sc)
    assert got.ISE(0) == pytest.approx(ref.ISE(0), rel=1e-9)
    np.testing.assert_allclose(got.states, ref.states, rtol=0, atol=1e-10)


def test_a_perturbed_parameter_is_the_physical_one():
    sc = scenario_from_config(_config(_table([[0, 1], ["-k/m", "-c/m"]])))
    for m, k in ((0.6, 180.0), (0.45, 230.0)):
        A, B, _ = plant_linearisation(build(sc.replace(params={"m": m, "k": k})))
        np.testing.assert_allclose(A, [[0, 1], [-k / m, -C / m]], rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(B[:, 0], [0, 1 / m], rtol=1e-6)


def test_functions_of_the_parameters():
    sc = scenario_from_config(_config(_table([[0, 1], ["-sqrt(k/m)**2", "-2*0.1*sqrt(k*m)/m"]])))
    A, _, _ = plant_linearisation(build(sc))
    np.testing.assert_allclose(A[1], [-K / M, -0.2 * np.sqrt(K * M) / M], rtol=1e-6)


@pytest.mark.parametrize(
    "A, where, words",
    [
        ([[0, 1], ["__import__('os').getcwd()", "-c/m"]], "plant.A[1][0]", "not allowed"),
        ([[0, 1], ["-q/m", "-c/m"]], "plant.A[1][0]", "'q' is not allowed"),
        ([[0, 1], ["-k/m", "m.real"]], "plant.A[1][1]", "not allowed"),
        ([[0, 1], ["-k/", "-c/m"]], "plant.A[1][0]", "not an expression"),
        ([[0, 1], [True, "-c/m"]], "plant.A[1][0]", "a number or an expression"),
        ([[0, 1, 2], ["-k/m", "-c/m"]], "plant.A", "2 x 2"),
    ],
)
def test_anything_but_arithmetic_is_refused_naming_the_entry(A, where, words):
    with pytest.raises(ValueError) as err:
        scenario_from_config(_config(_table(A)))
    assert where in str(err.value) and words in str(err.value), str(err.value)
