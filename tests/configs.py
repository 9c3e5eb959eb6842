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
