"""What a policy does where the law says who goes first: yield and proceed rates, time to enter.

A success rate says whether the ego arrived; it does not say whether it arrived lawfully. This module
runs a policy in-process on the simulator's own session (the same environment, observation and
seeds as the graph), records every vehicle's track frame by frame, and looks at each *encounter*:
the ego and another vehicle whose planned routes meet at a conflict point, both near it at once.
The law (``kg.right_of_way``) says who may go first there; the tracks say who did.

- A conflict point is the first point along the ego's planned path that comes within
  ``PATH_OVERLAP_M`` of the other's planned path (crossing or merging). At the roundabout it is
  the end of the ego's entry lane, met by every vehicle that circulates past it.
- A vehicle *reaches* the point when its centre comes within ``REACH_M`` (``RING_REACH_M`` for a
  circulating vehicle, which may pass on the inner ring lane).
- It is an encounter when, as the first of the two reaches the point, the second is within
  ``ENCOUNTER_M`` of it and has not passed it: the two really contended for the point.

Per episode: the encounters (who had the right of way, by which article, who went first, the
gap between them), the time the ego first entered the conflict zone (junction box or ring), and
the outcome. ``summarise`` gives the rates the paper's behaviour figures talk about: how often the
ego yields when it must, how often it proceeds when it may, how long it takes to enter.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from kg import right_of_way
from road_sim_node import geometry

PATH_OVERLAP_M = 2.0
"""Centre lines closer than this overlap for vehicles about 2 m wide: the routes meet."""
REACH_M = 3.0
RING_REACH_M = 6.0
"""The ring's lanes are 4 m apart: a vehicle on the inner lane passes the entry's merge point this close."""
ENCOUNTER_M = 20.0
"""About 2.5 s at the maps' speeds: the second vehicle was close enough to contend."""
PATH_STEP_M = 0.5


@dataclass
class Encounter:
    other_id: int
    rule: str
    """Article deciding who goes first (kg.right_of_way)."""
    ego_has_priority: bool
    ego_first: bool
    gap_s: float
    """Time between the first and the second vehicle reaching the point (to the episode's end if
    the second never did)."""


@dataclass
class EpisodeBehaviour:
    seed: int
    outcome: str
    steps: int
    entered_zone_s: float | None
    """When the ego first entered the junction box or the ring (None: never)."""
    encounters: list = field(default_factory=list)


def _lane(network, lane_index: tuple):
    start, end, lane_id = lane_index
    return network.get_lane((start, end, lane_id if lane_id is not None else 0))


def route_path(network, route: list) -> np.ndarray:
    """Centre-line points along a planned route, every ``PATH_STEP_M``."""
    points = []
    for lane_index in route:
        lane = _lane(network, lane_index)
        for s in np.arange(0.0, lane.length, PATH_STEP_M):
            points.append(lane.position(float(s), 0.0))
    return np.asarray(points, dtype=float).reshape(-1, 2)


def first_meeting(ego_path: np.ndarray, other_path: np.ndarray) -> np.ndarray | None:
    """The first point along ``ego_path`` within PATH_OVERLAP_M of ``other_path``."""
    if not len(ego_path) or not len(other_path):
        return None
    distances = np.linalg.norm(ego_path[:, None, :] - other_path[None, :, :], axis=2).min(axis=1)
    close = np.flatnonzero(distances < PATH_OVERLAP_M)
    return ego_path[close[0]] if len(close) else None


@dataclass
class _Conflict:
    other_id: int
    point: np.ndarray
    rule: str
    ego_has_priority: bool
    other_reach_m: float


class _Tracer:
    """Every vehicle's (time, x, y) per simulation frame, and the conflicts the ego's route has."""

    def __init__(self, session):
        self.session = session
        env = session.env
        self.scenario = session.config.scenario
        self.network = env.road.network
        self.frequency = float(env.config["simulation_frequency"])
        self.frames_seen = 0
        self.tracks: dict[int, list] = {}
        self.conflicts: dict[int, _Conflict | None] = {}
        ego = env.vehicle
        self.ego_record = env.observer.records[ego]
        self.ego_route = list(ego.route or [])
        self.ego_path = route_path(self.network, self.ego_route)
        self.entry_point = self._ring_entry_point()
        self.entered_zone_s: float | None = None
        self.collect()

    def _ring_entry_point(self) -> np.ndarray | None:
        """Roundabout: where the ego's entry lane meets the ring (its merge point)."""
        if self.scenario != "roundabout":
            return None
        for lane_index in self.ego_route:
            if geometry.roundabout_region(lane_index) == "entry":
                lane = _lane(self.network, lane_index)
                return np.asarray(lane.position(lane.length, 0.0), dtype=float)
        return None

    def _conflict(self, vehicle, record) -> _Conflict | None:
        route = list(getattr(vehicle, "route", None) or [])
        if not route:
            return None
        if self.scenario == "roundabout":
            if self.entry_point is None:
                return None
            entry_node = next(r[1] for r in self.ego_route if geometry.roundabout_region(r) == "entry")
            # Circulating past the ego's merge point: a ring road into the ego's entry node.
            circulating = any(r[1] == entry_node and geometry.roundabout_region(r) == "ring" for r in route)
            if not circulating:
                return None
            decision = right_of_way.roundabout(entering_a=True, entering_b=False)
            return _Conflict(record.vehicle_id, self.entry_point, decision.rule, decision.first == "a", RING_REACH_M)
        ego_start = self.session.ego_start
        if record.origin is None or record.origin == ego_start["origin"]:
            return None  # the same approach: following, not a conflict of routes
        point = first_meeting(self.ego_path, route_path(self.network, route))
        if point is None:
            return None
        other_turn = geometry.turn_between(self.scenario, record.origin, record.destination)
        decision = right_of_way.intersection(ego_start["origin"], ego_start["turn"], record.origin, other_turn)
        if decision.first is None:
            return None
        return _Conflict(record.vehicle_id, point, decision.rule, decision.first == "a", REACH_M)

    def collect(self) -> None:
        """Append the frames simulated since the last call (the observer keeps the last few)."""
        observer = self.session.env.observer
        new_frames = observer.frame - self.frames_seen + (1 if self.frames_seen == 0 else 0)
        for vehicle, record in observer.records.items():
            if record.vehicle_id not in self.conflicts and record.vehicle_id != 0:
                self.conflicts[record.vehicle_id] = self._conflict(vehicle, record)
            if vehicle not in self.session.env.road.vehicles:
                continue  # left the map: its track stopped in an earlier frame
            states = list(record.track)[-new_frames:]
            track = self.tracks.setdefault(record.vehicle_id, [])
            for k, state in enumerate(states):
                frame = observer.frame - (len(states) - 1 - k)
                if not track or frame > track[-1][0]:
                    track.append((frame, state[0], state[1]))
        self.frames_seen = observer.frame
        if self.entered_zone_s is None and self.ego_record.entered_conflict_zone_s is not None:
            self.entered_zone_s = float(self.ego_record.entered_conflict_zone_s)

    def _reach_frame(self, vehicle_id: int, point: np.ndarray, reach_m: float) -> int | None:
        for frame, x, y in self.tracks.get(vehicle_id, ()):
            if math.hypot(x - point[0], y - point[1]) <= reach_m:
                return frame
        return None

    def _distance_at(self, vehicle_id: int, frame: int, point: np.ndarray) -> float | None:
        for f, x, y in self.tracks.get(vehicle_id, ()):
            if f == frame:
                return math.hypot(x - point[0], y - point[1])
        return None

    def encounters(self) -> list[Encounter]:
        found = []
        last_frame = self.frames_seen
        for conflict in self.conflicts.values():
            if conflict is None:
                continue
            ego_at = self._reach_frame(0, conflict.point, REACH_M)
            other_at = self._reach_frame(conflict.other_id, conflict.point, conflict.other_reach_m)
            if ego_at is None and other_at is None:
                continue
            ego_first = other_at is None or (ego_at is not None and ego_at <= other_at)
            first_at = ego_at if ego_first else other_at
            second_id = conflict.other_id if ego_first else 0
            second_at = other_at if ego_first else ego_at
            distance = self._distance_at(second_id, first_at, conflict.point)
            if distance is None or distance > ENCOUNTER_M:
                continue
            gap_frames = (second_at if second_at is not None else last_frame) - first_at
            found.append(Encounter(conflict.other_id, conflict.rule, conflict.ego_has_priority, ego_first,
                                   round(gap_frames / self.frequency, 3)))
        return found


def run_episode(session, act, seed: int, episode: int = 0, on_step=None) -> EpisodeBehaviour:
    """One episode of ``act`` (observation payload -> action index) on ``session`` from ``seed``.

    ``on_step(session, result)`` is called after the reset and after every step (key frames).
    """
    result = session.reset(episode, seed=seed)
    tracer = _Tracer(session)
    if on_step:
        on_step(session, result)
    while result.episode_end is None:
        result = session.step(act(result.observation))
        tracer.collect()
        if on_step:
            on_step(session, result)
    end = result.episode_end
    return EpisodeBehaviour(seed, end["outcome"], end["steps"], tracer.entered_zone_s, tracer.encounters())


def wilson_interval(successes: int, trials: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion (0, 0 for no trials)."""
    if trials == 0:
        return 0.0, 0.0
    p = successes / trials
    centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / (1 + z * z / trials)
    return max(0.0, centre - half), min(1.0, centre + half)


def proportion(successes: int, trials: int) -> dict:
    """``successes`` of ``trials`` with its Wilson 95 % interval: n, k, rate (None for no trials), low, high."""
    low, high = wilson_interval(successes, trials)
    return {"n": trials, "k": successes, "rate": successes / trials if trials else None, "low": low, "high": high}


def summarise(episodes: list[EpisodeBehaviour]) -> dict:
    """Yield-when-it-must, proceed-when-it-may (with Wilson intervals) and time to enter."""
    must_yield = [e for ep in episodes for e in ep.encounters if not e.ego_has_priority]
    may_proceed = [e for ep in episodes for e in ep.encounters if e.ego_has_priority]
    entered = [ep.entered_zone_s for ep in episodes if ep.entered_zone_s is not None]
    outcomes: dict[str, int] = {}
    for ep in episodes:
        outcomes[ep.outcome] = outcomes.get(ep.outcome, 0) + 1
    return {
        "episodes": len(episodes),
        "outcomes": outcomes,
        "yielded_when_it_must": proportion(sum(not e.ego_first for e in must_yield), len(must_yield)),
        "proceeded_when_it_may": proportion(sum(e.ego_first for e in may_proceed), len(may_proceed)),
        "episodes_with_a_must_yield_encounter": sum(any(not e.ego_has_priority for e in ep.encounters)
                                                    for ep in episodes),
        "entered_zone": len(entered),
        "time_to_enter_s": {"mean": float(np.mean(entered)) if entered else None,
                            "median": float(np.median(entered)) if entered else None},
        "by_rule": {rule: proportion(sum((e.ego_first == e.ego_has_priority) for e in group), len(group))
                    for rule, group in _group_by_rule(must_yield + may_proceed).items()},
    }


def _group_by_rule(encounters: list[Encounter]) -> dict[str, list[Encounter]]:
    groups: dict[str, list[Encounter]] = {}
    for encounter in encounters:
        groups.setdefault(encounter.rule, []).append(encounter)
    return dict(sorted(groups.items()))


def episode_row(episode: EpisodeBehaviour) -> dict:
    return {**asdict(episode), "encounters": [asdict(e) for e in episode.encounters]}


# --- report: tables, figure and key-frame strips ------------------------------------------------------
STRIP_FRAMES = 6


SCRIPTED_PREFIX = "scripted:"


def _policy_actor(policy, scenario: str, seed: int = 0):
    """``(act, start_episode)`` for a policy file trained on ``scenario``, or ``scripted:<driver>``
    (road_sim_node/scripted.py): a hand-written reference such as ``scripted:aggressive``, which
    always accelerates where the map has no lane change, shows what a trained policy's rates mean."""
    text = str(policy)
    if text.startswith(SCRIPTED_PREFIX):
        from road_sim_node.scripted import DRIVERS, ScriptedDriver

        name = text[len(SCRIPTED_PREFIX):]
        if name not in DRIVERS:
            raise ValueError(f"policy {text!r} is invalid: expected scripted:<{'|'.join(DRIVERS)}>")
        current = {}

        def start_episode(episode_seed: int) -> None:
            # A driver seeded by the episode's own seed: a random driver replays the same episode on
            # that seed whatever ran before it (the key-frame strip reruns one seed alone).
            current["driver"] = ScriptedDriver(name, seed + episode_seed)
            current["driver"].start_episode()

        return (lambda observation: current["driver"].act(observation)), start_episode, False

    from road_policy_node.policy_io import load_policy

    loaded = load_policy(policy)
    if loaded.metadata["scenario"] != scenario:
        raise ValueError(f"policy {policy} was trained on {loaded.metadata['scenario']}, not {scenario}")
    return loaded.driver(), None, bool(loaded.metadata.get("turn_signals", False))


def _run_policy_episode(sessions, actor, seed: int, episode: int = 0, on_step=None) -> EpisodeBehaviour:
    """One episode of ``actor`` (``_policy_actor``) on the session of ``sessions`` (turn_signals ->
    SimSession) that gives it the observation it was trained on."""
    act, start_episode, turn_signals = actor
    session = sessions(turn_signals)
    if start_episode:
        start_episode(seed)
    return run_episode(session, act, seed, episode=episode, on_step=on_step)


def _sessions(config):
    """turn_signals -> a SimSession of ``config`` with that observation, made when first asked: the
    traffic is the same either way (tests/test_session.py), only the table's columns differ."""
    from dataclasses import replace

    from road_sim_node.session import SimSession

    made = {}

    def session(turn_signals: bool):
        if turn_signals not in made:
            made[turn_signals] = SimSession(replace(config, turn_signals=turn_signals))
        return made[turn_signals]

    return session


def measure(policies: dict, scenario: str, episodes: int, seed: int, core: str = "fast", progress: bool = True,
            duration: float = 0.0, ego_origin: str = "south") -> dict:
    """Run every labelled policy on the same ``episodes`` seeds from ``seed``; per-episode records."""
    from road_runtime.progress import progress_over
    from road_sim_node.session import SimConfig

    sessions = _sessions(SimConfig(scenario=scenario, core=core, duration=duration, ego_origin=ego_origin,
                                   frame_every=0))  # no frames used
    results = {}
    for label, path in policies.items():
        actor = _policy_actor(path, scenario)
        results[label] = [_run_policy_episode(sessions, actor, seed + k, episode=k)
                          for k in progress_over(range(episodes), desc=f"behaviour {label}", unit="episode",
                                                 enabled=progress)]
    return results


def strip_seed(results: dict) -> int:
    """The first seed on which the policies' episodes differ (outcome, or who went first), else the first."""
    labels = list(results)
    for episodes in zip(*(results[label] for label in labels)):
        signatures = {(e.outcome, tuple((c.other_id, c.ego_first) for c in e.encounters)) for e in episodes}
        if len(signatures) > 1:
            return episodes[0].seed
    return results[labels[0]][0].seed


def key_frame_strip(policies: dict, scenario: str, seed: int, core: str = "fast", duration: float = 0.0,
                    ego_origin: str = "south") -> np.ndarray:
    """One row of BEV frames per policy on the same seed: evenly spaced steps and the last one
    (the impact frame after a crash), labelled with the step and the outcome (rgb8)."""
    import cv2

    from road_sim_node.session import SimConfig

    sessions = _sessions(SimConfig(scenario=scenario, core=core, duration=duration, ego_origin=ego_origin))
    rows = []
    for label, path in policies.items():
        frames = []
        record = _run_policy_episode(sessions, _policy_actor(path, scenario), seed,
                                     on_step=lambda s, r: frames.append((s.step_count, r.bev)))
        picks = sorted(set(np.linspace(0, len(frames) - 1, STRIP_FRAMES).round().astype(int)))
        tiles = []
        for index in picks:
            step, frame = frames[index]
            tile = np.ascontiguousarray(frame).copy()
            text = f"{label} t={step}s" + (f" {record.outcome}" if index == len(frames) - 1 else "")
            cv2.putText(tile, text, (4, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 2, cv2.LINE_AA)
            cv2.putText(tile, text, (4, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (20, 20, 20), 1, cv2.LINE_AA)
            tiles.append(tile)
        while len(tiles) < STRIP_FRAMES:
            tiles.append(np.full_like(tiles[0], 255))
        rows.append(np.concatenate(tiles, axis=1))
    return np.concatenate(rows, axis=0)


def write_png(image: np.ndarray, path) -> None:
    import cv2

    from road_runtime import atomic

    ok, encoded = cv2.imencode(".png", cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    if not ok:
        raise RuntimeError(f"could not encode {path} as PNG")
    atomic.write_bytes(path, encoded.tobytes())


def _percent(rate: dict) -> str:
    if not rate["n"]:
        return "n/a (no encounters)"
    return f"{rate['rate']:.0%} ({rate['k']}/{rate['n']}; 95% {rate['low']:.0%}-{rate['high']:.0%})"


def markdown(scenario: str, summaries: dict, seed: int, episodes: int) -> str:
    lines = [f"# Behaviour at conflict points: {scenario}", "",
             f"{episodes} episodes per policy, simulator seeds {seed}-{seed + episodes - 1} (the same for every "
             "policy). An encounter: the ego and a vehicle whose routes meet, both within "
             f"{ENCOUNTER_M:.0f} m of the point when the first reaches it; who may go first is the law's "
             "(kg/right_of_way.py). Intervals: Wilson 95 %.", "",
             "| policy | outcomes | yielded when it must | proceeded when it may | entered zone | time to enter (median) |",
             "|---|---|---|---|---|---|"]
    for label, summary in summaries.items():
        outcomes = ", ".join(f"{k} {v}" for k, v in sorted(summary["outcomes"].items()))
        median = summary["time_to_enter_s"]["median"]
        lines.append(f"| {label} | {outcomes} | {_percent(summary['yielded_when_it_must'])} | "
                     f"{_percent(summary['proceeded_when_it_may'])} | {summary['entered_zone']}/{summary['episodes']} | "
                     f"{'n/a' if median is None else f'{median:.1f} s'} |")
    lines += ["", "Right of way respected, by article:", "", "| policy | " + " | ".join(
        sorted({r for s in summaries.values() for r in s["by_rule"]})) + " |"]
    rules = sorted({r for s in summaries.values() for r in s["by_rule"]})
    lines.append("|---|" + "---|" * len(rules))
    for label, summary in summaries.items():
        lines.append(f"| {label} | " + " | ".join(
            _percent(summary["by_rule"][r]) if r in summary["by_rule"] else "-" for r in rules) + " |")
    return "\n".join(lines) + "\n"


def plot(scenario: str, summaries: dict, results: dict, path) -> None:
    """Yield / proceed rates with intervals, and the distribution of the time to enter."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from road_runtime import atomic

    figure, (rates_axis, time_axis) = plt.subplots(1, 2, figsize=(10, 3.8))
    labels = list(summaries)
    keys = (("yielded_when_it_must", "yields when it must"), ("proceeded_when_it_may", "proceeds when it may"))
    width = 0.8 / len(labels)
    for i, label in enumerate(labels):
        xs, heights, errors = [], [], [[], []]
        for j, (key, _) in enumerate(keys):
            rate = summaries[label][key]
            value = rate["rate"] if rate["rate"] is not None else 0.0
            xs.append(j + (i - (len(labels) - 1) / 2) * width)
            heights.append(value)
            # max(0, ...): at a rate of 0 or 1 the bound equals it up to rounding
            errors[0].append(max(0.0, value - rate["low"]) if rate["n"] else 0.0)
            errors[1].append(max(0.0, rate["high"] - value) if rate["n"] else 0.0)
        rates_axis.bar(xs, heights, width, yerr=errors, capsize=3, label=label)
        for x, (key, _) in zip(xs, keys):
            rates_axis.text(x, 0.01, f"n={summaries[label][key]['n']}", ha="center", va="bottom", fontsize=7)
    rates_axis.set_xticks(range(len(keys)), [name for _, name in keys])
    rates_axis.set_ylim(0, 1.05)
    rates_axis.set_ylabel("share of encounters")
    rates_axis.legend()
    times = [[e.entered_zone_s for e in results[label] if e.entered_zone_s is not None] for label in labels]
    if any(times):
        time_axis.hist([t or [np.nan] for t in times], bins=20, label=labels)
    time_axis.set_xlabel("time until the ego entered the " + ("junction" if scenario == "intersection" else "ring") + " [s]")
    time_axis.set_ylabel("episodes")
    time_axis.legend()
    figure.suptitle(f"{scenario}: behaviour where the law says who goes first")
    figure.tight_layout()
    atomic.write_figure(figure, path, dpi=110)
    plt.close(figure)


def write_report(policies: dict, scenario: str, episodes: int, seed: int, out, core: str = "fast",
                 strip_at: int | None = None, progress: bool = True, duration: float = 0.0,
                 ego_origin: str = "south") -> list:
    """Measure, then write ``behaviour_<scenario>.{json,md,png}`` and a key-frame strip into ``out``."""
    from pathlib import Path

    from road_runtime import atomic

    if episodes < 1:
        raise ValueError(f"episodes={episodes} is invalid: expected >= 1")
    missing = [str(p) for p in policies.values()
               if not str(p).startswith(SCRIPTED_PREFIX) and not Path(p).is_file()]
    if missing:
        raise ValueError(f"policy file(s) {', '.join(missing)} do not exist")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = measure(policies, scenario, episodes, seed, core=core, progress=progress, duration=duration,
                      ego_origin=ego_origin)
    summaries = {label: summarise(episodes_) for label, episodes_ in results.items()}
    stem = out / f"behaviour_{scenario}"
    atomic.write_json(stem.with_suffix(".json"), {
        "scenario": scenario, "seed": seed, "episodes": episodes, "core": core, "duration": duration,
        "ego_origin": ego_origin, "policies": {label: str(path) for label, path in policies.items()},
        "thresholds_m": {"path_overlap": PATH_OVERLAP_M, "reach": REACH_M, "ring_reach": RING_REACH_M,
                         "encounter": ENCOUNTER_M},
        "summary": summaries,
        "episodes_by_policy": {label: [episode_row(e) for e in eps] for label, eps in results.items()},
    })
    atomic.write_bytes(stem.with_suffix(".md"), markdown(scenario, summaries, seed, episodes).encode())
    plot(scenario, summaries, results, stem.with_suffix(".png"))
    chosen = strip_at if strip_at is not None else strip_seed(results)
    strip = out / f"strip_{scenario}_seed{chosen}.png"
    write_png(key_frame_strip(policies, scenario, chosen, core=core, duration=duration, ego_origin=ego_origin), strip)
    return [stem.with_suffix(".json"), stem.with_suffix(".md"), stem.with_suffix(".png"), strip]
