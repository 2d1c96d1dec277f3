"""Learning loops: ``herd.Env``, a Gymnasium-style environment over ``herd.Simulator``, and ``herd.VectorEnv``,
num_envs of them stepped in one call on the library's threads (docs/python.md, "Environments").

Neither depends on gymnasium: they follow its API (reset(seed, options) -> (obs, info), step(action) -> (obs,
reward, terminated, truncated, info), action_space, observation_space, render(), close()) with small space
classes of their own (``Box``, ``Discrete``)."""
import json
import math
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ._herd import Scenario, Simulator, World, _EnvCore, _states_many, _step_many

# Status codes of _states_many.
STATUS = ("running", "reached_goal", "timeout", "collision", "diverged", "stalled", "cancelled", "stopped")
TERMINAL = ("reached_goal", "collision", "diverged")  # terminated: the episode's own end
TRUNCATING = ("timeout", "stalled", "cancelled")       # truncated: cut off (the time limit, no progress)

#: Observation features (in the order given to Env(observation=...)); n sheep, m herders, dim the dimension.
FEATURES = {
    "herd": "every sheep's position (n*dim) [m]",
    "herd_velocity": "every sheep's mean velocity over the last action (n*dim) [m/s] (0 after reset)",
    "herd_mean": "the herd's centre (dim) [m]",
    "herd_spread": "largest sheep distance from the centre (1) [m]",
    "herders": "every herder's position (m*dim) [m]",
    "herders_relative": "herder positions relative to the herd centre (m*dim) [m]",
    "herder_velocity": "every herder's velocity over the last step (m*dim) [m/s]",
    "offset_point": "the tracked point h + l b_x (dim) [m]",
    "goal": "the goal (dim) [m]",
    "target": "the route target the built-in controller drives to (dim) [m]",
    "time": "t / time limit (1)",
    "clearance": "clearance of each herder and of the herd centre (m+1) [m] (needs a map)",
    "clearance_gradient": "clearance gradient at each herder and at the herd centre ((m+1)*dim) (needs a map)",
}
DEFAULT_OBSERVATION = ("herd_mean", "herd_spread", "herders_relative", "herder_velocity", "goal", "target")


def _input_error(key: str, rule: str):
    from . import _input_error as make
    return make(key, rule)


class Box:
    """A box of float64 arrays of shape `shape` between `low` and `high` (Gymnasium's spaces.Box contract)."""

    def __init__(self, low, high, shape: Optional[Tuple[int, ...]] = None, dtype=np.float64, seed=None):
        self.dtype = np.dtype(dtype)
        if shape is None:
            shape = np.broadcast(np.asarray(low), np.asarray(high)).shape
        self.shape = tuple(int(x) for x in shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
        self.np_random = np.random.default_rng(seed)

    def seed(self, seed=None) -> List[int]:
        self.np_random = np.random.default_rng(seed)
        return [seed]

    def sample(self) -> np.ndarray:
        """Uniform in the box; normal where a bound is infinite (exponential where one is)."""
        lo, hi, r = self.low, self.high, self.np_random
        finite = np.isfinite(lo) & np.isfinite(hi)
        x = np.where(finite, r.uniform(np.where(finite, lo, 0), np.where(finite, hi, 1), self.shape), 0.0)
        only_lo = np.isfinite(lo) & ~np.isfinite(hi)
        only_hi = ~np.isfinite(lo) & np.isfinite(hi)
        x = np.where(only_lo, lo + r.exponential(size=self.shape), x)
        x = np.where(only_hi, hi - r.exponential(size=self.shape), x)
        x = np.where(~np.isfinite(lo) & ~np.isfinite(hi), r.normal(size=self.shape), x)
        return x.astype(self.dtype)

    def contains(self, x) -> bool:
        try:
            a = np.asarray(x)
        except Exception:  # noqa: BLE001 - anything not an array is not in the box
            return False
        if a.shape != self.shape or not np.can_cast(a.dtype, self.dtype, casting="same_kind"):
            return False
        a = a.astype(self.dtype)
        return bool(np.all(~np.isnan(a)) and np.all(a >= self.low) and np.all(a <= self.high))

    __contains__ = contains

    def __eq__(self, other) -> bool:
        return isinstance(other, Box) and self.shape == other.shape and self.dtype == other.dtype and \
            np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high)

    def __repr__(self) -> str:
        lo, hi = np.unique(self.low), np.unique(self.high)
        lo = lo[0] if lo.size == 1 else "..."
        hi = hi[0] if hi.size == 1 else "..."
        return f"Box({lo}, {hi}, {self.shape}, {self.dtype})"


class Discrete:
    """The integers start .. start + n - 1 (Gymnasium's spaces.Discrete contract)."""

    def __init__(self, n: int, seed=None, start: int = 0):
        self.n, self.start, self.shape, self.dtype = int(n), int(start), (), np.dtype(np.int64)
        self.np_random = np.random.default_rng(seed)

    def seed(self, seed=None) -> List[int]:
        self.np_random = np.random.default_rng(seed)
        return [seed]

    def sample(self) -> np.int64:
        return np.int64(self.start + self.np_random.integers(self.n))

    def contains(self, x) -> bool:
        if isinstance(x, (bool, np.bool_)):
            return False
        if isinstance(x, (int, np.integer)) or (isinstance(x, np.ndarray) and x.shape == () and x.dtype.kind in "iu"):
            return self.start <= int(x) < self.start + self.n
        return False

    __contains__ = contains

    def __repr__(self) -> str:
        return f"Discrete({self.n})" if self.start == 0 else f"Discrete({self.n}, start={self.start})"


_ROUTE_GEOMETRY: Dict[Any, Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}


def _route_geometry(route: np.ndarray):
    """(a, ab, seg, seg^2 or 1) of the polyline's segments, kept by the route's values (an episode's cached route
    comes back as a new array each reset); at most 64 routes are kept."""
    key = (route.shape, route.tobytes())
    g = _ROUTE_GEOMETRY.get(key)
    if g is None:
        a = route[:-1].copy()
        ab = route[1:] - a
        seg = np.sqrt(np.sum(ab ** 2, axis=1))
        g = (a, ab, seg, np.where(seg > 0, seg ** 2, 1.0))
        if len(_ROUTE_GEOMETRY) >= 64:
            _ROUTE_GEOMETRY.clear()
        _ROUTE_GEOMETRY[key] = g
    return g


def _remaining(p: np.ndarray, route: np.ndarray) -> float:
    """Distance [m] along the polyline `route` (K, dim) from the projection of p onto it to its end."""
    if len(route) == 1:
        return float(np.sqrt(np.sum((p - route[0]) ** 2)))
    a, ab, seg, seg2 = _route_geometry(route)
    u = np.minimum(np.maximum(np.sum((p - a) * ab, axis=1) / seg2, 0.0), 1.0)  # np.clip, without its checks
    q = a + u[:, None] * ab
    d = np.sqrt(np.sum((p - q) ** 2, axis=1))
    k = int(np.argmin(d))
    after = float(np.sum(seg[k + 1:]))
    return float(d[k] + (1.0 - u[k]) * seg[k] + after)


def _remaining_rows(p: np.ndarray, routes: List[np.ndarray]) -> np.ndarray:
    """_remaining for each row of p (N, dim) along routes[i]; rows whose route is one point (free space) at once."""
    ends = np.array([len(r) == 1 for r in routes])
    out = np.empty(len(p))
    if ends.all():
        g = np.stack([r[0] for r in routes])
        return np.sqrt(np.sum((p - g) ** 2, axis=1))
    for i, r in enumerate(routes):
        out[i] = _remaining(p[i], r)
    return out


def _episode_columns(st: Dict[str, np.ndarray], envs) -> Dict[str, np.ndarray]:
    """Adds the episode's constants to a batched state (goal, time limit, route end for single-point routes) and
    the distance to go, carried from step to step."""
    st["goal"] = np.stack([e._goal for e in envs])
    st["duration"] = np.array([e._duration for e in envs], dtype=np.float64)
    st["single_route"] = np.array([len(e._route) == 1 for e in envs])
    st["route_end"] = np.stack([e._route[-1] for e in envs])
    st["remaining"] = _remaining_rows(st["offset_point"], [e._route for e in envs])
    return st


def _carry(prev: Dict[str, np.ndarray], new: Dict[str, np.ndarray]) -> None:
    for k in ("goal", "duration", "single_route", "route_end"):
        new[k] = prev[k]


def _rows(st: Dict[str, np.ndarray], idx) -> Dict[str, np.ndarray]:
    return {k: v[idx] for k, v in st.items()}


class Env:
    """A herding mission as a Gymnasium-style environment (docs/python.md, "Environments").

    - action (``action="velocity"``, default): the herder command of the step chain, a desired velocity per herder
      (m, dim) [m/s], clipped to the action box ±`max_speed` (herders.max_speed, else the `max_speed` argument,
      default 5 m/s) and then, in C++, to herders.max_speed and through the vehicle model. ``action="normalized"``:
      the same in [-1, 1] times max_speed. ``None`` lets the built-in strategy drive (a baseline).
      One action holds for `steps_per_action` simulation steps (default 10: 0.1 s at dt 0.01).
    - observation: the float64 vector of the `observation` features in order (FEATURES; default
      DEFAULT_OBSERVATION), laid out as `observation_layout`; or ``observation="dict"`` for a dict of them.
    - reward (default): progress_weight * (route distance to go before - after) of the tracked point [m],
      + goal_bonus when the goal is reached, - contact_penalty per new herder-herder or herder-sheep contact,
      - contact_penalty on a collision, - time_penalty per simulated second (default 0).
      `reward=callable(info) -> float` replaces it (info is the step's info dict,
      with the state before and after).
    - terminated: reached_goal, collision (an obstacle contact) or diverged; truncated: the time limit (timeout)
      or a stall.
    - reset(seed): the scenario with simulation.seed = seed (herd boxes and herder spreads are drawn from it); the
      route planned once per (start, goal, map) is reused as the scenario's waypoints (no replanning).
    """

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 10}

    def __init__(self, scenario: Scenario, world: Optional[World] = None, *,
                 observation: Any = DEFAULT_OBSERVATION, reward: Optional[Callable[[Dict[str, Any]], float]] = None,
                 action: str = "velocity", steps_per_action: int = 10, max_speed: float = 5.0,
                 progress_weight: float = 1.0, goal_bonus: float = 100.0, contact_penalty: float = 10.0,
                 time_penalty: float = 0.0, render_mode: Optional[str] = None):
        if not isinstance(scenario, Scenario):
            raise TypeError("scenario: expected a herd.Scenario")
        self.scenario, self.world = scenario, world
        self.dimension, self.herder_count, self.herd_count = scenario.dimension, scenario.herder_count, scenario.herd_count
        if action not in ("velocity", "normalized"):
            raise _input_error("action", f'must be "velocity" or "normalized", got {action!r}')
        if int(steps_per_action) < 1:
            raise _input_error("steps_per_action", f"must be >= 1, got {steps_per_action}")
        if render_mode not in (None, "ansi", "rgb_array"):
            raise _input_error("render_mode", f'must be None, "ansi" or "rgb_array", got {render_mode!r}')
        self.action_mode, self.steps_per_action, self.render_mode = action, int(steps_per_action), render_mode
        limit = float(scenario.herders.get("max_speed") or math.inf)
        if not math.isfinite(limit):
            if not (math.isfinite(max_speed) and max_speed > 0):
                raise _input_error("max_speed", f"must be a finite number > 0, got {max_speed}")
            limit = float(max_speed)
        self.max_speed = limit
        shape = (self.herder_count, self.dimension)
        self.action_space = Box(-limit, limit, shape) if action == "velocity" else Box(-1.0, 1.0, shape)
        self.progress_weight, self.goal_bonus, self.contact_penalty = progress_weight, goal_bonus, contact_penalty
        self.time_penalty = float(time_penalty)
        self.reward_fn = reward
        self.dict_observation = isinstance(observation, str) and observation == "dict"
        names = tuple(FEATURES) if self.dict_observation else \
            ((observation,) if isinstance(observation, str) else tuple(observation))
        if self.dict_observation:
            names = tuple(n for n in names if not n.startswith("clearance"))
        for n in names:
            if n not in FEATURES:
                raise _input_error("observation", f"unknown feature {n!r} (features: {', '.join(FEATURES)})")
        self.features = names
        self._scenario_goal = np.asarray(scenario.goal["position"], dtype=np.float64)
        self._goal = self._scenario_goal
        self._dt = float(scenario.simulation["dt"])
        self._duration = float(scenario.simulation.get("duration", 0.0) or 0.0)
        self._needs_world = any(n.startswith("clearance") for n in names)
        if self._needs_world and self.world is None:
            if scenario.map_file is None:
                raise _input_error("observation", "clearance features need a map (the scenario has none)")
            self.world = World.load(scenario.map_file, scenario.map.get("unknown", "obstacle"))
        sizes = self._sizes()
        self.observation_layout, off = {}, 0
        for n in names:
            self.observation_layout[n] = slice(off, off + sizes[n])
            off += sizes[n]
        if self.dict_observation:
            self.observation_space = {n: Box(-np.inf, np.inf, (sizes[n],)) for n in names}
        else:
            self.observation_space = Box(-np.inf, np.inf, (off,))
        self._np_random: Optional[np.random.Generator] = None
        self._np_random_seed = scenario.seed  # np_random is made from it on first use (a reset need not build one)
        self._plans: Dict[Any, list] = {}
        self._templates: Dict[Any, Tuple[Scenario, bool]] = {}  # by plan key: the parsed episode, seed-free?
        source = scenario.to_dict()
        self._plannable = scenario.map_file is not None and "waypoints" not in source and \
            "positions" in source.get("herd", {})
        self.sim: Optional[Simulator] = None
        self._state = None
        self._route = None
        self.episode_seed: Optional[int] = None
        # The C++ core (_EnvCore) steps the episode and computes observations and rewards, unless a reward
        # callable or a map feature needs the Python path (_batch_advance, _batch_observation: the definition).
        self._use_core = True
        self._core: Optional[_EnvCore] = None
        self._on_core = False

    @property
    def np_random(self) -> np.random.Generator:
        """The episode seeds' generator (Gymnasium's np_random), seeded by reset(seed=...) or the scenario's seed."""
        if self._np_random is None:
            self._np_random = np.random.default_rng(self._np_random_seed)
        return self._np_random

    @np_random.setter
    def np_random(self, value: np.random.Generator) -> None:
        self._np_random = value

    # --- Gymnasium API -----------------------------------------------------------------------------------------

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        """Starts an episode: seed (an int) seeds the episode's scenario (simulation.seed) and the generator of
        later seeds; without it the next seed comes from that generator (the scenario's own seed first).
        options: {"values": {dotted key: value}} overrides the scenario for this episode. -> (obs, info)."""
        if seed is not None:
            seed = int(seed)
            self._np_random, self._np_random_seed = None, seed
            episode = seed
        elif self.episode_seed is None:
            episode = int(self.scenario.seed)
        else:
            episode = int(self.np_random.integers(0, 2 ** 31 - 1))
        values = dict((options or {}).get("values", {}))
        unknown = set(options or {}) - {"values"}
        if unknown:
            raise _input_error("options", f"unknown option(s) {sorted(unknown)} (options: values)")
        values["simulation.seed"] = episode
        s, self.sim = self._simulator(values)
        if self.sim.status != "running":
            r = self.sim.result()
            raise _input_error("scenario", f"the mission stopped before its loop ({r.status}): "
                                           f"{(r.failure or {}).get('message', '')}")
        self.episode_seed = episode
        self._goal = self._scenario_goal if values.keys() == {"simulation.seed"} else \
            np.asarray(s.goal["position"], dtype=np.float64)
        self._duration = self.sim.duration
        self._ended = False
        self._on_core = self._core_ready()
        if self._on_core:
            self._state = None
            self._core.set_row(0, self.sim, self._goal, self._duration, episode)
            obs, t, status, seeds, remaining = self._core.observe()
            info = {"t": float(t[0]), "status": STATUS[status[0]], "episode_seed": int(seeds[0]),
                    "remaining": float(remaining[0])}
            return _row_obs(self, _core_obs(self, obs), 0), info
        self._route = self.sim.route
        self._state = _episode_columns(_states_many([self.sim]), [self])
        self._prev_herd = self._state["herd"]
        self._ended = False
        obs = _batch_observation(self, [self], self._state, self._prev_herd)
        return _row_obs(self, obs, 0), _info_row(_batch_info(self, [self], self._state), 0)

    def step(self, action):
        """One action for steps_per_action steps -> (obs, reward, terminated, truncated, info)."""
        if self.sim is None:
            raise _input_error("step", "call reset() first")
        if self._ended:
            raise _input_error("step", "the episode has ended: call reset()")
        if self._on_core:
            a = None if action is None else self._checked(action)[None]
            obs, reward, terminated, truncated, t, status, seeds, remaining, progress, new_contacts, ended = \
                self._core.step(a)
            self._ended = ended
            info = {"t": float(t[0]), "status": STATUS[status[0]], "episode_seed": int(seeds[0]),
                    "remaining": float(remaining[0]), "progress": float(progress[0]),
                    "new_contacts": int(new_contacts[0])}
            return _row_obs(self, _core_obs(self, obs), 0), float(reward[0]), bool(terminated[0]), \
                bool(truncated[0]), info
        cmd = None if action is None else self._command(action)[None]
        _step_many([self.sim], cmd, self.steps_per_action, 1)
        new = _states_many([self.sim])
        obs, reward, terminated, truncated, infos = _batch_advance(
            self, [self], self._state, new, None if action is None else np.asarray(action)[None])
        self._prev_herd, self._state = self._state["herd"], new
        self._ended = bool(terminated[0] or truncated[0])
        return _row_obs(self, obs, 0), float(reward[0]), bool(terminated[0]), bool(truncated[0]), _info_row(infos, 0)

    def render(self):
        """ansi: one line of text; rgb_array: an (H, W, 3) uint8 top view (matplotlib); None without a mode."""
        if self.render_mode is None or (self._state is None and not (self._on_core and self.sim is not None)):
            return None
        state = self._state if self._state is not None else _states_many([self.sim])  # the core keeps its own
        route = self._route if self._state is not None else self.sim.route
        st = {k: v[0] for k, v in state.items()}
        if self.render_mode == "ansi":
            return (f"t = {st['t']:.2f} s {STATUS[int(st['status'])]}: herd at {np.round(st['herd_mean'], 3)}, "
                    f"goal {self._goal}, herders {np.round(st['herders'], 2).tolist()}")
        return _rgb(st, route, self._goal, self.world)

    def close(self):
        self.sim = None

    @property
    def unwrapped(self):
        return self

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self) -> str:
        return f"Env(scenario='{self.scenario.name}', herders={self.herder_count}, sheep={self.herd_count})"

    # --- internals (shared with VectorEnv) ---------------------------------------------------------------------

    def _simulator(self, values: Dict[str, Any]) -> Tuple[Scenario, Simulator]:
        """The episode's scenario (the base with `values`) and its Simulator, planning only when (map, start, goal)
        is new: its route is then cached and given as the waypoints of later episodes with the same start. The
        start is the same when the scenario gives the herd's positions (a herd box is drawn from the seed) and the
        episode's values change neither the herd, the goal nor the map."""
        plannable = self._plannable
        if plannable and not any(k.startswith(("herd", "goal", "map", "waypoints", "planner")) for k in values):
            key = json.dumps({k: v for k, v in values.items() if k != "simulation.seed"}, sort_keys=True,
                             default=str)
        else:
            key = None
        route = self._plans.get(key) if key is not None else None
        if route is not None:
            s = self._reseeded(key, values, route)
            sim = Simulator(s, self.world)
            sim._keep_log(False)  # an episode's commands are not kept (no get_state for an Env's simulator)
            return s, sim
        s = self.scenario.with_values(values)
        sim = Simulator(s, self.world)
        sim._keep_log(False)
        if key is not None and sim.status == "running":
            self._plans[key] = sim.route[:-1].tolist()
        return s, sim

    def _reseeded(self, key: str, values: Dict[str, Any], route: list) -> Scenario:
        """scenario.with_values(dict(values, waypoints=route)): the first one parsed is kept as a template, and when
        the parse draws nothing from the seed (_seed_invariant: herd and herders given, no moving_random) later
        episodes are copies of it at their seed (no JSON round trip)."""
        template = self._templates.get(key)
        if template is None:
            s = self.scenario.with_values(dict(values, waypoints=route))
            self._templates[key] = (s, s._seed_invariant())
            return s
        s, invariant = template
        seed = values["simulation.seed"]
        if invariant and 0 <= seed < 2 ** 53:
            return s._with_seed(seed)
        return self.scenario.with_values(dict(values, waypoints=route))

    def _sizes(self) -> Dict[str, int]:
        n, m, d = self.herd_count, self.herder_count, self.dimension
        return {"herd": n * d, "herd_velocity": n * d, "herd_mean": d, "herd_spread": 1, "herders": m * d,
                "herders_relative": m * d, "herder_velocity": m * d, "offset_point": d, "goal": d, "target": d,
                "time": 1, "clearance": m + 1, "clearance_gradient": (m + 1) * d}

    def _checked(self, action) -> np.ndarray:
        a = np.asarray(action, dtype=np.float64)
        if a.shape != self.action_space.shape:
            raise _input_error("action", f"expected shape {self.action_space.shape}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise _input_error("action", "must be finite numbers")
        return a

    def _command(self, action) -> np.ndarray:
        a = np.clip(self._checked(action), self.action_space.low, self.action_space.high)
        return a * self.max_speed if self.action_mode == "normalized" else a

    def _core_ready(self) -> bool:
        """Whether the C++ core computes this env's steps (the default reward, map-free features); makes it."""
        if not self._use_core or self.reward_fn is not None or self._needs_world:
            return False
        if self._core is None or self._core_config != self._config():
            self._core = self._make_core(1, 1)
        return True

    def _config(self) -> tuple:
        """What a core is made of (attributes changed after construction take effect at the next reset)."""
        return (tuple(self.features), self.steps_per_action, self._dt, float(self.progress_weight),
                float(self.goal_bonus), float(self.contact_penalty), float(self.time_penalty),
                float(self.action_space.low.flat[0]), float(self.action_space.high.flat[0]),
                self.max_speed if self.action_mode == "normalized" else 0.0)

    def _make_core(self, rows: int, threads: int) -> _EnvCore:
        """A core of `rows` envs of this configuration, stepped on `threads` threads."""
        c = self._core_config = self._config()
        return _EnvCore(rows, list(c[0]), self.herd_count, self.herder_count, self.dimension, c[1], c[2],
                        list(c[3:7]), list(c[7:10]), threads)



def _batch_observation(cfg: Env, envs: List[Env], st: Dict[str, np.ndarray], prev_herd: np.ndarray):
    """The features of every row of the batched state st (env i of `envs` in row i), (N, D) (or a dict of (N, d)
    arrays): elementwise numpy over the rows, so a row's numbers do not depend on the batch."""
    n = len(envs)
    f: Dict[str, np.ndarray] = {}
    mean = st["herd_mean"]
    for name in cfg.features:
        if name == "herd":
            v = st["herd"]
        elif name == "herd_velocity":
            v = (st["herd"] - prev_herd) / (cfg.steps_per_action * cfg._dt)
        elif name == "herd_mean":
            v = mean
        elif name == "herd_spread":
            v = st["herd_spread"][:, None]
        elif name == "herders":
            v = st["herders"]
        elif name == "herders_relative":
            v = st["herders"] - mean[:, None, :]
        elif name == "herder_velocity":
            v = st["herder_velocity"]
        elif name == "offset_point":
            v = st["offset_point"]
        elif name == "goal":
            v = st["goal"]
        elif name == "target":
            v = st["target"]
        elif name == "time":
            v = (st["t"] / st["duration"])[:, None]
        else:
            pts = np.concatenate([st["herders"], mean[:, None, :]], axis=1).reshape(-1, cfg.dimension)
            v = cfg.world.clearance(pts) if name == "clearance" else cfg.world.clearance_gradient(pts)
        f[name] = np.asarray(v, dtype=np.float64).reshape(n, -1)
    if cfg.dict_observation:
        return f
    return np.concatenate([f[k] for k in cfg.features], axis=1) if f else np.zeros((n, 0))


def _core_obs(cfg: Env, obs: np.ndarray):
    """The core's (N, D) observations as the env gives them: the array, or a dict of its feature columns."""
    if cfg.dict_observation:
        return {k: obs[:, sl] for k, sl in cfg.observation_layout.items()}
    return obs


def _row_obs(cfg: Env, obs, i: int):
    if cfg.dict_observation:
        return {k: v[i] for k, v in obs.items()}
    return obs[i]


_STATUS_ARRAY = np.array(STATUS)


def _batch_info(cfg: Env, envs: List[Env], st) -> Dict[str, np.ndarray]:
    """The reset info of each row, as arrays."""
    return {"t": st["t"].copy(), "status": _STATUS_ARRAY[st["status"]],
            "episode_seed": np.array([e.episode_seed for e in envs], dtype=np.int64),
            "remaining": st["remaining"].copy()}


def _info_row(infos: Dict[str, np.ndarray], i: int) -> Dict[str, Any]:
    """Row i of batched infos as a dict of Python scalars (Env's info)."""
    return {k: v[i].item() if isinstance(v[i], np.generic) else v[i] for k, v in infos.items()}


def _batch_advance(cfg: Env, envs: List[Env], prev, new, actions):
    """After stepping the envs' simulators: observations, rewards, terminated, truncated (arrays of N rows) and
    the N info dicts."""
    _carry(prev, new)
    before = prev["remaining"]
    if new["single_route"].all():
        after = np.sqrt(np.sum((new["offset_point"] - new["route_end"]) ** 2, axis=1))
    else:
        after = _remaining_rows(new["offset_point"], [e._route for e in envs])
    new["remaining"] = after
    progress = before - after
    new_contacts = (new["contacts"][:, 0] + new["contacts"][:, 1]) - (prev["contacts"][:, 0] + prev["contacts"][:, 1])
    status = new["status"]
    terminated = (status == 1) | (status == 3) | (status == 4)  # reached_goal, collision, diverged
    truncated = (status == 2) | (status == 5) | (status == 6)   # timeout, stalled, cancelled
    infos = {"t": new["t"].copy(), "status": _STATUS_ARRAY[status],
             "episode_seed": np.array([e.episode_seed for e in envs], dtype=np.int64),
             "remaining": after, "progress": progress, "new_contacts": new_contacts}
    if cfg.reward_fn is not None:
        reward = np.empty(len(envs))
        for i in range(len(envs)):
            info = _info_row(infos, i)
            info["state"], info["prev_state"] = _rows(new, i), _rows(prev, i)
            info["action"] = None if actions is None else actions[i]
            reward[i] = float(cfg.reward_fn(info))
    else:
        reward = cfg.progress_weight * progress - cfg.contact_penalty * new_contacts
        if cfg.time_penalty:
            reward = reward - cfg.time_penalty * (new["t"] - prev["t"])
        reward = reward + np.where(status == 1, cfg.goal_bonus, 0.0) - np.where(status == 3, cfg.contact_penalty, 0.0)
    obs = _batch_observation(cfg, envs, new, prev["herd"])
    return obs, reward, terminated, truncated, infos


def _rgb(st, route, goal, world):
    import matplotlib
    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    fig = Figure(figsize=(4, 4), dpi=80)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    if world is not None:
        lo, hi = world.bounds
        gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], 120), np.linspace(lo[1], hi[1], 120))
        cols = [gx.ravel(), gy.ravel()] + ([np.full(gx.size, st["herd_mean"][2])] if world.dimension == 3 else [])
        ax.contourf(gx, gy, world.clearance(np.column_stack(cols)).reshape(gx.shape), levels=[-1e9, 0], colors=["0.6"])
    ax.plot(route[:, 0], route[:, 1], "k--", lw=1)
    ax.plot(st["herd"][:, 0], st["herd"][:, 1], ".", color="tab:green")
    ax.plot(st["herders"][:, 0], st["herders"][:, 1], "o", color="tab:blue")
    ax.plot([goal[0]], [goal[1]], "*", color="gold", ms=12, mec="k")
    ax.set_aspect("equal")
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def _empty_like_obs(cfg: Env, n: int):
    if cfg.dict_observation:
        return {k: np.zeros((n,) + sp.shape) for k, sp in cfg.observation_space.items()}
    return np.zeros((n,) + cfg.observation_space.shape)


def _set_rows(obs, rows, values):
    if isinstance(obs, dict):
        for k in obs:
            obs[k][rows] = values[k]
    else:
        obs[rows] = values


class VectorEnv:
    """num_envs Envs of one scenario stepped in one call (herd._step_many: the library's threads, the GIL
    released), observations stacked into (num_envs, ...) arrays.

    seeds: the first reset's seed of each env (default: scenario.seed + i); reset(seed=s) seeds env i with s + i.
    Auto-reset: Gymnasium's NEXT_STEP mode (its default since 1.0): the step that ends an episode returns its last
    observation with terminated/truncated set; the next step() resets that env (its action ignored) and returns the
    new episode's first observation with reward 0 and terminated = truncated = False. Envs are independent Envs:
    env i of a VectorEnv gives the numbers an Env(scenario) reset and stepped alone gives, bit for bit."""

    metadata = {"autoreset_mode": "next_step"}

    def __init__(self, scenario: Scenario, num_envs: int, seeds: Optional[Sequence[int]] = None, *,
                 threads: int = 0, world: Optional[World] = None, **env_kwargs):
        if int(num_envs) < 1:
            raise _input_error("num_envs", f"must be >= 1, got {num_envs}")
        self.num_envs = int(num_envs)
        if seeds is not None and len(seeds) != self.num_envs:
            raise _input_error("seeds", f"expected {self.num_envs} seeds, got {len(seeds)}")
        self.seeds = [int(scenario.seed) + i for i in range(self.num_envs)] if seeds is None else [int(x) for x in seeds]
        self.envs = [Env(scenario, world, **env_kwargs) for _ in range(self.num_envs)]
        for a, b in zip(self.envs[1:], self.envs):
            a._plans, a._templates = b._plans, b._templates  # one plan cache
        import os
        self.threads = int(threads) if threads else (os.cpu_count() or 1)
        e = self.envs[0]
        self.single_action_space, self.single_observation_space = e.action_space, e.observation_space
        self.action_space = Box(np.broadcast_to(e.action_space.low, (self.num_envs,) + e.action_space.shape),
                                np.broadcast_to(e.action_space.high, (self.num_envs,) + e.action_space.shape))
        if not e.dict_observation:
            self.observation_space = Box(-np.inf, np.inf, (self.num_envs,) + e.observation_space.shape)
        else:
            self.observation_space = e.observation_space
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._started = False
        self._use_core = True  # as Env's: the C++ core unless a reward callable or a map feature needs Python
        self._core: Optional[_EnvCore] = None
        self._on_core = False
        self._any_ended = False

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        """Resets every env: env i with seed + i (an int seed), seed[i] (a list), else with seeds[i] the first time
        and then from its own generator. -> (obs (num_envs, D), info: dict of (num_envs,) arrays)."""
        if seed is not None and not isinstance(seed, (int, np.integer)):
            seed = [int(x) for x in seed]
            if len(seed) != self.num_envs:
                raise _input_error("seed", f"expected an int or {self.num_envs} seeds, got {len(seed)}")
        for i, e in enumerate(self.envs):
            if isinstance(seed, list):
                s = seed[i]
            else:
                s = (int(seed) + i) if seed is not None else (None if self._started else self.seeds[i])
            e._use_core = self._use_core
            e.reset(seed=s, options=options)
        self._started = True
        self._autoreset[:] = False
        self._on_core = self.envs[0]._on_core
        if self._on_core:
            if self._core is None or self._core_config != self.envs[0]._core_config:
                self._core = self.envs[0]._make_core(self.num_envs, self.threads)
                self._core_config = self.envs[0]._core_config
            for i, e in enumerate(self.envs):
                self._core.copy_row(i, e._core, 0)
            self._any_ended = False
            obs, t, status, seeds, remaining = self._core.observe()
            return _core_obs(self.envs[0], obs), {"t": t, "status": _STATUS_ARRAY[status], "episode_seed": seeds,
                                                  "remaining": remaining}
        self._state = _episode_columns(_states_many([e.sim for e in self.envs]), self.envs)
        obs = _batch_observation(self.envs[0], self.envs, self._state, self._state["herd"])
        return obs, _batch_info(self.envs[0], self.envs, self._state)

    def step(self, actions):
        """actions (num_envs, m, dim) (or None: the built-in strategies) -> (obs, rewards, terminated, truncated,
        infos), each with num_envs rows (infos: a dict of arrays)."""
        n, envs, cfg = self.num_envs, self.envs, self.envs[0]
        if self._on_core:
            return self._step_core(actions)
        cmds = None
        if actions is not None:
            a = np.asarray(actions, dtype=np.float64)
            if a.shape != self.action_space.shape:
                raise _input_error("actions", f"expected shape {self.action_space.shape}, got {a.shape}")
            if not np.all(np.isfinite(a)):
                raise _input_error("actions", "must be finite numbers")
            a = np.clip(a, self.action_space.low, self.action_space.high)
            cmds = a * cfg.max_speed if cfg.action_mode == "normalized" else a
        reset_rows = np.flatnonzero(self._autoreset)
        if len(reset_rows) == 0:
            live = np.arange(n)
            live_envs = envs
        else:
            live = np.flatnonzero(~self._autoreset)
            live_envs = [envs[i] for i in live]
        prev = self._state
        if len(live):
            _step_many([e.sim for e in live_envs], None if cmds is None else cmds[live], cfg.steps_per_action,
                       self.threads)
            new = _states_many([e.sim for e in live_envs])
            p = prev if len(reset_rows) == 0 else _rows(prev, live)
            o, r, te, tr, inf = _batch_advance(cfg, live_envs, p, new, None if actions is None else np.asarray(actions)[live])
        if len(reset_rows) == 0:
            obs, rew, term, trunc, infos, state = o, r, te, tr, inf, new
        else:
            obs = _empty_like_obs(cfg, n)
            rew, term, trunc = np.zeros(n), np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
            state = {k: v.copy() for k, v in prev.items()}
            resets = []
            for i in reset_rows:
                e = envs[i]
                e.reset()
                for key, v in e._state.items():
                    state[key][i] = v[0]
                resets.append(e)
            r_state = _rows(state, reset_rows)
            _set_rows(obs, reset_rows, _batch_observation(cfg, resets, r_state, r_state["herd"]))
            r_info = _batch_info(cfg, resets, r_state)
            infos = {"t": state["t"].copy(), "status": _STATUS_ARRAY[state["status"]],
                     "episode_seed": np.zeros(n, dtype=np.int64), "remaining": np.zeros(n),
                     "progress": np.zeros(n), "new_contacts": np.zeros(n, dtype=np.int64)}
            for k in ("episode_seed", "remaining"):
                infos[k][reset_rows] = r_info[k]
            if len(live):
                _set_rows(obs, live, o)
                rew[live], term[live], trunc[live] = r, te, tr
                for key, v in new.items():
                    state[key][live] = v
                for k, v in inf.items():
                    infos[k][live] = v
            infos["t"], infos["status"] = state["t"].copy(), _STATUS_ARRAY[state["status"]]
        ended = term | trunc
        if ended.any():
            for k in np.flatnonzero(ended):
                envs[k]._ended = True
        self._state = state
        self._autoreset = term | trunc
        return obs, rew, term, trunc, infos

    def _step_core(self, actions):
        """step() on the C++ core: envs that ended at the last step are reset here (in Python, their Env.reset),
        then one call steps the others and writes every row's observation, reward and flags."""
        core, envs = self._core, self.envs
        if self._any_ended:
            for i in core.ended_rows():
                envs[i].reset()
                core.copy_row(i, envs[i]._core, 0)
        a = None
        if actions is not None:
            a = np.asarray(actions, dtype=np.float64)
            if a.shape != self.action_space.shape:
                raise _input_error("actions", f"expected shape {self.action_space.shape}, got {a.shape}")
        obs, reward, terminated, truncated, t, status, seeds, remaining, progress, new_contacts, ended = core.step(a)
        self._any_ended = ended
        if ended:
            for k in np.flatnonzero(terminated | truncated):
                envs[k]._ended = True
        infos = {"t": t, "status": _STATUS_ARRAY[status], "episode_seed": seeds, "remaining": remaining,
                 "progress": progress, "new_contacts": new_contacts}
        return _core_obs(envs[0], obs), reward, terminated, truncated, infos

    def render(self):
        return [e.render() for e in self.envs]

    def close(self):
        for e in self.envs:
            e.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self) -> str:
        return f"VectorEnv(num_envs={self.num_envs}, scenario='{self.envs[0].scenario.name}')"


def gymnasium_env(scenario: Scenario, world: Optional[World] = None, **kwargs):
    """An Env that is also a gymnasium.Env, with gymnasium.spaces.Box spaces (needs gymnasium; not a dependency of
    herd): for gymnasium.make, its wrappers and its env checker."""
    import gymnasium as gym

    class GymnasiumHerdEnv(Env, gym.Env):
        def __init__(self):
            Env.__init__(self, scenario, world, **kwargs)
            self.action_space = _gym_space(gym, self.action_space)
            if self.dict_observation:
                self.observation_space = gym.spaces.Dict({k: _gym_space(gym, v) for k, v in self.observation_space.items()})
            else:
                self.observation_space = _gym_space(gym, self.observation_space)

    return GymnasiumHerdEnv()


def _gym_space(gym, box: Box):
    return gym.spaces.Box(low=box.low, high=box.high, shape=box.shape, dtype=box.dtype)
