"""Act mode, evaluation counts and a resumed training run, each through real simulator nodes."""

import csv
import json

import pytest
from stable_baselines3 import PPO

from road.evaluate import evaluate
from road.graph import parse_graph
from road.launch import GraphRunner
from road.training_graph import open_graph_env
from road_policy_node.graph_env import scenario_spaces
from road_policy_node.policy_io import save_policy
from road_policy_node.train import TrainConfig, checkpoint_timesteps, train
from msgs_json.vocabulary import OUTCOMES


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


def test_act_mode_stops_on_a_simulator_whose_table_the_policy_was_not_trained_on(untrained_policy):
    specs = parse_graph({"nodes": [
        {"kind": "sim", "parameters": {"scenario": "roundabout", "seed": 5, "image_size": 64, "turn_signals": True}},
        {"kind": "policy", "parameters": {"policy": str(untrained_policy), "episodes": 2}, "exit_when_finished": True},
    ]})
    with GraphRunner(specs) as runner:
        assert runner.spin(timeout_s=120) == "finished"
        assert runner.node("road_policy").episodes_done == 0  # stopped at the first observation, drove nothing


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
    # Seeded: the aggressive driver crashes in these episodes, so the split is always checked.
    assert result.outcomes["crash"] >= 1
    assert rates["PR"] + rates["SH"] + rates["SE"] == pytest.approx(1.0)


def test_training_resumes_from_its_checkpoint_without_duplicating_episodes(tmp_path, capfd):
    config = TrainConfig(scenario="roundabout", total_steps=128, n_steps=64, batch_size=32, n_epochs=1, sims=1,
                         checkpoint_every=64, net_arch=[16], backend="rules", kg_uri="memory", core="fast")
    out = tmp_path / "run"
    train(config, out, open_graph_env)
    assert checkpoint_timesteps(out / "checkpoint.zip") == 128
    # Resumed on another core (the cores are equivalent): allowed, and the run's log says so.
    config.total_steps, config.core = 256, "vector"
    train(config, out, open_graph_env)
    err = capfd.readouterr().err
    assert "the simulation core changes from fast to vector on resume" in err
    # Each stretch's resident memory: the trainer and its simulator, sampled at every checkpoint.
    from road_policy_node.curves import memory_growth

    processes = memory_growth(out / "memory.csv")
    # One trainer (both stretches ran in this process) and a new simulator per stretch.
    assert [p["process"].split()[0] for p in processes].count("trainer") == 1
    assert sum("road.cli run sim" in p["process"] for p in processes) == 2, processes
    assert all(p["first_mb"] > 10 and p["last_timesteps"] in (128, 256) for p in processes)
    assert "resident memory of trainer (learner, judges)" in err
    assert json.loads((out / "config.json").read_text())["core"] == "vector"
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["timesteps"] == 256 and manifest["sha256"]
    with (out / "episodes.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    keys = [(r["env"], r["episode"]) for r in rows]
    assert len(keys) == len(set(keys)), "an episode was logged twice across the resume"
    assert all(r["outcome"] in OUTCOMES for r in rows)
    with pytest.raises(ValueError, match="different configuration"):
        train(TrainConfig(**{**config.__dict__, "reward": "baseline"}), out, open_graph_env)


def test_a_run_started_again_before_its_first_checkpoint_logs_only_its_own_episodes(tmp_path):
    config = TrainConfig(scenario="roundabout", total_steps=64, n_steps=64, batch_size=32, n_epochs=1, sims=1,
                         checkpoint_every=64, net_arch=[16], backend="rules", kg_uri="memory", core="vector")
    out = tmp_path / "run"
    out.mkdir()
    # What an attempt killed before its first checkpoint leaves: episodes, and no checkpoint.
    (out / "episodes.csv").write_text("timesteps,env,episode,steps,outcome,return,liability_class,verdict_source\n"
                                      "7,0,0,7,crash,-20.0,primary,judge\n")
    train(config, out, open_graph_env)
    with (out / "episodes.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    keys = [(r["env"], r["episode"]) for r in rows]
    assert rows and len(keys) == len(set(keys)), "the stopped attempt's episode is still in the log"


def test_welch_test_matches_the_t_distribution():
    from road.experiment import _regularized_beta, welch_test

    # t = 2.228139 is the two-sided 5 % quantile at 10 degrees of freedom (and 2.570582 at 5).
    for t, df in ((2.228139, 10), (2.570582, 5)):
        assert _regularized_beta(df / (df + t * t), df / 2, 0.5) == pytest.approx(0.05, abs=1e-5)
    t, df, p = welch_test([0.70, 0.72, 0.75, 0.69, 0.71], [0.70, 0.72, 0.75, 0.69, 0.71])
    assert t == 0 and p == pytest.approx(1.0)
    assert welch_test([1.0], [2.0, 3.0])[2] != welch_test([1.0], [2.0, 3.0])[2]  # NaN: one seed has no spread
    identical = welch_test([5 / 21] * 3, [5 / 21] * 3)[2]  # their float mean is not 5/21: no spread all the same
    assert identical != identical


def test_convergence_compares_the_halves_of_the_last_fifth(tmp_path):
    from road_policy_node.curves import convergence

    log = tmp_path / "episodes.csv"
    rows = ["timesteps,env,episode,steps,outcome,return,liability_class,verdict_source"]
    # Success 50 % for the first 80 % of training, then 50 % and 70 % in the two halves of the rest.
    for k in range(1000):
        step = (k + 1) * 10
        if step <= 9000:
            ok = k % 2 == 0
        else:
            ok = (k % 10) < 7
        rows.append(f"{step},0,{k},10,{'arrival' if ok else 'crash'},0,,")
    log.write_text("\n".join(rows) + "\n")
    state = convergence(log)
    assert state.timesteps == 10000 and state.earlier == pytest.approx(0.5) and state.later == pytest.approx(0.7)
    assert not state.converged and state.moved == pytest.approx(0.2)


def test_an_interrupted_extension_is_finished_on_resume_not_judged_half_trained(tmp_path):
    from road.experiment import _resume_target

    run = tmp_path / "road_s3"
    run.mkdir()
    assert _resume_target(run, 100_000) == 100_000  # a new run: round one's budget
    (run / "manifest.json").write_text(json.dumps({"timesteps": 102_400}))
    (run / "config.json").write_text(json.dumps({"total_steps": 100_000}))
    assert _resume_target(run, 100_000) == 102_400  # round one finished: its policy's steps
    # Round two (to 150k) was interrupted at a checkpoint: the final policy is still round one's,
    # and the rerun must train to round two's target rather than evaluate round one's policy.
    (run / "config.json").write_text(json.dumps({"total_steps": 150_000}))
    assert _resume_target(run, 100_000) == 150_000


@pytest.mark.timeout(900)  # it starts eight graphs in turn: 399 s under load 13-14
def test_experiment_trains_in_rounds_evaluates_and_tabulates(tmp_path):
    from road.experiment import ExperimentConfig, run_experiment

    config = ExperimentConfig(scenario="roundabout", seeds=1, steps=64, max_steps=128, step_increment=64,
                              episodes=2, parallel=2, sims=1, core="fast", backend="rules", n_steps=64,
                              seed_pool=20)
    table = run_experiment(config, tmp_path)
    for reward in ("road", "baseline"):
        run = tmp_path / "runs" / f"{reward}_s0"
        record = json.loads((run / "convergence.json").read_text())
        trained = json.loads((run / "manifest.json").read_text())["timesteps"]
        # A run that had not settled got another round, up to the cap; only a settled one stopped early.
        assert trained in (64, 128) and record["timesteps"] <= trained
        assert record["converged"] or trained == 128
        assert trained == 128 or record["converged"]
        evaluation = json.loads((run / "evaluation.json").read_text())
        assert evaluation["episodes"] == 2 and evaluation["policy_timesteps"] == trained
        config_json = json.loads((run / "config.json").read_text())
        assert config_json["seed_pool"] == 20 and config_json["policy_net"] == "attention"
        assert json.loads((run / "validation.json").read_text())["episodes"] == 1  # half the evaluation's
        # The trainer's log is no terminal: its progress is whole lines, the last one at the run's end.
        log = (run / "train.log").read_text()
        steps = [line.split(" in ")[0] for line in log.splitlines() if line.startswith(f"PPO roundabout/{reward}/seed0: ")]
        assert "\r" not in log and steps[-1] == f"PPO roundabout/{reward}/seed0: {trained}/{trained} step (100%)", log[-2000:]
    text = table.read_text()
    assert "Welch p" in text and "converged" in text and (tmp_path / "convergence.png").stat().st_size > 0
    from road.experiment import ship

    models = tmp_path / "models"
    models.mkdir()
    shipped = ship("roundabout", tmp_path, models, "road experiment ...")
    manifest = json.loads((models / "policy_roundabout_road.json").read_text())
    assert manifest["seed"] == 0 and manifest["validation"]["episodes"] == 1 and len(shipped) == 8


def _quick_driver_parameters(driver: str):
    """Two episodes, a 1 s response time-out, no waiting for verdicts."""
    from rclpy.parameter import Parameter

    return [Parameter("driver", value=driver), Parameter("episodes", value=2),
            Parameter("response_timeout_s", value=1.0), Parameter("verdict_wait_s", value=0.0)]


def test_a_foreign_reset_is_refused_and_a_listener_that_is_not_the_simulator_gets_no_reset(ros_context):
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from std_msgs.msg import String

    from msgs_json import codec, topics
    from road_runtime.executor import make_executor
    from road_runtime.ros_support import qos
    from road_policy_node.driver_node import DriverNode
    from road_sim_node.node import SimNode
    from ros_helpers import spin_until

    # A node that listens on the action topic before any simulator exists, and later resets the
    # simulator to an episode of its own in the middle of the driver's.
    intruder = Node("road_intruder", context=ros_context)
    intruder.create_subscription(String, topics.ACTION.name, lambda _m: None, qos(topics.ACTION))
    foreign_pub = intruder.create_publisher(String, topics.ACTION.name, qos(topics.ACTION))
    driver = DriverNode("road_driver", context=ros_context, parameter_overrides=_quick_driver_parameters("idle"))
    executor = make_executor(ros_context)
    executor.add_node(intruder)
    executor.add_node(driver)
    sim = None
    try:
        spin_until(executor, lambda: False, timeout_s=0.5)
        assert not driver._started  # a listener alone is not a simulator: no reset sent into the void
        sim = SimNode("road_sim", context=ros_context, parameter_overrides=[
            Parameter("scenario", value="roundabout"), Parameter("image_size", value=64), Parameter("core", value="fast")])
        executor.add_node(sim)
        assert spin_until(executor, lambda: sim.steps_applied >= 2, timeout_s=30)
        foreign_pub.publish(String(data=codec.encode("road/action", {"command": "reset", "episode": 99, "step": 0, "seed": None})))
        action_topic = sim.resolve_topic_name(topics.ACTION.name)
        assert spin_until(executor, lambda: sim.gate.rejected.get(action_topic, 0) >= 1, timeout_s=10)
        assert "foreign reset from /road_intruder" in sim.gate.last_rejection[action_topic]
        assert "serves /road_driver" in sim.gate.last_rejection[action_topic]
        assert spin_until(executor, lambda: driver.finished, timeout_s=60)
        assert driver.episodes_done == 2 and [e["episode"] for e in driver.episode_log] == [0, 1]
        assert sim.session.episode != 99, "the foreign reset never took over the driver's episode"
    finally:
        executor.shutdown()
        for node in (intruder, driver, sim):
            if node is not None:
                node.destroy_node()


def _train_command(out, total_steps, *extra):
    import sys

    return [sys.executable, "-m", "road.cli", "policy", "train", "--scenario", "roundabout", "--reward", "road",
            "--total-steps", str(total_steps), "--n-steps", "64", "--checkpoint-every", "64", "--sims", "1",
            "--core", "fast", "--backend", "rules", "--kg-uri", "memory", "--out", str(out), *extra]


def _wait_for(condition, timeout_s=120.0):
    import time

    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.2)
    return False


def _episodes(out):
    with (out / "episodes.csv").open() as handle:
        return list(csv.DictReader(handle))


def test_a_killed_simulator_ends_training_in_one_line_and_the_run_resumes(tmp_path):
    import os
    import signal
    import subprocess

    out = tmp_path / "run"
    trainer = subprocess.Popen(_train_command(out, 100_000), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        assert _wait_for(lambda: (out / "checkpoint.zip").exists() and checkpoint_timesteps(out / "checkpoint.zip") >= 64)
        children = subprocess.run(["pgrep", "-P", str(trainer.pid)], capture_output=True, text=True).stdout.split()
        sims = [int(pid) for pid in children
                if "road_sim" in open(f"/proc/{pid}/cmdline", "rb").read().decode(errors="replace")]
        assert len(sims) == 1
        os.kill(sims[0], signal.SIGKILL)
        _, err = trainer.communicate(timeout=60)
    finally:
        if trainer.poll() is None:
            trainer.kill()
    lines = [line for line in err.replace("\r", "\n").splitlines() if line.startswith("road ")]  # bars use \r
    assert trainer.returncode == 2, err[-2000:]
    assert len(lines) == 1 and "was killed by SIGKILL" in lines[0] and "run the same command again" in lines[0]
    assert "Traceback" not in err
    kept = checkpoint_timesteps(out / "checkpoint.zip")
    assert kept >= 64
    # The same command resumes from the intact checkpoint and finishes, no episode logged twice.
    subprocess.run(_train_command(out, kept + 128), check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   timeout=300)
    rows = _episodes(out)
    keys = [(r["env"], r["episode"]) for r in rows]
    assert len(keys) == len(set(keys))
    assert json.loads((out / "manifest.json").read_text())["timesteps"] == kept + 128


def test_a_trainer_killed_between_checkpoints_resumes_from_the_last_one(tmp_path):
    import os
    import signal
    import subprocess

    out = tmp_path / "run"
    # With turn signals: the simulator, the learner and the saved policy all take the wider table.
    trainer = subprocess.Popen(_train_command(out, 100_000, "--turn-signals"), stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    try:
        # Past the first checkpoint, before the second: episodes logged that the resume must drop.
        assert _wait_for(lambda: (out / "checkpoint.zip").exists() and (out / "episodes.csv").exists()
                         and any(int(r["timesteps"]) > 64 for r in _episodes(out)))
        kept = checkpoint_timesteps(out / "checkpoint.zip")
        os.kill(trainer.pid, signal.SIGKILL)
        trainer.wait(timeout=30)
    finally:
        if trainer.poll() is None:
            trainer.kill()
    assert kept % 64 == 0
    subprocess.run(_train_command(out, kept + 128, "--turn-signals"), check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, timeout=300)
    rows = _episodes(out)
    keys = [(r["env"], r["episode"]) for r in rows]
    assert len(keys) == len(set(keys)), "an episode was logged twice across the kill and resume"
    assert json.loads((out / "manifest.json").read_text())["timesteps"] == kept + 128
    from road_policy_node.policy_io import load_policy

    loaded = load_policy(out / "policy.pt")
    assert loaded.metadata["turn_signals"] is True and loaded.policy.observation_space.shape == (15 * 9,)


def test_a_run_directory_takes_one_trainer(tmp_path):
    from road_policy_node.train import _lock_run_directory

    held = _lock_run_directory(tmp_path)
    try:
        with pytest.raises(ValueError, match="another trainer is using"):
            train(TrainConfig(scenario="roundabout", total_steps=64, n_steps=64, sims=1, kg_uri="memory"), tmp_path, open_graph_env)
    finally:
        held.close()
    _lock_run_directory(tmp_path).close()  # free again once the holder is gone


def test_a_lost_episode_message_ends_the_episode_from_its_last_observation(ros_context):
    """A flood can push a simulator's episode end out of a driver's queue (KEEP_LAST drops the
    oldest): the driver, which saw the episode's last observation, ends the episode from it."""
    from rclpy.parameter import Parameter

    from road_runtime.executor import make_executor
    from road_policy_node.driver_node import DriverNode
    from road_sim_node.node import SimNode
    from ros_helpers import spin_until

    class LossyDriver(DriverNode):
        dropped = 0

        def on_episode(self, episode):
            if not self.dropped and not episode.get("from_observation"):
                self.dropped += 1  # this one never arrived
                return
            super().on_episode(episode)

    sim = SimNode("road_sim", context=ros_context, parameter_overrides=[
        Parameter("scenario", value="roundabout"), Parameter("image_size", value=64), Parameter("core", value="fast")])
    driver = LossyDriver("road_driver", context=ros_context, parameter_overrides=_quick_driver_parameters("aggressive"))
    executor = make_executor(ros_context)
    executor.add_node(sim)
    executor.add_node(driver)
    try:
        assert spin_until(executor, lambda: driver.finished, timeout_s=60)
        first, second = driver.episode_log
        assert first.get("from_observation") and first["episode"] == 0 and first["outcome"] in OUTCOMES
        assert second["episode"] == 1 and not second.get("from_observation") and driver.resets_resent == 0
    finally:
        executor.shutdown()
        driver.destroy_node()
        sim.destroy_node()
