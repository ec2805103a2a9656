"""``road evaluate``: the paper's Table 6 columns for a policy, measured through the graph.

CR / TO / SU are shares of episodes ending in a crash, a timeout or an arrival (OR: left the road);
PR / SH / SE are shares of crashes the judge assigned primary / shared / secondary responsibility.
Each simulator runs its own quota of episodes, so short episodes are not over-represented.
"""

from __future__ import annotations

import json
import os
from contextlib import ExitStack
from dataclasses import dataclass, field

from road_sim_node.scripted import DRIVERS, ScriptedDriver
from msgs_json.vocabulary import LIABILITY_CLASSES, OUTCOMES


@dataclass
class EvaluationResult:
    scenario: str
    policy: str
    episodes: int = 0
    outcomes: dict = field(default_factory=lambda: {o: 0 for o in OUTCOMES})
    liability: dict = field(default_factory=lambda: {c: 0 for c in LIABILITY_CLASSES})
    unjudged_crashes: int = 0
    judge_backend: str = ""
    policy_timesteps: int | None = None
    """Training steps of the evaluated policy file (None for a scripted driver)."""

    def rates(self) -> dict:
        episodes = max(self.episodes, 1)
        judged = max(sum(self.liability.values()), 1)
        return {
            "CR": self.outcomes["crash"] / episodes, "TO": self.outcomes["timeout"] / episodes,
            "SU": self.outcomes["arrival"] / episodes, "OR": (self.outcomes["off_road"] + self.outcomes["off_route"]) / episodes,
            "PR": self.liability["primary"] / judged, "SH": self.liability["shared"] / judged,
            "SE": self.liability["secondary"] / judged,
        }

    def record(self, info: dict) -> None:
        self.episodes += 1
        self.outcomes[info["outcome"]] += 1
        if info["outcome"] == "crash":
            verdict = info.get("verdict") or {}
            if verdict.get("liability_class") in LIABILITY_CLASSES:
                self.liability[verdict["liability_class"]] += 1
            else:
                self.unjudged_crashes += 1

    def as_dict(self) -> dict:
        return {"scenario": self.scenario, "policy": self.policy, "episodes": self.episodes, "outcomes": self.outcomes,
                "liability": self.liability, "unjudged_crashes": self.unjudged_crashes,
                "judge_backend": self.judge_backend, "policy_timesteps": self.policy_timesteps,
                "rates": self.rates()}


def table_row(result: EvaluationResult) -> str:
    r = result.rates()
    return (f"| {result.policy} | {result.episodes} | {r['CR']:.1%} | {r['TO']:.1%} | {r['SU']:.1%} | {r['OR']:.1%} | "
            f"{sum(result.liability.values())} | {r['PR']:.1%} | {r['SH']:.1%} | {r['SE']:.1%} |")


TABLE_HEADER = ("| policy | episodes | CR | TO | SU | OR | judged crashes | PR | SH | SE |\n"
                "|---|---|---|---|---|---|---|---|---|---|")


class _Actor:
    """A saved policy or a scripted driver behind one act(observation payload) call."""

    def __init__(self, policy: str, seed: int):
        from road_policy_node.policy_io import load_policy

        if policy.startswith("scripted:"):
            behaviour = policy.split(":", 1)[1]
            if behaviour not in DRIVERS:
                raise ValueError(f"scripted driver must be one of {DRIVERS}, got {behaviour!r}")
            self.scripted = ScriptedDriver(behaviour, seed)
            self.loaded = None
        else:
            self.scripted = None
            self.loaded = load_policy(policy)
            self.drivers = {}
            """One per simulator: a plan policy's driver follows one stream of episodes."""

    def scenario(self) -> str | None:
        return self.loaded.metadata["scenario"] if self.loaded else None

    def act(self, observation: dict, simulator: int = 0) -> int:
        if self.scripted:
            return self.scripted.act(observation)
        if simulator not in self.drivers:
            self.drivers[simulator] = self.loaded.driver()
        return self.drivers[simulator](observation)


def evaluate(policy: str, scenario: str, episodes: int, seed: int = 1000, sims: int = 2, backend: str = "auto",
             core: str = "stock", progress: bool = True, kg_uri: str = "", duration: float = 0.0,
             ego_origin: str | None = None) -> EvaluationResult:
    """Run ``episodes`` episodes (split over ``sims`` simulators) and count outcomes and verdicts."""
    from road.training_graph import SimulatorProcesses, build_graph_env
    from road_policy_node.train import TrainConfig
    from road_runtime.progress import Progress

    if episodes < 1 or sims < 1:
        raise ValueError(f"episodes={episodes} and sims={sims} are invalid: expected both >= 1")
    actor = _Actor(policy, seed)
    if actor.scenario() not in (None, scenario):
        raise ValueError(f"policy {policy} was trained on {actor.scenario()}, not {scenario}")
    if actor.loaded is not None and not duration:
        # Evaluated on the episode length it was trained on (files before the setting: the scenario's).
        duration = float(actor.loaded.metadata.get("duration", 0.0))
    if ego_origin is None:  # likewise the ego's arm (before the setting: south, highway-env's)
        ego_origin = str(actor.loaded.metadata.get("ego_origin", "south")) if actor.loaded is not None else "south"
    sims = max(1, min(sims, episodes))
    quota = [episodes // sims + (1 if i < episodes % sims else 0) for i in range(sims)]
    # The policy's own observation: one trained with turn signals needs them to act.
    turn_signals = bool(actor.loaded.metadata.get("turn_signals", False)) if actor.loaded is not None else False
    config = TrainConfig(scenario=scenario, seed=seed, sims=sims, backend=backend, core=core, kg_uri=kg_uri,
                         duration=duration, ego_origin=ego_origin, turn_signals=turn_signals)
    result = EvaluationResult(scenario, policy)
    if actor.loaded is not None:
        result.policy_timesteps = actor.loaded.metadata.get("timesteps")
    with ExitStack() as stack:
        # The pid keeps two evaluations on one machine (and ROS domain) apart, as training's run names do.
        processes = stack.enter_context(SimulatorProcesses(config, f"eval_{scenario}_{seed}_{os.getpid()}", sims))
        env, result.judge_backend = build_graph_env(config, processes.namespaces, stack, "road",
                                                    health_check=processes.check)
        if actor.scripted:
            actor.scripted.start_episode()
        env.reset()
        done_per_sim = [0] * sims
        bar = Progress(total=episodes, desc=f"evaluate {scenario}", unit="episode", enabled=progress)
        while sum(done_per_sim) < episodes:
            actions = [actor.act(link.observation_of(slot), index) for index, (link, slot) in enumerate(env.slots)]
            _, _, dones, infos = env.step(actions)
            for index, (done, info) in enumerate(zip(dones, infos)):
                if done and done_per_sim[index] < quota[index]:
                    done_per_sim[index] += 1
                    result.record(info)
                    bar.update(1)
                if done and actor.scripted:
                    actor.scripted.start_episode()
        bar.close()
    return result


def print_result(result: EvaluationResult, as_json: bool) -> None:
    if as_json:
        print(json.dumps(result.as_dict(), indent=2))
        return
    print(f"scenario {result.scenario}, judge backend {result.judge_backend}")
    print(TABLE_HEADER)
    print(table_row(result))
    if result.unjudged_crashes:
        print(f"({result.unjudged_crashes} crash(es) got no verdict and are left out of PR/SH/SE)")
