"""The graph a policy learns on or is evaluated against: simulator processes and in-process judges.

Each simulator runs in its own process and namespace, so several of them step side by side while
the learner waits; one judge node per namespace runs in the learner's process, on the executor of
the vector env (``road_policy_node.graph_env.GraphVecEnv``). ``road policy train`` hands
:func:`open_graph_env` to the learner (``road_policy_node.train.train``); ``road evaluate`` opens
the same graph.
"""

from __future__ import annotations

import os
import signal
import subprocess
import tempfile
from contextlib import ExitStack
from pathlib import Path

from road_policy_node.graph_env import SimulatorDied
from road_policy_node.train import TrainConfig


def _domain_env() -> dict:
    env = os.environ.copy()
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return env


class SimulatorProcesses:
    """``count`` sim nodes, each in its own process and namespace, each stepping ``config.envs_per_sim``
    environments; stopped on exit."""

    def __init__(self, config: TrainConfig, run_name: str, count: int, extra_params: dict | None = None):
        from road.graph import NodeSpec
        from road.launch import start_node_process

        self.namespaces = [f"/{run_name}/sim{i}" for i in range(count)]
        self.processes = []
        # stderr into files, not pipes: a pipe nobody reads fills after 64 KB of log lines and then
        # blocks the simulator mid-step, which a run of hundreds of thousands of steps would reach.
        self.logs = [tempfile.TemporaryFile(mode="w+", prefix="road-sim-") for _ in range(count)]
        for index, namespace in enumerate(self.namespaces):
            # frame_every 0: the judge needs only the impact frames, which are always drawn.
            params = {"scenario": config.scenario, "seed": config.seed * 100 + index, "core": config.core,
                      "density": config.density, "duration": config.duration, "ego_origin": config.ego_origin,
                      "turn_signals": config.turn_signals, "seed_pool": config.seed_pool,
                      "seed_pool_start": config.seed_pool_start, "run_id": f"{run_name}.sim{index}", "frame_every": 0,
                      "envs": config.envs_per_sim,
                      **(extra_params or {})}
            spec = NodeSpec("sim", "road_sim", namespace, params)
            self.processes.append(start_node_process(spec, env=_domain_env(), stdout=subprocess.DEVNULL,
                                                     stderr=self.logs[index], text=True))

    def check(self) -> None:
        for namespace, proc, log in zip(self.namespaces, self.processes, self.logs):
            if proc.poll() is not None:
                how = (f"was killed by {signal.Signals(-proc.returncode).name}" if proc.returncode < 0
                       else f"exited with code {proc.returncode}")
                log.seek(0)
                lines = [line for line in log.read()[-20_000:].splitlines() if line.strip()]
                last = f" (its last words: {lines[-1][-300:]})" if lines else ""
                raise SimulatorDied(f"simulator {namespace} (pid {proc.pid}) {how}{last}")

    def close(self) -> None:
        from road_runtime.processes import stop_children

        stop_children(self.processes, grace_s=10)
        for log in self.logs:
            log.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def resolve_backend(backend: str, scenario: str) -> str:
    from road_judge_node.backends import default_model_path

    if backend == "auto":
        return "vit" if Path(default_model_path(scenario)).is_file() else "rules"
    return backend


def build_graph_env(config: TrainConfig, namespaces: list[str], stack: ExitStack, reward_mode: str,
                    first_episodes: list[int] | None = None, health_check=None):
    """The vector env over ``namespaces`` with in-process judge nodes (one per namespace)."""
    import rclpy
    from rclpy.parameter import Parameter
    from rclpy.signals import SignalHandlerOptions

    from road_judge_node.node import JudgeNode
    from road_policy_node.graph_env import GraphVecEnv

    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    stack.callback(rclpy.try_shutdown, context=context)
    backend = resolve_backend(config.backend, config.scenario)
    judges = []
    for namespace in namespaces:
        judge = JudgeNode("road_judge", namespace=namespace, context=context, parameter_overrides=[
            Parameter("backend", value=backend), Parameter("scenarios", value=[config.scenario]),
            Parameter("kg_uri", value=config.kg_uri)])
        stack.callback(judge.destroy_node)
        judges.append(judge)
    env = GraphVecEnv(config.scenario, namespaces, config.reward_config(reward_mode),
                      verdict_timeout_s=config.verdict_timeout_s, context=context, extra_nodes=judges,
                      first_episodes=first_episodes, health_check=health_check, turn_signals=config.turn_signals,
                      envs_per_sim=config.envs_per_sim)
    stack.callback(env.close)
    return env, backend


def open_graph_env(config: TrainConfig, stack: ExitStack, first_episodes: list[int] | None = None):
    """What ``road policy train`` learns on: ``config.sims`` simulator processes, a judge for each,
    the vector env over them, all closed by ``stack``; returns (env, judge backend)."""
    run_name = f"train_{config.scenario}_{config.reward}_s{config.seed}_{os.getpid()}"
    sims = stack.enter_context(SimulatorProcesses(config, run_name, config.sims))
    return build_graph_env(config, sims.namespaces, stack, config.reward, first_episodes, sims.check)
