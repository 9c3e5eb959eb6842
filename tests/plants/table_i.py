"""The paper's Table I typed out by hand (``shared/seed``, "TABLE I: Simulation parameters").

The model tests take their expected values from here, not from :class:`CraneParams`, so that a
changed default parameter fails them (issue 19).  Units converted to SI by hand:
Lmi = 0.658 mH -> 6.58e-4 H; every other entry is SI as printed.  Both motors share the
printed motor values."""

from types import SimpleNamespace

#: the paper's Table I, as printed (left and right column), SI units
TABLE_I = {
    "M": 400.0,  # [Kg]
    "m1": 100.0,  # [Kg]
    "m2": 50.0,  # [Kg]
    "lc1": 0.75,  # [m]
    "L1": 2.0,  # [m]
    "lc2": 0.75,  # [m]
    "k": 800.0,  # [N m / rad]
    "I1": 0.5,  # [Kg m^2]
    "rt": 0.25,  # [m]
    "L2": 1.5,  # [m]
    "g": 9.85,  # [m / s^2]
    "I2": 0.3,  # [Kg m^2]
}
MOTOR = {"Lm": 0.658e-3, "km": 3.61, "Bm": 0.1, "Jm": 0.01, "Rm": 1.76}  # Lmi .. Rmi

#: Table I as attributes, motors numbered (``T.km1``, ``T.Rm2``, ...)
T = SimpleNamespace(**TABLE_I, **{f"{k}{i}": v for k, v in MOTOR.items() for i in (1, 2)})
