"""A rule judge over Bolt that survives its graph server dying or freezing.

The neo4j driver bounds connecting (``connection_timeout``) and waiting for a pooled connection
(``connection_acquisition_timeout``), but not reading an answer: it sets a socket read timeout
only when the server sends the ``connection.recv_timeout_seconds`` hint, which FalkorDB does not,
and a transaction timeout is enforced by the server, which a stopped (SIGSTOP) server never does.
So every judgement runs on a thread of its own and is given up after ``call_timeout_s``: the
caller gets :class:`KnowledgeGraphUnavailable` naming the cause, and while that call is still
blocked, later ones are refused at once with the same cause rather than queueing behind it. When
the server answers again the blocked call completes and judging resumes on the same connection.

A server that died (connection refused or reset) is started again when it was the embedded one
(``kg.server.FalkorDBServer`` on the same data directory, whose dump holds the loaded graph) or
reconnected to when it is a user's; a judgement that meets the failure is retried once on the new
connection, so it comes back as a verdict when recovery is quick and as an error naming the death
otherwise. Recovery is tried at most every ``retry_every_s``, and it too runs on a thread of its own
within ``call_timeout_s``: connecting can take its driver's timeouts several times over (a stuck
accept slot, a server still starting), and no judgement may wait for that longer than for an answer.
"""

from __future__ import annotations

import queue
import signal
import threading
import time

import neo4j

from kg.judge import RuleJudge, Verdict
from kg.retrieval import StoreError


class KnowledgeGraphUnavailable(RuntimeError):
    """The graph server cannot answer now; the message says why (dead, stopped, unreachable)."""


RECONNECT_WAIT_S = 60.0
"""How long ``close`` waits for a reconnection under way (two connect tries, a server start)."""

CONNECTION_ERRORS = (neo4j.exceptions.DriverError, OSError, StoreError)
"""What a dead, unreachable or restarting server raises (a Cypher error of a live server is not here)."""


class _Call:
    """One judgement on a daemon thread of its own (a thread blocked on a frozen socket must not
    keep the interpreter from exiting), or on ``worker``'s thread when one is given."""

    def __init__(self, function, *args, worker: "_Worker | None" = None):
        self.done = threading.Event()
        self.result = self.error = None
        self.started = time.monotonic()
        self._function, self._args = function, args
        if worker is None:
            threading.Thread(target=self.run, daemon=True, name="road-kg-call").start()
        else:
            worker.calls.put(self)

    def run(self) -> None:
        try:
            self.result = self._function(*self._args)
        except BaseException as exc:  # noqa: BLE001 - handed to the caller, who decides
            self.error = exc
        finally:
            self.done.set()


class _Worker:
    """A daemon thread that lives as long as the guard and runs its reconnections in turn.

    Not a thread per reconnection: the embedded server is started with PR_SET_PDEATHSIG
    (``road_runtime.processes.start_child``), which fires when the *thread* that started it exits,
    so a server restarted on a short-lived thread would be terminated the moment it is back."""

    def __init__(self):
        self.calls: queue.SimpleQueue = queue.SimpleQueue()
        threading.Thread(target=self._serve, daemon=True, name="road-kg-reconnect").start()

    def _serve(self) -> None:
        while (call := self.calls.get()) is not None:
            call.run()

    def stop(self) -> None:
        self.calls.put(None)


class GuardedRuleJudge:
    """``judge(collision)`` as :class:`kg.judge.RuleJudge` does, within ``call_timeout_s``."""

    def __init__(self, kg_uri: str | None = None, call_timeout_s: float = 1.0, data_dir=None,
                 retry_every_s: float = 1.0):
        self.kg_uri = kg_uri
        self.data_dir = data_dir
        self.call_timeout_s = call_timeout_s
        self.retry_every_s = retry_every_s
        self.rule_judge: RuleJudge | None = self._connect()  # a failure here is a start-up error
        self.blocked: _Call | None = None
        """A call given up on while it still waits for the server."""
        self.reconnecting: _Call | None = None
        """A reconnection (or embedded restart) that took longer than ``call_timeout_s``, still running."""
        self._worker: _Worker | None = None
        self.broken: str | None = None
        """Why the connection is known to be gone (recovery pending)."""
        self.recoveries = 0
        self._last_recovery = -retry_every_s

    @property
    def server(self):
        """The embedded FalkorDB server (None for a user's server)."""
        return None if self.rule_judge is None else self.rule_judge.server

    def _connect(self) -> RuleJudge:
        return RuleJudge.connect(self.kg_uri, data_dir=self.data_dir)

    def judge(self, collision: dict) -> Verdict:
        self._settle()
        if self.broken is not None:
            self._recover()
        try:
            return self._call(collision)
        except CONNECTION_ERRORS as exc:
            self.broken = self._describe(exc)
        self._recover()  # the server died under this call: once more on a new connection
        try:
            return self._call(collision)
        except CONNECTION_ERRORS as exc:
            self.broken = self._describe(exc)
            raise KnowledgeGraphUnavailable(self.broken) from None

    def _settle(self) -> None:
        """Take the outcome of a call or reconnection given up on; KnowledgeGraphUnavailable while it runs."""
        if self.blocked is not None:
            if not self.blocked.done.is_set():
                raise KnowledgeGraphUnavailable(
                    f"the knowledge graph server has not answered for {time.monotonic() - self.blocked.started:.1f}s "
                    f"(stopped or overloaded?); judging resumes when it answers")
            failure, self.blocked = self.blocked.error, None
            if isinstance(failure, CONNECTION_ERRORS):
                self.broken = self.broken or self._describe(failure)
        if self.reconnecting is not None:
            if not self.reconnecting.done.is_set():
                raise KnowledgeGraphUnavailable(
                    f"{self.broken}; reconnecting for {time.monotonic() - self.reconnecting.started:.1f}s")
            self._take_reconnection()

    def _call(self, collision: dict) -> Verdict:
        call = _Call(self.rule_judge.judge, collision)
        if not call.done.wait(self.call_timeout_s):
            self.blocked = call
            raise KnowledgeGraphUnavailable(f"no answer from the knowledge graph server within {self.call_timeout_s:g}s "
                                            f"(stopped or overloaded?); judging resumes when it answers")
        if call.error is not None:
            raise call.error
        return call.result

    def _describe(self, exc: BaseException) -> str:
        server = self.server
        process = None if server is None else server.process
        code = None if process is None else process.poll()
        if code is not None:
            how = f"was killed by {signal.Signals(-code).name}" if code < 0 else f"exited with code {code}"
            return f"the embedded FalkorDB server (pid {process.pid}) {how}"
        where = self.kg_uri or (server.uri if server is not None else "the embedded FalkorDB server")
        return f"lost the knowledge graph server at {where}: {type(exc).__name__}: {str(exc).splitlines()[0][:200]}"

    def _recover(self) -> None:
        """Start the embedded server again or reconnect; KnowledgeGraphUnavailable if not (yet) done."""
        if time.monotonic() - self._last_recovery < self.retry_every_s:
            raise KnowledgeGraphUnavailable(f"{self.broken}; reconnecting")
        self._last_recovery = time.monotonic()
        old, self.rule_judge = self.rule_judge, None
        self._worker = self._worker or _Worker()
        self.reconnecting = _Call(self._reconnect, old, worker=self._worker)
        if not self.reconnecting.done.wait(self.call_timeout_s):
            raise KnowledgeGraphUnavailable(f"{self.broken}; reconnecting (not done within {self.call_timeout_s:g}s)")
        self._take_reconnection()

    def _reconnect(self, old: RuleJudge | None) -> RuleJudge:
        if old is not None:
            old.close()  # stops a dead embedded server's bookkeeping (lock, private directory) too
        return self._connect()

    def _take_reconnection(self) -> None:
        call, self.reconnecting = self.reconnecting, None
        if call.error is not None:  # not back yet: say what was lost and what failed
            reason = (str(call.error).splitlines() or [type(call.error).__name__])[0][:200]
            raise KnowledgeGraphUnavailable(f"{self.broken}; restarting or reconnecting failed: {reason}")
        self.rule_judge = call.result
        self.recoveries += 1
        self.broken = None

    def close(self) -> None:
        if self.reconnecting is not None:
            # A reconnection still under way would leave its connection (or a restarted embedded
            # server) behind: its connect timeouts bound the wait.
            if self.reconnecting.done.wait(RECONNECT_WAIT_S) and self.reconnecting.error is None:
                self.rule_judge = self.reconnecting.result
            self.reconnecting = None
        judge, self.rule_judge = self.rule_judge, None
        worker, self._worker = self._worker, None
        if judge is not None:
            self._close_judge(judge)
        if worker is not None:
            worker.stop()  # after the server it may have started is stopped: its exit would SIGTERM that

    def _close_judge(self, judge: RuleJudge) -> None:
        if self.blocked is not None and not self.blocked.done.is_set():
            server = judge.server
            if server is not None and server.process is not None:
                server.process.kill()  # a stopped server would hold the blocked call (and this close) forever
            self.blocked.done.wait(5.0)
        judge.close()
