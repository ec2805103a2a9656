"""The rule judge and its graph server: killed, it is started again; frozen, it costs seconds, not the judge."""

import os
import signal
import time

import pytest

from kg import samples
from kg.guarded import GuardedRuleJudge, KnowledgeGraphUnavailable


@pytest.fixture(scope="module")
def loaded_data_dir(tmp_path_factory):
    """A data directory whose dump holds the TRKG, as `road kg load` leaves .road/falkordb."""
    from kg.bolt_store import BoltStore
    from kg.server import FalkorDBServer
    from kg.validate import load_data

    data_dir = tmp_path_factory.mktemp("falkordb")
    with FalkorDBServer(data_dir) as server:
        store = BoltStore(server.uri, auth=server.auth, flavour="falkordb")
        store.load(load_data())
        store.close()
    return data_dir


def _until(attempt, timeout_s=20.0):
    """``attempt()`` until it returns instead of raising KnowledgeGraphUnavailable; the errors seen."""
    errors, deadline = [], time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            return attempt(), errors
        except KnowledgeGraphUnavailable as exc:
            errors.append(str(exc))
            time.sleep(0.2)
    raise AssertionError(f"no verdict within {timeout_s}s: {errors[-3:]}")


def test_a_killed_embedded_server_is_started_again_and_judging_resumes(loaded_data_dir):
    collision = samples.left_turn_vs_oncoming_straight()
    guard = GuardedRuleJudge(None, call_timeout_s=2.0, data_dir=loaded_data_dir)
    try:
        expected = guard.judge(collision).verdict_fields()
        first = guard.server.process
        os.kill(first.pid, signal.SIGKILL)
        first.wait(timeout=10)
        try:
            after = guard.judge(collision)  # recovered at once: a verdict on the restarted server
        except KnowledgeGraphUnavailable as exc:
            assert f"FalkorDB server (pid {first.pid}) was killed by SIGKILL" in str(exc)
            after, _ = _until(lambda: guard.judge(collision))
        assert after.verdict_fields() == expected
        assert guard.recoveries == 1 and guard.server.process.pid != first.pid
    finally:
        guard.close()


def test_a_stopped_server_costs_a_timeout_then_refusals_and_judging_resumes_when_it_continues(loaded_data_dir):
    collision = samples.left_turn_vs_oncoming_straight()
    guard = GuardedRuleJudge(None, call_timeout_s=1.0, data_dir=loaded_data_dir)
    pid = guard.server.process.pid
    try:
        expected = guard.judge(collision).verdict_fields()
        os.kill(pid, signal.SIGSTOP)
        started = time.monotonic()
        with pytest.raises(KnowledgeGraphUnavailable, match="no answer from the knowledge graph server within 1s"):
            guard.judge(collision)
        assert time.monotonic() - started < 2.0
        started = time.monotonic()
        with pytest.raises(KnowledgeGraphUnavailable, match="has not answered for"):
            guard.judge(collision)  # the blocked call is not queued behind
        assert time.monotonic() - started < 0.2
        os.kill(pid, signal.SIGCONT)
        after, _ = _until(lambda: guard.judge(collision), timeout_s=10)
        assert after.verdict_fields() == expected and guard.recoveries == 0 and guard.server.process.pid == pid
    finally:
        os.kill(pid, signal.SIGCONT)
        guard.close()


def test_a_reconnection_that_hangs_costs_no_judgement_more_than_its_timeout(loaded_data_dir, monkeypatch):
    """A user's server dies and its port then accepts connections that are never answered (what a
    frozen process's listening socket does): reconnecting sits out the driver's connect timeouts,
    several seconds, and every judgement meanwhile is refused within its own timeout, naming why."""
    import socket

    from kg.bolt_store import PASSWORD_ENV, USER_ENV
    from kg.server import FalkorDBServer

    collision = samples.left_turn_vs_oncoming_straight()
    server = FalkorDBServer(loaded_data_dir).start()
    monkeypatch.setenv(USER_ENV, server.auth[0])
    monkeypatch.setenv(PASSWORD_ENV, server.auth[1])
    guard = GuardedRuleJudge(server.uri, call_timeout_s=0.5, retry_every_s=0.2)
    black_hole = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        guard.judge(collision)
        os.kill(server.process.pid, signal.SIGKILL)
        server.process.wait(timeout=10)
        black_hole.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        black_hole.bind(("127.0.0.1", server.bolt_port))
        black_hole.listen(64)  # never accepted: the kernel completes the handshake, nobody answers
        errors, slowest, deadline = [], 0.0, time.monotonic() + 30
        while time.monotonic() < deadline and not any("reconnecting for" in e for e in errors[-1:]):
            started = time.monotonic()
            with pytest.raises(KnowledgeGraphUnavailable) as refused:
                guard.judge(collision)
            slowest = max(slowest, time.monotonic() - started)
            errors.append(str(refused.value))
            time.sleep(0.1)
        assert "reconnecting for" in errors[-1], errors[-5:]
        assert guard.reconnecting is not None and not guard.reconnecting.done.is_set(), "the reconnection still hangs"
        assert slowest < 1.5, f"a judgement waited {slowest:.1f}s (timeout 0.5 s): {errors}"
    finally:
        black_hole.close()  # the hanging connects now fail fast, so close() does not wait long
        started = time.monotonic()
        guard.close()
        assert time.monotonic() - started < 20
        server.stop()
