"""Who may speak on the graph: messages carry their publisher, and consumers choose whom to hear."""

import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import String

from msgs_json import codec, topics
from road_runtime.ros_support import MessageGate, qos
from ros_helpers import Probe, spin_until


def _executor(context, monkeypatch, choice: str, *nodes):
    from road_runtime.executor import make_executor

    monkeypatch.setenv("ROAD_EXECUTOR", choice)
    executor = make_executor(context)
    for node in nodes:
        executor.add_node(node)
    return executor


def _action(episode: int) -> str:
    return codec.encode("road/action", {"command": "reset", "episode": episode, "step": 0, "seed": None})


@pytest.mark.parametrize("choice", ["events", "single"])
def test_each_message_names_its_publisher_node_under_both_executors(ros_context, monkeypatch, choice):
    listener = Node("road_listener", context=ros_context)
    first, second = Node("road_first", context=ros_context), Node("road_second", namespace="/elsewhere", context=ros_context)
    heard, gate = [], MessageGate(listener)
    gate.subscribe(topics.ACTION, lambda payload, sender: heard.append((payload["episode"], sender.node)), with_sender=True)
    only_first = []
    gate.subscribe(topics.VERDICT, only_first.append, only_from="/road_first")
    publishers = [node.create_publisher(String, "/" + topics.ACTION.name, qos(topics.ACTION)) for node in (first, second)]
    forged = second.create_publisher(String, "/" + topics.VERDICT.name, qos(topics.VERDICT))
    executor = _executor(ros_context, monkeypatch, choice, listener, first, second)
    try:
        assert spin_until(executor, lambda: all(p.get_subscription_count() for p in publishers + [forged]))
        publishers[0].publish(String(data=_action(1)))
        publishers[1].publish(String(data=_action(2)))
        verdict = codec.encode("road/verdict", {
            "collision_id": "c1", "scenario": "intersection", "episode": 0, "step": 3, "backend": "rules",
            "liability_class": "primary", "liability_ratio": 1.0, "probabilities": None, "score": None, "grade": None,
            "standards": [], "articles": [], "latency_ms": 1.0, "error": None})
        forged.publish(String(data=verdict))
        verdict_topic = listener.resolve_topic_name(topics.VERDICT.name)
        assert spin_until(executor, lambda: len(heard) == 2 and gate.rejected.get(verdict_topic) == 1)
        assert sorted(heard) == [(1, "/road_first"), (2, "/elsewhere/road_second")]
        assert only_first == [] and "sent by /elsewhere/road_second; only /road_first" in gate.last_rejection[verdict_topic]
        # Over the topic's limit: refused from the serialized size, before anything is parsed.
        publishers[0].publish(String(data="x" * (topics.ACTION.max_bytes + 1)))
        action_topic = listener.resolve_topic_name(topics.ACTION.name)
        assert spin_until(executor, lambda: gate.rejected.get(action_topic) == 1)
        assert "over the topic's limit" in gate.last_rejection[action_topic]
    finally:
        executor.shutdown()
        for node in (listener, first, second):
            node.destroy_node()


def test_a_forged_verdict_publisher_is_rejected_and_counted(ros_context, monkeypatch):
    """A second node publishing verdicts on the judge's topic, each naming a real collision and
    arriving before the judge's: the driver uses the judge's only, and counts every forged one."""
    from road_judge_node.node import JudgeNode
    from road_policy_node.driver_node import DriverNode
    from road_sim_node.node import SimNode

    sim = SimNode("road_sim", context=ros_context, parameter_overrides=[
        Parameter("seed", value=7), Parameter("density", value=1.5), Parameter("core", value="fast"),
        Parameter("image_size", value=64)])
    judge = JudgeNode("road_judge", context=ros_context, parameter_overrides=[
        Parameter("backend", value="rules"), Parameter("kg_uri", value="memory")])
    driver = DriverNode("road_driver", context=ros_context, parameter_overrides=[
        Parameter("driver", value="aggressive"), Parameter("episodes", value=3)])
    forger = Node("road_judge_impostor", context=ros_context)
    forged_pub = forger.create_publisher(String, topics.VERDICT.name, qos(topics.VERDICT))
    forged = []

    def forge(msg: String) -> None:  # "no fault" for every crash, sent the moment the crash is seen
        collision = codec.decode(msg.data, "road/collision")
        forged.append(collision["collision_id"])
        forged_pub.publish(String(data=codec.encode("road/verdict", {
            "collision_id": collision["collision_id"], "scenario": collision["scenario"], "episode": collision["episode"],
            "step": collision["step"], "backend": "vit", "liability_class": "secondary", "liability_ratio": 0.0,
            "probabilities": None, "score": None, "grade": None, "standards": [], "articles": [], "latency_ms": 0.1,
            "error": None})))

    forger.create_subscription(String, topics.COLLISION.name, forge, qos(topics.COLLISION))
    executor = _executor(ros_context, monkeypatch, "events", sim, judge, driver, forger)
    try:
        assert spin_until(executor, lambda: driver.finished, timeout_s=240)
        crashes = [e for e in driver.episode_log if e["outcome"] == "crash"]
        assert crashes and forged, "seed 7 at density 1.5 gives the aggressive driver crashes"
        for episode in crashes:
            assert episode["verdict"] is not None and episode["verdict"]["backend"] == "rules", episode["verdict"]
        verdict_topic = driver.resolve_topic_name(topics.VERDICT.name)
        assert driver.gate.rejected[verdict_topic] == len(forged)
        assert "sent by /road_judge_impostor; only /road_judge is accepted" in driver.gate.last_rejection[verdict_topic]
    finally:
        executor.shutdown()
        for node in (driver, judge, sim, forger):
            node.destroy_node()


def test_the_simulator_serves_its_driver_until_that_driver_leaves(ros_context, monkeypatch):
    from road_sim_node.node import SimNode

    sim = SimNode("road_sim", context=ros_context, parameter_overrides=[
        Parameter("scenario", value="roundabout"), Parameter("image_size", value=64), Parameter("core", value="fast")])
    driver = Probe(ros_context, watch=(topics.OBSERVATION,))
    other = Node("road_other_driver", context=ros_context)
    other_pub = other.create_publisher(String, topics.ACTION.name, qos(topics.ACTION))
    executor = _executor(ros_context, monkeypatch, "events", sim, driver, other)
    observations = driver.received[topics.OBSERVATION.name]
    try:
        assert spin_until(executor, lambda: driver.action_pub.get_subscription_count() and other_pub.get_subscription_count())
        driver.send(command="reset", episode=4, step=0)
        assert spin_until(executor, lambda: len(observations) == 1)
        other_pub.publish(String(data=_action(9)))  # a foreign reset mid-episode
        other_pub.publish(String(data=codec.encode("road/action", {"command": "step", "episode": 4, "step": 0, "action": 1})))
        action_topic = sim.resolve_topic_name(topics.ACTION.name)
        assert spin_until(executor, lambda: sim.gate.rejected.get(action_topic) == 2)
        assert sim.session.episode == 4 and sim.session.step_count == 0 and len(observations) == 1
        driver.send(command="step", episode=4, step=0, action=1)
        assert spin_until(executor, lambda: len(observations) == 2)
        # The driver leaves the graph: the next reset, from anyone, is taken and its node served.
        executor.remove_node(driver)
        driver.destroy_node()
        driver = None
        assert spin_until(executor, lambda: sim.count_publishers(topics.ACTION.name) == 1)
        other_pub.publish(String(data=_action(9)))
        assert spin_until(executor, lambda: sim.session.episode == 9)
        assert sim.served.node == "/road_other_driver"
    finally:
        executor.shutdown()
        for node in (driver, other, sim):
            if node is not None:
                node.destroy_node()
