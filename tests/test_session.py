"""The ROS-free simulation session: episodes, collision events with the right partner, BEV frames."""

import numpy as np
import pytest
from highway_env import utils

from msgs_json import codec
from kg import facts
from road_sim_node import bev
from road_sim_node.bev import EGO
from road_sim_node.frame_style import LABEL_PRESERVING_QUARTER_TURNS
from road_sim_node.session import EpisodeOver, SimConfig, SimSession


def drive_until_collision(session, action_name, max_episodes=40):
    """Drive episodes with one constant action until the ego crashes; return (collision, session)."""
    for episode in range(max_episodes):
        result = session.reset(episode)
        action = result.observation["action_names"].index(action_name)
        while not session.done:
            result = session.step(action)
            if result.collision is not None:
                return result.collision, result
    raise AssertionError(f"no collision in {max_episodes} episodes of {action_name}")


def polygon(party):
    x, y = party["position"]
    c, s = np.cos(party["heading_rad"]), np.sin(party["heading_rad"])
    half_l, half_w = party["length_m"] / 2, party["width_m"] / 2
    corners = np.array([[-half_l, -half_w], [-half_l, half_w], [half_l, half_w], [half_l, -half_w], [-half_l, -half_w]])
    return corners @ np.array([[c, s], [-s, c]]) + np.array([x, y])


@pytest.mark.parametrize("scenario", ["intersection", "roundabout"])
def test_collision_event_identifies_the_partner(scenario):
    session = SimSession(SimConfig(scenario=scenario, seed=11, density=1.5))
    collision, result = drive_until_collision(session, "FASTER")
    codec.validate({"schema": "road/collision", "version": 1, **collision}, "road/collision")
    ego, other = collision["ego"], collision["other"]
    assert ego["kind"] == "ego" and ego["id"] == 0 and other["id"] > 0
    # At the impact frame the two bodies touch (or are within highway-env's one-frame look-ahead).
    touching, will_touch, _ = utils.are_polygons_intersecting(
        polygon(ego), polygon(other), np.array(ego["velocity"]) / 15, np.array(other["velocity"]) / 15)
    assert touching or will_touch
    # The partner is the crashed vehicle of the simulation with that id, and no other vehicle is closer.
    records = session.env.observer.records
    by_id = {records[v].vehicle_id: v for v in session.env.road.vehicles if v in records}
    assert by_id[other["id"]].crashed
    assert result.observation["collision_id"] == collision["collision_id"]
    assert result.observation["outcome"] == "crash" and result.episode_end["outcome"] == "crash"
    assert len(ego["track"]) > 1 and ego["track"][-1][:2] == pytest.approx(ego["position"])


def test_parties_carry_route_and_priority_facts():
    session = SimSession(SimConfig(scenario="intersection", seed=5, ego_origin="west", ego_turn="left"))
    result = session.reset(0)
    assert session.ego_start == {"origin": "west", "destination": "north", "turn": "left"}
    assert result.observation["reward_terms"]["road_width_m"] == pytest.approx(4.0)
    party = session.env.observer.party(session.env.vehicle, "ego")
    assert party["region"] == "approach" and party["lane_priority"] == 3  # west-east is the major road
    assert party["lane_index"][:2] == ["o1", "ir1"] and party["distance_to_conflict_zone_m"] > 0


def test_bev_frame_is_small_rgb8_with_the_ego_in_green_at_the_centre():
    session = SimSession(SimConfig(scenario="roundabout", seed=2))
    frame = session.reset(0).bev
    assert frame.shape == (256, 256, 3) and frame.dtype == np.uint8 and frame.nbytes <= 512 * 1024
    centre = frame[120:136, 120:136].reshape(-1, 3)
    assert (centre == np.array(EGO, np.uint8)).all(axis=1).sum() >= 10
    assert (session.render() == frame).all(), "rendering is deterministic"


def test_reversing_lamps_light_exactly_when_the_rules_read_reversing():
    assert (bev.REVERSING_MPS, bev.REVERSING_WINDOW_S, bev.REVERSING_MIN_M) == (
        facts.REVERSING_MPS, facts.REVERSING_WINDOW_S, facts.REVERSING_MIN_M)
    session = SimSession(SimConfig(scenario="intersection", seed=2))
    session.reset(0)
    renderer = session.renderer
    centre = np.array(session.env.vehicle.position)
    lamp = np.array(bev.REVERSING_LAMP, np.uint8)

    def lamp_pixels(speed, step_m=-0.05):
        # One vehicle heading east (+x), ending 8 m ahead of the view centre at ``speed``, having
        # moved ``step_m`` per frame along its heading over the last 20 frames (1.33 s).
        track = [(centre[0] + 8.0 - step_m * k, centre[1], 0.0, speed) for k in range(20)][::-1]
        frame = renderer.render(centre, [(track, 5.0, 2.0, False)])
        return np.argwhere((frame == lamp).all(axis=2))

    assert len(lamp_pixels(0.0)) == 0 and len(lamp_pixels(facts.REVERSING_MPS + 0.01)) == 0
    # Braked to a stop: the speed dips below zero in the last frame after moving forward: no lamps.
    assert len(lamp_pixels(facts.REVERSING_MPS - 0.01, step_m=0.3)) == 0
    # Backwards 0.05 m per frame: 0.75 m over the last second, past REVERSING_MIN_M.
    lit = lamp_pixels(facts.REVERSING_MPS - 0.01)
    assert len(lit) >= 8
    # The lamps are at the rear (west end) of the box: x from 5.5 to 6.5 m ahead of the centre.
    ppm = renderer.canvas.pixels_per_m
    assert (lit[:, 1] < 128 + 7.0 * ppm).all() and (lit[:, 1] > 128 + 5.0 * ppm).all()


@pytest.mark.parametrize("scenario", ["intersection", "roundabout"])
def test_the_collision_frame_shows_the_impact_instant(scenario):
    session = SimSession(SimConfig(scenario=scenario, seed=11, density=1.5))
    collision, result = drive_until_collision(session, "FASTER")
    scene = session.env.observer.impact_scene
    assert [entry[0][-1][:2] for entry in scene if entry[3]] == [pytest.approx(collision["ego"]["position"])]
    partner = [entry for entry in scene if entry[0][-1][:2] == pytest.approx(collision["other"]["position"])]
    assert len(partner) == 1 and partner[0][0][-1][3] == pytest.approx(collision["other"]["speed_mps"])
    assert (result.bev == session.render(at_impact=True)).all()
    # highway-env simulates the rest of the policy step after the impact (here the impact is mid-step),
    # moving and braking the parties: the frame of "now" differs from the collision frame.
    assert session.env.observer.impact.time_s < session.env.observer.time_s
    assert not (result.bev == session.render()).all()


def test_lock_step_refuses_invalid_actions_and_steps_after_the_end():
    session = SimSession(SimConfig(scenario="intersection", seed=1))
    session.reset(0)
    with pytest.raises(ValueError, match=r"not in \[0, 3\)"):
        session.step(7)
    while not session.done:
        session.step(1)
    with pytest.raises(EpisodeOver):
        session.step(1)


def test_config_errors_name_the_parameter():
    with pytest.raises(ValueError, match="scenario='highway'"):
        SimSession(SimConfig(scenario="highway"))
    with pytest.raises(ValueError, match="image_size=1024"):
        SimSession(SimConfig(image_size=1024))


@pytest.mark.parametrize("core", ["stock", "fast"])
@pytest.mark.parametrize("origin", ["south", "east"])
def test_a_lead_is_a_crawling_right_turner_from_the_egos_arm_inside_the_junction(origin, core):
    from road_sim_node import geometry

    arm = geometry.INTERSECTION_ARMS.index(origin)
    right_exit = geometry.intersection_destination_node(origin, "right")

    def start(turn, lead):
        session = SimSession(SimConfig(scenario="intersection", seed=5, ego_origin=origin, ego_turn=turn,
                                       ego_lead=lead, core=core))
        session.reset(0)
        return session

    for turn in ("straight", "left"):
        session = start(turn, True)
        ego, vehicles = session.env.vehicle, session.env.road.vehicles
        assert ego in vehicles
        leads = [v for v in vehicles if v.lane_index == (f"ir{arm}", f"il{right_exit[1:]}", 0)]
        assert len(leads) == 1, [v.lane_index for v in vehicles]
        lead = leads[0]
        assert lead.route[-1][1] == right_exit and 0.5 <= lead.speed <= 1.0
        assert all(v is lead or v is ego or np.linalg.norm(v.position - lead.position) >= 12 for v in vehicles)
    # An ego turning right would share the leader's path: it gets none, the episode is as without.
    with_lead, without = start("right", True).env.road.vehicles, start("right", False).env.road.vehicles
    assert [tuple(v.position) for v in with_lead] == [tuple(v.position) for v in without]


def test_a_lead_is_refused_outside_the_intersection():
    with pytest.raises(ValueError, match="ego_lead=True is invalid: expected false outside the intersection"):
        SimSession(SimConfig(scenario="roundabout", ego_lead=True))


def test_same_seed_same_episode():
    def run():
        session = SimSession(SimConfig(scenario="intersection", seed=9))
        session.reset(3)
        positions = []
        while not session.done:
            session.step(2)
            positions.append(session.env.vehicle.position.copy())
        return np.array(positions)

    assert np.array_equal(run(), run())


def test_a_lane_change_in_progress_is_reported_with_the_lane_being_left():
    from road_sim_node import staging

    collision = staging.ring_lane_change_into_occupied_lane()
    ego = collision["ego"]
    assert ego["lane_changing"] and collision["other"]["lane_changing"] is False
    assert ego["lane_change_from_lane_index"][:2] == ego["lane_index"][:2]
    assert collision["impact"]["type"] == "sideswipe" and collision["impact"]["striker"] == "ego"


def test_intersection_traffic_tuning_does_not_leak_into_other_scenarios():
    from highway_env.vehicle.behavior import IDMVehicle

    from road_sim_node.envs import IntersectionTraffic

    stock_distance = IDMVehicle.DISTANCE_WANTED
    session = SimSession(SimConfig(scenario="intersection", seed=1))
    session.reset(0)
    assert IntersectionTraffic.DISTANCE_WANTED == 7  # highway-env's intersection tuning, on its own class
    assert IDMVehicle.DISTANCE_WANTED == stock_distance != 7


@pytest.mark.parametrize("scenario", ["intersection", "roundabout"])
def test_label_preserving_turns_map_the_drawn_map_onto_itself(scenario):
    """The judge's rotation augmentation is only sound if a turned frame is a frame of the same map:
    the listed quarter turns must reproduce the canvas about the junction centre (up to 1% of pixels
    differ: rounding by one pixel and the phase of dashed lines), and the turns left out must not (at the intersection a quarter turn moves the give-way
    lines of the minor road onto the priority road)."""
    session = SimSession(SimConfig(scenario=scenario, seed=1))
    session.reset(0, seed=1)
    canvas = session._renderer.canvas
    x, y = (int(v) for v in canvas.to_pixels(np.zeros(2)))
    half = 200
    square = canvas.image[y - half:y + half, x - half:x + half].astype(int)

    def mismatch(turns: int) -> float:
        turned = np.rot90(square, turns, axes=(0, 1))
        return min(float((np.abs(np.roll(turned, (dy, dx), (0, 1)) - square).sum(-1) > 60).mean())
                   for dy in (-1, 0, 1) for dx in (-1, 0, 1))

    for turns in LABEL_PRESERVING_QUARTER_TURNS[scenario]:
        assert mismatch(turns) < 0.01, f"{scenario}: {turns} quarter turns change the map"
    if scenario == "intersection":
        give_way = mismatch(1)
        assert give_way > mismatch(2), "a quarter turn must move the give-way lines"


def test_contact_parts_follow_the_bodies_overlap():
    from road_sim_node import geometry

    # Two 5 x 2 m bodies heading east (+x): the follower's front 0.4 m into the leader's rear.
    follower = geometry.box_corners(0.0, 0.0, 0.0, 5.0, 2.0)
    leader = geometry.box_corners(4.6, 0.0, 0.0, 5.0, 2.0)
    overlap = geometry.convex_overlap(follower, leader)
    assert len(overlap) >= 3
    contact = geometry.polygon_centroid(overlap)
    assert contact == pytest.approx([2.3, 0.0], abs=1e-6)
    assert geometry.body_part((0.0, 0.0), 0.0, 5.0, 2.0, contact) == "front"
    assert geometry.body_part((4.6, 0.0), 0.0, 5.0, 2.0, contact) == "rear"
    # A point on the middle of the right door (highway-env's y axis points south: +y is the right).
    assert geometry.body_part((0.0, 0.0), 0.0, 5.0, 2.0, (0.5, 0.9)) == "right"
    assert len(geometry.convex_overlap(follower, geometry.box_corners(10.0, 0.0, 0.0, 5.0, 2.0))) == 0


def test_collision_parties_carry_their_lanes_stream_and_join_time():
    from road_sim_node import staging

    payload = staging.entrant_cuts_in_ahead_of_circulating()
    ego, other = payload["ego"], payload["other"]
    # The ego came off the south entry onto the ring less than a second before the impact.
    assert [entry["stream"] for entry in ego["lane_history"]][-2:] == ["in:south", "ring:1"]
    assert ego["stream"] == "ring:1" and payload["time_s"] - ego["joined_stream_s"] < 1.0
    # The circulating car has been in its ring lane since it was first seen: no join time.
    assert other["stream"] == "ring:1" and other["joined_stream_s"] is None
    assert payload["layout"]["ring"]["lane_radii_m"] == [20.0, 24.0]
    assert payload["impact"]["other_part"] == "front" and payload["track_frame_s"] == pytest.approx(1 / 15)


def test_leaving_the_route_ends_the_episode_once_with_the_early_termination_penalty():
    from road_policy_node.reward import RewardConfig, reward_terms

    session = SimSession(SimConfig(scenario="roundabout", core="fast"))
    session.reset(0)
    ego, network = session.env.vehicle, session.env.road.network
    # The west entry is on no route of an ego coming from the south: put the ego there, as if it
    # had left its route, and let it drive on.
    lane = network.get_lane(("wer", "wes", 0))
    ego.position, ego.heading = lane.position(20.0, 0.0), lane.heading_at(20.0)
    ego.lane_index = ego.target_lane_index = ("wer", "wes", 0)
    ego.lane = lane
    result = session.step(session.action_names.index("IDLE"))
    assert result.observation["outcome"] == "off_route" and result.observation["terminated"]
    assert result.episode_end["outcome"] == "off_route"
    terms = reward_terms(result.observation["reward_terms"], "off_route", None, RewardConfig())
    assert terms["early_termination"] == -20.0
    with pytest.raises(EpisodeOver):
        session.step(0)


@pytest.mark.parametrize("scenario", ["roundabout", "intersection"])
def test_following_the_route_through_merges_is_never_off_route(scenario):
    # highway-env's lane_index is the closest lane: at a merge it names the ring segment before the
    # merge point. Random drivers follow their route (the controller does); none may end off-route.
    session = SimSession(SimConfig(scenario=scenario, core="fast"))
    rng = np.random.default_rng(0)
    outcomes = []
    for episode in range(25):
        result = session.reset(episode)
        while result.episode_end is None:
            result = session.step(int(rng.integers(0, session.action_count)))
            # (An arriving ego may be past the route's last lane on its final step: arrival wins.)
            assert not result.observation["reward_terms"]["off_route"] or result.observation["outcome"] is not None
        outcomes.append(result.episode_end["outcome"])
    assert "off_route" not in outcomes and "arrival" in outcomes


def test_a_seed_pool_draws_every_episode_from_its_scenarios():
    session = SimSession(SimConfig(scenario="roundabout", core="fast", seed_pool=3, seed_pool_start=5))
    seeds = {session.reset(episode).observation["seed"] for episode in range(12)}
    assert seeds == {5, 6, 7}
    assert SimSession(SimConfig(scenario="roundabout", core="fast")).reset(0).observation["seed"] > 2005
    with pytest.raises(ValueError, match="seed_pool"):
        SimSession(SimConfig(seed_pool=-1))


@pytest.mark.parametrize("duration, expected_steps", [(0.0, 13), (20.0, 20)])
def test_duration_sets_when_an_ego_that_waits_times_out(duration, expected_steps):
    # An ego that stops before the junction and waits: it times out after the episode's length
    # (the intersection decides once a second; 0 keeps highway-env's 13 s).
    session = SimSession(SimConfig(scenario="intersection", core="fast", duration=duration))
    result = session.reset(0, seed=300)
    slower = result.observation["action_names"].index("SLOWER")
    while result.episode_end is None:
        result = session.step(slower)
    assert result.episode_end["outcome"] == "timeout"
    assert result.episode_end["steps"] == expected_steps
    with pytest.raises(ValueError, match="duration=1.0"):
        SimConfig(duration=1.0).validate()


@pytest.mark.parametrize("core", ["stock", "vector"])
def test_a_random_ego_origin_is_drawn_per_episode_and_the_collision_names_it(core):
    from road_sim_node import geometry

    session = SimSession(SimConfig(scenario="intersection", seed=5, ego_origin="random", core=core, frame_every=0))
    origins = []
    for episode in range(16):
        session.reset(episode, frame=False)
        ego = session.env.vehicle
        origins.append(geometry.arm("intersection", ego.lane_index[0]))
        # Routed from where it stands: the first lane of its route starts on its own arm.
        assert geometry.arm("intersection", ego.route[0][0]) == origins[-1]
    assert set(origins) == set(geometry.INTERSECTION_ARMS), origins  # 16 draws cover the four arms
    again = SimSession(SimConfig(scenario="intersection", seed=5, ego_origin="random", core=core, frame_every=0))
    assert [geometry.arm("intersection", again.reset(e, frame=False) and again.env.vehicle.lane_index[0])
            for e in range(16)] == origins  # the same seeds draw the same arms
    with pytest.raises(ValueError, match="ego_origin='up'"):
        SimSession(SimConfig(scenario="intersection", ego_origin="up"))


def test_turn_signals_add_two_columns_and_leave_the_traffic_as_it_was():
    """The same seeds and actions play the same episodes with and without turn signals (the
    behaviour probe runs policies of either kind on the same seeds); only the table widens, and the
    other vehicles' destination directions are no longer zero."""
    import numpy as np

    plain = SimSession(SimConfig(scenario="intersection", core="vector", frame_every=0))
    signals = SimSession(SimConfig(scenario="intersection", core="vector", frame_every=0, turn_signals=True))
    others_signal = False
    for seed in (5, 6, 7):
        a, b = plain.reset(0, seed, frame=False), signals.reset(0, seed, frame=False)
        assert b.observation["features"] == [*a.observation["features"], "cos_d", "sin_d"]
        while True:
            table_a, table_b = np.asarray(a.observation["observation"]), np.asarray(b.observation["observation"])
            assert np.array_equal(table_b[:, :table_a.shape[1]], table_a)
            others_signal |= bool(np.any(table_b[1:, -2:] != 0))
            if a.episode_end is not None or b.episode_end is not None:
                break
            a, b = plain.step(2, frame=False), signals.step(2, frame=False)
        assert a.episode_end["outcome"] == b.episode_end["outcome"] and a.episode_end["steps"] == b.episode_end["steps"]
    assert others_signal
    with pytest.raises(ValueError, match="turn_signals='yes'"):
        SimConfig(turn_signals="yes").validate()


def test_the_map_is_drawn_at_the_first_reset_not_on_the_first_impact_frame():
    """In training the first frame drawn is a collision's; drawing the map then added about 20 ms to
    its verdict."""
    session = SimSession(SimConfig(scenario="roundabout", seed=3, core="vector", frame_every=0))
    assert session.reset(0, frame=False).bev is None
    assert session._renderer is not None
    canvas = session.renderer.canvas
    session.reset(1, frame=False)
    assert session.renderer.canvas is canvas  # drawn once per session, not per episode


def _records_of_one_episode(scenario: str, core: str, book_every_frame: bool):
    """Every vehicle's record at the end of one episode, and how many frames were left to book."""
    session = SimSession(SimConfig(scenario=scenario, core=core, seed=21, frame_every=0, density=1.5))
    session.reset(0, frame=False)
    observer = session.env.observer  # a reset makes a new one
    if book_every_frame:
        road = session.env.road
        road.frame_callback = lambda: (observer.on_frame(), observer.records)
    faster = session.action_names.index("FASTER")
    unbooked = 0
    while not session.done:
        session.step(faster, frame=False)
        unbooked = max(unbooked, len(observer._unbooked))
    return [(r.vehicle_id, r.origin, r.destination, list(r.track), r.entered_conflict_zone_s, r.lane_index,
             r.lane_change_from, r.lane_change_at_s, list(r.lane_history), r.first_seen_s)
            for r in observer.records.values()], unbooked, session.env.vehicle.crashed


@pytest.mark.parametrize("scenario", ["intersection", "roundabout"])
@pytest.mark.parametrize("core", ["stock", "vector"])
def test_records_booked_when_read_are_the_records_booked_every_frame(scenario, core):
    """The observer books its frames into the records only when someone reads them (an impact, a
    drawn frame): read at the end, the records equal those read after every frame."""
    late, unbooked, _ = _records_of_one_episode(scenario, core, book_every_frame=False)
    eager, unbooked_eager, _ = _records_of_one_episode(scenario, core, book_every_frame=True)
    assert late == eager and len(late) >= 3
    assert unbooked_eager == 0 and unbooked >= 15  # no one read them in this run until the end
