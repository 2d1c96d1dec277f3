"""A noise sweep: Table I's 3-D set-up (m = 7 herders) at three motion-noise levels, 20 trials each, on the
library's worker threads; success rates per level. Usage: PYTHONPATH=build/python /usr/bin/python3
examples/python/noise_sweep.py [TRIALS]"""
import sys

import numpy as np

import herd

trials = int(sys.argv[1]) if len(sys.argv) > 1 else 20
scenario = herd.Scenario.from_file("data/experiments/table1.json").with_values({
    "herd.noise.distribution": "uniform01", "herd.noise.hold": 0})  # the reading that matches the paper
levels = [0.0, 1.866, 3.732]
batch = herd.batch(scenario, trials, {"herd.noise.motion": levels}, jobs=2)
cols = batch.columns
print(f"{len(batch)} trials")
for level, rate in batch.success_rate("herd.noise.motion").items():
    sel = cols["herd.noise.motion"] == level
    print(f"K_n = {level:5.3f}: success {100 * rate:5.1f} %, mean final |p| "
          f"{np.mean(cols['final_offset_distance'][sel]):.3f} m")
