"""``road fuzz``: hostile messages against a live graph. No node may die, memory must hold, and the
graph must still do its job afterwards.

The graph file's nodes are started by the launcher, one process each (``road.launch.NodeProcesses``;
drivers drive without end, so that the fuzzing meets a graph at work). Once every node is up and a
first crash has been judged, the subscribed ROAD topics are read off the graph and each gets
``payloads`` messages of the categories of ``road.fuzz_payloads``, one category after the other,
in windows of half the topic's QoS depth closed by a sentinel message (see ``Fuzzer._fuzz``).
Rejections are read from the nodes' own counts on ``/diagnostics`` (per node and topic), so a
category's count is what its subscribers refused, and no window overflows a queue. Then each
simulator gets a normal episode: the graph's own driver, or one started for the check, drives
until a crash has been judged without error (or ``check_episodes`` episodes have passed).

Exit status 1 when a node died, a node's resident memory grew by more than ``MEMORY_GROWTH_LIMIT``,
or the normal episodes failed; a JSON report and each node's log go to ``--out``.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from msgs_json import topics
from road.fuzz_payloads import SENTINEL_PATTERN, PayloadMaker, categories, sentinel
from road.graph import NodeSpec, load_graph
from road_runtime.processes import resident_mb
from road_runtime.resources import package_path

DEFAULT_GRAPH = package_path("road", "launch", "demo.yaml")
MEMORY_GROWTH_LIMIT = 0.10
DRIVER_KINDS = ("driver", "policy")
FUZZED = tuple(t for t in topics.ALL if t not in (topics.DIAGNOSTICS, topics.CLOCK))
SENTINEL_WAIT_S = 10.0
"""How long a sentinel's rejection may take to come back before its window is taken as lost."""
NUDGE_AFTER_S = 0.5
"""A sentinel not back after this long is followed by another (see ``Fuzzer._fuzz``)."""


@dataclass
class FuzzConfig:
    graph: str = str(DEFAULT_GRAPH)
    """Graph file (ros_ws/launch/*.yaml) whose nodes are fuzzed."""
    overrides: list = field(default_factory=list)
    """NODE.PARAM=VALUE parameter overrides, as for road launch."""
    payloads: int = 10_000
    """Messages per subscribed topic (at least; spread evenly over the topic's categories)."""
    seed: int = 0
    """Seed of the payloads: the same seed sends the same messages."""
    out: str = "runs/fuzz"
    """Folder of the report (fuzz_report.json) and the node logs."""
    check_episodes: int = 20
    """Normal episodes per simulator at most while waiting for a judged crash."""
    startup_timeout_s: float = 180.0
    """How long the graph may take to come up and judge its first crash."""
    check_timeout_s: float = 300.0
    """How long the normal episodes may take, per simulator."""
    progress: bool = True

    def validate(self) -> None:
        for name, low in (("payloads", 1), ("check_episodes", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"--{name.replace('_', '-')} must be an integer >= {low}, got {value!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"--seed must be an integer >= 0, got {self.seed!r}")
        for name in ("startup_timeout_s", "check_timeout_s"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                flag = "--" + name.removesuffix("_s").replace("_", "-")
                raise ValueError(f"{flag} must be a positive number of seconds, got {value!r}")


@dataclass
class Target:
    """One subscribed topic as the graph has it."""

    name: str
    """Fully qualified topic name."""
    topic: topics.Topic
    subscribers: list[str]
    publisher: object = None
    sentinels: int = 0
    """Sentinels sent on the topic so far (each is rejected once by every subscriber)."""
    held_back: int = 0
    """Sentinels that needed a second one to come through (a busy node, or held back behind a malformed message)."""


@dataclass
class Row:
    topic: str
    category: str
    sent: int = 0
    rejected: int = 0
    seconds: float = 0.0


def road_topic(name: str) -> topics.Topic | None:
    """The ROAD topic a fully qualified name is (in any namespace), or None."""
    return topics.topic_named(name, FUZZED)


def graph_for_fuzzing(specs: list[NodeSpec]) -> list[NodeSpec]:
    """The graph as fuzzed: drivers drive without end and no node ends the graph by finishing."""
    fuzzed = []
    for spec in specs:
        spec = dataclasses.replace(spec, parameters=dict(spec.parameters), exit_when_finished=False)
        if spec.kind in DRIVER_KINDS:
            spec.parameters["episodes"] = 0
        fuzzed.append(spec)
    return fuzzed


def check_drivers(specs: list[NodeSpec]) -> list[NodeSpec]:
    """A scripted driver for each simulator namespace that has no driver of its own."""
    driven = {spec.namespace for spec in specs if spec.kind in DRIVER_KINDS}
    return [NodeSpec("driver", "road_fuzz_driver", spec.namespace, {"driver": "aggressive", "episodes": 0})
            for spec in specs if spec.kind == "sim" and spec.namespace not in driven]


def fully_qualified(spec: NodeSpec) -> str:
    return "/" + spec.label.lstrip("/")


class FuzzMonitor:
    """This process's node: publishes the payloads, reads diagnostics, episodes and verdicts.

    What it reads about the graph's work it takes only from the graph's own nodes (each message's
    publisher is known), never from its own fuzz publishers on the same topics.
    """

    def __init__(self, simulators: dict[str, str], judge_names: set[str]):
        import rclpy
        from rclpy.signals import SignalHandlerOptions

        from road_runtime.executor import make_executor
        from road_runtime.ros_support import MessageGate

        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node("road_fuzz", context=self.context, start_parameter_services=False)
        self.gate = MessageGate(self.node)
        self.executor = make_executor(self.context)
        self.executor.add_node(self.node)
        self.judge_names = judge_names
        self.rejected: dict[tuple[str, str], int] = {}
        """(node, topic) -> the largest rejection count it announced on /diagnostics."""
        self.episodes: dict[str, list[dict]] = {ns: [] for ns in simulators}
        self.current_episode: dict[str, int] = {ns: -1 for ns in simulators}
        self.verdicts: dict[str, dict] = {}
        self.sentinel_seen: dict[tuple[str, str], tuple[int, int]] = {}
        """(node, topic) -> (the latest sentinel it rejected, its rejection count then)."""
        for namespace, simulator in simulators.items():
            prefix = namespace.rstrip("/")
            self._listen(topics.EPISODE, prefix, {simulator}, lambda e, ns=namespace: self.episodes[ns].append(e))
            self._listen(topics.OBSERVATION, prefix, {simulator}, lambda o, ns=namespace: self._on_observation(ns, o))
            self._listen(topics.VERDICT, prefix, judge_names, lambda v: self.verdicts.__setitem__(v["collision_id"], v))

    def _listen(self, topic: topics.Topic, prefix: str, senders: set[str], callback) -> None:
        """``callback(payload)`` for valid messages of ``senders``; everything else is ignored
        quietly (most of it is this process's own fuzzing)."""
        from rclpy.serialization import deserialize_message
        from std_msgs.msg import String

        from msgs_json import codec
        from road_runtime.publisher_identity import PublisherDirectory, subscribe_with_sender
        from road_runtime.ros_support import qos

        name = f"{prefix}/{topic.name}"
        directory = PublisherDirectory(self.node, name)

        def receive(serialized: bytes, gid: bytes) -> None:
            sender = directory.sender(gid)
            if sender.node not in senders or sender.ambiguous:
                return
            try:
                callback(codec.decode(deserialize_message(serialized, String).data, topic.schema, topic.max_bytes))
            except codec.MessageError:
                pass
        subscribe_with_sender(self.node, String, name, qos(topic), receive)

    def _on_observation(self, namespace: str, observation: dict) -> None:
        self.current_episode[namespace] = max(self.current_episode[namespace], observation["episode"])

    def _on_diagnostics(self, array) -> None:
        from road_runtime.ros_support import diagnostic_counts

        for key, counts in diagnostic_counts(array).items():
            self.rejected[key] = max(self.rejected.get(key, 0), counts["rejected"])
            found = SENTINEL_PATTERN.search(counts["last_rejection"])
            if found and int(found.group(1)) > self.sentinel_seen.get(key, (-1, 0))[0]:
                self.sentinel_seen[key] = (int(found.group(1)), counts["rejected"])

    def sentinel_totals(self, target: Target, number: int) -> list[int] | None:
        """Each subscriber's rejection count as of sentinel ``number``; None while one has not rejected it."""
        seen = [self.sentinel_seen.get((node, target.name), (-1, 0)) for node in target.subscribers]
        return None if any(n < number for n, _ in seen) else [total for _, total in seen]

    def watch_diagnostics(self) -> None:
        """Subscribe to /diagnostics, where every node reports its counts (one array per rejection)."""
        from road_runtime.ros_support import MESSAGE_CLASSES, qos

        self.node.create_subscription(MESSAGE_CLASSES[topics.DIAGNOSTICS.msg_type], topics.DIAGNOSTICS.name,
                                      self._on_diagnostics, qos(topics.DIAGNOSTICS))

    def spin(self, seconds: float, until=None) -> bool:
        deadline = time.monotonic() + seconds
        while True:
            self.executor.spin_once(timeout_sec=min(0.02, max(0.0, deadline - time.monotonic())))
            if until is not None and until():
                return True
            if time.monotonic() >= deadline:
                return False

    def subscribed_topics(self, specs: list[NodeSpec]) -> dict[str, list[str]]:
        """Fully qualified ROAD topic -> the graph nodes that subscribe to it."""
        found: dict[str, list[str]] = {}
        for spec in specs:
            try:
                subscribed = self.node.get_subscriber_names_and_types_by_node(spec.name, spec.namespace or "/")
            except Exception:  # noqa: BLE001 - a node not discovered yet (NodeNameNonExistentError)
                continue
            for name, _types in subscribed:
                if road_topic(name) is not None:
                    found.setdefault(name, []).append(fully_qualified(spec))
        return found

    def rejected_on(self, target: Target) -> int:
        return sum(self.rejected.get((node, target.name), 0) for node in target.subscribers)

    def close(self) -> None:
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


class Fuzzer:
    def __init__(self, config: FuzzConfig):
        config.validate()
        self.config = config
        self.specs = graph_for_fuzzing(load_graph(config.graph, config.overrides))
        self.out = Path(config.out)
        self.simulators = {spec.namespace or "/": fully_qualified(spec) for spec in self.specs if spec.kind == "sim"}
        self.sim_namespaces = list(self.simulators)
        self.judges = {fully_qualified(spec) for spec in self.specs if spec.kind == "judge"}
        self.rows: list[Row] = []
        self.deaths: list[str] = []
        self.memory: dict[str, list] = {}
        self.checks: list[dict] = []
        self.notes: list[str] = []

    # --- phases -------------------------------------------------------------------------------
    def run(self) -> int:
        from road.launch import NodeProcesses

        log_dir = self.out / "logs"
        processes = NodeProcesses(self.specs, log_dir=log_dir)
        monitor = FuzzMonitor(self.simulators, self.judges)
        extra = None
        try:
            processes.start()
            targets = self._start_up(monitor, processes)
            self._measure(processes, "before")
            self._fuzz(monitor, processes, targets)
            self._measure(processes, "after")
            for target in targets:  # the fuzz publishers leave: a simulator served by one is free again
                monitor.node.destroy_publisher(target.publisher)
            drivers = check_drivers(self.specs)
            if drivers:
                extra = NodeProcesses(drivers, log_dir=log_dir).start()
            self._check_episodes(monitor, processes)
            self._deaths(processes)
        finally:
            if extra is not None:
                extra.stop()
            exit_codes = processes.stop()
            monitor.close()
        for label, code in exit_codes.items():
            if code not in (0, None) and not any(label in death for death in self.deaths):
                self.notes.append(f"{label} exited with code {code} when stopped")
        return self._report(log_dir)

    def _start_up(self, monitor: FuzzMonitor, processes) -> list[Target]:
        """Wait for every node and its subscriptions, then for a first judged crash (a warm graph:
        the ViT's first inference and the KG's first queries allocate what later ones reuse)."""
        deadline = time.monotonic() + self.config.startup_timeout_s
        found, stable_since = {}, time.monotonic()
        print(f"[road fuzz] starting {len(self.specs)} node(s) of {self.config.graph} (logs: {self.out / 'logs'})",
              file=sys.stderr)
        while time.monotonic() < deadline:
            monitor.spin(0.5)
            self._deaths(processes)
            if self.deaths:
                raise RuntimeError(f"a node died while the graph started: {'; '.join(self.deaths)}")
            now = monitor.subscribed_topics(self.specs)
            if now != found:
                found, stable_since = now, time.monotonic()
            subscribing = {node for nodes in found.values() for node in nodes}
            # Every ROAD node subscribes to something; a node that is up but subscribes to nothing
            # yet is still loading (the judge's models), and its topics would be missed.
            if all(fully_qualified(spec) in subscribing for spec in self.specs) and time.monotonic() - stable_since > 2.0:
                break
        else:
            raise RuntimeError(f"the graph did not come up within {self.config.startup_timeout_s:g}s (see the logs)")
        monitor.watch_diagnostics()
        driven = any(spec.kind in DRIVER_KINDS for spec in self.specs)
        if driven and self.judges:
            judged = monitor.spin(max(1.0, deadline - time.monotonic()), until=lambda: bool(monitor.verdicts))
            if not judged:
                self.notes.append("no crash was judged before the fuzzing began: memory 'before' is of a cold judge")
        monitor.spin(3.0 if driven else 0.5)  # a few more episodes: what a warm graph holds, not a cold one
        found = monitor.subscribed_topics(self.specs)
        targets = []
        from road_runtime.ros_support import MESSAGE_CLASSES, qos

        for name, subscribers in sorted(found.items()):
            topic = road_topic(name)
            publisher = monitor.node.create_publisher(MESSAGE_CLASSES[topic.msg_type], name, qos(topic))
            targets.append(Target(name, topic, sorted(set(subscribers)), publisher))
        monitor.spin(10.0, until=lambda: all(t.publisher.get_subscription_count() >= len(t.subscribers) for t in targets))
        monitor.spin(1.0)  # the readers match the new writers a moment after the writers match them
        return targets

    def _fuzz(self, monitor: FuzzMonitor, processes, targets: list[Target]) -> None:
        """Each category in windows of half the topic's QoS depth, each window closed by a sentinel.

        A sentinel is a message every subscriber rejects with a reason that carries its number. A
        subscriber handles one publisher's messages in order, so once its diagnostic for sentinel
        k is in, it has dealt with everything sent before k, and the rejection count it
        announced then is exact: a category's rejections are the difference of two sentinels'
        counts, less the sentinels between them. Waiting for it also keeps the subscriber's queue
        half free for the graph's own messages: a full KEEP_LAST queue drops its oldest message,
        which may be a simulator's episode end (a driver then ends the episode from its last
        observation, after ``response_timeout_s``).
        """
        from std_msgs.msg import String

        from road_runtime.progress import Progress

        maker = PayloadMaker(self.config.seed)
        plan = [(target, category, math.ceil(self.config.payloads / len(categories(target.topic))))
                for target in targets for category in categories(target.topic)]
        bar = Progress(total=sum(count for *_, count in plan), desc="fuzz", unit="msg", enabled=self.config.progress)

        def publish(target: Target, payload) -> None:
            target.publisher.publish(String(data=payload) if isinstance(payload, str) else payload)

        def close_window(target: Target) -> list[int] | None:
            """Send the next sentinel; each subscriber's count once all have rejected it (None: lost).

            A sentinel that does not come back soon is followed by another: Fast DDS can hold a
            writer's message back behind a malformed one of the same writer until its next message
            arrives (measured under either executor: after bytes that do not deserialize, and after
            an empty payload), and the second pushes the first through."""
            deadline = time.monotonic() + SENTINEL_WAIT_S
            while time.monotonic() < deadline:
                target.sentinels += 1
                number = target.sentinels
                publish(target, sentinel(target.topic, number))
                if monitor.spin(NUDGE_AFTER_S, until=lambda: monitor.sentinel_totals(target, number) is not None):
                    return monitor.sentinel_totals(target, number)
                target.held_back += 1
            return None

        try:
            for target in targets:
                baseline = close_window(target)
                for t, category, count in plan:
                    if t is not target:
                        continue
                    bar.set_description(f"{target.name} {category}")
                    row, began, first_sentinel = Row(target.name, category), time.monotonic(), target.sentinels
                    self.rows.append(row)
                    # Half the queue: the graph's own messages share it, and a full queue drops its oldest.
                    window = max(1, target.topic.depth // 2 - 1)
                    for index in range(count):
                        publish(target, maker.make(target.topic, category))
                        row.sent += 1
                        bar.update(1)
                        if (index + 1) % window == 0 and index + 1 < count:
                            close_window(target)
                    end = close_window(target)
                    if baseline is None or end is None:  # a sentinel got lost: the nodes' latest counts instead
                        self.notes.append(f"{target.name} {category}: a sentinel's rejection did not come back "
                                          f"within {SENTINEL_WAIT_S:g}s; its count is the nodes' latest")
                        end = [monitor.rejected.get((node, target.name), 0) for node in target.subscribers]
                        baseline = baseline or [0] * len(end)
                    between = target.sentinels - first_sentinel  # each rejected once by every subscriber
                    row.rejected = sum(end) - sum(baseline) - between * len(target.subscribers)
                    row.seconds = round(time.monotonic() - began, 2)
                    baseline = end
                    self._deaths(processes, during=f"{target.name} {category}")
        finally:
            bar.close()
        for target in targets:
            if target.held_back:
                self.notes.append(f"{target.name}: {target.held_back} sentinel(s) needed a second one (a node busy "
                                  f"for over {NUDGE_AFTER_S:g}s, or a message held back behind a malformed one)")

    def _check_episodes(self, monitor: FuzzMonitor, processes) -> None:
        """Per simulator: episodes after the fuzzing until a crash is judged without error."""
        for namespace in self.sim_namespaces:
            started_after = monitor.current_episode[namespace]
            seen = len(monitor.episodes[namespace])
            result = {"namespace": namespace, "episodes": 0, "crash": None, "ok": False, "reason": ""}
            deadline = time.monotonic() + self.config.check_timeout_s
            while time.monotonic() < deadline and result["episodes"] < self.config.check_episodes:
                monitor.spin(0.2)
                fresh = [e for e in monitor.episodes[namespace][seen:] if e["episode"] > started_after]
                seen = len(monitor.episodes[namespace])
                for episode in fresh:
                    result["episodes"] += 1
                    result.setdefault("outcomes", []).append(episode["outcome"])
                    if episode["outcome"] == "crash" and self.judges and result["crash"] is None:
                        verdict_in = monitor.spin(5.0, until=lambda: episode["collision_id"] in monitor.verdicts)
                        verdict = monitor.verdicts.get(episode["collision_id"]) if verdict_in else None
                        result["crash"] = {"episode": episode["episode"], "collision_id": episode["collision_id"],
                                           "verdict": verdict}
                if result["episodes"] and (not self.judges or result["crash"] is not None):
                    break
                self._deaths(processes, during=f"the normal episodes of {namespace}")
            result["ok"], result["reason"] = self._judge_check(result)
            self.checks.append(result)

    def _judge_check(self, result: dict) -> tuple[bool, str]:
        if not result["episodes"]:
            return False, f"no episode completed within {self.config.check_timeout_s:g}s after the fuzzing"
        if not self.judges:
            return True, f"{result['episodes']} episode(s) completed (no judge in the graph)"
        crash = result["crash"]
        if crash is None:
            return False, f"no crash in {result['episodes']} episode(s): the judge was not exercised"
        verdict = crash["verdict"]
        if verdict is None:
            return False, f"no verdict on {crash['collision_id']} from {', '.join(sorted(self.judges))} within 5s"
        if verdict["error"] is not None:
            return False, f"error verdict on {crash['collision_id']}: {verdict['error']}"
        explained = verdict.get("explanation")
        text = (f"episode {crash['episode']} crashed and was judged {verdict['liability_class']} "
                f"(ratio {verdict['liability_ratio']:g}, {verdict['backend']}")
        text += f"; rules: {explained['grade']}, {', '.join(explained['articles'][:2])})" if explained else ")"
        return True, text

    def _deaths(self, processes, during: str = "") -> None:
        for spec, code in processes.exited():
            if not any(death.startswith(spec.label + " ") for death in self.deaths):
                self.deaths.append(f"{spec.label} exited with code {code}" + (f" during {during}" if during else ""))

    def _measure(self, processes, when: str) -> None:
        for spec, proc in processes.children:
            self.memory.setdefault(spec.label, [None, None, proc.pid])[0 if when == "before" else 1] = resident_mb(proc.pid)

    # --- report -------------------------------------------------------------------------------
    def _report(self, log_dir: Path) -> int:
        from road_runtime.atomic import write_json

        grown = [(label, before, after) for label, (before, after, _) in self.memory.items()
                 if before and after and (after - before) / before > MEMORY_GROWTH_LIMIT]
        failed_checks = [c for c in self.checks if not c["ok"]]
        print(self.table())
        for check in self.checks:
            print(f"normal episodes in {check['namespace']}: {'ok' if check['ok'] else 'FAILED'}: {check['reason']}")
        for note in self.notes:
            print(f"note: {note}")
        failures = [f"node death: {d}" for d in self.deaths]
        failures += [f"{label} grew from {b:.0f} MB to {a:.0f} MB (limit +{MEMORY_GROWTH_LIMIT:.0%})" for label, b, a in grown]
        failures += [f"normal episodes in {c['namespace']}: {c['reason']}" for c in failed_checks]
        report = {"graph": self.config.graph, "seed": self.config.seed, "payloads_per_topic": self.config.payloads,
                  "rows": [dataclasses.asdict(r) for r in self.rows], "deaths": self.deaths,
                  "memory_mb": {label: {"before": b, "after": a} for label, (b, a, _) in self.memory.items()},
                  "checks": self.checks, "notes": self.notes, "failures": failures}
        write_json(self.out / "fuzz_report.json", report)
        print(f"report: {self.out / 'fuzz_report.json'}; node logs: {log_dir}")
        if failures:
            print("road fuzz: FAILED: " + "; ".join(failures), file=sys.stderr)
            return 1
        print(f"road fuzz: passed: {sum(r.sent for r in self.rows)} payloads, 0 node deaths, memory within "
              f"{MEMORY_GROWTH_LIMIT:.0%}, normal episodes judged")
        return 0

    def table(self) -> str:
        lines = ["| topic | category | sent | rejected |", "|---|---|---|---|"]
        for row in self.rows:
            lines.append(f"| `{row.topic}` | {row.category} | {row.sent} | {row.rejected} |")
        totals: dict[str, list[int]] = {}
        for row in self.rows:
            totals.setdefault(row.topic, [0, 0])
            totals[row.topic][0] += row.sent
            totals[row.topic][1] += row.rejected
        lines += ["", "| topic | sent | rejected |", "|---|---|---|"]
        lines += [f"| `{topic}` | {sent} | {rejected} |" for topic, (sent, rejected) in totals.items()]
        lines += ["", f"node deaths: {len(self.deaths)}", "", "| node | pid | RSS before (MB) | RSS after (MB) | change |",
                  "|---|---|---|---|---|"]
        for label, (before, after, pid) in self.memory.items():
            change = f"{(after - before) / before:+.1%}" if before and after else "-"
            lines.append(f"| {label} | {pid} | {before or 0:.0f} | {after or 0:.0f} | {change} |")
        return "\n".join(lines)


def run_fuzz(args) -> int:
    config = FuzzConfig(graph=args.graph, overrides=args.set, payloads=args.payloads, seed=args.seed, out=args.out,
                        check_episodes=args.check_episodes, startup_timeout_s=args.startup_timeout,
                        check_timeout_s=args.check_timeout, progress=not args.quiet)
    return Fuzzer(config).run()


def register(sub) -> None:
    fuzz = sub.add_parser("fuzz", help="hostile messages against a live graph: no node may die",
                          description="Starts the nodes of a graph file (one process each), sends at least --payloads "
                                      "generated messages to every subscribed ROAD topic (malformed, oversized, deep, "
                                      "wrong types and values, stale and foreign commands, bad frames, raw bytes), then "
                                      "runs normal episodes until a crash is judged. Prints sent and rejected per topic "
                                      "and category, node deaths and resident memory before and after; exit status 1 if "
                                      "a node died, memory grew over 10 %, or the normal episodes failed.")
    fuzz.add_argument("graph", nargs="?", default=str(DEFAULT_GRAPH),
                      help="graph file (default ros_ws/launch/demo.yaml)")
    fuzz.add_argument("--payloads", type=int, default=10_000, help="messages per subscribed topic (default 10000)")
    fuzz.add_argument("--seed", type=int, default=0, help="seed of the payloads (default 0)")
    fuzz.add_argument("--set", action="append", default=[], metavar="NODE.PARAM=VALUE",
                      help="override a node parameter (repeatable), as for road launch")
    fuzz.add_argument("--out", default="runs/fuzz", help="report and node logs (default runs/fuzz)")
    fuzz.add_argument("--check-episodes", type=int, default=20,
                      help="normal episodes per simulator at most while waiting for a judged crash (default 20)")
    fuzz.add_argument("--startup-timeout", type=float, default=180.0, help="seconds for the graph to come up (default 180)")
    fuzz.add_argument("--check-timeout", type=float, default=300.0, help="seconds for the normal episodes (default 300)")
    fuzz.add_argument("--quiet", action="store_true", help="no progress bar")
    fuzz.set_defaults(func=run_fuzz)
