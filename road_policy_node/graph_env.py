"""The learner's side of the graph: gymnasium and SB3 vector environments over ROAD's topics.

Each simulator namespace is reached through a :class:`SimLink` (one small node in that namespace).
A step sends one action and completes when the simulator's observation for the next step has
arrived and, if the ego crashed, the judge's verdict on that collision. If no verdict arrives within
``verdict_timeout_s`` the step closes with a fallback — the rule backend on the collision event, or
the baseline penalty — which is logged and counted (``SimLink.fallbacks``).

:class:`GraphDriveEnv` is a ``gymnasium.Env`` over one namespace (it passes SB3's ``check_env``);
:class:`GraphVecEnv` drives several namespaces at once (actions are sent to all simulators before
waiting, so simulator processes run side by side) as an SB3 ``VecEnv``.
"""

from __future__ import annotations

import functools
import time

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from msgs_json import topics
from road_policy_node.lockstep import LockStepClient
from road_policy_node.per_simulator_ppo import step_info
from road_runtime.ros_support import MessageGate, expected_node
from road_policy_node.reward import RewardConfig, reward_terms
from road_sim_node.session import SimConfig, make_env

FALLBACKS = ("rules", "baseline")


@functools.cache
def observation_layout(scenario: str, turn_signals: bool = False) -> tuple[int, tuple[str, ...]]:
    """(vehicles, features) of the scenario's Kinematics table, read off the simulator's environment."""
    env = make_env(SimConfig(scenario=scenario, turn_signals=turn_signals))
    return int(env.observation_space.shape[0]), tuple(env.observation_type.features)


@functools.cache
def scenario_spaces(scenario: str, turn_signals: bool = False) -> tuple[gym.spaces.Box, gym.spaces.Discrete]:
    """Observation and action spaces of a scenario (SimConfig.turn_signals: two more columns),
    read off the simulator's own environment."""
    env = make_env(SimConfig(scenario=scenario, turn_signals=turn_signals))
    size = int(np.prod(env.observation_space.shape))
    # Flat: SB3's MLP policies expect a vector (check_env warns about a 2-D table); the attention
    # extractor folds it back into rows (observation_layout).
    observation_space = gym.spaces.Box(low=-np.inf, high=np.inf, shape=(size,), dtype=np.float32)
    return observation_space, gym.spaces.Discrete(int(env.action_space.n))


@functools.cache
def scenario_action_names(scenario: str) -> tuple[str, ...]:
    """The scenario's action names by index (road/observation's ``action_names``)."""
    env = make_env(SimConfig(scenario=scenario))
    return tuple(env.action_type.actions[k] for k in sorted(env.action_type.actions))


def flat_observation(observation: dict) -> np.ndarray:
    """The policy's input: the road/observation Kinematics table as one float32 vector."""
    return np.asarray(observation["observation"], dtype=np.float32).reshape(-1)


FIRST_RESET_RESEND_S = 5.0
"""How long a link's first reset may go unanswered before it is sent again (a first reset can
take seconds: the vector core compiles its kernels on first use)."""


class StepTimeout(TimeoutError):
    pass


class SimulatorDied(RuntimeError):
    """A simulator process behind the env exited (killed, or crashed): what a ``health_check`` raises."""


class SimLink:
    """One simulator namespace for the learner: the lock-step client there (batched: commands to
    the simulator's ``envs`` environments go out together at :meth:`flush`), the collision events
    (for the rule fallback) and the reward of each step. Methods take the environment (``env``,
    default 0)."""

    render_mode = None  # SB3's VecEnv asks every sub-environment; frames go to the judge, not to a screen

    def __init__(self, context, namespace: str, reward: RewardConfig, verdict_timeout_s: float, fallback: str,
                 rule_judge=None, name: str = "road_policy", judge: str = "road_judge", features: tuple | None = None,
                 envs: int = 1):
        import rclpy

        if fallback not in FALLBACKS:
            raise ValueError(f"fallback must be one of {FALLBACKS}, got {fallback!r}")
        self.node = rclpy.create_node(name, namespace=namespace or None, context=context)
        self.namespace = namespace or "/"
        self.reward = reward
        self.verdict_timeout_s = verdict_timeout_s
        self.fallback = fallback
        self.rule_judge = rule_judge
        self.gate = MessageGate(self.node)
        # Verdicts count only from the judge of this namespace; any other node's are rejected and counted.
        self.judge_node = expected_node(self.node, judge, "judge")
        self.client = LockStepClient(self.node, self.gate, verdict_timeout_s, judge_node=self.judge_node, envs=envs)
        self.envs = envs
        self.gate.subscribe(topics.COLLISION, self._on_collision)
        self.collisions: dict[str, dict] = {}
        self.fallbacks = 0
        self.resets_resent = 0
        self._first_resets: dict[int, tuple[float, int | None]] = {}
        """env -> (when it was sent, its seed) of its first reset while no observation has come yet."""
        self._answered_once: set[int] = set()
        self.features = tuple(features) if features is not None else None
        """The table's columns the learner was built for; a simulator publishing others is an error."""

    def _on_collision(self, collision: dict) -> None:
        self.collisions[collision["collision_id"]] = collision

    @property
    def observation(self) -> dict | None:
        """Environment 0's observation that answers its last command (None until it arrives)."""
        return self.client.observation

    def observation_of(self, env: int) -> dict | None:
        return self.client.states[env].observation

    # --- commands ------------------------------------------------------------------------
    def connected(self) -> bool:
        return self.client.connected()

    def send_reset(self, seed: int | None = None, env: int = 0) -> None:
        self._forget_collision(env)
        if env not in self._answered_once:
            self._first_resets[env] = (time.monotonic(), seed)
        self.client.send_reset(self.client.states[env].episode + 1, seed, env)

    def send_step(self, action: int, env: int = 0) -> None:
        self._forget_collision(env)
        self.client.send_step(action, env)

    def flush(self) -> None:
        """Send the commands given since the last flush, one message for all environments."""
        self.client.flush()

    def _forget_collision(self, env: int) -> None:
        observation = self.client.states[env].observation
        if observation is not None and observation["collision_id"]:
            self.collisions.pop(observation["collision_id"], None)

    def resend_unanswered_first_reset(self) -> None:
        """Send a first reset again if no answer came within FIRST_RESET_RESEND_S.

        A subscriber to the actions is what the link waits for before its first reset. The
        simulator can then take the reset before its observation publisher has matched this
        link's subscriber, and a volatile topic does not deliver to a subscriber matched later.
        That answer is lost; so is the reset, in effect (a full test run once waited 60 s for a
        first reset, which this race would explain; not confirmed). The resend names the same
        episode and seed, so a simulator that took both resets answers the same first observation
        twice, and the second one is dropped as stale."""
        resent = False
        for env, (sent_at, seed) in list(self._first_resets.items()):
            if self.observation_of(env) is not None:
                self._answered_once.add(env)
                del self._first_resets[env]
            elif time.monotonic() - sent_at >= FIRST_RESET_RESEND_S:
                self.resets_resent += 1
                self.node.get_logger().warning(
                    f"the simulator in {self.namespace} did not answer the first reset{f' of environment {env}' if self.envs > 1 else ''} "
                    f"within {FIRST_RESET_RESEND_S:.0f}s; sending it again (resent: {self.resets_resent})")
                self._first_resets[env] = (time.monotonic(), seed)
                self.client.send_reset(self.client.states[env].episode, seed, env)
                resent = True
        if resent:
            self.flush()

    # --- completion ----------------------------------------------------------------------
    def ready(self, env: int = 0) -> bool:
        observation = self.observation_of(env)
        if observation is None:
            return False
        if observation["outcome"] != "crash" or self.reward.mode == "baseline":
            return True
        return self.client.verdicts.settled(observation["collision_id"])

    def result(self, env: int = 0) -> tuple[np.ndarray, float, bool, bool, dict]:
        observation = self.observation_of(env)
        if self.features is not None and tuple(observation["features"]) != self.features:
            raise ValueError(f"the simulator in {self.namespace} observes {observation['features']}, the learner expects "
                             f"{list(self.features)}: start both with the same turn_signals setting")
        outcome = observation["outcome"]
        # Not "episode": SB3 reserves that key for Monitor statistics.
        info = {"outcome": outcome, "sim_episode": observation["episode"], "sim_step": observation["step"],
                "collision_id": observation["collision_id"]}
        ratio = None
        if outcome == "crash":
            ratio, info["verdict"], info["verdict_source"] = self._crash_liability(observation["collision_id"])
        terms = reward_terms(observation["reward_terms"], outcome, ratio, self.reward)
        info["reward_terms"] = terms
        return flat_observation(observation), float(terms["total"]), bool(observation["terminated"]), bool(observation["truncated"]), info

    def _crash_liability(self, collision_id: str | None) -> tuple[float | None, dict | None, str]:
        verdict = self.client.verdicts.get(collision_id)
        if verdict is not None and verdict["error"] is None:
            return verdict["liability_ratio"], verdict, "judge"
        if self.reward.mode == "baseline":
            return None, verdict, "baseline"
        self.fallbacks += 1
        reason = verdict["error"] if verdict else f"no verdict within {self.verdict_timeout_s}s"
        collision = self.collisions.get(collision_id) if collision_id else None
        if self.fallback == "rules" and self.rule_judge is not None and collision is not None:
            try:
                fields = self.rule_judge.judge(collision).verdict_fields()
            except Exception as exc:  # noqa: BLE001 - undetermined (AHP Art. 67) or a KG failure: no ratio
                reason = f"{reason}; the rule backend gave none either ({type(exc).__name__}: {str(exc)[:200]})"
            else:
                self.node.get_logger().warning(f"{collision_id}: {reason}; using the rule backend "
                                               f"({fields['liability_class']}); fallbacks so far: {self.fallbacks}")
                return fields["liability_ratio"], {"backend": "rules", **fields}, "rules-fallback"
        self.node.get_logger().warning(f"{collision_id}: {reason}; using the baseline penalty "
                                       f"(ratio 1); fallbacks so far: {self.fallbacks}")
        return 1.0, None, "baseline-fallback"

    def close(self) -> None:
        self.node.destroy_node()


class _Graph:
    """One rclpy Context and executor shared by the links of an environment (and any extra nodes)."""

    def __init__(self, context=None, extra_nodes=(), health_check=None):
        import rclpy
        from rclpy.signals import SignalHandlerOptions

        self.health_check = health_check
        """Called about once a second while waiting; raises when a simulator process has died."""
        from road_runtime.executor import executor_class

        executor_type = executor_class()  # before the context: a bad ROAD_EXECUTOR leaves nothing to clean up
        self.rclpy = rclpy
        self.owns_context = context is None
        if context is None:
            context = rclpy.Context()
            rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
        self.context = context
        self.executor = executor_type(context=context)
        for node in extra_nodes:
            self.executor.add_node(node)

    def add(self, node) -> None:
        self.executor.add_node(node)

    def spin_until(self, condition, timeout_s: float, what: str) -> None:
        deadline = time.monotonic() + timeout_s
        next_check = time.monotonic() + 1.0
        while not condition():
            self.executor.spin_once(timeout_sec=0.01)
            if self.health_check is not None and time.monotonic() > next_check:
                self.health_check()  # a dead simulator is named at once, not after the step timeout
                next_check = time.monotonic() + 1.0
            if time.monotonic() > deadline:
                raise StepTimeout(f"{what} did not complete within {timeout_s:.0f}s (is the simulator running?)")

    def close(self, links=()) -> None:
        """Executor first, then the links' nodes, then the context (the order of ``road.launch``)."""
        self.executor.shutdown(timeout_sec=1.0)
        for link in links:
            link.close()
        if self.owns_context:
            self.rclpy.try_shutdown(context=self.context)


def _answered(link: SimLink, env: int = 0) -> bool:
    """Whether ``link``'s environment ``env`` has answered its last command; sends what is queued
    and resends a lost first reset."""
    link.flush()
    link.resend_unanswered_first_reset()
    return link.ready(env)


def _rule_judge_or_none(fallback: str):
    if fallback != "rules":
        return None
    try:
        from kg.judge import RuleJudge
    except ImportError:
        return None
    return RuleJudge.in_memory()


class GraphDriveEnv(gym.Env):
    """One simulator namespace as a gymnasium environment."""

    metadata = {"render_modes": []}

    def __init__(self, scenario: str, namespace: str = "", reward: RewardConfig | None = None,
                 verdict_timeout_s: float = 2.0, fallback: str = "rules", step_timeout_s: float = 60.0,
                 context=None, extra_nodes=(), turn_signals: bool = False):
        super().__init__()
        self.observation_space, self.action_space = scenario_spaces(scenario, turn_signals)
        self.graph = _Graph(context, extra_nodes)
        self.link = SimLink(self.graph.context, namespace, reward or RewardConfig(), verdict_timeout_s, fallback,
                            _rule_judge_or_none(fallback), features=observation_layout(scenario, turn_signals)[1])
        self.graph.add(self.link.node)
        self.step_timeout_s = step_timeout_s
        self.graph.spin_until(self.link.connected, step_timeout_s, f"discovery of the simulator in {self.link.namespace}")

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.link.send_reset(seed)
        self.graph.spin_until(lambda: _answered(self.link), self.step_timeout_s, f"reset of {self.link.namespace}")
        observation, _, _, _, info = self.link.result()
        return observation, info

    def step(self, action):
        self.link.send_step(int(action))
        self.graph.spin_until(lambda: _answered(self.link), self.step_timeout_s, f"step of {self.link.namespace}")
        return self.link.result()

    def close(self) -> None:
        self.graph.close([self.link])


class GraphVecEnv(VecEnv):
    """Several simulator namespaces feeding one learner; steps run side by side. Each simulator
    steps ``envs_per_sim`` environments (its ``envs``): the vector env's environment ``i`` is
    environment ``i % envs_per_sim`` of simulator ``i // envs_per_sim``, and the commands to one
    simulator's environments go out as one batch."""

    def __init__(self, scenario: str, namespaces: list[str], reward: RewardConfig | None = None,
                 verdict_timeout_s: float = 2.0, fallback: str = "rules", step_timeout_s: float = 60.0,
                 context=None, extra_nodes=(), first_episodes: list[int] | None = None, health_check=None,
                 turn_signals: bool = False, envs_per_sim: int = 1):
        self.graph = _Graph(context, extra_nodes, health_check)
        rule_judge = _rule_judge_or_none(fallback)
        features = observation_layout(scenario, turn_signals)[1]
        self.links = [SimLink(self.graph.context, ns, reward or RewardConfig(), verdict_timeout_s, fallback, rule_judge,
                              features=features, envs=envs_per_sim)
                      for ns in namespaces]
        self.slots = [(link, env) for link in self.links for env in range(envs_per_sim)]
        """(simulator link, its environment) of each of this vector env's environments."""
        for (link, env), first in zip(self.slots, first_episodes or []):
            link.client.states[env].episode = first - 1  # a resumed run continues the episode numbering (and seeds)
        for link in self.links:
            self.graph.add(link.node)
        observation_space, action_space = scenario_spaces(scenario, turn_signals)
        super().__init__(len(self.slots), observation_space, action_space)  # reads get_attr: links first
        self.step_timeout_s = step_timeout_s
        self.graph.spin_until(lambda: all(link.connected() for link in self.links), step_timeout_s,
                              f"discovery of the simulators in {namespaces}")
        self._actions = None

    def _ready(self, indices) -> list[int]:
        """Those of ``indices`` whose environment has answered its last command, once every link has
        sent what is queued and resent a lost first reset (once per link, not per environment)."""
        for link in self.links:
            link.flush()
            link.resend_unanswered_first_reset()
        return [i for i in indices if self.slots[i][0].ready(self.slots[i][1])]

    def _wait(self, indices, what: str) -> None:
        indices = list(indices)
        self.graph.spin_until(lambda: len(self._ready(indices)) == len(indices), self.step_timeout_s, what)

    def _flush(self) -> None:
        for link in self.links:
            link.flush()

    def reset(self):
        for index, (link, env) in enumerate(self.slots):
            link.send_reset(self._seeds[index], env)
        self._wait(range(self.num_envs), "reset")
        self._reset_seeds()
        return np.stack([self.take_reset(index) for index in range(self.num_envs)])

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions
        for (link, env), action in zip(self.slots, actions):
            link.send_step(int(action), env)
        self._flush()

    def step_wait(self):
        self._wait(range(self.num_envs), "step")
        observations, rewards, dones, infos = [], [], [], []
        for index in range(self.num_envs):
            observation, reward, terminated, truncated, info = self.take_step(index)
            observations.append(observation)
            rewards.append(reward)
            dones.append(terminated or truncated)
            infos.append(info)
        finished = [index for index, done in enumerate(dones) if done]
        for index in finished:
            self.send_reset_to(index)
        if finished:
            self._wait(finished, "reset")
            for index in finished:
                observations[index] = self.take_reset(index)
        return np.stack(observations), np.array(rewards, dtype=np.float32), np.array(dones), infos

    # --- one environment at a time: road_policy_node.per_simulator_ppo acts on each as it answers ---
    acts_per_simulator = True
    """Offers the calls below, so a learner need not wait for every simulator before it acts."""

    def send_step_to(self, index: int, action: int) -> None:
        """Queue a step for environment ``index``: it goes out with its simulator's next batch, at
        the next ``wait_for_any``."""
        link, env = self.slots[index]
        link.send_step(int(action), env)

    def send_reset_to(self, index: int) -> None:
        link, env = self.slots[index]
        link.send_reset(env=env)

    def wait_for_any(self, indices: list[int]) -> list[int]:
        """Those of ``indices`` whose environment has answered its last command (at least one),
        once the queued commands are sent."""
        ready = self._ready(indices)
        if not ready:
            self.graph.spin_until(lambda: bool(self._ready(indices)), self.step_timeout_s,
                                  f"step of any of {sorted({self.slots[i][0].namespace for i in indices})}")
            ready = self._ready(indices)
        return ready

    def take_step(self, index: int) -> tuple[np.ndarray, float, bool, bool, dict]:
        """The answer to a step: (observation, reward, terminated, truncated, info), as ``step_wait``
        gives it for one environment except that a finished episode's observation is its last one
        (no reset is sent: ``send_reset_to`` then ``take_reset``)."""
        link, env = self.slots[index]
        observation, reward, terminated, truncated, info = link.result(env)
        return observation, reward, terminated, truncated, step_info(info, observation, terminated, truncated)

    def take_reset(self, index: int) -> np.ndarray:
        link, env = self.slots[index]
        observation, _, _, _, self.reset_infos[index] = link.result(env)
        return observation

    def close(self) -> None:
        self.graph.close(self.links)

    def get_attr(self, attr_name, indices=None):
        return [getattr(self.slots[i][0], attr_name) for i in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None) -> None:
        for i in self._get_indices(indices):
            setattr(self.slots[i][0], attr_name, value)

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        return [getattr(self.slots[i][0], method_name)(*method_args, **method_kwargs) for i in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._get_indices(indices)]
