"""The fast simulation core against stock highway-env: hot paths on random inputs, then episodes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from highway_env import utils
from highway_env.road.road import Road, RoadNetwork
from highway_env.vehicle.behavior import IDMVehicle

from msgs_json.vocabulary import SCENARIOS
from core_helpers import pile_up
from road_sim_node import equivalence
from road_sim_node.envs import ENV_CLASSES as STOCK_ENVS
from road_sim_node.fast_core import ENV_CLASSES as FAST_ENVS
from road_sim_node.fast_core.road import (
    CONFLICT_TIMES,
    _bodies_clearly_apart,
    predict_constant_speed,
    rotated_rectangles_clearly_disjoint,
)


def _stock_network(scenario: str) -> RoadNetwork:
    env = STOCK_ENVS[scenario]()
    env.reset(seed=1)
    return env.road.network


def _fast_network(scenario: str):
    env = FAST_ENVS[scenario]()
    env.reset(seed=1)
    return env.road.network


def _lane_points(network: RoadNetwork, rng: np.random.Generator, count: int) -> np.ndarray:
    """Random points around the lanes: lane-local samples (junction ends included) and a box."""
    lanes = network.lanes_list()
    points = []
    for _ in range(count):
        lane = lanes[rng.integers(len(lanes))]
        kind = rng.integers(4)
        if kind == 0:  # exactly on a lane end, where lanes meet and distances tie
            s = float(rng.choice([0.0, lane.length]))
            points.append(lane.position(s, 0.0))
        elif kind == 1:
            points.append(lane.position(float(rng.uniform(-10, lane.length + 10)), float(rng.uniform(-6, 6))))
        else:
            points.append(rng.uniform(-120, 120, 2))
    return np.array(points, dtype=float)


# --- numeric premises ------------------------------------------------------------------------
def test_numpy_scalar_and_vector_math_agree_as_the_fast_core_assumes():
    """The premises of bit-identity (see fast_core/lanes.py). If one fails on another machine,
    the cores differ by ulps there: still equivalent within 1e-6 m, no longer bit for bit."""
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.uniform(-10, 10, 4000), rng.normal(0, 100, 4000)])
    scalars = x.tolist()
    assert all(math.sin(v) == float(np.sin(v)) for v in scalars)
    assert all(math.cos(v) == float(np.cos(v)) for v in scalars)
    assert np.array_equal(np.sin(x), [np.sin(v) for v in scalars])
    assert np.array_equal(np.cos(x), [np.cos(v) for v in scalars])
    assert np.array_equal(np.arctan(x), [np.arctan(v) for v in scalars])
    assert all(v * v == float(np.power(v, 2)) for v in scalars)
    assert all(((v + math.pi) % (2 * math.pi)) - math.pi == float(utils.wrap_to_pi(np.float64(v))) for v in scalars)
    vectors = rng.normal(0, 50, (4000, 2))
    assert all(math.sqrt(v.dot(v)) == float(np.linalg.norm(v)) for v in vectors)


def test_numpy_uses_the_c_librarys_math_and_a_plain_dot_product_on_every_cpu():
    """What road_runtime.numerics pins (tests/conftest.py, the `road` command): without it an
    AVX-512 CPU gives numpy's own tan/arctan/arcsin/arctan2/power and an FMA dot product, and stock
    highway-env drifts from the cores (and from itself on another machine) by millimetres."""
    rng = np.random.default_rng(2)
    x = np.concatenate([rng.uniform(-1, 1, 3000), rng.uniform(-10, 10, 3000)])
    for v in x.tolist():
        clipped = max(-1.0, min(1.0, v))
        assert float(np.tan(v)) == math.tan(v) and float(np.arctan(v)) == math.atan(v), v
        assert float(np.arcsin(clipped)) == math.asin(clipped) and float(np.arctan2(v, 0.7)) == math.atan2(v, 0.7), v
        assert float(np.power(abs(v), 4.0)) == abs(v) ** 4.0, v
    a, b = rng.normal(0, 50, (3000, 2)), rng.normal(0, 1, (3000, 2))
    assert all(float(np.dot(p, q)) == float(p[0]) * float(q[0]) + float(p[1]) * float(q[1]) for p, q in zip(a, b))


# --- lanes and the closest-lane search -------------------------------------------------------
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_fast_lanes_are_bit_identical_to_stock(scenario):
    stock, fast = _stock_network(scenario), _fast_network(scenario)
    rng = np.random.default_rng(1)
    points = _lane_points(stock, rng, 400)
    for stock_lane, fast_lane in zip(stock.lanes_list(), fast.lanes_list()):
        assert type(fast_lane) is not type(stock_lane) and isinstance(fast_lane, type(stock_lane))
        for point in points:
            assert fast_lane.local_coordinates(point) == stock_lane.local_coordinates(point)
            heading = float(rng.uniform(-4, 4))
            assert fast_lane.distance_with_heading(point, heading) == stock_lane.distance_with_heading(point, heading)
            assert fast_lane.on_lane(point) == stock_lane.on_lane(point)
            assert fast_lane.after_end(point) == stock_lane.after_end(point)
        for s in rng.uniform(-10, stock_lane.length + 10, 50):
            lateral = float(rng.uniform(-5, 5))
            assert np.array_equal(fast_lane.position(s, lateral), stock_lane.position(s, lateral))
            assert fast_lane.heading_at(s) == stock_lane.heading_at(s)


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_closest_lane_index_matches_stock_on_random_points(scenario):
    stock, fast = _stock_network(scenario), _fast_network(scenario)
    rng = np.random.default_rng(2)
    points = _lane_points(stock, rng, 3000)
    headings = rng.uniform(-4, 4, len(points))
    # Headings along the lane at lane ends make the closest-lane ties real.
    for k in range(0, len(points), 3):
        lane = stock.get_lane(stock.get_closest_lane_index(points[k], None))
        headings[k] = lane.heading_at(lane.local_coordinates(points[k])[0])
    expected = [stock.get_closest_lane_index(p, h) for p, h in zip(points, headings)]
    assert [fast.get_closest_lane_index(p, h) for p, h in zip(points, headings)] == expected
    assert fast.closest_lane_indexes(points, headings) == expected
    assert [fast.get_closest_lane_index(p) for p in points[:300]] == [stock.get_closest_lane_index(p) for p in points[:300]]


# --- collisions and conflicts ----------------------------------------------------------------
def _random_vehicle_pairs(count: int, seed: int):
    rng = np.random.default_rng(seed)
    network = RoadNetwork.straight_road_network(lanes=2)
    road = Road(network=network)
    for _ in range(count):
        a = IDMVehicle(road, rng.uniform(0, 10, 2), heading=float(rng.uniform(-4, 4)), speed=float(rng.uniform(0, 15)))
        b = IDMVehicle(road, a.position + rng.uniform(-7, 7, 2), heading=float(rng.uniform(-4, 4)),
                       speed=float(rng.uniform(0, 15)))
        yield a, b


def test_collision_prefilter_never_skips_a_stock_contact():
    dt = 1 / 15
    skipped = contacts = 0
    for a, b in _random_vehicle_pairs(4000, seed=3):
        intersecting, will_intersect, _ = a._is_colliding(b, dt)
        if _bodies_clearly_apart(a, b, dt):
            skipped += 1
            assert not intersecting and not will_intersect
        contacts += intersecting or will_intersect
    assert skipped > 1000 and contacts > 100  # the sample exercises both sides


def test_conflict_prefilter_never_skips_a_stock_overlap():
    rng = np.random.default_rng(4)
    skipped = overlaps = 0
    for _ in range(4000):
        center_1, center_2 = rng.uniform(0, 5, 2), rng.uniform(0, 5, 2)
        rect_1 = (center_1, 7.5, 1.8, float(rng.uniform(-4, 4)))
        rect_2 = (center_2, 7.5, 1.8, float(rng.uniform(-4, 4)))
        stock = utils.rotated_rectangles_intersect(rect_1, rect_2)
        if rotated_rectangles_clearly_disjoint(rect_1, rect_2):
            skipped += 1
            assert not stock
        overlaps += stock
    assert skipped > 200 and overlaps > 200


def test_collision_pass_matches_stock_side_effects():
    """A whole frame's pairwise pass: same crashed flags and impacts as stock's loop."""
    fast_env = FAST_ENVS["intersection"]()
    fast_env.reset(seed=5)
    rng = np.random.default_rng(5)
    dt = 1 / 15
    for trial in range(30):
        road = fast_env.road
        stock_vehicles = pile_up(road, rng, dt)
        road._handle_collisions(dt)
        for stock_v, fast_v in zip(stock_vehicles, road.vehicles):
            assert stock_v.crashed == fast_v.crashed
            assert (stock_v.impact is None) == (fast_v.impact is None)
            if stock_v.impact is not None:
                assert np.array_equal(stock_v.impact, fast_v.impact)


# --- per-state queries on lock-stepped episodes ----------------------------------------------
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_neighbours_predictions_and_observations_match_stock(scenario):
    stock_env, fast_env = STOCK_ENVS[scenario](), FAST_ENVS[scenario]()
    checked = 0
    for seed in (11, 12, 13, 14):
        stock_env.reset(seed=seed)
        fast_env.reset(seed=seed)
        actions = equivalence.action_sequence(seed, 8, stock_env.action_space.n)
        for action in actions:
            stock_obs, *_, stock_trunc, _ = stock_env.step(action)
            fast_obs, *_, fast_trunc, _ = fast_env.step(action)
            assert np.array_equal(stock_obs, fast_obs)
            stock_vs, fast_vs = stock_env.road.vehicles, fast_env.road.vehicles
            assert len(stock_vs) == len(fast_vs)
            position = {id(v): k for k, v in enumerate(stock_vs)}
            fast_position = {id(v): k for k, v in enumerate(fast_vs)}
            for stock_v, fast_v in zip(stock_vs, fast_vs):
                assert np.array_equal(stock_v.position, fast_v.position) and stock_v.lane_index == fast_v.lane_index
                for lane_index in {stock_v.lane_index, stock_v.target_lane_index}:
                    expected = stock_env.road.neighbour_vehicles(stock_v, lane_index)
                    got = fast_env.road.neighbour_vehicles(fast_v, lane_index)
                    assert [None if v is None else position[id(v)] for v in expected] == [
                        None if v is None else fast_position[id(v)] for v in got
                    ]
                    checked += 1
                try:
                    stock_positions, stock_headings = stock_v.predict_trajectory_constant_speed(CONFLICT_TIMES)
                except IndexError:  # stock keeps the ring lane id on the one-lane exit; so must we
                    with pytest.raises(IndexError):
                        predict_constant_speed(fast_v, CONFLICT_TIMES)
                    continue
                fast_positions, fast_headings = predict_constant_speed(fast_v, CONFLICT_TIMES)
                assert np.array_equal(np.array(stock_positions), fast_positions)
                assert np.array_equal(np.array(stock_headings, dtype=float), fast_headings)
            if stock_env.vehicle.crashed or stock_trunc:
                break
    assert checked > 60


# --- whole episodes: tests/test_core_equivalence.py --------------------------------------------
def test_fast_core_is_faster():
    stock = equivalence.speed("roundabout", "stock", steps=30)
    fast = equivalence.speed("roundabout", "fast", steps=30)
    assert fast > 1.5 * stock  # loose: machines are shared; `road bench sim` measures the real ratio


def test_session_runs_on_the_fast_core():
    from road_sim_node.session import SimConfig, SimSession

    stock, fast = SimSession(SimConfig(core="stock", seed=3)), SimSession(SimConfig(core="fast", seed=3))
    stock.reset(0)
    fast.reset(0)
    assert type(fast.env).__module__.startswith("road_sim_node.fast_core")
    while not stock.done:
        a, b = stock.step(1), fast.step(1)
        assert a.observation["reward_terms"] == b.observation["reward_terms"]
        assert np.array_equal(a.bev, b.bev)
        assert (a.collision is None) == (b.collision is None)
        if a.collision is not None:
            for key in ("ego", "other", "impact", "time_s"):
                assert a.collision[key] == b.collision[key]
    assert fast.done
