"""A design object described as plain numbers: its classical form, its closed loop on the
nominal chain and its realisation (what ``dobadrc design`` prints)."""

from __future__ import annotations

import numpy as np

__all__ = ["describe", "format_description"]


def _tuning_dict(controller) -> dict:
    t = getattr(controller, "tuning", None)
    if t is not None:
        return {"p_o": t.p_o.tolist(), "p_c": t.p_c.tolist()}
    return {k: getattr(controller, k) for k in ("kp", "ki", "kd", "tf", "anti_windup")}  # PID


def describe(controller) -> dict:
    """Numbers of a design, highest powers first, denominators monic.

    Keys: ``scheme``, ``order``, ``beta``, ``tuning``, ``e_to_u_num``/``e_to_u_den``
    (``u = H(s) e`` with ``u_applied = u``, the sign the loop applies), ``closed_loop_poly``
    and ``closed_loop_poles`` (nominal chain ``e^(n) = beta u + xi``, same beta), and
    ``state_space`` (``A``, ``B``, ``C``, ``D``, ``inputs`` = ``(e, u_applied)``, ``outputs``,
    ``states``).
    """
    h = controller.e_to_u()
    cl = np.asarray(controller.closed_loop_polynomial(), dtype=float)
    poles = np.roots(cl)
    sys = controller.system()
    return {
        "scheme": controller.scheme,
        "order": controller.n,
        "beta": controller.beta,
        "tuning": _tuning_dict(controller),
        "e_to_u_num": h.num.tolist(),
        "e_to_u_den": h.den.tolist(),
        "closed_loop_poly": (cl / cl[0]).tolist(),
        "closed_loop_poles": {"real": poles.real.tolist(), "imag": poles.imag.tolist()},
        "closed_loop_stable": bool(np.all(poles.real < 0.0)),
        "state_space": {
            "A": sys.A.tolist(),
            "B": sys.B.tolist(),
            "C": sys.C.tolist(),
            "D": sys.D.tolist(),
            "inputs": list(sys.inputs),
            "outputs": list(sys.outputs),
            "states": list(sys.states),
        },
    }


def _poly_text(c) -> str:
    """``[1, 14, 73, 0]`` as ``s^3 + 14 s^2 + 73 s``."""
    n = len(c) - 1
    parts = []
    for k, v in enumerate(c):
        if v == 0.0:
            continue
        p = n - k
        mono = "" if p == 0 else ("s" if p == 1 else f"s^{p}")
        coef = "" if (abs(v) == 1.0 and mono) else f"{abs(v):.6g}"
        parts.append(("- " if v < 0 else "+ ") + f"{coef} {mono}".strip())
    text = " ".join(parts)
    if not text:
        return "0"
    return text[2:] if text.startswith("+") else "-" + text[2:]


def format_description(d: dict) -> str:
    """A readable summary of :func:`describe`'s dictionary."""
    poles = np.array(d["closed_loop_poles"]["real"]) + 1j * np.array(d["closed_loop_poles"]["imag"])
    ss = d["state_space"]
    lines = [
        f"{d['scheme']}, order n = {d['order']}, beta = {d['beta']:g}",
        "tuning: " + ", ".join(f"{k} = {v}" for k, v in d["tuning"].items()),
        "controller (u_applied = u):  u = H(s) e,",
        f"  H(s) = ({_poly_text(d['e_to_u_num'])}) / ({_poly_text(d['e_to_u_den'])})",
        "closed loop on the nominal chain e^(n) = beta u + xi:",
        f"  {_poly_text(d['closed_loop_poly'])}",
        "  poles: " + ", ".join(f"{p:.4g}" for p in poles),
        "  " + ("stable" if d["closed_loop_stable"] else "UNSTABLE: a pole has real part >= 0"),
        f"state space: {len(ss['states'])} states ({', '.join(ss['states'])}), "
        f"inputs ({', '.join(ss['inputs'])}), outputs ({', '.join(ss['outputs'])})",
    ]
    return "\n".join(lines)
