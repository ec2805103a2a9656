"""A simulator stepping several environments, commanded in batches (road/action_batch)."""

import json

import numpy as np
import pytest
from rclpy.parameter import Parameter
from std_msgs.msg import String

from msgs_json import codec, topics
from road_policy_node.graph_env import GraphVecEnv, flat_observation
from road_policy_node.per_simulator_ppo import PerSimulatorPPO
from road_policy_node.reward import RewardConfig
from road_runtime.executor import make_executor
from road_runtime.ros_support import qos
from road_sim_node.node import SimNode
from road_sim_node.session import SimConfig, SimSession
from ros_helpers import Probe, spin_until

SEED = 4


def batch_sim(context, namespace: str, envs: int, seed: int = SEED, **extra) -> SimNode:
    overrides = [Parameter("scenario", value="intersection"), Parameter("seed", value=seed),
                 Parameter("image_size", value=64), Parameter("envs", value=envs), Parameter("core", value="vector")]
    overrides += [Parameter(name, value=value) for name, value in extra.items()]
    return SimNode("road_sim", namespace=namespace, context=context, parameter_overrides=overrides)


def test_each_environment_of_a_batched_simulator_plays_what_its_own_session_would(ros_context):
    """The vector env's environment j of the simulator is that simulator's session j: a session built
    alone with the same config and environment index, given the same actions, observes the same
    tables step for step, episode after episode (the auto-reset numbering included); the
    environments draw different seeds, and their collision ids name their environment."""
    sim = batch_sim(ros_context, "/batched", envs=3)
    env = GraphVecEnv("intersection", ["/batched"], RewardConfig(mode="baseline"), context=ros_context, extra_nodes=[sim],
                      envs_per_sim=3)
    rng = np.random.default_rng(0)
    try:
        assert env.num_envs == 3
        first = env.reset()
        actions_per_env = [[] for _ in range(3)]
        observed = [[first[j]] for j in range(3)]
        ends = [[] for _ in range(3)]
        for _ in range(30):
            actions = rng.integers(0, 3, size=3)
            observations, _, dones, infos = env.step(actions)
            for j in range(3):
                actions_per_env[j].append(int(actions[j]))
                if dones[j]:
                    observed[j].append(infos[j]["terminal_observation"])
                    ends[j].append((infos[j]["outcome"], infos[j]["collision_id"]))
                observed[j].append(observations[j])
        seeds = {session.seed for session in sim.sessions}
        assert len(seeds) == 3, "the environments played the same seed"
        for j in range(3):
            replay = replay_session(SimConfig(scenario="intersection", seed=SEED, image_size=64, core="vector",
                                              run_id=f"{sim.session.config.run_id.rsplit('.env', 1)[0]}.env{j}"),
                                    j, actions_per_env[j])
            assert len(replay) == len(observed[j])
            for step, (got, want) in enumerate(zip(observed[j], replay)):
                np.testing.assert_array_equal(got, want, err_msg=f"environment {j}, observation {step}")
            for outcome, collision_id in ends[j]:
                if outcome == "crash" and collision_id:
                    assert f".env{j}/" in collision_id
        assert sum(len(e) for e in ends) > 0, "no episode ended in 30 steps of 3 environments"
    finally:
        env.close()
        sim.destroy_node()


def replay_session(config: SimConfig, env_index: int, actions: list[int]) -> list[np.ndarray]:
    """What session ``env_index`` of a simulator with ``config`` observes under ``actions``, with a
    reset after each episode as SB3's vector env does (its last observation, then the next first)."""
    session = SimSession(config, env=env_index)
    episode = 0
    observations = [flat_observation(session.reset(episode, frame=False).observation)]
    for action in actions:
        result = session.step(action, frame=False)
        observations.append(flat_observation(result.observation))
        if result.episode_end is not None:
            episode += 1
            observations.append(flat_observation(session.reset(episode, frame=False).observation))
    return observations


@pytest.fixture
def probed_sim(ros_context):
    sim = batch_sim(ros_context, None, envs=2)
    probe = Probe(ros_context, watch=(topics.OBSERVATION_BATCH, topics.OBSERVATION, topics.EPISODE, topics.DIAGNOSTICS))
    batch_pub = probe.create_publisher(String, topics.ACTION_BATCH.name, qos(topics.ACTION_BATCH))
    executor = make_executor(ros_context)
    executor.add_node(sim)
    executor.add_node(probe)
    assert spin_until(executor, lambda: batch_pub.get_subscription_count() > 0
                      and sim.observation_batch_pub.get_subscription_count() > 0)

    def send(*commands, raw=None):
        text = raw or codec.encode(topics.ACTION_BATCH.schema, {"commands": [
            codec.stamped(topics.ACTION.schema, {"seed": None, **command}) for command in commands]})
        batch_pub.publish(String(data=text))
    try:
        yield sim, probe, executor, send
    finally:
        executor.shutdown()
        probe.destroy_node()
        sim.destroy_node()


def test_a_bad_command_in_a_batch_is_rejected_by_its_path_and_the_others_are_applied(probed_sim):
    sim, probe, executor, send = probed_sim
    batches = probe.received[topics.OBSERVATION_BATCH.name]
    send({"env": 0, "command": "reset", "episode": 0, "step": 0}, {"env": 1, "command": "reset", "episode": 0, "step": 0})
    assert spin_until(executor, lambda: len(batches) == 1)
    answer = probe.payloads(topics.OBSERVATION_BATCH)[-1]["observations"]
    assert [(o["env"], o["episode"], o["step"]) for o in answer] == [(0, 0, 0), (1, 0, 0)]

    def counts():
        found = probe.diagnostics("/road_sim", "/road/policy/action_batch")
        return found[-1] if found else None

    send({"env": 0, "command": "step", "episode": 0, "step": 0, "action": 1},
         {"env": 5, "command": "step", "episode": 0, "step": 0, "action": 1},   # no such environment
         {"env": 0, "command": "step", "episode": 0, "step": 1, "action": 1},   # env 0 twice
         {"env": 1, "command": "step", "episode": 0, "step": 3, "action": 1})   # stale
    assert spin_until(executor, lambda: len(batches) == 2 and counts() and counts()["rejected"] >= 3)
    answer = probe.payloads(topics.OBSERVATION_BATCH)[-1]["observations"]
    assert [(o["env"], o["step"]) for o in answer] == [(0, 1)], "only env 0's first step was applied"
    assert counts()["by_kind"] == {"unknown environment": 1, "duplicate environment": 1, "stale step": 1}
    assert counts()["last_rejection"].startswith("$.commands[3].step: stale step")
    assert sim.sessions[0].step_count == 1 and sim.sessions[1].step_count == 0
    # A batch that is not a valid message is rejected whole, naming the field, and the node goes on.
    send(raw=json.dumps({"schema": "road/action_batch", "version": 1, "commands": []}))
    assert spin_until(executor, lambda: counts()["rejected"] >= 4)
    assert counts()["last_rejection"].startswith("$.commands: ")
    send({"env": 1, "command": "step", "episode": 0, "step": 0, "action": 2})
    assert spin_until(executor, lambda: len(batches) == 3)
    assert probe.payloads(topics.OBSERVATION_BATCH)[-1]["observations"][0]["env"] == 1


def test_several_environments_refuse_simulated_time(ros_context):
    with pytest.raises(ValueError, match="envs=2 with use_sim_time=true"):
        batch_sim(ros_context, "/sim_time_batch", envs=2, use_sim_time=True)


def test_ppo_learns_through_two_simulators_of_two_environments_each(ros_context):
    """road policy train's learner over sims x envs_per_sim environments: every environment is
    stepped, and the rollout fills the buffer's four columns."""
    sims = [batch_sim(ros_context, f"/batch{i}", envs=2, seed=i) for i in range(2)]
    env = GraphVecEnv("intersection", ["/batch0", "/batch1"], RewardConfig(mode="baseline"), context=ros_context,
                      extra_nodes=sims, envs_per_sim=2)
    try:
        model = PerSimulatorPPO("MlpPolicy", env, n_steps=32, batch_size=32, n_epochs=1, policy_kwargs={"net_arch": [16]},
                                seed=0, device="cpu")
        model.learn(total_timesteps=256)
        assert model.num_timesteps >= 256
        assert all(session.step_count > 0 or session.episode > 0 for sim in sims for session in sim.sessions)
        assert sum(sim.steps_applied for sim in sims) >= 256
    finally:
        env.close()
        for sim in sims:
            sim.destroy_node()


def test_plans_play_through_a_batched_simulator(ros_context):
    """The plan action over a simulator of two environments: each plan-level step is one whole
    episode of its environment, played hold-then-FASTER while the other environment's steps share
    its batches."""
    from road_policy_node.graph_env import scenario_action_names
    from road_policy_node.plans import PlanVecEnv

    names = scenario_action_names("intersection")
    sim = batch_sim(ros_context, "/plan_batch", envs=2)
    inner = GraphVecEnv("intersection", ["/plan_batch"], RewardConfig(mode="baseline"), context=ros_context,
                        extra_nodes=[sim], envs_per_sim=2)
    env = PlanVecEnv(inner, max_hold=3, gamma=0.99, action_names=names)
    try:
        env.reset()
        for holds in ([0, 3], [2, 1]):
            env.step_async(np.array(holds))
            _, _, dones, infos = env.step_wait()
            assert dones.all()
            for j, (hold, info) in enumerate(zip(holds, infos)):
                assert info["plan_hold"] == hold and info["outcome"] is not None
                assert info["plan_decisions"] == info["sim_step"], f"environment {j} played its whole episode"
        assert [session.episode for session in sim.sessions] == [2, 2]  # two episodes each, then the next reset
    finally:
        env.close()
        sim.destroy_node()


def test_a_single_command_names_its_environment_and_gets_a_single_answer(probed_sim):
    sim, probe, executor, _ = probed_sim
    observations = probe.received[topics.OBSERVATION.name]
    probe.send(command="reset", episode=3, step=0, env=1)
    assert spin_until(executor, lambda: len(observations) == 1)
    answer = probe.payloads(topics.OBSERVATION)[-1]
    assert (answer["env"], answer["episode"], answer["step"]) == (1, 3, 0)
    assert sim.sessions[1].episode == 3 and sim.sessions[0].episode == -1
    assert not probe.received[topics.OBSERVATION_BATCH.name], "a single command is not answered in a batch"

    def counts():
        found = probe.diagnostics("/road_sim", "/road/policy/action")
        return found[-1] if found else None

    probe.send(command="step", episode=3, step=0, action=1, env=2)
    assert spin_until(executor, lambda: counts() and counts()["rejected"] >= 1)
    assert counts()["last_rejection"].startswith("$.env: environment 2 does not exist")


def test_a_command_that_names_its_environment_gets_answers_that_name_it(ros_context):
    """On a one-environment simulator the answers to a `road/action` carry `env` exactly when the
    command did: its observation and, when its step ends the episode, the episode end too."""
    sim = batch_sim(ros_context, "/named", envs=1)
    probe = Probe(ros_context, watch=(topics.OBSERVATION, topics.EPISODE), namespace="/named")
    executor = make_executor(ros_context)
    executor.add_node(sim)
    executor.add_node(probe)
    sent = 0

    def send(episode: int, command: str, step: int, extra: dict) -> None:
        nonlocal sent
        probe.send(command=command, episode=episode, step=step, action=2, **extra)
        sent += 1
        assert spin_until(executor, lambda: len(probe.payloads(topics.OBSERVATION)) == sent), "no answer"

    def ended(observation: dict) -> bool:
        return observation["terminated"] or observation["truncated"]

    try:
        assert spin_until(executor, lambda: probe.action_pub.get_subscription_count() > 0)
        for episode, extra in enumerate(({}, {"env": 0})):
            send(episode, "reset", 0, extra)
            step = 0
            while not ended(probe.payloads(topics.OBSERVATION)[-1]) and step < 40:  # FASTER until it ends
                send(episode, "step", step, extra)
                step += 1
            assert spin_until(executor, lambda: len(probe.payloads(topics.EPISODE)) == episode + 1), "no episode end"
            answers = [o for o in probe.payloads(topics.OBSERVATION) if o["episode"] == episode]
            end = probe.payloads(topics.EPISODE)[-1]
            assert all(o.get("env") == extra.get("env") for o in answers) and end.get("env") == extra.get("env"), end
    finally:
        executor.shutdown()
        probe.destroy_node()
        sim.destroy_node()
