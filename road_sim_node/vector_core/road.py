"""The vector core's roads: a frame of the whole traffic in a few compiled calls.

``Road.act`` and ``Road.step`` of highway-env loop over vehicle objects; here each frame gathers
the vehicles into one array (``kernels.S_*`` columns), lets ``kernels.act_frame`` decide and
``kernels.step_frame`` move all of them, and writes the results back to the objects, which stay
the simulation's state between frames (the observer, the session and the staging read and edit
them as on the stock core). What the kernels leave to Python, in stock order and with highway-env's
own methods: route following at a lane's end and MOBIL lane-change decisions (``follow_road``,
``change_lane_policy``), vehicles of classes whose decisions or kinematics the kernels do not know,
contacts with anything but a plain vehicle body, the exact closest-lane choice where two lanes tie
to rounding, and the yielding that the intersection's regulation assigns. The roads subclass the
fast core's, whose exact lane geometry and searches those Python paths then use.
"""

from __future__ import annotations

import numpy as np
from highway_env.road.regulation import RegulatedRoad
from highway_env.road.road import Road
from highway_env.vehicle.behavior import IDMVehicle
from highway_env.vehicle.controller import ControlledVehicle, MDPVehicle
from highway_env.vehicle.kinematics import Vehicle
from highway_env.vehicle.objects import RoadObject

from road_sim_node.fast_core.road import CONFLICT_TIMES, FastRegulatedRoad, FastRoad, FastRoadCore, accelerate_road
from road_sim_node.vector_core import kernels as k
from road_sim_node.vector_core.lanes import LaneTable

PARAMETERS = (
    ("LENGTH", k.S_LENGTH), ("WIDTH", k.S_WIDTH), ("diagonal", k.S_DIAGONAL),
    ("COMFORT_ACC_MAX", k.S_COMFORT_ACC_MAX), ("COMFORT_ACC_MIN", k.S_COMFORT_ACC_MIN),
    ("DISTANCE_WANTED", k.S_DISTANCE_WANTED), ("TIME_WANTED", k.S_TIME_WANTED), ("DELTA", k.S_DELTA),
    ("ACC_MAX", k.S_ACC_MAX), ("TAU_PURSUIT", k.S_TAU_PURSUIT), ("KP_LATERAL", k.S_KP_LATERAL),
    ("KP_HEADING", k.S_KP_HEADING), ("KP_A", k.S_KP_A), ("MAX_STEERING_ANGLE", k.S_MAX_STEERING),
    ("MAX_SPEED", k.S_MAX_SPEED), ("MIN_SPEED", k.S_MIN_SPEED),
    ("LANE_CHANGE_DELAY", k.S_LANE_CHANGE_DELAY), ("enable_lane_change", k.S_ENABLE_LANE_CHANGE),
)
"""Vehicle attributes the kernels read, and their state columns: model constants that highway-env
keeps on the class (the intersection retunes its traffic class) or, like DELTA, on the instance."""
assert [column for _, column in PARAMETERS] == list(range(k.S_LENGTH, k.S_LENGTH + len(PARAMETERS)))
MARK_ACTION = 0


def _is_stock(cls, name: str, *owners) -> bool:
    return getattr(cls, name, None) in [getattr(owner, name) for owner in owners]


def classify(cls) -> tuple[int, int]:
    """(ACTS_*, STEPS_*) of a vehicle class: kernels for the stock models, Python for the rest."""
    kinematics_stock = (issubclass(cls, Vehicle) and _is_stock(cls, "clip_actions", Vehicle)
                        and _is_stock(cls, "on_state_update", Vehicle) and _is_stock(cls, "velocity", Vehicle, RoadObject))
    controlled_stock = issubclass(cls, ControlledVehicle) and all(
        _is_stock(cls, name, ControlledVehicle) for name in ("steering_control", "follow_road"))
    if controlled_stock and _is_stock(cls, "act", IDMVehicle) and all(
            _is_stock(cls, name, IDMVehicle) for name in ("acceleration", "desired_gap")):
        acts = k.ACTS_IDM
    elif controlled_stock and _is_stock(cls, "act", MDPVehicle, ControlledVehicle) and _is_stock(
            cls, "speed_control", ControlledVehicle):
        acts = k.ACTS_CONTROLLED
    elif issubclass(cls, Vehicle) and _is_stock(cls, "act", Vehicle):
        acts = k.ACTS_NOTHING
    else:
        acts = k.ACTS_PYTHON
    if not kinematics_stock:
        steps = k.STEPS_PYTHON
    elif _is_stock(cls, "step", IDMVehicle) and issubclass(cls, IDMVehicle):
        steps = k.STEPS_IDM
    elif _is_stock(cls, "step", Vehicle):
        steps = k.STEPS_VEHICLE
    else:
        steps = k.STEPS_PYTHON
    return acts, steps


class VectorRoadCore(FastRoadCore):
    """Frame loop of ``Road`` on arrays; see the module docstring.

    The state matrix persists from frame to frame: each vehicle's ``position`` *is* a view of its
    row (the kernels move vehicles by writing the matrix, and a Python ``position += ...`` writes
    it too), and what the road last wrote to or read from each vehicle is kept as a mark. A vehicle
    whose position array or marked attributes someone else changed (the environment's action, the
    staging, a test) is read again; new vehicles are read, gone ones dropped.
    """

    lane_table: LaneTable | None = None
    _state: np.ndarray | None = None
    _vehicles: list = []
    _views: list = []
    _marks: list = []
    _acting: bool = False
    _classes: dict = {}
    _parameters: dict | None = None

    # --- set-up --------------------------------------------------------------------------------
    def attach_lane_table(self) -> None:
        table = self.lane_table
        if table is None or not table.matches(self.network):
            self.lane_table = LaneTable(self.network)

    @property
    def vectorised(self) -> bool:
        """False where the kernels do not model this road (other lane types, road objects,
        connected-lane neighbour search): the fast core's frame loop then runs it."""
        table = self.lane_table
        return (table is not None and table.supported and not self.objects
                and not self.neighbour_vehicles_connected_lanes)

    def forget_parameters(self) -> None:
        """Vehicle constants are cached per policy step; the environment calls this at its start."""
        self._parameters = {}

    # --- objects <-> state matrix --------------------------------------------------------------
    def _kinds(self, vehicle) -> tuple[int, int]:
        cls = type(vehicle)
        kinds = self._classes.get(cls)
        if kinds is None:
            kinds = self._classes[cls] = classify(cls)
        return kinds

    def _parameter_row(self, vehicle) -> list:
        cache = self._parameters
        if cache is None:
            cache = self._parameters = {}
        entry = cache.get(id(vehicle))
        if entry is None or entry[0] is not vehicle:
            entry = cache[id(vehicle)] = (vehicle, [float(getattr(vehicle, name, 0.0)) for name, _ in PARAMETERS])
        return entry[1]

    def _read(self, vehicle) -> list:
        """One state row from a vehicle object."""
        rows_of = self.lane_table.row_of_index
        acts, steps = self._kinds(vehicle)
        position, action, impact = vehicle.position, vehicle.action, vehicle.impact
        target = getattr(vehicle, "target_lane_index", None)
        row = [
            position[0], position[1], vehicle.heading, vehicle.speed, getattr(vehicle, "target_speed", 0.0),
            rows_of[vehicle.lane_index], -1 if target is None else rows_of[target], vehicle.crashed,
            impact is not None, 0.0 if impact is None else impact[0], 0.0 if impact is None else impact[1],
            getattr(vehicle, "timer", 0.0), action.get("steering", 0.0), action.get("acceleration", 0.0),
            acts, steps,
        ]
        row += self._parameter_row(vehicle)
        row.append(bool(getattr(vehicle, "route", None)))
        row.append(isinstance(vehicle, Vehicle) and vehicle.solid and vehicle.collidable and vehicle.check_collisions)
        return row

    @staticmethod
    def _mark(vehicle) -> list:
        """What the road reads of a vehicle besides its position, to notice outside edits
        (``MARK_ACTION``: the action dict, by identity)."""
        route = getattr(vehicle, "route", None)
        return [vehicle.action, vehicle.heading, vehicle.speed, getattr(vehicle, "target_speed", None),
                getattr(vehicle, "target_lane_index", None), vehicle.lane_index, vehicle.crashed,
                vehicle.impact is None, getattr(vehicle, "timer", None), bool(route)]

    MARK_HEADING, MARK_SPEED, MARK_LANE, MARK_CRASHED, MARK_NO_IMPACT, MARK_TIMER = 1, 2, 5, 6, 7, 8

    def _sync(self) -> np.ndarray:
        """The state matrix of ``self.vehicles`` as they are now (rows in list order)."""
        vehicles, previous = self.vehicles, self._vehicles
        state, views, marks = self._state, self._views, self._marks
        if state is not None and vehicles == previous:  # the same objects (list == compares by identity first)
            if not self.trusted:
                mark = self._mark
                for row, vehicle in enumerate(vehicles):
                    if vehicle.position is not views[row] or mark(vehicle) != marks[row]:
                        self._reread(row, vehicle)
            self.trusted = self.trust_frames
            return state
        row_of = {id(v): row for row, v in enumerate(previous)} if state is not None else {}
        new_state = np.empty((len(vehicles), k.STATE_COLUMNS))
        new_marks = []
        for row, vehicle in enumerate(vehicles):
            old = row_of.get(id(vehicle))
            mark = self._mark(vehicle)
            if (old is not None and previous[old] is vehicle and vehicle.position is views[old]
                    and mark == marks[old]):
                new_state[row] = state[old]
            else:
                new_state[row] = self._read(vehicle)
            new_marks.append(mark)
        self._state, self._vehicles, self._marks = new_state, list(vehicles), new_marks
        self._views = [new_state[row, k.S_X: k.S_Y + 1] for row in range(len(vehicles))]
        for vehicle, view in zip(vehicles, self._views):
            vehicle.position = view
        kinds = new_state[:, k.S_ACTS: k.S_STEPS + 1].tolist()
        self._acts = [int(acts) for acts, _ in kinds]
        self._python_stepped = [row for row, (_, steps) in enumerate(kinds) if steps == k.STEPS_PYTHON]
        self.trusted = self.trust_frames
        return new_state

    trust_frames = False
    """Set by the environment while it simulates a policy step: between this road's frames nothing
    but its own code (which re-reads what it hands to Python) edits the vehicles, so a frame need
    not look for outside edits. The first frame always looks (the ego's decision precedes it)."""
    trusted = False
    """Whether the next frame may skip looking for outside edits (see ``trust_frames``)."""
    _acts: list = []
    _python_stepped: list = []
    _commands_pending = False
    """True from act to step: the state holds commands the objects do not have yet."""

    def _reread(self, row: int, vehicle) -> None:
        """Read one vehicle again (after an outside edit or Python code that changed it). Between
        act and step the row keeps the command act decided (the object learns it after the step)."""
        if self._commands_pending:
            command = self._state[row, k.S_STEERING: k.S_ACCELERATION + 1].copy()
            self._state[row] = self._read(vehicle)
            self._state[row, k.S_STEERING: k.S_ACCELERATION + 1] = command
        else:
            self._state[row] = self._read(vehicle)
        if vehicle.position is not self._views[row]:
            vehicle.position = self._views[row]
        self._marks[row] = self._mark(vehicle)

    # --- frame ---------------------------------------------------------------------------------
    def act(self) -> None:
        if not self.vectorised:
            return super().act()
        if not self.vehicles:
            return
        state = self._sync()
        vehicles, marks = self._vehicles, self._marks
        table = self.lane_table.array
        self._acting = True
        try:
            for row in k.python_decisions(table, state).tolist():
                self._act_in_python(vehicles[row], state, row)
        finally:
            self._acting = False
        k.act_frame(table, state)
        self._commands_pending = True
        # The commands reach the objects' action dicts after the step (clipped, as clip_actions
        # leaves them); a vehicle that steps in Python reads its command now.
        for row in self._python_stepped:
            if self._acts[row] in (k.ACTS_IDM, k.ACTS_CONTROLLED) and not (
                    self._acts[row] == k.ACTS_IDM and marks[row][self.MARK_CRASHED]):
                action = vehicles[row].action = {"steering": float(state[row, k.S_STEERING]),
                                                 "acceleration": float(state[row, k.S_ACCELERATION])}
                marks[row][MARK_ACTION] = action

    def _act_in_python(self, vehicle, state: np.ndarray, row: int) -> None:
        """The parts of ``act`` the kernels leave to highway-env's own code, for one vehicle."""
        acts = self._acts[row]
        if acts == k.ACTS_PYTHON:
            vehicle.act()
        else:
            vehicle.follow_road()  # a no-op unless the target lane's end is reached
            if acts == k.ACTS_IDM and vehicle.enable_lane_change:
                vehicle.change_lane_policy()
        self._reread(row, vehicle)

    def step(self, dt: float) -> None:
        if not self.vectorised:
            return super().step(dt)
        if not self.vehicles:
            return
        # Without an act this frame (a caller that only steps), the commands are the vehicles' actions.
        state = self._sync()
        self._commands_pending = False
        vehicles = self._vehicles
        for row in self._python_stepped:
            vehicles[row].step(dt)
            self._reread(row, vehicles[row])
        events = np.zeros(len(vehicles), dtype=np.int8)
        k.step_frame(self.lane_table.array, state, dt, events)
        self._write_back(state, events)
        self._collide(state, dt)
        self._stepped_in_matrix = True

    def _collide(self, state: np.ndarray, dt: float) -> None:
        """``Road.step``'s collision pass: in the kernel between plain bodies, else all of it, in
        stock order, through highway-env's ``handle_collisions``."""
        vehicles = self._vehicles
        before = state[:, k.S_CRASHED: k.S_IMPACT_Y + 1].copy()
        touched = np.zeros(len(vehicles), dtype=np.bool_)
        if k.collide(state, dt, touched).size:
            state[:, k.S_CRASHED: k.S_IMPACT_Y + 1] = before  # undo, replay everything in Python
            for i in range(len(vehicles)):
                for j in range(i + 1, len(vehicles)):
                    vehicles[i].handle_collisions(vehicles[j], dt)
            for row, vehicle in enumerate(vehicles):
                self._reread(row, vehicle)
            return
        marks = self._marks
        for row in np.flatnonzero(touched).tolist():
            vehicle, mark = vehicles[row], marks[row]
            if state[row, k.S_CRASHED] and not vehicle.crashed:
                vehicle.crashed = mark[self.MARK_CRASHED] = True
            if state[row, k.S_HAS_IMPACT]:
                vehicle.impact = np.array([state[row, k.S_IMPACT_X], state[row, k.S_IMPACT_Y]])
                mark[self.MARK_NO_IMPACT] = False

    def _write_back(self, state: np.ndarray, events: np.ndarray) -> None:
        """The kernel-stepped vehicles' new state onto their objects (positions are views already).
        ``events``: per row, ``kernels.LANE_*`` from the step."""
        table = self.lane_table
        indexes, lanes = table.indexes, table.lanes
        values = state[:, : k.S_ACCELERATION + 1].tolist()
        record_history = self.record_history
        marks = self._marks
        for row, (vehicle, value, event) in enumerate(zip(self._vehicles, values, events.tolist())):
            if event == k.NOT_STEPPED:
                continue
            mark = marks[row]
            vehicle.heading = mark[self.MARK_HEADING] = value[k.S_HEADING]
            vehicle.speed = mark[self.MARK_SPEED] = value[k.S_SPEED]
            if event == k.LANE_TIE:  # within rounding of another lane: the exact stock search decides
                lane_index = self.network.get_closest_lane_index(vehicle.position, vehicle.heading)
                vehicle.lane_index, vehicle.lane = lane_index, self.network.get_lane(lane_index)
                state[row, k.S_LANE] = table.row_of_index[lane_index]
                mark[self.MARK_LANE] = lane_index
            elif event == k.LANE_CHANGED:
                lane_row = int(value[k.S_LANE])
                vehicle.lane_index = mark[self.MARK_LANE] = indexes[lane_row]
                vehicle.lane = lanes[lane_row]
            if value[k.S_CRASHED] and not mark[self.MARK_CRASHED]:
                vehicle.crashed = mark[self.MARK_CRASHED] = True
            if not mark[self.MARK_NO_IMPACT] and not value[k.S_HAS_IMPACT]:
                vehicle.impact = None
                mark[self.MARK_NO_IMPACT] = True
            if mark[self.MARK_TIMER] is not None:
                vehicle.timer = mark[self.MARK_TIMER] = value[k.S_TIMER]
            action = vehicle.action  # clip_actions edits the dict in place
            action["steering"], action["acceleration"] = value[k.S_STEERING], value[k.S_ACCELERATION]
            if record_history:
                vehicle.history.appendleft(vehicle.create_from(vehicle))

    # --- queries -------------------------------------------------------------------------------
    _stepped_in_matrix = False
    """Whether the last ``step`` ran on the state matrix (``frame_states`` hands that frame out once)."""

    def frame_states(self):
        """The frame just stepped, for the observer, in one copy of the state matrix: (vehicles,
        (x, y, heading, speed) rows, (lane rows as floats, lane indexes by row)). None where the
        matrix does not hold it (the fast core's loop ran the frame, or the vehicles changed since)."""
        stepped, self._stepped_in_matrix = self._stepped_in_matrix, False
        if not stepped or self.vehicles != self._vehicles:
            return None
        block = self._state[:, : k.S_LANE + 1].copy()
        return self._vehicles, block[:, k.S_X: k.S_SPEED + 1], (block[:, k.S_LANE], self.lane_table.indexes)

    def synced_state(self) -> np.ndarray:
        """The state matrix of the vehicles as they are now (see ``state_vehicles`` for the rows)."""
        return self._sync()

    @property
    def state_vehicles(self) -> list:
        """The vehicles of the state matrix's rows, in order."""
        return self._vehicles

    def neighbour_vehicles(self, vehicle, lane_index=None):
        """Stock ``neighbour_vehicles``; while the road acts (nobody moves), from the state matrix."""
        lane_index = lane_index or vehicle.lane_index
        if not self._acting or not lane_index:
            return super().neighbour_vehicles(vehicle, lane_index)
        vehicles = self._vehicles
        row = next((r for r, v in enumerate(vehicles) if v is vehicle), None)
        if row is None:
            return super().neighbour_vehicles(vehicle, lane_index)
        front, rear = k.neighbours(self.lane_table.array, self._state, row, self.lane_table.row_of_index[lane_index])
        return (None if front < 0 else vehicles[front]), (None if rear < 0 else vehicles[rear])


class VectorRoad(FastRoad, VectorRoadCore):
    """The roundabout's road on the vector core."""


class VectorRegulatedRoad(FastRegulatedRoad, VectorRoadCore):
    """The intersection's road: the regulation's trajectory predictions and conflict tests in kernels."""

    def enforce_road_rules(self) -> None:
        super().enforce_road_rules()
        self.trusted = False  # yielding vehicles have new target speeds

    def _conflicting_pairs(self, vehicles: list) -> list:
        if type(self).is_conflict_possible is not RegulatedRoad.is_conflict_possible or not self.vectorised:
            return super()._conflicting_pairs(vehicles)
        table = self.lane_table
        state = self._sync()
        vehicles = self._vehicles
        count, times = len(vehicles), CONFLICT_TIMES
        positions = np.zeros((count, times.size, 2))
        headings = np.zeros((count, times.size))
        routes = np.zeros((count, 8), dtype=np.int64)
        route_lengths = np.zeros(count, dtype=np.int64)
        kernel_rows = []
        for row, vehicle in enumerate(vehicles):
            route = self._route_rows(vehicle, table) if isinstance(vehicle, ControlledVehicle) and (
                type(vehicle).predict_trajectory_constant_speed is ControlledVehicle.predict_trajectory_constant_speed
            ) else None
            if route is None or len(route) > routes.shape[1]:
                predicted, predicted_headings = vehicle.predict_trajectory_constant_speed(times)
                positions[row] = np.array(predicted, dtype=float).reshape(-1, 2)
                headings[row] = np.array(predicted_headings, dtype=float)
                continue
            routes[row, : len(route)] = route
            route_lengths[row] = len(route)
            kernel_rows.append(row)
        k.predict_along_routes(table.array, state, routes, route_lengths, times, positions, headings,
                               np.array(kernel_rows, dtype=np.int64))
        return [tuple(pair) for pair in k.conflicting_pairs(state, positions, headings).tolist()]

    @staticmethod
    def _route_rows(vehicle, table: LaneTable) -> list | None:
        """Lane rows of the route as ``position_heading_along_route`` resolves its heads; None where
        a head names no lane (the stock prediction then raises, and so will the fallback)."""
        current = vehicle.lane_index
        route = vehicle.route or [current]
        graph = vehicle.road.network.graph
        rows = []
        for _from, _to, _id in route:
            if _id is None:
                _id = current[2] if current[2] < len(graph[current[0]][current[1]]) else 0
            row = table.row_of_index.get((_from, _to, _id))
            if row is None:
                return None
            rows.append(row)
        return rows


VECTOR_ROAD_CLASSES = {FastRoad: VectorRoad, FastRegulatedRoad: VectorRegulatedRoad}


def vectorise_road(road: Road) -> Road:
    """Re-class an observed ROAD road to the vector core in place (through the fast core's twin)."""
    accelerate_road(road)
    road.__class__ = VECTOR_ROAD_CLASSES[type(road)]
    road.attach_lane_table()
    return road
