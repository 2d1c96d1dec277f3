"""A custom herder policy through the step interface: the herders hold the paper's formation around the herd,
on a ring turned to face the goal, computed here in Python and sent as velocities [m/s] each step; herd simulates
the herd and checks every body against the map. Usage: PYTHONPATH=build/python /usr/bin/python3
examples/python/custom_policy.py"""
import numpy as np

import herd

scenario = herd.Scenario.from_file("data/scenarios/fig5.json")
sim = herd.Simulator(scenario)
goal = np.array(scenario.goal["position"])
m, gain, radius = sim.herder_count, 5.0, scenario.controller["radius"]
offsets = herd.formation(2, m, radius, speed=0.6)["offsets"]  # body frame, heading +x [m]


def policy(state):
    """Desired velocity of each herder [m/s]: track its slot behind the herd, speed-limited to 3 m/s."""
    centre = state["herd"].mean(axis=0)
    heading = goal - centre
    psi = np.arctan2(heading[1], heading[0])
    rot = np.array([[np.cos(psi), -np.sin(psi)], [np.sin(psi), np.cos(psi)]])
    slots = centre + offsets @ rot.T
    v = gain * (slots - state["herders"])
    speed = np.linalg.norm(v, axis=1, keepdims=True)
    return np.where(speed > 3.0, v * 3.0 / np.maximum(speed, 1e-12), v)


while not sim.done and sim.state["t"] < 200.0:
    sim.step(10, herder_command=policy(sim.state))  # a new command every 0.1 s
result = sim.result()
print(result)
print(f"herd at {np.round(sim.state['herd'].mean(axis=0), 3)}, goal {goal}, "
      f"final |p| {result.outcome['final_offset_distance']:.3f} m after {sim.steps} steps")
