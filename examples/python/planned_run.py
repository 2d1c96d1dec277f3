"""A planned run on a shipped map (the navigation2 depot), with a figure.
Usage: PYTHONPATH=build/python /usr/bin/python3 examples/python/planned_run.py [OUT.png]"""
import sys

import herd

scenario = herd.Scenario.from_file("data/scenarios/depot-crossing.json")
world = herd.World.load(scenario.map_file)
result = herd.run(scenario, world)
print(result)
print(f"route {result.plan['length']:.1f} m, reached at t = {result.outcome['time_to_goal']:.1f} s, "
      f"smallest herder clearance {result.outcome['min_clearance']['herders']:.2f} m")
print("arrays:", {k: getattr(result, k).shape for k in ("t", "herd", "herders", "offset_point")})
try:
    import matplotlib
    matplotlib.use("Agg")
    import herd.plot
    ax = herd.plot.run(result, world=world)
    out = sys.argv[1] if len(sys.argv) > 1 else "depot-crossing.png"
    ax.figure.savefig(out, dpi=120)
    print("figure:", out)
except ImportError as e:
    print("no figure:", e)
