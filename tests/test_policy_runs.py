"""Act mode, evaluation counts and a resumed training run, each through real simulator nodes."""

import csv
import json

import pytest
from stable_baselines3 import PPO

from road.graph import parse_graph
from road.launch import GraphRunner
from road_policy_node.evaluate import evaluate
from road_policy_node.graph_env import scenario_spaces
from road_policy_node.policy_io import save_policy
from road_policy_node.train import TrainConfig, train


@pytest.fixture(scope="module")
def untrained_policy(tmp_path_factory):
    import gymnasium as gym

    observation_space, action_space = scenario_spaces("roundabout")

    class Spaces(gym.Env):  # PPO needs an env only to read the spaces
        def __init__(self):
            self.observation_space, self.action_space = observation_space, action_space

    model = PPO("MlpPolicy", Spaces(), policy_kwargs={"net_arch": [16]}, seed=0, device="cpu")
    path = tmp_path_factory.mktemp("policy") / "policy.pt"
    save_policy(model, path, {"scenario": "roundabout", "reward": "road"})
    return path


def test_act_mode_policy_node_drives_episodes(untrained_policy):
    specs = parse_graph({"nodes": [
        {"kind": "sim", "parameters": {"scenario": "roundabout", "seed": 5, "image_size": 64}},
        {"kind": "policy", "parameters": {"policy": str(untrained_policy), "episodes": 2}, "exit_when_finished": True},
    ]})
    with GraphRunner(specs) as runner:
        assert runner.spin(timeout_s=120) == "finished"
        policy, sim = runner.node("road_policy"), runner.node("road_sim")
        assert policy.episodes_done == 2 and sum(policy.outcomes.values()) == 2
        assert sim.steps_applied == sum(e["steps"] for e in policy.episode_log)


def test_policy_node_refuses_a_missing_policy_file(tmp_path):
    specs = parse_graph({"nodes": [{"kind": "policy", "parameters": {"policy": str(tmp_path / "none.pt")}}]})
    with pytest.raises(RuntimeError, match="none.pt does not exist"):
        GraphRunner(specs)


def test_evaluation_counts_every_episode_and_judges_every_crash():
    result = evaluate("scripted:aggressive", "intersection", episodes=5, seed=3, sims=1, backend="rules",
                      kg_uri="memory", progress=False)
    assert result.episodes == 5 and sum(result.outcomes.values()) == 5
    assert sum(result.liability.values()) + result.unjudged_crashes == result.outcomes["crash"]
    assert result.unjudged_crashes == 0
    rates = result.rates()
    assert rates["CR"] + rates["TO"] + rates["SU"] + rates["OR"] == pytest.approx(1.0)
    if result.outcomes["crash"]:
        assert rates["PR"] + rates["SH"] + rates["SE"] == pytest.approx(1.0)


def test_training_resumes_from_its_checkpoint_without_duplicating_episodes(tmp_path):
    config = TrainConfig(scenario="roundabout", total_steps=128, n_steps=64, batch_size=32, n_epochs=1, sims=1,
                         checkpoint_every=64, net_arch=[16], backend="rules", kg_uri="memory", core="fast")
    out = tmp_path / "run"
    train(config, out)
    first = json.loads((out / "checkpoint.json").read_text())["num_timesteps"]
    assert first == 128
    config.total_steps = 256
    train(config, out)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["timesteps"] == 256 and manifest["sha256"]
    with (out / "episodes.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    keys = [(r["env"], r["episode"]) for r in rows]
    assert len(keys) == len(set(keys)), "an episode was logged twice across the resume"
    assert all(r["outcome"] in ("crash", "arrival", "timeout", "off_road") for r in rows)
    with pytest.raises(ValueError, match="different configuration"):
        train(TrainConfig(**{**config.__dict__, "reward": "baseline"}), out)
