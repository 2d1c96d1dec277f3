"""A noise sweep: Table I's 3-D set-up (m = 7 herders) at four motion-noise levels (K_n = 0, 0.5, 1, 1.5 v_max), 20 trials each, on the
library's worker threads; success rates per level. Usage: PYTHONPATH=build/python /usr/bin/python3
examples/python/noise_sweep.py [TRIALS]"""
import sys

import numpy as np

import herd

trials = int(sys.argv[1]) if len(sys.argv) > 1 else 20
scenario = herd.Scenario.from_file("data/experiments/table1.json")  # X ~ U[-1, 1] per component, redrawn each step
levels = [0.0, 18.66, 37.32, 55.98]  # K_n = 0, 0.5, 1, 1.5 v_max [m/s]
batch = herd.batch(scenario, trials, {"herd.noise.motion": levels}, jobs=2)
cols = batch.columns
print(f"{len(batch)} trials")
for level, held in batch.success_rate("herd.noise.motion").items():
    sel = cols["herd.noise.motion"] == level
    reached = np.mean(~np.isnan(cols["time_to_goal"][sel]))  # |p| <= 0.1 m at some time
    print(f"K_n = {level:5.2f} m/s: held at 800 s {100 * held:5.1f} %, reached {100 * reached:5.1f} %, "
          f"median final |p| {np.median(cols['final_offset_distance'][sel]):.3f} m")
