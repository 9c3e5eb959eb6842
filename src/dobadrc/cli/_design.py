"""``dobadrc design``: one controller's classical form, closed loop and realisation."""

from __future__ import annotations

from .._json import json_safe
from .._vocabulary import SCHEMES
from ._common import UsageError, add_paper_tuning

__all__ = ["add_controller_flags", "add_design", "controller_from_args"]

SCHEME_CHOICES = SCHEMES


def add_design(sub):
    """Register the ``design`` command on the sub-parsers ``sub``."""
    p = sub.add_parser(
        "design",
        help="a controller's classical form, closed loop and state space",
        description="Design one controller and print its transfer function e -> u (the sign "
        "the loop applies, u_applied = u), its closed-loop polynomial on the nominal chain "
        "e^(n) = beta u + xi, and its state space (inputs e, u_applied). Tune with the "
        "paper's --wn/--zeta/--eps, Gao's --wc/--wo, or (pid) --kp/--ki/--kd/--tf.",
    )
    add_controller_flags(p, required=True)
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.set_defaults(func=_run_design)


def add_controller_flags(p, required: bool) -> None:
    """``--scheme``, ``--order``, ``--beta`` and the three tunings (the paper's, Gao's, PID
    gains) that :func:`controller_from_args` reads."""
    p.add_argument("--scheme", choices=SCHEME_CHOICES, required=required)
    p.add_argument("--order", type=int, required=required, help="plant order n >= 1")
    p.add_argument(
        "--beta", type=float, required=required, help="input gain of e^(n) = beta u + xi"
    )
    add_paper_tuning(p, required=False)
    p.add_argument("--wc", type=float, help="controller bandwidth [rad/s] (Gao): poles at -wc")
    p.add_argument("--wo", type=float, help="observer bandwidth [rad/s] (Gao): poles at -wo")
    for k, h in (("kp", "proportional"), ("ki", "integral"), ("kd", "derivative")):
        p.add_argument(f"--{k}", type=float, help=f"pid: {h} gain (direct tuning)")
    p.add_argument("--tf", type=float, help="pid: derivative filter time constant [s]")
    p.add_argument("--extension", type=int, default=2, metavar="M",
                   help="gpi_adrc: the GPI observer's extension degree, xi^(M) = 0 "
                   "(default 2: ramps)")  # fmt: skip


def controller_from_args(args, scheme: str | None = None):
    """The controller the tuning flags describe (one line and exit 2 when they do not)."""
    from ..design import PID, design_from_bandwidths, design_from_paper

    scheme = scheme or args.scheme
    paper = [args.wn, args.zeta, args.eps]
    gao = [args.wc, args.wo]
    direct = [getattr(args, k, None) for k in ("kp", "ki", "kd", "tf")]
    has_paper = any(v is not None for v in paper)
    has_gao = any(v is not None for v in gao)
    has_direct = any(v is not None for v in direct)
    if has_direct and scheme != "pid":
        raise UsageError("--kp/--ki/--kd/--tf tune a pid only")
    if has_paper + has_gao + has_direct > 1:
        raise UsageError("give one tuning: --wn/--zeta/--eps, --wc/--wo, or --kp/--ki/--kd/--tf")
    if has_direct:
        kp, ki, kd, tf = (0.0 if v is None else v for v in direct)
        return PID(args.order, args.beta, kp, ki, kd, tf)
    m = getattr(args, "extension", 2)
    if scheme == "gpi_adrc" and not (isinstance(m, int) and m >= 1):
        raise UsageError(f"--extension must be an integer >= 1 (got {m!r})")
    if has_gao:
        if None in gao:
            raise UsageError("--wc and --wo go together")
        if scheme == "gpi_adrc":
            return _gpi(args, "from_bandwidths", args.order, m, args.wc, args.wo)
        return design_from_bandwidths(scheme, args.order, args.beta, wc=args.wc, wo=args.wo)
    if not has_paper:
        extra = ", --kp/--ki/--kd/--tf" if scheme == "pid" else ""
        raise UsageError(f"{scheme} needs a tuning: --wc and --wo, or --wn, --zeta, --eps{extra}")
    if None in paper:
        raise UsageError("--wn, --zeta and --eps go together")
    wn, zeta, eps = paper
    if scheme == "gpi_adrc":
        return _gpi(args, "from_paper", args.order, m, wn, zeta, eps, args.eps_on)
    return design_from_paper(scheme, args.order, args.beta, wn=wn, zeta=zeta, eps=eps,
                             eps_on=args.eps_on)  # fmt: skip


def _gpi(args, how, *tuning):
    """A GPI-observer ADRC of the flags' extension degree (a refused tuning: one line)."""
    from ..design import GPIADRC, GPITuning

    try:
        return GPIADRC(args.order, args.beta, getattr(GPITuning, how)(*tuning))
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _run_design(args):
    import json

    from ..design._describe import describe, format_description

    d = describe(controller_from_args(args))
    if args.json:
        print(json.dumps(json_safe(d), indent=2))
    else:
        print(format_description(d))
    return 0
