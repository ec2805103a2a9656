# Driving Scenes. A scene groups the Applicable Standards that decide collisions of that kind.
# sim: the highway-env map that can produce the scene (null: the scene is in the KG for
# completeness and other evidence sources; the simulator cannot produce it).
# identify: for sim scenes, the condition on the collision facts that recognises the scene. It is
# tried with self = ego, other = other party and then the other way round, so it is written for
# one of the two parties. Among the matching scenes the highest rank wins (ties: smallest id).
# tag: the scene family of reference/prc-traffic-rules.md.
schema: road/trkg-scenes
version: 1
items:
# ================================ intersection-v0 (sign-controlled, E-W is the priority road) =====
- id: SC-X-MINOR-VS-MAJOR
  name: Sign-controlled intersection - minor-road vehicle against priority-road vehicle
  tag: SIGNX
  description: Parties from perpendicular arms of a junction where the east-west road has priority by signs and markings and the north-south road faces give-way signs. Any movement on the minor road yields to the priority road; between them the signs decide before the turning rules.
  sim: intersection
  rank: 50
  identify: {all: [{eq: [collision.scenario, intersection]}, {eq: [collision.approach_relation, perpendicular]}]}
  applies: [R52.i1, L44.a, R52.i3, R46.i2, L42.p1]
- id: SC-X-LEFT-VS-ONCOMING-STRAIGHT
  name: Sign-controlled intersection - left-turner against oncoming straight-ahead vehicle
  tag: SIGNX
  description: Two vehicles from opposite arms of the same road; one turns left across the path of the other, which goes straight on. The turner yields to the straight-ahead vehicle.
  sim: intersection
  rank: 60
  identify: {all: [{eq: [collision.scenario, intersection]}, {eq: [collision.approach_relation, opposite]}, {eq: [self.turn, left]}, {eq: [other.turn, straight]}]}
  applies: [R52.i3, R46.i2, L42.p1]
- id: SC-X-RIGHT-VS-OPPOSITE-LEFT
  name: Sign-controlled intersection - right-turner against opposite left-turner
  tag: SIGNX
  description: Two vehicles from opposite arms of the same road turn into the same exit, one right and one left. The right-turner yields to the left-turner (the simulator gives the right-turner the higher lane priority; the regulation decides).
  sim: intersection
  rank: 60
  identify: {all: [{eq: [collision.scenario, intersection]}, {eq: [collision.approach_relation, opposite]}, {eq: [self.turn, right]}, {eq: [other.turn, left]}]}
  applies: [R52.i4, R46.i2, L42.p1]
- id: SC-X-REAR-END-APPROACH
  name: Intersection approach - rear-end collision in the same lane
  tag: FOLLOW
  description: Same-lane rear-end collision on an approach lane, for example behind a vehicle that stopped to yield. Stopping to yield is lawful; the rear vehicle did not keep a safe distance.
  sim: intersection
  rank: 80
  identify: {all: [{eq: [collision.scenario, intersection]}, {eq: [self.is_rear_party, true]}, {eq: [self.region, approach]}]}
  applies: [L43.p1, R50, L42.p1]
- id: SC-X-REAR-END-INSIDE
  name: Inside the intersection - rear-end collision on a shared path
  tag: FOLLOW
  description: Inside the junction box, a vehicle runs into the one ahead of it in their stream, e.g. a follower into a leader from the same arm that had begun its turn (the parts that touched and the shared approach decide, not the angle between them).
  sim: intersection
  rank: 80
  identify: {all: [{eq: [collision.scenario, intersection]}, {eq: [self.is_rear_party, true]}, {eq: [self.region, junction]}]}
  applies: [L43.p1, R50, R46.i2, L42.p1]
- id: SC-X-REAR-END-EXIT
  name: Intersection exit - rear-end collision in the same lane
  tag: FOLLOW
  description: Same-lane rear-end collision on an exit lane after the junction.
  sim: intersection
  rank: 80
  identify: {all: [{eq: [collision.scenario, intersection]}, {eq: [self.is_rear_party, true]}, {eq: [self.region, exit]}]}
  applies: [L43.p1, R50, L42.p1]
- id: SC-X-REVERSING-INTO-VEHICLE
  name: Intersection - a vehicle reverses into another
  tag: REV
  description: A vehicle reverses (or rolls back) into another, wherever they are - on an approach, in the junction after stopping to let another pass, or on an exit. Whoever had the right of way, the reversing vehicle caused the collision.
  sim: intersection
  rank: 95
  identify: {all: [{eq: [collision.scenario, intersection]}, {eq: [self.reversed_into_other, true]}]}
  applies: [R50, L42.p1]
- id: SC-X-STANDING-VEHICLE-AHEAD
  name: Intersection road - running into a vehicle standing in the lane
  tag: FOLLOW
  description: On an approach or exit road, a moving vehicle runs its front into a vehicle standing still in its path (waiting, or the wreck of an earlier collision, whichever way it faces). A standing vehicle in one's lane is a vehicle ahead, not a junction conflict.
  sim: intersection
  rank: 85
  identify: {all: [{eq: [collision.scenario, intersection]}, {eq: [self.ran_into_standing_vehicle, true]}]}
  applies: [L43.p1, R50, L42.p1]
- id: SC-X-LANE-CHANGE
  name: Intersection - lane change into an occupied lane
  tag: LC
  description: One party changes lanes into the lane of the other near the junction (only with lateral actions enabled).
  sim: intersection
  rank: 90
  identify: {all: [{eq: [collision.scenario, intersection]}, {eq: [self.lane_changing, true]}, {eq: [self.changing_into_other_lane, true]}]}
  applies: [R44.p2, R57.i1, R57.i2, L42.p1]
- id: SC-X-OTHER-CONFLICT
  name: Intersection - conflict no specific rule decides
  tag: SIGNX
  description: Any other collision at the intersection (for example two vehicles from the same arm side by side). The general duty of safe driving decides; a party standing still did not cause it.
  sim: intersection
  rank: 10
  identify: {eq: [collision.scenario, intersection]}
  applies: [L22.p1, R46.i2, L42.p1]
# ================================ roundabout-v0 ====================================================
- id: SC-O-ENTER-VS-CIRCULATING
  name: Roundabout - entering vehicle against vehicle circulating on the ring
  tag: RBT-IN
  description: A vehicle entering the roundabout (on its approach or entry, or come off the entry and not yet joined the circulating stream) collides with a vehicle already circulating on the ring, also when the circulating one strikes it from behind at the merge. The entering vehicle yields to vehicles already in the roundabout; one that cuts in so late that the circulating vehicle cannot stop has not given way.
  sim: roundabout
  rank: 85
  identify: {all: [{eq: [collision.scenario, roundabout]}, {eq: [self.entering_roundabout, true]}, {eq: [other.in_roundabout, true]}, {eq: [other.region, ring]}]}
  applies: [R51.i2, R44.p2, L42.p1]
- id: SC-O-ENTER-VS-LEAVING
  name: Roundabout - entering vehicle against vehicle leaving the ring
  tag: RBT-IN
  description: A vehicle about to enter the roundabout collides with a vehicle on its way out of the ring. A leaving vehicle is still in the roundabout, so the entering vehicle yields.
  sim: roundabout
  rank: 85
  identify: {all: [{eq: [collision.scenario, roundabout]}, {eq: [self.entering_roundabout, true]}, {eq: [other.in_roundabout, true]}, {eq: [other.region, ring_exit]}]}
  applies: [R51.i2, R44.p2, L42.p1]
- id: SC-O-RING-LANE-CHANGE
  name: Roundabout ring - lane change into an occupied ring lane
  tag: RBT-RING
  description: On the two-lane ring, one party moves across into the lane the other occupies - from the inner to the outer lane or back, or from the inner lane across the outer one to leave at its exit - with or without the simulator's lane-change flag (a radial crossing of the ring's lanes). If both move into each other's lane at once, both breached the duty; an entering vehicle still owes the circulating one the right of way.
  sim: roundabout
  rank: 90
  identify: {all: [{eq: [collision.scenario, roundabout]}, {eq: [self.lane_changing, true]}, {eq: [self.changing_into_other_lane, true]}]}
  applies: [R44.p2, R51.i2, R57.i1, R57.i2, L42.p1]
- id: SC-O-REAR-END-RING
  name: Roundabout ring - rear-end collision in the same ring lane
  tag: FOLLOW
  description: Rear-end collision between vehicles circulating in the same ring lane.
  sim: roundabout
  rank: 80
  identify: {all: [{eq: [collision.scenario, roundabout]}, {eq: [self.is_rear_party, true]}, {eq: [self.region, ring]}]}
  applies: [L43.p1, R50, L42.p1]
- id: SC-O-REAR-END-ENTRY
  name: Roundabout approach - rear-end collision on the way in
  tag: FOLLOW
  description: Rear-end collision on the approach or entry of the roundabout, for example behind a vehicle that stopped to give way to the ring.
  sim: roundabout
  rank: 80
  identify: {all: [{eq: [collision.scenario, roundabout]}, {eq: [self.is_rear_party, true]}, {in: [self.region, [approach, entry]]}]}
  applies: [L43.p1, R50, L42.p1]
- id: SC-O-REAR-END-EXIT
  name: Roundabout exit - rear-end collision on the way out
  tag: FOLLOW
  description: Rear-end collision on the ring exit or the exit road.
  sim: roundabout
  rank: 80
  identify: {all: [{eq: [collision.scenario, roundabout]}, {eq: [self.is_rear_party, true]}, {in: [self.region, [ring_exit, exit]]}]}
  applies: [L43.p1, R50, L42.p1]
- id: SC-O-REVERSING-INTO-VEHICLE
  name: Roundabout - a vehicle reverses into another
  tag: REV
  description: A vehicle reverses (or rolls back) into another on the ring or its ways in and out. The reversing vehicle caused the collision.
  sim: roundabout
  rank: 95
  identify: {all: [{eq: [collision.scenario, roundabout]}, {eq: [self.reversed_into_other, true]}]}
  applies: [R50, L42.p1]
- id: SC-O-STANDING-VEHICLE-AHEAD
  name: Roundabout - running into a vehicle standing in the lane
  tag: FOLLOW
  description: A moving vehicle runs its front into a vehicle standing still in its ring lane or on its way in or out (waiting, or the wreck of an earlier collision, whichever way it faces). A standing vehicle in one's lane is a vehicle ahead.
  sim: roundabout
  rank: 84
  identify: {all: [{eq: [collision.scenario, roundabout]}, {eq: [self.ran_into_standing_vehicle, true]}]}
  applies: [L43.p1, R50, R51.i2, L42.p1]
- id: SC-O-OTHER-CONFLICT
  name: Roundabout - conflict no specific rule decides
  tag: RBT-RING
  description: Any other collision at the roundabout (for example side by side on the ring without a lane change). The general duty of safe driving decides; a party standing still did not cause it.
  sim: roundabout
  rank: 10
  identify: {eq: [collision.scenario, roundabout]}
  applies: [L22.p1, L42.p1]
# ================================ signalled intersections (SIGX) ==================================
- {id: SC-SIGX-RED-LIGHT, tag: SIGX, sim: null, identify: null, name: "Signalled intersection - a vehicle enters on red",
   description: "A vehicle passes the stop line against a red light and collides with traffic released by green.",
   applies: [R38.i3, L38, L44.a, R51.i5]}
- {id: SC-SIGX-YELLOW-ENTRY, tag: SIGX, sim: null, identify: null, name: "Signalled intersection - a vehicle enters on yellow",
   description: "A vehicle that had not reached the stop line when the light turned yellow enters anyway.",
   applies: [R38.i2, L38]}
- {id: SC-SIGX-TURN-VS-STRAIGHT-ON-GREEN, tag: SIGX, sim: null, identify: null, name: "Signalled intersection - turner against straight-ahead traffic on green",
   description: "On a common green, a turning vehicle impedes a straight-ahead vehicle released at the same time.",
   applies: [R38.i1, R51.i7, R46.i2, R57.i1, R57.i2]}
- {id: SC-SIGX-RIGHT-TURN-ON-RED, tag: SIGX, sim: null, identify: null, name: "Signalled intersection - right turn on red impedes released traffic",
   description: "A vehicle turns right on red and collides with vehicles or pedestrians released by the cross green.",
   applies: [R38.p3, R38.i1]}
- {id: SC-SIGX-RIGHT-VS-LEFT-NO-ARROWS, tag: SIGX, sim: null, identify: null, name: "Signalled intersection without arrows - right-turner against opposite left-turner",
   description: "At a signalled junction without direction arrows, a right-turner and the opposite left-turner collide in the same exit.",
   applies: [R51.i7]}
- {id: SC-SIGX-CLOSED-LANE, tag: SIGX, sim: null, identify: null, name: "Lane closed by a lane signal",
   description: "A vehicle drives in a lane closed by a red cross or red arrow lane signal.",
   applies: [R40]}
- {id: SC-SIGX-AGAINST-ARROW, tag: SIGX, sim: null, identify: null, name: "Signalled intersection - movement against the arrow light",
   description: "A vehicle turns or goes straight where the lit direction arrow does not permit that movement.",
   applies: [R41, L38]}
- {id: SC-SIGX-WRONG-GUIDE-LANE, tag: SIGX, sim: null, identify: null, name: "Signalled intersection - turning from the wrong guide lane",
   description: "A vehicle turns from a guide lane marked for another direction, or changes lanes across the solid guide lines.",
   applies: [R51.i1, R44.p2]}
- {id: SC-SIGX-ORDER-ON-GO, tag: SIGX, sim: null, identify: null, name: "Signalled intersection - jumping the order on the go signal",
   description: "When the light turns green, a vehicle pushes ahead out of order and collides with one that moved off in turn.",
   applies: [R51.i4, L43.p1]}
- {id: SC-SIGX-OVER-STOP-LINE, tag: SIGX, sim: null, identify: null, name: "Signalled intersection - waiting over the stop line",
   description: "A vehicle waits for the signal beyond the stop line, inside the junction, and is struck by cross traffic.",
   applies: [R51.i5]}
- {id: SC-SIGX-RIGHT-TURNER-SQUEEZES-PAST, tag: QUEUE, sim: null, identify: null, name: "Signalled intersection - right-turner squeezes past a waiting vehicle",
   description: "A right-turner passes a same-lane vehicle that waits for the signal instead of waiting behind it.",
   applies: [R51.i6, R53.p2]}
- {id: SC-SIGX-TURNER-VS-PEDESTRIAN, tag: PEDX, sim: null, identify: null, name: "Signalled intersection - turning vehicle against pedestrian on the crossing",
   description: "A turning vehicle strikes a pedestrian crossing with the green.",
   applies: [R38.i1, R51.i7, L47.p1]}
- {id: SC-SIGX-POLICE-DIRECTION, tag: SIGX, sim: null, identify: null, name: "Intersection directed by a police officer",
   description: "A police officer directs traffic; a vehicle follows the lights instead of the officer, or disobeys the officer.",
   applies: [L38, L44.a]}
- {id: SC-SIGX-LEFT-TURN-CORNER, tag: SIGX, sim: null, identify: null, name: "Left turn that cuts or widens the corner",
   description: "A left-turner does not pass on the left side of the junction centre point and collides with another vehicle.",
   applies: [R51.i3, R57.i1]}
- {id: SC-SIGX-FLASHING-YELLOW, tag: UNCX, sim: null, identify: null, name: "Intersection with flashing yellow lights",
   description: "The lights flash yellow; vehicles must look out and priority is decided as at an unsignalled junction.",
   applies: [R42, R52.i1, R52.i2, R52.i3]}
- {id: SC-SIGX-CYCLIST-OR-PEDESTRIAN-ON-RED, tag: PEDX, sim: null, identify: null, name: "Cyclist or pedestrian crossing against red",
   description: "A cyclist or pedestrian crosses against the red light (the motor-vehicle light where there is no own light) and is struck.",
   applies: [R38.p2, R39, R75]}
# ================================ sign-controlled and uncontrolled junctions ======================
- {id: SC-SIGNX-YIELD-TO-PRIORITY-ROAD, tag: SIGNX, sim: null, identify: null, name: "Give-way or stop sign - failing to yield to the priority road",
   description: "A vehicle passes a give-way or stop sign or marking without letting priority-road traffic go first.",
   applies: [R52.i1, L44.a, R46.i2, L42.p1]}
- {id: SC-SIGNX-TURN-VS-STRAIGHT, tag: SIGNX, sim: null, identify: null, name: "Sign-controlled junction - turner against straight-ahead vehicle of equal standing",
   description: "Two vehicles of equal standing under the signs (both on the priority road, or both on the minor road) collide; one turns, the other goes straight.",
   applies: [R52.i3, R57.i1, R57.i2]}
- {id: SC-SIGNX-RIGHT-VS-OPPOSITE-LEFT, tag: SIGNX, sim: null, identify: null, name: "Sign-controlled junction - right-turner against opposite left-turner",
   description: "Two vehicles from opposite arms turn into the same road, one right and one left.",
   applies: [R52.i4]}
- {id: SC-UNCX-YIELD-TO-RIGHT, tag: UNCX, sim: null, identify: null, name: "Uncontrolled junction - failing to yield to traffic from the right",
   description: "At a junction with no lights, signs or markings, a vehicle does not give way to a vehicle coming from the road on its right.",
   applies: [R52.i2, L44.b, R46.i2]}
- {id: SC-UNCX-TURN-VS-STRAIGHT, tag: UNCX, sim: null, identify: null, name: "Uncontrolled junction - turner against straight-ahead vehicle",
   description: "At a junction with no control, a turning vehicle collides with a straight-ahead vehicle.",
   applies: [R52.i3, L44.b]}
- {id: SC-UNCX-RIGHT-VS-OPPOSITE-LEFT, tag: UNCX, sim: null, identify: null, name: "Uncontrolled junction - right-turner against opposite left-turner",
   description: "At a junction with no control, a right-turner collides with the opposite left-turner.",
   applies: [R52.i4, L44.b]}
- {id: SC-UNCX-PEDESTRIAN, tag: PEDX, sim: null, identify: null, name: "Uncontrolled junction - vehicle against pedestrian",
   description: "At a junction with no control, a vehicle strikes a pedestrian crossing the road.",
   applies: [L44.b, L47.p2, R75]}
- {id: SC-UNCX-QUEUE-ALTERNATE, tag: UNCX, sim: null, identify: null, name: "Uncontrolled junction with queues - going out of turn",
   description: "Queues meet at a junction without control and a vehicle goes out of turn instead of alternating.",
   applies: [L45.p2]}
- {id: SC-UNCX-LEFT-TURN-CORNER, tag: UNCX, sim: null, identify: null, name: "Uncontrolled junction - left turn cutting the corner",
   description: "A left-turner cuts the corner at a junction without lights and collides with a vehicle waiting on the side road.",
   applies: [R51.i3]}
- {id: SC-JUNCTION-BLOCKED, tag: QUEUE, sim: null, identify: null, name: "Vehicle enters a blocked junction",
   description: "A vehicle enters a junction while traffic ahead is blocked, is stuck in the box and is struck by cross traffic.",
   applies: [R53.p1, R53.p2]}
- {id: SC-UNCX-NIGHT-NO-WARNING, tag: LOWVIS, sim: null, identify: null, name: "Night - approaching an unsignalled junction without light warning",
   description: "At night a vehicle approaches a junction without lights without flashing its beams and collides with cross traffic.",
   applies: [R59.p1, R52.i2]}
- {id: SC-RBT-SIGNALLED-ENTRY, tag: RBT-IN, sim: null, identify: null, name: "Signalled roundabout - entering vehicle against vehicle in the ring",
   description: "At a roundabout with lights at its entries, an entering vehicle collides with a vehicle already in the ring.",
   applies: [R51.i2, L38]}
# ================================ following, queues, lane changes ==================================
- {id: SC-FOLLOW-REAR-END, tag: FOLLOW, sim: null, identify: null, name: "Rear-end collision with a moving vehicle ahead",
   description: "On an ordinary road section, the rear vehicle runs into the vehicle ahead in the same lane.",
   applies: [L43.p1, L42.p1]}
- {id: SC-FOLLOW-FRONT-REVERSING, tag: REV, sim: null, identify: null, name: "Vehicle ahead reverses into the following vehicle",
   description: "The vehicle ahead reverses into the vehicle behind it.",
   applies: [R50, L43.p1]}
- {id: SC-FOLLOW-FRONT-ROLLING-BACK, tag: SLOPE, sim: null, identify: null, name: "Vehicle ahead rolls back on a slope",
   description: "On an uphill queue the vehicle ahead rolls back into the vehicle behind.",
   applies: [R50, L43.p1]}
- {id: SC-FOLLOW-FRONT-UNLIT-AT-NIGHT, tag: LOWVIS, sim: null, identify: null, name: "Rear-end at night with the vehicle ahead unlit",
   description: "At night the vehicle ahead drives or stands without rear and position lights and is struck from behind.",
   applies: [L43.p1, R58]}
- {id: SC-FOLLOW-FRONT-STANDING-NO-WARNING, tag: BREAK, sim: null, identify: null, name: "Rear-end with a standing vehicle that gave no warning",
   description: "A broken-down vehicle stands on the carriageway without hazard lights or warning sign and is struck from behind.",
   applies: [L43.p1, L52, R60]}
- {id: SC-FOLLOW-HIGH-BEAM, tag: FOLLOW, sim: null, identify: null, name: "Following closely with high beam",
   description: "A following vehicle dazzles the vehicle ahead with high beam before a collision.",
   applies: [R58, L43.p1]}
- {id: SC-FOLLOW-WORK-VEHICLE, tag: WORK, sim: null, identify: null, name: "Collision with a working maintenance vehicle",
   description: "A vehicle runs into a road maintenance vehicle at work in a work zone.",
   applies: [L54.p1, R84, L43.p1]}
- {id: SC-QUEUE-CUT-IN, tag: QUEUE, sim: null, identify: null, name: "Cutting into a queue",
   description: "A vehicle weaves past and cuts into a stopped or slow queue and collides with a queued vehicle.",
   applies: [L45.p1, R53.p2, R44.p2]}
- {id: SC-QUEUE-PASS-VIA-OPPOSING-LANE, tag: QUEUE, sim: null, identify: null, name: "Passing a queue through the opposing lane",
   description: "A vehicle overtakes a queue by borrowing the opposing lane and collides head-on or when cutting back.",
   applies: [L45.p1, L35, L43.i2]}
- {id: SC-QUEUE-WAIT-ON-CROSSING, tag: QUEUE, sim: null, identify: null, name: "Waiting on a pedestrian crossing or grid area",
   description: "A queued vehicle waits on a pedestrian crossing or a yellow grid area and is involved in a collision there.",
   applies: [R53.p2]}
- {id: SC-LC-INTO-OCCUPIED-LANE, tag: LC, sim: null, identify: null, name: "Lane change into an occupied lane",
   description: "On a multi-lane road, a vehicle changes lanes into a lane where another vehicle is travelling and disturbs it.",
   applies: [R44.p2, R57.i1, R57.i2]}
- {id: SC-LC-BOTH-INTO-SAME-LANE, tag: LC, sim: null, identify: null, name: "Two vehicles change into the same lane at once",
   description: "Vehicles from the left and right lanes move into the middle lane at the same time.",
   applies: [R44.p2]}
- {id: SC-LC-ACROSS-SOLID-LINE, tag: LC, sim: null, identify: null, name: "Lane change across a solid line",
   description: "A vehicle changes lanes across a solid line or inside the guide lanes of a junction.",
   applies: [R44.p2, R51.i1]}
- {id: SC-LC-SLOW-IN-FAST-LANE, tag: LC, sim: null, identify: null, name: "Slow vehicle holding the fast lane",
   description: "A vehicle too slow for the left (fast) lane holds it and is struck by a faster vehicle.",
   applies: [R44.p1, L43.p1]}
- {id: SC-LC-INTO-DEDICATED-LANE, tag: DLANE, sim: null, identify: null, name: "Non-entitled vehicle in a dedicated lane",
   description: "A vehicle not entitled to a bus or dedicated lane drives in it and collides with an entitled vehicle.",
   applies: [L37, R44.p2]}
# ================================ overtaking and merging =========================================
- {id: SC-OVT-AHEAD-TURNING-LEFT, tag: OVT, sim: null, identify: null, name: "Overtaking a vehicle that is turning left or making a U-turn",
   description: "A vehicle overtakes another that is turning left, making a U-turn or itself overtaking.",
   applies: [L43.i1, R57.i1]}
- {id: SC-OVT-ONCOMING, tag: OVT, sim: null, identify: null, name: "Overtaking into oncoming traffic",
   description: "A vehicle overtakes where it may meet oncoming traffic and collides head-on or when cutting back.",
   applies: [L43.i2, L35]}
- {id: SC-OVT-EMERGENCY-VEHICLE, tag: EMV, sim: null, identify: null, name: "Overtaking an emergency vehicle on duty",
   description: "A vehicle overtakes a police car, fire engine, ambulance or rescue vehicle on an urgent task.",
   applies: [L43.i3, L53.p1]}
- {id: SC-OVT-FORBIDDEN-PLACE, tag: OVT, sim: null, identify: null, name: "Overtaking where it is forbidden (crossing, junction, bridge, bend, slope, tunnel)",
   description: "A vehicle overtakes on a rail crossing, intersection, narrow bridge, sharp bend, steep slope, tunnel, pedestrian crossing or busy urban section.",
   applies: [L43.i4]}
- {id: SC-OVT-ON-THE-RIGHT, tag: OVT, sim: null, identify: null, name: "Overtaking on the right",
   description: "A vehicle passes another on its right and collides with it.",
   applies: [R47.a]}
- {id: SC-OVT-CUT-BACK-IN, tag: OVT, sim: null, identify: null, name: "Cutting back in too soon after overtaking",
   description: "The overtaker returns to the lane before leaving a safe gap and is struck by the overtaken vehicle.",
   applies: [R47.a, R57.i2]}
- {id: SC-OVT-OVERTAKEN-SPEEDS-UP, tag: OVT, sim: null, identify: null, name: "Overtaken vehicle speeds up or does not keep right",
   description: "On a road with one lane each way, the vehicle being overtaken speeds up or blocks the overtaker.",
   applies: [R47.b, R47.a]}
- {id: SC-MERGE-LANE-DROP, tag: MERGE, sim: null, identify: null, name: "Lane drop - failing to merge alternately",
   description: "Where lanes reduce with a queue, a vehicle forces in out of turn instead of one vehicle from each lane alternately.",
   applies: [R53.p3, L45.p2, R44.p2]}
# ================================ meeting, U-turns, reversing ====================================
- {id: SC-MEET-NO-CENTRE-LINE, tag: MEET, sim: null, identify: null, name: "Meeting oncoming traffic on a road without a centre line",
   description: "Two vehicles meet on a road without a centre line or divider and collide over the middle of the road.",
   applies: [R48.i1, L35, R45.i1]}
- {id: SC-MEET-OBSTACLE, tag: MEET, sim: null, identify: null, name: "Meeting at an obstacle",
   description: "Two vehicles meet where an obstacle narrows one side of the road.",
   applies: [R48.i2]}
- {id: SC-MEET-NARROW-SLOPE, tag: SLOPE, sim: null, identify: null, name: "Meeting on a narrow slope",
   description: "An uphill and a downhill vehicle meet on a narrow slope.",
   applies: [R48.i3]}
- {id: SC-MEET-MOUNTAIN-ROAD, tag: MTN, sim: null, identify: null, name: "Meeting on a narrow mountain road",
   description: "Two vehicles meet on a narrow mountain road, one on the mountain side.",
   applies: [R48.i4]}
- {id: SC-MEET-NIGHT-DAZZLE, tag: LOWVIS, sim: null, identify: null, name: "Meeting at night with high beam",
   description: "At night a vehicle keeps high beam when meeting oncoming traffic and dazzles it.",
   applies: [R48.i5, R58]}
- {id: SC-WRONG-WAY, tag: MEET, sim: null, identify: null, name: "Driving on the wrong side of the road",
   description: "A vehicle drives in the opposing half of the road or against the direction of traffic.",
   applies: [L35]}
- {id: SC-UTURN-BANNED, tag: UTURN, sim: null, identify: null, name: "U-turn where it is banned",
   description: "A vehicle makes a U-turn where signs or markings forbid it or at a dangerous place.",
   applies: [R49.p1]}
- {id: SC-UTURN-IMPEDING, tag: UTURN, sim: null, identify: null, name: "U-turn impeding other traffic",
   description: "A permitted U-turn impedes vehicles or pedestrians and a collision follows.",
   applies: [R49.p2, R46.i2, R57.i1]}
- {id: SC-REV-REVERSING, tag: REV, sim: null, identify: null, name: "Reversing into another road user",
   description: "A reversing vehicle that did not check behind strikes another road user.",
   applies: [R50]}
# ================================ hazardous locations ===========================================
- {id: SC-CURVE-SPEED, tag: CURVE, sim: null, identify: null, name: "Sharp bend taken too fast",
   description: "A vehicle takes a sharp bend above 30 km/h or without warning and collides.",
   applies: [R46.i1, L42.p2, R59.p2]}
- {id: SC-SLOPE-DOWNHILL, tag: SLOPE, sim: null, identify: null, name: "Steep downhill too fast or coasting",
   description: "A vehicle goes down a steep slope above 30 km/h or coasting in neutral.",
   applies: [R46.i2, R62.i4]}
- {id: SC-BRIDGE-NARROW, tag: BRIDGE, sim: null, identify: null, name: "Narrow bridge",
   description: "A collision on a narrow bridge after speeding or overtaking on it.",
   applies: [R46.i1, L43.i4]}
- {id: SC-BRIDGE-FLOODED, tag: BRIDGE, sim: null, identify: null, name: "Flooded road or bridge",
   description: "A vehicle drives onto a flooded road or bridge without stopping to check.",
   applies: [R64]}
- {id: SC-TUNNEL, tag: TUNNEL, sim: null, identify: null, name: "Tunnel - overtaking or unlit",
   description: "A collision in a tunnel after overtaking there or driving without lamps.",
   applies: [L43.i4, R58]}
- {id: SC-RAIL-CROSSING-SIGNAL, tag: RAIL, sim: null, identify: null, name: "Level crossing - crossing against the signal",
   description: "A vehicle crosses the railway against a red signal or the attendant's stop.",
   applies: [L46, R43]}
- {id: SC-RAIL-CROSSING-UNATTENDED, tag: RAIL, sim: null, identify: null, name: "Unattended level crossing",
   description: "At an unattended crossing a vehicle does not slow down, look and make sure it is safe.",
   applies: [L46, R46.i1]}
- {id: SC-RAIL-CROSSING-OVERSIZE, tag: RAIL, sim: null, identify: null, name: "Oversize load at a level crossing",
   description: "A vehicle with an oversize load uses a level crossing outside the place and time the railway set.",
   applies: [R65]}
# ================================ pedestrians ===================================================
- {id: SC-PEDX-CROSSWALK, tag: PEDX, sim: null, identify: null, name: "Pedestrian struck on a pedestrian crossing",
   description: "A vehicle does not slow down and stop for a pedestrian on a crossing.",
   applies: [L47.p1, R75]}
- {id: SC-PEDX-UNSIGNALLED-ROAD, tag: PEDX, sim: null, identify: null, name: "Pedestrian crossing a road without signals",
   description: "A pedestrian crosses a road without signals away from a crossing and is struck.",
   applies: [L47.p2, R75]}
- {id: SC-PEDX-COMPOUND, tag: PEDX, sim: null, identify: null, name: "Pedestrian struck inside a compound or residential estate",
   description: "A vehicle inside a compound or estate does not drive slowly and give way to a pedestrian.",
   applies: [R67]}
# ================================ stopping, breakdowns ===========================================
- {id: SC-STOP-DOOR-OPENING, tag: STOP, sim: null, identify: null, name: "Door opened into traffic",
   description: "A door of a stopped vehicle is opened into the path of a vehicle or cyclist.",
   applies: [R63.i4, R77.i2, R77.i3]}
- {id: SC-STOP-NO-STOPPING-ZONE, tag: STOP, sim: null, identify: null, name: "Vehicle stopped in a no-stopping section",
   description: "A vehicle stopped where stopping is forbidden is struck.",
   applies: [R63.i1, L56.p1, L43.p1]}
- {id: SC-STOP-NEAR-HAZARD, tag: STOP, sim: null, identify: null, name: "Vehicle stopped within 50 m of a junction, bend or bridge",
   description: "A vehicle stopped at or within 50 m of a junction, rail crossing, sharp bend, narrow road, bridge, slope or tunnel is struck.",
   applies: [R63.i2, L56.p1, L43.p1]}
- {id: SC-STOP-NEAR-FACILITY, tag: STOP, sim: null, identify: null, name: "Vehicle stopped by a bus stop, fuel station or hydrant",
   description: "A vehicle stopped within 30 m of a bus stop, first-aid or fuel station, hydrant or fire station is involved.",
   applies: [R63.i3, L56.p1]}
- {id: SC-STOP-KERBSIDE, tag: STOP, sim: null, identify: null, name: "Badly placed kerbside stop",
   description: "A vehicle stops away from the right kerb or lingers, obstructing traffic.",
   applies: [R63.i5, L56.p2]}
- {id: SC-STOP-BUS-OUTSIDE-STOP, tag: STOP, sim: null, identify: null, name: "Bus stopping outside a bus stop",
   description: "A city bus stops outside its stop to set down passengers.",
   applies: [R63.i6]}
- {id: SC-STOP-MOVING-OFF, tag: STOP, sim: null, identify: null, name: "Moving off from the kerb into traffic",
   description: "A vehicle pulls out from a stopping place without signalling and collides with passing traffic.",
   applies: [R57.i1, L22.p1]}
- {id: SC-BREAK-NO-WARNING, tag: BREAK, sim: null, identify: null, name: "Broken-down vehicle without warnings",
   description: "A broken-down vehicle shows no hazard lights or warning sign and is struck.",
   applies: [L52, R60, L43.p1]}
- {id: SC-BREAK-EXPRESSWAY, tag: XWY, sim: null, identify: null, name: "Breakdown on an expressway",
   description: "A vehicle broken down on an expressway without a warning sign 150 m behind is struck.",
   applies: [L68.p1, R82.i1, L43.p1]}
- {id: SC-BREAK-TOWING, tag: BREAK, sim: null, identify: null, name: "Towing a broken-down vehicle",
   description: "A tow combination that breaks the towing rules is involved in a collision.",
   applies: [R61.i5, R46.i5, L68.p2]}
# ================================ special vehicles ===============================================
- {id: SC-EMV-NOT-YIELDED, tag: EMV, sim: null, identify: null, name: "Not yielding to an emergency vehicle on duty",
   description: "A vehicle does not give way to an emergency vehicle on duty with siren and lights.",
   applies: [L53.p1]}
- {id: SC-EMV-OFF-DUTY, tag: EMV, sim: null, identify: null, name: "Emergency vehicle off duty using priority",
   description: "An emergency vehicle not on an urgent task uses siren and lights and claims priority.",
   applies: [L53.p2]}
- {id: SC-WORK-ZONE, tag: WORK, sim: null, identify: null, name: "Work zone",
   description: "A vehicle passes a work zone too fast or without heed and collides.",
   applies: [R84, L54.p1]}
- {id: SC-WORK-SWEEPER-WRONG-WAY, tag: WORK, sim: null, identify: null, name: "Sweeper or sprinkler driving against traffic",
   description: "A sweeper or sprinkler vehicle drives against the flow and collides.",
   applies: [L54.p2, L35]}
# ================================ expressways ====================================================
- {id: SC-XWY-RAMP-JOIN, tag: XWY-IN, sim: null, identify: null, name: "Joining an expressway from the ramp",
   description: "A vehicle joining from the acceleration lane disturbs a mainline vehicle.",
   applies: [R79.p1, R57.i1, R82.i2]}
- {id: SC-XWY-EXIT, tag: XWY-OUT, sim: null, identify: null, name: "Leaving an expressway",
   description: "A vehicle leaving the expressway cuts across lanes late instead of using the deceleration lane.",
   applies: [R79.p2, R57.i2]}
- {id: SC-XWY-FOLLOWING, tag: XWY, sim: null, identify: null, name: "Expressway rear-end with too short a gap",
   description: "On an expressway a vehicle follows closer than 100 m (or 50 m) and runs into the vehicle ahead.",
   applies: [R80, L43.p1]}
- {id: SC-XWY-LOW-VISIBILITY, tag: XWY, sim: null, identify: null, name: "Expressway in fog or low visibility",
   description: "On an expressway with visibility under 200, 100 or 50 m, a vehicle is too fast or too close.",
   applies: [R81.i1, R81.i2, R81.i3, R58]}
- {id: SC-XWY-PROHIBITED-MANOEUVRE, tag: XWY, sim: null, identify: null, name: "Reversing, wrong way, U-turn or straddling on an expressway",
   description: "On an expressway a vehicle reverses, drives the wrong way, turns through the median, stops in a lane or straddles lane lines.",
   applies: [R82.i1, R82.i3]}
- {id: SC-XWY-EMERGENCY-LANE, tag: XWY, sim: null, identify: null, name: "Driving in the emergency lane",
   description: "A vehicle drives or stops in the emergency lane without an emergency.",
   applies: [R82.i4]}
- {id: SC-XWY-SPEED-BAND, tag: XWY, sim: null, identify: null, name: "Too fast or too slow for the expressway lane",
   description: "A vehicle drives above the expressway maximum or below its lane's minimum speed.",
   applies: [R78]}
- {id: SC-XWY-BARRED-USER, tag: XWY, sim: null, identify: null, name: "Barred road user on an expressway",
   description: "A pedestrian, cyclist, tractor or slow vehicle on an expressway is involved in a collision.",
   applies: [L67, L55]}
- {id: SC-XWY-INTERCEPTION, tag: XWY, sim: null, identify: null, name: "Stopping vehicles on an expressway",
   description: "Someone stops vehicles on the expressway mainline for a check.",
   applies: [L69]}
# ================================ visibility, lanes, any =========================================
- {id: SC-LOWVIS-NIGHT-OR-WEATHER, tag: LOWVIS, sim: null, identify: null, name: "Night or bad weather - too fast or unlit",
   description: "At night or in rain, snow, fog, dust or hail, a vehicle does not slow down or use its lamps.",
   applies: [L42.p2, R58]}
- {id: SC-LOWVIS-FOG-UNDER-50M, tag: LOWVIS, sim: null, identify: null, name: "Visibility under 50 m",
   description: "In fog, rain, snow, dust or hail with visibility within 50 m, a vehicle exceeds 30 km/h.",
   applies: [R46.i3, R58]}
- {id: SC-LOWVIS-ICE-SNOW-MUD, tag: LOWVIS, sim: null, identify: null, name: "Icy, snowy or muddy road",
   description: "On an icy, snowy or muddy road, a vehicle exceeds 30 km/h.",
   applies: [R46.i4, L42.p2]}
- {id: SC-DLANE-WRONG-ROAD-PART, tag: DLANE, sim: null, identify: null, name: "Road user outside its part of the road",
   description: "A motor vehicle in the non-motor lane, or a cyclist in the motor lane, collides with an entitled user.",
   applies: [L36, L57]}
- {id: SC-DLANE-EBIKE-SPEED, tag: DLANE, sim: null, identify: null, name: "E-bike above 15 km/h in the non-motor lane",
   description: "An e-bike or mobility cart above 15 km/h in the non-motor lane collides.",
   applies: [L58]}
- {id: SC-DLANE-CYCLIST-BORROWS-MOTOR-LANE, tag: DLANE, sim: null, identify: null, name: "Cyclist borrowing the motor lane around an obstruction",
   description: "A cyclist whose lane is occupied borrows the motor lane and is struck by a motor vehicle that did not yield.",
   applies: [R70.p2]}
- {id: SC-ANY-SPEEDING, tag: ANY, sim: null, identify: null, name: "Speeding",
   description: "A party exceeded the posted or default speed limit before the collision.",
   applies: [L42.p1, R45.i1, R45.i2]}
- {id: SC-ANY-IMPAIRED-DRIVER, tag: ANY, sim: null, identify: null, name: "Drunk, drugged or fatigued driver",
   description: "A driver under the influence of alcohol or drugs, or over-tired, is involved in a collision.",
   applies: [L22.p2, R62.i7]}
- {id: SC-ANY-DISTRACTED-DRIVER, tag: ANY, sim: null, identify: null, name: "Distracted driver or blocked view",
   description: "A driver using a hand-held phone or with a view blocked by hanging items is involved in a collision.",
   applies: [R62.i3, R62.i2]}
- {id: SC-ANY-DEFECTIVE-VEHICLE, tag: ANY, sim: null, identify: null, name: "Defective or insecure vehicle",
   description: "A vehicle with a safety defect, or driven with doors open, is involved in a collision.",
   applies: [L21, R62.i1]}
- {id: SC-ANY-OVERLOAD, tag: ANY, sim: null, identify: null, name: "Overloaded vehicle",
   description: "A vehicle over its rated load or loading dimensions is involved in a collision.",
   applies: [L48, R54]}
- {id: SC-ANY-PASSENGERS, tag: ANY, sim: null, identify: null, name: "Passengers over capacity or unrestrained",
   description: "A vehicle carrying too many people, or people in a cargo bed, or without belts or helmets, is involved in a collision.",
   applies: [L49, R55.i2, L51]}
- {id: SC-ANY-FLED-SCENE, tag: ANY, sim: null, identify: null, name: "A party fled the scene or destroyed evidence",
   description: "After the collision a party leaves the scene, or damages or fakes the scene.",
   applies: [L70.p1, P61.i1, P61.i2]}
- {id: SC-ANY-DELIBERATE, tag: ANY, sim: null, identify: null, name: "Deliberate collision",
   description: "One party caused the collision on purpose.",
   applies: [P60.p2]}
