"""road fuzz against a real graph: hostile payloads on every subscribed topic kill no node."""

import json
import subprocess
import sys

from msgs_json import topics
from road.fuzz_payloads import PayloadMaker, categories

GRAPH = """\
# sim, rule judge (KG files, no server), aggressive driver
launch:
  - node:
      pkg: road_sim_node
      exec: sim
      param:
        - {name: scenario, value: intersection}
        - {name: seed, value: 7}
        - {name: density, value: 1.5}
        - {name: core, value: fast}
        - {name: image_size, value: 64}
  - node:
      pkg: road_judge_node
      exec: judge
      param: [{name: backend, value: rules}, {name: kg_uri, value: memory}]
  - node:
      pkg: road_policy_node
      exec: driver
      param: [{name: driver, value: aggressive}, {name: episodes, value: 2}]
      on_exit: shutdown
"""
SUBSCRIBED = {"/road/policy/action", "/road/policy/action_batch", "/road/sim/bev", "/road/sim/collision", "/road/sim/observation",
              "/road/sim/episode", "/road/judge/verdict"}


def test_the_same_seed_makes_the_same_payloads():
    def payloads(seed):
        maker = PayloadMaker(seed)
        made = []
        for topic in (topics.ACTION, topics.OBSERVATION, topics.COLLISION, topics.EPISODE, topics.VERDICT, topics.BEV):
            for category in categories(topic):
                payload = maker.make(topic, category)
                made.append(payload if isinstance(payload, (str, bytes)) else (payload.encoding, bytes(payload.data)))
        return made

    assert payloads(3) == payloads(3) and payloads(3) != payloads(4)


def test_fuzzed_graph_loses_no_node_and_still_judges_a_crash(tmp_path):
    graph = tmp_path / "graph.yaml"
    graph.write_text(GRAPH)
    out = tmp_path / "fuzz"
    run = subprocess.run([sys.executable, "-m", "road.cli", "fuzz", str(graph), "--payloads", "200", "--seed", "5",
                          "--out", str(out), "--quiet", "--check-timeout", "60"],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    report = json.loads((out / "fuzz_report.json").read_text())
    assert report["deaths"] == [] and report["failures"] == []
    sent, rejected = {}, {}
    for row in report["rows"]:
        sent[row["topic"]] = sent.get(row["topic"], 0) + row["sent"]
        rejected[row["topic"]] = rejected.get(row["topic"], 0) + row["rejected"]
    assert set(sent) == SUBSCRIBED, "every subscribed ROAD topic was found on the graph and fuzzed"
    assert all(count >= 200 for count in sent.values())
    # Rejections are the nodes' own counts (their diagnostics); hostile payloads are refused, not lost.
    assert all(rejected[topic] >= 0.5 * sent[topic] for topic in SUBSCRIBED), rejected
    assert rejected["/road/judge/verdict"] == sent["/road/judge/verdict"], "verdicts from the fuzzer are all foreign"
    assert rejected["/road/policy/action"] >= 0.95 * sent["/road/policy/action"], "the simulator serves its driver only"
    assert rejected["/road/policy/action_batch"] >= 0.95 * sent["/road/policy/action_batch"], "batches too"
    (check,) = report["checks"]
    assert check["ok"] and check["crash"]["verdict"]["error"] is None, check
    for label, memory in report["memory_mb"].items():
        assert memory["after"] <= 1.10 * memory["before"], (label, memory)
    assert "| node deaths" not in run.stdout and "node deaths: 0" in run.stdout
