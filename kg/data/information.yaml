# Responsibility Assignment Information: the facts a standard needs to be decided.
# scope: party (asked of each party; conditions say self.<fact> / other.<fact>) or
# collision (one answer per collision; conditions say collision.<fact>).
# source: evidence (answered from the accident scene; in ROAD by kg/facts.py extractors from the
# simulator's ground truth, where the simulator models it) or inference (computed by the engine
# from the standards it evaluated).
# code: the F-code of reference/prc-traffic-rules.md this fact refines.
schema: road/trkg-information
version: 1
items:
# --- F01 party type ---------------------------------------------------------------------------
- {id: RAI-party-type, fact: party_type, scope: party, type: enum, code: F01, source: evidence,
   values: [motor_vehicle, non_motor_vehicle, pedestrian, obstacle],
   question: "Is the party a motor vehicle, a non-motor vehicle, a pedestrian or a fixed obstacle?"}
- {id: RAI-vehicle-class, fact: vehicle_class, scope: party, type: enum, code: F01, source: evidence,
   values: [car, bus, truck, motorcycle, tractor, e_bike, bicycle, emergency, work_vehicle],
   question: "Which class of vehicle is the party (car, bus, truck, motorcycle, tractor, e-bike, emergency or work vehicle)?"}
- {id: RAI-emergency-on-duty, fact: emergency_on_duty, scope: party, type: bool, code: F24, source: evidence,
   question: "Was the party an emergency vehicle (police, fire, ambulance, rescue) on an urgent task?"}
- {id: RAI-siren-and-lights, fact: siren_and_lights_on, scope: party, type: bool, code: F24, source: evidence,
   question: "Was the emergency vehicle using its siren and warning lights?"}
# --- F02 direction of travel ------------------------------------------------------------------
- {id: RAI-origin-arm, fact: origin_arm, scope: party, type: enum, code: F02, source: evidence,
   values: [south, west, north, east],
   question: "From which arm (approach leg) did the party come?"}
- {id: RAI-destination-arm, fact: destination_arm, scope: party, type: enum, code: F02, source: evidence,
   values: [south, west, north, east],
   question: "Towards which arm (exit) was the party heading?"}
- {id: RAI-approach-relation, fact: approach_relation, scope: collision, type: enum, code: F02, source: evidence,
   values: [same, opposite, perpendicular],
   question: "Did the parties come from the same arm, from opposite arms, or from perpendicular arms?"}
- {id: RAI-same-destination, fact: same_destination, scope: collision, type: bool, code: F02, source: evidence,
   question: "Were both parties heading to the same exit?"}
- {id: RAI-other-from-right, fact: other_approached_from_right, scope: party, type: bool, code: F12, source: evidence,
   question: "Did the other party come from the road on this party's right-hand side?"}
- {id: RAI-wrong-way, fact: driving_against_traffic, scope: party, type: bool, code: F02, source: evidence,
   question: "Was the party driving against the direction of traffic or in the opposing half of the road?"}
# --- F03 manoeuvre ------------------------------------------------------------------------------
- {id: RAI-turn, fact: turn, scope: party, type: enum, code: F03, source: evidence,
   values: [left, straight, right, u_turn],
   question: "Which movement was the party making through the junction (left, straight, right, U-turn)?"}
- {id: RAI-moving, fact: moving, scope: party, type: bool, code: F03, source: evidence,
   question: "Was the party moving at the moment of impact (as opposed to standing still)?"}
- {id: RAI-reversing, fact: reversing, scope: party, type: bool, code: F03, source: evidence,
   question: "Was the party reversing?",
   notion: "RTSL-IR Art. 50: sustained backward motion, i.e. moving backwards at the impact and at least 0.2 m back along its own heading over the last second (a car that has just braked to a stop, whose simulated speed dips below zero in the impact frame, did not reverse); R50 then also asks that its rear made the contact."}
- {id: RAI-reversed-into-other, fact: reversed_into_other, scope: party, type: bool, code: F34, source: evidence,
   question: "Did the party reverse into the other, i.e. did its backward motion, not the other's forward motion, bring them together?",
   notion: "RTSL-IR Art. 50 (a vehicle that reverses into another is at fault): reversing, its rear making the contact, and over the last second it moved back further than the other moved forward into it; a follower that runs into a leader creeping back a few decimetres caused the collision itself (RTSL Art. 43 para. 1)."}
- {id: RAI-standing, fact: standing, scope: party, type: bool, code: F03, source: evidence,
   question: "Had the party been standing still (no faster than 0.3 m/s) for at least the last second before the impact?",
   notion: "RTSL Art. 43 para. 1 (a vehicle ahead that stands, e.g. waiting or wrecked) and RTSL-IR Art. 53: read from the party's track over the last second, not from one frame's speed."}
- {id: RAI-rolling-back, fact: rolling_back, scope: party, type: bool, code: F34, source: evidence,
   question: "Was the party rolling back (e.g. on a slope) without intending to reverse?"}
- {id: RAI-checked-behind, fact: checked_behind, scope: party, type: bool, code: F34, source: evidence,
   question: "Did the reversing party check behind and make sure it was safe before reversing?"}
- {id: RAI-lane-changing, fact: lane_changing, scope: party, type: bool, code: F03, source: evidence,
   question: "Was the party changing lanes when the collision happened?",
   notion: "RTSL-IR Art. 44 para. 2: a vehicle moving across into another lane, with or without the simulator's lane-change flag; on a roundabout also a radial crossing of the ring's lanes (crossing_ring_lanes), such as leaving from the inner lane across the outer one."}
- {id: RAI-crossing-ring-lanes, fact: crossing_ring_lanes, scope: party, type: bool, code: F04, source: evidence,
   question: "Was the party crossing the ring's lanes, from the lane it was circulating in towards another or towards an exit?",
   notion: "RTSL-IR Art. 44 para. 2 (lane change) and the reference's roundabout table (exit from the inner lane across the outer lane): its distance from the ring's centre changed by at least 1 m over the last second, starting in a ring lane (the lanes by position, from the collision's layout, not the nearest lane's number)."}
- {id: RAI-lane-change-direction, fact: lane_change_direction, scope: party, type: enum, code: F03, source: evidence,
   values: [left, right],
   question: "If the party was changing lanes, towards which side?"}
- {id: RAI-overtaking, fact: overtaking, scope: party, type: bool, code: F03, source: evidence,
   question: "Was the party overtaking?"}
- {id: RAI-overtaking-side, fact: overtaking_side, scope: party, type: enum, code: F03, source: evidence,
   values: [left, right],
   question: "On which side of the overtaken vehicle did the overtaker pass?"}
- {id: RAI-returned-too-soon, fact: returned_without_safe_gap, scope: party, type: bool, code: F05, source: evidence,
   question: "Did the overtaker cut back into the lane before leaving a safe gap to the overtaken vehicle?"}
- {id: RAI-accelerated-when-overtaken, fact: accelerated_when_overtaken, scope: party, type: bool, code: F06, source: evidence,
   question: "Did the party speed up or refuse to keep right while being overtaken where it could have given way?"}
- {id: RAI-moving-off, fact: moving_off, scope: party, type: bool, code: F03, source: evidence,
   question: "Was the party pulling away from a parking or stopping place?"}
- {id: RAI-coasting, fact: coasting_in_neutral, scope: party, type: bool, code: F03, source: evidence,
   question: "Was the party coasting downhill with the engine off or in neutral?"}
- {id: RAI-left-turn-inside-centre, fact: left_turn_passed_left_of_centre, scope: party, type: bool, code: F03, source: evidence,
   question: "Did the left-turning party turn on the left side of the junction centre point as required?"}
# --- F04 lanes ---------------------------------------------------------------------------------
- {id: RAI-region, fact: region, scope: party, type: enum, code: F04, source: evidence,
   values: [approach, junction, exit, entry, ring, ring_exit, other],
   question: "Where was the party: on the approach, inside the junction, on the exit; or at a roundabout on the approach, the entry, the ring, the ring exit?"}
- {id: RAI-lane-id, fact: lane_id, scope: party, type: string, code: F04, source: evidence,
   question: "Which lane was the party in just before the impact?"}
- {id: RAI-same-lane, fact: same_lane, scope: collision, type: bool, code: F04, source: evidence,
   question: "Were both parties in the same lane?"}
- {id: RAI-same-stream, fact: same_stream, scope: collision, type: bool, code: F05, source: evidence,
   question: "Were both parties travelling in file in one stream before the impact (the same approach, road or ring lane), rather than one merging into the other's path?",
   notion: "RTSL Art. 43 para. 1 (the same lane): from the same intersection arm, or in the same lane now with the later of the two having joined it at least 1 s before the impact or behind the other; a vehicle that came in less than 1 s before, ahead of or beside the other, merged, and the right of way (RTSL-IR Art. 51 item 2, Art. 52) decides."}
- {id: RAI-moved-sideways-into-other, fact: moved_sideways_into_other, scope: party, type: bool, code: F08, source: evidence,
   question: "In a sideswipe, was it this party whose side moved across into the other party (and not the other way round)?"}
- {id: RAI-changing-into-other-lane, fact: changing_into_other_lane, scope: party, type: bool, code: F04, source: evidence,
   question: "Was the party moving into the lane that the other party was travelling in?",
   notion: "RTSL-IR Art. 44 para. 2: the target lane of a flagged lane change is the other's lane, or a radial crossing of the ring's lanes moves towards the ring lane (or the exit's mouth) the other party is in."}
- {id: RAI-lane-type, fact: lane_type, scope: party, type: enum, code: F04, source: evidence,
   values: [motor, non_motor, bus_only, dedicated, emergency_lane, shoulder, footway],
   question: "What kind of lane or road part was the party using?"}
- {id: RAI-entitled-to-lane, fact: entitled_to_lane, scope: party, type: bool, code: F04, source: evidence,
   question: "Was the party entitled to use that lane or road part (e.g. a bus lane, a non-motor lane)?"}
- {id: RAI-guide-lane-matches, fact: guide_lane_matches_movement, scope: party, type: bool, code: F04, source: evidence,
   question: "Did the guide lane the party used match its movement (left/straight/right arrows)?"}
- {id: RAI-fast-lane-too-slow, fact: slow_vehicle_in_fast_lane, scope: party, type: bool, code: F04, source: evidence,
   question: "Was the party holding the left (fast) lane at a speed too low for it?"}
# --- F05 longitudinal order ---------------------------------------------------------------------
- {id: RAI-is-rear-party, fact: is_rear_party, scope: party, type: bool, code: F05, source: evidence,
   question: "Did this party run into the vehicle ahead of it in their stream (a rear-end)?",
   notion: "RTSL Art. 43 para. 1: in the same stream (same_stream), the other ahead of it, and its front against the other's rear or side, as an accident report records the parts that touched (AHP: collision parts); not a threshold on the angle between the headings, so a follower into a leader that had begun to turn is still the rear party."}
- {id: RAI-ran-into-standing, fact: ran_into_standing_vehicle, scope: party, type: bool, code: F05, source: evidence,
   question: "Did this party, moving, run its front into a vehicle standing still in its path outside the junction box?",
   notion: "RTSL Art. 43 para. 1: a vehicle standing in one's lane (waiting, or the wreck of an earlier collision) is a vehicle ahead, whichever way it faces, not a junction conflict; outside the intersection's box, or in the same ring lane or stream at the roundabout."}
- {id: RAI-is-front-party, fact: is_front_party, scope: party, type: bool, code: F05, source: evidence,
   question: "In a same-direction collision, was this party the one ahead?"}
# --- F06 speed -----------------------------------------------------------------------------------
- {id: RAI-speed, fact: speed_kmh, scope: party, type: number, unit: km/h, code: F06, source: evidence,
   question: "How fast was the party going just before the impact?"}
- {id: RAI-speed-limit, fact: speed_limit_kmh, scope: party, type: number, unit: km/h, code: F06, source: evidence,
   question: "Which speed limit applied to the party's lane?"}
- {id: RAI-over-speed-limit, fact: over_speed_limit, scope: party, type: bool, code: F06, source: evidence,
   question: "Was the party faster than the limit posted for its lane?"}
- {id: RAI-lane-minimum-speed, fact: below_lane_minimum_speed, scope: party, type: bool, code: F06, source: evidence,
   question: "On an expressway, was the party slower than the minimum speed of its lane?"}
# --- F07 gap and braking -------------------------------------------------------------------------
- {id: RAI-acceleration, fact: acceleration_mps2, scope: party, type: number, unit: m/s2, code: F07, source: evidence,
   question: "What was the party's longitudinal acceleration at the impact (negative = braking)?"}
- {id: RAI-braked-hard, fact: braked_hard, scope: party, type: bool, code: F07, source: evidence,
   question: "Did the party brake harder than 4 m/s2 just before the impact?"}
- {id: RAI-gap, fact: gap_m, scope: party, type: number, unit: m, code: F07, source: evidence,
   question: "How far behind the vehicle ahead was the party travelling before the event?"}
# --- F08 impact ----------------------------------------------------------------------------------
- {id: RAI-impact-type, fact: impact_type, scope: collision, type: enum, code: F08, source: evidence,
   values: [rear_end, head_on, angle, sideswipe],
   question: "What form did the collision take (rear-end, head-on, angle, sideswipe)?"}
- {id: RAI-impact-side, fact: impact_side, scope: party, type: enum, code: F08, source: evidence,
   values: [front, rear, left, right],
   question: "Which part of this party touched the other (front, rear, left, right)?",
   notion: "AHP collision parts (碰撞部位): the part of its body at the centre of the two bodies' overlap in the impact frame."}
- {id: RAI-struck-with-front, fact: struck_with_front, scope: party, type: bool, code: F08, source: evidence,
   question: "Did this party's front strike the other party?"}
- {id: RAI-closing-speed, fact: closing_speed_mps, scope: collision, type: number, unit: m/s, code: F08, source: evidence,
   question: "How fast were the parties approaching each other at the impact?"}
- {id: RAI-relative-heading, fact: relative_heading_deg, scope: collision, type: number, unit: deg, code: F08, source: evidence,
   question: "What was the angle between the parties' headings?"}
# --- F09/F10 signals ------------------------------------------------------------------------------
- {id: RAI-signal-aspect, fact: signal_aspect, scope: party, type: enum, code: F09, source: evidence,
   values: [none, green, yellow, red, green_arrow, red_arrow, flashing_yellow],
   question: "Which signal did the party face when it crossed the stop line (none where there are no lights)?"}
- {id: RAI-past-stop-line, fact: past_stop_line_at_change, scope: party, type: bool, code: F10, source: evidence,
   question: "Was the party already past the stop line when the light changed to yellow?"}
- {id: RAI-lane-signal, fact: lane_signal, scope: party, type: enum, code: F09, source: evidence,
   values: [none, open, closed],
   question: "Did a lane signal (green arrow / red cross) open or close the party's lane?"}
- {id: RAI-arrow-matches, fact: arrow_signal_permits_movement, scope: party, type: bool, code: F09, source: evidence,
   question: "Did the direction arrow lit for the party permit the movement it made?"}
- {id: RAI-rail-signal, fact: rail_crossing_signal, scope: party, type: enum, code: F09, source: evidence,
   values: [none, red, dark, attendant_stop, attendant_go],
   question: "What did the level-crossing signal or attendant show the party?"}
# --- F11 control and priority ----------------------------------------------------------------------
- {id: RAI-lane-priority, fact: lane_priority, scope: party, type: number, code: F11, source: evidence,
   question: "Which priority did signage give the party's lane (higher = right of way)?"}
- {id: RAI-on-priority-road, fact: on_priority_road, scope: party, type: bool, code: F11, source: evidence,
   question: "Was the party on the priority road of a sign-controlled junction (not facing a give-way or stop sign)?",
   notion: "RTSL-IR Art. 52 item 1: the road the party travels on by its route (it came from the east-west road), not the lane nearest its centre; a left-turner swinging wide keeps its road's priority."}
- {id: RAI-junction-control, fact: junction_control, scope: collision, type: enum, code: F11, source: evidence,
   values: [signals, signs, none, police],
   question: "How was the junction controlled: traffic lights, priority signs and markings, nothing, or a police officer?"}
- {id: RAI-police-direction-disobeyed, fact: disobeyed_police_direction, scope: party, type: bool, code: F11, source: evidence,
   question: "Did the party disobey the directions of a police officer on the spot?"}
# --- F13 who was first -----------------------------------------------------------------------------
- {id: RAI-entered-first, fact: entered_conflict_zone_first, scope: party, type: bool, code: F13, source: evidence,
   question: "Did this party enter the junction box or the ring before the other party?"}
- {id: RAI-in-conflict-zone, fact: in_conflict_zone, scope: party, type: bool, code: F13, source: evidence,
   question: "Was the party inside the junction box or on the ring at the impact?"}
- {id: RAI-in-roundabout, fact: in_roundabout, scope: party, type: bool, code: F13, source: evidence,
   question: "Was the party already in the roundabout (circulating on the ring or leaving it)?",
   notion: "RTSL-IR Art. 51 item 2 (vehicles already in the roundabout): on the ring or its exit and not still entering."}
- {id: RAI-entering-roundabout, fact: entering_roundabout, scope: party, type: bool, code: F13, source: evidence,
   question: "Was the party entering the roundabout (on its approach or entry, or come off the entry without having joined the circulating stream yet)?",
   notion: "RTSL-IR Art. 51 item 2: on the way in, or on the ring after coming off an entry less than 1 s before the impact, or with its centre still outside the ring's lanes within the last second; the nearest lane turning to a ring lane does not end the duty to give way."}
- {id: RAI-leaving-roundabout, fact: leaving_roundabout, scope: party, type: bool, code: F13, source: evidence,
   question: "Was the party leaving the roundabout (on the ring exit or the exit road)?"}
# --- F14 / F15 signalling and markings -------------------------------------------------------------
- {id: RAI-indicator, fact: indicator_used, scope: party, type: enum, code: F14, source: evidence,
   values: [in_time, late, none],
   question: "Did the party signal its turn or lane change with the indicator, and in good time?"}
- {id: RAI-marking-crossed, fact: marking_crossed, scope: party, type: enum, code: F15, source: evidence,
   values: [none, dashed, solid, solid_centre_line, guide_line],
   question: "Which lane marking did the party cross (none, dashed, solid, solid centre line, solid guide line)?"}
# --- F16 / F17 road and location -------------------------------------------------------------------
- {id: RAI-oncoming-traffic, fact: oncoming_traffic, scope: collision, type: bool, code: F16, source: evidence,
   question: "Was there oncoming traffic that the overtaker could meet?"}
- {id: RAI-location-type, fact: location_type, scope: collision, type: enum, code: F17, source: evidence,
   values: [intersection, roundabout, rail_crossing, narrow_bridge, sharp_bend, steep_slope, tunnel,
            pedestrian_crossing, busy_section, narrow_road, mountain_road, compound, flooded_section,
            work_zone, plain_section],
   question: "What kind of place did the collision happen in?"}
- {id: RAI-near-hazard, fact: within_50m_of_hazard_location, scope: collision, type: bool, code: F17, source: evidence,
   question: "Was the place within 50 m of a junction, rail crossing, sharp bend, narrow road, bridge, steep slope or tunnel?"}
- {id: RAI-centre-line, fact: road_has_centre_line, scope: collision, type: bool, code: F17, source: evidence,
   question: "Did the road have a centre line or a central divider?"}
- {id: RAI-single-lane-each-way, fact: single_lane_each_way, scope: collision, type: bool, code: F17, source: evidence,
   question: "Did the road have only one motor lane in each direction?"}
- {id: RAI-urban-road, fact: urban_road, scope: collision, type: bool, code: F17, source: evidence,
   question: "Was the road an urban road (as opposed to a highway outside towns)?"}
- {id: RAI-expressway-segment, fact: expressway_segment, scope: party, type: enum, code: F32, source: evidence,
   values: [not_expressway, mainline, ramp, acceleration_lane, deceleration_lane, shoulder, emergency_lane],
   question: "On an expressway, in which part was the party (mainline, ramp, acceleration or deceleration lane, shoulder, emergency lane)?"}
- {id: RAI-prohibition-sign, fact: prohibition_sign, scope: party, type: enum, code: F33, source: evidence,
   values: [none, no_u_turn, no_left_turn, no_overtaking, no_stopping, dedicated_lane],
   question: "Which prohibition sign applied to the party's path?"}
- {id: RAI-barred-from-road, fact: barred_from_road, scope: party, type: bool, code: F33, source: evidence,
   question: "Was the party's class of road user barred from that road (e.g. a tractor or pedestrian on an expressway)?"}
# --- F18 / F19 queues and merges ---------------------------------------------------------------------
- {id: RAI-queue-ahead, fact: queue_ahead, scope: party, type: bool, code: F18, source: evidence,
   question: "Was traffic ahead of the party stopped in a queue or moving slowly?"}
- {id: RAI-cut-into-queue, fact: cut_into_queue, scope: party, type: bool, code: F18, source: evidence,
   question: "Did the party weave past or cut into a queue, or borrow another lane to pass it?"}
- {id: RAI-junction-blocked, fact: entered_blocked_junction, scope: party, type: bool, code: F18, source: evidence,
   question: "Did the party enter the junction while the junction ahead was blocked?"}
- {id: RAI-waited-in-forbidden-area, fact: waited_on_crossing_or_grid, scope: party, type: bool, code: F18, source: evidence,
   question: "Did the party stop to wait on a pedestrian crossing or a yellow grid area?"}
- {id: RAI-broke-alternation, fact: broke_alternation, scope: party, type: bool, code: F19, source: evidence,
   question: "Where lanes merge with a queue, did the party go out of turn instead of alternating one by one?"}
# --- F20-F22 narrow sections --------------------------------------------------------------------------
- {id: RAI-obstacle-on-own-side, fact: obstacle_on_own_side, scope: party, type: bool, code: F20, source: evidence,
   question: "Was the obstacle on this party's side of the road?"}
- {id: RAI-entered-section-first, fact: entered_narrow_section_first, scope: party, type: bool, code: F20, source: evidence,
   question: "Had this party already entered the obstacle section (or narrow slope) when the other had not?"}
- {id: RAI-going-uphill, fact: going_uphill, scope: party, type: bool, code: F21, source: evidence,
   question: "On a narrow slope, was this party going uphill?"}
- {id: RAI-past-halfway, fact: past_halfway, scope: party, type: bool, code: F21, source: evidence,
   question: "Had the downhill party already travelled past halfway down the narrow slope?"}
- {id: RAI-mountain-side, fact: on_mountain_side, scope: party, type: bool, code: F22, source: evidence,
   question: "On a narrow mountain road, was this party on the side next to the mountain?"}
# --- F23 pedestrians -----------------------------------------------------------------------------------
- {id: RAI-pedestrian-on-crossing, fact: pedestrian_on_crossing, scope: collision, type: bool, code: F23, source: evidence,
   question: "Was a pedestrian on or entering the pedestrian crossing?"}
- {id: RAI-yielded-to-pedestrian, fact: stopped_for_pedestrian, scope: party, type: bool, code: F23, source: evidence,
   question: "Did the vehicle slow down and stop to let the pedestrian cross?"}
- {id: RAI-pedestrian-crossed-safely, fact: pedestrian_crossed_lawfully, scope: party, type: bool, code: F23, source: evidence,
   question: "Did the pedestrian cross lawfully (on a crossing or straight across when safe, without dashing out or turning back)?"}
# --- F25 warnings ------------------------------------------------------------------------------------------
- {id: RAI-hazard-lights, fact: hazard_lights_on, scope: party, type: bool, code: F25, source: evidence,
   question: "Did the standing vehicle show its hazard warning lights?"}
- {id: RAI-warning-sign-distance, fact: warning_sign_distance_m, scope: party, type: number, unit: m, code: F25, source: evidence,
   question: "How far behind the standing vehicle was the warning triangle placed (0 if none)?"}
- {id: RAI-broken-down, fact: broken_down_or_crashed, scope: party, type: bool, code: F25, source: evidence,
   question: "Was the party a broken-down or previously crashed vehicle standing on the carriageway?"}
# --- F26 / F27 visibility and lamps -------------------------------------------------------------------------
- {id: RAI-visibility, fact: visibility_m, scope: collision, type: number, unit: m, code: F26, source: evidence,
   question: "How far could drivers see (metres)?"}
- {id: RAI-night, fact: night, scope: collision, type: bool, code: F26, source: evidence,
   question: "Did the collision happen at night?"}
- {id: RAI-weather, fact: weather, scope: collision, type: enum, code: F26, source: evidence,
   values: [clear, rain, snow, fog, dust, hail],
   question: "What was the weather?"}
- {id: RAI-road-surface, fact: road_surface, scope: collision, type: enum, code: F26, source: evidence,
   values: [dry, wet, icy, snowy, muddy, flooded],
   question: "What was the state of the road surface?"}
- {id: RAI-beam, fact: beam, scope: party, type: enum, code: F27, source: evidence,
   values: ["off", low, high],
   question: "Which headlamp beam was the party using?"}
- {id: RAI-rear-lights, fact: rear_and_position_lights_on, scope: party, type: bool, code: F27, source: evidence,
   question: "Were the party's rear and position lights on?"}
- {id: RAI-fog-lamps, fact: fog_lamps_on, scope: party, type: bool, code: F27, source: evidence,
   question: "Were the party's fog lamps on?"}
- {id: RAI-horn-before-blind-spot, fact: slowed_and_sounded_horn, scope: party, type: bool, code: F17, source: evidence,
   question: "Before the bend, crest or blind spot, did the party slow down and sound the horn?"}
# --- F28 / F29 stopping and doors ----------------------------------------------------------------------------
- {id: RAI-door-opened, fact: door_opened_into_traffic, scope: party, type: bool, code: F28, source: evidence,
   question: "Did the party open a door, or let people out, into the path of traffic or before fully stopping?"}
- {id: RAI-alighted-left, fact: alighted_on_traffic_side, scope: party, type: bool, code: F28, source: evidence,
   question: "On a motor lane, did passengers get out on the left (traffic) side?"}
- {id: RAI-doors-open-while-driving, fact: driving_with_doors_open, scope: party, type: bool, code: F28, source: evidence,
   question: "Was the party driving with a door or the cargo compartment open?"}
- {id: RAI-stopping-location, fact: stopping_location, scope: party, type: enum, code: F29, source: evidence,
   values: [not_stopped, lawful, no_stopping_zone, within_50m_of_hazard, within_30m_of_facility, away_from_kerb, bus_outside_stop],
   question: "Where had the party stopped or parked?"}
- {id: RAI-stop-obstructed, fact: stop_obstructed_traffic, scope: party, type: bool, code: F29, source: evidence,
   question: "Did the stopped vehicle obstruct other traffic?"}
# --- F30 vehicle state -----------------------------------------------------------------------------------------
- {id: RAI-overloaded, fact: overloaded, scope: party, type: bool, code: F30, source: evidence,
   question: "Was the party's load over the rated mass or dimensions, or spilling?"}
- {id: RAI-over-passengers, fact: passengers_over_capacity, scope: party, type: bool, code: F30, source: evidence,
   question: "Was the party carrying more passengers than rated, or people in a cargo bed?"}
- {id: RAI-towing, fact: towing, scope: party, type: enum, code: F30, source: evidence,
   values: [none, compliant, non_compliant],
   question: "Was the party towing a broken-down vehicle, and did the tow follow the rules (link length, hazard lights)?"}
- {id: RAI-vehicle-defect, fact: vehicle_defect, scope: party, type: bool, code: F30, source: evidence,
   question: "Did the party's vehicle have a safety defect (brakes, steering, lights) before setting off?"}
- {id: RAI-view-obstructed, fact: view_obstructed_by_items, scope: party, type: bool, code: F30, source: evidence,
   question: "Did items hung or placed in the windows block the driver's view?"}
- {id: RAI-restraint, fact: restraint_used, scope: party, type: bool, code: F30, source: evidence,
   question: "Were seat belts (or motorcycle helmets) worn?"}
# --- F31 driver state ---------------------------------------------------------------------------------------------
- {id: RAI-alcohol-drugs, fact: alcohol_or_drugs, scope: party, type: bool, code: F31, source: evidence,
   question: "Had the driver been drinking, or taken drugs or medicine that impairs driving?"}
- {id: RAI-fatigue, fact: fatigued, scope: party, type: bool, code: F31, source: evidence,
   question: "Was the driver over-tired, or had the driver driven more than 4 hours without a 20-minute rest?"}
- {id: RAI-phone, fact: phone_use, scope: party, type: bool, code: F31, source: evidence,
   question: "Was the driver using a hand-held phone or watching a screen?"}
# --- after the accident (P61, RTSL 70) ---------------------------------------------------------------------------
- {id: RAI-fled, fact: fled_scene, scope: party, type: bool, code: F31, source: evidence,
   question: "Did the party flee the scene after the accident?"}
- {id: RAI-destroyed-evidence, fact: destroyed_evidence, scope: party, type: bool, code: F31, source: evidence,
   question: "Did the party damage or fake the scene, or destroy evidence?"}
- {id: RAI-deliberate, fact: deliberate_collision, scope: party, type: bool, code: F31, source: evidence,
   question: "Did the party cause the collision on purpose?"}
- {id: RAI-scenario, fact: scenario, scope: collision, type: enum, code: F17, source: evidence,
   values: [intersection, roundabout],
   question: "Which simulated map did the collision happen in?"}
# --- computed by the engine --------------------------------------------------------------------------------------
- {id: RAI-breach-count, fact: breach_count, scope: party, type: number, code: F00, source: inference,
   question: "How many retrieved duties did the party breach (all roles)?"}
- {id: RAI-row-breach-count, fact: right_of_way_breach_count, scope: party, type: number, code: F00, source: inference,
   question: "How many right-of-way (causal, primary) duties did the party breach, fleeing and deliberate acts included?"}
- {id: RAI-contributory-breach-count, fact: contributory_breach_count, scope: party, type: number, code: F00, source: inference,
   question: "How many contributory duties (speed, lights, signalling) did the party breach?"}
- {id: RAI-override-count, fact: override_breach_count, scope: party, type: number, code: F00, source: inference,
   question: "Did the party flee, destroy evidence or collide deliberately (count of such breaches)?"}
- {id: RAI-undetermined-count, fact: undetermined_count, scope: party, type: number, code: F00, source: inference,
   question: "How many right-of-way duties could not be decided for the party because a fact was unknown?"}
