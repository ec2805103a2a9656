"""``road_sim_node``: highway-env behind a lock-step ROS 2 interface.

Subscribes ``road/policy/action``; each valid command advances the simulation by exactly one policy
step (or resets it) and publishes, in this order, ``/clock`` (simulated time: see
``road_sim_node.session.SimSession``), the BEV frame, the collision event (if the ego
crashed), the observation, and the episode end. The BEV frame of a step is drawn and published when
the ego crashed in it (the impact frame, always) and, while the frame topic has a subscriber, every
``frame_every`` steps (0: impact frames only, what training needs). A command naming a stale step,
an episode that is over, or an action outside the action space is rejected with a logged reason and
counted; it is never applied.

A simulator serves one driver: the node whose reset it took first. Commands of any other node are
rejected as foreign while that driver is in the graph, so a stray reset cannot take over the
episode it drives; once the driver has left (its publisher is gone, e.g. a trainer restarted), the
next reset of any node is taken and its node served. Identity is the publisher's GID, read with
every message (``road_runtime.publisher_identity``), not a name a payload could claim.

With ``use_sim_time`` the frames and events are stamped with simulated time, as the other nodes'
clocks (on ``use_sim_time``) then read; without it, with the wall clock.

A simulator can step several environments (parameter ``envs``, default 1), each with its own
episodes, seeds (``road_sim_node.session.episode_seed``) and collision ids (``<run_id>.env<j>/...``).
A learner commands them in batches: one ``road/policy/action_batch`` message carries a command per
environment, and one ``road/sim/observation_batch`` answers all those applied, so the lock-step
round trip and both ends' message handling are paid once per batch rather than once per
environment step. Single commands (``road/action`` naming its ``env``) are answered with single
observations, as before. Frame stamps stay unique within the node (the judge pairs a collision
with its frame by stamp), and with more than one environment there is no single simulated time:
``envs`` > 1 refuses ``use_sim_time`` and publishes no ``/clock``.
"""

from __future__ import annotations

from dataclasses import fields, replace

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from msgs_json import codec, topics
from road_runtime.publisher_identity import PublisherDirectory, Sender
from road_runtime.ros_support import MessageGate, declare_strict, image_message
from road_sim_node.session import EPISODE_DURATION_S, SimConfig, SimSession, StepResult, ns_stamp

MAX_ENVS = 16
"""Most environments one simulator steps (road/action_batch's limit)."""

PARAMETER_RANGES = {
    "seed": IntegerRange(from_value=0, to_value=2**31 - 1, step=1),
    "seed_pool": IntegerRange(from_value=0, to_value=2**31 - 1, step=1),
    "seed_pool_start": IntegerRange(from_value=0, to_value=2**31 - 1, step=1),
    "image_size": IntegerRange(from_value=32, to_value=400, step=1),
    "frame_history": IntegerRange(from_value=0, to_value=3, step=1),
    "frame_every": IntegerRange(from_value=0, to_value=10**6, step=1),
    "density": FloatingPointRange(from_value=0.1, to_value=3.0, step=0.0),
    "duration": FloatingPointRange(from_value=0.0, to_value=EPISODE_DURATION_S[1], step=0.0),
    "view_m": FloatingPointRange(from_value=8.0, to_value=200.0, step=0.0),
}


def _field_docs() -> dict:
    """One-line descriptions of SimConfig fields, taken from their docstrings in session.py."""
    import ast
    import inspect

    from road_sim_node import session

    tree = ast.parse(inspect.getsource(session.SimConfig))
    docs, body = {}, tree.body[0].body
    for statement, following in zip(body, body[1:]):
        if isinstance(statement, ast.AnnAssign) and isinstance(following, ast.Expr):
            docs[statement.target.id] = str(following.value.value)
    return docs


def _name(sender: Sender) -> str:
    return sender.node or f"an unnamed publisher ({sender.gid.hex()})"


class SimNode(Node):
    def __init__(self, node_name: str = "road_sim", **kwargs):
        super().__init__(node_name, **kwargs)
        docs = _field_docs()
        values = {}
        for spec in fields(SimConfig):
            descriptor = ParameterDescriptor(description=docs.get(spec.name, ""), read_only=True)
            kind = PARAMETER_RANGES.get(spec.name)
            if isinstance(kind, IntegerRange):
                descriptor.integer_range = [kind]
            elif isinstance(kind, FloatingPointRange):
                descriptor.floating_point_range = [kind]
            default = spec.default if spec.name != "run_id" else self.get_fully_qualified_name().strip("/").replace("/", ".")
            values[spec.name] = declare_strict(self, spec.name, default, descriptor)
        envs = declare_strict(self, "envs", 1, ParameterDescriptor(
            description=f"environments this simulator steps, each with its own episodes and seeds (1-{MAX_ENVS}); "
                        "a learner commands them in batches on road/policy/action_batch", read_only=True,
            integer_range=[IntegerRange(from_value=1, to_value=MAX_ENVS, step=1)]))
        if envs > 1 and self.get_parameter("use_sim_time").value:
            raise ValueError(f"envs={envs} with use_sim_time=true: each environment keeps its own simulated time and "
                             f"/clock can carry one; use envs=1 on simulated time")
        config = SimConfig(**values)
        # raises ValueError naming a bad parameter
        self.sessions = [SimSession(config if envs == 1 else replace(config, run_id=f"{config.run_id}.env{index}"),
                                    stamp_source=self._stamp, env=index) for index in range(envs)]
        self.session = self.sessions[0]
        """Environment 0 (the only one unless ``envs`` > 1)."""
        self._last_stamp_ns = -1
        self.gate = MessageGate(self)
        self.clock_pub = self.gate.publisher(topics.CLOCK) if envs == 1 else None
        self.bev_pub = self.gate.publisher(topics.BEV)
        self.observation_pub = self.gate.publisher(topics.OBSERVATION)
        self.observation_batch_pub = self.gate.publisher(topics.OBSERVATION_BATCH)
        self.collision_pub = self.gate.publisher(topics.COLLISION)
        self.episode_pub = self.gate.publisher(topics.EPISODE)
        self.action_subscription = self.gate.subscribe(topics.ACTION, self.on_action, with_sender=True)
        self.action_batch_subscription = self.gate.subscribe(topics.ACTION_BATCH, self.on_action_batch, with_sender=True)
        self.action_senders = PublisherDirectory(self, self.resolve_topic_name(topics.ACTION.name))
        self.action_batch_senders = PublisherDirectory(self, self.resolve_topic_name(topics.ACTION_BATCH.name))
        self.served: Sender | None = None
        """The driver this simulator serves (the sender of the first reset it took)."""
        self.steps_applied = 0
        self.get_logger().info(
            f"{config.scenario} simulator ready (seed {config.seed}, core {config.core}, "
            f"{config.image_size}px BEV{f', {envs} environments' if envs > 1 else ''}); waiting for a reset on "
            f"{self.resolve_topic_name((topics.ACTION if envs == 1 else topics.ACTION_BATCH).name)}"
        )

    # --- commands ------------------------------------------------------------------------
    def on_action(self, command: dict, sender: Sender) -> None:
        if not self._serves(command["command"] == "reset", sender, command["command"], topics.ACTION.name):
            return
        result = self._apply(command, "$", topics.ACTION.name)
        if result is not None:
            self._publish_events(result)
            self.gate.publish(self.observation_pub, topics.OBSERVATION, self._named(result.observation, command))
            self._publish_end(result, command)

    def on_action_batch(self, batch: dict, sender: Sender) -> None:
        commands = batch["commands"]
        if not self._serves(any(c["command"] == "reset" for c in commands), sender, "batch of commands",
                            topics.ACTION_BATCH.name):
            return
        applied: list[tuple[dict, StepResult]] = []
        seen: set[int] = set()
        for index, command in enumerate(commands):
            env = command.get("env", 0)
            if env in seen:
                self.gate.reject(topics.ACTION_BATCH.name, f"$.commands[{index}].env",
                                 f"a second command for environment {env} in one batch", kind="duplicate environment")
                continue
            seen.add(env)
            result = self._apply(command, f"$.commands[{index}]", topics.ACTION_BATCH.name)
            if result is not None:
                applied.append((command, result))
        for _, result in applied:
            self._publish_events(result)
        if applied:
            self.gate.publish(self.observation_batch_pub, topics.OBSERVATION_BATCH, {"observations": [
                codec.stamped(topics.OBSERVATION.schema, self._named(result.observation, command)) for command, result in applied]})
        for command, result in applied:
            self._publish_end(result, command)

    def _apply(self, command: dict, where: str, topic_name: str) -> StepResult | None:
        """Carry out one command on its environment: its result, or None when it was rejected (logged,
        counted) or the simulator failed on it."""
        env = command.get("env", 0)
        if env >= len(self.sessions):
            self.gate.reject(topic_name, f"{where}.env", f"environment {env} does not exist: this simulator steps "
                                                          f"{len(self.sessions)} (its envs parameter)", kind="unknown environment")
            return None
        session = self.sessions[env]
        if command["command"] == "reset":
            return self._run(session, lambda: session.reset(command["episode"], command.get("seed"), frame=self._frames_wanted()),
                             where, topic_name)
        episode, step, action = command["episode"], command["step"], command["action"]
        whose = f"environment {env}'s " if len(self.sessions) > 1 else ""
        if session.done:
            self.gate.reject(topic_name, f"{where}.command",
                             f"{whose}episode {session.episode} is over (or none started); send a reset", kind="episode over")
        elif (episode, step) != (session.episode, session.step_count):
            self.gate.reject(topic_name, f"{where}.step",
                             f"stale step: action names episode {episode} step {step}, "
                             f"{f'environment {env}' if whose else 'simulator'} is at episode {session.episode} "
                             f"step {session.step_count}", kind="stale step")
        elif action >= session.action_count:
            self.gate.reject(topic_name, f"{where}.action",
                             f"action {action} is not in [0, {session.action_count}) {session.action_names}",
                             kind="action out of range")
        else:
            self.steps_applied += 1
            return self._run(session, lambda: session.step(action, frame=self._frames_wanted()), where, topic_name)
        return None

    def _frames_wanted(self) -> bool:
        """Per-step frames are drawn for someone: while the frame topic has a subscriber."""
        return self.bev_pub.get_subscription_count() > 0

    def _serves(self, takes_over: bool, sender: Sender, what: str, topic_name: str) -> bool:
        """Whether ``sender`` is the driver served (or may become it: ``takes_over``, a message with a reset)."""
        served = self.served
        if served is not None and sender.gid == served.gid:
            return True
        if served is not None and (self.action_senders.present(served.gid) or self.action_batch_senders.present(served.gid)):
            self.gate.reject(topic_name, "$", f"foreign {what} from {_name(sender)}: this simulator serves "
                                              f"{_name(served)} while it is in the graph", kind="foreign command")
            return False
        if not takes_over:
            return True  # nobody served yet: the step is refused as one before any reset
        if served is not None:
            self.get_logger().info(f"{_name(served)} left the graph; now serving {_name(sender)}")
        self.served = sender
        return True

    def _run(self, session: SimSession, advance, where: str, topic_name: str) -> StepResult | None:
        """Advance one environment; an internal simulator failure ends its episode, not the node."""
        try:
            return advance()
        except Exception as exc:  # highway-env raising mid-step must not take the graph down
            session.done = True
            self.gate.reject(topic_name, where, f"simulator failed on this command ({type(exc).__name__}: {exc}); "
                                                "the episode is abandoned, send a reset", kind="simulator failure")
            self.get_logger().error(f"simulator failure: {exc!r}")
            return None

    # --- publishing ----------------------------------------------------------------------
    def _stamp(self) -> dict:
        """The stamp of what the step just simulated produced: simulated time when this node runs on
        use_sim_time (what its clock reads once the /clock it publishes has arrived, taken directly
        rather than from the round trip), else its clock (the wall clock), strictly increasing within
        the node: the judge finds a collision's frame by its stamp, whichever environment drew it."""
        if self.get_parameter("use_sim_time").value:
            return self.session.sim_stamp()
        self._last_stamp_ns = max(self.get_clock().now().nanoseconds, self._last_stamp_ns + 1)
        return ns_stamp(self._last_stamp_ns)

    def _named(self, payload: dict, command: dict) -> dict:
        """``payload`` naming the environment that played ``command``, wherever one could ask which:
        a simulator of several environments, or a command that named its own (the answer mirrors it)."""
        if "env" not in command and len(self.sessions) == 1:
            return payload
        return {**payload, "env": command.get("env", 0)}

    def _publish_events(self, result: StepResult) -> None:
        """/clock (one environment only), the frame and the collision event: what comes before the observation."""
        for note in result.notes:
            self.get_logger().warning(note)
        # /clock first: a subscriber on simulated time has reached the frame's time when the frame comes.
        if self.clock_pub is not None:
            clock = Clock()
            clock.clock.sec, clock.clock.nanosec = (self.session.sim_stamp()[key] for key in ("sec", "nanosec"))
            self.clock_pub.publish(clock)
        if result.bev is not None:
            self.bev_pub.publish(image_message(result.bev, result.observation["bev_stamp"]))
        if result.collision is not None:
            self.gate.publish(self.collision_pub, topics.COLLISION, result.collision)

    def _publish_end(self, result: StepResult, command: dict) -> None:
        if result.episode_end is not None:
            self.gate.publish(self.episode_pub, topics.EPISODE, self._named(result.episode_end, command))


def main(args=None) -> int:
    """``ros2 run road_sim_node sim``."""
    from road_runtime.node_main import run_node_main

    return run_node_main(SimNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
