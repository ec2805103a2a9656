"""The launcher (both modes) and the topic tools against a live graph."""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from msgs_json import codec
from road.graph import GraphError, load_graph, parse_graph
from road.launch import GraphRunner

REPO = Path(__file__).resolve().parents[1]
DEMO_GRAPH = REPO / "ros_ws" / "launch" / "sim_demo.yaml"
ROAD = [sys.executable, "-m", "road.cli"]


@pytest.mark.parametrize("executor", ["events", "single"])
def test_single_process_graph_runs_until_the_driver_is_finished(executor, monkeypatch):
    monkeypatch.setenv("ROAD_EXECUTOR", executor)  # the default and the fallback both drive a graph
    specs = load_graph(DEMO_GRAPH, ["road_driver.episodes=2", "road_sim.scenario=roundabout"])
    with GraphRunner(specs) as runner:
        assert type(runner.executor).__name__ == {"events": "EventsExecutor", "single": "SingleThreadedExecutor"}[executor]
        assert runner.spin(timeout_s=120) == "finished"
        driver = runner.node("road_driver")
        assert driver.episodes_done == 2 and sum(driver.outcomes.values()) == 2


def test_a_node_process_collects_and_freezes_its_heap_before_its_node_joins_the_graph(monkeypatch):
    """Peers send to a node as soon as it is built; a full collection of the start-up heap after
    that (about 250 ms in the judge) landed on the first collision's verdict."""
    import gc

    from road import launch

    calls = []
    monkeypatch.setattr(launch, "freeze_startup_heap", lambda: calls.append("collect and freeze"))
    monkeypatch.setattr(gc, "freeze", lambda: calls.append("freeze the node's objects"))

    class Runner:
        def __init__(self, specs):
            calls.append("build the node")

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return None

        def spin(self):
            calls.append("spin")

    monkeypatch.setattr(launch, "GraphRunner", Runner)
    assert launch.run_node(parse_graph({"nodes": [{"kind": "sim"}]})[0]) == 0
    assert calls == ["collect and freeze", "build the node", "freeze the node's objects", "spin"]


def test_an_unknown_executor_is_named_before_any_command_starts():
    result = subprocess.run([*ROAD, "topic", "list"], env={**os.environ, "ROAD_EXECUTOR": "multi"},
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert "ROAD_EXECUTOR='multi' is not one of events, single" in result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("graph, message", [
    ({"nodes": [{"kind": "teleporter"}]}, "nodes[0].kind: 'teleporter' is not one of"),
    ({"nodes": [{"kind": "sim"}, {"kind": "sim"}]}, "duplicate node 'road_sim'"),
    ({"nodes": [{"kind": "sim", "colour": "red"}]}, "unknown keys ['colour']"),
    ({"graph": []}, "non-empty 'nodes' list"),
])
def test_graph_file_errors_name_the_problem(graph, message):
    with pytest.raises(GraphError) as caught:
        parse_graph(graph, "test.yaml")
    assert message in str(caught.value)


def test_unknown_node_parameter_is_an_error():
    specs = parse_graph({"nodes": [{"kind": "sim", "parameters": {"scenaro": "roundabout"}}]})
    with pytest.raises(GraphError, match=r"has no parameter\(s\) \['scenaro'\]"):
        GraphRunner(specs)


def test_an_integer_for_a_duration_is_taken_and_wrong_parameter_types_are_named():
    specs = parse_graph({"nodes": [{"kind": "driver", "parameters": {"verdict_wait_s": 1}}]})
    with GraphRunner(specs) as runner:
        assert runner.node("road_driver").verdict_wait_s == 1.0
    specs = parse_graph({"nodes": [{"kind": "judge", "parameters": {"backend": 3}}]})
    with pytest.raises(GraphError, match=r"road_judge \(judge\): parameter backend=3 has the wrong type, expected STRING"):
        GraphRunner(specs)
    specs = parse_graph({"nodes": [{"kind": "driver", "parameters": {"verdict_wait_s": "soon"}}]})
    with pytest.raises(ValueError, match=r"verdict_wait_s='soon' is invalid: expected seconds in \[0, 60\]"):
        GraphRunner(specs)


FORMER_DEMO_GRAPH = {"nodes": [
    {"kind": "sim", "name": "road_sim", "parameters": {"scenario": "intersection", "seed": 7}},
    {"kind": "judge", "name": "road_judge", "parameters": {"backend": "vit", "explain_with_rules": True}},
    {"kind": "policy", "name": "road_policy", "parameters": {"policy": "ros_ws/models/policy_intersection_road.pt",
                                                             "episodes": 4}, "exit_when_finished": True},
]}
"""ros_ws/launch/demo.yaml before it moved to the ros2-launch front end (ROAD's own graph format)."""


def started_graph(specs) -> dict:
    """node name -> (published topics, subscribed topics) of a graph, as rclpy built it."""
    with GraphRunner(specs) as runner:
        return {node.get_fully_qualified_name(): (sorted(p.topic_name for p in node.publishers),
                                                  sorted(s.topic_name for s in node.subscriptions))
                for node in runner.nodes}


def test_the_front_end_demo_launch_file_starts_the_same_graph_as_the_former_one():
    memory_kg = ["road_judge.kg_uri=memory"]  # explain_with_rules without a loaded KG server
    specs = load_graph(REPO / "ros_ws" / "launch" / "demo.yaml", memory_kg)
    former = parse_graph(FORMER_DEMO_GRAPH)
    # The policy was a path relative to the checkout; now $(find-pkg-share) names the same file.
    assert Path(specs[2].parameters["policy"]).resolve() == (REPO / former[2].parameters["policy"]).resolve()
    former[2].parameters["policy"] = specs[2].parameters["policy"]
    former[1].parameters["kg_uri"] = "memory"
    assert [(s.kind, s.label, s.parameters, s.exit_when_finished) for s in specs] == \
        [(s.kind, s.label, s.parameters, s.exit_when_finished) for s in former]
    graph = started_graph(specs)
    assert set(graph) == {"/road_sim", "/road_judge", "/road_policy"}
    assert graph == started_graph(former)
    assert "/road/sim/bev" in graph["/road_sim"][0] and "/road/sim/bev" in graph["/road_judge"][1]


def test_launch_arguments_package_form_and_remaps(tmp_path):
    launch = tmp_path / "remapped.yaml"
    launch.write_text(yaml.safe_dump({"launch": [
        {"arg": {"name": "car", "default": "car1"}},
        {"node": {"pkg": "road_sim_node", "exec": "sim", "namespace": "/$(var car)", "param": [
            {"name": "seed", "value": "$(var car_seed)"}], "remap": [{"from": "road/sim/bev", "to": "camera/bev"}]}},
        {"arg": {"name": "car_seed", "default": "3"}},
    ]}))
    with pytest.raises(GraphError, match=r"\$\(var car_seed\) names no launch argument declared before it"):
        load_graph(launch)
    text = launch.read_text()
    launch.write_text(text.replace("- arg:\n    default: '3'\n    name: car_seed\n", "").replace(
        "launch:\n", "launch:\n- arg:\n    default: '3'\n    name: car_seed\n", 1))
    (spec,) = load_graph(launch, arguments={"car": "car7"})
    assert (spec.label, spec.parameters, spec.remaps) == ("/car7/road_sim", {"seed": 3}, [("road/sim/bev", "camera/bev")])
    graph = started_graph([spec])
    assert "/car7/camera/bev" in graph["/car7/road_sim"][0] and "/car7/road/sim/bev" not in graph["/car7/road_sim"][0]
    with pytest.raises(GraphError, match=r"no launch argument 'lane'; it declares \['car_seed', 'car'\]"):
        load_graph(launch, arguments={"lane": "2"})

    result = run_tool("launch", "road", "sim_demo.yaml", "episodes:=1", "--single-process", timeout=180)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "episode 0 (aggressive)" in result.stderr and "episode 1" not in result.stderr
    assert "graph stopped: finished" in result.stderr


@pytest.mark.parametrize("launch, message", [
    ({"launch": [{"group": {"push-ros-namespace": "a"}}]}, "launch[0]: action 'group' is not supported by road launch"),
    ({"launch": [{"node": {"pkg": "road_sim_node", "exec": "sim", "respawn": True}}]},
     "launch[0].node.respawn: key 'respawn' is not supported by road launch"),
    ({"launch": [{"node": {"pkg": "road_sim_node", "exec": "sim", "param": [{"from": "params.yaml"}]}}]},
     "launch[0].node.param[0].from: key 'from' is not supported by road launch"),
    ({"launch": [{"node": {"pkg": "road_sim_node", "exec": "sim", "param": [{"name": "seed", "value": "$(env SEED)"}]}}]},
     "launch[0].node.param[0].value: substitution $(env ...) is not supported by road launch"),
    ({"launch": [{"node": {"pkg": "road_sim_node", "exec": "sim", "on_exit": "restart"}}]},
     "launch[0].node.on_exit: 'restart' is not supported; only 'shutdown'"),
    ({"launch": [{"node": {"pkg": "turtlesim", "exec": "turtlesim_node"}}]}, "no node executable turtlesim turtlesim_node"),
    ({"launch": [{"arg": {"name": "episodes"}}]}, "launch argument 'episodes' has no default; pass episodes:=VALUE"),
    ({"nodes": [{"kind": "sim"}]}, "top-level key 'nodes' is ROAD's former graph format"),
    ({"launch": [], "description": "x"}, "expected one top-level key 'launch'"),
])
def test_launch_files_with_what_road_launch_does_not_support_are_refused_naming_the_key(tmp_path, launch, message):
    path = tmp_path / "test.yaml"
    path.write_text(yaml.safe_dump(launch))
    with pytest.raises(GraphError) as caught:
        load_graph(path)
    assert message in str(caught.value) and str(path) in str(caught.value)


def test_road_launch_names_an_unsupported_key_in_one_line(tmp_path):
    path = tmp_path / "respawning.yaml"
    path.write_text("launch:\n  - node: {pkg: road_sim_node, exec: sim, respawn: true}\n")
    result = run_tool("launch", str(path))
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f"road launch: {path}: launch[0].node.respawn: key 'respawn' is not supported by road launch; "
        "a node takes exec, name, namespace, on_exit, output, param, pkg, remap"]


def run_tool(*args, timeout=60):
    return subprocess.run(ROAD + list(args), capture_output=True, text=True, timeout=timeout, cwd=REPO)


def test_topic_tools_see_a_launched_multi_process_graph_which_stops_on_sigterm(tmp_path):
    # The backbone demo graph plus the live ViT judge on the shipped model (issue 4: a launched
    # sim + judge prints verdicts with `road topic echo /road/judge/verdict`).
    graph = yaml.safe_load(DEMO_GRAPH.read_text())
    graph["launch"].append({"node": {"pkg": "road_judge_node", "exec": "judge", "name": "road_judge", "param": [
        {"name": "backend", "value": "vit"}, {"name": "scenarios", "value": ["intersection"]}]}})
    graph_file = tmp_path / "sim_judge.yaml"
    graph_file.write_text(yaml.safe_dump(graph))
    launcher = subprocess.Popen(ROAD + ["launch", str(graph_file), "--set", "road_driver.episodes=1000"],
                                cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                start_new_session=True)
    node_pids = []
    try:
        # --wait 60: the graph was just launched; on a loaded 2-core machine its nodes (torch, the ViT)
        # took longer than the default 10 s to create their topics.
        echo = run_tool("topic", "echo", "/road/sim/collision", "--count", "1", "--timeout", "90", "--wait", "60", timeout=150)
        assert echo.returncode == 0, echo.stderr
        payload = json.loads(echo.stdout.split("\n---")[0])
        codec.validate(payload, "road/collision")
        assert "valid road/collision v1" in echo.stderr

        echo = run_tool("topic", "echo", "/road/judge/verdict", "--count", "1", "--timeout", "90", timeout=120)
        assert echo.returncode == 0, echo.stderr
        verdict = json.loads(echo.stdout.split("\n---")[0])
        codec.validate(verdict, "road/verdict")
        assert verdict["backend"] == "vit" and verdict["error"] is None
        assert verdict["liability_class"] in ("primary", "shared", "secondary")
        assert abs(sum(verdict["probabilities"].values()) - 1.0) < 1e-4

        listing = run_tool("topic", "list", "--wait", "5")  # discovery is slower on a loaded machine
        assert listing.returncode == 0, listing.stderr
        rows = {line.split()[0]: line.split() for line in listing.stdout.splitlines()[1:]}
        assert rows["/road/sim/bev"][1] == "sensor_msgs/msg/Image"
        assert rows["/road/policy/action"][1:] == ["std_msgs/msg/String", "1", "1"]

        image = run_tool("topic", "echo", "/road/sim/bev", "--count", "1", "--timeout", "30")
        summary = json.loads(image.stdout.split("\n---")[0])
        assert summary["width"] == 256 and summary["encoding"] == "rgb8" and len(summary["mean_per_channel"]) == 3

        # Each node reports once a second; 12 arrays hold the sim's even when discovery reaches its
        # process last (the judge's and the driver's came first under load).
        diagnostics = run_tool("topic", "echo", "/diagnostics", "--count", "12", "--timeout", "60")
        assert diagnostics.returncode == 0, diagnostics.stderr
        # Every node reports each topic it takes, by name, in the lines rqt_runtime_monitor shows.
        assert re.search(r"^\[(OK|WARN)\] /road_sim: /road/policy/action: accepted \d+, rejected \d+",
                         diagnostics.stdout, re.MULTILINE), diagnostics.stdout
        assert "    rejected: 0" in diagnostics.stdout

        # 10 s, not 3: a fresh-clone run beside two trainers (load about 4 on 2 cores) once saw no
        # observation in 3 s (a crash's verdict wait and the next reset at that load); alone it passed 4 of 4.
        hz = run_tool("topic", "hz", "/road/sim/observation", "--duration", "10")
        assert "average rate:" in hz.stdout
        node_pids = [int(pid) for pid in subprocess.run(["pgrep", "-P", str(launcher.pid)], capture_output=True,
                                                        text=True).stdout.split()]
        assert len(node_pids) >= 2  # one process per node of sim_demo.yaml
    finally:
        launcher.send_signal(signal.SIGTERM)
        try:
            output, _ = launcher.communicate(timeout=30)
        except subprocess.TimeoutExpired:  # a node left running holds the launcher's stdout open
            launcher.kill()
            output = "(the launcher's output did not end within 30 s)"
        time.sleep(0.5)
        alive = [pid for pid in node_pids if os.path.exists(f"/proc/{pid}")]
        for pid in alive:  # a failed run leaves no nodes behind
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
    assert alive == [], f"node processes outlived their launcher: {alive}"
    assert launcher.returncode == 0, output
    assert "graph stopped" in output


def test_node_processes_die_with_a_sigkilled_launcher():
    launcher = subprocess.Popen(ROAD + ["launch", str(DEMO_GRAPH), "--set", "road_driver.episodes=1000"],
                                cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    node_pids = []
    try:
        deadline = time.monotonic() + 60
        while len(node_pids) < 2 and time.monotonic() < deadline:
            time.sleep(0.5)
            node_pids = [int(pid) for pid in subprocess.run(["pgrep", "-P", str(launcher.pid)], capture_output=True,
                                                            text=True).stdout.split()]
        assert len(node_pids) >= 2
        launcher.send_signal(signal.SIGKILL)  # no cleanup code runs in the launcher
        launcher.wait(timeout=10)
        deadline = time.monotonic() + 15
        while any(os.path.exists(f"/proc/{pid}") for pid in node_pids) and time.monotonic() < deadline:
            time.sleep(0.2)
        alive = [pid for pid in node_pids if os.path.exists(f"/proc/{pid}")
                 and open(f"/proc/{pid}/stat").read().split()[2] != "Z"]
        assert alive == [], f"node processes outlived a SIGKILLed launcher: {alive}"
    finally:
        for pid in node_pids:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
