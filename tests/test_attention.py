"""The ego-attention extractor: what it sees, what it ignores, and that it can learn a relation."""

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO

from road_policy_node.attention import EgoAttentionExtractor, policy_kwargs, vehicle_tokens
from road_policy_node.graph_env import observation_layout, scenario_spaces
from road_policy_node.policy_io import load_policy, save_policy

FEATURES = ["presence", "x", "y", "vx", "vy", "cos_h", "sin_h"]
VEHICLES = 15


def table(rows):
    """A normalised Kinematics table with the given (x, y, vx, vy, heading) rows, ego first."""
    out = np.zeros((VEHICLES, len(FEATURES)), dtype=np.float32)
    for k, (x, y, vx, vy, heading) in enumerate(rows):
        out[k] = [1.0, x, y, vx, vy, np.cos(heading), np.sin(heading)]
    return out


def extractor(seed=0):
    torch.manual_seed(seed)
    space = gym.spaces.Box(-np.inf, np.inf, (VEHICLES * len(FEATURES),), np.float32)
    return EgoAttentionExtractor(space, VEHICLES, FEATURES).eval()


def features_of(net, tables):
    with torch.no_grad():
        return net(torch.as_tensor(np.stack([t.reshape(-1) for t in tables])))


def test_both_scenarios_observe_the_table_the_extractor_needs():
    for scenario in ("intersection", "roundabout"):
        vehicles, features = observation_layout(scenario)
        assert vehicles == VEHICLES and list(features) == FEATURES
        assert scenario_spaces(scenario)[0].shape == (VEHICLES * len(FEATURES),)


def test_ego_frame_coordinates_read_the_same_on_every_arm():
    # A car 10 m ahead of the ego, heading the other way: seen from the ego it is ahead and
    # closing, whichever way the ego's arm points.
    tokens = []
    for heading in (0.0, np.pi / 2, np.pi, -np.pi / 2):
        ahead = np.array([np.cos(heading), np.sin(heading)]) * 0.1  # 10 m in +-100 m units
        t = table([(0.0, 0.0, 0.25 * np.cos(heading), 0.25 * np.sin(heading), heading),
                   (ahead[0], ahead[1], -0.25 * np.cos(heading), -0.25 * np.sin(heading), heading + np.pi)])
        tok, presence = vehicle_tokens(torch.as_tensor(t)[None], FEATURES)
        tokens.append(tok[0, 1, 7:].numpy())
        assert presence[0].tolist() == [True, True] + [False] * (VEHICLES - 2)
    for tok in tokens:
        np.testing.assert_allclose(tok, [0.1, 0.0, -0.5, 0.0], atol=1e-6)


def test_destination_columns_reach_the_tokens_in_the_ego_frame():
    # The ego heading north (+y) whose route ends to its left (-x): the destination direction reads
    # (forward 0, left 1) in its frame, and a turn signal changes what the network computes.
    features = [*FEATURES, "cos_d", "sin_d"]
    rows = np.zeros((VEHICLES, len(features)), dtype=np.float32)
    rows[0] = [1.0, 0.0, 0.0, 0.0, 0.4, 0.0, 1.0, -1.0, 0.0]
    rows[1] = [1.0, 0.1, 0.1, -0.4, 0.0, -1.0, 0.0, 0.0, 0.0]
    tokens, _ = vehicle_tokens(torch.as_tensor(rows)[None], features)
    assert tokens.shape[-1] == 11 + 2 + 2
    np.testing.assert_allclose(tokens[0, 0, -2:].numpy(), [0.0, 1.0], atol=1e-6)
    torch.manual_seed(0)
    space = gym.spaces.Box(-np.inf, np.inf, (VEHICLES * len(features),), np.float32)
    net = EgoAttentionExtractor(space, VEHICLES, features).eval()
    signalling = rows.copy()
    signalling[1, -2:] = [0.0, -1.0]  # the other car's route now turns
    assert not torch.allclose(features_of(net, [rows]), features_of(net, [signalling]))


def test_empty_rows_and_row_order_do_not_change_the_features():
    net = extractor()
    ego = (0.0, -0.2, 0.0, 0.4, np.pi / 2)
    a, b = (0.1, 0.0, -0.3, 0.0, np.pi), (-0.15, 0.05, 0.3, 0.0, 0.0)
    base = table([ego, a, b])
    swapped = table([ego, b, a])
    garbage = base.copy()
    garbage[5:, 1:] = np.random.default_rng(0).uniform(-1, 1, (VEHICLES - 5, len(FEATURES) - 1))  # presence stays 0
    out = features_of(net, [base, swapped, garbage])
    torch.testing.assert_close(out[1], out[0], atol=1e-5, rtol=0)
    torch.testing.assert_close(out[2], out[0], atol=1e-5, rtol=0)
    alone = features_of(net, [table([ego])])
    assert torch.isfinite(alone).all() and not torch.allclose(alone[0], out[0])


def test_it_learns_which_of_many_vehicles_matters():
    """Label: is any vehicle within 15 m in front of the ego? The answer depends on one row among
    fourteen, in whatever slot it is: what a flat MLP struggles with (one of the same width, 64-64,
    reached 65 % on this set) and attention should get."""
    rng = np.random.default_rng(1)

    def sample(n):
        tables, labels = [], []
        for _ in range(n):
            heading = rng.choice([0.0, np.pi / 2, np.pi, -np.pi / 2])
            rows = [(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 0.3 * np.cos(heading), 0.3 * np.sin(heading), heading)]
            hit = False
            for _ in range(int(rng.integers(1, VEHICLES))):
                dist, side = rng.uniform(0.02, 0.6), rng.uniform(-0.04, 0.04)
                direction = rng.choice([1.0, -1.0]) if rng.uniform() < 0.5 else rng.uniform(-1, 1)
                forward = dist * np.sign(direction)
                dx = forward * np.cos(heading) - side * np.sin(heading)
                dy = forward * np.sin(heading) + side * np.cos(heading)
                rows.append((rows[0][0] + dx, rows[0][1] + dy, 0.0, 0.0, heading))
                hit |= 0 < forward < 0.15 and abs(side) < 0.03
            tables.append(table(rows).reshape(-1))
            labels.append(float(hit))
        return torch.as_tensor(np.stack(tables)), torch.as_tensor(labels)

    torch.manual_seed(0)
    # One thread: tiny matrices, and on a loaded 2-core machine torch's thread pool spun this test
    # from about 60 s past its 300 s timeout.
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    space = gym.spaces.Box(-np.inf, np.inf, (VEHICLES * len(FEATURES),), np.float32)
    net = torch.nn.Sequential(EgoAttentionExtractor(space, VEHICLES, FEATURES), torch.nn.Linear(64, 1))
    optimiser = torch.optim.Adam(net.parameters(), lr=3e-3)
    x, y = sample(3000)
    for _ in range(300):
        batch = torch.randint(0, len(x), (128,))
        loss = torch.nn.functional.binary_cross_entropy_with_logits(net(x[batch]).squeeze(-1), y[batch])
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
    test_x, test_y = sample(1000)
    with torch.no_grad():
        accuracy = ((net(test_x).squeeze(-1) > 0).float() == test_y).float().mean().item()
    torch.set_num_threads(threads)
    majority = max(test_y.mean().item(), 1 - test_y.mean().item())
    assert accuracy >= 0.9 and accuracy > majority + 0.1, (accuracy, majority)


@pytest.mark.parametrize("share", [True, False])
def test_an_attention_policy_round_trips_through_a_policy_file(tmp_path, share):
    observation_space, action_space = scenario_spaces("roundabout")
    vehicles, features = observation_layout("roundabout")

    class Spaces(gym.Env):
        def __init__(self):
            self.observation_space, self.action_space = observation_space, action_space

    model = PPO("MlpPolicy", Spaces(), policy_kwargs=policy_kwargs("attention", [16], vehicles, list(features), share),
                seed=0, device="cpu")
    path = tmp_path / "policy.pt"
    save_policy(model, path, {"scenario": "roundabout", "reward": "road"})
    loaded = load_policy(path)
    assert loaded.metadata["policy_net"] == "attention" and loaded.metadata["share_extractor"] is share
    obs = np.random.default_rng(0).uniform(-1, 1, observation_space.shape).astype(np.float32)
    expected, _ = model.policy.predict(obs, deterministic=True)
    assert loaded.act(obs) == int(expected)


def test_bad_network_choices_are_refused_by_name():
    with pytest.raises(ValueError, match="policy_net"):
        policy_kwargs("transformer", [64], VEHICLES, FEATURES)
    space = gym.spaces.Box(-np.inf, np.inf, (VEHICLES * 5,), np.float32)
    with pytest.raises(ValueError, match="cos_h"):
        EgoAttentionExtractor(space, VEHICLES, FEATURES[:5])
