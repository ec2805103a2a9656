"""The plan action: a plan per episode played step by step, its supervised start, and plan policies
trained through the graph, saved, loaded and driven on observation payloads."""

import csv
import json

import gymnasium as gym
import numpy as np
import pytest

from road_policy_node.graph_env import scenario_action_names
from road_policy_node.per_simulator_ppo import InProcessSimulators
from road_policy_node.plans import (PlanDriver, PlanOutcomes, PlanVecEnv, fit_plan_start, load_outcomes, plan_action,
                                    play_plan, replay_plans, save_outcomes, start_targets)
from road_policy_node.reward import RewardConfig
from road_policy_node.session_env import SessionDriveEnv
from road_sim_node.session import SimConfig

NAMES = scenario_action_names("intersection")


def session_env(seed_pool: int = 0, seed_pool_start: int = 5, mode: str = "road") -> SessionDriveEnv:
    return SessionDriveEnv(SimConfig(scenario="intersection", core="vector", frame_every=0, turn_signals=True,
                                     seed_pool=seed_pool, seed_pool_start=seed_pool_start, run_id="test"),
                           RewardConfig(mode=mode))


class RecordingEnv(gym.Wrapper):
    """A SessionDriveEnv that remembers the actions it was given (the plan's steps)."""

    def __init__(self, env):
        super().__init__(env)
        self.actions = []

    def step(self, action):
        self.actions.append(NAMES[int(action)])
        return self.env.step(action)


def test_a_plan_holds_slower_for_k_decisions_then_goes_faster():
    assert [NAMES[plan_action(2, d, NAMES)] for d in range(4)] == ["SLOWER", "SLOWER", "FASTER", "FASTER"]
    assert NAMES[plan_action(0, 0, NAMES)] == "FASTER"


def test_one_plan_step_plays_a_whole_episode_and_pays_its_discounted_return():
    # A pool of one seed: every episode of the vector env is seed 11, which play_plan replays alone.
    recording = RecordingEnv(session_env(seed_pool=1, seed_pool_start=11))
    env = PlanVecEnv(InProcessSimulators([lambda: recording]), max_hold=3, gamma=0.9, action_names=NAMES)
    env.reset()
    env.step_async(np.array([2]))
    _, rewards, dones, infos = env.step_wait()
    info = infos[0]
    steps = info["plan_decisions"]
    assert dones[0] and info["plan_hold"] == 2 and info["TimeLimit.truncated"] is False
    assert recording.actions[:steps] == ["SLOWER", "SLOWER"] + ["FASTER"] * (steps - 2)
    _, expected, outcome, _ = play_plan(session_env(), 11, 2, 0.9)
    assert rewards[0] == pytest.approx(expected, rel=1e-5) and info["outcome"] == outcome


def test_the_supervised_target_is_the_arriving_plans_or_the_least_bad_one():
    outcomes = PlanOutcomes([1, 2, 3], np.zeros((3, 4), np.float32),
                            np.array([[45, -13, 44, 45], [-13, 2, -13, 6], [6, 6, -13, -13]], np.float32),
                            [["arrival", "crash", "arrival", "arrival"], ["crash"] * 4, ["crash"] * 4])
    targets, values = start_targets(outcomes)
    np.testing.assert_allclose(targets, [[1 / 3, 0, 1 / 3, 1 / 3], [0, 0, 0, 1], [0.5, 0.5, 0, 0]])
    np.testing.assert_allclose(values, [134 / 3, 6, 6], rtol=1e-6)



def _risky_crossing(reward: str, seeds_per_look: int = 100) -> PlanOutcomes:
    """Two first observations, each shared by many seeds. Look A: going at once (plan 0) arrives on
    three seeds in four, and on the fourth another vehicle runs into the ego (its fault, judged
    secondary); holding one or two decisions arrives late, holding three (plan 3) a little sooner.
    Look B: going at once always arrives. ROAD's reward does not charge the ego for the crash, the baseline's does."""
    crash = 3.0 if reward == "road" else 3.0 - 20.0  # progress before it, and the penalty if any
    observations, returns, outcomes = [], [], []
    for look in (0.0, 1.0):
        for seed in range(seeds_per_look):
            struck = look == 0.0 and seed % 4 == 3
            observations.append([look, 1.0 - look])
            returns.append([crash if struck else 50.0, *([30.0, 30.0] if look == 0.0 else [44.0, 41.0]), 36.0])
            outcomes.append(["crash" if struck else "arrival", "arrival", "arrival", "arrival"])
    return PlanOutcomes(list(range(len(returns))), np.asarray(observations, np.float32),
                        np.asarray(returns, np.float32), outcomes)


def _fitted_plans(outcomes: PlanOutcomes, kind: str) -> list[int]:
    """The greedy plan for look A and look B after the supervised start of ``kind``."""
    import torch
    from gymnasium import spaces
    from stable_baselines3.common.policies import ActorCriticPolicy

    torch.manual_seed(0)
    policy = ActorCriticPolicy(spaces.Box(-1.0, 2.0, (2,), np.float32), spaces.Discrete(4), lambda _: 1e-3)
    targets, values = start_targets(outcomes, kind)
    fit_plan_start(policy, outcomes.observations, targets, values, epochs=120, seed=0,
                   returns=outcomes.returns if kind == "returns" else None)
    with torch.no_grad():
        logits = policy.get_distribution(torch.tensor([[0.0, 1.0], [1.0, 0.0]])).distribution.logits
    return logits.argmax(1).tolist()


def test_the_arrivals_start_is_blind_to_the_reward_and_the_returns_start_weighs_its_crash_penalty():
    """Where some plan arrives the arrivals start targets the same plans under both rewards; the
    returns start chooses by expected return: at look A going at once is worth 0.75 * 50 + 0.25 * 3 =
    38.25 to ROAD and 33.25 to the baseline, holding three decisions 36 to both."""
    road, baseline = _risky_crossing("road"), _risky_crossing("baseline")
    np.testing.assert_array_equal(start_targets(road)[0], start_targets(baseline)[0])
    assert _fitted_plans(road, "returns") == [0, 0]
    assert _fitted_plans(baseline, "returns") == [3, 0]
    with pytest.raises(ValueError, match="plan start targets"):
        start_targets(road, "hindsight")


def test_a_run_with_the_returns_start_records_its_kind_and_regret(tmp_path):
    from types import SimpleNamespace

    import torch
    from gymnasium import spaces
    from stable_baselines3.common.policies import ActorCriticPolicy

    from road_policy_node.train import TrainConfig, start_from_plan_outcomes

    torch.manual_seed(0)
    model = SimpleNamespace(policy=ActorCriticPolicy(spaces.Box(-1.0, 2.0, (2,), np.float32), spaces.Discrete(4),
                                                     lambda _: 1e-3))
    config = TrainConfig(action="plan", plan_start_seeds=200, seed_pool=200, plan_start_targets="returns")
    record = start_from_plan_outcomes(model, _risky_crossing("road"), config, tmp_path)
    assert json.loads((tmp_path / "plan_start.json").read_text()) == record
    assert record["targets"] == "returns" and "greedy_plan_allowed" not in record
    # Look A's best plan in hindsight is 0 on three seeds in four and 3 on the fourth; the fitted
    # choice (0) gives up 36 - 3 = 33 there: a mean regret of 33 / 8 over both looks.
    assert record["greedy_regret"] == pytest.approx(33 / 8, abs=0.01)

def test_replayed_outcomes_round_trip_and_the_start_fits_them(tmp_path):
    outcomes = replay_plans(session_env(), range(5, 21), max_hold=3, gamma=0.99, progress=False)
    assert outcomes.observations.shape[0] == 16 and outcomes.returns.shape == (16, 4)
    crashed = [(o, c) for row_o, row_c in zip(outcomes.outcomes, outcomes.liability) for o, c in zip(row_o, row_c)]
    assert all((c is not None) <= (o == "crash") for o, c in crashed)
    assert any(o == "arrival" for o, _ in crashed) and any(o == "crash" for o, _ in crashed)
    outcomes.settings = {"reward": "road", "gamma": 0.99}
    save_outcomes(outcomes, tmp_path / "table.npz")
    again = load_outcomes(tmp_path / "table.npz")
    assert again.seeds == outcomes.seeds and again.outcomes == outcomes.outcomes and again.liability == outcomes.liability
    assert again.settings == outcomes.settings
    np.testing.assert_array_equal(again.returns, outcomes.returns)

    from stable_baselines3 import PPO

    from road_policy_node.attention import policy_kwargs
    from road_policy_node.graph_env import observation_layout

    vehicles, features = observation_layout("intersection", True)
    model = PPO("MlpPolicy", PlanVecEnv(InProcessSimulators([session_env]), 3, 0.99, NAMES), seed=0, device="cpu",
                policy_kwargs=policy_kwargs("attention", [64, 64], vehicles, list(features), False))
    targets, values = start_targets(outcomes)
    before = fit_plan_start(model.policy, outcomes.observations, targets, values, epochs=0)
    after = fit_plan_start(model.policy, outcomes.observations, targets, values, epochs=60)
    assert after["greedy_plan_allowed"] >= 0.9 and after["value_mse"] < before["value_mse"]
    assert after["cross_entropy"] < before["cross_entropy"]


def test_a_plan_driver_chooses_once_per_episode_and_follows_the_plan():
    chosen = []

    def choose(flat):
        chosen.append(flat.shape)
        return 1

    driver = PlanDriver(choose)
    observation = {"episode": 0, "step": 0, "observation": [[0.0] * 3], "action_names": list(NAMES)}
    actions = [NAMES[driver.act({**observation, "step": step})] for step in range(3)]
    actions += [NAMES[driver.act({**observation, "episode": 1, "step": step})] for step in range(2)]
    assert actions == ["SLOWER", "FASTER", "FASTER", "SLOWER", "FASTER"] and len(chosen) == 2


def test_a_plan_policy_trains_through_the_graph_from_its_supervised_start(tmp_path):
    from road.evaluate import evaluate
    from road.training_graph import open_graph_env
    from road_policy_node.policy_io import load_policy
    from road_policy_node.train import PLAN_START_TABLE, TrainConfig, train

    config = TrainConfig(scenario="intersection", action="plan", plan_start_seeds=12, seed_pool=100, total_steps=32,
                         n_steps=16, batch_size=16, n_epochs=1, sims=1, checkpoint_every=16, net_arch=[16],
                         backend="rules", kg_uri="memory", core="vector", turn_signals=True)
    out = tmp_path / "run"
    policy_path = train(config, out, open_graph_env)
    with (out / "episodes.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert [int(r["timesteps"]) for r in rows] == list(range(1, 33))  # one plan, one whole episode, per step
    assert all(int(r["steps"]) >= 2 for r in rows)
    start = json.loads((out / "plan_start.json").read_text())
    assert start["seeds"] == 12 and sum(start["arrivals_per_hold"]) > 0
    assert json.loads((out / "manifest.json").read_text())["plan_start"] == start
    assert not (out / PLAN_START_TABLE).exists()  # the replay table goes once a checkpoint holds the start
    loaded = load_policy(policy_path)
    assert loaded.plans and loaded.metadata["max_hold"] == 3 and loaded.policy.action_space.n == 4
    result = evaluate(str(policy_path), "intersection", episodes=3, seed=3, sims=1, backend="rules",
                      kg_uri="memory", core="vector", progress=False)
    assert sum(result.outcomes.values()) == 3


@pytest.mark.parametrize("change, field", [({"plan_start_seeds": 5}, "plan_start_seeds"),
                                           ({"action": "plan", "seed_pool": 10, "plan_start_seeds": 11}, "plan_start_seeds"),
                                           ({"action": "plan", "max_hold": 0}, "max_hold"),
                                           ({"plan_start_targets": "returns"}, "plan_start_targets"),
                                           ({"action": "plan", "seed_pool": 10, "plan_start_seeds": 5,
                                             "plan_start_targets": "hindsight"}, "plan_start_targets"),
                                           ({"action": "option"}, "action")])
def test_plan_settings_out_of_range_are_refused_naming_the_field(change, field):
    from road_policy_node.train import TrainConfig

    with pytest.raises(ValueError, match=field):
        TrainConfig(**change).validate()


def test_the_replay_table_is_reused_only_for_the_settings_it_was_replayed_for(tmp_path):
    from road_policy_node.train import PLAN_START_TABLE, TrainConfig, plan_start_outcomes

    config = TrainConfig(scenario="intersection", action="plan", plan_start_seeds=3, seed_pool=10, core="vector")
    first = plan_start_outcomes(config, tmp_path, progress=False)
    written = (tmp_path / PLAN_START_TABLE).stat().st_mtime_ns
    assert plan_start_outcomes(config, tmp_path, progress=False).settings == first.settings
    assert (tmp_path / PLAN_START_TABLE).stat().st_mtime_ns == written  # reused, not replayed
    config.reward = "baseline"
    again = plan_start_outcomes(config, tmp_path, progress=False)
    assert again.settings["reward"] == "baseline" and first.settings["reward"] == "road"
    assert again.seeds == first.seeds == [5, 6, 7]
