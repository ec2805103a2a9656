"""``road bench train``: PPO steps/s of ``road policy train`` through the graph against the limit.

The limit is ``road policy train``'s learner (SB3's PPO with ROAD's rollout,
``road_policy_node.per_simulator_ppo``) on the same driving environment in one process without the
graph: a :class:`road_policy_node.session_env.SessionDriveEnv` (the simulator session, the reward of ``road_policy_node.reward``, the rule
judge's liability at a crash, all in this process). The graph runs are what ``road policy train``
builds, minus its checkpoints and logs: simulator nodes in their own processes, the in-process
judges and the graph's vector environment, with 1 and with 2 simulators. All runs use the same
network, rollout length and PPO settings; each first runs one rollout and update untimed (process
start, discovery, kernel loading, torch's first calls), then they take turns, one rollout and
update each per round, for ``--rounds`` rounds (a machine whose load changes slows them alike). A
fourth configuration, the graph with 1 simulator on the torch policy's forward pass instead of the
numpy copy's, measures what that copy saves; with ``--envs-per-sim`` N > 1 (each simulator steps N
environments, commanded in one batch message per step, and the limit steps N in its process) a fifth,
the graph with 1 simulator of 1 environment, measures what the batches gain. Each run's wall time is also split into rollout
and update (SB3's ``train()``, as long with any number of simulators), which shows which of the
two holds a ratio back. The resident memory of every process is printed at the end.
Goals: graph with 1 simulator >= 0.8 of the limit; 2 simulators >= 1.6x one.
"""

from __future__ import annotations

import os
import sys
import time
from contextlib import ExitStack

from msgs_json.vocabulary import SCENARIOS
from road_runtime.processes import resident_mb

GRAPH_GOAL = 0.8
TWO_SIMS_GOAL = 1.6


def _ppo(env, config, numpy_forward: bool = True):
    from road_policy_node.attention import policy_kwargs
    from road_policy_node.graph_env import observation_layout
    from road_policy_node.per_simulator_ppo import PerSimulatorPPO

    vehicles, features = observation_layout(config.scenario, config.turn_signals)
    return PerSimulatorPPO("MlpPolicy", env, n_steps=config.n_steps // config.envs, learning_rate=config.learning_rate,
                           batch_size=config.batch_size, n_epochs=config.n_epochs, gamma=config.gamma, seed=config.seed,
                           policy_kwargs=policy_kwargs(config.policy_net, config.net_arch, vehicles, list(features),
                                                       config.share_extractor),
                           device="cpu", verbose=0, numpy_forward=numpy_forward)


class Run:
    """One configuration's PPO, timed one rollout and update at a time."""

    def __init__(self, name: str, model, config):
        self.name, self.model, self.config = name, model, config
        model.learn(total_timesteps=config.n_steps, reset_num_timesteps=True)  # untimed: first calls, discovery
        self.seconds, self.steps, self.update_seconds = 0.0, 0, 0.0
        train = model.train

        def timed_train() -> None:  # SB3's learn calls train() once per rollout: the update
            start = time.perf_counter()
            train()
            self.update_seconds += time.perf_counter() - start

        model.train = timed_train

    def round(self) -> None:
        before, start = self.model.num_timesteps, time.perf_counter()
        self.model.learn(total_timesteps=self.config.n_steps, reset_num_timesteps=False)
        self.seconds += time.perf_counter() - start
        self.steps += self.model.num_timesteps - before

    @property
    def steps_per_s(self) -> float:
        return self.steps / max(self.seconds, 1e-9)

    @property
    def ms_per_step(self) -> tuple[float, float]:
        """(rollout, update) wall time per PPO step [ms]: where a step's time goes."""
        steps = max(self.steps, 1)
        return 1000 * (self.seconds - self.update_seconds) / steps, 1000 * self.update_seconds / steps


def measure(scenario_config: dict, rounds: int) -> tuple[dict, dict]:
    """{name: (PPO steps/s, rollout ms, update ms per step)} of the limit and the graph with 1 and 2
    simulators, played in alternating rounds (a machine whose load changes slows them alike), and
    {process: resident MB} at the end."""
    from road.training_graph import SimulatorProcesses, build_graph_env
    from road_policy_node.per_simulator_ppo import InProcessSimulators
    from road_policy_node.reward import RewardConfig
    from road_policy_node.session_env import SessionDriveEnv
    from road_policy_node.train import TrainConfig
    from road_sim_node.session import SimConfig

    runs, pids = [], {}
    with ExitStack() as stack:
        limit_config = TrainConfig(sims=1, **scenario_config)
        # The same learner as the graph's (PerSimulatorPPO's rollout and numpy forward pass), over as
        # many in-process environments as one simulator of the graph steps.
        limit_sims = [SimConfig(scenario=limit_config.scenario, core=limit_config.core, seed=limit_config.seed + index,
                                frame_every=0, run_id=f"limit.env{index}") for index in range(limit_config.envs_per_sim)]
        env = InProcessSimulators([lambda sim=sim: SessionDriveEnv(sim, RewardConfig(mode=limit_config.reward))
                                   for sim in limit_sims])
        stack.callback(env.close)
        runs.append(Run("limit", _ppo(env, limit_config), limit_config))
        graphs = [("graph 1", 1, {}), ("graph 2", 2, {}), ("graph 1, torch forward", 1, {})]
        if limit_config.envs_per_sim > 1:  # what the batches gain, in the same rounds
            graphs.append(("graph 1, 1 environment", 1, {"envs_per_sim": 1}))
        for name, sims, change in graphs:
            config = TrainConfig(sims=sims, **{**scenario_config, **change})
            tag = name.split(",")[0].replace(" ", "_")
            processes = stack.enter_context(SimulatorProcesses(config, f"bench_{tag}_{len(runs)}_{os.getpid()}", sims))
            graph_env, _ = build_graph_env(config, processes.namespaces, stack, config.reward,
                                           health_check=processes.check)
            runs.append(Run(name, _ppo(graph_env, config, numpy_forward=not name.endswith("torch forward")), config))
            for index, process in enumerate(processes.processes):
                pids[f"simulator {len(runs) - 1}.{index}"] = process.pid
        for _ in range(rounds):
            for run in runs:
                run.round()
        memory = {name: resident_mb(pid) for name, pid in pids.items()}
        memory["learners and judges (this process)"] = resident_mb()
        return {run.name: (run.steps_per_s, *run.ms_per_step) for run in runs}, memory


def bench_train(args) -> int:
    from road_policy_node.train import TrainConfig, learner_settings

    learner_settings()  # as road policy train
    scenarios = list(SCENARIOS) if args.scenario == "both" else [args.scenario]
    rows = []
    for scenario in scenarios:
        print(f"[bench train] {scenario}: limit, graph with 1 and with 2 simulators, {args.rounds} alternating "
              f"rounds of {args.n_steps} steps ...", file=sys.stderr, flush=True)
        speeds, memory = measure(dict(scenario=scenario, reward="road", backend="rules", kg_uri="memory", core=args.core,
                                      n_steps=args.n_steps, seed=args.seed, policy_net=args.policy_net,
                                      envs_per_sim=args.envs_per_sim), args.rounds)
        rows.append((scenario, speeds, memory))
    print(f"PPO steps/s, {args.core} core, {args.policy_net} policy, rollout {args.n_steps}, rules judge, "
          f"{args.envs_per_sim} environment(s) per simulator (the limit: as many in one process); "
          f"load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"  {'scenario':<13} {'limit':>7} {'graph 1':>8} {'graph 2':>8} {'1/limit':>8} {'2/1':>6} "
          f"{'graph 1 torch':>14} {'numpy/torch':>12}")
    for scenario, speeds, _ in rows:
        limit, one, two, torch_one = (speeds[name][0] for name in ("limit", "graph 1", "graph 2", "graph 1, torch forward"))
        print(f"  {scenario:<13} {limit:>7.1f} {one:>8.1f} {two:>8.1f} {one / limit:>8.2f} {two / one:>6.2f} "
              f"{torch_one:>14.1f} {one / torch_one:>12.2f}   (goals: 1/limit >= {GRAPH_GOAL}, 2/1 >= {TWO_SIMS_GOAL})")
    if args.envs_per_sim > 1:
        print(f"batches: graph with 1 simulator of {args.envs_per_sim} environments against 1 simulator of 1 "
              f"(the same rollout of {args.n_steps} steps), PPO steps/s")
        for scenario, speeds, _ in rows:
            one, unbatched = speeds["graph 1"][0], speeds["graph 1, 1 environment"][0]
            print(f"  {scenario:<13} {unbatched:>7.1f} -> {one:>7.1f}  ({one / unbatched:.2f}x)")
    print("wall ms per PPO step, rollout + update; 'rollouts 2/1' is what two simulators gain on the rollout "
          "alone (the update is the learner's, and as long for either)")
    for scenario, speeds, _ in rows:
        cells = "  ".join(f"{name} {speeds[name][1]:.2f} + {speeds[name][2]:.2f}"
                          for name in ("limit", "graph 1", "graph 2"))
        print(f"  {scenario:<13} {cells}  rollouts 2/1 {speeds['graph 1'][1] / max(speeds['graph 2'][1], 1e-9):.2f}")
    print("resident memory at the end, MB")
    for scenario, _, memory in rows:
        print(f"  {scenario:<13} " + ", ".join(f"{name} {value:.0f}" for name, value in memory.items()))
    return 0
