"""The plan action: "hold SLOWER for k decisions, then FASTER", chosen once, at an episode's start.

Why it exists: at the intersection every step-by-step learner tried (PPO with ego-attention or an
MLP, DQN, behaviour cloning then PPO; any arm, turn signals, 500k steps) converged to driving
FASTER at every decision (docs/experiments.md). The probes under
``ros_ws/experiments/intersection/probes/`` found what does better: PPO whose action is the whole
plan, taken from the episode's first observation, started from a supervised fit to the outcomes
of every plan replayed on the training seeds (``plan_bandit.py``: 68-69 of 100 held-out seeds
against always FASTER's 59).

Here that is the product's: :class:`PlanVecEnv` makes any per-simulator vector env
(:class:`road_policy_node.graph_env.GraphVecEnv`, the training graph) a plan-level one. Its step
is one plan played to the episode's end, one policy step per action message as before, and its
reward the episode's discounted return, so the crash penalty still comes from the judge of the
crash that ends the episode. :func:`replay_plans` and :func:`fit_plan_start` give the supervised
start, and :class:`PlanDriver` plays a plan policy on observation payloads (evaluation, the
policy node).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

HOLD, GO = "SLOWER", "FASTER"
ACTIONS = ("step", "plan")
"""TrainConfig.action: step (one of the map's actions per decision) | plan (a hold length per episode)."""
START_TARGETS = ("arrivals", "returns")
"""TrainConfig.plan_start_targets: what the supervised start fits (see :func:`start_targets`)."""
RETURN_TEMPERATURE = 5.0
"""[return units] The returns start regresses the plan logits on returns / this: plans whose
expected returns differ by 5 (a quarter of the crash penalty) differ by e in odds."""


def plan_space(max_hold: int) -> spaces.Discrete:
    """Plans k = 0 (FASTER from the first decision) .. ``max_hold``."""
    return spaces.Discrete(max_hold + 1)


def plan_action(hold: int, decision: int, action_names, hold_action: str = HOLD) -> int:
    """The map's action at ``decision`` (0-based) of the plan that holds ``hold_action`` (SLOWER; the
    hindsight reference also tries IDLE) for ``hold`` decisions, then goes FASTER."""
    return list(action_names).index(hold_action if decision < hold else GO)


class PlanDriver:
    """Drives with a plan policy on road/observation payloads: at an episode's first decision
    ``choose(flat observation) -> k`` picks the hold, then the plan's actions follow from the
    payload's step count. A new episode is step 0 or a new episode number; a driver that joins one
    mid-way chooses at the first decision it sees."""

    def __init__(self, choose):
        from road_policy_node.graph_env import flat_observation  # not at import: plans stays free of the graph's imports

        self.choose, self.flat = choose, flat_observation
        self.episode = None
        self.hold = 0
        self.first_step = 0

    def act(self, observation: dict) -> int:
        step = observation["step"]
        if step == 0 or observation["episode"] != self.episode or step < self.first_step:
            self.episode, self.first_step = observation["episode"], observation["step"]
            self.hold = int(self.choose(self.flat(observation)))
        return plan_action(self.hold, step - self.first_step, observation["action_names"])


@dataclass
class _Play:
    hold: int
    decision: int = 0
    total: float = 0.0
    discount: float = 1.0


class PlanVecEnv(VecEnv):
    """A per-simulator vector env whose action is a plan and whose step is a whole episode.

    ``inner`` offers ``send_step_to``, ``wait_for_any``, ``take_step``, ``send_reset_to`` and
    ``take_reset`` (``acts_per_simulator``; GraphVecEnv, InProcessSimulators). A plan-level step
    observes the episode's first observation, plays the plan on ``inner`` and ends with
    terminated=True and reward sum_t gamma^t r_t, the discounted return PPO's own bootstrap would
    estimate for that first observation: nothing is left to bootstrap, even after a time-out. Its
    info is the episode's last step's, with ``plan_hold`` and ``plan_decisions`` added."""

    acts_per_simulator = True

    def __init__(self, inner, max_hold: int, gamma: float, action_names):
        self.inner, self.gamma, self.action_names = inner, gamma, list(action_names)
        super().__init__(inner.num_envs, inner.observation_space, plan_space(max_hold))  # reads get_attr: inner first
        self._playing: dict[int, _Play] = {}
        self._finished: dict[int, tuple] = {}

    @property
    def links(self):
        """The graph's simulator links (their fallback counts go into the policy's manifest)."""
        return getattr(self.inner, "links", [])

    def reset(self):
        self._playing.clear()
        self._finished.clear()
        return self.inner.reset()

    def send_step_to(self, index: int, hold: int) -> None:
        play = self._playing[index] = _Play(int(hold))
        self.inner.send_step_to(index, plan_action(play.hold, 0, self.action_names))

    def send_reset_to(self, index: int) -> None:
        self.inner.send_reset_to(index)

    def wait_for_any(self, indices: list[int]) -> list[int]:
        """Those of ``indices`` whose plan has finished or whose reset has been answered (at least one)."""
        if not indices:
            return []
        while True:
            ready = [i for i in indices if i in self._finished]
            if ready:
                return ready
            for index in self.inner.wait_for_any(indices):
                if index in self._playing:
                    self._advance(index)  # the plan's next action, or its end
                else:
                    ready.append(index)  # a reset's answer
            ready += [i for i in indices if i in self._finished]
            if ready:
                return ready

    def _advance(self, index: int) -> None:
        observation, reward, terminated, truncated, info = self.inner.take_step(index)
        play = self._playing[index]
        play.total += play.discount * float(reward)
        play.discount *= self.gamma
        play.decision += 1
        if not (terminated or truncated):
            self.inner.send_step_to(index, plan_action(play.hold, play.decision, self.action_names))
            return
        del self._playing[index]
        info = {**info, "plan_hold": play.hold, "plan_decisions": play.decision, "TimeLimit.truncated": False,
                "terminal_observation": observation}
        self._finished[index] = (observation, play.total, True, False, info)

    def take_step(self, index: int):
        return self._finished.pop(index)

    def take_reset(self, index: int):
        return self.inner.take_reset(index)

    # --- SB3's batched calls (PerSimulatorPPO uses the ones above) ---
    def step_async(self, actions) -> None:
        for index, hold in enumerate(actions):
            self.send_step_to(index, int(hold))

    def step_wait(self):
        pending, answers = set(range(self.num_envs)), {}
        while pending:
            for index in self.wait_for_any(sorted(pending)):
                answers[index] = self.take_step(index)
                pending.discard(index)
        for index in range(self.num_envs):
            self.send_reset_to(index)
        pending, observations = set(range(self.num_envs)), {}
        while pending:
            for index in self.wait_for_any(sorted(pending)):
                observations[index] = self.take_reset(index)
                pending.discard(index)
        infos = [answers[i][4] for i in range(self.num_envs)]
        return (np.stack([observations[i] for i in range(self.num_envs)]),
                np.array([answers[i][1] for i in range(self.num_envs)], dtype=np.float32),
                np.ones(self.num_envs, dtype=bool), infos)

    def close(self) -> None:
        self.inner.close()

    def get_attr(self, attr_name, indices=None):
        return self.inner.get_attr(attr_name, indices)

    def set_attr(self, attr_name, value, indices=None) -> None:
        self.inner.set_attr(attr_name, value, indices)

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        return self.inner.env_method(method_name, *method_args, indices=indices, **method_kwargs)

    def env_is_wrapped(self, wrapper_class, indices=None):
        return self.inner.env_is_wrapped(wrapper_class, indices)


@dataclass
class PlanOutcomes:
    """Every plan played on each seed: what the supervised start learns from."""

    seeds: list[int]
    observations: np.ndarray
    """seeds x observation: each seed's first observation."""
    returns: np.ndarray
    """seeds x plans: discounted return of the episode under the run's reward."""
    outcomes: list[list[str]] = field(default_factory=list)
    """seeds x plans: arrival | crash | timeout | off_road | off_route."""
    liability: list[list[str | None]] = field(default_factory=list)
    """seeds x plans: the rules' class of the ego's crash (None: no crash, or undecided)."""
    settings: dict = field(default_factory=dict)
    """What the returns depend on (reward, lambda, gamma, map settings), as the replay's caller names it."""

    @property
    def arrivals(self) -> np.ndarray:
        return np.array([[outcome == "arrival" for outcome in row] for row in self.outcomes], dtype=bool)

    def summary(self) -> dict:
        arrivals = self.arrivals
        return {"seeds": len(self.seeds), "first_seed": self.seeds[0] if self.seeds else None,
                "arrivals_per_hold": arrivals.sum(0).tolist(), "some_plan_arrives": int(arrivals.any(1).sum()),
                "no_plan_arrives": int((~arrivals.any(1)).sum())}


def save_outcomes(outcomes: PlanOutcomes, path) -> None:
    """``path`` (.npz, written atomically; strings as unicode arrays, loadable without pickles)."""
    import io

    from road_runtime import atomic

    buffer = io.BytesIO()
    np.savez(buffer, seeds=np.asarray(outcomes.seeds, np.int64), observations=outcomes.observations,
             returns=outcomes.returns, outcomes=np.asarray(outcomes.outcomes, dtype=str),
             liability=np.asarray([[c or "" for c in row] for row in outcomes.liability], dtype=str),
             settings=np.asarray(json.dumps(outcomes.settings, sort_keys=True)))
    atomic.write_bytes(path, buffer.getvalue())


def load_outcomes(path) -> PlanOutcomes:
    with np.load(path, allow_pickle=False) as saved:
        settings = json.loads(str(saved["settings"])) if "settings" in saved.files else {}
        return PlanOutcomes([int(s) for s in saved["seeds"]], saved["observations"], saved["returns"],
                            saved["outcomes"].tolist(), [[c or None for c in row] for row in saved["liability"].tolist()],
                            settings)


def play_plan(env, seed: int, hold: int, gamma: float) -> tuple[np.ndarray, float, str, str | None]:
    """(first observation, discounted return, outcome, liability class) of ``hold`` on ``seed``
    in ``env`` (a :class:`road_policy_node.session_env.SessionDriveEnv`)."""
    first, _ = env.reset(seed=seed)
    total, discount, decision = 0.0, 1.0, 0
    while True:
        _, reward, terminated, truncated, info = env.step(plan_action(hold, decision, env.action_names))
        total += discount * reward
        discount *= gamma
        decision += 1
        if terminated or truncated:
            return first, total, info["outcome"], info.get("liability_class")


def replay_plans(env, seeds, max_hold: int, gamma: float, progress: bool = True) -> PlanOutcomes:
    """Every plan 0..``max_hold`` on every seed of ``seeds`` in ``env``. A seed's traffic is the
    same under every plan until the ego's actions change it (SimSession replays a seed exactly)."""
    from road_runtime.progress import progress_over

    seeds = [int(seed) for seed in seeds]
    observations, returns, outcomes, liability = [], [], [], []
    for seed in progress_over(seeds, desc="replaying plans", unit="seed", enabled=progress):
        row = [play_plan(env, seed, hold, gamma) for hold in range(max_hold + 1)]
        observations.append(row[0][0])
        returns.append([played[1] for played in row])
        outcomes.append([played[2] for played in row])
        liability.append([played[3] for played in row])
    return PlanOutcomes(seeds, np.asarray(observations, np.float32), np.asarray(returns, np.float32), outcomes,
                        liability)


def start_targets(outcomes: PlanOutcomes, kind: str = "arrivals", tie: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """(plan distribution, value) per seed for the supervised start of ``kind`` (START_TARGETS).

    arrivals: where some plan arrives, uniform over the arriving plans (the probe's chooser; any
    arrival is what the run's reward pays most for, up to a few tenths from its per-step terms);
    where none does, uniform over the plans with the best return under the run's reward. That is
    the only place the two rewards differ, so ROAD and the baseline start (nearly) alike: from the
    west arm some plan arrives on 95 % of the pool's seeds.
    returns: the Boltzmann distribution over each plan's return under the run's reward
    (returns / RETURN_TEMPERATURE); :func:`fit_plan_start` then regresses the logits on those
    returns, so the fitted choice weighs each plan's expected return given the first observation,
    crash penalties as the reward has them.
    The value is the target's expected return."""
    if kind not in START_TARGETS:
        raise ValueError(f"plan start targets must be one of {START_TARGETS}, got {kind!r}")
    if kind == "returns":
        scaled = outcomes.returns / RETURN_TEMPERATURE
        weights = np.exp(scaled - scaled.max(axis=1, keepdims=True))
        targets = (weights / weights.sum(axis=1, keepdims=True)).astype(np.float32)
        return targets, (targets * outcomes.returns).sum(axis=1)
    arrivals = outcomes.arrivals
    best = outcomes.returns >= outcomes.returns.max(axis=1, keepdims=True) - tie
    chosen = np.where(arrivals.any(axis=1, keepdims=True), arrivals, best).astype(np.float32)
    targets = chosen / chosen.sum(axis=1, keepdims=True)
    return targets, (targets * outcomes.returns).sum(axis=1)


def fit_plan_start(policy, observations: np.ndarray, targets: np.ndarray, values: np.ndarray, epochs: int = 60,
                   batch_size: int = 64, learning_rate: float = 1e-3, seed: int = 0,
                   returns: np.ndarray | None = None) -> dict:
    """Fit an SB3 actor-critic ``policy`` to ``targets`` (cross-entropy) and ``values`` (half the
    squared error), as the probe did: 60 epochs of Adam at 1e-3 in batches of 64.

    With ``returns`` (seeds x plans, under the run's reward: the returns start) the logits are
    regressed instead on returns / RETURN_TEMPERATURE, both centred (a softmax ignores a shift).
    Seeds that look alike at their first observation but end differently then average into the
    expected return of each plan, so the fitted choice is a Boltzmann choice over expected returns;
    cross-entropy on per-seed targets would learn how often each plan is a hindsight target instead.

    Returns, on all of the data after the fit, the policy loss (cross_entropy, or logit_mse with
    ``returns``), the value's mean squared error,
    and how often the greedy plan is one the target allows or, with ``returns``, the greedy plan's
    mean regret (the seed's best return minus the greedy plan's)."""
    import torch

    generator = torch.Generator().manual_seed(seed)
    x, target, value = (torch.as_tensor(a, dtype=torch.float32) for a in (observations, targets, values))
    scaled = None if returns is None else torch.as_tensor(returns / RETURN_TEMPERATURE, dtype=torch.float32)

    def losses(rows):
        logits = policy.get_distribution(x[rows]).distribution.logits
        if scaled is None:
            policy_loss = -(target[rows] * torch.log_softmax(logits, dim=1)).sum(1).mean()
        else:
            wanted = scaled[rows] - scaled[rows].mean(1, keepdim=True)
            policy_loss = ((logits - logits.mean(1, keepdim=True) - wanted) ** 2).mean()
        squared = torch.nn.functional.mse_loss(policy.predict_values(x[rows]).flatten(), value[rows])
        return policy_loss, squared, logits

    optimiser = torch.optim.Adam(policy.parameters(), lr=learning_rate)
    policy.set_training_mode(True)
    for _ in range(epochs):
        for batch in torch.randperm(len(x), generator=generator).split(batch_size):
            policy_loss, squared, _ = losses(batch)
            optimiser.zero_grad()
            (policy_loss + 0.5 * squared).backward()
            optimiser.step()
    policy.set_training_mode(False)
    with torch.no_grad():
        policy_loss, squared, logits = losses(torch.arange(len(x)))
    greedy = logits.argmax(1)
    record = {"epochs": epochs, "cross_entropy" if scaled is None else "logit_mse": float(policy_loss),
              "value_mse": float(squared)}
    if scaled is None:  # (a Boltzmann target allows every plan)
        record["greedy_plan_allowed"] = float((target[torch.arange(len(x)), greedy] > 0).float().mean())
    else:
        best = np.asarray(returns).max(axis=1)
        record["greedy_regret"] = float(np.mean(best - np.asarray(returns)[np.arange(len(x)), greedy.numpy()]))
    return record
