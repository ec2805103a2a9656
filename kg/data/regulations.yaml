# Regulation (document) and Article nodes. Every Applicable Standard cites one or more articles.
# paragraphs: for each paragraph of the article, how many enumerated items it has (0 = none).
# A citation of a paragraph that has items must name the item (or the sentence it means).
schema: road/trkg-regulations
version: 1
regulations:
- {id: REG-RTSL, short: RTSL, title: "Road Traffic Safety Law of the PRC", title_zh: "中华人民共和国道路交通安全法",
   version: "2021-04-29 amendment"}
- {id: REG-RTSL-IR, short: RTSL-IR, title: "Implementing Regulations of the Road Traffic Safety Law (State Council Decree No. 405)",
   title_zh: "中华人民共和国道路交通安全法实施条例", version: "2017-10-07 revision"}
- {id: REG-AHP, short: AHP, title: "Provisions on the Procedures for Handling Road Traffic Accidents (MPS Order No. 146)",
   title_zh: "道路交通事故处理程序规定", version: "in force 2018-05-01"}
articles:
# --- RTSL -------------------------------------------------------------------------------------
- {id: RTSL-21, regulation: REG-RTSL, number: 21, paragraphs: [0], title: "Vehicle safety check before driving"}
- {id: RTSL-22, regulation: REG-RTSL, number: 22, paragraphs: [0, 0, 0], title: "Safe and courteous driving; no impaired driving"}
- {id: RTSL-35, regulation: REG-RTSL, number: 35, paragraphs: [0], title: "Keep to the right"}
- {id: RTSL-36, regulation: REG-RTSL, number: 36, paragraphs: [0], title: "Lane separation by road user"}
- {id: RTSL-37, regulation: REG-RTSL, number: 37, paragraphs: [0], title: "Dedicated lanes"}
- {id: RTSL-38, regulation: REG-RTSL, number: 38, paragraphs: [0], title: "Obey traffic signals and police"}
- {id: RTSL-42, regulation: REG-RTSL, number: 42, paragraphs: [0, 0], title: "Speed limits; slowing down in hazardous conditions"}
- {id: RTSL-43, regulation: REG-RTSL, number: 43, paragraphs: [4], title: "Safe following distance; no overtaking"}
- {id: RTSL-44, regulation: REG-RTSL, number: 44, paragraphs: [0], title: "Passing intersections"}
- {id: RTSL-45, regulation: REG-RTSL, number: 45, paragraphs: [0, 0], title: "Queues and slow traffic; alternate passage"}
- {id: RTSL-46, regulation: REG-RTSL, number: 46, paragraphs: [0], title: "Railway level crossings"}
- {id: RTSL-47, regulation: REG-RTSL, number: 47, paragraphs: [0, 0], title: "Yielding to pedestrians"}
- {id: RTSL-48, regulation: REG-RTSL, number: 48, paragraphs: [0, 0], title: "Loads"}
- {id: RTSL-49, regulation: REG-RTSL, number: 49, paragraphs: [0], title: "Passenger capacity"}
- {id: RTSL-51, regulation: REG-RTSL, number: 51, paragraphs: [0], title: "Seat belts and helmets"}
- {id: RTSL-52, regulation: REG-RTSL, number: 52, paragraphs: [0], title: "Breakdowns on the road"}
- {id: RTSL-53, regulation: REG-RTSL, number: 53, paragraphs: [0, 0], title: "Emergency vehicles"}
- {id: RTSL-54, regulation: REG-RTSL, number: 54, paragraphs: [0, 0], title: "Road maintenance, sprinkler and sweeper vehicles"}
- {id: RTSL-55, regulation: REG-RTSL, number: 55, paragraphs: [0, 0], title: "Tractors"}
- {id: RTSL-56, regulation: REG-RTSL, number: 56, paragraphs: [0, 0], title: "Parking and temporary stops"}
- {id: RTSL-57, regulation: REG-RTSL, number: 57, paragraphs: [0], title: "Non-motor vehicles keep to their lanes"}
- {id: RTSL-58, regulation: REG-RTSL, number: 58, paragraphs: [0], title: "Speed of e-bikes and mobility carts"}
- {id: RTSL-67, regulation: REG-RTSL, number: 67, paragraphs: [0], title: "Who may use expressways; expressway speed"}
- {id: RTSL-68, regulation: REG-RTSL, number: 68, paragraphs: [0, 0], title: "Breakdowns on expressways"}
- {id: RTSL-69, regulation: REG-RTSL, number: 69, paragraphs: [0], title: "No stopping vehicles on expressways"}
- {id: RTSL-70, regulation: REG-RTSL, number: 70, paragraphs: [0, 0, 0], title: "Duties at the accident scene"}
- {id: RTSL-76, regulation: REG-RTSL, number: 76, paragraphs: [2, 0], title: "Compensation by fault"}
- {id: RTSL-119, regulation: REG-RTSL, number: 119, paragraphs: [5], title: "Definitions (road, vehicle, traffic accident)"}
# --- RTSL-IR ----------------------------------------------------------------------------------
- {id: IR-38, regulation: REG-RTSL-IR, number: 38, paragraphs: [3, 0, 0], title: "Motor-vehicle and non-motor-vehicle signal lights"}
- {id: IR-39, regulation: REG-RTSL-IR, number: 39, paragraphs: [2], title: "Pedestrian crossing lights"}
- {id: IR-40, regulation: REG-RTSL-IR, number: 40, paragraphs: [2], title: "Lane signal lights"}
- {id: IR-41, regulation: REG-RTSL-IR, number: 41, paragraphs: [0], title: "Direction arrow lights"}
- {id: IR-42, regulation: REG-RTSL-IR, number: 42, paragraphs: [0], title: "Flashing yellow warning light"}
- {id: IR-43, regulation: REG-RTSL-IR, number: 43, paragraphs: [0], title: "Level-crossing lights"}
- {id: IR-44, regulation: REG-RTSL-IR, number: 44, paragraphs: [0, 0], title: "Fast and slow lanes; lane changes"}
- {id: IR-45, regulation: REG-RTSL-IR, number: 45, paragraphs: [2], title: "Default maximum speeds"}
- {id: IR-46, regulation: REG-RTSL-IR, number: 46, paragraphs: [5], title: "30 km/h situations"}
- {id: IR-47, regulation: REG-RTSL-IR, number: 47, paragraphs: [0], title: "Overtaking procedure"}
- {id: IR-48, regulation: REG-RTSL-IR, number: 48, paragraphs: [5], title: "Meeting oncoming traffic without a centre line"}
- {id: IR-49, regulation: REG-RTSL-IR, number: 49, paragraphs: [0, 0], title: "U-turns"}
- {id: IR-50, regulation: REG-RTSL-IR, number: 50, paragraphs: [0], title: "Reversing"}
- {id: IR-51, regulation: REG-RTSL-IR, number: 51, paragraphs: [7], title: "Signalled intersections (and roundabouts)"}
- {id: IR-52, regulation: REG-RTSL-IR, number: 52, paragraphs: [4], title: "Intersections without lights or police"}
- {id: IR-53, regulation: REG-RTSL-IR, number: 53, paragraphs: [0, 0, 0], title: "Blocked junctions, queues, lane drops"}
- {id: IR-54, regulation: REG-RTSL-IR, number: 54, paragraphs: [4, 0], title: "Load dimensions"}
- {id: IR-55, regulation: REG-RTSL-IR, number: 55, paragraphs: [3], title: "Carrying people"}
- {id: IR-57, regulation: REG-RTSL-IR, number: 57, paragraphs: [2], title: "Turn indicators"}
- {id: IR-58, regulation: REG-RTSL-IR, number: 58, paragraphs: [0], title: "Lamps at night and in low visibility"}
- {id: IR-59, regulation: REG-RTSL-IR, number: 59, paragraphs: [0, 0], title: "Beam flashing and horn before hazards"}
- {id: IR-60, regulation: REG-RTSL-IR, number: 60, paragraphs: [0], title: "Warning signs for standing vehicles"}
- {id: IR-61, regulation: REG-RTSL-IR, number: 61, paragraphs: [5, 0, 0], title: "Towing broken-down vehicles"}
- {id: IR-62, regulation: REG-RTSL-IR, number: 62, paragraphs: [8], title: "Prohibited driving behaviour"}
- {id: IR-63, regulation: REG-RTSL-IR, number: 63, paragraphs: [6], title: "Temporary stops"}
- {id: IR-64, regulation: REG-RTSL-IR, number: 64, paragraphs: [0], title: "Flooded roads and bridges"}
- {id: IR-65, regulation: REG-RTSL-IR, number: 65, paragraphs: [0, 0], title: "Oversize loads at level crossings; ferries"}
- {id: IR-67, regulation: REG-RTSL-IR, number: 67, paragraphs: [0], title: "Driving inside compounds and residential estates"}
- {id: IR-70, regulation: REG-RTSL-IR, number: 70, paragraphs: [0, 0], title: "Cyclists crossing; borrowing the motor lane"}
- {id: IR-75, regulation: REG-RTSL-IR, number: 75, paragraphs: [0], title: "Pedestrians crossing the road"}
- {id: IR-77, regulation: REG-RTSL-IR, number: 77, paragraphs: [5], title: "Passengers"}
- {id: IR-78, regulation: REG-RTSL-IR, number: 78, paragraphs: [0, 0], title: "Expressway speeds by lane and class"}
- {id: IR-79, regulation: REG-RTSL-IR, number: 79, paragraphs: [0], title: "Joining and leaving expressways"}
- {id: IR-80, regulation: REG-RTSL-IR, number: 80, paragraphs: [0], title: "Expressway following distance"}
- {id: IR-81, regulation: REG-RTSL-IR, number: 81, paragraphs: [3], title: "Expressway low visibility"}
- {id: IR-82, regulation: REG-RTSL-IR, number: 82, paragraphs: [5], title: "Prohibited acts on expressways"}
- {id: IR-84, regulation: REG-RTSL-IR, number: 84, paragraphs: [0], title: "Work zones"}
- {id: IR-91, regulation: REG-RTSL-IR, number: 91, paragraphs: [0], title: "Responsibility by causal role and fault"}
- {id: IR-92, regulation: REG-RTSL-IR, number: 92, paragraphs: [0, 0], title: "Fleeing and destroying evidence"}
# --- AHP --------------------------------------------------------------------------------------
- {id: AHP-60, regulation: REG-AHP, number: 60, paragraphs: [3, 0], title: "Grades of responsibility"}
- {id: AHP-61, regulation: REG-AHP, number: 61, paragraphs: [2, 0], title: "Full responsibility for fleeing or destroying evidence"}
- {id: AHP-67, regulation: REG-AHP, number: 67, paragraphs: [0], title: "Certificate when the basic facts cannot be established"}
