"""Running a graph: all nodes on one executor in this process, or one process per node."""

from __future__ import annotations

import gc
import json
import os
import signal
import subprocess
import sys
import time
from contextlib import contextmanager

from road.graph import GraphError, NodeSpec, create_node, node_class
from road_runtime.processes import start_child, stop_children


@contextmanager
def stop_on_signals():
    """Yield a dict whose 'stop' turns True on SIGINT/SIGTERM (restoring the handlers after)."""
    state = {"stop": False, "signal": None}

    def handler(signum, _frame):
        state["stop"], state["signal"] = True, signal.Signals(signum).name

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield state
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


class GraphRunner:
    """Owns one rclpy Context, the nodes of a graph and the executor of ``road_runtime.executor.make_executor``."""

    def __init__(self, specs: list[NodeSpec], extra_nodes=()):
        import rclpy
        from rclpy.signals import SignalHandlerOptions

        from road_runtime.executor import executor_class

        executor_type = executor_class()  # before the context: a bad ROAD_EXECUTOR leaves nothing to clean up
        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.specs = specs
        self.nodes = []
        try:
            for spec in specs:
                self.nodes.append(create_node(spec, self.context))
            for make in extra_nodes:
                self.nodes.append(make(self.context))
        except BaseException:
            self.close()
            raise
        self.executor = executor_type(context=self.context)
        for node in self.nodes:
            self.executor.add_node(node)

    def node(self, label: str):
        for spec, node in zip(self.specs, self.nodes):
            if spec.label == label or spec.name == label:
                return node
        raise KeyError(label)

    def finished(self) -> bool:
        """True when a node marked exit_when_finished reports it is finished."""
        return any(spec.exit_when_finished and getattr(node, "finished", False)
                   for spec, node in zip(self.specs, self.nodes))

    def spin(self, timeout_s: float | None = None, until=None, drain_s: float = 0.3) -> str:
        """Spin until a finished node, ``until()``, the timeout, or a signal; returns the reason.

        After a node finishes, messages already in flight (its last episode's events) are still
        delivered for ``drain_s`` seconds.
        """
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        with stop_on_signals() as state:
            while self.rclpy.ok(context=self.context):
                self.executor.spin_once(timeout_sec=0.05)
                if state["stop"]:
                    return state["signal"]
                if self.finished():
                    drain_end = time.monotonic() + drain_s
                    while time.monotonic() < drain_end and not state["stop"]:
                        self.executor.spin_once(timeout_sec=0.02)
                    return "finished"
                if until is not None and until():
                    return "condition"
                if deadline is not None and time.monotonic() > deadline:
                    return "timeout"
        return "shutdown"

    def close(self) -> None:
        # Executor first, then each node, then the context (ros2/examples composed.py order).
        try:
            if hasattr(self, "executor"):
                self.executor.shutdown(timeout_sec=1.0)
        finally:
            for node in reversed(self.nodes):
                node.destroy_node()
            self.nodes = []
            self.rclpy.try_shutdown(context=self.context)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def freeze_startup_heap() -> None:
    """Collect once, then exempt every object alive now from the garbage collector.

    A node process holds a few hundred thousand start-up objects (torch, timm, highway-env, rclpy).
    A full collection walks them all: 115-360 ms measured in the judge process, each such pause
    landing on whatever collision is being judged then. Frozen, they are never walked again; only
    objects made while running are. Meant for once per process, after its graph is built: reference
    cycles among frozen objects are never collected, so a second call (a second graph in the same
    process) does nothing rather than freeze the first graph's leftovers too.
    """
    if gc.get_freeze_count():
        return
    gc.collect()
    gc.freeze()


def run_single_process(specs: list[NodeSpec], timeout_s: float | None = None) -> int:
    with GraphRunner(specs) as runner:
        freeze_startup_heap()
        reason = runner.spin(timeout_s)
    print(f"[road launch] graph stopped: {reason}", file=sys.stderr)
    return 0 if reason in ("finished", "SIGINT", "SIGTERM", "timeout", "shutdown") else 1


def start_node_process(spec: NodeSpec, **popen_kwargs) -> subprocess.Popen:
    """``road run`` of ``spec`` as a child process that dies with this one (a killed launcher or
    trainer never leaves simulators running)."""
    return start_child(node_command(spec), env=popen_kwargs.pop("env", os.environ.copy()), **popen_kwargs)


def node_command(spec: NodeSpec) -> list[str]:
    command = [sys.executable, "-m", "road.cli", "run", spec.kind, "--name", spec.name,
               "--params-json", json.dumps(spec.parameters)]
    if spec.namespace:
        command += ["--namespace", spec.namespace]
    if spec.exit_when_finished:
        command.append("--exit-when-finished")
    for source, target in spec.remaps:
        command += ["--remap", f"{source}:={target}"]
    return command


class NodeProcesses:
    """The node processes of a graph, one per spec: started together, watched, stopped together.

    ``road launch`` runs a graph with it; ``road fuzz`` uses it to keep every node in a process of
    its own, so that a node's death and its resident memory can be read from outside.
    """

    def __init__(self, specs: list[NodeSpec], stop_grace_s: float = 5.0, log_dir=None, **popen_kwargs):
        self.specs = specs
        self.stop_grace_s = stop_grace_s
        self.log_dir = log_dir
        """Where each node's output goes (``<label>.log``); None: this process's stdout and stderr."""
        self.popen_kwargs = popen_kwargs
        self.children: list[tuple[NodeSpec, subprocess.Popen]] = []

    def log_path(self, spec: NodeSpec):
        from pathlib import Path

        return Path(self.log_dir) / (spec.label.strip("/").replace("/", ".") + ".log")

    def start(self) -> "NodeProcesses":
        try:
            for spec in self.specs:
                kwargs = dict(self.popen_kwargs)
                if self.log_dir is not None:
                    self.log_path(spec).parent.mkdir(parents=True, exist_ok=True)
                    with open(self.log_path(spec), "wb") as log:  # the child keeps its own copy of the descriptor
                        self.children.append((spec, start_node_process(spec, stdout=log, stderr=subprocess.STDOUT, **kwargs)))
                else:
                    self.children.append((spec, start_node_process(spec, **kwargs)))
        except BaseException:  # the nodes already started must not outlive a failed start
            self.stop()
            raise
        return self

    def exited(self) -> list[tuple[NodeSpec, int]]:
        """(spec, exit code) of every node process that has ended."""
        return [(spec, proc.returncode) for spec, proc in self.children if proc.poll() is not None]

    def stop(self) -> dict[str, int]:
        """SIGTERM to every running node, SIGKILL to those still there after the grace time;
        returns each node's exit code by label."""
        labels = {proc.pid: spec.label for spec, proc in self.children}
        stop_children((proc for _, proc in self.children), self.stop_grace_s, on_kill=lambda proc: print(
            f"[road launch] {labels[proc.pid]} did not stop in {self.stop_grace_s}s; killing it", file=sys.stderr))
        return {spec.label: proc.returncode for spec, proc in self.children}

    def __enter__(self) -> "NodeProcesses":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()


def run_multi_process(specs: list[NodeSpec], timeout_s: float | None = None, stop_grace_s: float = 5.0) -> int:
    """One child process per node; the graph stops when a node exits (like a 'required' node)."""
    status = 0
    with stop_on_signals() as state:
        with NodeProcesses(specs, stop_grace_s) as processes:
            deadline = None if timeout_s is None else time.monotonic() + timeout_s
            while not state["stop"]:
                time.sleep(0.1)
                exited = processes.exited()
                if exited:
                    for spec, code in exited:
                        print(f"[road launch] {spec.label} exited with code {code}", file=sys.stderr)
                        status = status or (code if not (spec.exit_when_finished and code == 0) else 0)
                    break
                if deadline is not None and time.monotonic() > deadline:
                    break
    print(f"[road launch] graph stopped ({state['signal'] or 'node exit'})", file=sys.stderr)
    return status


def run_node(spec: NodeSpec) -> int:
    """Body of ``road run``: one node in this process until it is finished or signalled.

    The start-up heap is collected and frozen *before* the node exists: its subscriptions match
    the other processes' publishers as soon as it is built, so anything they send then waits for
    whatever this process does before it spins. A collection of the judge's start-up heap there
    (about 250 ms) was the single ~200 ms verdict of ``road bench judge``: its first collision.
    """
    try:
        node_class(spec.kind)  # the node's libraries (torch, timm, highway-env, numba) are imported now
        freeze_startup_heap()
        with GraphRunner([spec]) as runner:
            gc.freeze()  # what building the node made (its model, its environment): exempt too, without a walk
            runner.spin()
    except (GraphError, ValueError, RuntimeError) as exc:  # bad parameter, missing model, unreachable KG
        print(f"road run {spec.kind}: {exc}", file=sys.stderr)
        return 2
    return 0
