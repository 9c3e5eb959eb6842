"""``dobadrc crane info|plot``: facts and a drawing of the paper's crane."""

from __future__ import annotations

from ..plants.crane import crane_info
from ._common import Parser, save_figure

__all__ = ["add_crane"]


def add_crane(sub):
    """Register the ``crane`` command on the sub-parsers ``sub``."""
    p = sub.add_parser("crane", help="the flexible moving crane: model facts and drawing")
    csub = p.add_subparsers(dest="crane_command", parser_class=Parser, required=True)
    info = csub.add_parser("info", help="linearisation, flat outputs, gains, final pose")
    info.add_argument(
        "--target",
        nargs=2,
        type=float,
        metavar=("X", "Y"),
        default=(2.5, 2.5),
        help="end-effector target [m] (default 2.5 2.5)",
    )
    info.add_argument("--json", action="store_true", help="print JSON instead of a summary")
    info.set_defaults(func=_run_crane_info)
    plot = csub.add_parser("plot", help="draw the crane at the initial and final poses")
    plot.add_argument("--out", required=True, help="PNG file to write")
    plot.add_argument("--target", nargs=2, type=float, metavar=("X", "Y"), default=(2.5, 2.5))
    plot.set_defaults(func=_run_crane_plot)


def _fmt_vec(v) -> str:
    return ", ".join(f"{x:.6g}" for x in v)


def _run_crane_info(args):
    import json

    info = crane_info(args.target)
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    print("Flexible moving crane (Table I), q = (x [m], th1 [rad], th2 [rad]) from upright")
    print("M(0) [kg, kg m, kg m^2]:")
    for row in info["M0"]:
        print("   ", _fmt_vec(row))
    print("K = Hessian of V at 0 [N/m, N m/rad]:")
    for row in info["K"]:
        print("   ", _fmt_vec(row))
    print(
        f"flat outputs (eq 24): y1 = [{_fmt_vec(info['y1_row'])}] . q,  "
        f"y2 = [{_fmt_vec(info['y2_row'])}] . q"
    )
    print(f"beta22 = {info['beta22']:.6g}  (fourth derivative of y2 = beta22 tau + xi2)")
    print(
        f"beta11* = {info['beta11_star']:.6g} per V (E2),  "
        f"beta22* = {info['beta22_star']:.6g} per V (E1)"
    )
    print(
        f"target (X, Y) = ({_fmt_vec(info['target'])}) m -> rest pose "
        f"q = ({_fmt_vec(info['q_final'])})"
    )
    print(f"flat-output targets y1, y2 = {_fmt_vec(info['y_final'])}")
    h = info["holding_inputs"]
    print(
        f"holding inputs: F = {h['F']:.6g} N, tau = {h['tau']:.6g} N m, "
        f"E1 = {h['E1']:.6g} V, E2 = {h['E2']:.6g} V"
    )
    return 0


def _run_crane_plot(args):
    from ..plants.crane import CraneParams, rest_pose
    from ..plants.crane._drawing import plot_poses

    params = CraneParams()
    q_f = rest_pose(params, args.target[0], args.target[1])
    fig = plot_poses(
        params, [(0.0, 0.0, 0.0), q_f], ["initial (upright)", "final"], target=args.target
    )
    save_figure(fig, args.out)
    return 0
