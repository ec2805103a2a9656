"""Bags: MCAP with CDR messages and complete ros2msg schemas; record -> info -> play round trip."""

import subprocess
import sys
import time
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Image
from std_msgs.msg import String

from road_runtime.bag import DELIMITER, BagError, BagWriter, bag_info, message_definition, read_bag, read_decoded
from road_runtime.executor import make_executor
from road_runtime.ros_support import MESSAGE_CLASSES

REPO = Path(__file__).resolve().parents[1]
ROAD = [sys.executable, "-m", "road.cli"]


def test_a_definition_is_the_types_own_text_then_each_type_it_uses_once():
    text = message_definition("sensor_msgs/msg/Image")
    assert text.startswith((Path(sys.prefix) / "share/sensor_msgs/msg/Image.msg").read_text().rstrip("\n"))
    assert text.count(f"{DELIMITER}\nMSG: std_msgs/msg/Header\n") == 1
    assert text.count(f"{DELIMITER}\nMSG: builtin_interfaces/msg/Time\n") == 1
    nested = message_definition("diagnostic_msgs/msg/DiagnosticArray")  # DiagnosticStatus[] is of its own package
    assert "MSG: diagnostic_msgs/msg/DiagnosticStatus\n" in nested and "MSG: diagnostic_msgs/msg/KeyValue\n" in nested
    with pytest.raises(BagError, match="no definition of road_msgs/msg/Nothing"):
        message_definition("road_msgs/msg/Nothing")


def test_what_rclpy_serialized_decodes_from_the_bags_own_schemas(tmp_path):
    image = Image(height=2, width=3, encoding="rgb8", step=9, data=bytes(range(18)))
    image.header.stamp.sec, image.header.frame_id = 12, "road_bev"
    diagnostics = DiagnosticArray(status=[DiagnosticStatus(level=DiagnosticStatus.WARN, name="/road_sim: /a",
                                                           values=[KeyValue(key="rejected", value="2")])])
    clock = Clock()
    clock.clock.sec = 7
    written = [("/road/sim/bev", image), ("/text", String(data="hello")), ("/diagnostics", diagnostics), ("/clock", clock)]
    path = tmp_path / "bag.mcap"
    with BagWriter(path) as writer:
        for offset, (topic, msg) in enumerate(written):
            type_name = next(name for name, cls in MESSAGE_CLASSES.items() if isinstance(msg, cls))
            writer.write(topic, type_name, serialize_message(msg), 1_000 + offset, 900 + offset)
    decoded = {message.topic: (message, value) for message, value in read_decoded(path)}
    assert bytes(decoded["/road/sim/bev"][1].data) == bytes(range(18)) and decoded["/road/sim/bev"][1].header.stamp.sec == 12
    assert decoded["/text"][1].data == "hello" and decoded["/clock"][1].clock.sec == 7
    assert decoded["/diagnostics"][1].status[0].values[0].value == "2"
    assert [(m.log_time_ns, m.publish_time_ns) for m in read_bag(path)] == [(1000, 900), (1001, 901), (1002, 902), (1003, 903)]
    info = bag_info(path)
    assert info["profile"] == "ros2" and info["messages"] == 4 and info["compression"] == ["zstd"]
    assert info["topics"]["/road/sim/bev"] == {"type": "sensor_msgs/msg/Image", "messages": 1, "encoding": "cdr"}
    assert not list(tmp_path.glob(".*part*"))  # written under a temporary name, renamed when finished


def test_what_is_not_a_bag_is_named(tmp_path):
    (tmp_path / "x.mcap").write_bytes(b"not a bag at all")
    with pytest.raises(BagError, match="x.mcap is not an MCAP file"):
        bag_info(tmp_path / "x.mcap")
    with pytest.raises(BagError, match="does not exist"):
        bag_info(tmp_path / "none.mcap")
    with pytest.raises(BagError, match="expected a name ending in .mcap"):
        BagWriter(tmp_path / "x.bag")
    result = subprocess.run([*ROAD, "judge", "replay", str(tmp_path / "x.mcap")], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "is not an MCAP file" in result.stderr and "Traceback" not in result.stderr


def test_record_info_play_round_trip_keeps_every_message_in_order_with_its_timing(ros_context, tmp_path):
    import rclpy.node

    topic, gap_s, count = "/road_bag_test/chatter", 0.2, 10
    node = rclpy.node.Node("road_bag_test", context=ros_context)
    publisher = node.create_publisher(String, topic, 10)
    executor = make_executor(ros_context)
    executor.add_node(node)
    bag = tmp_path / "chatter.mcap"
    recorder = subprocess.Popen([*ROAD, "bag", "record", topic, "-o", str(bag), "--duration", "30"],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 60
        while publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert publisher.get_subscription_count() == 1, "the recorder never subscribed"
        time.sleep(0.5)
        for index in range(count):
            publisher.publish(String(data=f"message {index}"))
            time.sleep(gap_s)
        time.sleep(0.5)
        recorder.send_signal(2)  # Ctrl-C ends a recording and finishes the file
        output, _ = recorder.communicate(timeout=30)
        assert recorder.returncode == 0, output
        assert f"{count} message(s) on 1 topic(s)" in output, output

        info = subprocess.run([*ROAD, "bag", "info", str(bag)], capture_output=True, text=True, timeout=60)
        assert info.returncode == 0 and f"{topic}" in info.stdout and "std_msgs/msg/String" in info.stdout, info.stderr
        logged = [m.log_time_ns for m in read_bag(bag)]
        from mcap.reader import make_reader
        with bag.open("rb") as stream:
            (channel,) = make_reader(stream).get_summary().channels.values()
        # The publisher's QoS as discovery reports it, and as rosbag2 keeps it for `ros2 bag play`:
        # reliable, volatile; DDS discovery does not carry history and depth (unknown, 0).
        offered = channel.metadata["offered_qos_profiles"]
        assert offered.startswith("- history: unknown\n  depth: 0\n  reliability: reliable\n  durability: volatile\n"), offered
        assert offered.count("- history:") == 1 and offered.endswith("avoid_ros_namespace_conventions: false"), offered
        assert len(logged) == count and abs((logged[-1] - logged[0]) / 1e9 - gap_s * (count - 1)) < 0.5

        arrivals = []
        node.create_subscription(String, topic, lambda msg: arrivals.append((time.monotonic(), msg.data)), 10)
        player = subprocess.Popen([*ROAD, "bag", "play", str(bag), "--rate", "2", "--wait", "20"],
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        deadline = time.monotonic() + 90
        while len(arrivals) < count and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.02)
        output, _ = player.communicate(timeout=60)
        assert player.returncode == 0, output
        assert [data for _, data in arrivals] == [f"message {i}" for i in range(count)], output
        span = arrivals[-1][0] - arrivals[0][0]
        assert abs(span - gap_s * (count - 1) / 2) < 0.4, span  # the recorded gaps, at twice the speed
    finally:
        if recorder.poll() is None:
            recorder.kill()
        executor.shutdown()
        node.destroy_node()


def test_with_use_sim_time_the_recorder_logs_messages_at_the_graphs_clock(ros_context, tmp_path):
    import rclpy.node
    from builtin_interfaces.msg import Time

    topic, count = "/road_bag_sim_time/chatter", 5
    node = rclpy.node.Node("road_bag_sim_time", context=ros_context)
    clock = node.create_publisher(Clock, "/clock", 10)
    publisher = node.create_publisher(String, topic, 10)
    executor = make_executor(ros_context)
    executor.add_node(node)
    bag = tmp_path / "sim_time.mcap"
    recorder = subprocess.Popen([*ROAD, "bag", "record", topic, "-o", str(bag), "--duration", "30", "--use-sim-time"],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 60
        while (publisher.get_subscription_count() == 0 or clock.get_subscription_count() == 0) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert publisher.get_subscription_count() == 1 and clock.get_subscription_count() >= 1, "the recorder never subscribed"
        time.sleep(0.5)
        for index in range(count):  # simulated time 1000 s, 1002 s, ...: far from the wall clock
            for _ in range(3):
                clock.publish(Clock(clock=Time(sec=1000 + 2 * index)))
                time.sleep(0.05)
            publisher.publish(String(data=f"message {index}"))
            time.sleep(0.1)
        time.sleep(0.5)
        recorder.send_signal(2)
        output, _ = recorder.communicate(timeout=30)
        assert recorder.returncode == 0 and f"{count} message(s) on 1 topic(s)" in output, output
        logged = [m.log_time_ns / 1e9 for m in read_bag(bag)]
        assert logged == pytest.approx([1000 + 2 * index for index in range(count)], abs=1e-6), logged
    finally:
        if recorder.poll() is None:
            recorder.kill()
        executor.shutdown()
        node.destroy_node()
