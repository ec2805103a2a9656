"""``road``: the one command of ROAD. ``road --help`` lists the sub-commands."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from road_runtime.numerics import pin_portable_math

pin_portable_math()  # before numpy: the same episode from a seed on every x86-64 CPU (road_runtime/numerics.py)


def _ros_defaults() -> None:
    # Keep discovery on this machine unless the user chose otherwise: a demo or a test must not
    # talk to (or be disturbed by) other ROS 2 graphs on the network.
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")


def _parse_params(items: list[str]) -> dict:
    from road.graph import read_yaml

    params = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"parameter {item!r}: expected KEY=VALUE")
        params[key] = read_yaml(value, f"parameter {item!r}")
    return params


def launch_file_and_arguments(words: list[str]) -> tuple[Path, dict[str, str]]:
    """``[PKG] FILE [NAME:=VALUE ...]`` as ``ros2 launch`` reads it: FILE is a path, or with PKG a file
    name in that package's launch folder (``road launch road demo.yaml``)."""
    from road.graph import GraphError
    from road_runtime.resources import ResourceError, package_share

    arguments = dict(word.split(":=", 1) for word in words if ":=" in word)
    names = [word for word in words if ":=" not in word]
    if len(names) == 1:
        return Path(names[0]), arguments
    if len(names) != 2:
        raise GraphError(f"expected FILE or PKG FILE before the NAME:=VALUE arguments, got {names}")
    package, name = names
    try:
        path = package_share(package) / "launch" / name
    except ResourceError as exc:
        raise GraphError(str(exc)) from None
    if not path.is_file():
        raise GraphError(f"package {package} has no launch file {name!r} (looked for {path})")
    return path, arguments


def cmd_launch(args) -> int:
    from road.graph import GraphError, load_graph
    from road.launch import run_multi_process, run_single_process

    try:
        path, arguments = launch_file_and_arguments(args.graph)
        specs = load_graph(path, args.set, arguments)
        runner = run_single_process if args.single_process else run_multi_process
        return runner(specs, timeout_s=args.timeout)
    except (GraphError, ValueError, RuntimeError) as exc:  # bad file, bad parameter, a node that cannot start
        print(f"road launch: {exc}", file=sys.stderr)
        return 2


def cmd_run(args) -> int:
    from road.graph import NODE_KINDS, NodeSpec
    from road.launch import run_node

    params = _parse_params(args.param)
    if args.params_json:
        extra = json.loads(args.params_json)
        if not isinstance(extra, dict):
            raise ValueError(f"--params-json must be a JSON object of parameter names to values, got {type(extra).__name__}")
        params.update(extra)
    from rclpy.validate_namespace import validate_namespace
    from rclpy.validate_node_name import validate_node_name

    # Checked before rclpy builds the node: a bad name there also leaves a RuntimeWarning behind.
    validate_node_name(args.name or NODE_KINDS[args.kind][2])
    if args.namespace:
        validate_namespace(args.namespace)
    remaps = []
    for item in args.remap:
        source, sep, target = item.partition(":=")
        if not (sep and source and target):
            raise ValueError(f"--remap {item!r}: expected FROM:=TO")
        remaps.append((source, target))
    spec = NodeSpec(args.kind, args.name or NODE_KINDS[args.kind][2], args.namespace or "", params,
                    exit_when_finished=args.exit_when_finished, remaps=remaps)
    return run_node(spec)


def cmd_topic(args) -> int:
    from road import topic_tools

    if args.verb == "list":
        return topic_tools.cmd_list(args.wait)
    if args.verb == "echo":
        return topic_tools.cmd_echo(args.topic, args.count, args.timeout, args.wait)
    return topic_tools.cmd_hz(args.topic, args.window, args.duration, args.wait)


def cmd_demo(args) -> int:
    from road.demo import run_demo

    return run_demo(args)


def cmd_bench_sim(args) -> int:
    from road.bench import bench_sim

    return bench_sim(args)


def cmd_bench_judge(args) -> int:
    from road.bench_judge import bench_judge

    return bench_judge(args)


def cmd_bench_train(args) -> int:
    from road.bench_train import bench_train

    return bench_train(args)


def build_parser() -> argparse.ArgumentParser:
    from msgs_json.vocabulary import CORES, JUDGE_BACKENDS, SCENARIOS
    from road.graph import NODE_KINDS

    parser = argparse.ArgumentParser(
        prog="road",
        description="ROAD: responsibility-oriented reward design over a ROS 2 node graph. "
                    "Nodes talk over DDS; discovery stays on localhost unless ROS_AUTOMATIC_DISCOVERY_RANGE is set.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    demo = sub.add_parser("demo", help="the main job: run the graph on both scenarios and print what happens")
    demo.add_argument("--episodes", type=int, default=4, help="episodes per scenario (default 4)")
    demo.add_argument("--scenario", choices=[*SCENARIOS, "both"], default="both")
    demo.add_argument("--seed", type=int, default=7, help="simulator seed (default 7)")
    demo.add_argument("--driver", choices=["aggressive", "cautious", "random", "mixed"],
                      help="drive with a scripted driver instead of the shipped policy")
    demo.add_argument("--out", default="runs/demo", help="where the key-frame strip PNG and the run's bag demo.mcap go (default runs/demo)")
    demo.add_argument("--kg-uri", default="", help="the judge's knowledge graph: '' embedded FalkorDB (default, after "
                                                   "`road kg load`), bolt://..., or memory")
    demo.set_defaults(func=cmd_demo)

    launch = sub.add_parser("launch", help="start the nodes of a ros2-launch YAML file (ros_ws/launch/*.yaml)",
                            usage="road launch [PKG] FILE [NAME:=VALUE ...] [--single-process] [--set NODE.PARAM=VALUE] "
                                  "[--timeout S]",
                            description="Start every node of a launch file in the ros2 launch YAML front end (the subset "
                                        "docs/launch.md lists; anything else is refused, naming the key). Default: one "
                                        "process per node; --single-process: all nodes on one executor. Ctrl-C or SIGTERM "
                                        "stops everything; the graph also stops when a node with on_exit: shutdown is "
                                        "done or any node process exits.")
    launch.add_argument("graph", nargs="+", metavar="[PKG] FILE [NAME:=VALUE ...]",
                        help="a launch file, e.g. ros_ws/launch/sim_demo.yaml, or a package and a file in its launch "
                             "folder (road sim_demo.yaml); then launch arguments, e.g. episodes:=2")
    launch.add_argument("--single-process", action="store_true", help="all nodes in this process on one executor")
    launch.add_argument("--set", action="append", default=[], metavar="NODE.PARAM=VALUE",
                        help="override a node parameter (repeatable), e.g. --set road_sim.scenario=roundabout")
    launch.add_argument("--timeout", type=float, default=None, help="stop after this many seconds")
    launch.set_defaults(func=cmd_launch)

    run = sub.add_parser("run", help="run one node in this process (what `road launch` starts per node)")
    run.add_argument("kind", choices=sorted(NODE_KINDS))
    run.add_argument("--name", help="node name (default: the kind's usual name)")
    run.add_argument("--namespace", help="ROS namespace, e.g. /car1")
    run.add_argument("-p", "--param", action="append", default=[], metavar="KEY=VALUE", help="node parameter (repeatable)")
    run.add_argument("--params-json", help="node parameters as a JSON object")
    run.add_argument("--exit-when-finished", action="store_true", help="exit once the node reports it is finished")
    run.add_argument("--remap", action="append", default=[], metavar="FROM:=TO", help="remap a topic name (repeatable)")
    run.set_defaults(func=cmd_run)

    topic = sub.add_parser("topic", help="inspect live topics: list, echo, hz")
    verbs = topic.add_subparsers(dest="verb", required=True, metavar="VERB")
    t_list = verbs.add_parser("list", help="topics with their types and publisher/subscriber counts")
    t_list.add_argument("--wait", type=float, default=2.0, help="seconds to discover the graph (default 2)")
    t_echo = verbs.add_parser("echo", help="print messages; JSON pretty-printed and validated, images summarised")
    t_echo.add_argument("topic")
    t_echo.add_argument("--count", type=int, default=0, help="exit after N messages (default: run until Ctrl-C)")
    t_echo.add_argument("--timeout", type=float, default=0, help="give up after this many seconds (default: never)")
    t_echo.add_argument("--wait", type=float, default=10.0, help="seconds to wait for the topic to appear (default 10)")
    t_hz = verbs.add_parser("hz", help="print the receive rate of a topic every second")
    t_hz.add_argument("topic")
    t_hz.add_argument("--window", type=int, default=100, help="intervals averaged (default 100)")
    t_hz.add_argument("--duration", type=float, default=0, help="stop after this many seconds (default: Ctrl-C)")
    t_hz.add_argument("--wait", type=float, default=10.0, help="seconds to wait for the topic to appear (default 10)")
    topic.set_defaults(func=cmd_topic)

    bench = sub.add_parser("bench", help="benchmarks that print ratios measured in one run")
    benches = bench.add_subparsers(dest="bench", required=True, metavar="BENCH")
    b_sim = benches.add_parser("sim", help="steps/s of every simulation core, the session's cost split, the graph's",
                               description="Runs the same episodes (same seeds, same action sequence) as the environment "
                                           "alone on every core (stock, fast, vector) in alternating rounds, wall clock "
                                           "and CPU time, with their ratios to stock (vector: goal >= 15); the ROS-free "
                                           "session on --core as the sim node drives it, with its time per step split into "
                                           "environment, impact capture, rendering, payloads, encoding and publishing "
                                           "(goal: all but the environment <= 10 % of it), with a frame every step and with "
                                           "impact frames only; and the sim node in its own process driven over DDS "
                                           "(graph/env, goal >= 0.9).")
    b_sim.add_argument("--scenario", choices=[*SCENARIOS, "both"], default="both")
    b_sim.add_argument("--steps", type=int, default=300, help="policy steps per measurement (default 300)")
    b_sim.add_argument("--core", choices=CORES, default="stock", help="simulation core of the session and graph runs")
    b_sim.add_argument("--frame-every", type=int, default=1,
                       help="the graph run's sim node frame_every (1: a frame every step, 0: impact frames only)")
    b_sim.add_argument("--rounds", type=int, default=10, help="alternating rounds of the environment runs (default 10)")
    b_sim.add_argument("--seed", type=int, default=0)
    b_sim.set_defaults(func=cmd_bench_sim)
    b_judge = benches.add_parser("judge", help="ViT latency per collision and collision -> verdict latency over DDS",
                                 description="Measures the shipped ViT's predict time on real collision frames (p50/p99) "
                                             "and, with sim and judge nodes in their own processes, the time from a "
                                             "collision event's BEV stamp to its verdict's arrival (goal: p99 <= 15 ms). "
                                             "The simulator runs as in training: vector core, impact frames only.")
    b_judge.add_argument("--scenario", choices=[*SCENARIOS, "both"], default="both")
    b_judge.add_argument("--collisions", type=int, default=100, help="collisions per measurement (default 100)")
    b_judge.add_argument("--backend", choices=JUDGE_BACKENDS, default="vit", help="judge backend of the end-to-end run")
    b_judge.add_argument("--seed", type=int, default=0)
    b_judge.add_argument("--core", choices=CORES, default="vector", help="simulation core of the end-to-end run (default vector)")
    b_judge.add_argument("--frame-every", type=int, default=0, choices=[0, 1],
                         help="sim node frame_every of the end-to-end run: 0 impact frames only, as in training "
                              "(default); 1 a frame every step, as road demo")
    b_judge.set_defaults(func=cmd_bench_judge)
    b_train = benches.add_parser("train", help="PPO steps/s through the graph (1 and 2 simulators) against PPO without it",
                                 description="Times road policy train's learner, judges and simulator processes (1 and 2 "
                                             "simulators, rules judge) against SB3 PPO on the same environment, core, network "
                                             "and rollout in one process without the graph (the limit); prints PPO steps/s, "
                                             "graph/limit (goal >= 0.8) and 2 simulators / 1 (goal >= 1.6), and what the "
                                             "learner's numpy forward pass gains over torch's (graph, 1 simulator); then each "
                                             "configuration's wall time per PPO step split into rollout and update, and what "
                                             "two simulators gain on the rollout alone.")
    b_train.add_argument("--scenario", choices=[*SCENARIOS, "both"], default="both")
    b_train.add_argument("--core", choices=CORES, default="vector", help="simulation core (default vector)")
    b_train.add_argument("--n-steps", type=int, default=512, help="rollout length across simulators (default 512)")
    b_train.add_argument("--rounds", type=int, default=3, help="timed rollouts and updates per configuration (default 3)")
    b_train.add_argument("--policy-net", choices=["attention", "mlp"], default="attention")
    b_train.add_argument("--envs-per-sim", type=int, default=1, metavar="N",
                         help="environments each simulator process steps, commanded in one batch message per step "
                              "(the limit runs N in its one process; default 1)")
    b_train.add_argument("--seed", type=int, default=0)
    b_train.set_defaults(func=cmd_bench_train)
    from road import bag_tools, fuzz

    fuzz.register(sub)
    bag_tools.register(sub)
    _register_optional(sub, benches)
    return parser


def _register_optional(sub, benches) -> None:
    """Command groups that live with their packages (kg/, road_judge_node/, road_policy_node/, ...)."""
    from kg import cli as kg_cli
    from road_judge_node import cli as judge_cli
    from road import policy_cli
    from road_sim_node import equivalence

    kg_cli.register(sub)
    judge_cli.register(sub)  # road dataset ...
    judge = sub.add_parser("judge", help="judge collisions: rules (knowledge graph), train and eval (ViT)")
    verbs = judge.add_subparsers(dest="verb", required=True, metavar="VERB")
    kg_cli.register_judge_rules(verbs)
    judge_cli.register_judge_verbs(verbs)
    policy_cli.register(sub)
    equivalence.register(benches)


ROAD_PACKAGES = frozenset({"road", "road_runtime", "kg", "msgs_json", "road_sim_node", "road_judge_node", "road_policy_node"})


def is_bad_input(exc: BaseException) -> bool:
    """Whether ``exc`` reports something wrong with what the user gave (an argument, parameter,
    file or payload) rather than a bug: such errors end a command with one line and status 2."""
    if isinstance(exc, (ValueError, OSError, RecursionError)):  # json, Unicode, MessageError, files
        return True
    module = type(exc).__module__
    if module.split(".")[0] in ROAD_PACKAGES and isinstance(exc, RuntimeError):  # PolicyFileError & co.
        return True
    return module == "rclpy.exceptions" and not isinstance(exc, RuntimeError)  # parameter and name errors


def one_line(exc: BaseException) -> str:
    if isinstance(exc, RecursionError):
        return "the input is nested too deeply to read"
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    text = lines[0] if lines else type(exc).__name__
    if len(text) > ONE_LINE_CHARS:  # e.g. a payload echoed back: say how much is not shown
        text = f"{text[:ONE_LINE_CHARS]}... ({len(text) - ONE_LINE_CHARS} more characters)"
    if len(lines) > 1:
        text += f" ({len(lines) - 1} more lines; ROAD_DEBUG=1 shows the whole error)"
    return text


ONE_LINE_CHARS = 500
"""Longest error text shown before it is cut (with a count of what was cut)."""


def main(argv: list[str] | None = None) -> int:
    _ros_defaults()
    args = build_parser().parse_args(argv)
    from road_runtime.executor import executor_choice

    try:
        executor_choice()  # a bad ROAD_EXECUTOR stops every command here, not deep inside one
    except ValueError as exc:
        print(f"road: {exc}", file=sys.stderr)
        return 2
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("road: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - bad input gets one line; a bug keeps its traceback
        if not is_bad_input(exc) or os.environ.get("ROAD_DEBUG"):
            raise
        print(f"road {getattr(args, 'command', '')}: error: {one_line(exc)}".replace("  ", " "), file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
