"""Direct discrete design (poles mapped as ``z = exp(s Ts)``) and the discretisation of any
design object as a whole.

:func:`direct_design` redesigns ROESO-ADRC, DOB+ADRC and LESO-ADRC in the z-domain on the
exactly (ZOH) discretised extended chain ``x = (e, e', ..., e^(n-1), xi)``, ``xi`` constant over
a sample and entering like ``beta u``; observers are in current form (``D`` feeds ``e_k``
through).  :func:`discretize_controller` picks it for ``method="direct"`` and
:func:`~dobadrc.design.discrete.discretize` otherwise.
"""

from __future__ import annotations

import math

import numpy as np

from ..._vocabulary import DIRECT_SCHEMES
from .._dob import compose_dob_adrc
from .._linear import LinearSystem
from ._controller import DISCRETIZATIONS, DiscreteSystem, _check_ts, chain_zoh, discretize

__all__ = ["direct_design", "discretize_controller"]


def _mapped_roots(p: np.ndarray, Ts: float) -> np.ndarray:
    """``exp(s_i Ts)`` for the roots ``s_i`` of ``p`` (the pole map of the direct design)."""
    return np.exp(np.roots(p) * Ts)


def _ackermann(A: np.ndarray, b: np.ndarray, roots: np.ndarray) -> np.ndarray:
    """Row gain ``k`` with ``eig(A - b k) = roots`` (single input, Ackermann's formula).

    ``p(A)`` is formed as the product ``prod (A - z_i I)``, accurate when the roots cluster
    near 1 (small sample times).
    """
    n = A.shape[0]
    ctrb = np.column_stack([np.linalg.matrix_power(A, i) @ b for i in range(n)])
    pA = np.eye(n, dtype=complex)
    for z in roots:
        pA = pA @ (A - z * np.eye(n))
    en = np.zeros(n)
    en[-1] = 1.0
    return np.linalg.solve(ctrb.T, en) @ pA.real


def _discrete_roeso(n: int, beta: float, p_o: np.ndarray, p_c: np.ndarray, Ts: float):
    """Reduced-order observer and state feedback for the ZOH extended chain.

    Extended model (xi constant over a sample, entering like beta u)::

        x = (e_1, w),  w = (e_2 .. e_n, xi),  x_{k+1} = Ad x_k + bd (beta u_k)

    Partition ``x_1 = e_1`` (measured).  With ``eta = w^ - l e_1`` the current-form observer
    is ``eta_{k+1} = F eta_k + g_e e_k + g_u (beta u_k)``, ``w^_k = eta_k + l e_k``; its error
    obeys ``w~_{k+1} = (A22 - l A12) w~_k`` with poles ``exp(s_i Ts)``, ``p_o(s_i) = 0``.  The
    gains are computed in the scaled coordinates ``x_i Ts^i`` (where the chain no longer
    depends on Ts) and mapped back, which keeps small sample times well conditioned.
    """
    fact = math.factorial
    At = np.array(
        [[1.0 / fact(j - i) if j >= i else 0.0 for j in range(n + 1)] for i in range(n + 1)]
    )  # scaled extended chain
    bt = np.array([1.0 / fact(n - i) for i in range(n)] + [0.0])
    # observer in scaled coordinates, then l_i = Ts^-(i) l~_i (w_i = Ts^-i w~_i, i = 1..n)
    lt = _ackermann(At[1:, 1:].T, At[0, 1:], _mapped_roots(p_o, Ts))
    tw = Ts ** -np.arange(1.0, n + 1)
    ell = tw * lt
    # state feedback on (e_1..e_n): v~ = Ts^n beta u = -k~ x~  =>  k_i = k~_i Ts^(i - n)
    kt = _ackermann(At[:n, :n], bt[:n], _mapped_roots(p_c, Ts))
    k = kt * Ts ** (np.arange(n) - n)
    Ad, _ = chain_zoh(n + 1, Ts)
    bd = np.append(Ad[:n, n], 0.0)  # beta u enters like xi (ZOH of the same integrator)
    a11, A12 = Ad[0, 0], Ad[0, 1:]
    a21, A22 = Ad[1:, 0], Ad[1:, 1:]
    b1, B2 = bd[0], bd[1:]
    F = A22 - np.outer(ell, A12)
    g_e = F @ ell + a21 - ell * a11
    g_u = B2 - ell * b1
    return F, g_e, g_u, ell, k


def direct_design(
    scheme: str, n: int, beta: float, *, tuning, Ts: float, inner_observer_input: str = "v"
) -> DiscreteSystem:
    """A discrete-time ROESO-ADRC, DOB+ADRC or LESO-ADRC designed in the z-domain.

    Plant: the exactly (ZOH) discretised chain ``e^(n) = beta u + xi``.  Observer poles are
    ``exp(s Ts)`` at the roots of ``p_o``, and the state feedback on ``(e_1, ..., e_n)`` places
    ``exp(s Ts)`` at the roots of ``p_c`` (Ackermann); the disturbance estimate is cancelled
    (``beta u = -K x^ - z``, exact for a disturbance constant over the sample).  On the
    nominal discretised chain the closed-loop poles are exactly those points (ROESO-ADRC) and,
    for DOB+ADRC, those of ``p_o`` twice more.  LESO-ADRC (:func:`_direct_leso`): a
    full-order current observer with poles ``exp(s Ts)`` at the roots of its degree-(n+1)
    ``p_o``, the same state feedback; closed-loop poles are those of ``p_o`` and ``p_c``.

    Parameters
    ----------
    scheme : {"roeso_adrc", "dob_adrc", "leso_adrc"}
    n : int
    beta : float
    tuning : Tuning or LESOTuning
    Ts : float
        Sample time [s].
    inner_observer_input : {"v", "u"}
        DOB+ADRC only, as in :class:`~dobadrc.design.DOBADRC`.

    Returns
    -------
    DiscreteSystem
        Inputs ``(e, u_applied)``; outputs ``u`` and the estimates (as in continuous time).
    """
    from .._leso import _check_leso_tuning
    from .._roeso import check_tuning

    Ts = _check_ts(Ts)
    if scheme not in DIRECT_SCHEMES:
        raise ValueError(
            f"direct design exists for {', '.join(DIRECT_SCHEMES)} (got {scheme!r}); "
            "discretise a pid with zoh, tustin or euler"
        )
    if scheme == "leso_adrc":
        _check_leso_tuning(tuning, n)
        return _direct_leso(n, beta, tuning.p_o, tuning.p_c, Ts)
    check_tuning(tuning, n)
    F, g_e, g_u, ell, k = _discrete_roeso(n, beta, tuning.p_o, tuning.p_c, Ts)
    # observer as a system with inputs (e, u_applied): eta' = F eta + g_e e + g_u beta u
    Bo = np.column_stack([g_e, g_u * beta])
    Co = np.eye(n)  # w^ = eta + ell e
    Do = np.column_stack([ell, np.zeros(n)])
    # state feedback on x = (e_1, e_2^, ..., e_n^): beta u = -k . x - z
    kw = np.append(k[1:], 1.0)  # weights of (e2^..en^, z)
    cu = -kw @ Co / beta
    du = (np.array([-k[0], 0.0]) - kw @ Do) / beta
    est = tuple(f"e{i}_hat" for i in range(2, n + 1)) + ("z",)
    roeso = DiscreteSystem(
        F,
        Bo,
        np.vstack([cu, Co]),
        np.vstack([du, Do]),
        Ts,
        ("e", "u_applied"),
        ("u",) + est,
        name="roeso_adrc_direct",
    )
    if scheme == "roeso_adrc":
        return roeso
    lin = compose_dob_adrc(
        LinearSystem(F, Bo, Co[-1:], Do[-1:], ("e", "u_applied"), ("z",)),
        LinearSystem(roeso.Phi, roeso.Gamma, roeso.C, roeso.D, roeso.inputs, roeso.outputs),
        beta,
        wiring=inner_observer_input,
    )
    return DiscreteSystem(
        lin.A, lin.B, lin.C, lin.D, Ts, lin.inputs, lin.outputs, name="dob_adrc_direct"
    )


def _direct_leso(n: int, beta: float, p_o: np.ndarray, p_c: np.ndarray, Ts: float):
    """Full-order current-form LESO and state feedback on the ZOH extended chain.

    Prediction ``xb_{k+1} = Ad x^_k + bd beta u_k``, correction ``x^_k = xb_k + l (e_k - xb_1,k)``;
    the error obeys ``x~_{k+1} = Ad (I - l c) x~_k``, whose poles ``exp(s_i Ts)`` are placed
    through ``m = Ad l`` (Ackermann on ``(Ad^T, c^T)``).  As in :func:`_discrete_roeso`, gains
    are computed in the Ts-free coordinates ``x_i Ts^i`` and mapped back.
    """
    At, _ = chain_zoh(n + 1, 1.0)
    bt = np.append(At[:n, n], 0.0)
    c = np.zeros(n + 1)
    c[0] = 1.0
    mt = _ackermann(At.T, c, _mapped_roots(p_o, Ts))
    lt = np.linalg.solve(At, mt)
    kt = _ackermann(At[:n, :n], bt[:n], _mapped_roots(p_c, Ts))
    scale = Ts ** -np.arange(n + 1.0)  # x_i = Ts^-i x~_i
    ell = scale * lt
    kbar = np.append(kt * Ts ** (np.arange(n) - n), 1.0)  # beta u = -kbar . x^
    Ad, _ = chain_zoh(n + 1, Ts)
    bd = np.append(Ad[:n, n], 0.0)
    ImLc = np.eye(n + 1) - np.outer(ell, c)
    Phi = Ad @ ImLc
    Gamma = np.column_stack([Ad @ ell, bd * beta])
    C = np.vstack([-kbar @ ImLc / beta, ImLc])
    D = np.vstack([[-kbar @ ell / beta, 0.0], np.column_stack([ell, np.zeros(n + 1)])])
    est = tuple(f"e{i}_hat" for i in range(1, n + 1)) + ("z",)
    return DiscreteSystem(
        Phi, Gamma, C, D, Ts, ("e", "u_applied"), ("u",) + est, name="leso_adrc_direct"
    )


def discretize_controller(
    controller, Ts: float, method: str = "zoh", *, prewarp: float | None = None
) -> DiscreteSystem:
    """Discretise a design object as a whole (DOB+ADRC: DO and inner ADRC together).

    ``method="direct"`` redesigns it in the z-domain (:func:`direct_design`).
    """
    if method not in DISCRETIZATIONS:
        raise ValueError(
            f"discretization must be one of {', '.join(DISCRETIZATIONS)} (got {method!r})"
        )
    if method == "direct":
        if getattr(controller, "tuning", None) is None:
            raise ValueError(
                f"the direct z-domain design exists for the observer-based schemes only "
                f"({controller.scheme} has none): use zoh, tustin or euler"
            )
        return direct_design(
            controller.scheme,
            controller.n,
            controller.beta,
            tuning=controller.tuning,
            Ts=Ts,
            inner_observer_input=getattr(controller, "inner_observer_input", "v"),
        )
    return discretize(controller.system(), Ts, method, prewarp=prewarp)
