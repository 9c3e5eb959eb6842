"""A transfer-function plant in a config (``[plant] kind = "tf"``).

Independent reference: the same plant written by hand as a Python-file plant, the ODE
``y''' + 4 y'' + 5 y' + 2 y = 3 u' + 6 u`` in observable form (derived here, not by
python-control), on the same loop: the ISEs agree to the solver's accuracy.  Refusals: an
improper or biproper plant, a delay, a zero polynomial, an unknown key, each with one line.
"""

import pytest

from dobadrc.config import load_config
from dobadrc.simulation import simulate

LOOP = """t_final = 6.0
[solver]
rtol = 1e-10
atol = 1e-12
[[channel]]
output = 0
input = 0
order = 2
scheme = "dob_adrc"
beta = 3.0
wn = 2.0
zeta = 1.0
eps = 0.3
[channel.reference]
kind = "bezier"
initial = 0.0
final = 1.0
t0 = 0.5
tf = 3.0
"""

# observable canonical form of (3 s + 6) / (s^3 + 4 s^2 + 5 s + 2): y = x0,
# x0' = -4 x0 + x1, x1' = -5 x0 + x2 + 3 u, x2' = -2 x0 + 6 u
ODE = """import numpy as np
def f(t, x, u, p):
    return np.array([-4 * x[0] + x[1], -5 * x[0] + x[2] + 3 * u[0], -2 * x[0] + 6 * u[0]])
def h(t, x, u, p):
    return np.array([x[0]])
"""


def _write(tmp_path, name, plant):
    path = tmp_path / name
    path.write_text(LOOP + plant)
    return str(path)


def test_a_transfer_function_plant_is_its_ode(tmp_path):
    tf = _write(tmp_path, "tf.toml", '[plant]\nkind = "tf"\nnum = [3.0, 6.0]\n'
                "den = [1.0, 4.0, 5.0, 2.0]\n")  # fmt: skip
    (tmp_path / "ode.py").write_text(ODE)
    ode = _write(tmp_path, "ode.toml", '[plant]\nkind = "python"\nfile = "ode.py"\n'
                 'rhs = "f"\noutput = "h"\nx0 = [0.0, 0.0, 0.0]\n')  # fmt: skip
    a, b = simulate(load_config(tf)), simulate(load_config(ode))
    assert a.status == b.status == "completed" and a.tracked
    assert a.ISE(0) == pytest.approx(b.ISE(0), rel=1e-7)
    assert a.ISE(0) > 1e-4  # relative degree 2 with a zero: the loop is not exact


@pytest.mark.parametrize(
    ("plant", "message"),
    [
        ("num = [1.0, 0.0]\nden = [1.0, 2.0]", "plant.num: degree 1 must be below den's (1)"),
        ("num = [1.0]\nden = [1.0, 2.0]\ndelay = 0.1", "plant.delay: a transfer function"),
        ("num = [0.0]\nden = [1.0, 2.0]", "plant.num: must have a nonzero coefficient"),
        ("num = [1.0]\nden = [1.0, 2.0]\ngain = 2.0", "gain"),
        ("den = [1.0, 2.0]", "plant.num"),
    ],
)
def test_a_plant_that_cannot_be_is_refused_with_one_line(tmp_path, plant, message):
    path = _write(tmp_path, "bad.toml", f'[plant]\nkind = "tf"\n{plant}\n')
    with pytest.raises(ValueError) as info:
        load_config(path)
    text = str(info.value)
    assert message in text and "\n" not in text, text
