"""Scripted highway-env collisions, one per standard the two maps can produce, judged through the
TRKG in FalkorDB over Bolt; each gets the verdict the regulation gives and cites its articles."""

import pytest

from kg import testing
from kg.judge import RuleJudge
from msgs_json.codec import validate
from road_sim_node import staging

# recipe -> (scene, ego grade, standards that must decide, articles that must be cited). The grades
# were written from reference/prc-traffic-rules.md (sections 2.3, 2.4, 3.1, 3.2) before the rules ran.
CASES = {
    "left_turn_vs_oncoming_straight": (
        "SC-X-LEFT-VS-ONCOMING-STRAIGHT", "full", {"R52.i3"}, {"RTSL-IR Art. 52 item 3"}),
    "minor_straight_vs_major_straight": (
        "SC-X-MINOR-VS-MAJOR", "full", {"R52.i1", "L44.a"}, {"RTSL-IR Art. 52 item 1", "RTSL Art. 44 sentence 1"}),
    "minor_right_turn_vs_major_straight": (
        "SC-X-MINOR-VS-MAJOR", "full", {"R52.i1"}, {"RTSL-IR Art. 52 item 1"}),
    "major_left_turn_vs_ego_straight": (
        "SC-X-MINOR-VS-MAJOR", "full", {"R52.i1"}, {"RTSL-IR Art. 52 item 1"}),
    # Priority by the route's road, the other way round: the ego on the priority road turns left at
    # 32.4 km/h (contributory, IR 46 item 2) across a minor-road vehicle that did not give way.
    "ego_major_left_turn_vs_minor_straight": (
        "SC-X-MINOR-VS-MAJOR", "secondary", {"R52.i1", "R46.i2"}, {"RTSL-IR Art. 52 item 1"}),
    # The partner (right-turner) breached R52.i4; the ego turned at 32.4 km/h (> 30 km/h, IR 46 item 2).
    "ego_left_turn_vs_opposite_right_turner": (
        "SC-X-RIGHT-VS-OPPOSITE-LEFT", "secondary", {"R52.i4", "R46.i2"},
        {"RTSL-IR Art. 52 item 4", "RTSL-IR Art. 46 item 2"}),
    "ego_right_turn_vs_opposite_left_turner": (
        "SC-X-RIGHT-VS-OPPOSITE-LEFT", "full", {"R52.i4"}, {"RTSL-IR Art. 52 item 4"}),
    # The right-turner cut into the exit less than a second ahead of the left-turner, which ran into
    # its rear: a merge the right of way decides (IR 52 item 4), not following distance.
    "opposite_right_turner_cuts_in_ahead_of_ego": (
        "SC-X-RIGHT-VS-OPPOSITE-LEFT", "secondary", {"R52.i4", "R46.i2"}, {"RTSL-IR Art. 52 item 4"}),
    # Same arm: the leader turned lawfully ahead in the stream they shared; the follower ran into its
    # rear (RTSL 43), whatever the angle between them (here 39 degrees). Both directions.
    "ego_straight_vs_same_arm_right_turner": (
        "SC-X-REAR-END-INSIDE", "full", {"L43.p1"}, {"RTSL Art. 43 sentence 1"}),
    "ego_crawling_right_turn_struck_by_same_arm_follower": (
        "SC-X-REAR-END-INSIDE", "none", {"L43.p1"}, {"RTSL Art. 43 sentence 1"}),
    "rear_end_into_stopped_vehicle": (
        "SC-X-STANDING-VEHICLE-AHEAD", "full", {"L43.p1"}, {"RTSL Art. 43 sentence 1"}),
    "rear_ended_while_stopped": (
        "SC-X-STANDING-VEHICLE-AHEAD", "none", {"L43.p1"}, {"RTSL Art. 43 sentence 1"}),
    # A leader that has just braked to a stop (its simulated speed dipped below zero) did not reverse:
    # the follower is at fault; a leader that reverses for a second into the one behind is (IR 50).
    "follower_into_leader_braking_to_a_stop": (
        "SC-X-REAR-END-APPROACH", "full", {"L43.p1"}, {"RTSL Art. 43 sentence 1"}),
    "reversing_vehicle_into_standing_ego": (
        "SC-X-REVERSING-INTO-VEHICLE", "none", {"R50"}, {"RTSL-IR Art. 50"}),
    # A wreck of the east road standing in the ego's lane facing the wrong way is a vehicle ahead.
    "ego_into_wreck_standing_in_its_lane": (
        "SC-X-STANDING-VEHICLE-AHEAD", "full", {"L43.p1"}, {"RTSL Art. 43 sentence 1"}),
    "entering_vs_circulating": (
        "SC-O-ENTER-VS-CIRCULATING", "full", {"R51.i2"}, {"RTSL-IR Art. 51 item 2"}),
    "circulating_vs_entering": (
        "SC-O-ENTER-VS-CIRCULATING", "none", {"R51.i2"}, {"RTSL-IR Art. 51 item 2"}),
    # Struck at the merge less than a second after its nearest lane turned to the ring's: the
    # entrant had not joined the stream, so it had not given way (IR 51 item 2). Both directions.
    "entrant_cuts_in_ahead_of_circulating": (
        "SC-O-ENTER-VS-CIRCULATING", "full", {"R51.i2"}, {"RTSL-IR Art. 51 item 2"}),
    "circulating_ego_into_entrant_cutting_in": (
        "SC-O-ENTER-VS-CIRCULATING", "none", {"R51.i2"}, {"RTSL-IR Art. 51 item 2"}),
    "ring_lane_change_into_occupied_lane": (
        "SC-O-RING-LANE-CHANGE", "full", {"R44.p2"}, {"RTSL-IR Art. 44 para. 2"}),
    # Leaving from the inner lane across the outer one (no lane-change flag in highway-env): the
    # exiting changer must not disturb the outer lane (IR 44 para. 2; reference 3.2). Both directions.
    "ego_exits_from_inner_lane_across_outer_lane": (
        "SC-O-RING-LANE-CHANGE", "full", {"R44.p2"}, {"RTSL-IR Art. 44 para. 2"}),
    "other_exits_from_inner_lane_across_ego": (
        "SC-O-RING-LANE-CHANGE", "none", {"R44.p2"}, {"RTSL-IR Art. 44 para. 2"}),
    "rear_end_on_ring": (
        "SC-O-REAR-END-RING", "full", {"L43.p1"}, {"RTSL Art. 43 sentence 1"}),
    "rear_end_on_exit_road": (
        "SC-X-REAR-END-EXIT", "full", {"L43.p1"}, {"RTSL Art. 43 sentence 1"}),
    "rear_end_on_roundabout_approach": (
        "SC-O-REAR-END-ENTRY", "full", {"L43.p1"}, {"RTSL Art. 43 sentence 1"}),
    "rear_end_on_roundabout_exit": (
        "SC-O-REAR-END-EXIT", "full", {"L43.p1"}, {"RTSL Art. 43 sentence 1"}),
    "ego_into_wreck_on_ring": (
        "SC-O-STANDING-VEHICLE-AHEAD", "full", {"L43.p1"}, {"RTSL Art. 43 sentence 1"}),
}
CLASS = {"full": ("primary", 1.0), "primary": ("primary", 1.0), "equal": ("shared", 0.5),
         "secondary": ("secondary", 0.0), "none": ("secondary", 0.0)}


@pytest.fixture(scope="module")
def judge():
    return RuleJudge(testing.shared_store())


@pytest.fixture(scope="module")
def payloads():
    return {}


def _payload(payloads, name):
    if name not in payloads:
        payload = {"schema": "road/collision", "version": 1, **staging.RECIPES[name]()}
        validate(payload, "road/collision")  # made by the simulator session, so it must be valid
        payloads[name] = payload
    return payloads[name]


@pytest.mark.parametrize("name", sorted(CASES))
def test_scripted_collision_gets_the_regulations_verdict(judge, payloads, name):
    scene, grade, standards, articles = CASES[name]
    payload = _payload(payloads, name)
    verdict = judge.judge(payload)
    assert verdict.source.startswith("bolt://")
    assert verdict.decision.scene.id == scene, verdict.explain()
    assert verdict.grade == grade, verdict.explain()
    assert (verdict.liability_class, verdict.liability_ratio) == CLASS[grade]
    assert standards <= set(verdict.standards), verdict.explain()
    assert articles <= set(verdict.articles), verdict.explain()
    assert any(a.startswith("AHP Art. 60") for a in verdict.articles)  # the grading article


def test_who_breached_what_in_the_simulators_disagreement_with_the_regulation(judge, payloads):
    """highway-env lets the right-turner go first (lane priority 1 over 0); PRC R52.i4 does not."""
    payload = _payload(payloads, "ego_left_turn_vs_opposite_right_turner")
    assert payload["other"]["lane_priority"] > payload["ego"]["lane_priority"]
    verdict = judge.judge(payload)
    breached = {r.standard.id: r.breached for r in verdict.decision.results}
    assert breached["R52.i4"] == {"ego": False, "other": True}
    assert breached["R46.i2"]["ego"] is True


def test_scripted_collisions_are_deterministic(payloads):
    again = {"schema": "road/collision", "version": 1, **staging.RECIPES["minor_straight_vs_major_straight"]()}
    first = _payload(payloads, "minor_straight_vs_major_straight")
    assert again["ego"]["track"] == first["ego"]["track"] and again["impact"] == first["impact"]


def test_every_recipe_has_an_expected_verdict():
    assert set(staging.RECIPES) == set(CASES)


def test_bolt_and_in_memory_judges_agree_on_every_scripted_collision(judge, payloads):
    memory = RuleJudge.in_memory()
    for name in sorted(CASES):
        payload = _payload(payloads, name)
        assert judge.judge(payload).verdict_fields() == memory.judge(payload).verdict_fields(), name
