"""Every faster simulation core plays the stock core's episodes: a sample on every test run
(``road bench equivalence --episodes 1000 --core all`` checks 1000 per scenario)."""

from __future__ import annotations

import pytest

from road_sim_node import equivalence


@pytest.mark.parametrize("core", equivalence.FASTER_CORES)
@pytest.mark.parametrize("scenario", ("intersection", "roundabout"))
def test_sample_episodes_are_equivalent(scenario, core, stock_episodes):
    comparisons = [equivalence.compare_seed(scenario, seed, core=core, stock=trace)
                   for seed, trace in stock_episodes(scenario)]
    failing = [(c.seed, c.stock, c.other, c.max_position_diff_m) for c in comparisons if not c.equivalent]
    assert not failing, f"{scenario}: episodes that differ between the stock and the {core} core: {failing}"
    assert max(c.max_observation_diff for c in comparisons) <= equivalence.POSITION_TOLERANCE_M
    assert len({c.stock[0] for c in comparisons}) >= 2  # the sample covers more than one outcome


@pytest.mark.parametrize("observe_intentions", (False, True))
@pytest.mark.parametrize("scenario", ("intersection", "roundabout"))
def test_destination_directions_are_observed_as_stock_observes_them(scenario, observe_intentions, monkeypatch):
    """cos_d/sin_d (the ego's own route; with observe_intentions the others' turn signals) are computed
    by the faster cores themselves, not by falling back to pandas, and equal stock's bit for bit."""
    import numpy as np

    from road_sim_node import envs
    from road_sim_node.fast_core.observation import FastKinematicObservation
    from road_sim_node.session import SimConfig, SimSession

    observation = {**envs.KINEMATICS_OBSERVATION, "features": [*envs.KINEMATICS_OBSERVATION["features"], "cos_d", "sin_d"],
                   "observe_intentions": observe_intentions}
    monkeypatch.setattr(envs, "KINEMATICS_OBSERVATION", observation)
    fallbacks = []
    original = FastKinematicObservation.__mro__[1].observe
    monkeypatch.setattr(FastKinematicObservation.__mro__[1], "observe",
                        lambda self: fallbacks.append(type(self).__name__) or original(self))
    tables = {}
    for core in ("stock", *equivalence.FASTER_CORES):
        session = SimSession(SimConfig(scenario=scenario, core=core, seed=3, frame_every=0))
        tables[core] = []
        for episode in range(2):
            result = session.reset(episode, frame=False)
            tables[core].append(np.asarray(result.observation["observation"]))
            for step in range(6):
                result = session.step(2 if step % 3 else 1, frame=False)
                tables[core].append(np.asarray(result.observation["observation"]))
                if result.observation["terminated"] or result.observation["truncated"]:
                    break
    others = np.concatenate([table[1:, -2:] for table in tables["stock"]])
    assert (np.abs(others).sum() > 0) == observe_intentions  # the others' rows hold directions only when observed
    assert all(np.abs(table[0, -2:]).sum() > 0.99 for table in tables["stock"])  # the ego always knows its route
    for core in equivalence.FASTER_CORES:
        assert len(tables[core]) == len(tables["stock"])
        assert all(np.array_equal(a, b) for a, b in zip(tables[core], tables["stock"])), core
    assert set(fallbacks) == {"KinematicObservation"}  # only the stock core ran the pandas path
