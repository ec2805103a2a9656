"""Test isolation for DDS: a ROS domain of our own per test run, discovery on localhost only.

Set before rclpy is imported anywhere, so every Context in this process (and every child process,
which inherits the environment) uses it.
"""

import os

# Domains 10-99: `road experiment` gives its trainers 150-229, so tests never join a running
# experiment's graph on the same machine.
os.environ["ROS_DOMAIN_ID"] = str(10 + os.getpid() % 90)
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

# Before numpy is imported: stock highway-env computes the same numbers on every x86-64 CPU, which
# the cores' bit-for-bit equivalence tests compare against (road_runtime/numerics.py says why).
from road_runtime.numerics import pin_portable_math  # noqa: E402

assert pin_portable_math(), "numpy was imported before tests/conftest.py: the portable math cannot be pinned"

import pytest  # noqa: E402


@pytest.fixture
def ros_context():
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    yield context
    rclpy.try_shutdown(context=context)


SAMPLE_SEEDS = 12
"""Episodes per scenario each faster core is checked on in every test run (road bench equivalence
checks 1000)."""


@pytest.fixture(scope="session")
def stock_episodes():
    """scenario -> [(seed, stock EpisodeTrace)] of the sample, played once per test run (the stock
    core is the slow part) and shared by every core's equivalence test."""
    from road_sim_node import equivalence

    cache = {}

    def episodes(scenario: str) -> list:
        if scenario not in cache:
            seeds = equivalence.episode_seeds(SAMPLE_SEEDS, base_seed=7)
            cache[scenario] = [(seed, equivalence.run_episode(scenario, "stock", seed)) for seed in seeds]
        return cache[scenario]

    return episodes
