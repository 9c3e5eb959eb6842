"""Config texts shared by several test modules."""

#: a pendulum (built-in plant) with one DOB+ADRC channel, 2 s: a few ms per fast-engine run
PENDULUM = """
t_final = 2.0
[plant]
kind = "pendulum"
[[channel]]
name = "th"
output = 0
input = 0
order = 2
beta = 4.0
wn = 4.0
zeta = 1.0
eps = 0.25
[channel.reference]
kind = "constant"
value = 0.2
"""


#: a quadrotor's altitude (mass m, gravity g): it rests only with a holding thrust m g
QUAD_PY = """
import numpy as np

def f(t, x, u, p):
    return np.array([x[1], u[0] / p[0] - p[1]])

def h(t, x, u, p):
    return np.array([x[0]])
"""

#: the quadrotor as a config (quad.py beside it): DOB+ADRC sampled at 10 ms, thrust limited
#: to [0, 14] N, a rest-to-rest climb of 1 m over 0.5..3.5 s
QUAD_TOML = """
t_final = 10.0
[plant]
kind = "python"
file = "quad.py"
rhs = "f"
output = "h"
x0 = [0.0, 0.0]
[plant.params]
m = 1.3
g = 9.81
[[channel]]
name = "z"
output = 0
input = 0
order = 2
beta = 0.769
wn = 3.0
zeta = 1.0
eps = 0.2
sample_time = 0.01
limit = [0.0, 14.0]
[channel.reference]
kind = "bezier"
initial = 0.0
final = 1.0
t0 = 0.5
tf = 3.5
"""

#: an LTI plant given by its matrices, one continuous DOB+ADRC channel named NAME
LTI_TOML = """
t_final = 1.0
[plant]
kind = "lti"
A = [[0.0, 1.0], [-1.0, -0.5]]
B = [[0.0], [2.0]]
C = [[1.0, 0.0]]
[[channel]]
name = "NAME"
output = 0
input = 0
order = 2
beta = 2.0
wn = 4.0
zeta = 1.0
eps = 0.25
[channel.reference]
kind = "constant"
value = 0.2
"""


#: the paper's tuning flags of a nominal-chain command (n = 2, wn 1, zeta 1, eps 0.2)
CHAIN = ["--order", "2", "--wn", "1", "--zeta", "1", "--eps", "0.2"]
