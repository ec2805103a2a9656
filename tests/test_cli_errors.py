"""Bad input to any road command: exit status 2 and one line naming what is wrong, no traceback."""

import pytest
import torch

from road.cli import main


@pytest.fixture(scope="module")
def bad_files(tmp_path_factory):
    root = tmp_path_factory.mktemp("bad")
    files = {
        "garbage.pt": b"not a torch file",
        "truncated.json": b"[[[[",
        "deep.json": b"[" * 5000 + b"]" * 5000,
        "surrogate.json": b'{"collision_id": "\\ud800"}',
        "latin1.json": b"\xff\xfe{}",
        "graph.yaml": b"nodes: [",
        "bomb.yaml": b'a: &a ["lol","lol","lol"]\nb: &b [*a,*a,*a]\nc: [*b,*b,*b]\nnodes: []\n',
    }
    for name, data in files.items():
        (root / name).write_bytes(data)
    torch.save({"format": "road-policy/1", "state_dict": {}}, root / "no_metadata.pt")
    return root


CASES = [
    ("evaluate --policy {root}/garbage.pt --scenario roundabout --episodes 1", "not a readable torch file"),
    ("evaluate --policy {root}/no_metadata.pt --scenario roundabout --episodes 1", "no metadata"),
    ("evaluate --policy {root}/missing.pt --scenario roundabout --episodes 1", "does not exist"),
    ("evaluate --policy scripted:idle --scenario roundabout --episodes 1 --sims 0", "sims=0"),
    ("evaluate --policy scripted:reckless --scenario roundabout --episodes 1", "scripted driver must be one of"),
    ("policy train --sims 0 --out {root}/run", "sims=0"),
    ("policy train --n-steps 1001 --sims 2 --out {root}/run", "n_steps=1001"),
    ("policy curves --run x={root} --out {root}/c.png", "no episodes.csv"),
    ("experiment --scenario roundabout --seeds 0 --out {root}/ex", "seeds=0"),
    ("experiment --scenario intersection --lambda -1 --out {root}/ex", "responsibility_weight=-1.0"),
    ("policy train --lambda 0 --out {root}/run", "responsibility_weight=0.0"),
    ("experiment --scenario roundabout --steps 10 --max-steps 5 --out {root}/ex", "max_steps=5"),
    ("judge rules {root}/truncated.json --in-memory", "not valid JSON"),
    ("judge rules {root}/deep.json --in-memory", "nested deeper than 32"),
    ("judge rules {root}/surrogate.json --in-memory", "not valid Unicode"),
    ("judge rules {root}/latin1.json --in-memory", "can't decode byte 0xff"),
    ("judge rules {root}/missing.json --in-memory", "No such file"),
    ("judge eval --model {root}/garbage.pt --data {root}", "not a readable torch checkpoint"),
    ("launch {root}/missing.yaml", "does not exist"),
    ("launch {root}/graph.yaml", "not valid YAML at line 1, column 9"),
    ("launch {root}/bomb.yaml", "YAML aliases (*a) are not allowed"),
    ("run sim --param density=[", "not valid YAML"),
    ("run sim --params-json [1]", "must be a JSON object"),
    ("run sim --params-json {{bad", "Expecting property name"),
    ("run sim --param density=9", "density=9.0 is invalid"),
    ("run sim --param core=warp", "core='warp' is invalid"),
    ("run sim --name bad/name", "Invalid node name"),
    ("run driver --param judge=road-judge!", "judge='road-judge!' is not a node name"),
    ("run judge --param backend=rules --param kg_uri=memory --param kg_timeout_s=99", "kg_timeout_s=99 is invalid"),
    ("run sim --namespace relative", "Invalid namespace"),
    ("kg query " + "x" * 4000, "node ids and scene words fit in 500"),
    ("dataset generate --scenario roundabout --collisions -5 --seed 1 --out {root}/ds", "collisions=-5"),
    ("fuzz {root}/missing.yaml", "does not exist"),
    ("fuzz {root}/bomb.yaml", "YAML aliases (*a) are not allowed"),
    ("fuzz --payloads 0", "--payloads must be an integer >= 1"),
    ("fuzz --seed -1", "--seed must be an integer >= 0"),
    ("fuzz --check-episodes 0", "--check-episodes must be an integer >= 1"),
    ("fuzz --startup-timeout nan", "--startup-timeout must be a positive number"),
    ("fuzz --check-timeout -3", "--check-timeout must be a positive number"),
    ("fuzz --set road_nobody.seed=1", "no node named 'road_nobody'"),
    ("fuzz --set road_sim.seed=[", "not valid YAML"),
]


@pytest.mark.parametrize("command, expected", CASES, ids=[c for c, _ in CASES])
def test_bad_input_ends_in_one_line_with_status_2(command, expected, bad_files, capsys):
    status = main(command.format(root=bad_files).split())
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip() and not line.startswith("[")]  # [INFO] node logs
    assert status == 2, err
    assert "Traceback" not in err
    assert len(lines) == 1 and expected in lines[0], err


def test_a_cut_error_line_says_what_it_leaves_out():
    from road.cli import ONE_LINE_CHARS, one_line

    assert one_line(ValueError("x" * (ONE_LINE_CHARS + 7))) == "x" * ONE_LINE_CHARS + "... (7 more characters)"
    assert one_line(RuntimeError("2 runs failed\n  a\n\n  b")) == (
        "2 runs failed (2 more lines; ROAD_DEBUG=1 shows the whole error)")
    assert one_line(ValueError("plain")) == "plain"
