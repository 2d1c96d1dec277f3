"""herd.World: vectorised queries against an independent computation and against FCL."""
import json

import numpy as np
import pytest

import herd
from conftest import ROOT

SCENE = {"dimension": 2, "resolution": 0.1, "bounds": {"min": [0, 0], "max": [20, 10]},
         "rectangles": [{"min": [4, 2], "max": [6, 7]}, {"min": [12, 0], "max": [13, 4]}],
         "circles": [{"center": [9, 6], "radius": 1.5}, {"center": [16, 7], "radius": 0.7}]}


def box_sdf(p, lo, hi):
    c, h = (np.array(lo) + hi) / 2, (np.array(hi) - lo) / 2
    q = np.abs(p - c) - h
    return np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0)


def brute_force(p):
    """Signed distance to the scene's solids and the outside of its bounds [m], by hand."""
    d = [-box_sdf(p, SCENE["bounds"]["min"], SCENE["bounds"]["max"])]
    d += [box_sdf(p, r["min"], r["max"]) for r in SCENE["rectangles"]]
    d += [np.linalg.norm(p - c["center"], axis=1) - c["radius"] for c in SCENE["circles"]]
    return np.min(d, axis=0)


@pytest.fixture
def scene_world(tmp_path):
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(SCENE))
    return herd.World.load(str(path))


def test_primitives_clearance_is_the_brute_force_distance(scene_world):
    p = np.random.default_rng(7).uniform([-1, -1], [21, 11], size=(5000, 2))
    c = scene_world.clearance(p)
    assert c.shape == (5000,) and c.dtype == np.float64
    assert np.max(np.abs(c - brute_force(p))) < 1e-12
    hit = scene_world.collides(p, 0.3)
    assert hit.dtype == np.bool_ and np.array_equal(hit, brute_force(p) < 0.3)
    assert np.max(np.abs(scene_world.clearance(p[:200], exact=True) - brute_force(p[:200]))) < 1e-6


def test_grid_distance_field_agrees_with_fcl_within_its_error_bound():
    w = herd.World.load(str(ROOT / "data" / "maps" / "room.yaml"))
    lo, hi = w.bounds
    p = np.random.default_rng(11).uniform(lo, hi, size=(400, 2))
    fast, exact = w.clearance(p), w.clearance(p, exact=True)
    bound = w.resolution * np.sqrt(2) / 2 + 1e-9  # docs/maps.md: at most resolution sqrt(dim) / 2
    assert np.max(np.abs(fast - exact)) <= bound
    assert (fast < 0).any() and (fast > 1).any()  # the sample sees walls and free space
    assert np.array_equal(w.collides(p, 0.25), fast < 0.25)
    assert np.mean(w.collides(p, 0.25, exact=True) == (exact < 0.25)) >= 0.99  # FCL's own test vs its distance


def test_single_points_and_3d_worlds(scene_world):
    assert isinstance(scene_world.clearance([9.0, 6.0]), float)
    assert scene_world.clearance([9.0, 6.0]) == pytest.approx(-1.5)
    with pytest.raises(herd.InputError, match=r"\(N, 2\)"):  # (N, 3) points in 2-D are refused (docs/python.md)
        scene_world.clearance(np.array([[9.0, 6.0, 5.0]]))
    w3 = herd.World.load(str(ROOT / "data" / "maps" / "columns3d.bt"))
    assert w3.dimension == 3 and w3.clearance(np.zeros((0, 3))).shape == (0,)
    lo, hi = w3.bounds
    assert lo.shape == (3,) and np.all(hi > lo)
    assert w3.info()["dimension"] == 3


def test_a_world_can_be_given_to_run(scene_world):
    s = herd.Scenario.from_file(str(ROOT / "data" / "scenarios" / "depot-crossing.json"))
    w = herd.World.load(s.map_file)
    assert herd.run(s, w).to_json() == herd.run(s).to_json()
    with pytest.raises(herd.InputError, match="world"):
        herd.run(herd.Scenario.from_file(str(ROOT / "data" / "scenarios" / "columns3d.json")), w)
