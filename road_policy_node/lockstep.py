"""Steering a simulator in lock-step: the one protocol client, the one verdict wait, the driving loop.

:class:`LockStepClient` speaks ROAD's lock-step protocol with one simulator (a command out, then the
observation that answers it) and keeps the judge's verdicts there in a :class:`VerdictWait`. The
driving loop of every node that steers the simulator, scripted or learned (:class:`LockStepDriver`),
and the learner's environment (``road_policy_node.graph_env.SimLink``) are built on it; the demo's
monitor waits for verdicts with the same :class:`VerdictWait`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from rcl_interfaces.msg import IntegerRange, ParameterDescriptor
from rclpy.node import Node

from msgs_json import codec, topics
from road_runtime.ros_support import MessageGate, declare_seconds, expected_node, steady_timer


class VerdictWait:
    """The judge's verdicts by collision id, and how long a crash waits for its verdict."""

    KEPT = 256
    """Most verdicts kept: beyond it the oldest go (late verdicts of crashes nobody waits for any more)."""

    def __init__(self, timeout_s: float):
        self.timeout_s = timeout_s
        self.verdicts: dict[str, dict] = {}
        self._waiting_since: dict[str, float] = {}
        """Collision id -> monotonic time its wait began."""

    def add(self, verdict: dict) -> None:
        self.verdicts[verdict["collision_id"]] = verdict
        if len(self.verdicts) > self.KEPT:
            del self.verdicts[next(iter(self.verdicts))]

    def get(self, collision_id: str | None) -> dict | None:
        return self.verdicts.get(collision_id) if collision_id else None

    def arrived(self, collision_id: str) -> bool:
        return collision_id in self.verdicts

    def start(self, collision_id: str) -> None:
        """Begin the wait for this collision's verdict (a second call keeps the first start)."""
        self._waiting_since.setdefault(collision_id, time.monotonic())

    def settled(self, collision_id: str | None) -> bool:
        """Whether waiting is over: no collision, its verdict has arrived, or ``timeout_s`` has passed
        since the wait began (it begins now if it had not)."""
        if collision_id is None or collision_id in self.verdicts:
            return True
        self.start(collision_id)
        return time.monotonic() - self._waiting_since[collision_id] > self.timeout_s

    def forget(self, collision_id: str | None) -> None:
        """Drop one collision's verdict and wait (its step has been answered)."""
        if collision_id:
            self.verdicts.pop(collision_id, None)
            self._waiting_since.pop(collision_id, None)

    def clear(self) -> None:
        """Forget every verdict and wait (late or duplicated verdicts of earlier steps are no use)."""
        self.verdicts.clear()
        self._waiting_since.clear()


@dataclass
class EnvironmentState:
    """Where one of the simulator's environments is in the lock-step protocol, as the steering side sees it."""

    episode: int = -1
    """The episode of the last reset."""
    expected: tuple[int, int] | None = None
    """(episode, step) of the observation that answers the last command."""
    observation: dict | None = None
    """The observation that answers the last command (None until it arrives)."""


class LockStepClient:
    """ROAD's lock-step protocol with the simulator of ``node``'s namespace, from the steering side.

    Each command (reset to an episode, or one step with an action) names the episode and step it
    answers; only the observation that answers the last command is taken (``observation``, None
    until it arrives): late, duplicated or foreign observations are dropped. ``on_observation`` and
    ``on_verdict`` are called with each observation taken and each verdict received.

    Two transports. By default commands go out one by one (road/action) to the simulator's
    environment 0 and each command forgets the verdicts of earlier steps. With ``envs`` (a number)
    the client steers that many of the simulator's environments (``road_sim_node.node``'s ``envs``):
    ``send_reset``/``send_step`` name the environment and are queued, :meth:`flush` sends what is
    queued as one road/action_batch, and the road/observation_batch that answers it fills each
    environment's ``observation``; a command forgets the verdict of its own environment's last crash.
    """

    def __init__(self, node: Node, gate: MessageGate, verdict_timeout_s: float, on_observation=None, on_verdict=None,
                 judge_node: str | None = None, envs: int | None = None):
        self.node = node
        self.gate = gate
        self.batched = envs is not None
        self.action_pub = gate.publisher(topics.ACTION_BATCH if self.batched else topics.ACTION)
        self.verdicts = VerdictWait(verdict_timeout_s)
        self.states = [EnvironmentState() for _ in range(envs or 1)]
        self._queued: list[dict] = []
        self._on_observation = on_observation
        self._on_verdict = on_verdict
        if self.batched:
            gate.subscribe(topics.OBSERVATION_BATCH, self._take_batch)
        else:
            gate.subscribe(topics.OBSERVATION, self._take_observation)
        # Verdicts count only from ``judge_node`` (a fully qualified node name) when given; any
        # other publisher's are rejected and counted by the gate.
        gate.subscribe(topics.VERDICT, self._take_verdict, only_from=judge_node)

    # Environment 0, for the one-environment drivers.
    @property
    def episode(self) -> int:
        return self.states[0].episode

    @property
    def expected(self) -> tuple[int, int] | None:
        return self.states[0].expected

    @property
    def observation(self) -> dict | None:
        return self.states[0].observation

    def connected(self) -> bool:
        """Something listens to the commands (not necessarily a simulator)."""
        return self.action_pub.get_subscription_count() > 0

    def simulator_listening(self) -> bool:
        """A listener to the commands *and* a publisher of observations: another listener on the
        action topic alone is not a simulator, and a reset sent to it would be lost."""
        answers = topics.OBSERVATION_BATCH if self.batched else topics.OBSERVATION
        return self.connected() and self.node.count_publishers(answers.name) > 0

    def send_reset(self, episode: int, seed: int | None = None, env: int = 0) -> None:
        self.states[env].episode = episode
        self._expect(env, episode, 0)
        self._send(env, {"command": "reset", "episode": episode, "step": 0, "seed": seed})

    def send_step(self, action: int, env: int = 0) -> None:
        state = self.states[env]
        step = state.observation["step"]
        self._expect(env, state.episode, step + 1)
        self._send(env, {"command": "step", "episode": state.episode, "step": step, "action": int(action)})

    def flush(self) -> None:
        """Send the queued commands as one batch (batched transport; nothing queued: nothing sent)."""
        if self._queued:
            commands, self._queued = self._queued, []
            self.gate.publish(self.action_pub, topics.ACTION_BATCH, {"commands": commands})

    def _send(self, env: int, command: dict) -> None:
        if self.batched:
            self._queued = [queued for queued in self._queued if queued["env"] != env]  # the newer command wins
            self._queued.append(codec.stamped(topics.ACTION.schema, {**command, "env": env}))
        else:
            self.gate.publish(self.action_pub, topics.ACTION, command)

    def _expect(self, env: int, episode: int, step: int) -> None:
        state = self.states[env]
        if self.batched:
            self.verdicts.forget(state.observation["collision_id"] if state.observation else None)
        else:
            self.verdicts.clear()
        state.expected = (episode, step)
        state.observation = None

    def _take_observation(self, observation: dict, env: int = 0) -> None:
        state = self.states[env]
        if state.expected != (observation["episode"], observation["step"]):
            return
        state.observation = observation
        if self._on_observation is not None:
            self._on_observation(observation)

    def _take_batch(self, batch: dict) -> None:
        for observation in batch["observations"]:
            env = observation.get("env", 0)
            if env < len(self.states):  # an environment this client does not steer: not its answer
                self._take_observation(observation, env)

    def _take_verdict(self, verdict: dict) -> None:
        self.verdicts.add(verdict)
        if self._on_verdict is not None:
            self._on_verdict(verdict)


class LockStepDriver(Node):
    """Resets, answers every observation with one action naming its step, reports each episode.

    Subclasses choose actions (``choose_action``). With ``episodes`` > 0 the node marks itself
    finished afterwards, which ends a launched graph. After a crash, while a judge publishes
    verdicts, the next reset waits for the crash's verdict (up to ``verdict_wait_s``), as the
    trainer's environment does: the episode line then says who was responsible, and the
    simulator's reset does not compete with the judge for the CPU while it decides.

    Lost or overridden commands are recovered, not waited on forever: when the simulator has not
    answered the last command within ``response_timeout_s`` (its reset was lost because another
    node subscribed to the action topic first, or a foreign reset moved the simulator to another
    episode, so every step of ours is stale), the driver sends its episode's reset again. The
    interrupted episode is not counted.

    Verdicts count only from the judge node the driver expects (parameter ``judge``, a node name
    relative to the driver's namespace or absolute); a verdict from any other node is rejected
    and counted, never used.
    """

    def __init__(self, node_name: str, **kwargs):
        super().__init__(node_name, **kwargs)
        self.episodes_wanted = self.declare_parameter(
            "episodes", 0, ParameterDescriptor(description="episodes to drive (0 = until stopped)",
                                               integer_range=[IntegerRange(from_value=0, to_value=10**9, step=1)],
                                               read_only=True)
        ).value
        self.first_episode = self.declare_parameter(
            "first_episode", 0, ParameterDescriptor(description="number of the first episode to request", read_only=True)).value
        self.verdict_wait_s = declare_seconds(
            self, "verdict_wait_s", 2.0, "after a crash, how long the next reset waits for the judge's verdict (0: no "
            "wait; no wait either when no judge publishes verdicts); keep it above the judge's frame_wait_s (1 s) so "
            "its error verdicts still arrive", 60.0)
        self.response_timeout_s = declare_seconds(
            self, "response_timeout_s", 5.0, "how long to wait for the simulator's answer to a command before "
            "sending the current episode's reset again (a lost or overridden reset)", 600.0)
        judge = self.declare_parameter("judge", "road_judge", ParameterDescriptor(
            description="the judge node whose verdicts count (relative to this node's namespace, or absolute); "
                        "verdicts of other nodes are rejected", read_only=True)).value
        self.judge_node = expected_node(self, judge, "judge")
        self.gate = MessageGate(self)
        self.client = LockStepClient(self, self.gate, self.verdict_wait_s, on_observation=self.on_observation,
                                     on_verdict=self.on_verdict, judge_node=self.judge_node)
        self.gate.subscribe(topics.EPISODE, self.on_episode)
        self.episodes_done = 0
        self.outcomes: dict[str, int] = {}
        self.episode_log: list[dict] = []
        self.finished = False
        self.verdicts_missed = 0
        """Crashes whose verdict did not arrive within ``verdict_wait_s`` (a judge down or overloaded)."""
        self.awaiting_verdict: str | None = None
        """The collision id whose verdict the next reset waits for."""
        self.episode = self.first_episode
        self.resets_resent = 0
        self._last_command_s: float | None = None
        """Monotonic time of the last command still waiting for the simulator's answer."""
        self._final_observation: dict | None = None
        """The last observation of the episode, while its episode message is awaited."""
        self._started = False
        self._start_timer = steady_timer(self, 0.1, self._start_when_connected)
        steady_timer(self, 0.05, self._give_up_waiting)
        steady_timer(self, 0.25, self._resend_when_unanswered)

    # --- what subclasses provide -----------------------------------------------------------
    def start_episode(self) -> str:
        """Called before each reset; returns a label for the log."""
        return ""

    def choose_action(self, observation: dict) -> int:
        raise NotImplementedError

    # --- the loop ------------------------------------------------------------------------
    def _start_when_connected(self) -> None:
        # Lock-step needs the simulator listening before the first reset, or it would be lost: a
        # subscriber to our actions *and* a publisher of observations (another listener on the
        # action topic alone is not a simulator). A reset lost anyway is sent again on time-out.
        if self._started or not self.client.simulator_listening():
            return
        self._started = True
        self._start_timer.cancel()
        self._reset()

    def _reset(self, relabel: bool = True) -> None:
        if relabel:
            self.current_label = self.start_episode()
        self._last_command_s = time.monotonic()
        self.client.send_reset(self.episode)

    def _resend_when_unanswered(self) -> None:
        if (not self._started or self.finished or self.awaiting_verdict is not None or self._last_command_s is None
                or time.monotonic() - self._last_command_s < self.response_timeout_s):
            return
        final = self._final_observation
        if final is not None and final["episode"] == self.episode:
            self.get_logger().warning(f"the end of episode {self.episode} ({final['outcome']}) was observed but its "
                                      f"episode message did not come within {self.response_timeout_s}s; ending it "
                                      f"from its last observation")
            self.on_episode({"episode": final["episode"], "outcome": final["outcome"], "steps": final["step"],
                             "collision_id": final.get("collision_id"), "scenario": final["scenario"],
                             "seed": final["seed"], "time_s": final["time_s"], "from_observation": True})
            return
        self.resets_resent += 1
        self.get_logger().warning(f"the simulator did not answer within {self.response_timeout_s}s (a lost or foreign "
                                  f"reset?); sending the reset of episode {self.episode} again "
                                  f"(resent so far: {self.resets_resent})")
        self._reset(relabel=False)

    def on_observation(self, observation: dict) -> None:
        if self.finished:
            return
        self._last_command_s = None  # answered
        if observation["outcome"] is not None:
            # The episode message follows; should it never come, the episode ends from this.
            self._final_observation, self._last_command_s = observation, time.monotonic()
            return
        self._final_observation = None
        self._last_command_s = time.monotonic()
        self.client.send_step(self.choose_action(observation))

    def on_verdict(self, verdict: dict) -> None:
        if self.awaiting_verdict is not None and self.awaiting_verdict == verdict["collision_id"]:
            self.awaiting_verdict = None
            self._next_episode()

    def on_episode(self, episode: dict) -> None:
        if self.finished or episode["episode"] != self.episode or self.awaiting_verdict is not None:
            return
        self._final_observation, self._last_command_s = None, None
        self.episodes_done += 1
        self.outcomes[episode["outcome"]] = self.outcomes.get(episode["outcome"], 0) + 1
        self.episode_log.append(episode)
        collision_id = episode["collision_id"]
        if (collision_id and not self.client.verdicts.arrived(collision_id) and self.verdict_wait_s > 0
                and self.count_publishers(topics.VERDICT.name) > 0):
            self.awaiting_verdict = collision_id
            self.client.verdicts.start(collision_id)
            return
        self._next_episode()

    def _give_up_waiting(self) -> None:
        if self.awaiting_verdict is None or not self.client.verdicts.settled(self.awaiting_verdict):
            return
        self.verdicts_missed += 1
        self.get_logger().warning(f"no verdict on {self.awaiting_verdict} within {self.verdict_wait_s}s; going on "
                                  f"(missed so far: {self.verdicts_missed})")
        self.awaiting_verdict = None
        self._next_episode()

    def _next_episode(self) -> None:
        episode = self.episode_log[-1]
        label = f" ({self.current_label})" if self.current_label else ""
        verdict = self.client.verdicts.get(episode["collision_id"])
        episode["verdict"] = verdict
        judged = ""
        if verdict is not None:
            judged = (f"; judge: {verdict['liability_class']} (ratio {verdict['liability_ratio']})" if verdict["error"] is None
                      else f"; judge error: {verdict['error']}")
        self.get_logger().info(f"episode {episode['episode']}{label}: {episode['outcome']} after {episode['steps']} steps{judged}")
        if self.episodes_wanted and self.episodes_done >= self.episodes_wanted:
            self.finished = True
            return
        self.episode += 1
        self._reset()
