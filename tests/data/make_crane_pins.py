"""Re-pin every crane number of ``crane_pins_pre_redesign.json`` with today's engine.

Run from the repository root: ``python tests/data/make_crane_pins.py tests/data/crane_pins.json``.

Why a second file: the integrator now evaluates a segment's last stage one ulp before its
end (the left limit at a break, see ``simulation/_integrator.py``), which removed rejected
steps at the step disturbances and moved the crane's ISEs by at most 4.1e-6 relative (the
old values were off by up to 3.5e-6 against the reference engine at rtol 1e-11, the new ones
by 1e-9).  ``test_pins.py`` pins today's numbers from this file (exactly on the platform that
wrote it, which the file records: ``tests/pins.py``) and bounds the change against the first
release's file.
"""

import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).parents[2]))

import numpy as np  # noqa: E402

from dobadrc.experiments.crane import CraneScenario, simulate_crane  # noqa: E402
from dobadrc.experiments.crane import crane_sweep  # noqa: E402
from dobadrc.experiments.crane import sampled_study  # noqa: E402
from dobadrc.studies import SweepPoint, grid_points  # noqa: E402
from tests.experiments.crane.test_pins import OLD, SCHEMES, _scenario  # noqa: E402
from tests.pins import numerics_platform  # noqa: E402

KEYS = ("scheme", "beta_scale", "ISE_y1", "ISE_y2", "stable", "spectral_abscissa", "status")

out = {"source": "tests/data/make_crane_pins.py (left-limit integrator; exact betas), 2026-12-22",
       "platform": numerics_platform()}  # fmt: skip
runs = {}
for key, pin in OLD["runs"].items():
    sc = _scenario(pin)
    crane = sc.crane.replace(**pin["crane"]) if "crane" in pin else None
    r = simulate_crane(sc, pin["scheme"], record=False, crane=crane)
    runs[key] = {**pin, "ISE_y1": r.ISE("y1"), "ISE_y2": r.ISE("y2"),
                 "spectral_abscissa": r.spectral_abscissa, "stable": r.stable,
                 "status": r.status, "t_end": r.t_end, "n_rhs": int(r.n_rhs)}  # fmt: skip
out["runs"] = runs
for mode in ("voltage", "force"):
    rows = crane_sweep(CraneScenario(disturbance=mode),
                       grid_points(SCHEMES, np.linspace(0.5, 1.5, 21)), progress=False)
    out[f"sweep_{mode}"] = [{k: r[k] for k in KEYS} for r in rows]
mc = OLD["monte_carlo_seed3_n8"]
pts = [SweepPoint(p["scheme"], p["beta_scale"], p["crane"], p["sample"]) for p in mc]
rows = crane_sweep(CraneScenario(disturbance="voltage"), pts, progress=False)
out["monte_carlo_seed3_n8"] = [
    {**p, **{k: r[k] for k in ("ISE_y1", "ISE_y2", "stable", "status", "spectral_abscissa")}}
    for p, r in zip(mc, rows, strict=True)
]
st = sampled_study(CraneScenario(disturbance="voltage"))
out["sampled_study"] = {"rows": st["rows"], "first_unstable": st["first_unstable"]}
json.dump(out, open(sys.argv[1], "w"), indent=1, default=float)
