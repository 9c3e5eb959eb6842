"""Permanent-magnet DC motor equations (paper eq 26-27), as pure arithmetic functions.

With armature inductance ``L_m`` (eq 26)::

    L_m di/dt = -R_m i - k_m thm' + E          tau_m = k_m i - B_m thm' - J_m thm''

and with ``L_m ~ 0`` (eq 27, the default)::

    tau_m = (k_m / R_m) E - (B_m + k_m^2 / R_m) thm' - J_m thm''

Units: E [V], i [A], thm' [rad/s], tau_m [N m], k_m [N m/A], R_m [Ohm], B_m [N m s],
J_m [kg m^2], L_m [H].  The functions take scalars or broadcastable arrays and use only
arithmetic, so compiled kernels can reuse them.
"""

from __future__ import annotations

__all__ = ["motor_current_rate", "motor_torque_gain", "motor_viscous_coefficient"]


def motor_torque_gain(km, Rm):
    """Torque per volt at standstill, ``k_m / R_m`` [N m/V] (eq 27)."""
    return km / Rm


def motor_viscous_coefficient(km, Rm, Bm):
    """Total viscous coefficient with back-EMF, ``B_m + k_m^2 / R_m`` [N m s] (eq 27)."""
    return Bm + km * km / Rm


def motor_current_rate(i, omega, E, km, Rm, Lm):
    """``di/dt = (E - R_m i - k_m omega) / L_m`` [A/s] (eq 26)."""
    return (E - Rm * i - km * omega) / Lm
