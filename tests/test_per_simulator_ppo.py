"""PerSimulatorPPO: each simulator's column of the rollout holds that simulator's own trajectory,
whatever order the simulators answer in. (Through the live graph: tests/test_graph_env.py.)"""

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnv

from road_policy_node.per_simulator_ppo import InProcessSimulators, PerSimulatorPPO, step_info


class Countdown(gym.Env):
    """Observations say which env, episode and step this is; an episode ends after a length that
    depends on the env and the episode, by termination or (every third episode) by time limit; the
    reward depends on the action, so a wrongly filed action shows in the rewards."""

    observation_space = gym.spaces.Box(-1e6, 1e6, (3,), np.float32)
    action_space = gym.spaces.Discrete(3)

    def __init__(self, env_id: int):
        self.env_id, self.episode, self.t = env_id, -1, 0

    def _observation(self):
        return np.array([self.env_id, self.episode, self.t], np.float32)

    def reset(self, *, seed=None, options=None):
        self.episode, self.t = self.episode + 1, 0
        return self._observation(), {}

    def step(self, action):
        self.t += 1
        length = 3 + (self.env_id * 5 + self.episode * 3) % 7
        done = self.t >= length
        truncated = done and self.episode % 3 == 2
        return self._observation(), float(action) + 0.01 * self.t, done and not truncated, truncated, {}


class AnswersInAnyOrder(VecEnv):
    """The per-simulator calls of GraphVecEnv over in-process envs: each wait answers a random
    non-empty subset of the outstanding commands, as simulators in other processes might."""

    acts_per_simulator = True

    def __init__(self, count: int, seed: int):
        self.envs = [Countdown(i) for i in range(count)]
        self.rng = np.random.default_rng(seed)
        self.pending, self.answers = {}, {}
        super().__init__(count, Countdown.observation_space, Countdown.action_space)

    def reset(self):
        return np.stack([env.reset()[0] for env in self.envs])

    def send_step_to(self, index, action):
        assert index not in self.pending, "a command to a simulator that has not answered the last one"
        self.pending[index] = ("step", int(action))

    def send_reset_to(self, index):
        assert index not in self.pending
        self.pending[index] = ("reset", None)

    def wait_for_any(self, indices):
        waiting = [i for i in indices if i in self.pending]
        chosen = [i for i in waiting if self.rng.random() < 0.5] or [waiting[self.rng.integers(len(waiting))]]
        for index in chosen:
            command, action = self.pending.pop(index)
            if command == "step":
                observation, reward, terminated, truncated, info = self.envs[index].step(action)
                self.answers[index] = (observation, reward, terminated, truncated,
                                       step_info(dict(info), observation, terminated, truncated))
            else:
                self.answers[index] = self.envs[index].reset()[0]
        return chosen

    def take_step(self, index):
        return self.answers.pop(index)

    def take_reset(self, index):
        return self.answers.pop(index)

    # The batched VecEnv calls are not what this env is for.
    def step_async(self, actions):
        raise AssertionError("PerSimulatorPPO stepped the batch")

    def step_wait(self):
        raise AssertionError("PerSimulatorPPO stepped the batch")

    def close(self):
        pass

    def get_attr(self, attr_name, indices=None):
        return [getattr(env, attr_name, None) for env in self.envs]

    def set_attr(self, attr_name, value, indices=None):
        pass

    def env_method(self, method_name, *args, indices=None, **kwargs):
        return [None for _ in self.envs]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self.envs]


class Steps(BaseCallback):
    def __init__(self):
        super().__init__()
        self.calls, self.done_rows, self.rollout = 0, [], None

    def _on_rollout_end(self):  # PPO's update flattens the buffer afterwards
        buffer = self.model.rollout_buffer
        self.rollout = {name: getattr(buffer, name).copy() for name in
                        ("observations", "actions", "rewards", "episode_starts", "values", "advantages", "returns")}

    def _on_step(self):
        self.calls += 1
        assert self.locals["dones"].sum() <= 1 and len(self.locals["infos"]) == self.training_env.num_envs
        self.done_rows.extend(int(i) for i in np.flatnonzero(self.locals["dones"]))
        return True


@pytest.mark.parametrize("make_env, count", [
    (lambda: AnswersInAnyOrder(3, 0), 3), (lambda: AnswersInAnyOrder(3, 1), 3),
    (lambda: InProcessSimulators([lambda i=i: Countdown(i) for i in range(3)]), 3),
    (lambda: InProcessSimulators([lambda: Countdown(0)]), 1)])
def test_each_column_is_its_simulators_own_trajectory_in_any_answer_order(make_env, count):
    env = make_env()
    model = PerSimulatorPPO("MlpPolicy", env, n_steps=40, batch_size=40, n_epochs=1, policy_kwargs={"net_arch": [8]},
                            seed=0, device="cpu")
    steps = Steps()
    model.learn(total_timesteps=40 * count, callback=steps)
    buffer = type("Rollout", (), steps.rollout)
    assert model.num_timesteps == 40 * count and steps.calls == 40 * count, "one callback step per simulator step"
    for index in range(count):
        replay = Countdown(index)
        observation, _ = replay.reset()
        start = True
        for row in range(40):
            assert np.array_equal(buffer.observations[row, index], observation), (index, row)
            assert buffer.episode_starts[row, index] == start, (index, row)
            action = int(buffer.actions[row, index, 0])
            observation, reward, terminated, truncated, _ = replay.step(action)
            if not truncated:  # a time-limited step's reward carries the value bootstrap on top
                assert buffer.rewards[row, index] == pytest.approx(reward), (index, row)
            else:
                assert buffer.rewards[row, index] != pytest.approx(reward)
            start = terminated or truncated
            if start:
                observation, _ = replay.reset()
        # What the next rollout starts from: the simulator's current observation.
        assert np.array_equal(model._last_obs[index], observation) and model._last_episode_starts[index] == start
    assert sorted(set(steps.done_rows)) == list(range(count))
    # GAE over the columns is SB3's: advantages + values are the returns it computed.
    assert np.allclose(buffer.returns, buffer.advantages + buffer.values)


def test_a_plain_vector_env_gets_sb3s_own_rollout():
    from stable_baselines3.common.vec_env import DummyVecEnv

    env = DummyVecEnv([lambda: Countdown(0), lambda: Countdown(1)])
    model = PerSimulatorPPO("MlpPolicy", env, n_steps=16, batch_size=16, n_epochs=1, policy_kwargs={"net_arch": [8]},
                            seed=0, device="cpu")
    model.learn(total_timesteps=32)
    assert model.num_timesteps == 32


def test_the_rollouts_draws_follow_the_policys_distribution_and_log_probabilities():
    import torch

    env = AnswersInAnyOrder(2, 0)
    model = PerSimulatorPPO("MlpPolicy", env, n_steps=16, batch_size=16, policy_kwargs={"net_arch": [8]}, seed=0,
                            device="cpu")
    with torch.no_grad():
        model.policy.action_net.bias.copy_(torch.tensor([1.0, 0.0, -1.0]))  # far from uniform
    forward = model._rollout_forward()
    assert model._numpy_policy, "the numpy copy serves this policy"
    observations = np.tile(np.array([[1.0, 2.0, 3.0]], np.float32), (40000, 1))
    actions, values, log_probs = forward(observations)
    with torch.no_grad():
        distribution = model.policy.get_distribution(torch.as_tensor(observations[:1])).distribution
        expected = distribution.probs[0].numpy()
        expected_log_probs = distribution.logits[0].log_softmax(-1).numpy()
        expected_value = float(model.policy.predict_values(torch.as_tensor(observations[:1]))[0])
    frequencies = np.bincount(actions, minlength=3) / len(actions)
    assert expected.max() - expected.min() > 0.2, expected
    assert np.allclose(frequencies, expected, atol=0.01), (frequencies, expected)
    assert np.allclose(log_probs, expected_log_probs[actions], atol=1e-5)
    assert np.allclose(values, expected_value, atol=1e-5)


def test_a_callback_that_stops_the_rollout_leaves_simulators_and_learner_in_step(tmp_path):
    class StopAt(BaseCallback):
        def _on_step(self):
            return self.num_timesteps < 25

    env = AnswersInAnyOrder(3, 2)
    model = PerSimulatorPPO("MlpPolicy", env, n_steps=20, batch_size=20, n_epochs=1, policy_kwargs={"net_arch": [8]},
                            seed=0, device="cpu")
    model.learn(total_timesteps=60, callback=StopAt())
    assert not env.pending, "every command sent was answered and taken"
    for index, countdown in enumerate(env.envs):
        assert np.array_equal(model._last_obs[index], countdown._observation())
    model.learn(total_timesteps=60, reset_num_timesteps=False)  # and training goes on from there
    assert model.num_timesteps >= 60 + 25

    model.save(tmp_path / "model.zip")  # the numpy copy is not pickled into the checkpoint
    import zipfile
    with zipfile.ZipFile(tmp_path / "model.zip") as archive:
        assert "_numpy_policy" not in archive.read("data").decode()
