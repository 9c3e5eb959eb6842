"""
Sampled-data controllers: four discretisations compared
=======================================================

Demonstrates :func:`dobadrc.experiments.crane.sampled_study` (``dobadrc
reproduce --sample-time 0.001`` writes the same table into ``report.md`` and
``fig6_sampled.png``) and :func:`dobadrc.analysis.max_stable_sample_time` (``dobadrc discrete
--max-stable-ts``).

Each controller runs as a discrete one at ``Ts`` through a zero-order hold into the
continuous crane (voltage injection, the first release's reading, so that the numbers are the
sampled-data page's table): ZOH, Tustin, forward Euler emulation and the direct z-domain
design.  The table gives the change of ISE against the continuous design and the sample time
from which the linearised sampled loop is unstable: Tustin stays within 0.3 % at 5 ms and is
stable to about 10 ms; ZOH emulation loses stability below about 1 ms.
"""

from dobadrc import DOBADRC, tuning_from_paper
from dobadrc.analysis import max_stable_sample_time
from dobadrc.experiments.crane import CraneScenario, plot_sampled_study, sampled_study, study_table

study = sampled_study(CraneScenario(disturbance="voltage"), sample_times=(0.001, 0.002, 0.005))
print(study_table(study))
fig = plot_sampled_study(study)

# %%
# On the nominal chain of the y2 loop (n = 4) the limits are computed, not scanned by
# simulation: the largest stable sample time of each discretisation.
c = DOBADRC(4, beta=80.212, tuning=tuning_from_paper(4, 12.0, 1.5, eps=0.3))
for method in ("zoh", "tustin", "euler", "direct"):
    ts = max_stable_sample_time(c, method)["max_stable_sample_time"]
    print(
        f"{method:7s} stable up to Ts = {ts * 1e3:.3g} ms"
        if ts < 1
        else f"{method:7s} stable for every Ts"
    )
