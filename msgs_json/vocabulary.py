"""The words ROAD's payloads and configurations are made of, one table each.

No imports: every layer, and the CLI's argument parser, reads them for free. The JSON Schemas in
``schemas/`` enumerate the same values for the fields that carry them; a test checks they agree.
"""

SCENARIOS = ("intersection", "roundabout")
"""The simulated maps: highway-env's intersection-v0 and roundabout-v0 layouts."""

OUTCOMES = ("crash", "arrival", "timeout", "off_road", "off_route")
"""How an episode ends (road/observation and road/episode ``outcome``). Leaving the road or the
planned route ends the episode (the paper's early termination), once, on the step it happens."""

LIABILITY_CLASSES = ("primary", "shared", "secondary")
"""The ego's responsibility for a collision, in the paper's three classes (verdict ``liability_class``)."""

LIABILITY_RATIO = {"primary": 1.0, "shared": 0.5, "secondary": 0.0}
"""The paper's liability ratio per class: the share of the crash penalty the ego bears."""

INTERSECTION_ARMS = ("south", "west", "north", "east")
"""The intersection's arms in highway-env's node-number order 0..3 (counter-clockwise); a party's
``origin`` and ``destination`` there, and where an ego can start (``SimConfig.ego_origin``)."""
EGO_ORIGINS = (*INTERSECTION_ARMS, "random")
"""Where an intersection ego may start: an arm, or one drawn per episode."""

DESTINATION_FEATURES = ("cos_d", "sin_d")
"""highway-env's Kinematics columns for a vehicle's direction to the end of its route: the ego's own
route and, with ``observe_intentions``, the other vehicles' turn signals (``SimConfig.turn_signals``)."""

ROUTE_TURNS = ("left", "straight", "right")
"""Where an ego can be routed through the intersection (``SimConfig.ego_turn``); a party's ``turn``
in a collision adds ``u_turn`` and ``unknown``."""

ROUNDABOUT_EXITS = ("east", "north", "west")
"""The roundabout exits an ego coming from the south can be routed to (``SimConfig.ego_exit``)."""

JUDGE_BACKENDS = ("vit", "rules")
"""How the judge decides (verdict ``backend``): the ViT on the BEV frame, or the knowledge graph's
rules on the collision event's facts."""

CORES = ("stock", "fast", "vector")
"""Simulation cores (``SimConfig.core``). stock: highway-env 1.12.1 as installed. fast: ROAD's
subclassed hot paths (``road_sim_node.fast_core``). vector: every vehicle of a frame in compiled
kernels (``road_sim_node.vector_core``). The last two play the stock core's episodes, only faster
(``road bench equivalence``)."""
