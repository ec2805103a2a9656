"""SB3's PPO that acts on each simulator as soon as it answers, instead of on the whole batch.

SB3's rollout steps every environment of a vector env together: the learner waits for the slowest
simulator, then infers all actions, and meanwhile every simulator waits for it. With simulators in
processes of their own that serialises what could overlap: one simulator's step (or its reset,
about 10 ms, which a lock-step batch makes everyone wait for) with the learner's inference for
another. :class:`PerSimulatorPPO` collects the same rollout, one column of the buffer per simulator,
each filled in its own simulator's order: PPO's update, GAE and the timeout bootstrap are SB3's
own and see what they would see from a batched rollout. Only the interleaving of the policy's
samples differs, so a run is not bit-identical to a batched one. The rollout's forward passes run
on :class:`road_policy_node.numpy_policy.NumpyActorCritic` (the same network in numpy, a quarter of
torch's cost at batch 1); the update is SB3's, in torch.

An environment opts in with ``acts_per_simulator`` and the calls of
:class:`road_policy_node.graph_env.GraphVecEnv` (:class:`InProcessSimulators` offers them over
in-process envs, for a learner compared with the graph's on equal terms); any other vector env gets
SB3's own rollout unchanged. With one simulator the order is SB3's; only the forward pass differs.
"""

from __future__ import annotations

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.utils import obs_as_tensor
from stable_baselines3.common.vec_env import DummyVecEnv

from road_policy_node.numpy_policy import NumpyActorCritic


def step_info(info: dict, observation, terminated: bool, truncated: bool) -> dict:
    """``info`` as an SB3 vector env hands over a step: whether a time limit ended it (for the value
    bootstrap) and, when the episode ended, its last observation."""
    info["TimeLimit.truncated"] = truncated and not terminated
    if terminated or truncated:
        info["terminal_observation"] = observation
    return info


class PerSimulatorPPO(PPO):
    """SB3's PPO with ROAD's rollout; ``numpy_forward=False`` keeps the rollout's forward passes on
    the torch policy (``road bench train`` measures what the numpy copy saves that way)."""

    def __init__(self, *args, numpy_forward: bool = True, **kwargs):
        super().__init__(*args, **kwargs)
        self._numpy_policy = None if numpy_forward else False
        """The numpy copy of the policy (built at the first rollout), or False: torch's forward pass."""

    def _excluded_save_params(self) -> list[str]:
        # The numpy copy is rebuilt from the policy; saved, SB3 would pickle it (and the policy in it).
        return [*super()._excluded_save_params(), "_numpy_policy"]

    def collect_rollouts(self, env, callback, rollout_buffer, n_rollout_steps: int) -> bool:
        if not getattr(env, "acts_per_simulator", False):
            return super().collect_rollouts(env, callback, rollout_buffer, n_rollout_steps)
        assert self._last_obs is not None, "No previous observation was provided"
        self.policy.set_training_mode(False)
        rollout_buffer.reset()
        callback.on_rollout_start()
        count = env.num_envs
        observations = np.array(self._last_obs)
        starts = np.array(self._last_episode_starts, dtype=bool)
        filled = [0] * count
        stepping: dict[int, tuple[int, float, float]] = {}
        """simulator -> (action, value, log-probability) of the step it is simulating."""
        resetting: set[int] = set()

        forward = self._rollout_forward()

        def act(indices: list[int]) -> None:
            actions, values, log_probs = forward(observations[indices])
            for row, index in enumerate(indices):
                action = int(actions[row])
                stepping[index] = (action, float(values[row]), float(log_probs[row]))
                env.send_step_to(index, action)

        act(list(range(count)))
        while stepping or resetting:
            ready_to_act = []
            for index in env.wait_for_any([*stepping, *resetting]):
                if index in resetting:
                    resetting.discard(index)
                    observations[index], starts[index] = env.take_reset(index), True
                    ready_to_act.append(index)
                    continue
                new_observation, reward, terminated, truncated, info = env.take_step(index)
                action, value, log_prob = stepping.pop(index)
                done = terminated or truncated
                self.num_timesteps += 1
                going_on = self._on_step(callback, index, count, reward, done, info)
                if going_on:
                    if done and info["TimeLimit.truncated"]:  # SB3's timeout bootstrap (its issue #633)
                        reward += self.gamma * float(forward(new_observation[None])[1][0])
                    row = filled[index]
                    rollout_buffer.observations[row, index] = observations[index]
                    rollout_buffer.actions[row, index] = action
                    rollout_buffer.rewards[row, index] = reward
                    rollout_buffer.episode_starts[row, index] = starts[index]
                    rollout_buffer.values[row, index] = value
                    rollout_buffer.log_probs[row, index] = log_prob
                    filled[index] += 1
                if done:
                    env.send_reset_to(index)  # its first observation is the next one, as SB3's auto-reset
                    resetting.add(index)
                else:
                    observations[index], starts[index] = new_observation, False
                    ready_to_act.append(index)
                if not going_on:  # a callback stopped training
                    self._settle(env, stepping, resetting, observations, starts)
                    return False
            ready_to_act = [index for index in ready_to_act if filled[index] < n_rollout_steps]
            if ready_to_act:
                act(ready_to_act)
        rollout_buffer.pos, rollout_buffer.full = n_rollout_steps, True
        self._last_obs, self._last_episode_starts = observations, starts
        with th.no_grad():
            values = self.policy.predict_values(obs_as_tensor(observations, self.device))
        rollout_buffer.compute_returns_and_advantage(last_values=values, dones=starts)
        callback.update_locals({"values": values, "dones": starts})
        callback.on_rollout_end()
        return True

    def _settle(self, env, stepping: dict, resetting: set, observations: np.ndarray, starts: np.ndarray) -> None:
        """A rollout stopped by a callback: take every answer still due (resetting a finished
        episode), so that the simulators and ``_last_obs`` agree for whatever comes next."""
        while stepping or resetting:
            for index in env.wait_for_any([*stepping, *resetting]):
                if index in resetting:
                    resetting.discard(index)
                    observations[index], starts[index] = env.take_reset(index), True
                    continue
                new_observation, _, terminated, truncated, _ = env.take_step(index)
                del stepping[index]
                if terminated or truncated:
                    env.send_reset_to(index)
                    resetting.add(index)
                else:
                    observations[index], starts[index] = new_observation, False
        self._last_obs, self._last_episode_starts = observations, starts

    def _rollout_forward(self):
        """``observations -> (actions, values, log-probabilities)`` for this rollout: the numpy
        copy of the policy (its weights read now, after the last update) with the action drawn
        from its logits, or the torch policy itself where the numpy copy does not apply."""
        numpy_policy = self._numpy_policy
        if numpy_policy is None and isinstance(self.action_space, spaces.Discrete):
            try:
                numpy_policy = self._numpy_policy = NumpyActorCritic(self.policy)
            except TypeError:  # a module it does not know: torch it is
                numpy_policy = self._numpy_policy = False
        elif numpy_policy:
            numpy_policy.refresh()
        if not numpy_policy:
            def torch_forward(observations):
                with th.no_grad():
                    actions, values, log_probs = self.policy(obs_as_tensor(observations, self.device))
                return actions.numpy(), values.numpy()[:, 0], log_probs.numpy()
            return torch_forward

        def numpy_forward(observations):
            logits, values = numpy_policy.logits_and_values(observations)
            log_softmax = logits - logits.max(axis=-1, keepdims=True)
            log_softmax -= np.log(np.exp(log_softmax).sum(axis=-1, keepdims=True))
            # The categorical draw by inverse CDF on numpy's global stream, which SB3 seeds with
            # the model's seed (a torch Categorical would cost half of the forward pass again).
            cumulative = np.cumsum(np.exp(log_softmax), axis=-1)
            uniform = np.random.random((len(logits), 1)) * cumulative[:, -1:]
            actions = np.minimum((cumulative <= uniform).sum(axis=-1), logits.shape[-1] - 1)
            return actions, values, log_softmax[np.arange(len(logits)), actions]
        return numpy_forward

    def _on_step(self, callback, index: int, count: int, reward: float, done: bool, info: dict) -> bool:
        """The callbacks' step for one simulator: ``rewards``, ``dones`` and ``infos`` hold every
        simulator's slot, as after a batched step, with only ``index``'s filled."""
        rewards, dones, infos = np.zeros(count, dtype=np.float32), np.zeros(count, dtype=bool), [{} for _ in range(count)]
        rewards[index], dones[index], infos[index] = reward, done, info
        callback.update_locals({"rewards": rewards, "dones": dones, "infos": infos})
        if not callback.on_step():
            return False
        self._update_info_buffer(infos, dones)
        return True


class InProcessSimulators(DummyVecEnv):
    """SB3's DummyVecEnv with the per-simulator calls: each command is carried out as it is sent."""

    acts_per_simulator = True

    def __init__(self, env_fns):
        super().__init__(env_fns)
        self._answers: dict[int, object] = {}

    def send_step_to(self, index: int, action: int) -> None:
        observation, reward, terminated, truncated, info = self.envs[index].step(int(action))
        self._answers[index] = (observation, float(reward), terminated, truncated,
                                step_info(dict(info), observation, terminated, truncated))

    def send_reset_to(self, index: int) -> None:
        self._answers[index], self.reset_infos[index] = self.envs[index].reset()

    def wait_for_any(self, indices: list[int]) -> list[int]:
        return [index for index in indices if index in self._answers]

    def take_step(self, index: int):
        return self._answers.pop(index)

    def take_reset(self, index: int):
        return self._answers.pop(index)
