"""A training-style loop: the cross-entropy method over a two-parameter herder policy, on herd.VectorEnv (numpy only).

The policy puts the herders on an arc of radius `standoff` behind the herd (as seen from its route target) and drives
each to its slot with velocity gain * (slot - herder): theta = (standoff [m], gain [1/s]). Each iteration samples a
population of theta, runs one episode per theta in one VectorEnv (one env per candidate, stepped together on the
library's threads; every candidate on the same three herd starts, the same in every iteration), keeps the best three candidates and refits the
sampling distribution; the learning curve is the mean and best return (mean over the starts) per iteration. Usage: PYTHONPATH=build/python /usr/bin/python3 examples/python/train_cem.py [ITERATIONS]"""
import sys

import numpy as np

import herd

iterations = int(sys.argv[1]) if len(sys.argv) > 1 else 10
candidates, starts, elite = 12, 3, 3
population = candidates * starts  # every candidate on the same `starts` herd starts
scenario = herd.Scenario.from_file("data/scenarios/fig5.json").with_values({"simulation.duration": 60.0})
# Reward: route progress, +100 at the goal, -10 per contact, -1 per simulated second (faster is better).
env = herd.VectorEnv(scenario, population, threads=2, steps_per_action=10, max_speed=4.0, time_penalty=1.0)
layout = env.envs[0].observation_layout
m, dim = scenario.herder_count, scenario.dimension
arc = np.linspace(-0.6, 0.6, m)  # slot angles around "behind" [rad]


def policy(obs, theta):
    """Velocities (population, m, dim) for observations (population, D) and parameters theta (population, 2)."""
    mean = obs[:, layout["herd_mean"]]
    target = obs[:, layout["target"]]
    herders = obs[:, layout["herders_relative"]].reshape(-1, m, dim) + mean[:, None, :]
    u = target - mean
    u /= np.maximum(np.linalg.norm(u, axis=1, keepdims=True), 1e-9)
    behind = -u
    c, s = np.cos(arc), np.sin(arc)
    rot = np.stack([behind[:, None, 0] * c - behind[:, None, 1] * s, behind[:, None, 0] * s + behind[:, None, 1] * c], axis=2)
    slots = mean[:, None, :] + theta[:, 0, None, None] * rot
    return theta[:, 1, None, None] * (slots - herders)


rng = np.random.default_rng(0)
mu, sigma = np.array([4.0, 0.5]), np.array([2.0, 0.5])
print("iteration  mean return  best return  theta (standoff m, gain 1/s)")
for it in range(iterations):
    cand = np.maximum(mu + sigma * rng.standard_normal((candidates, 2)), [0.3, 0.05])
    theta = np.repeat(cand, starts, axis=0)
    obs, _ = env.reset(seed=[1000 + k for _ in range(candidates) for k in range(starts)])  # fixed starts
    returns, alive = np.zeros(population), np.ones(population, dtype=bool)
    while alive.any():
        obs, reward, terminated, truncated, _ = env.step(policy(obs, theta))
        returns += np.where(alive, reward, 0.0)
        alive &= ~(terminated | truncated)  # an env that ended is auto-reset next step: not counted
    score = returns.reshape(candidates, starts).mean(axis=1)  # each candidate's mean return over the starts
    best = np.argsort(score)[-elite:]
    mu, sigma = cand[best].mean(axis=0), cand[best].std(axis=0) + 0.05
    print(f"{it:9d}  {score.mean():11.2f}  {score.max():11.2f}  ({mu[0]:.2f}, {mu[1]:.2f})")
env.close()
