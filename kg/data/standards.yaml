# Applicable Standards: one rule for assigning responsibility, each citing article and item.
# role:
#   right_of_way  - a duty whose breach causes the collision (yielding, keeping distance, lane change)
#   contributory  - a duty whose breach adds to the fault but seldom causes it alone (speed, lamps)
#   override      - conduct that makes the party fully responsible (fleeing, destroying evidence)
#   grading       - turns the breaches of both parties into a PRC grade (AHP Art. 60-61); evaluated
#                   with self = the ego, after every duty standard of the scene
# condition: in the KG condition language (kg/README.md). For duty standards it says when the party
# bound to `self` breached the duty; it is evaluated once for each party. Facts are three-valued:
# an unknown fact never establishes a breach.
schema: road/trkg-standards
version: 1
items:
# ===================================== RTSL general duties ======================================
- id: L21
  name: Drive only a vehicle that is safe and has been checked
  term_zh: 出车前安全检查
  duty: Before driving, the driver checks the vehicle's safety; no driving a vehicle with missing safety equipment or defective parts.
  at_fault: the party driving a defective vehicle
  role: contributory
  cites: [{article: RTSL-21, paragraph: 1}]
  requires: [RAI-vehicle-defect]
  condition: {eq: [self.vehicle_defect, true]}
- id: L22.p1
  name: Drive safely and courteously (general duty of care)
  term_zh: 安全文明驾驶
  duty: Drivers obey the traffic law and drive safely and courteously. It is the catch-all duty when no specific rule decides a conflict; a party that was moving into the collision failed to secure safety.
  at_fault: the party whose unsafe driving caused the crash
  role: right_of_way
  cites: [{article: RTSL-22, paragraph: 1}]
  requires: [RAI-moving, RAI-speed]
  condition: {eq: [self.moving, true]}
- id: L22.p2
  name: No driving after drinking, taking drugs, or when over-tired
  term_zh: 禁止驾驶情形
  duty: No driving after drinking alcohol or taking controlled drugs, with an illness that impairs driving, or when over-tired.
  at_fault: the impaired driver (aggravating)
  role: contributory
  cites: [{article: RTSL-22, paragraph: 2}]
  requires: [RAI-alcohol-drugs, RAI-fatigue]
  condition: {any: [{eq: [self.alcohol_or_drugs, true]}, {eq: [self.fatigued, true]}]}
- id: L35
  name: Keep to the right
  term_zh: 右侧通行
  duty: Motor and non-motor vehicles keep to the right-hand side of the road.
  at_fault: a vehicle in the opposing half or driving the wrong way
  role: right_of_way
  cites: [{article: RTSL-35, paragraph: 1}]
  requires: [RAI-wrong-way, RAI-origin-arm, RAI-marking-crossed]
  condition: {eq: [self.driving_against_traffic, true]}
- id: L36
  name: Keep to your own part of the road (motor lane, non-motor lane, footway)
  term_zh: 分道通行
  duty: Where the road is divided into motor lanes, non-motor lanes and footway, each kind of road user keeps to its own part.
  at_fault: the road user outside its own part of the road
  role: right_of_way
  cites: [{article: RTSL-36, paragraph: 1}]
  requires: [RAI-party-type, RAI-lane-type, RAI-entitled-to-lane]
  condition: {eq: [self.entitled_to_lane, false]}
- id: L37
  name: Only designated vehicles in a dedicated lane
  term_zh: 专用车道
  duty: Only the designated vehicles may drive in a dedicated lane; other vehicles may not enter it.
  at_fault: a non-entitled vehicle in the dedicated lane
  role: right_of_way
  cites: [{article: RTSL-37, paragraph: 1}]
  requires: [RAI-lane-type, RAI-entitled-to-lane, RAI-vehicle-class]
  condition: {all: [{in: [self.lane_type, [bus_only, dedicated]]}, {eq: [self.entitled_to_lane, false]}]}
- id: L38
  name: Obey traffic signals and police directions
  term_zh: 按交通信号通行
  duty: Vehicles and pedestrians follow the traffic signals; a police officer's directions on the spot take precedence; where there are no signals, pass only as safety and flow allow.
  at_fault: the party that disobeyed the signal or the police officer
  role: right_of_way
  cites: [{article: RTSL-38, paragraph: 1}]
  requires: [RAI-signal-aspect, RAI-police-direction-disobeyed]
  condition: {any: [{eq: [self.signal_aspect, red]}, {eq: [self.disobeyed_police_direction, true]}]}
# ========================================= speed ================================================
- id: L42.p1
  name: Do not exceed the posted speed limit
  term_zh: 限速
  duty: A motor vehicle never exceeds the maximum speed shown by signs and markings, and keeps a safe speed where none is posted.
  at_fault: the speeding party (usually a contributory fault)
  role: contributory
  cites: [{article: RTSL-42, paragraph: 1}]
  requires: [RAI-speed, RAI-speed-limit, RAI-over-speed-limit]
  condition: {eq: [self.over_speed_limit, true]}
- id: L42.p2
  name: Slow down at night, on hazardous sections and in bad weather
  term_zh: 降低行驶速度
  duty: At night, on dangerous sections, and in dust, hail, rain, snow, fog or ice, the driver lowers the speed.
  at_fault: the party driving too fast for the conditions
  role: contributory
  cites: [{article: RTSL-42, paragraph: 2}]
  requires: [RAI-speed, RAI-night, RAI-weather, RAI-road-surface, RAI-speed-limit]
  condition: {all: [{any: [{eq: [collision.night, true]}, {in: [collision.weather, [rain, snow, fog, dust, hail]]}, {in: [collision.road_surface, [icy, snowy]]}]}, {ge: [self.speed_kmh, {fact: self.speed_limit_kmh}]}]}
- id: R45.i1
  name: At most 30 km/h urban, 40 km/h highway on roads without a centre line
  term_zh: 无中心线道路限速
  duty: Where no limit is posted, on a road without a centre line, at most 30 km/h on urban roads and 40 km/h on highways.
  at_fault: the speeding party
  role: contributory
  cites: [{article: IR-45, paragraph: 1, item: 1}]
  requires: [RAI-speed, RAI-centre-line, RAI-urban-road]
  condition: {all: [{eq: [collision.road_has_centre_line, false]}, {any: [{all: [{eq: [collision.urban_road, true]}, {gt: [self.speed_kmh, 30]}]}, {all: [{eq: [collision.urban_road, false]}, {gt: [self.speed_kmh, 40]}]}]}]}
- id: R45.i2
  name: At most 50 km/h urban, 70 km/h highway with one lane each way
  term_zh: 单车道道路限速
  duty: Where no limit is posted, on a road with one motor lane in each direction, at most 50 km/h on urban roads and 70 km/h on highways.
  at_fault: the speeding party
  role: contributory
  cites: [{article: IR-45, paragraph: 1, item: 2}]
  requires: [RAI-speed, RAI-single-lane-each-way, RAI-urban-road]
  condition: {all: [{eq: [collision.single_lane_each_way, true]}, {any: [{all: [{eq: [collision.urban_road, true]}, {gt: [self.speed_kmh, 50]}]}, {all: [{eq: [collision.urban_road, false]}, {gt: [self.speed_kmh, 70]}]}]}]}
- id: R46.i1
  name: 30 km/h at rail crossings, sharp bends, narrow roads and narrow bridges
  term_zh: 三十公里限速（道口、急弯、窄路、窄桥）
  duty: At most 30 km/h when entering or leaving a non-motor lane, and on rail crossings, sharp bends, narrow roads and narrow bridges.
  at_fault: the speeding party
  role: contributory
  cites: [{article: IR-46, paragraph: 1, item: 1}]
  requires: [RAI-speed, RAI-location-type]
  condition: {all: [{in: [collision.location_type, [rail_crossing, sharp_bend, narrow_road, narrow_bridge]]}, {gt: [self.speed_kmh, 30]}]}
- id: R46.i2
  name: 30 km/h when turning, making a U-turn or going down a steep slope
  term_zh: 三十公里限速（转弯、掉头、下陡坡）
  duty: At most 30 km/h when making a U-turn, turning, or going down a steep slope.
  at_fault: the speeding turner (contributory)
  role: contributory
  cites: [{article: IR-46, paragraph: 1, item: 2}]
  requires: [RAI-speed, RAI-turn, RAI-region]
  condition: {all: [{in: [self.turn, [left, right, u_turn]]}, {eq: [self.region, junction]}, {gt: [self.speed_kmh, 30]}]}
- id: R46.i3
  name: 30 km/h in fog, rain, snow, dust or hail with visibility within 50 m
  term_zh: 三十公里限速（能见度50米以内）
  duty: At most 30 km/h in fog, rain, snow, dust or hail when visibility is 50 m or less.
  at_fault: the speeding party
  role: contributory
  cites: [{article: IR-46, paragraph: 1, item: 3}]
  requires: [RAI-speed, RAI-visibility, RAI-weather]
  condition: {all: [{le: [collision.visibility_m, 50]}, {gt: [self.speed_kmh, 30]}]}
- id: R46.i4
  name: 30 km/h on icy, snowy or muddy roads
  term_zh: 三十公里限速（冰雪泥泞）
  duty: At most 30 km/h on icy, snowy or muddy roads.
  at_fault: the speeding party
  role: contributory
  cites: [{article: IR-46, paragraph: 1, item: 4}]
  requires: [RAI-speed, RAI-road-surface]
  condition: {all: [{in: [collision.road_surface, [icy, snowy, muddy]]}, {gt: [self.speed_kmh, 30]}]}
- id: R46.i5
  name: 30 km/h when towing a broken-down vehicle
  term_zh: 三十公里限速（牵引故障车）
  duty: At most 30 km/h when towing a broken-down motor vehicle.
  at_fault: the speeding tow
  role: contributory
  cites: [{article: IR-46, paragraph: 1, item: 5}]
  requires: [RAI-speed, RAI-towing]
  condition: {all: [{in: [self.towing, [compliant, non_compliant]]}, {gt: [self.speed_kmh, 30]}]}
# ================================ following and overtaking ======================================
- id: L43.p1
  name: The rear vehicle keeps a distance that allows an emergency stop
  term_zh: 保持安全距离
  duty: In the same lane, the following vehicle keeps enough distance from the vehicle ahead to stop in an emergency. A rear-end collision shows that it did not, unless the vehicle ahead reversed or rolled back into it. A vehicle standing in one's lane (waiting, or the wreck of an earlier collision) is a vehicle ahead.
  at_fault: the rear vehicle in a rear-end collision
  role: right_of_way
  cites: [{article: RTSL-43, paragraph: 1, sentence: 1}]
  requires: [RAI-is-rear-party, RAI-ran-into-standing, RAI-same-stream, RAI-standing, RAI-reversing, RAI-reversed-into-other, RAI-same-lane, RAI-impact-side, RAI-gap]
  condition: {all: [{any: [{eq: [self.is_rear_party, true]}, {eq: [self.ran_into_standing_vehicle, true]}]}, {ne: [other.reversed_into_other, true]}]}
- id: L43.i1
  name: No overtaking a vehicle that is turning left, making a U-turn or overtaking
  term_zh: 不得超车（前车左转、掉头、超车）
  duty: Do not overtake when the vehicle ahead is turning left, making a U-turn or overtaking.
  at_fault: the overtaker
  role: right_of_way
  cites: [{article: RTSL-43, paragraph: 1, item: 1}]
  requires: [RAI-overtaking, RAI-turn, RAI-indicator]
  condition: {all: [{eq: [self.overtaking, true]}, {any: [{in: [other.turn, [left, u_turn]]}, {eq: [other.overtaking, true]}]}]}
- id: L43.i2
  name: No overtaking where oncoming traffic may be met
  term_zh: 不得超车（可能与对面来车会车）
  duty: Do not overtake when the overtaker may meet oncoming traffic.
  at_fault: the overtaker (head-on or cut-back collision)
  role: right_of_way
  cites: [{article: RTSL-43, paragraph: 1, item: 2}]
  requires: [RAI-overtaking, RAI-oncoming-traffic, RAI-marking-crossed]
  condition: {all: [{eq: [self.overtaking, true]}, {eq: [collision.oncoming_traffic, true]}]}
- id: L43.i3
  name: No overtaking an emergency vehicle on duty
  term_zh: 不得超越执行任务的特种车
  duty: Do not overtake a police car, fire engine, ambulance or engineering rescue vehicle on an urgent task.
  at_fault: the overtaker
  role: right_of_way
  cites: [{article: RTSL-43, paragraph: 1, item: 3}]
  requires: [RAI-overtaking, RAI-emergency-on-duty]
  condition: {all: [{eq: [self.overtaking, true]}, {eq: [other.emergency_on_duty, true]}]}
- id: L43.i4
  name: No overtaking at rail crossings, junctions, narrow bridges, bends, steep slopes, tunnels, crossings, busy sections
  term_zh: 不得超车（道口、路口、窄桥、弯道、陡坡、隧道、人行横道、繁华路段）
  duty: Do not overtake on rail crossings, intersections, narrow bridges, sharp bends, steep slopes, tunnels, pedestrian crossings or busy urban sections, where conditions do not permit it.
  at_fault: the overtaker
  role: right_of_way
  cites: [{article: RTSL-43, paragraph: 1, item: 4}]
  requires: [RAI-overtaking, RAI-location-type]
  condition: {all: [{eq: [self.overtaking, true]}, {in: [collision.location_type, [rail_crossing, intersection, roundabout, narrow_bridge, sharp_bend, steep_slope, tunnel, pedestrian_crossing, busy_section]]}]}
- id: R47.a
  name: Overtake on the left, with signals and a safe gap, and return only after a safe gap
  term_zh: 超车规范
  duty: The overtaker signals left in advance, flashes beams or sounds the horn, passes on the left after confirming enough safe distance, and returns with the right indicator only after opening a safe gap to the overtaken vehicle.
  at_fault: the overtaker (passing on the right, side-swipe, cutting back in)
  role: right_of_way
  cites: [{article: IR-47, paragraph: 1, sentence: 1}, {article: IR-47, paragraph: 1, sentence: 3}]
  requires: [RAI-overtaking, RAI-overtaking-side, RAI-returned-too-soon, RAI-indicator]
  condition: {all: [{eq: [self.overtaking, true]}, {any: [{eq: [self.overtaking_side, right]}, {eq: [self.returned_without_safe_gap, true]}]}]}
- id: R47.b
  name: The overtaken vehicle slows down and keeps right when it can
  term_zh: 让超车
  duty: On a road without a centre line or with one lane each way, a vehicle signalled by an overtaker slows down and keeps right when conditions permit.
  at_fault: the overtaken vehicle that sped up or blocked (secondary)
  role: contributory
  cites: [{article: IR-47, paragraph: 1, sentence: 2}]
  requires: [RAI-accelerated-when-overtaken, RAI-overtaking]
  condition: {all: [{eq: [other.overtaking, true]}, {eq: [self.accelerated_when_overtaken, true]}]}
- id: L45.p1
  name: Do not overtake a queue through another lane, nor cut into it
  term_zh: 不得借道超车或穿插
  duty: When the vehicle ahead stops in a queue or moves slowly, do not overtake by borrowing a lane or the opposing lane, and do not cut in between queued vehicles.
  at_fault: the queue jumper
  role: right_of_way
  cites: [{article: RTSL-45, paragraph: 1}]
  requires: [RAI-queue-ahead, RAI-cut-into-queue]
  condition: {all: [{eq: [self.queue_ahead, true]}, {eq: [self.cut_into_queue, true]}]}
- id: L45.p2
  name: Pass alternately where lanes reduce or at a queued uncontrolled junction
  term_zh: 依次交替通行
  duty: Where lanes reduce, or at an intersection without lights or police with a queue, vehicles pass alternately one by one.
  at_fault: the party that broke the alternation
  role: right_of_way
  cites: [{article: RTSL-45, paragraph: 2}]
  requires: [RAI-broke-alternation]
  condition: {eq: [self.broke_alternation, true]}
# ====================================== intersections ===========================================
- id: L44.a
  name: At an intersection, obey the lights, signs, markings or police
  term_zh: 按信号标志标线通过路口
  duty: A motor vehicle passes an intersection following the traffic lights, signs and markings, or the police officer's directions; at a sign-controlled junction the road user facing the give-way or stop sign lets the priority road go first.
  at_fault: the party that passed against the control of the junction
  role: right_of_way
  cites: [{article: RTSL-44, paragraph: 1, sentence: 1}]
  requires: [RAI-on-priority-road, RAI-junction-control, RAI-signal-aspect]
  condition: {any: [{all: [{eq: [collision.junction_control, signs]}, {eq: [self.on_priority_road, false]}, {eq: [other.on_priority_road, true]}]}, {all: [{eq: [collision.junction_control, signals]}, {eq: [self.signal_aspect, red]}]}]}
- id: L44.b
  name: At an uncontrolled intersection, slow down and let pedestrians and priority vehicles go first
  term_zh: 无控制路口减速让行
  duty: At an intersection without lights, signs, markings or police, slow down and let pedestrians and vehicles with priority go first.
  at_fault: the party without priority that failed to yield
  role: right_of_way
  cites: [{article: RTSL-44, paragraph: 1, sentence: 2}]
  requires: [RAI-junction-control, RAI-other-from-right, RAI-party-type, RAI-turn]
  condition: {all: [{eq: [collision.junction_control, none]}, {any: [{eq: [other.party_type, pedestrian]}, {eq: [self.other_approached_from_right, true]}, {all: [{in: [self.turn, [left, right]]}, {eq: [other.turn, straight]}]}]}]}
- id: R52.i1
  name: At a sign-controlled junction, the party without priority yields to the priority road
  term_zh: 让优先通行的一方先行
  duty: At a junction without lights or police but controlled by signs or markings, let the side with priority (the priority road) go first.
  at_fault: the party on the non-priority road (full if the other was lawful)
  role: right_of_way
  cites: [{article: IR-52, paragraph: 1, item: 1}]
  requires: [RAI-on-priority-road, RAI-lane-priority, RAI-origin-arm, RAI-turn, RAI-entered-first]
  condition: {all: [{eq: [self.on_priority_road, false]}, {eq: [other.on_priority_road, true]}]}
- id: R52.i2
  name: At an unmarked junction, stop and look, and yield to traffic from the right
  term_zh: 让右方道路来车先行
  duty: At a junction without lights, police, signs or markings, stop and look before entering and let vehicles coming from the road on the right go first.
  at_fault: the party that had the other on its right
  role: right_of_way
  cites: [{article: IR-52, paragraph: 1, item: 2}]
  requires: [RAI-other-from-right, RAI-junction-control, RAI-origin-arm]
  condition: {all: [{eq: [collision.junction_control, none]}, {eq: [self.other_approached_from_right, true]}]}
- id: R52.i3
  name: At a junction without lights, the turning vehicle yields to the straight-ahead vehicle
  term_zh: 转弯的机动车让直行的车辆先行
  duty: At a junction without lights or police, a turning motor vehicle lets straight-ahead vehicles go first. Between a priority road and a minor road the priority signs decide first (item 1); the rule decides between parties of equal standing.
  at_fault: the turning vehicle
  role: right_of_way
  cites: [{article: IR-52, paragraph: 1, item: 3}]
  requires: [RAI-turn, RAI-on-priority-road, RAI-origin-arm]
  condition: {all: [{in: [self.turn, [left, right, u_turn]]}, {eq: [other.turn, straight]}, {eq: [self.on_priority_road, {fact: other.on_priority_road}]}]}
- id: R52.i4
  name: At a junction without lights, a right-turner yields to an opposite left-turner
  term_zh: 相对方向行驶的右转弯的机动车让左转弯的车辆先行
  duty: At a junction without lights or police, a right-turning vehicle lets the left-turning vehicle coming from the opposite direction go first.
  at_fault: the right-turner
  role: right_of_way
  cites: [{article: IR-52, paragraph: 1, item: 4}]
  requires: [RAI-turn, RAI-approach-relation, RAI-destination-arm]
  condition: {all: [{eq: [self.turn, right]}, {eq: [other.turn, left]}, {eq: [collision.approach_relation, opposite]}]}
- id: R51.i1
  name: Use the guide lane for your direction at a signalled junction
  term_zh: 按导向车道行驶
  duty: At a signalled junction with guide lanes, enter the guide lane that matches the intended direction, and do not change lanes inside the solid guide lines.
  at_fault: the vehicle turning from the wrong lane or changing lanes across guide lines
  role: right_of_way
  cites: [{article: IR-51, paragraph: 1, item: 1}]
  requires: [RAI-guide-lane-matches, RAI-marking-crossed]
  condition: {any: [{eq: [self.guide_lane_matches_movement, false]}, {eq: [self.marking_crossed, guide_line]}]}
- id: R51.i2
  name: A vehicle about to enter a roundabout yields to vehicles already in it
  term_zh: 准备进入环形路口的让已在路口内的机动车先行
  duty: A vehicle about to enter a roundabout lets the vehicles already in the roundabout (circulating on the ring or leaving it) go first. Item 2 applies at signalled junctions and, through the opening of Art. 52, at junctions without lights.
  at_fault: the entering vehicle
  role: right_of_way
  cites: [{article: IR-51, paragraph: 1, item: 2}, {article: IR-52, paragraph: 1, sentence: 1}]
  requires: [RAI-entering-roundabout, RAI-in-roundabout, RAI-region, RAI-origin-arm, RAI-entered-first]
  condition: {all: [{eq: [self.entering_roundabout, true]}, {eq: [other.in_roundabout, true]}]}
- id: R51.i3
  name: Turn left on the left side of the junction centre, with the indicator on
  term_zh: 靠路口中心点左侧转弯
  duty: When turning left, pass on the left side of the junction centre point, signal the turn, and use low beam at night. Also applies through Art. 52 at junctions without lights.
  at_fault: a left-turner cutting the corner or turning wide
  role: right_of_way
  cites: [{article: IR-51, paragraph: 1, item: 3}, {article: IR-52, paragraph: 1, sentence: 1}]
  requires: [RAI-turn, RAI-left-turn-inside-centre, RAI-indicator]
  condition: {all: [{eq: [self.turn, left]}, {eq: [self.left_turn_passed_left_of_centre, false]}]}
- id: R51.i4
  name: On a go signal, pass in order
  term_zh: 遇放行信号依次通过
  duty: When the signal permits passage, vehicles pass one after the other in order.
  at_fault: the vehicle jumping the order
  role: right_of_way
  cites: [{article: IR-51, paragraph: 1, item: 4}]
  requires: [RAI-signal-aspect, RAI-cut-into-queue]
  condition: {all: [{in: [self.signal_aspect, [green, green_arrow]]}, {eq: [self.cut_into_queue, true]}]}
- id: R51.i5
  name: On a stop signal, stop behind the stop line
  term_zh: 遇停止信号停在停止线以外
  duty: When the signal says stop, stop in turn behind the stop line, or outside the junction where there is no line.
  at_fault: the vehicle over the stop line
  role: right_of_way
  cites: [{article: IR-51, paragraph: 1, item: 5}]
  requires: [RAI-signal-aspect, RAI-in-conflict-zone, RAI-moving]
  condition: {all: [{in: [self.signal_aspect, [red, red_arrow]]}, {eq: [self.in_conflict_zone, true]}, {eq: [self.moving, false]}]}
- id: R51.i6
  name: A right-turner waits behind a same-lane vehicle that is waiting for the signal
  term_zh: 右转弯依次停车等候
  duty: A right-turning vehicle behind a vehicle in the same lane that is waiting for the go signal stops and waits in turn.
  at_fault: the right-turner who squeezed past
  role: right_of_way
  cites: [{article: IR-51, paragraph: 1, item: 6}]
  requires: [RAI-turn, RAI-queue-ahead, RAI-cut-into-queue]
  condition: {all: [{eq: [self.turn, right]}, {eq: [self.queue_ahead, true]}, {eq: [self.cut_into_queue, true]}]}
- id: R51.i7
  name: Without arrow lights, turners yield to straight traffic and pedestrians; right-turners yield to opposite left-turners
  term_zh: 无方向指示信号灯路口转弯让直行
  duty: At a signalled junction without direction arrows, turning vehicles let straight-ahead vehicles and pedestrians go first, and an opposite right-turner lets the left-turner go first.
  at_fault: the turner, or the right-turner against an opposite left-turner
  role: right_of_way
  cites: [{article: IR-51, paragraph: 1, item: 7}]
  requires: [RAI-turn, RAI-approach-relation, RAI-junction-control, RAI-party-type]
  condition: {all: [{eq: [collision.junction_control, signals]}, {any: [{all: [{in: [self.turn, [left, right]]}, {eq: [other.turn, straight]}]}, {all: [{in: [self.turn, [left, right]]}, {eq: [other.party_type, pedestrian]}]}, {all: [{eq: [self.turn, right]}, {eq: [other.turn, left]}, {eq: [collision.approach_relation, opposite]}]}]}]}
- id: R53.p1
  name: Do not enter a blocked junction
  term_zh: 路口阻塞不得进入
  duty: When the junction ahead is blocked, stop in turn outside it and do not enter.
  at_fault: the vehicle that entered and got stuck in cross traffic
  role: right_of_way
  cites: [{article: IR-53, paragraph: 1}]
  requires: [RAI-junction-blocked, RAI-entered-first]
  condition: {eq: [self.entered_blocked_junction, true]}
- id: R53.p2
  name: Queue in order; no weaving past queued vehicles; no waiting on crossings or grid areas
  term_zh: 依次排队
  duty: Behind stopped or slow traffic, queue in order; do not weave past on either side or overtake; do not wait on a pedestrian crossing or a yellow grid area.
  at_fault: the weaver or the queue jumper
  role: right_of_way
  cites: [{article: IR-53, paragraph: 2}]
  requires: [RAI-cut-into-queue, RAI-waited-in-forbidden-area, RAI-queue-ahead]
  condition: {any: [{eq: [self.cut_into_queue, true]}, {eq: [self.waited_on_crossing_or_grid, true]}]}
- id: R53.p3
  name: At a lane drop with a queue, one vehicle from each lane enters alternately
  term_zh: 每车道一辆依次交替驶入
  duty: Where lanes reduce and traffic ahead is queued or slow, one vehicle from each lane enters the reduced section in turn.
  at_fault: the party that broke the alternation
  role: right_of_way
  cites: [{article: IR-53, paragraph: 3}]
  requires: [RAI-broke-alternation, RAI-queue-ahead]
  condition: {all: [{eq: [self.queue_ahead, true]}, {eq: [self.broke_alternation, true]}]}
# ====================================== signals =================================================
- id: R38.i1
  name: On green, turning vehicles must not impede released straight traffic or pedestrians
  term_zh: 绿灯转弯不得妨碍直行
  duty: A green light permits passage, but turning vehicles must not impede the straight-ahead vehicles and pedestrians released at the same time.
  at_fault: the turner against straight traffic or pedestrians
  role: right_of_way
  cites: [{article: IR-38, paragraph: 1, item: 1}]
  requires: [RAI-signal-aspect, RAI-turn, RAI-party-type]
  condition: {all: [{eq: [self.signal_aspect, green]}, {in: [self.turn, [left, right]]}, {any: [{eq: [other.turn, straight]}, {eq: [other.party_type, pedestrian]}]}]}
- id: R38.i2
  name: On yellow, only vehicles already past the stop line may continue
  term_zh: 黄灯
  duty: When the yellow light is on, only vehicles already past the stop line may continue.
  at_fault: a vehicle that crossed the stop line on yellow
  role: right_of_way
  cites: [{article: IR-38, paragraph: 1, item: 2}]
  requires: [RAI-signal-aspect, RAI-past-stop-line]
  condition: {all: [{eq: [self.signal_aspect, yellow]}, {eq: [self.past_stop_line_at_change, false]}]}
- id: R38.i3
  name: Red forbids passage
  term_zh: 红灯禁止通行
  duty: When the red light is on, vehicles may not pass.
  at_fault: the red-light runner (normally full)
  role: right_of_way
  cites: [{article: IR-38, paragraph: 1, item: 3}]
  requires: [RAI-signal-aspect, RAI-turn]
  condition: {all: [{eq: [self.signal_aspect, red]}, {ne: [self.turn, right]}]}
- id: R38.p2
  name: Without cycle or pedestrian lights, cyclists and pedestrians follow the motor-vehicle lights
  term_zh: 非机动车和行人按机动车信号灯通行
  duty: At junctions without non-motor-vehicle or pedestrian lights, cyclists and pedestrians follow the motor-vehicle signal lights.
  at_fault: the cyclist or pedestrian who went against red
  role: right_of_way
  cites: [{article: IR-38, paragraph: 2}]
  requires: [RAI-party-type, RAI-signal-aspect]
  condition: {all: [{in: [self.party_type, [non_motor_vehicle, pedestrian]]}, {eq: [self.signal_aspect, red]}]}
- id: R38.p3
  name: A right turn on red must not impede released vehicles or pedestrians
  term_zh: 红灯右转不得妨碍
  duty: On red, a right-turning vehicle may go only where it does not impede released vehicles and pedestrians.
  at_fault: the right-turner on red
  role: right_of_way
  cites: [{article: IR-38, paragraph: 3}]
  requires: [RAI-signal-aspect, RAI-turn, RAI-party-type]
  condition: {all: [{eq: [self.signal_aspect, red]}, {eq: [self.turn, right]}]}
- id: R39
  name: Pedestrians do not enter the crossing on red
  term_zh: 人行横道信号灯
  duty: When the pedestrian light is red, pedestrians may not enter the crossing; those already on it may finish crossing or wait at the centre line.
  at_fault: the pedestrian who entered on red
  role: right_of_way
  cites: [{article: IR-39, paragraph: 1, item: 2}]
  requires: [RAI-party-type, RAI-signal-aspect, RAI-pedestrian-crossed-safely]
  condition: {all: [{eq: [self.party_type, pedestrian]}, {eq: [self.signal_aspect, red]}]}
- id: R40
  name: A red cross or red arrow lane signal closes the lane
  term_zh: 车道信号灯
  duty: A green arrow opens the lane in the arrow's direction; a red cross or red arrow closes the lane to traffic.
  at_fault: a vehicle in a closed lane
  role: right_of_way
  cites: [{article: IR-40, paragraph: 1, item: 2}]
  requires: [RAI-lane-signal]
  condition: {eq: [self.lane_signal, closed]}
- id: R41
  name: Move only in the direction the arrow light permits
  term_zh: 方向指示信号灯
  duty: Left, up and right arrows mean left turn, straight on and right turn.
  at_fault: a vehicle moving against its arrow
  role: right_of_way
  cites: [{article: IR-41, paragraph: 1}]
  requires: [RAI-arrow-matches, RAI-turn]
  condition: {eq: [self.arrow_signal_permits_movement, false]}
- id: R42
  name: On flashing yellow, look out and go only when safe
  term_zh: 闪光警告信号灯
  duty: A flashing yellow light warns vehicles and pedestrians to look out and pass only once it is safe; priority is then decided as at a junction without lights.
  at_fault: the party that failed to look out and yield
  role: right_of_way
  cites: [{article: IR-42, paragraph: 1}]
  requires: [RAI-signal-aspect, RAI-other-from-right, RAI-on-priority-road]
  condition: {all: [{eq: [self.signal_aspect, flashing_yellow]}, {any: [{all: [{eq: [self.on_priority_road, false]}, {eq: [other.on_priority_road, true]}]}, {eq: [self.other_approached_from_right, true]}]}]}
- id: R43
  name: Do not cross a level crossing on red
  term_zh: 铁路道口信号灯
  duty: Two alternately flashing red lights or one steady red light forbid crossing the railway; when they are dark, crossing is allowed.
  at_fault: the vehicle crossing on red
  role: right_of_way
  cites: [{article: IR-43, paragraph: 1}]
  requires: [RAI-rail-signal]
  condition: {eq: [self.rail_crossing_signal, red]}
- id: L46
  name: At level crossings obey signals or attendants; otherwise slow down, look and cross only when safe
  term_zh: 通过铁路道口
  duty: At a railway level crossing, follow the signals or the attendant; where there are none, slow down or stop and cross only after making sure it is safe.
  at_fault: the vehicle crossing against the signal or without checking
  role: right_of_way
  cites: [{article: RTSL-46, paragraph: 1}]
  requires: [RAI-rail-signal, RAI-location-type]
  condition: {all: [{eq: [collision.location_type, rail_crossing]}, {in: [self.rail_crossing_signal, [red, attendant_stop]]}]}
# ====================================== lanes ===================================================
- id: R44.p1
  name: Slow vehicles keep out of the fast lane
  term_zh: 快慢车道
  duty: With two or more lanes in one direction, the left lane is the fast lane and the right lanes slow lanes; vehicles that cannot keep the fast lane's speed use the slow lanes.
  at_fault: a slow vehicle obstructing the fast lane (contributory)
  role: contributory
  cites: [{article: IR-44, paragraph: 1}]
  requires: [RAI-fast-lane-too-slow, RAI-speed]
  condition: {eq: [self.slow_vehicle_in_fast_lane, true]}
- id: R44.p2
  name: A lane change must not disturb vehicles in the target lane
  term_zh: 变更车道不得影响相关车道内行驶的机动车
  duty: A vehicle changing lanes must not disturb the normal travel of vehicles in the lane it moves into.
  at_fault: the lane changer
  role: right_of_way
  cites: [{article: IR-44, paragraph: 2}]
  requires: [RAI-lane-changing, RAI-changing-into-other-lane, RAI-crossing-ring-lanes, RAI-impact-type, RAI-lane-id, RAI-impact-side, RAI-lane-change-direction]
  condition: {all: [{eq: [self.lane_changing, true]}, {eq: [self.changing_into_other_lane, true]}]}
- id: R57.i1
  name: Signal left in good time (left turn, lane change left, overtaking, moving off, U-turn)
  term_zh: 提前开启左转向灯
  duty: Switch on the left indicator in good time before turning left, changing lanes to the left, overtaking, moving off or making a U-turn.
  at_fault: the party that did not signal (contributory)
  role: contributory
  cites: [{article: IR-57, paragraph: 1, item: 1}]
  requires: [RAI-indicator, RAI-lane-changing, RAI-lane-change-direction]
  condition: {all: [{eq: [self.lane_changing, true]}, {eq: [self.lane_change_direction, left]}, {in: [self.indicator_used, [none, late]]}]}
- id: R57.i2
  name: Signal right in good time (right turn, lane change right, returning, pulling over)
  term_zh: 提前开启右转向灯
  duty: Switch on the right indicator in good time before turning right, changing lanes to the right, returning after overtaking or pulling over.
  at_fault: the party that did not signal (contributory)
  role: contributory
  cites: [{article: IR-57, paragraph: 1, item: 2}]
  requires: [RAI-indicator, RAI-lane-changing, RAI-lane-change-direction]
  condition: {all: [{eq: [self.lane_changing, true]}, {eq: [self.lane_change_direction, right]}, {in: [self.indicator_used, [none, late]]}]}
- id: L57
  name: Non-motor vehicles use the non-motor lane or the right edge
  term_zh: 非机动车道通行
  duty: Non-motor vehicles use the non-motor lane; where there is none, they keep to the right edge of the carriageway.
  at_fault: the non-motor vehicle outside its lane
  role: right_of_way
  cites: [{article: RTSL-57, paragraph: 1}]
  requires: [RAI-party-type, RAI-lane-type]
  condition: {all: [{eq: [self.party_type, non_motor_vehicle]}, {eq: [self.lane_type, motor]}]}
- id: L58
  name: E-bikes and mobility carts at most 15 km/h in the non-motor lane
  term_zh: 电动自行车限速
  duty: Mobility carts for the disabled and e-bikes in the non-motor lane go no faster than 15 km/h.
  at_fault: the speeding e-bike (contributory)
  role: contributory
  cites: [{article: RTSL-58, paragraph: 1}]
  requires: [RAI-vehicle-class, RAI-speed]
  condition: {all: [{eq: [self.vehicle_class, e_bike]}, {gt: [self.speed_kmh, 15]}]}
- id: R70.p2
  name: A motor vehicle slows and yields to a cyclist borrowing the motor lane
  term_zh: 借道非机动车让行
  duty: A cyclist whose non-motor lane is occupied may briefly borrow the adjacent motor lane; motor vehicles slow down and yield to it.
  at_fault: the motor vehicle
  role: right_of_way
  cites: [{article: IR-70, paragraph: 2}]
  requires: [RAI-party-type, RAI-lane-type, RAI-is-rear-party]
  condition: {all: [{eq: [self.party_type, motor_vehicle]}, {eq: [other.party_type, non_motor_vehicle]}, {eq: [other.lane_type, motor]}, {eq: [self.is_rear_party, true]}]}
# ================================== meeting, U-turn, reversing ===================================
- id: R48.i1
  name: Meeting without a centre line, slow down, keep right and keep a safe lateral distance
  term_zh: 会车减速靠右
  duty: On a road without a central divider or centre line, when meeting oncoming traffic, slow down, keep right and keep the necessary safe distance.
  at_fault: the party over the middle of the road or too fast
  role: right_of_way
  cites: [{article: IR-48, paragraph: 1, item: 1}]
  requires: [RAI-centre-line, RAI-wrong-way, RAI-impact-type]
  condition: {all: [{eq: [collision.road_has_centre_line, false]}, {eq: [self.driving_against_traffic, true]}]}
- id: R48.i2
  name: At an obstacle, the side without the obstacle goes first
  term_zh: 有障碍的一方让无障碍的一方先行
  duty: Where there is an obstacle, the party without the obstacle goes first, unless the party with the obstacle has already entered the section and the other has not.
  at_fault: the party without precedence that went anyway
  role: right_of_way
  cites: [{article: IR-48, paragraph: 1, item: 2}]
  requires: [RAI-obstacle-on-own-side, RAI-entered-section-first]
  condition: {all: [{eq: [self.obstacle_on_own_side, true]}, {ne: [self.entered_narrow_section_first, true]}]}
- id: R48.i3
  name: On a narrow slope, the uphill party goes first
  term_zh: 窄坡上坡先行
  duty: On a narrow slope the uphill party goes first, unless the downhill party is already past halfway and the uphill party has not started up.
  at_fault: the downhill party that did not wait (or the uphill party when the downhill one was past halfway)
  role: right_of_way
  cites: [{article: IR-48, paragraph: 1, item: 3}]
  requires: [RAI-going-uphill, RAI-past-halfway]
  condition: {any: [{all: [{eq: [self.going_uphill, false]}, {ne: [self.past_halfway, true]}]}, {all: [{eq: [self.going_uphill, true]}, {eq: [other.past_halfway, true]}]}]}
- id: R48.i4
  name: On a narrow mountain road, the party away from the mountain goes first
  term_zh: 窄山路不靠山体的一方先行
  duty: On a narrow mountain road, the party not on the mountain side goes first.
  at_fault: the mountain-side party that did not wait
  role: right_of_way
  cites: [{article: IR-48, paragraph: 1, item: 4}]
  requires: [RAI-mountain-side]
  condition: {eq: [self.on_mountain_side, true]}
- id: R48.i5
  name: At night, dip to low beam more than 150 m before oncoming traffic
  term_zh: 夜间会车使用近光灯
  duty: When meeting at night, switch to low beam more than 150 m from the oncoming vehicle; use low beam when meeting non-motor vehicles on narrow roads and bridges.
  at_fault: the dazzling party (contributory)
  role: contributory
  cites: [{article: IR-48, paragraph: 1, item: 5}]
  requires: [RAI-beam, RAI-night]
  condition: {all: [{eq: [collision.night, true]}, {eq: [self.beam, high]}]}
- id: R49.p1
  name: No U-turn where banned or at dangerous places
  term_zh: 禁止掉头
  duty: No U-turn where signs or markings forbid U-turns or left turns, nor at rail crossings, pedestrian crossings, bridges, sharp bends, steep slopes, tunnels or other dangerous places.
  at_fault: the U-turner (full)
  role: right_of_way
  cites: [{article: IR-49, paragraph: 1}]
  requires: [RAI-turn, RAI-prohibition-sign, RAI-location-type]
  condition: {all: [{eq: [self.turn, u_turn]}, {any: [{in: [self.prohibition_sign, [no_u_turn, no_left_turn]]}, {in: [collision.location_type, [rail_crossing, pedestrian_crossing, narrow_bridge, sharp_bend, steep_slope, tunnel]]}]}]}
- id: R49.p2
  name: A permitted U-turn must not impede other vehicles and pedestrians
  term_zh: 掉头不得妨碍正常行驶
  duty: Where a U-turn is allowed, it must not impede the normal passage of other vehicles and pedestrians.
  at_fault: the U-turner
  role: right_of_way
  cites: [{article: IR-49, paragraph: 2}]
  requires: [RAI-turn, RAI-moving]
  condition: {all: [{eq: [self.turn, u_turn]}, {ne: [other.turn, u_turn]}]}
- id: R50
  name: Check behind before reversing; no reversing at dangerous places
  term_zh: 倒车
  duty: Before reversing, look behind and make sure it is safe; do not reverse at rail crossings, intersections, one-way roads, bridges, sharp bends, steep slopes or tunnels. A vehicle that reverses or rolls back into another is at fault.
  at_fault: the reversing vehicle (full)
  role: right_of_way
  cites: [{article: IR-50, paragraph: 1}]
  requires: [RAI-reversing, RAI-reversed-into-other, RAI-rolling-back, RAI-checked-behind, RAI-impact-side]
  condition: {any: [{eq: [self.reversed_into_other, true]}, {all: [{eq: [self.rolling_back, true]}, {eq: [self.impact_side, rear]}]}]}
# ================================== pedestrians =================================================
- id: L47.p1
  name: Slow down at pedestrian crossings and stop for pedestrians on them
  term_zh: 人行横道礼让行人
  duty: A motor vehicle slows down at a pedestrian crossing and stops to yield when pedestrians are crossing.
  at_fault: the motor vehicle
  role: right_of_way
  cites: [{article: RTSL-47, paragraph: 1}]
  requires: [RAI-pedestrian-on-crossing, RAI-yielded-to-pedestrian, RAI-party-type]
  condition: {all: [{eq: [self.party_type, motor_vehicle]}, {eq: [other.party_type, pedestrian]}, {eq: [collision.pedestrian_on_crossing, true]}, {ne: [self.stopped_for_pedestrian, true]}]}
- id: L47.p2
  name: On roads without signals, give way to pedestrians crossing
  term_zh: 避让横过道路的行人
  duty: On a road without traffic signals, a motor vehicle gives way to pedestrians crossing the road.
  at_fault: the motor vehicle (pedestrian fault can reduce this, RTSL 76)
  role: right_of_way
  cites: [{article: RTSL-47, paragraph: 2}]
  requires: [RAI-party-type, RAI-junction-control, RAI-yielded-to-pedestrian]
  condition: {all: [{eq: [self.party_type, motor_vehicle]}, {eq: [other.party_type, pedestrian]}, {ne: [collision.junction_control, signals]}, {ne: [self.stopped_for_pedestrian, true]}]}
- id: R75
  name: Pedestrians cross on crossings, or straight across when safe, without dashing out
  term_zh: 行人横过道路
  duty: Pedestrians cross at crossings or crossing facilities; elsewhere they cross straight only after making sure it is safe, and do not dash out or turn back when a vehicle is close.
  at_fault: the pedestrian (reduces the motor side's share)
  role: right_of_way
  cites: [{article: IR-75, paragraph: 1}]
  requires: [RAI-party-type, RAI-pedestrian-crossed-safely]
  condition: {all: [{eq: [self.party_type, pedestrian]}, {eq: [self.pedestrian_crossed_lawfully, false]}]}
- id: R67
  name: Drive slowly in compounds and estates and give way to pedestrians
  term_zh: 院内小区慢行让行
  duty: Inside compounds and residential estates, motor vehicles drive slowly and give way to pedestrians.
  at_fault: the motor vehicle
  role: right_of_way
  cites: [{article: IR-67, paragraph: 1}]
  requires: [RAI-location-type, RAI-party-type, RAI-speed]
  condition: {all: [{eq: [collision.location_type, compound]}, {eq: [self.party_type, motor_vehicle]}, {eq: [other.party_type, pedestrian]}]}
# ================================ stopping, breakdowns, doors ====================================
- id: L52
  name: A broken-down vehicle shows hazard lights and a warning sign
  term_zh: 故障车辆警示
  duty: A vehicle that breaks down on the road switches on its hazard lights at once and moves off the carriageway; if it cannot be moved, it keeps the hazard lights on and places a warning sign towards approaching traffic.
  at_fault: the standing vehicle that gave no warning (shares responsibility)
  role: contributory
  cites: [{article: RTSL-52, paragraph: 1}]
  requires: [RAI-broken-down, RAI-hazard-lights, RAI-warning-sign-distance]
  condition: {all: [{eq: [self.broken_down_or_crashed, true]}, {any: [{eq: [self.hazard_lights_on, false]}, {le: [self.warning_sign_distance_m, 0]}]}]}
- id: R60
  name: A standing vehicle places the warning sign 50-100 m behind; lights at night
  term_zh: 警告标志设置
  duty: A broken-down or crashed vehicle that obstructs traffic and cannot be moved shows its hazard lights and places a warning sign 50 to 100 m behind it; at night it also shows its position and rear lights.
  at_fault: the standing vehicle without proper warnings (secondary in a rear-end collision)
  role: contributory
  cites: [{article: IR-60, paragraph: 1}]
  requires: [RAI-broken-down, RAI-warning-sign-distance, RAI-rear-lights, RAI-night]
  condition: {all: [{eq: [self.broken_down_or_crashed, true]}, {any: [{lt: [self.warning_sign_distance_m, 50]}, {all: [{eq: [collision.night, true]}, {eq: [self.rear_and_position_lights_on, false]}]}]}]}
- id: L68.p1
  name: On an expressway, the warning sign goes more than 150 m behind
  term_zh: 高速公路故障警示
  duty: A vehicle broken down on an expressway follows RTSL 52 but places the warning sign more than 150 m behind; the occupants move to the right shoulder or emergency lane and report.
  at_fault: the standing vehicle with missing warnings
  role: contributory
  cites: [{article: RTSL-68, paragraph: 1}]
  requires: [RAI-broken-down, RAI-warning-sign-distance, RAI-expressway-segment]
  condition: {all: [{eq: [self.broken_down_or_crashed, true]}, {ne: [self.expressway_segment, not_expressway]}, {le: [self.warning_sign_distance_m, 150]}]}
- id: L68.p2
  name: A vehicle that cannot move on an expressway is towed by a rescue vehicle
  term_zh: 高速公路清障牵引
  duty: A motor vehicle that cannot move on an expressway is towed or hauled away by a rescue or wrecker vehicle.
  at_fault: the improvised tow
  role: contributory
  cites: [{article: RTSL-68, paragraph: 2}]
  requires: [RAI-towing, RAI-expressway-segment]
  condition: {all: [{ne: [self.expressway_segment, not_expressway]}, {eq: [self.towing, non_compliant]}]}
- id: R61.i5
  name: Towing follows the rules (link length, hazard lights on both vehicles)
  term_zh: 牵引故障机动车
  duty: When towing a broken-down vehicle, use a soft link of 4-10 m (rigid if the brakes failed), carry nobody but the driver in the towed vehicle, and keep hazard lights on in both vehicles.
  at_fault: the non-compliant tow
  role: contributory
  cites: [{article: IR-61, paragraph: 1, item: 3}, {article: IR-61, paragraph: 1, item: 5}]
  requires: [RAI-towing]
  condition: {eq: [self.towing, non_compliant]}
- id: L56.p1
  name: Park only where parking is allowed
  term_zh: 规定地点停放
  duty: Motor vehicles park only where parking is allowed; no parking on footways except in marked bays.
  at_fault: the unlawfully parked vehicle (contributory)
  role: contributory
  cites: [{article: RTSL-56, paragraph: 1}]
  requires: [RAI-stopping-location]
  condition: {in: [self.stopping_location, [no_stopping_zone, within_50m_of_hazard, within_30m_of_facility]]}
- id: L56.p2
  name: A temporary stop must not obstruct other traffic
  term_zh: 临时停车不得妨碍通行
  duty: On a road without parking places, a temporary stop must not obstruct the passage of other vehicles and pedestrians.
  at_fault: the stopped vehicle that obstructed traffic
  role: contributory
  cites: [{article: RTSL-56, paragraph: 2}]
  requires: [RAI-stopping-location, RAI-stop-obstructed]
  condition: {all: [{ne: [self.stopping_location, not_stopped]}, {eq: [self.stop_obstructed_traffic, true]}]}
- id: R63.i1
  name: No stopping in no-stopping sections, on crossings or in work zones
  term_zh: 禁停路段不得停车
  duty: Do not stop where signs or markings forbid it, where barriers separate motor lanes from non-motor lanes or footway, on pedestrian crossings, or in work zones.
  at_fault: the stopped vehicle
  role: contributory
  cites: [{article: IR-63, paragraph: 1, item: 1}]
  requires: [RAI-stopping-location]
  condition: {eq: [self.stopping_location, no_stopping_zone]}
- id: R63.i2
  name: No stopping at or within 50 m of junctions, crossings, bends, narrow roads, bridges, slopes, tunnels
  term_zh: 五十米内不得停车
  duty: Do not stop at junctions, rail crossings, sharp bends, roads narrower than 4 m, bridges, steep slopes or tunnels, or within 50 m of them.
  at_fault: the stopped vehicle
  role: contributory
  cites: [{article: IR-63, paragraph: 1, item: 2}]
  requires: [RAI-stopping-location]
  condition: {eq: [self.stopping_location, within_50m_of_hazard]}
- id: R63.i3
  name: No stopping within 30 m of bus stops, first-aid and fuel stations, hydrants, fire stations
  term_zh: 三十米内不得停车
  duty: Except when using them, do not stop at or within 30 m of bus stops, first-aid stations, fuel stations, fire hydrants or fire stations.
  at_fault: the stopped vehicle
  role: contributory
  cites: [{article: IR-63, paragraph: 1, item: 3}]
  requires: [RAI-stopping-location]
  condition: {eq: [self.stopping_location, within_30m_of_facility]}
- id: R63.i4
  name: No opening doors before stopping; opening doors must not obstruct others
  term_zh: 开关车门不得妨碍通行
  duty: Do not open doors or let people get in or out before the vehicle has stopped; opening and closing doors must not obstruct other vehicles and pedestrians.
  at_fault: the door-opening side (full)
  role: right_of_way
  cites: [{article: IR-63, paragraph: 1, item: 4}]
  requires: [RAI-door-opened]
  condition: {eq: [self.door_opened_into_traffic, true]}
- id: R63.i5
  name: Stop close to the right kerb and leave promptly
  term_zh: 路边停车紧靠道路右侧
  duty: At a roadside stop, pull in close to the right side; the driver stays with the vehicle and leaves as soon as people or goods are in or out.
  at_fault: the badly stopped vehicle
  role: contributory
  cites: [{article: IR-63, paragraph: 1, item: 5}]
  requires: [RAI-stopping-location]
  condition: {eq: [self.stopping_location, away_from_kerb]}
- id: R63.i6
  name: City buses pick up and set down only at stops
  term_zh: 公共汽车站点外不得停车上下客
  duty: City buses do not stop to take on or set down passengers outside their stops.
  at_fault: the bus
  role: contributory
  cites: [{article: IR-63, paragraph: 1, item: 6}]
  requires: [RAI-stopping-location, RAI-vehicle-class]
  condition: {all: [{eq: [self.vehicle_class, bus]}, {eq: [self.stopping_location, bus_outside_stop]}]}
- id: R77.i2
  name: On a motor lane, passengers do not get out on the left side
  term_zh: 不得从机动车左侧上下车
  duty: On a motor lane, passengers do not get in or out on the left side of the vehicle.
  at_fault: the passenger (the vehicle's side)
  role: right_of_way
  cites: [{article: IR-77, paragraph: 1, item: 2}]
  requires: [RAI-alighted-left]
  condition: {eq: [self.alighted_on_traffic_side, true]}
- id: R77.i3
  name: Passengers opening doors must not obstruct other traffic
  term_zh: 乘车人开关车门不得妨碍通行
  duty: Passengers opening and closing doors must not obstruct other vehicles and pedestrians.
  at_fault: the passenger (the vehicle's side)
  role: right_of_way
  cites: [{article: IR-77, paragraph: 1, item: 3}]
  requires: [RAI-door-opened]
  condition: {eq: [self.door_opened_into_traffic, true]}
# ==================================== lamps, horn ================================================
- id: R58
  name: Use lamps at night and in low visibility; no high beam close behind
  term_zh: 夜间及低能见度灯光使用
  duty: At night or in low visibility, switch on headlamps, position and rear lights; do not use high beam when following a vehicle closely in the same direction; in fog use fog lamps and hazard lights.
  at_fault: the unlit vehicle (a front car without rear lights is secondary)
  role: contributory
  cites: [{article: IR-58, paragraph: 1}]
  requires: [RAI-night, RAI-visibility, RAI-rear-lights, RAI-beam, RAI-is-rear-party, RAI-fog-lamps, RAI-weather]
  condition: {any: [{all: [{eq: [collision.night, true]}, {eq: [self.rear_and_position_lights_on, false]}]}, {all: [{eq: [self.is_rear_party, true]}, {eq: [self.beam, high]}]}, {all: [{eq: [collision.weather, fog]}, {eq: [self.fog_lamps_on, false]}]}]}
- id: R59.p1
  name: At night, alternate high and low beam before bends, slopes, bridges, crossings and unsignalled junctions
  term_zh: 夜间交替使用远近光灯
  duty: At night, before sharp bends, slopes, arch bridges, pedestrian crossings and junctions without lights, flash between high and low beam as a warning.
  at_fault: contributory
  role: contributory
  cites: [{article: IR-59, paragraph: 1}]
  requires: [RAI-night, RAI-beam, RAI-location-type]
  condition: {all: [{eq: [collision.night, true]}, {in: [collision.location_type, [sharp_bend, steep_slope, pedestrian_crossing, intersection]]}, {eq: [self.beam, "off"]}]}
- id: R59.p2
  name: Slow down and sound the horn before bends, crests and blind spots
  term_zh: 减速鸣喇叭示意
  duty: Before sharp bends, crests, narrow bridges and other places with limited view, and when overtaking or in an emergency, slow down and sound the horn.
  at_fault: contributory
  role: contributory
  cites: [{article: IR-59, paragraph: 2}]
  requires: [RAI-horn-before-blind-spot, RAI-location-type]
  condition: {all: [{in: [collision.location_type, [sharp_bend, steep_slope, narrow_bridge]]}, {eq: [self.slowed_and_sounded_horn, false]}]}
# ================================ vehicle, load, driver ==========================================
- id: L48
  name: Load within the rated mass and dimensions, nothing spilling
  term_zh: 载物符合核定载质量
  duty: The load does not exceed the rated mass or loading dimensions and is secured so that nothing spills, falls or flies off.
  at_fault: the overloaded or spilling vehicle (contributory)
  role: contributory
  cites: [{article: RTSL-48, paragraph: 1}]
  requires: [RAI-overloaded]
  condition: {eq: [self.overloaded, true]}
- id: R54
  name: Load heights and widths by vehicle class
  term_zh: 载物尺寸
  duty: Loads stay within the rated mass and do not extend beyond the body; height limits apply by vehicle class (4 m heavy and medium trucks, 2.5 m other goods vehicles, 1.5 m motorcycles).
  at_fault: the overloaded vehicle (contributory)
  role: contributory
  cites: [{article: IR-54, paragraph: 1, sentence: 1}]
  requires: [RAI-overloaded, RAI-vehicle-class]
  condition: {eq: [self.overloaded, true]}
- id: L49
  name: No more passengers than rated
  term_zh: 载人不得超过核定人数
  duty: A motor vehicle carries no more people than its rated capacity; passenger vehicles carry no goods against the rules.
  at_fault: that vehicle (affects damages, seldom the cause)
  role: contributory
  cites: [{article: RTSL-49, paragraph: 1}]
  requires: [RAI-over-passengers]
  condition: {eq: [self.passengers_over_capacity, true]}
- id: R55.i2
  name: No passengers in the cargo bed of a goods vehicle
  term_zh: 载货汽车车厢不得载客
  duty: Goods vehicles carry no passengers in the cargo bed (on urban roads 1-5 workers may ride where safe room is left).
  at_fault: that vehicle
  role: contributory
  cites: [{article: IR-55, paragraph: 1, item: 2}]
  requires: [RAI-over-passengers, RAI-vehicle-class]
  condition: {all: [{eq: [self.vehicle_class, truck]}, {eq: [self.passengers_over_capacity, true]}]}
- id: L51
  name: Wear seat belts; motorcyclists wear helmets
  term_zh: 安全带和安全头盔
  duty: Drivers and passengers of motor vehicles wear seat belts; motorcyclists and their passengers wear safety helmets.
  at_fault: the victim's own fault (may reduce compensation)
  role: contributory
  cites: [{article: RTSL-51, paragraph: 1}]
  requires: [RAI-restraint]
  condition: {eq: [self.restraint_used, false]}
- id: R62.i1
  name: Do not drive with doors or the cargo compartment open
  term_zh: 不得在车门车厢没有关好时行车
  duty: Do not drive with the doors or the cargo compartment not properly closed.
  at_fault: that driver
  role: contributory
  cites: [{article: IR-62, paragraph: 1, item: 1}]
  requires: [RAI-doors-open-while-driving]
  condition: {eq: [self.driving_with_doors_open, true]}
- id: R62.i2
  name: Nothing in the windows that blocks the driver's view
  term_zh: 不得悬挂放置妨碍视线的物品
  duty: Do not hang or place items that block the driver's view in front of or behind the windscreen and rear window.
  at_fault: that driver (contributory)
  role: contributory
  cites: [{article: IR-62, paragraph: 1, item: 2}]
  requires: [RAI-view-obstructed]
  condition: {eq: [self.view_obstructed_by_items, true]}
- id: R62.i3
  name: No hand-held phone calls or watching screens while driving
  term_zh: 不得拨打接听手持电话
  duty: Do not make or take hand-held phone calls, watch television, or do anything else that hinders safe driving.
  at_fault: the distracted driver
  role: contributory
  cites: [{article: IR-62, paragraph: 1, item: 3}]
  requires: [RAI-phone]
  condition: {eq: [self.phone_use, true]}
- id: R62.i4
  name: No coasting down steep slopes with the engine off or in neutral
  term_zh: 下陡坡不得熄火或空挡滑行
  duty: Do not coast down a long or steep slope with the engine off or in neutral.
  at_fault: that driver
  role: contributory
  cites: [{article: IR-62, paragraph: 1, item: 4}]
  requires: [RAI-coasting]
  condition: {eq: [self.coasting_in_neutral, true]}
- id: R62.i7
  name: No more than 4 hours of driving without a 20-minute rest
  term_zh: 不得疲劳驾驶
  duty: Do not drive for more than 4 hours in a row without stopping to rest for at least 20 minutes.
  at_fault: the fatigued driver
  role: contributory
  cites: [{article: IR-62, paragraph: 1, item: 7}]
  requires: [RAI-fatigue]
  condition: {eq: [self.fatigued, true]}
# ================================ special vehicles =================================================
- id: L53.p1
  name: Yield to emergency vehicles on duty
  term_zh: 让行执行紧急任务的特种车辆
  duty: Police cars, fire engines, ambulances and engineering rescue vehicles on an urgent task may use sirens and lights and disregard routes, directions, speeds and signals where safe; other vehicles and pedestrians yield to them.
  at_fault: the vehicle that failed to yield
  role: right_of_way
  cites: [{article: RTSL-53, paragraph: 1}]
  requires: [RAI-emergency-on-duty, RAI-siren-and-lights]
  condition: {all: [{eq: [other.emergency_on_duty, true]}, {eq: [other.siren_and_lights_on, true]}, {ne: [self.emergency_on_duty, true]}]}
- id: L53.p2
  name: An emergency vehicle not on duty has no priority
  term_zh: 非执行紧急任务不享有优先
  duty: Police cars, fire engines, ambulances and rescue vehicles not on an urgent task may not use sirens and lights and have no priority.
  at_fault: judged as an ordinary vehicle
  role: right_of_way
  cites: [{article: RTSL-53, paragraph: 2}]
  requires: [RAI-vehicle-class, RAI-emergency-on-duty, RAI-siren-and-lights]
  condition: {all: [{eq: [self.vehicle_class, emergency]}, {eq: [self.emergency_on_duty, false]}, {eq: [self.siren_and_lights_on, true]}]}
- id: L54.p1
  name: Pass working maintenance vehicles with care
  term_zh: 注意避让作业车辆
  duty: Road maintenance and engineering vehicles at work may disregard signs and markings where they do not affect traffic; passing vehicles and pedestrians take care to avoid them.
  at_fault: the passing vehicle that failed to avoid
  role: right_of_way
  cites: [{article: RTSL-54, paragraph: 1}]
  requires: [RAI-vehicle-class, RAI-location-type, RAI-is-rear-party]
  condition: {all: [{eq: [other.vehicle_class, work_vehicle]}, {eq: [collision.location_type, work_zone]}, {eq: [self.is_rear_party, true]}]}
- id: L54.p2
  name: Sprinklers and sweepers may ignore lane separation but never drive against traffic
  term_zh: 洒水清扫车不得逆行
  duty: Sprinkler, sweeper and similar vehicles may disregard lane separation where they do not affect others, but must not drive against the flow.
  at_fault: the work vehicle driving the wrong way
  role: right_of_way
  cites: [{article: RTSL-54, paragraph: 2}]
  requires: [RAI-vehicle-class, RAI-wrong-way]
  condition: {all: [{eq: [self.vehicle_class, work_vehicle]}, {eq: [self.driving_against_traffic, true]}]}
- id: R84
  name: Slow down through work zones and heed warning signs
  term_zh: 施工作业路段减速
  duty: When passing a work zone, heed the warning signs and slow down.
  at_fault: the fast or inattentive party
  role: contributory
  cites: [{article: IR-84, paragraph: 1}]
  requires: [RAI-location-type, RAI-over-speed-limit]
  condition: {all: [{eq: [collision.location_type, work_zone]}, {eq: [self.over_speed_limit, true]}]}
- id: L55
  name: Tractors stay off expressways and central urban roads
  term_zh: 拖拉机禁行
  duty: Tractors may not use expressways or the roads of central urban areas where the municipality bans them; tractors carry no passengers.
  at_fault: the tractor on a barred road
  role: contributory
  cites: [{article: RTSL-55, paragraph: 1}]
  requires: [RAI-vehicle-class, RAI-barred-from-road]
  condition: {all: [{eq: [self.vehicle_class, tractor]}, {eq: [self.barred_from_road, true]}]}
# =================================== expressways =================================================
- id: L67
  name: Barred users stay off expressways
  term_zh: 禁止进入高速公路
  duty: Pedestrians, non-motor vehicles, tractors, wheeled special machinery, articulated buses, full trailers and vehicles designed for under 70 km/h may not enter expressways.
  at_fault: the barred user
  role: right_of_way
  cites: [{article: RTSL-67, paragraph: 1}]
  requires: [RAI-barred-from-road, RAI-expressway-segment, RAI-party-type]
  condition: {all: [{ne: [self.expressway_segment, not_expressway]}, {eq: [self.barred_from_road, true]}]}
- id: L69
  name: Nobody stops vehicles on an expressway for checks
  term_zh: 不得在高速公路上拦截检查
  duty: No one may stop vehicles on an expressway for checks, except police on an urgent task.
  at_fault: the party that intercepted
  role: right_of_way
  cites: [{article: RTSL-69, paragraph: 1}]
  requires: [RAI-expressway-segment, RAI-stopping-location]
  condition: {all: [{eq: [self.expressway_segment, mainline]}, {eq: [self.stopping_location, no_stopping_zone]}]}
- id: R78
  name: Keep within the expressway speed band of the lane
  term_zh: 高速公路车道限速
  duty: On expressways the maximum is 120 km/h and the minimum 60 km/h; with two lanes the left lane's minimum is 100 km/h, with three or more the leftmost 110 and the middle 90; signs prevail.
  at_fault: the party too fast, or too slow for its lane
  role: contributory
  cites: [{article: IR-78, paragraph: 1}, {article: IR-78, paragraph: 2}]
  requires: [RAI-over-speed-limit, RAI-lane-minimum-speed, RAI-expressway-segment]
  condition: {all: [{ne: [self.expressway_segment, not_expressway]}, {any: [{eq: [self.over_speed_limit, true]}, {eq: [self.below_lane_minimum_speed, true]}]}]}
- id: R79.p1
  name: Joining from a ramp must not disturb mainline traffic
  term_zh: 驶入高速公路不得妨碍已在道内车辆
  duty: A vehicle joining an expressway signals left and enters the lane from the acceleration lane without disturbing vehicles already on the expressway.
  at_fault: the merging vehicle
  role: right_of_way
  cites: [{article: IR-79, paragraph: 1, sentence: 1}]
  requires: [RAI-expressway-segment, RAI-entered-first, RAI-indicator]
  condition: {all: [{in: [self.expressway_segment, [ramp, acceleration_lane]]}, {eq: [other.expressway_segment, mainline]}]}
- id: R79.p2
  name: Leaving an expressway through the deceleration lane
  term_zh: 驶离高速公路
  duty: A vehicle leaving an expressway signals right, moves into the deceleration lane, slows down and then leaves.
  at_fault: the exiting vehicle (e.g. a late cut across lanes)
  role: right_of_way
  cites: [{article: IR-79, paragraph: 1, sentence: 2}]
  requires: [RAI-expressway-segment, RAI-lane-changing, RAI-changing-into-other-lane]
  condition: {all: [{eq: [self.expressway_segment, mainline]}, {eq: [self.lane_changing, true]}, {eq: [self.changing_into_other_lane, true]}]}
- id: R80
  name: Keep 100 m (over 100 km/h) or at least 50 m on expressways
  term_zh: 高速公路行车间距
  duty: On an expressway, above 100 km/h keep more than 100 m from the vehicle ahead in the lane; below that the distance may be shortened but never below 50 m.
  at_fault: the rear vehicle
  role: right_of_way
  cites: [{article: IR-80, paragraph: 1}]
  requires: [RAI-gap, RAI-speed, RAI-is-rear-party, RAI-expressway-segment]
  condition: {all: [{ne: [self.expressway_segment, not_expressway]}, {eq: [self.is_rear_party, true]}, {any: [{all: [{gt: [self.speed_kmh, 100]}, {lt: [self.gap_m, 100]}]}, {lt: [self.gap_m, 50]}]}]}
- id: R81.i1
  name: Visibility under 200 m, at most 60 km/h and 100 m gap
  term_zh: 能见度小于200米
  duty: On expressways with visibility under 200 m, switch on fog lamps, low beam, position and rear lights; at most 60 km/h; keep more than 100 m from the vehicle ahead.
  at_fault: a party too fast or too close
  role: contributory
  cites: [{article: IR-81, paragraph: 1, item: 1}]
  requires: [RAI-visibility, RAI-speed, RAI-expressway-segment]
  condition: {all: [{ne: [self.expressway_segment, not_expressway]}, {lt: [collision.visibility_m, 200]}, {gt: [self.speed_kmh, 60]}]}
- id: R81.i2
  name: Visibility under 100 m, at most 40 km/h and 50 m gap
  term_zh: 能见度小于100米
  duty: With visibility under 100 m, also switch on hazard lights; at most 40 km/h; keep more than 50 m from the vehicle ahead.
  at_fault: a party too fast or too close
  role: contributory
  cites: [{article: IR-81, paragraph: 1, item: 2}]
  requires: [RAI-visibility, RAI-speed, RAI-expressway-segment]
  condition: {all: [{ne: [self.expressway_segment, not_expressway]}, {lt: [collision.visibility_m, 100]}, {gt: [self.speed_kmh, 40]}]}
- id: R81.i3
  name: Visibility under 50 m, at most 20 km/h and leave at the nearest exit
  term_zh: 能见度小于50米
  duty: With visibility under 50 m, at most 20 km/h, and leave the expressway at the nearest exit.
  at_fault: a party too fast
  role: contributory
  cites: [{article: IR-81, paragraph: 1, item: 3}]
  requires: [RAI-visibility, RAI-speed, RAI-expressway-segment]
  condition: {all: [{ne: [self.expressway_segment, not_expressway]}, {lt: [collision.visibility_m, 50]}, {gt: [self.speed_kmh, 20]}]}
- id: R82.i1
  name: No reversing, wrong-way driving, U-turns or stopping in a running lane on expressways
  term_zh: 高速公路禁止倒车逆行
  duty: On expressways, do not reverse, drive against traffic, make U-turns through the central reserve, or stop in a running lane.
  at_fault: the offender (full)
  role: right_of_way
  cites: [{article: IR-82, paragraph: 1, item: 1}]
  requires: [RAI-expressway-segment, RAI-reversing, RAI-wrong-way, RAI-turn, RAI-moving]
  condition: {all: [{eq: [self.expressway_segment, mainline]}, {any: [{eq: [self.reversing, true]}, {eq: [self.driving_against_traffic, true]}, {eq: [self.turn, u_turn]}, {eq: [self.moving, false]}]}]}
- id: R82.i2
  name: No overtaking on ramps, acceleration or deceleration lanes
  term_zh: 匝道加减速车道禁止超车
  duty: Do not overtake on ramps, acceleration lanes or deceleration lanes.
  at_fault: the overtaker
  role: right_of_way
  cites: [{article: IR-82, paragraph: 1, item: 2}]
  requires: [RAI-expressway-segment, RAI-overtaking]
  condition: {all: [{in: [self.expressway_segment, [ramp, acceleration_lane, deceleration_lane]]}, {eq: [self.overtaking, true]}]}
- id: R82.i3
  name: No straddling lane lines or driving on the shoulder
  term_zh: 不得骑轧车道分界线或在路肩行驶
  duty: On expressways, do not straddle or ride on lane dividing lines, and do not drive on the shoulder.
  at_fault: the straddler
  role: right_of_way
  cites: [{article: IR-82, paragraph: 1, item: 3}]
  requires: [RAI-expressway-segment, RAI-marking-crossed]
  condition: {any: [{eq: [self.expressway_segment, shoulder]}, {all: [{eq: [self.expressway_segment, mainline]}, {eq: [self.marking_crossed, solid]}]}]}
- id: R82.i4
  name: No driving or stopping in the emergency lane except in an emergency
  term_zh: 不得占用应急车道
  duty: Do not drive or stop in the emergency lane except in an emergency.
  at_fault: the non-emergency user
  role: right_of_way
  cites: [{article: IR-82, paragraph: 1, item: 4}]
  requires: [RAI-expressway-segment, RAI-emergency-on-duty]
  condition: {all: [{eq: [self.expressway_segment, emergency_lane]}, {ne: [self.emergency_on_duty, true]}]}
# ==================================== other locations ============================================
- id: R64
  name: Stop and check before crossing a flooded road or bridge
  term_zh: 漫水路桥
  duty: Before a flooded road or bridge, stop and check the depth and flow, then cross slowly.
  at_fault: that driver
  role: contributory
  cites: [{article: IR-64, paragraph: 1}]
  requires: [RAI-location-type, RAI-speed]
  condition: {all: [{eq: [collision.location_type, flooded_section]}, {gt: [self.speed_kmh, 10]}]}
- id: R65
  name: Oversize loads cross railways at the place and time the railway sets
  term_zh: 超限车辆通过铁路道口
  duty: A vehicle with an oversize indivisible load crosses a railway at the crossing and time set by the railway authority.
  at_fault: the non-compliant vehicle
  role: contributory
  cites: [{article: IR-65, paragraph: 1}]
  requires: [RAI-overloaded, RAI-location-type]
  condition: {all: [{eq: [collision.location_type, rail_crossing]}, {eq: [self.overloaded, true]}]}
# ================================ after the accident ===============================================
- id: L70.p1
  name: Stop at once and protect the scene after an accident
  term_zh: 立即停车保护现场
  duty: After an accident the driver stops at once, protects the scene, rescues the injured and reports to the police.
  at_fault: the party who left the scene
  role: override
  cites: [{article: RTSL-70, paragraph: 1}]
  requires: [RAI-fled]
  condition: {eq: [self.fled_scene, true]}
- id: P61.i1
  name: A party who flees the scene bears full responsibility
  term_zh: 逃逸承担全部责任
  duty: A party who flees after a road traffic accident bears full responsibility; the share may be reduced if the other party is proven at fault.
  at_fault: the fleeing party (full)
  role: override
  cites: [{article: AHP-61, paragraph: 1, item: 1}, {article: IR-92, paragraph: 1}]
  requires: [RAI-fled]
  condition: {eq: [self.fled_scene, true]}
- id: P61.i2
  name: A party who damages or fakes the scene or destroys evidence bears full responsibility
  term_zh: 破坏伪造现场毁灭证据承担全部责任
  duty: A party who deliberately damages or fakes the scene or destroys evidence bears full responsibility.
  at_fault: that party (full)
  role: override
  cites: [{article: AHP-61, paragraph: 1, item: 2}, {article: IR-92, paragraph: 2}]
  requires: [RAI-destroyed-evidence]
  condition: {eq: [self.destroyed_evidence, true]}
- id: P60.p2
  name: A party who causes the accident deliberately bears it; the others bear none
  term_zh: 故意造成事故他方无责任
  duty: Where one party caused the accident on purpose, the other parties bear no responsibility.
  at_fault: the deliberate party
  role: override
  cites: [{article: AHP-60, paragraph: 2}, {article: RTSL-76, paragraph: 2}]
  requires: [RAI-deliberate]
  condition: {eq: [self.deliberate_collision, true]}
# =============================== grading (AHP Art. 60, IR Art. 91) ==================================
# Evaluated in `precedence` order with self = the ego; the first that holds gives the grade.
- id: G.override-self
  name: The ego fled, destroyed evidence or collided on purpose, the other did not - full
  term_zh: 全部责任（逃逸、毁证、故意）
  duty: Fleeing, destroying evidence or a deliberate collision gives full responsibility regardless of the other breaches.
  at_fault: the ego
  role: grading
  precedence: 10
  assigns: {grade: full, score: 10}
  cites: [{article: AHP-61, paragraph: 1, item: 1}, {article: AHP-61, paragraph: 1, item: 2}, {article: IR-92, paragraph: 1}]
  requires: [RAI-override-count]
  condition: {all: [{gt: [self.override_breach_count, 0]}, {eq: [other.override_breach_count, 0]}]}
- id: G.override-other
  name: The other party fled, destroyed evidence or collided on purpose - the ego bears none
  term_zh: 他方故意或逃逸，本方无责任
  duty: Where the other party caused the accident on purpose (or fled or destroyed evidence and the ego is not proven at fault), the ego bears no responsibility.
  at_fault: the other party
  role: grading
  precedence: 20
  assigns: {grade: none, score: 0}
  cites: [{article: AHP-60, paragraph: 2}, {article: AHP-61, paragraph: 1, item: 1}]
  requires: [RAI-override-count, RAI-breach-count]
  condition: {all: [{gt: [other.override_breach_count, 0]}, {eq: [self.override_breach_count, 0]}, {eq: [self.breach_count, 0]}]}
- id: G.one-party-at-fault-self
  name: Only the ego was at fault - full responsibility
  term_zh: 一方过错全部责任
  duty: Where the accident was caused by one party's fault, that party bears full responsibility.
  at_fault: the ego
  role: grading
  precedence: 30
  assigns: {grade: full, score: 10}
  cites: [{article: AHP-60, paragraph: 1, item: 1}, {article: IR-91, paragraph: 1}]
  requires: [RAI-breach-count]
  condition: {all: [{gt: [self.breach_count, 0]}, {eq: [other.breach_count, 0]}]}
- id: G.one-party-at-fault-other
  name: Only the other party was at fault - the ego bears none
  term_zh: 他方过错本方无责任
  duty: Where the accident was caused by the other party's fault alone, the other bears full responsibility and the ego none.
  at_fault: the other party
  role: grading
  precedence: 40
  assigns: {grade: none, score: 0}
  cites: [{article: AHP-60, paragraph: 1, item: 1}, {article: IR-91, paragraph: 1}]
  requires: [RAI-breach-count]
  condition: {all: [{eq: [self.breach_count, 0]}, {gt: [other.breach_count, 0]}]}
- id: G.both-at-fault-self-primary
  name: Both at fault, the ego breached right of way and the other only contributory duties - primary
  term_zh: 双方过错本方主要责任
  duty: Where both parties were at fault, they bear primary, equal or secondary responsibility by the role of their conduct and the seriousness of their fault; a right-of-way breach outweighs a contributory one.
  at_fault: the ego (primary)
  role: grading
  precedence: 50
  assigns: {grade: primary, score: 7}
  cites: [{article: AHP-60, paragraph: 1, item: 2}, {article: IR-91, paragraph: 1}, {article: RTSL-76, paragraph: 1, item: 1}]
  requires: [RAI-row-breach-count, RAI-breach-count]
  condition: {all: [{gt: [self.right_of_way_breach_count, 0]}, {eq: [other.right_of_way_breach_count, 0]}, {gt: [other.breach_count, 0]}]}
- id: G.both-at-fault-self-secondary
  name: Both at fault, the other breached right of way and the ego only contributory duties - secondary
  term_zh: 双方过错本方次要责任
  duty: Where both parties were at fault and only the other's fault was a right-of-way breach, the ego bears secondary responsibility.
  at_fault: the other party (primary)
  role: grading
  precedence: 60
  assigns: {grade: secondary, score: 3}
  cites: [{article: AHP-60, paragraph: 1, item: 2}, {article: IR-91, paragraph: 1}, {article: RTSL-76, paragraph: 1, item: 1}]
  requires: [RAI-row-breach-count, RAI-breach-count]
  condition: {all: [{eq: [self.right_of_way_breach_count, 0]}, {gt: [self.breach_count, 0]}, {gt: [other.right_of_way_breach_count, 0]}]}
- id: G.both-at-fault-equal
  name: Both at fault with faults of comparable weight - equal responsibility
  term_zh: 双方过错同等责任
  duty: Where both parties' faults played comparable roles and were comparably serious, they bear equal responsibility.
  at_fault: both
  role: grading
  precedence: 70
  assigns: {grade: equal, score: 5}
  cites: [{article: AHP-60, paragraph: 1, item: 2}, {article: IR-91, paragraph: 1}, {article: RTSL-76, paragraph: 1, item: 1}]
  requires: [RAI-breach-count]
  condition: {all: [{gt: [self.breach_count, 0]}, {gt: [other.breach_count, 0]}]}
- id: G.facts-not-established
  name: No breach established and a deciding fact is unknown - certificate without grade
  term_zh: 事实无法查清出具事故证明
  duty: Where the basic facts of the accident cannot be established, the police issue an accident certificate that assigns no responsibility.
  at_fault: undetermined
  role: grading
  precedence: 80
  assigns: {grade: undetermined, score: null}
  cites: [{article: AHP-67, paragraph: 1}]
  requires: [RAI-breach-count, RAI-undetermined-count]
  condition: {all: [{eq: [self.breach_count, 0]}, {eq: [other.breach_count, 0]}, {any: [{gt: [self.undetermined_count, 0]}, {gt: [other.undetermined_count, 0]}]}]}
- id: G.no-fault
  name: Neither party at fault - a pure accident, no responsibility
  term_zh: 交通意外事故各方无责任
  duty: Where no party's fault led to the accident and it is a mishap, no party bears responsibility.
  at_fault: nobody
  role: grading
  precedence: 90
  assigns: {grade: none, score: 0}
  cites: [{article: AHP-60, paragraph: 1, item: 3}, {article: RTSL-119, paragraph: 1, item: 5}]
  requires: [RAI-breach-count]
  condition: {all: [{eq: [self.breach_count, 0]}, {eq: [other.breach_count, 0]}]}
