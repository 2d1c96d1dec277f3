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


# --- worlds from arrays, gradients and rays -----------------------------------------------------------------------


def write_pgm(path, image):
    """A binary PGM (P5) of uint8 image rows (row 0 at the top)."""
    h, w = image.shape
    path.write_bytes(b"P5\n%d %d\n255\n" % (w, h) + image.astype(np.uint8).tobytes())


def test_from_grid_equals_the_same_map_loaded_from_pgm(tmp_path):
    rng = np.random.default_rng(3)
    occ = (rng.uniform(size=(40, 60)) < 0.08).astype(int)  # [y, x], row 0 at the bottom
    occ[rng.uniform(size=occ.shape) < 0.03] = -1  # unknown cells
    pixels = np.where(occ == 1, 0, np.where(occ == 0, 254, 205))  # trinary: black occupied, white free, grey unknown
    write_pgm(tmp_path / "m.pgm", np.flipud(pixels))  # the image's row 0 is the top
    (tmp_path / "m.yaml").write_text("image: m.pgm\nmode: trinary\nresolution: 0.1\norigin: [1.5, -2.0, 0.0]\n"
                                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    for unknown in ("obstacle", "free"):
        a = herd.World.load(str(tmp_path / "m.yaml"), unknown=unknown)
        b = herd.World.from_grid(occ, 0.1, [1.5, -2.0], unknown=unknown)
        assert b.dimension == 2 and b.resolution == 0.1 and b.unknown == unknown and b.path == ""
        assert all(np.array_equal(x, y) for x, y in zip(a.bounds, b.bounds))
        p = rng.uniform([1.0, -2.5], [8.0, 2.5], size=(3000, 2))
        assert np.array_equal(a.clearance(p), b.clearance(p))
        assert np.array_equal(a.collides(p, 0.05), b.collides(p, 0.05))
    # Booleans are occupancy too; bad cells name their key.
    assert np.array_equal(herd.World.from_grid(occ == 1, 0.1, [1.5, -2.0]).clearance(p),
                          herd.World.from_grid(np.where(occ == 1, 1, 0), 0.1, [1.5, -2.0]).clearance(p))
    for bad, key in [(np.full((3, 3), 7), "occupancy"), (np.zeros(5), "occupancy"), (np.zeros((2, 2, 2, 2)), "occupancy")]:
        with pytest.raises(herd.InputError) as e:
            herd.World.from_grid(bad, 0.1)
        assert e.value.key == key
    with pytest.raises(herd.InputError) as e:
        herd.World.from_grid(occ, -1.0)
    assert e.value.key == "resolution"


def test_from_grid_in_3d_is_the_distance_to_the_voxels():
    occ = np.zeros((20, 20, 20), dtype=int)  # [z, y, x], 0.5 m voxels from the origin (-5, -5, 0)
    occ[8:12, 8:12, 8:12] = 1  # a 2 m cube centred on (0, 0, 5)
    w = herd.World.from_grid(occ, 0.5, [-5.0, -5.0, 0.0], unknown="free")
    assert w.dimension == 3
    p = np.random.default_rng(1).uniform([-4, -4, 1], [4, 4, 9], size=(500, 3))
    q = np.abs(p - [0.0, 0.0, 5.0]) - 1.0
    exact = np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0)
    exact = np.minimum(exact, -box_sdf(p, [-5.0, -5.0, 0.0], [5.0, 5.0, 10.0]))  # outside the grid is obstacle
    outside = exact > 0.5
    assert np.max(np.abs(w.clearance(p[outside]) - exact[outside])) <= 0.5  # within a voxel
    assert w.collides(np.array([0.0, 0.0, 5.0]), 0.0)


def test_clearance_gradient_against_brute_force(scene_world):
    p = np.random.default_rng(11).uniform([0.5, 0.5], [19.5, 9.5], size=(2000, 2))
    g = scene_world.clearance_gradient(p)
    assert g.shape == (2000, 2)
    h = 1e-6
    brute = np.stack([(brute_force(p + [h, 0]) - brute_force(p - [h, 0])) / (2 * h),
                      (brute_force(p + [0, h]) - brute_force(p - [0, h])) / (2 * h)], axis=1)
    # Away from the medial axes (where the nearest obstacle changes, the gradient jumps) both are unit vectors.
    smooth = np.abs(np.linalg.norm(brute, axis=1) - 1.0) < 1e-6
    assert smooth.mean() > 0.8
    ok = np.linalg.norm(g[smooth] - brute[smooth], axis=1) < 1e-3
    assert ok.mean() > 0.99, ok.mean()
    single = scene_world.clearance_gradient(p[0])
    assert single.shape == (2,) and np.array_equal(single, g[0])


def brute_force_ray(o, d, max_range, step=1e-3):
    t = np.arange(0.0, max_range + step, step)
    pts = o + t[:, None] * d
    hit = np.flatnonzero(brute_force(pts) <= 0)
    return t[hit[0]] if len(hit) else np.inf


def test_raycast_against_brute_force(scene_world):
    rng = np.random.default_rng(2)
    o = rng.uniform([0.5, 0.5], [19.5, 9.5], size=(300, 2))
    o = o[brute_force(o) > 0.05]
    ang = rng.uniform(0, 2 * np.pi, len(o))
    d = np.column_stack([np.cos(ang), np.sin(ang)])
    r = scene_world.raycast(o, d * 3.0, 8.0)  # directions need not be unit
    assert r.shape == (len(o),)
    brute = np.array([brute_force_ray(a, u, 8.0) for a, u in zip(o, d)])
    finite = np.isfinite(brute)
    assert np.array_equal(np.isfinite(r), finite) or np.mean(np.isfinite(r) == finite) > 0.99
    both = finite & np.isfinite(r)
    assert np.max(np.abs(r[both] - brute[both])) < 2e-3
    # One origin, many directions; the grid world within a tenth of a cell of its own clearance surface.
    w = herd.World.load(str(ROOT / "data" / "maps" / "room.yaml"))
    lo, hi = w.bounds
    c = (lo + hi) / 2
    dirs = np.column_stack([np.cos(np.linspace(0, 2 * np.pi, 64)), np.sin(np.linspace(0, 2 * np.pi, 64))])
    rr = w.raycast(c, dirs, 100.0)
    hits = c + rr[:, None] * dirs
    assert np.all(np.isfinite(rr)) and np.all(w.clearance(hits) <= 0)
    before = c + np.maximum(rr - 0.02, 0)[:, None] * dirs
    assert np.all(w.clearance(before) > -0.02)
    for bad, key in [((c, np.zeros(2), 1.0), "directions"), ((c, dirs, 0.0), "max_range")]:
        with pytest.raises(herd.InputError) as e:
            w.raycast(*bad)
        assert e.value.key == key
