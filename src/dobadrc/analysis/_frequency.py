"""Frequency responses of the paper's sensitivity functions (section II, Fig. 2).

:func:`disturbance_sensitivities` returns a :class:`FrequencyResponse` (a data object in the
style of python-control's ``frequency_response``) whose ``.plot()`` draws Bode magnitudes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design import DOBADRC, ROESOADRC, Tuning, tuning_from_paper

__all__ = [
    "FrequencyResponse",
    "SENSITIVITY_LABELS",
    "disturbance_sensitivities",
    "evaluate_checked",
    "fig2",
    "frequency_grid",
]

#: Channel names of :func:`disturbance_sensitivities` with their paper equation and label.
SENSITIVITY_LABELS = {
    "L": ("eq 12", "L(s) = z/xi"),
    "one_minus_L": ("eq 6", "1 - L(s)"),
    "L_one_minus_L": ("eq 14", "L(1 - L): DOB+ADRC inner estimate"),
    "one_minus_L_squared": ("eq 15", "(1 - L)^2: DOB+ADRC residual"),
    "e_xi_roeso": ("eq 8", "e/xi, ROESO-ADRC"),
    "e_xi_dobadrc": ("eq 8, 15", "e/xi, DOB+ADRC"),
}


#: the most frequencies a grid may hold
MAX_POINTS = 1_000_000


def frequency_grid(wmin: float = 1e-2, wmax: float = 1e3, points: int = 400) -> np.ndarray:
    """Log-spaced frequencies in rad/s; raises ``ValueError`` on a bad range."""
    if not (np.isfinite(wmin) and np.isfinite(wmax)) or wmin <= 0 or wmax <= wmin:
        raise ValueError(f"need 0 < wmin < wmax (got wmin={wmin!r}, wmax={wmax!r})")
    if int(points) != points or points < 2:
        raise ValueError(f"points must be an integer >= 2 (got {points!r})")
    if points > MAX_POINTS:
        raise ValueError(f"points = {points} exceeds {MAX_POINTS:,} frequencies (a table of "
                         f"about {points * 9 * 24 / 2**20:.0f} MiB); use fewer")  # fmt: skip
    return np.logspace(np.log10(wmin), np.log10(wmax), int(points))


@dataclass
class FrequencyResponse:
    """Complex responses of several named channels on one frequency grid.

    Attributes
    ----------
    omega : numpy.ndarray
        Frequencies in rad/s.
    responses : dict of str to numpy.ndarray
        Complex values of each channel at ``1j * omega``.
    title : str
        Used by :meth:`plot`.
    """

    omega: np.ndarray
    responses: dict
    title: str = ""

    @property
    def names(self) -> list[str]:
        """Channel names, in order."""
        return list(self.responses)

    def magnitude_db(self, name: str) -> np.ndarray:
        """``20 log10 |H(j w)|`` in dB (``-inf`` where the response is exactly 0)."""
        with np.errstate(divide="ignore"):
            return 20.0 * np.log10(np.abs(self.responses[name]))

    def phase_deg(self, name: str) -> np.ndarray:
        """Unwrapped phase in degrees."""
        return np.degrees(np.unwrap(np.angle(self.responses[name])))

    def plot(self, ax=None, names=None, phase: bool = False, *, labels=None):
        """Bode magnitude (and optionally phase) of the chosen channels.

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib.pyplot as plt

        names = names or self.names
        if ax is None:
            fig, axes = plt.subplots(
                2 if phase else 1, 1, sharex=True, figsize=(7, 5 if phase else 4)
            )
            axes = np.atleast_1d(axes)
        else:
            axes = np.atleast_1d(ax)
            fig = axes[0].figure
        for name in names:
            label = (labels or {}).get(name, SENSITIVITY_LABELS.get(name, ("", name))[1])
            axes[0].semilogx(self.omega, self.magnitude_db(name), label=label)
            if phase and len(axes) > 1:
                axes[1].semilogx(self.omega, self.phase_deg(name))
        axes[0].set_ylabel("magnitude [dB]")
        axes[-1].set_xlabel("frequency [rad/s]")
        axes[0].grid(True, which="both", alpha=0.3)
        axes[0].legend(fontsize=8)
        if self.title:
            axes[0].set_title(self.title)
        if ax is None:
            fig.tight_layout()  # keeps the x label inside the saved figure
        return fig


def disturbance_sensitivities(
    n: int, tuning: Tuning, omega, *, beta: float = 1.0, title: str = ""
) -> FrequencyResponse:
    """The six sensitivity functions of SPEC section 1 / Fig. 2 on one grid.

    Channels (see :data:`SENSITIVITY_LABELS`): ``L``, ``one_minus_L``, ``L_one_minus_L``,
    ``one_minus_L_squared``, ``e_xi_roeso``, ``e_xi_dobadrc``.  None depends on ``beta``.

    Parameters
    ----------
    n : int
        Plant order.
    tuning : Tuning
        Observer and controller polynomials.
    omega : array_like
        Frequencies in rad/s.
    beta : float
        Input gain (any nonzero value gives the same responses).
    title : str
        Plot title.
    """
    roeso = ROESOADRC(n, beta, tuning)
    dob = DOBADRC(n, beta, tuning)
    functions = {
        "L": dob.L(),
        "one_minus_L": dob.one_minus_L(),
        "L_one_minus_L": dob.zeta_hat_xi(),
        "one_minus_L_squared": dob.residual_xi(),
        "e_xi_roeso": roeso.e_xi(),
        "e_xi_dobadrc": dob.e_xi(),
    }
    return FrequencyResponse(omega, evaluate_checked(functions, omega), title)


#: the largest relative rounding error accepted in a frequency response (Horner's bound)
MAX_RELATIVE_ERROR = 1e-6


def evaluate_checked(functions: dict, omega) -> dict:
    """Each rational function of ``functions`` at ``1j * omega``, or ``ValueError`` naming the
    first channel and frequency where rounding (the polynomials' coefficients cancel, or a
    value leaves double precision) could exceed :data:`MAX_RELATIVE_ERROR`."""
    omega = np.asarray(omega, dtype=float)
    s = 1j * omega
    out = {}
    for name, h in functions.items():
        with np.errstate(all="ignore"):
            val = h(s)
        bad = ~np.isfinite(val) | (val == 0) | (h.error_bound(s) > MAX_RELATIVE_ERROR)
        if np.any(bad):
            w = omega[np.argmax(bad)]
            raise ValueError(
                f"{name} cannot be evaluated in double precision at {w:.3g} rad/s (degree "
                f"{h.den.size - 1}, rounding error bound above {MAX_RELATIVE_ERROR:g} or a value "
                "out of range); use a lower order or a narrower frequency range"
            )
        out[name] = val
    return out


def fig2(
    eps_values=(0.1, 0.2, 0.5),
    n: int = 4,
    wn: float = 1.0,
    *,
    zeta: float = 1.0,
    eps_on: str = "observer",
    omega=None,
):
    """The paper's Fig. 2: Bode magnitudes of the sensitivities for several ``eps``.

    Returns
    -------
    matplotlib.figure.Figure
        Three panels: estimates (L, L(1-L)), estimation errors (1-L, (1-L)^2), and ``e/xi``
        for both schemes; one line style per ``eps``.
    """
    import matplotlib.pyplot as plt

    omega = frequency_grid(1e-2, 1e3, 500) if omega is None else np.asarray(omega, float)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5), sharex=True)
    panels = [
        ("disturbance estimate", ["L", "L_one_minus_L"]),
        ("estimation error", ["one_minus_L", "one_minus_L_squared"]),
        ("tracking error e/xi", ["e_xi_roeso", "e_xi_dobadrc"]),
    ]
    styles = ["-", "--", ":", "-."]
    colors = ["tab:blue", "tab:red"]
    for k, eps in enumerate(eps_values):
        fr = disturbance_sensitivities(
            n, tuning_from_paper(n, wn, zeta, eps=eps, eps_on=eps_on), omega
        )
        for ax, (title, names) in zip(axes, panels, strict=True):
            for c, name in zip(colors, names, strict=True):
                ax.semilogx(
                    omega,
                    fr.magnitude_db(name),
                    styles[k % 4],
                    color=c,
                    label=f"{SENSITIVITY_LABELS[name][1]}, eps={eps:g}",
                )
            ax.set_title(title)
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xlabel("frequency [rad/s]")
        ax.set_ylabel("magnitude [dB]")
        ax.legend(fontsize=8)
        ax.set_ylim(bottom=max(ax.get_ylim()[0], -250))
    fig.suptitle(f"Fig. 2: sensitivities, n={n}, wn={wn:g}, zeta={zeta:g}, eps on {eps_on}")
    fig.tight_layout()
    return fig
