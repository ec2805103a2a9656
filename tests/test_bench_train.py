"""road bench train's bookkeeping: a run's wall time split into rollout and update."""

import pytest

from road.bench_train import Run
from road_policy_node.per_simulator_ppo import InProcessSimulators, PerSimulatorPPO
from test_per_simulator_ppo import Countdown  # a gym env whose observations name env, episode and step


def test_a_runs_time_per_step_splits_into_rollout_and_update_of_its_timed_rounds_only():
    class Config:
        n_steps = 64

    env = InProcessSimulators([lambda: Countdown(0)])
    model = PerSimulatorPPO("MlpPolicy", env, n_steps=64, batch_size=32, n_epochs=2, seed=0, device="cpu", verbose=0)
    run = Run("limit", model, Config)
    assert (run.seconds, run.steps, run.update_seconds) == (0.0, 0, 0.0)  # the first learn is not timed
    run.round()
    run.round()
    rollout_ms, update_ms = run.ms_per_step
    assert run.steps == 128
    assert rollout_ms > 0 and update_ms > 0
    assert rollout_ms + update_ms == pytest.approx(1000 * run.seconds / run.steps)
    assert run.update_seconds < run.seconds
