import pytest

from road_policy_node.reward import RewardConfig, reward_terms


def terms(**overrides):
    base = {"progress_m": 9.0, "lateral_deviation_m": 1.0, "road_width_m": 4.0, "speed_mps": 4.5,
            "speed_max_mps": 9.0, "crashed": False, "arrived": False, "off_road": False, "off_route": False}
    return {**base, **overrides}


def test_step_terms_follow_the_paper_coefficients():
    r = reward_terms(terms(), None, None, RewardConfig())
    assert r["distance"] == pytest.approx(0.9)
    assert r["centre"] == pytest.approx(0.01 * 0.75)
    assert r["speed"] == pytest.approx(0.05)
    assert r["arrival"] == r["crash"] == r["early_termination"] == 0
    assert r["total"] == pytest.approx(0.9 + 0.0075 + 0.05)


@pytest.mark.parametrize("ratio, expected", [(1.0, -20.0), (0.5, -10.0), (0.0, 0.0)])
def test_crash_penalty_scales_with_liability_in_road_mode(ratio, expected):
    r = reward_terms(terms(crashed=True), "crash", ratio, RewardConfig())
    assert r["crash"] == pytest.approx(expected)
    assert r["total"] == pytest.approx(expected + r["distance"] + r["centre"] + r["speed"])


@pytest.mark.parametrize("ratio", [1.0, 0.5, 0.0])
def test_baseline_crash_penalty_ignores_liability(ratio):
    assert reward_terms(terms(crashed=True), "crash", ratio, RewardConfig(mode="baseline"))["crash"] == -20.0


def test_lambda_weights_the_responsibility_penalty():
    r = reward_terms(terms(crashed=True), "crash", 0.5, RewardConfig(responsibility_weight=2.0))
    assert r["crash"] == pytest.approx(-20.0)


def test_arrival_and_early_termination():
    assert reward_terms(terms(arrived=True), "arrival", None, RewardConfig())["arrival"] == 40.0
    assert reward_terms(terms(off_road=True), "off_road", None, RewardConfig())["early_termination"] == -20.0
    assert reward_terms(terms(off_route=True), "off_route", None, RewardConfig())["early_termination"] == -20.0
    # Charged on the step that ends the episode, not on every step the flag is up.
    assert reward_terms(terms(off_route=True), None, None, RewardConfig())["early_termination"] == 0.0


def test_road_mode_crash_without_a_verdict_is_an_error():
    with pytest.raises(ValueError, match="liability ratio"):
        reward_terms(terms(crashed=True), "crash", None, RewardConfig())
    with pytest.raises(ValueError, match="reward mode"):
        RewardConfig(mode="lenient")


def test_an_experiments_lambda_reaches_the_reward_its_training_runs_use(tmp_path):
    """`road experiment --lambda 2` -> each run's `road policy train --lambda 2` -> RewardConfig(2)."""
    from dataclasses import fields

    from road.cli import build_parser
    from road.experiment import ExperimentConfig, _train_command
    from road_policy_node.train import TrainConfig

    command = _train_command(ExperimentConfig(responsibility_weight=2.0), "road", 3, 1000, tmp_path / "run")
    args = build_parser().parse_args(command[command.index("policy"):])
    names = {f.name for f in fields(TrainConfig)}
    config = TrainConfig(**{k: v for k, v in vars(args).items() if k in names})
    assert config.responsibility_weight == 2.0 and config.reward == "road" and config.seed == 3
    assert reward_terms(terms(crashed=True), "crash", 1.0, config.reward_config())["crash"] == -40.0
    assert reward_terms(terms(crashed=True), "crash", 1.0, config.reward_config("baseline"))["crash"] == -20.0
    baseline = _train_command(ExperimentConfig(responsibility_weight=2.0), "baseline", 3, 1000, tmp_path / "run")
    assert "--lambda" not in baseline  # the baseline ignores lambda: its runs are shared across lambdas


def test_an_experiment_checks_its_runs_settings_as_the_runs_will_read_them(tmp_path):
    """ExperimentConfig.validate checks the training fields through TrainConfig: the config it checks
    is the one each run's `road policy train` command parses to, and a bad one is refused by name."""
    from dataclasses import asdict, fields

    from road.cli import build_parser
    from road.experiment import ExperimentConfig, _train_command
    from road_policy_node.train import TrainConfig

    experiment = ExperimentConfig(core="vector", action="plan", plan_start_seeds=100, envs_per_sim=4, n_steps=512,
                                  turn_signals=True, ego_origin="random", responsibility_weight=2.0, arrival_reward=10.0)
    experiment.validate()
    command = _train_command(experiment, "road", 3, experiment.steps, tmp_path / "run")
    args = build_parser().parse_args(command[command.index("policy"):])
    names = {f.name for f in fields(TrainConfig)}
    parsed = TrainConfig(**{k: v for k, v in vars(args).items() if k in names})
    checked = asdict(experiment.train_config("road", seed=3))
    assert {k: v for k, v in asdict(parsed).items() if k != "kg_uri"} == {k: v for k, v in checked.items() if k != "kg_uri"}
    for bad, field in ((dict(core="warp"), "core"), (dict(n_steps=510, envs_per_sim=4), "n_steps"),
                       (dict(plan_start_seeds=10), "plan_start_seeds"), (dict(eval_seed=-1), "eval_seed"),
                       (dict(arrival_reward=-5.0), "arrival_reward")):
        with pytest.raises(ValueError, match=f"^{field}="):
            ExperimentConfig(**bad).validate()


@pytest.mark.parametrize("reward", ["road", "baseline"])
def test_an_experiments_arrival_reward_reaches_both_rewards_and_only_a_changed_one_is_passed(tmp_path, reward):
    """`road experiment --arrival-reward 10` -> each run's `road policy train --arrival-reward 10`, ROAD's
    and the baseline's alike (a crash forfeits it under both) -> RewardConfig(arrival=10)."""
    from dataclasses import fields

    from road.cli import build_parser
    from road.experiment import ExperimentConfig, _train_command
    from road_policy_node.train import TrainConfig

    command = _train_command(ExperimentConfig(arrival_reward=10.0), reward, 0, 1000, tmp_path / "run")
    args = build_parser().parse_args(command[command.index("policy"):])
    names = {f.name for f in fields(TrainConfig)}
    config = TrainConfig(**{k: v for k, v in vars(args).items() if k in names})
    assert reward_terms(terms(arrived=True), "arrival", None, config.reward_config())["arrival"] == 10.0
    # The paper's 40 is not spelled out, so the runs of earlier experiments keep their commands.
    assert "--arrival-reward" not in _train_command(ExperimentConfig(), reward, 0, 1000, tmp_path / "run")
