"""The TRKG in FalkorDB over Bolt: idempotent load, retrieval, edits that change verdicts, CLI."""

import copy
import json
from dataclasses import replace

import pytest

from kg import cli, samples, testing
from kg.bolt_store import BoltStore
from kg.judge import RuleJudge
from kg.memory_store import MemorySource
from kg.server import FalkorDBServer
from kg.validate import load_data


@pytest.fixture(scope="session")
def store():
    return testing.shared_store()


@pytest.fixture(scope="module")
def data():
    return load_data()


@pytest.fixture
def restore(store, data):
    yield
    store.load(data)  # undo whatever the test changed in the graph


def test_load_twice_leaves_the_same_counts(store, data):
    first = store.load(data)
    second = store.load(data)
    assert first["nodes"] == second["nodes"] and first["edges"] == second["edges"]
    for label, count in data.counts().items():
        assert second["nodes"][label] == count
    assert second["edges"]["APPLIES"] == sum(len(s.applies) for s in data.scenes.values())
    assert second["edges"]["CITES"] == sum(len(s.cites) for s in data.standards.values())
    assert store.duplicate_ids() == []


def test_load_removes_what_the_data_no_longer_has(store, data, restore):
    smaller = copy.deepcopy(data)
    del smaller.scenes["SC-ANY-DELIBERATE"]
    smaller.scenes["SC-X-MINOR-VS-MAJOR"] = replace(smaller.scenes["SC-X-MINOR-VS-MAJOR"], applies=("R52.i1",))
    stats = store.load(smaller)
    assert stats["nodes"]["Scene"] == len(data.scenes) - 1
    assert store.node("SC-ANY-DELIBERATE") is None
    assert [s.id for s in store.retrieve("SC-X-MINOR-VS-MAJOR").standards] == ["R52.i1"]


def test_bolt_retrieval_matches_the_data_files_for_every_simulator_scene(store, data):
    memory = MemorySource(data)
    for scenario in ("intersection", "roundabout"):
        bolt_scenes = {s.id: s for s in store.sim_scenes(scenario)}
        assert set(bolt_scenes) == {s.id for s in memory.sim_scenes(scenario)}
        for scene_id in bolt_scenes:
            from_graph, from_files = store.retrieve(scene_id), memory.retrieve(scene_id)
            assert [s.id for s in from_graph.standards] == [s.id for s in from_files.standards]
            assert [s.condition for s in from_graph.standards] == [s.condition for s in from_files.standards]
            assert [s.requires for s in from_graph.standards] == [s.requires for s in from_files.standards]
            assert from_graph.articles == from_files.articles
    bolt_grading, _ = store.grading_standards()
    assert [s.id for s in bolt_grading] == [s.id for s in memory.grading_standards()[0]]


def test_editing_a_standard_in_the_graph_flips_the_verdict_it_decides(store, restore):
    judge = RuleJudge(store)
    payload = samples.left_turn_vs_oncoming_straight()
    before = judge.judge(payload)
    assert before.grade == "full" and "R52.i3" in before.standards
    store.update_standard("R52.i3", condition=False)  # the turning rule no longer convicts anyone
    after = judge.judge(payload)
    assert after.grade == "none" and "R52.i3" not in after.standards
    assert after.decision.grading.id == "G.no-fault"


def test_demoting_a_standard_in_the_graph_changes_the_grade(store, restore):
    judge = RuleJudge(store)
    payload = samples.minor_vs_major()
    payload["other"]["speed_mps"] = 12.0
    assert judge.judge(payload).grade == "primary"
    store.update_standard("L42.p1", role="right_of_way")  # speeding now weighs as much as not yielding
    assert judge.judge(payload).grade == "equal"


def test_removing_an_applies_edge_in_the_graph_changes_retrieval(store, restore):
    assert store.remove_applies("SC-X-REAR-END-APPROACH", "L43.p1") == 1
    verdict = RuleJudge(store).judge(samples.rear_end(ego_behind=True))
    assert "L43.p1" not in [r.standard.id for r in verdict.decision.results]
    assert verdict.grade == "none"


def test_strings_with_quotes_and_backslashes_round_trip(store):
    text = "the party's lane \\ o'clock \"quoted\""
    assert store.run("RETURN $text AS text", text=text)[0]["text"] == text


def test_search_and_node_lookup(store):
    scenes = [s["id"] for s in store.search(["roundabout"], "Scene")]
    assert "SC-O-ENTER-VS-CIRCULATING" in scenes
    node = store.node("R51.i2")
    assert "Standard" in node["labels"]
    assert {e["id"] for e in node["out"] if e["type"] == "CITES"} == {"IR-51", "IR-52"}


def _cli(capsys, *argv):
    code = cli.main(list(argv))
    captured = capsys.readouterr()
    if code != 0:
        print(f"`road {' '.join(argv)}` exited {code}\nstdout: {captured.out}\nstderr: {captured.err}")
    return code, captured.out


def test_cli_query_roundabout_lists_the_entering_vs_circulating_standard(store, capsys):
    code, out = _cli(capsys, "kg", "query", "roundabout", "--kg-uri", store.uri)
    assert code == 0, out
    assert "SC-O-ENTER-VS-CIRCULATING" in out
    assert "R51.i2" in out and "RTSL-IR Art. 51 item 2" in out


def test_cli_query_by_id_and_stats(store, capsys, data):
    code, out = _cli(capsys, "kg", "query", "SC-X-LEFT-VS-ONCOMING-STRAIGHT", "--kg-uri", store.uri)
    assert code == 0 and "-APPLIES-> R52.i3" in out and "RTSL-IR Art. 52 item 3" in out
    code, out = _cli(capsys, "kg", "stats", "--json", "--kg-uri", store.uri)
    stats = json.loads(out)
    assert stats["nodes"]["Scene"] == len(data.scenes) and stats["meta"]["digest"] == data.digest


def test_cli_judge_rules_prints_the_reasoning_chain(store, capsys, tmp_path):
    path = tmp_path / "collision.json"
    path.write_text(json.dumps(samples.left_turn_vs_oncoming_straight()))
    code, out = _cli(capsys, "judge", "rules", str(path), "--kg-uri", store.uri)
    assert code == 0
    assert "1. scene: SC-X-LEFT-VS-ONCOMING-STRAIGHT" in out and "ego breached R52.i3" in out
    assert "ego grade full" in out and "KG: bolt://" in out
    code, out = _cli(capsys, "judge", "rules", str(path), "--json", "--in-memory")
    assert code == 0 and json.loads(out)["grade"] == "full"


def test_cli_judge_rules_rejects_a_malformed_payload_naming_the_field(capsys, tmp_path):
    payload = samples.minor_vs_major()
    payload["ego"]["speed_mps"] = "fast"
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(payload))
    assert cli.main(["judge", "rules", str(path), "--in-memory"]) == 2
    assert "$.ego.speed_mps" in capsys.readouterr().err


def test_the_server_flavour_is_told_by_the_components_error(store):
    from kg.falkordb_compat import flavour_from_components_error

    detected = BoltStore(store.uri, auth=store.auth)  # no flavour given: asks the server
    try:
        assert detected.flavour == "falkordb"
    finally:
        detected.close()
    assert flavour_from_components_error("Neo.ClientError.Security.Forbidden") == "neo4j"


def test_cli_names_an_unreachable_server_without_a_traceback(capsys):
    import socket

    with socket.socket() as probe:  # a port nothing listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    assert cli.main(["kg", "stats", "--kg-uri", f"bolt://127.0.0.1:{port}"]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"road kg stats: cannot reach the TRKG server at bolt://127.0.0.1:{port}")
    assert "Traceback" not in err and err.count("\n") <= 2  # the driver's reason may wrap once


def test_cli_export_png(store, capsys, tmp_path):
    out_file = tmp_path / "scene.png"
    code, out = _cli(capsys, "kg", "export", "--png", str(out_file), "--scene", "SC-O-ENTER-VS-CIRCULATING",
                     "--kg-uri", store.uri)
    assert code == 0 and out_file.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_server_keeps_the_loaded_graph_across_restarts(tmp_path, data):
    with FalkorDBServer(tmp_path / "db") as server:
        with BoltStore(server.uri, auth=server.auth, flavour="falkordb") as store:
            store.load(data)
    with FalkorDBServer(tmp_path / "db") as server:
        with BoltStore(server.uri, auth=server.auth, flavour="falkordb") as store:
            assert store.stats()["nodes"]["Standard"] == len(data.standards)
            assert store.meta()["digest"] == data.digest
    assert server.process is None


def test_a_second_server_on_the_same_data_dir_is_refused(tmp_path):
    from kg.server import ServerError

    with FalkorDBServer(tmp_path / "db"):
        with pytest.raises(ServerError, match="another ROAD FalkorDB server"):
            FalkorDBServer(tmp_path / "db").start()


def test_the_embedded_server_is_private_to_road(tmp_path, data):
    import socket
    import stat

    from kg.retrieval import StoreError
    from kg.server import clear_stale_bolt_accept

    with FalkorDBServer(tmp_path / "db") as server:
        with BoltStore(server.uri, auth=server.auth, flavour="falkordb") as store:
            store.load(data)
        # Redis: no TCP port, a socket in a 0700 directory, and a password on top.
        assert stat.S_IMODE(server.private_dir.stat().st_mode) == 0o700
        clear_stale_bolt_accept("127.0.0.1", server.bolt_port)  # the connection after a GOODBYE stalls

        def command(*words: str) -> bytes:  # RESP, as redis-cli speaks it
            return f"*{len(words)}\r\n".encode() + b"".join(f"${len(w)}\r\n{w}\r\n".encode() for w in words)

        with socket.socket(socket.AF_UNIX) as client:
            client.settimeout(5)
            client.connect(str(server.redis_socket))
            client.sendall(command("GRAPH.QUERY", "falkordb", "MATCH (n) RETURN count(n)"))
            assert client.recv(100).startswith(b"-NOAUTH")
            client.sendall(command("AUTH", "not-the-password"))
            assert client.recv(100).startswith(b"-WRONGPASS")
            client.sendall(command("AUTH", server.password) + command("PING"))
            answer = b""
            while b"PONG" not in answer:
                answer += client.recv(100)
        assert server.password not in " ".join(server.process.args)  # /proc/<pid>/cmdline is world-readable
        # Bolt: a wrong password is refused.
        with pytest.raises(StoreError):
            BoltStore(server.uri, auth=(server.USER, "not-the-password"), flavour="falkordb").stats()
        # The data stays private.
        assert stat.S_IMODE((tmp_path / "db").stat().st_mode) == 0o700
        for path in (tmp_path / "db").iterdir():
            if path.is_file():
                assert stat.S_IMODE(path.stat().st_mode) & 0o077 == 0, path
    assert server.private_dir is None


def test_kg_stats_reports_a_graph_changed_behind_roads_back(tmp_path, data, capsys, monkeypatch):
    from kg.bolt_store import PASSWORD_ENV, USER_ENV

    with FalkorDBServer(tmp_path / "db") as server:
        monkeypatch.setenv(USER_ENV, server.USER)
        monkeypatch.setenv(PASSWORD_ENV, server.password)
        with BoltStore(server.uri, auth=server.auth, flavour="falkordb") as store:
            store.load(data)
            assert cli.main(["kg", "stats", "--kg-uri", server.uri]) == 0
            assert "every node and edge matches" in capsys.readouterr().out
            store.update_standard("R51.i2", name="the entering vehicle has priority")  # a rewritten law
            assert cli.main(["kg", "stats", "--kg-uri", server.uri]) == 1
            out = capsys.readouterr().out
            assert "the graph DIFFERS FROM" in out and "road kg load" in out
            assert store.meta()["digest"] == data.digest  # the meta node alone would not have told
