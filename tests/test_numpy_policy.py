"""NumpyActorCritic computes what the torch policy computes (PerSimulatorPPO's rollouts use it)."""

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO

from road_policy_node.attention import policy_kwargs
from road_policy_node.graph_env import observation_layout, scenario_spaces
from road_policy_node.numpy_policy import NumpyActorCritic


def tables(scenario: str, turn_signals: bool, count: int, seed: int) -> np.ndarray:
    """Kinematics-like tables: the ego present, others present or empty rows of zeros, headings and
    destination directions on the unit circle."""
    vehicles, features = observation_layout(scenario, turn_signals)
    rng = np.random.default_rng(seed)
    table = rng.uniform(-1, 1, (count, vehicles, len(features))).astype(np.float32)
    present = rng.random((count, vehicles)) < 0.6
    present[:, 0] = True
    table[..., features.index("presence")] = present
    for cos, sin in (("cos_h", "sin_h"), ("cos_d", "sin_d")):
        if cos in features:
            angle = rng.uniform(-np.pi, np.pi, (count, vehicles))
            table[..., features.index(cos)], table[..., features.index(sin)] = np.cos(angle), np.sin(angle)
    table[~present] = 0.0
    return table.reshape(count, -1)


@pytest.mark.parametrize("scenario, turn_signals, net, share", [
    ("intersection", False, "attention", False), ("intersection", True, "attention", False),
    ("roundabout", False, "attention", True), ("intersection", False, "mlp", True)])
def test_logits_and_values_match_the_torch_policy(scenario, turn_signals, net, share):
    observation_space, action_space = scenario_spaces(scenario, turn_signals)
    vehicles, features = observation_layout(scenario, turn_signals)

    class Spaces(gym.Env):
        def __init__(self):
            self.observation_space, self.action_space = observation_space, action_space

    model = PPO("MlpPolicy", Spaces(), policy_kwargs=policy_kwargs(net, [64, 64], vehicles, list(features), share),
                seed=0, device="cpu")
    numpy_policy = NumpyActorCritic(model.policy)
    for step in range(2):  # a second time after the weights moved: refresh() must pick them up
        observations = tables(scenario, turn_signals, 64, seed=step)
        with torch.no_grad():
            tensor = torch.as_tensor(observations)
            expected_logits = model.policy.get_distribution(tensor).distribution.logits
            expected_logits = expected_logits - expected_logits.logsumexp(-1, keepdim=True)
            expected_values = model.policy.predict_values(tensor)[:, 0].numpy()
        logits, values = numpy_policy.logits_and_values(observations)
        logits = logits - np.log(np.exp(logits).sum(-1, keepdims=True))
        assert np.allclose(logits, expected_logits.numpy(), atol=2e-5), np.abs(logits - expected_logits.numpy()).max()
        assert np.allclose(values, expected_values, atol=2e-5), np.abs(values - expected_values).max()
        assert np.allclose(numpy_policy.logits_and_values(observations[:1])[1], expected_values[:1], atol=2e-5)
        with torch.no_grad():
            for parameter in model.policy.parameters():
                parameter.add_(torch.randn_like(parameter) * 0.1)
        numpy_policy.refresh()


def test_a_module_it_does_not_know_is_refused_by_name():
    from road_policy_node.numpy_policy import _layers

    with pytest.raises(TypeError, match="GELU"):
        _layers(torch.nn.Sequential(torch.nn.Linear(2, 2), torch.nn.GELU()))
