"""The judge node: verdicts for live collisions, error verdicts for bad input, clear start-up errors."""

import json

import numpy as np
import pytest
from rclpy.parameter import Parameter
from std_msgs.msg import String

from msgs_json import codec, topics
from road_runtime.executor import make_executor
from road_runtime.ros_support import image_message, qos
from road_judge_node.backends import BackendError
from road_judge_node.node import JudgeNode
from road_sim_node.node import SimNode
from road_sim_node.session import SimConfig, SimSession
from ros_helpers import Probe, spin_until

WATCH = (topics.VERDICT, topics.LIABILITY, topics.OBSERVATION, topics.COLLISION, topics.EPISODE)


@pytest.fixture(scope="module")
def tiny_model(tmp_path_factory):
    from road_judge_node.train import Trainer
    from test_classifier import tiny_config, write_synthetic_dataset

    root = tmp_path_factory.mktemp("judge_node")
    data = write_synthetic_dataset(root / "data")
    path = root / "judge_intersection.pt"
    Trainer(tiny_config(), data, path, root / "run", progress=False).run()
    return path


@pytest.fixture(scope="module")
def collision():
    from test_session import drive_until_collision

    payload, result = drive_until_collision(SimSession(SimConfig(scenario="intersection", seed=3)), "FASTER")
    return payload, result.bev


def executor_with(*nodes):
    executor = make_executor(nodes[0].context)
    for node in nodes:
        executor.add_node(node)
    return executor


def test_rule_backend_judges_live_collisions_with_articles(ros_context):
    from kg.testing import shared_store

    store = shared_store()
    sim = SimNode("road_sim", context=ros_context, parameter_overrides=[Parameter("seed", value=2), Parameter("density", value=2)])
    judge = JudgeNode("road_judge", context=ros_context, parameter_overrides=[
        Parameter("backend", value="rules"), Parameter("kg_uri", value=store.uri)])
    probe = Probe(ros_context, watch=WATCH)
    executor = executor_with(sim, judge, probe)
    try:
        assert spin_until(executor, lambda: probe.action_pub.get_subscription_count() > 0)
        for episode in range(30):
            probe.send(command="reset", episode=episode, step=0)
            assert spin_until(executor, lambda: probe.received[topics.OBSERVATION.name]
                              and probe.payloads(topics.OBSERVATION)[-1]["episode"] == episode)
            while (last := probe.payloads(topics.OBSERVATION)[-1])["outcome"] is None:
                probe.send(command="step", episode=episode, step=last["step"], action=2)
                assert spin_until(executor, lambda: probe.payloads(topics.OBSERVATION)[-1]["step"] == last["step"] + 1)
            if last["outcome"] == "crash":
                break
        assert last["outcome"] == "crash"
        assert spin_until(executor, lambda: probe.received[topics.VERDICT.name], timeout_s=30)
        verdict = probe.payloads(topics.VERDICT)[-1]
        assert verdict["collision_id"] == last["collision_id"] and verdict["backend"] == "rules"
        assert verdict["error"] is None, verdict["error"]
        assert verdict["liability_class"] in ("primary", "shared", "secondary")
        assert verdict["articles"] and all("Art." in a for a in verdict["articles"])
        assert spin_until(executor, lambda: probe.received[topics.LIABILITY.name])
        assert probe.received[topics.LIABILITY.name][-1].data == pytest.approx(verdict["liability_ratio"])
    finally:
        executor.shutdown()
        for node in (probe, judge, sim):
            node.destroy_node()


def test_vit_backend_gives_error_verdicts_for_bad_or_missing_frames_and_stays_up(ros_context, tiny_model, collision):
    payload, frame = collision
    judge = JudgeNode("road_judge", context=ros_context, parameter_overrides=[
        Parameter("backend", value="vit"), Parameter("model_intersection", value=str(tiny_model)),
        Parameter("scenarios", value=["intersection"]), Parameter("frame_wait_s", value=0.3)])
    probe = Probe(ros_context, watch=WATCH)
    bev_pub = probe.create_publisher(type(image_message(frame, payload["bev_stamp"])), topics.BEV.name, qos(topics.BEV))
    collision_pub = probe.create_publisher(String, topics.COLLISION.name, qos(topics.COLLISION))
    executor = executor_with(judge, probe)
    verdicts = probe.received[topics.VERDICT.name]

    def judge_case(collision_id, image):
        stamp = {"sec": 100 + len(verdicts), "nanosec": 0}
        if image is not None:
            bev_pub.publish(image_message(image, stamp) if isinstance(image, np.ndarray) else image(stamp))
        case = {**payload, "collision_id": collision_id, "bev_stamp": stamp}
        collision_pub.publish(String(data=json.dumps({"schema": "road/collision", "version": 1, **case})))
        count = len(verdicts)
        assert spin_until(executor, lambda: len(verdicts) > count, timeout_s=10)
        return codec.decode(verdicts[-1].data, "road/verdict")

    try:
        assert spin_until(executor, lambda: collision_pub.get_subscription_count() > 0 and bev_pub.get_subscription_count() > 0)

        def mono(stamp):
            msg = image_message(frame, stamp)
            msg.encoding = "mono8"
            return msg

        bad_encoding = judge_case("t/0/1", mono)
        assert bad_encoding["error"] and "encoding is 'mono8'" in bad_encoding["error"]
        small = judge_case("t/1/1", np.zeros((64, 64, 3), np.uint8))
        assert small["error"] and "(64, 64, 3)" in small["error"]
        missing = judge_case("t/2/1", None)
        assert missing["error"] and "no BEV frame with stamp" in missing["error"]
        assert missing["liability_class"] is None and missing["liability_ratio"] is None
        good = judge_case("t/3/1", frame)
        assert good["error"] is None and good["backend"] == "vit"
        assert good["liability_class"] in ("primary", "shared", "secondary")
        assert sum(good["probabilities"].values()) == pytest.approx(1.0, abs=1e-4)
        assert judge.errors == 3 and judge.verdicts == 1
    finally:
        executor.shutdown()
        probe.destroy_node()
        judge.destroy_node()


@pytest.mark.parametrize("content", [None, b"\x00 not a checkpoint"])
def test_missing_or_corrupt_model_stops_start_up_naming_the_file(ros_context, tmp_path, content):
    path = tmp_path / "judge_intersection.pt"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(BackendError, match=str(path)):
        JudgeNode("road_judge", context=ros_context, parameter_overrides=[
            Parameter("model_intersection", value=str(path)), Parameter("scenarios", value=["intersection"])])


def test_a_driver_waits_for_each_crash_verdict_before_the_next_reset(ros_context):
    from kg.testing import shared_store
    from road_policy_node.driver_node import DriverNode

    store = shared_store()
    sim = SimNode("road_sim", context=ros_context, parameter_overrides=[Parameter("seed", value=7), Parameter("density", value=1.5)])
    judge = JudgeNode("road_judge", context=ros_context, parameter_overrides=[
        Parameter("backend", value="rules"), Parameter("kg_uri", value=store.uri)])
    driver = DriverNode("road_driver", context=ros_context, parameter_overrides=[
        Parameter("driver", value="aggressive"), Parameter("episodes", value=4)])
    executor = executor_with(sim, judge, driver)
    try:
        assert spin_until(executor, lambda: driver.finished, timeout_s=240)
        crashes = [e for e in driver.episode_log if e["outcome"] == "crash"]
        assert crashes, "seed 7 at density 1.5 gives the aggressive driver a crash in 4 episodes"
        for episode in driver.episode_log:
            if episode["outcome"] == "crash":
                assert episode["verdict"] is not None and episode["verdict"]["collision_id"] == episode["collision_id"]
            else:
                assert episode["verdict"] is None
        assert judge.verdicts == len(crashes) and driver.verdicts_missed == 0
    finally:
        executor.shutdown()
        for node in (driver, judge, sim):
            node.destroy_node()


def test_a_driver_goes_on_after_verdict_wait_s_when_a_judge_stays_silent(ros_context):
    from rclpy.node import Node

    from road_policy_node.driver_node import DriverNode

    sim = SimNode("road_sim", context=ros_context, parameter_overrides=[Parameter("seed", value=7), Parameter("density", value=1.5)])
    silent_judge = Node("silent_judge", context=ros_context)
    silent_judge.create_publisher(String, topics.VERDICT.name, qos(topics.VERDICT))  # a judge that never answers
    driver = DriverNode("road_driver", context=ros_context, parameter_overrides=[
        Parameter("driver", value="aggressive"), Parameter("episodes", value=4), Parameter("verdict_wait_s", value=0.3)])
    executor = executor_with(sim, silent_judge, driver)
    try:
        assert spin_until(executor, lambda: driver.finished, timeout_s=240)
        crashes = [e for e in driver.episode_log if e["outcome"] == "crash"]
        assert crashes and all(e["verdict"] is None for e in crashes)
        assert driver.verdicts_missed == len(crashes), "each crash waited for the silent judge, then went on"
        assert driver.episodes_done == 4
    finally:
        executor.shutdown()
        for node in (driver, silent_judge, sim):
            node.destroy_node()


def test_a_stopped_graph_server_stalls_neither_the_rule_judge_nor_an_explained_vit_verdict(ros_context, tiny_model, collision):
    """SIGSTOP on the Bolt server: the rules verdict is an error naming the cause and the ViT verdict
    arrives without explanation, each within seconds; after SIGCONT both are whole again."""
    import os
    import signal
    import time

    from kg import samples, testing

    store = testing.shared_store()
    frame = collision[1]
    case = samples.left_turn_vs_oncoming_straight()
    rules = JudgeNode("road_judge", namespace="/rules", context=ros_context, parameter_overrides=[
        Parameter("backend", value="rules"), Parameter("kg_uri", value=store.uri), Parameter("kg_timeout_s", value=0.5)])
    vit = JudgeNode("road_judge", namespace="/vit", context=ros_context, parameter_overrides=[
        Parameter("backend", value="vit"), Parameter("model_intersection", value=str(tiny_model)),
        Parameter("scenarios", value=["intersection"]), Parameter("explain_with_rules", value=True),
        Parameter("kg_uri", value=store.uri), Parameter("kg_timeout_s", value=0.5)])
    probes = {ns: Probe(ros_context, watch=(topics.VERDICT,), namespace=ns) for ns in ("/rules", "/vit")}
    publishers = {ns: (probe.create_publisher(String, topics.COLLISION.name, qos(topics.COLLISION)),
                       probe.create_publisher(type(image_message(frame, case["bev_stamp"])), topics.BEV.name, qos(topics.BEV)))
                  for ns, probe in probes.items()}
    executor = executor_with(rules, vit, *probes.values())

    def verdict(ns: str, number: int) -> tuple[dict, float]:
        stamp = {"sec": 300 + number, "nanosec": 0}
        collision_pub, bev_pub = publishers[ns]
        probe = probes[ns]
        count, sent = probe.arrivals[topics.VERDICT.name], time.monotonic()
        bev_pub.publish(image_message(frame, stamp))
        collision_pub.publish(String(data=codec.encode("road/collision", {
            **{k: v for k, v in case.items() if k not in ("schema", "version")},
            "collision_id": f"{ns}/{number}", "bev_stamp": stamp})))
        guard = rules.backend.judge_impl  # one guarded connection, shared by both judges
        assert spin_until(executor, lambda: probe.arrivals[topics.VERDICT.name] > count, timeout_s=15), (
            f"no verdict for {ns}/{number} within 15 s; the guard: blocked={guard.blocked is not None}, "
            f"reconnecting={guard.reconnecting is not None}, broken={guard.broken!r}, recoveries={guard.recoveries}; "
            f"errors: rules {rules.errors}, vit {vit.errors}")
        return codec.decode(probe.received[topics.VERDICT.name][-1].data, "road/verdict"), time.monotonic() - sent

    pid = testing._server.process.pid
    try:
        assert spin_until(executor, lambda: all(pub.get_subscription_count() for pair in publishers.values() for pub in pair))
        assert verdict("/rules", 0)[0]["error"] is None and verdict("/vit", 0)[0]["explanation"] is not None
        os.kill(pid, signal.SIGSTOP)
        stalled_rules, rules_s = verdict("/rules", 1)
        stalled_vit, vit_s = verdict("/vit", 1)
        assert "no answer from the knowledge graph server" in stalled_rules["error"] and rules_s < 3.0
        assert stalled_vit["error"] is None and stalled_vit["explanation"] is None and vit_s < 3.0
        os.kill(pid, signal.SIGCONT)

        def whole(ns, number):
            deadline = time.monotonic() + 15
            while time.monotonic() < deadline:
                answer, _ = verdict(ns, number)
                if answer["error"] is None and (ns == "/rules" or answer["explanation"] is not None):
                    return answer
                number += 1
                # Paced as a client retrying would be: the blocked call needs 0.1-0.3 s after SIGCONT
                # (measured), and unpaced this loop sent about 1700 events a second meanwhile.
                spin_until(executor, lambda: False, timeout_s=0.02)
            raise AssertionError(f"{ns}: judging did not resume: {answer}")

        assert whole("/rules", 10)["liability_class"] is not None
        assert whole("/vit", 10)["explanation"]["articles"]
    finally:
        os.kill(pid, signal.SIGCONT)
        executor.shutdown()
        for node in (*probes.values(), rules, vit):
            node.destroy_node()
