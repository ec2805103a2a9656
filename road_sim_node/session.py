"""A ROS-free simulation session: highway-env episodes in the shapes of ROAD's messages.

The node (``road_sim_node.node``), the dataset generator and the tests all drive episodes through
this one class, so what a test checks is what the graph publishes.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from msgs_json.vocabulary import CORES, EGO_ORIGINS, ROUNDABOUT_EXITS, ROUTE_TURNS, SCENARIOS
from road_sim_node import geometry
from road_sim_node.bev import BevRenderer, road_canvas
from road_sim_node.envs import ENV_CLASSES, kinematics_observation



@dataclass
class SimConfig:
    """Everything that defines a simulator; the node's ROS parameters map onto these fields."""

    scenario: str = "intersection"
    """intersection | roundabout (highway-env intersection-v0 / roundabout-v0 layouts)."""
    seed: int = 0
    """Base seed; episode k uses a seed derived from (seed, k) unless the reset names one."""
    seed_pool: int = 0
    """When > 0, episode seeds are drawn (from the derived seed) out of a fixed pool of this many
    scenarios, ``seed_pool_start`` onwards: the paper's Table 3 trains on 2000 scenarios from seed
    5. 0: every episode its own 32-bit seed (held-out evaluation; such a seed falls inside a
    2000-seed pool with probability 5e-7)."""
    seed_pool_start: int = 5
    """First seed of the pool."""
    ego_origin: str = "south"
    """Intersection: arm the ego starts on (south | west | north | east | random: drawn per episode).
    South and north are the minor road; from west or east the ego has the right of way."""
    ego_turn: str = "random"
    """Intersection: left | straight | right | random (drawn per episode)."""
    ego_lead: bool = False
    """Intersection: start a crawling right-turner from the ego's arm inside the junction ahead of it
    (only when the ego goes straight or left): same-arm conflicts inside the junction."""
    ego_exit: str = "north"
    """Roundabout: exit the ego is routed to (east | north | west)."""
    density: float = 1.0
    """Traffic density relative to highway-env's defaults (1.0 = stock)."""
    turn_signals: bool = False
    """Observe every vehicle's destination direction (cos_d, sin_d): the ego's route and the
    others' turn signals (envs.kinematics_observation). Off: highway-env's intersection table."""
    duration: float = 0.0
    """Episode length [s] before a timeout; 0: the scenario's own (intersection: highway-env's 13 s;
    roundabout: ROAD's 20 s, see envs.py). An ablation knob: at 13 s an ego that waits for a gap at
    the intersection often runs out of time, so waiting rarely pays (docs/experiments.md)."""
    image_size: int = 256
    """BEV frame width and height [px]."""
    view_m: float = 64.0
    """Side of the square area the BEV frame shows [m]."""
    frame_history: int = 3
    """Policy steps of past motion drawn as trails in the BEV frame (the judge's ViT is trained on 3)."""
    frame_every: int = 1
    """Policy steps between per-step BEV frames (1: every step, 0: none); they are drawn only while
    someone subscribes to the frame topic. A collision's impact frame is always drawn (the judge's)."""
    core: str = "stock"
    """Simulation core: stock highway-env, or ROAD's equivalent faster ones: fast (hot paths
    subclassed), vector (all vehicles of a frame in compiled kernels)."""
    run_id: str = "road"
    """Prefix of collision ids, unique per run."""

    def validate(self) -> None:
        checks = [
            (self.scenario in SCENARIOS, "scenario", f"one of {SCENARIOS}"),
            ego_origin_check(self),
            (self.ego_turn in (*ROUTE_TURNS, "random"), "ego_turn", f"{', '.join(ROUTE_TURNS)} or random"),
            (self.ego_exit in ROUNDABOUT_EXITS, "ego_exit", f"{', '.join(ROUNDABOUT_EXITS[:-1])} or {ROUNDABOUT_EXITS[-1]}"),
            (isinstance(self.ego_lead, bool), "ego_lead", "true or false"),
            (isinstance(self.turn_signals, bool), "turn_signals", "true or false"),
            (not self.ego_lead or self.scenario == "intersection", "ego_lead", "false outside the intersection"),
            (0.0 < self.density <= 3.0, "density", "in (0, 3]"),
            duration_check(self),
            (32 <= self.image_size <= 400, "image_size", "in [32, 400] (rgb8 frames stay under 0.5 MB)"),
            (8.0 <= self.view_m <= 200.0, "view_m", "in [8, 200]"),
            (0 <= self.frame_history <= 3, "frame_history", "in [0, 3]"),
            (self.frame_every >= 0, "frame_every", ">= 0 (0: impact frames only)"),
            (self.core in CORES, "core", f"one of {CORES}"),
            (self.seed >= 0, "seed", ">= 0"),
            (self.seed_pool >= 0, "seed_pool", ">= 0 (0: no pool)"),
            (self.seed_pool_start >= 0, "seed_pool_start", ">= 0"),
        ]
        check_fields(self, checks)


EPISODE_DURATION_S = (5.0, 120.0)
"""Range of a set episode length [s]; 0 keeps the scenario's own."""


def duration_check(config) -> tuple:
    """The ``(ok, field, expected)`` check of ``config.duration``, shared by every config that sets it."""
    low, high = EPISODE_DURATION_S
    return (config.duration == 0.0 or low <= config.duration <= high, "duration",
            f"0 (the scenario's) or in [{low:g}, {high:g}] s")


def ego_origin_check(config) -> tuple:
    """The ``(ok, field, expected)`` check of ``config.ego_origin``, shared by every config that sets it."""
    return (config.ego_origin in EGO_ORIGINS, "ego_origin", f"{', '.join(EGO_ORIGINS[:-1])} or {EGO_ORIGINS[-1]}")


def check_fields(config, checks, what: str = "") -> None:
    """ValueError naming the first failing ``(ok, field, expected)`` check of ``config``, as
    '<what><field>=<value> is invalid: expected <expected>'. The one form every ROAD config uses."""
    for ok, name, expected in checks:
        if not ok:
            raise ValueError(f"{what}{name}={getattr(config, name)!r} is invalid: expected {expected}")


def env_config(config: SimConfig) -> dict:
    """highway-env configuration for a ROAD simulator."""
    own = {"duration": float(config.duration)} if config.duration else {}
    if config.turn_signals:
        own["observation"] = kinematics_observation(turn_signals=True)
    if config.scenario == "intersection":
        return {**own,
            "ego_origin": config.ego_origin,
            "ego_turn": config.ego_turn,
            "ego_lead": bool(config.ego_lead),
            "initial_vehicle_count": max(2, round(10 * config.density)),
            "spawn_probability": min(1.0, 0.6 * config.density),
        }
    return {**own, "ego_exit": config.ego_exit, "extra_vehicles": max(0, round(5 * (config.density - 1.0)))}


def make_env(config: SimConfig):
    """The scenario's environment on the chosen core."""
    if config.core == "fast":
        from road_sim_node import fast_core  # imported lazily: optional and heavier to import

        env_class = fast_core.ENV_CLASSES[config.scenario]
    elif config.core == "vector":
        from road_sim_node import vector_core  # imported lazily: numba and its compiled kernels

        env_class = vector_core.ENV_CLASSES[config.scenario]
    else:
        env_class = ENV_CLASSES[config.scenario]
    return env_class(config=env_config(config))


def episode_seed(base_seed: int, episode: int, env: int = 0) -> int:
    """Episode ``episode``'s seed in environment ``env`` of a simulator with base seed ``base_seed``
    (environment 0 keeps the seeds of a one-environment simulator; the others get streams of their own)."""
    entropy = [base_seed, episode] if env == 0 else [base_seed, episode, env]
    return int(np.random.SeedSequence(entropy).generate_state(1)[0])


def now_stamp() -> dict:
    return ns_stamp(time.time_ns())


def ns_stamp(ns: int) -> dict:
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


@dataclass
class StepCosts:
    """Where a simulator's steps spend their time [s, summed]: highway-env's frames, the observer's
    per-frame bookkeeping and impact capture, drawing frames, the payloads' dicts; encoding and
    publishing are added by whoever sends them (the node, ``road bench sim``)."""

    PHASES = ("environment", "impact_capture", "rendering", "payloads", "encoding", "publishing")
    seconds: dict = field(default_factory=lambda: dict.fromkeys(StepCosts.PHASES, 0.0))
    steps: int = 0

    def add(self, phase: str, seconds: float) -> None:
        self.seconds[phase] += seconds

    def per_step_ms(self) -> dict:
        return {phase: 1000 * value / max(self.steps, 1) for phase, value in self.seconds.items()}


@dataclass
class StepResult:
    observation: dict
    """road/observation payload (without schema and version)."""
    bev: np.ndarray | None
    """rgb8 frame, image_size x image_size x 3; None when none was wanted (``frame_every``, no
    subscriber) and the ego did not crash."""
    collision: dict | None = None
    """road/collision payload when the ego crashed during this step."""
    episode_end: dict | None = None
    """road/episode payload on the last step of an episode."""
    notes: list = field(default_factory=list)
    """Anomalies worth a log line (e.g. a crash whose partner could not be identified)."""


class EpisodeOver(RuntimeError):
    pass


class SimSession:
    """Episodes of one environment, stepped on command.

    Simulated time (``sim_time_ns``) is the session's own clock: a reset advances it by one
    simulation frame (1/simulation_frequency; the reset's frame must not share the stamp of the
    last frame before it), a policy step by the frames it simulates (frames_per_step /
    simulation_frequency, that is 1/policy_frequency). It never rewinds across episodes, so it can
    drive a ROS clock. Stamps come from ``stamp_source`` (default: the wall clock), read once the
    step is simulated.
    """

    def __init__(self, config: SimConfig, stamp_source=None, env: int = 0):
        config.validate()
        self.config = config
        self.env_index = env
        """Which of its simulator's environments this session is (``road_sim_node.node``'s ``envs``):
        its episodes draw their seeds from a stream of their own."""
        self.env = make_env(config)
        self.stamp_source = stamp_source or now_stamp
        self.frames_simulated = 0
        """Simulation frames since the session began (a reset counts as one)."""
        self.episode = -1
        self.step_count = 0
        self.seed = 0
        self.done = True
        self.planned_roads: set = set()
        self.ego_start: dict = {}
        self.collision_id: str | None = None
        self.action_names = []
        self._renderer: BevRenderer | None = None
        self.costs = StepCosts()

    # --- lock-step interface -------------------------------------------------------------
    def reset(self, episode: int, seed: int | None = None, stamp: dict | None = None,
              frame: bool = True) -> StepResult:
        """Start ``episode``; ``frame``: whether anyone wants a per-step frame now (see ``frame_every``)."""
        self.episode = episode
        if seed is None:
            seed = episode_seed(self.config.seed, episode, self.env_index)
            if self.config.seed_pool:
                seed = self.config.seed_pool_start + seed % self.config.seed_pool
        self.seed = int(seed)
        started = time.perf_counter()
        obs, _ = self.env.reset(seed=self.seed)
        self.frames_simulated += 1
        self.costs.add("environment", time.perf_counter() - started)
        self.step_count = 0
        self.done = False
        self.collision_id = None
        ego = self.env.vehicle
        self.planned_roads = {tuple(ego.lane_index[:2])} | {tuple(r[:2]) for r in (ego.route or [])}
        record = self.env.observer.records[ego]
        self.ego_start = {
            "origin": record.origin,
            "destination": record.destination,
            "turn": geometry.turn_between(self.config.scenario, record.origin, record.destination),
        }
        self.action_names = [self.env.action_type.actions[k] for k in sorted(self.env.action_type.actions)]
        self.env.observer.take_progress()
        self.renderer  # the map is drawn now, not on the first frame: that may be a collision's (about 20 ms)
        return self._result(obs, 0.0, False, False, stamp, frame)

    @property
    def sim_time_ns(self) -> int:
        """Simulated time since the session began [ns]."""
        return self.frames_simulated * 1_000_000_000 // int(self.env.config["simulation_frequency"])

    def sim_stamp(self) -> dict:
        return ns_stamp(self.sim_time_ns)

    @property
    def action_count(self) -> int:
        return len(self.action_names)

    def step(self, action: int, stamp: dict | None = None, frame: bool = True) -> StepResult:
        """One policy step; ``frame``: whether anyone wants a per-step frame now (see ``frame_every``)."""
        if self.done:
            raise EpisodeOver("the episode is over; send a reset")
        if not (isinstance(action, (int, np.integer)) and 0 <= int(action) < self.action_count):
            raise ValueError(f"action {action!r} is not in [0, {self.action_count})")
        observer = self.env.observer
        started, observed = time.perf_counter(), observer.seconds
        obs, reward, terminated, truncated, _ = self.env.step(int(action))
        self.frames_simulated += self.env.frames_per_step
        capture = observer.seconds - observed
        self.costs.add("environment", time.perf_counter() - started - capture)
        self.costs.add("impact_capture", capture)
        self.costs.steps += 1
        self.step_count += 1
        result = self._result(obs, float(reward), bool(terminated), bool(truncated), stamp, frame)
        self.done = result.episode_end is not None
        return result

    # --- payloads ---------------------------------------------------------------------
    def _reward_terms(self) -> dict:
        env, ego = self.env, self.env.vehicle
        longitudinal, lateral = ego.lane.local_coordinates(ego.position)
        return {
            "progress_m": float(env.observer.take_progress()),
            "lateral_deviation_m": float(abs(lateral)),
            "road_width_m": float(ego.lane.width_at(longitudinal)),
            "speed_mps": float(ego.speed),
            "speed_max_mps": float(max(env.action_type.target_speeds)),
            "crashed": bool(ego.crashed),
            "arrived": bool(env.has_arrived(ego)),
            "off_road": bool(not ego.on_road),
            "off_route": not self._on_planned_route(),
        }

    ROUTE_MARGIN_M = 1.0
    """How far beyond a lane's edge the ego's centre may be and still count as on that lane."""

    def _on_planned_route(self) -> bool:
        """Whether the ego is on a lane of one of the roads it was routed along.

        Geometry, not the ego's ``lane_index``: highway-env sets that to the *closest* lane, which
        near a merge or a split is often a lane of another road (at the roundabout's entries the
        ring segment before the merge point, in the junction the neighbouring turn) while the
        vehicle follows its route exactly. Reading it as "left the route" ended 34 of 60 random
        roundabout episodes at the merge; the geometric reading ends none of them.
        """
        ego, network = self.env.vehicle, self.env.road.network
        lane_index = ego.lane_index
        # Mostly the closest lane is on a planned road and holds the ego: that answers without
        # trying every planned lane (a roundabout route has a dozen; it was most of the payloads).
        if (lane_index[0], lane_index[1]) in self.planned_roads and ego.lane.on_lane(ego.position, margin=self.ROUTE_MARGIN_M):
            return True
        return any(lane.on_lane(ego.position, margin=self.ROUTE_MARGIN_M)
                   for start, end in self.planned_roads for lane in network.graph[start][end])

    def _result(self, obs, env_reward: float, terminated: bool, truncated: bool, stamp: dict | None,
                frame: bool = True) -> StepResult:
        # The frame's time is taken once the step is simulated: latency figures measured from
        # bev_stamp then start when the frame and the event exist, not before the simulation ran.
        started = time.perf_counter()
        stamp = stamp or self.stamp_source()
        terms = self._reward_terms()
        outcome = None
        if terminated:
            outcome = "crash" if terms["crashed"] else "arrival" if terms["arrived"] else "off_road"
        elif terms["off_route"]:
            # highway-env drives on along whatever road the ego took; the paper ends the episode.
            terminated, outcome = True, "off_route"
        elif truncated:
            outcome = "timeout"
        collides_now = terms["crashed"] and self.collision_id is None
        every = self.config.frame_every
        drawn = time.perf_counter()
        if collides_now or (frame and every and self.step_count % every == 0):
            bev = self.render(at_impact=collides_now)
        else:
            bev = None
        result = StepResult(observation={}, bev=bev)
        rendered = time.perf_counter()
        self.costs.add("rendering", rendered - drawn)
        if collides_now:
            result.collision = self._collision(stamp)
            if result.collision is None:
                result.notes.append("ego crashed but no partner could be identified; no collision event")
        captured = time.perf_counter()
        self.costs.add("impact_capture", captured - rendered)
        observation = {
            "scenario": self.config.scenario,
            "episode": self.episode,
            "step": self.step_count,
            "seed": self.seed,
            "time_s": float(self.env.time),
            "observation": np.asarray(obs, dtype=float).round(6).tolist(),
            "features": list(self.env.observation_type.features),
            "action_names": list(self.action_names),
            "reward_terms": terms,
            "env_reward": float(env_reward),
            "terminated": terminated,
            "truncated": truncated,
            "outcome": outcome,
            "collision_id": self.collision_id if terms["crashed"] else None,
            "bev_stamp": stamp,
        }
        result.observation = observation
        if outcome is not None:
            result.episode_end = {
                "scenario": self.config.scenario,
                "episode": self.episode,
                "seed": self.seed,
                "steps": max(1, self.step_count),
                "time_s": float(self.env.time),
                "outcome": outcome,
                "collision_id": self.collision_id,
                "ego_start": dict(self.ego_start),
            }
        self.costs.add("payloads", time.perf_counter() - started - (captured - drawn))
        return result

    def _collision(self, stamp: dict) -> dict | None:
        impact = self.env.observer.impact
        if impact is None:
            return None
        self.collision_id = f"{self.config.run_id}/{self.episode}/{self.step_count}"
        return {
            "collision_id": self.collision_id,
            "scenario": self.config.scenario,
            "episode": self.episode,
            "step": max(1, self.step_count),
            "seed": self.seed,
            "time_s": float(impact.time_s),
            "bev_stamp": stamp,
            "ego": impact.ego,
            "other": impact.other,
            "impact": impact.impact,
            "layout": impact.layout,
            "track_frame_s": 1.0 / float(self.env.config["simulation_frequency"]),
        }

    # --- rendering --------------------------------------------------------------------
    @property
    def renderer(self) -> BevRenderer:
        if self._renderer is None:
            cfg = self.config
            canvas = road_canvas(cfg.scenario, self.env.road.network, cfg.image_size / cfg.view_m, cfg.view_m)
            trail_frames = cfg.frame_history * self.env.frames_per_step
            self._renderer = BevRenderer(canvas, cfg.image_size, cfg.view_m, trail_frames,
                                         float(self.env.config["simulation_frequency"]))
        return self._renderer

    def render(self, at_impact: bool = False) -> np.ndarray:
        """The BEV frame now, or (``at_impact``, once the ego has crashed) at the impact frame."""
        env, ego = self.env, self.env.vehicle
        radius = self.config.view_m * 0.75 + 30
        scene = env.observer.impact_scene if at_impact else None
        centre = next((track[-1][:2] for track, _, _, is_ego in scene if is_ego), None) if scene else None
        if centre is not None:
            vehicles = [entry for entry in scene if math.dist(entry[0][-1][:2], centre) <= radius]
            return self.renderer.render(np.asarray(centre), vehicles)
        records = env.observer.records
        vehicles = []
        for vehicle in env.road.vehicles:
            if np.linalg.norm(vehicle.position - ego.position) > radius:
                continue
            record = records.get(vehicle)
            track = record.track if record is not None else [env.observer._state(vehicle)]
            vehicles.append((track, vehicle.LENGTH, vehicle.WIDTH, vehicle is ego))
        return self.renderer.render(ego.position, vehicles)
