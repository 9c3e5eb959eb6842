"""A second process compiles nothing (``dobadrc._numba``).

Before the fix every new process compiled the loop's right-hand side, its Jacobian and the
crane's dynamics again (numba keyed their caches on dispatchers' random uuids): 7.3 s before
the first crane run of each command, measured, and 0.6 s after it.  Reference: numba's own
cache log (``NUMBA_DEBUG_CACHE``), which names every entry it saves."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent(
    """
    import numpy as np
    from dobadrc import Channel, ConstantReference, Plant, Scenario, StepDisturbance, simulate
    from dobadrc.experiments.crane import CraneScenario, simulate_crane
    from dobadrc.plants import chain

    def f(t, x, u, p):
        return np.array([x[1], -p[0] * np.sin(x[0]) + u[0]])

    def h(t, x, u, p):
        return np.array([x[0]])

    simulate_crane(CraneScenario(), "dob_adrc").signals()
    simulate_crane(CraneScenario(sample_time=1e-3), "roeso_adrc", record=False)
    pl = Plant.from_functions(f, h, states=["th", "w"], inputs=["u"], outputs=["th"],
                              params={"g": 9.81})
    for plant in (pl, chain(2, 1.0)):
        ch = Channel(0, 0, 2, scheme="dob_adrc", beta=1.0, tuning=(4.0, 1.0, 0.2),
                     reference=ConstantReference(0.1))
        simulate(Scenario(plant, [ch], [StepDisturbance(0, 0.1, 1.0)], 3.0), record=False)
    print("done")
    """
)


def test_a_second_process_loads_every_kernel_from_the_cache(tmp_path):
    script = tmp_path / "user_plant.py"  # a file, as users' plants are: numba caches it
    script.write_text(SCRIPT)
    env = dict(os.environ, NUMBA_DEBUG_CACHE="1")
    runs = [
        subprocess.run(
            [sys.executable, str(script)], env=env, capture_output=True, text=True, check=True
        )
        for _ in range(2)
    ]
    assert all(r.stdout.rstrip().endswith("done") for r in runs)
    assert "data loaded from" in runs[1].stdout  # the log is there to read
    saved = [line for line in runs[1].stdout.splitlines() if "data saved to" in line]
    assert saved == [], "\n".join(saved)
