"""The driving policies shipped in ros_ws/models are the files their manifests describe, and load."""

import json
from pathlib import Path

import pytest

from msgs_json.vocabulary import SCENARIOS
from road_policy_node.reward import REWARD_MODES
from road_runtime import atomic

MODELS = Path(__file__).resolve().parents[1] / "ros_ws" / "models"
SHIPPED = [(scenario, reward) for scenario in SCENARIOS for reward in REWARD_MODES]


def test_every_scenario_and_reward_has_a_shipped_policy_with_a_manifest():
    missing = [f"policy_{s}_{r}.{ext}" for s, r in SHIPPED for ext in ("pt", "json")
               if not (MODELS / f"policy_{s}_{r}.{ext}").is_file()]
    assert not missing, f"missing in {MODELS}: {missing}"


@pytest.mark.parametrize(("scenario", "reward"), SHIPPED, ids=[f"{s}-{r}" for s, r in SHIPPED])
def test_a_shipped_policy_matches_its_manifest_and_acts_on_its_scenario(scenario, reward):
    from road_policy_node.graph_env import scenario_spaces
    from road_policy_node.policy_io import load_policy
    from road_sim_node.session import SimConfig, SimSession

    manifest = json.loads((MODELS / f"policy_{scenario}_{reward}.json").read_text())
    path = MODELS / manifest["file"]
    assert path.name == f"policy_{scenario}_{reward}.pt"
    assert atomic.sha256(path) == manifest["sha256"], f"{path} is not the file its manifest describes"
    assert path.stat().st_size == manifest["size_bytes"]
    training = manifest["training"]
    assert training["config"]["scenario"] == scenario and training["config"]["reward"] == reward

    policy = load_policy(path)
    assert policy.metadata["scenario"] == scenario and policy.metadata["reward"] == reward
    assert policy.metadata["timesteps"] == training["timesteps"]
    # The policy's own observation (turn signals or not); a plan policy's driver turns its plan into the map's action.
    turn_signals = bool(policy.metadata.get("turn_signals", False))
    observation = SimSession(SimConfig(scenario=scenario, seed=11, turn_signals=turn_signals)).reset(0).observation
    action = policy.driver()(observation)
    assert 0 <= action < scenario_spaces(scenario)[1].n
    assert policy.driver()(observation) == action  # deterministic, as evaluated
