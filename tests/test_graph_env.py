"""The learner's environments over live topics: sim node in the same process, one executor."""

import warnings

import pytest
from rclpy.parameter import Parameter
from stable_baselines3.common.env_checker import check_env

from msgs_json.vocabulary import LIABILITY_RATIO, OUTCOMES
from road_policy_node.graph_env import GraphDriveEnv, GraphVecEnv
from road_policy_node.per_simulator_ppo import PerSimulatorPPO
from road_policy_node.policy_io import PolicyFileError, load_policy, save_policy
from road_policy_node.reward import RewardConfig
from road_sim_node.node import SimNode


def sim_node(context, namespace, scenario="intersection", seed=0):
    return SimNode("road_sim", namespace=namespace, context=context, parameter_overrides=[
        Parameter("scenario", value=scenario), Parameter("seed", value=seed), Parameter("image_size", value=64)])


def test_graph_env_passes_check_env_without_warnings(ros_context):
    sim = sim_node(ros_context, "/check")
    env = GraphDriveEnv("intersection", "/check", RewardConfig(mode="baseline"), context=ros_context, extra_nodes=[sim])
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env, warn=True)
        assert [str(w.message) for w in caught] == []
    finally:
        env.close()
        sim.destroy_node()


def test_episode_rewards_are_the_sum_of_audited_terms(ros_context):
    sim = sim_node(ros_context, "/audit", seed=3)
    env = GraphDriveEnv("intersection", "/audit", RewardConfig(mode="baseline"), context=ros_context, extra_nodes=[sim])
    try:
        observation, _ = env.reset(seed=5)
        assert observation.shape == env.observation_space.shape
        done, steps = False, 0
        while not done:
            observation, reward, terminated, truncated, info = env.step(2)
            terms = info["reward_terms"]
            assert reward == pytest.approx(sum(v for k, v in terms.items() if k != "total"), abs=1e-9)
            done, steps = terminated or truncated, steps + 1
        assert info["outcome"] in OUTCOMES
        if info["outcome"] == "crash":
            assert terms["crash"] == -20.0
        assert sim.session.step_count == steps
    finally:
        env.close()
        sim.destroy_node()


def test_in_road_mode_a_crash_costs_the_penalty_times_the_judges_liability_ratio(ros_context):
    """The ROAD crash term audited through the env: an ego on the priority road that keeps its speed
    is hit by traffic that had to give way, so the rules judge it secondary (ratio 0), where the
    baseline would have charged the full penalty."""
    from road_judge_node.node import JudgeNode

    sim = SimNode("road_sim", namespace="/road_audit", context=ros_context, parameter_overrides=[
        Parameter("scenario", value="intersection"), Parameter("seed", value=4), Parameter("image_size", value=64),
        Parameter("ego_origin", value="west"), Parameter("ego_turn", value="straight"), Parameter("density", value=2.0)])
    judge = JudgeNode("road_judge", namespace="/road_audit", context=ros_context, parameter_overrides=[
        Parameter("backend", value="rules"), Parameter("kg_uri", value="memory"),
        Parameter("scenarios", value=["intersection"])])
    env = GraphDriveEnv("intersection", "/road_audit", RewardConfig(mode="road"), verdict_timeout_s=30.0,
                        context=ros_context, extra_nodes=[sim, judge])
    judged = []
    try:
        for _ in range(10):
            env.reset()
            idle = sim.session.action_names.index("IDLE")  # keep the speed the ego has
            done = False
            while not done:
                _, reward, terminated, truncated, info = env.step(idle)
                terms = info["reward_terms"]
                assert reward == pytest.approx(sum(v for k, v in terms.items() if k != "total"), abs=1e-9)
                done = terminated or truncated
            if info["outcome"] == "crash":
                judged.append(info)
                if info["verdict"]["liability_class"] != "primary":
                    break
        assert judged and judged[-1]["verdict"]["liability_class"] != "primary", \
            f"no crash judged shared or secondary in 10 episodes: {[i['verdict']['liability_class'] for i in judged]}"
        for info in judged:
            verdict = info["verdict"]
            assert info["verdict_source"] == "judge" and verdict["backend"] == "rules"
            assert verdict["liability_ratio"] == LIABILITY_RATIO[verdict["liability_class"]]
            assert info["reward_terms"]["crash"] == pytest.approx(-20.0 * verdict["liability_ratio"])
        assert env.link.fallbacks == 0
    finally:
        env.close()
        judge.destroy_node()
        sim.destroy_node()


def test_tiny_ppo_trains_through_two_simulators_and_the_policy_reloads(ros_context, tmp_path):
    sims = [sim_node(ros_context, f"/vec{i}", seed=i) for i in range(2)]
    env = GraphVecEnv("intersection", ["/vec0", "/vec1"], RewardConfig(mode="baseline"), context=ros_context, extra_nodes=sims)
    try:
        # road policy train's learner: with two simulators it acts on each as it answers.
        model = PerSimulatorPPO("MlpPolicy", env, n_steps=64, batch_size=32, n_epochs=1, policy_kwargs={"net_arch": [16]},
                                seed=0, device="cpu")
        model.learn(total_timesteps=256)
        assert model.num_timesteps >= 256
        assert sum(s.session.step_count for s in sims) > 0 and all(s.steps_applied > 0 for s in sims)
        path = tmp_path / "policy.pt"
        save_policy(model, path, {"scenario": "intersection", "reward": "baseline"})
        loaded = load_policy(path)
        observation = env.reset()[0]
        expected, _ = model.predict(observation, deterministic=True)
        assert loaded.act(observation) == int(expected)
    finally:
        env.close()
        for sim in sims:
            sim.destroy_node()


def test_policy_file_errors_name_the_file(tmp_path):
    with pytest.raises(PolicyFileError, match="does not exist"):
        load_policy(tmp_path / "missing.pt")
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"not a torch file")
    with pytest.raises(PolicyFileError, match="corrupt.pt is not a readable torch file"):
        load_policy(corrupt)


def test_an_undetermined_rule_fallback_costs_the_baseline_penalty_not_the_run(ros_context):
    from kg.judge import VerdictUndetermined
    from road_policy_node.graph_env import SimLink

    class UndeterminedRules:
        def judge(self, collision):
            raise VerdictUndetermined("the basic facts cannot be established")

    link = SimLink(ros_context, "/undetermined", RewardConfig(mode="road"), 0.1, "rules", UndeterminedRules())
    try:
        link.collisions["c/1"] = {"collision_id": "c/1"}
        ratio, verdict, source = link._crash_liability("c/1")
        assert (ratio, verdict, source) == (1.0, None, "baseline-fallback") and link.fallbacks == 1
    finally:
        link.close()


def test_a_learner_with_turn_signals_drives_a_simulator_with_them_and_refuses_one_without(ros_context):
    """turn_signals: the simulator's table gains cos_d/sin_d and the env's space with it; a learner
    and a simulator that disagree stop at the first observation with a message saying so."""
    signalling = SimNode("road_sim", namespace="/signals", context=ros_context, parameter_overrides=[
        Parameter("scenario", value="intersection"), Parameter("image_size", value=64), Parameter("turn_signals", value=True)])
    env = GraphDriveEnv("intersection", "/signals", RewardConfig(mode="baseline"), context=ros_context,
                        extra_nodes=[signalling], turn_signals=True)
    try:
        observation, _ = env.reset(seed=5)
        assert env.observation_space.shape == (15 * 9,) and observation.shape == (15 * 9,)
        assert env.link.observation["features"][-2:] == ["cos_d", "sin_d"]
        assert env.step(2)[0].shape == (15 * 9,)
    finally:
        env.close()
        signalling.destroy_node()
    plain = sim_node(ros_context, "/plain")
    env = GraphDriveEnv("intersection", "/plain", RewardConfig(mode="baseline"), context=ros_context,
                        extra_nodes=[plain], turn_signals=True)
    try:
        with pytest.raises(ValueError, match="start both with the same turn_signals setting"):
            env.reset(seed=5)
    finally:
        env.close()
        plain.destroy_node()


def test_a_first_reset_that_no_simulator_heard_is_sent_again(ros_context):
    """The first reset can be lost to discovery (the simulator's observation publisher matched
    after it answered); the link sends it again, same episode and seed, and the run starts."""
    from road_policy_node.graph_env import FIRST_RESET_RESEND_S, SimLink, _answered, _Graph

    graph = _Graph(ros_context)
    link = SimLink(ros_context, "/lost_reset", RewardConfig(mode="baseline"), 1.0, "baseline")
    graph.add(link.node)
    sim = None
    try:
        link.send_reset(seed=7)
        link.flush()  # nobody listens yet: this one is lost
        sim = sim_node(ros_context, "/lost_reset", seed=1)
        graph.add(sim)
        graph.spin_until(lambda: _answered(link), FIRST_RESET_RESEND_S + 20, "the resent first reset")
        assert link.resets_resent >= 1
        assert (link.observation["episode"], link.observation["step"], link.observation["seed"]) == (0, 0, 7)
        link.send_step(1)
        graph.spin_until(lambda: _answered(link), 20, "a step after it")
        assert link.observation["step"] == 1
    finally:
        graph.executor.shutdown(timeout_sec=1.0)
        link.close()
        if sim is not None:
            sim.destroy_node()
