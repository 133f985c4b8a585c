"""Synthetic driving scenes: a four-way intersection, the ego on a route through it, other vehicles and
pedestrians moving at constant velocity, and an expert that picks one of the paper's 9 actions.

Frames. Scenes are built in a *canonical* frame where the ego approaches the intersection from the
south, heading +Y (the plan-view convention: X right, Y forward, yaw counter-clockwise, yaw 0 along +Y).
Each episode is then turned by a random multiple of 90 degrees into the *world* frame, so that the
north-up plan view differs from the direction-of-travel one. Roads: a north-south road |x| < 7 and an
east-west road |y| < 7, two 3.5 m lanes per direction, right-hand traffic; sidewalks beyond.

Everything is deterministic given the seed (numpy's default_rng).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

LANE = 3.5
ROAD_HALF = 2 * LANE  # each road is 4 lanes wide
SIDEWALK = 3.0
STEERS = ("left", "straight", "right")
SPEEDS = ("fast", "slow", "stop")
#: The 9 discrete actions, index = 3 * steer + speed.
ACTIONS = tuple(f"{s}-{v}" for s in STEERS for v in SPEEDS)
ROUTES = ("left", "straight", "right")
VEHICLE, PEDESTRIAN = 0, 1
CLASS_NAMES = ("vehicle", "pedestrian")

EGO_LENGTH, EGO_WIDTH = 4.5, 1.9
SPEED_OF = {"fast": 8.0, "slow": 3.0, "stop": 0.0}  # m/s the ego drives at per action
TURN_CURVATURE = 0.15  # 1/m, the ego's curvature when steering left (+) or right (-)
LOOKAHEAD = 7.0  # m along the route, pure pursuit
STEER_DEADBAND = 0.06  # rad: within it, "straight"
PATH_HALF_WIDTH = 1.2  # m: an object whose edge comes this close to the route is in the way
STOP_GAP, SLOW_GAP = 6.0, 18.0  # m of free road ahead of the ego's nose, vehicles
PED_STOP_GAP, PED_SLOW_GAP = 10.0, 20.0  # pedestrians get more room
HORIZON = 30.0  # m of route the expert looks along
CONTROL_STEPS = 5  # expert decisions per recorded frame


def action_index(steer: str, speed: str) -> int:
    """The index in ACTIONS of (steer, speed)."""
    return 3 * STEERS.index(steer) + SPEEDS.index(speed)


def route_path(route: str, lane_x: float, step: float = 0.25) -> np.ndarray:
    """The route's centre line in the canonical frame, (P, 4): x, y, heading, curvature, every `step` m
    from y = -60 to 45 m past the intersection. Left turns go from the inner lane (x = 1.75) into the
    westbound inner lane (y = 1.75) on a 9 m arc; right turns from the outer lane (x = 5.25) into the
    eastbound outer lane (y = -5.25) on a 7 m arc; straight keeps lane_x."""
    pieces = []
    if route == "straight":
        y = np.arange(-60.0, 60.0, step)
        pieces.append(np.stack([np.full_like(y, lane_x), y, np.zeros_like(y), np.zeros_like(y)], 1))
    else:
        radius = 9.0 if route == "left" else 7.0
        sign = 1.0 if route == "left" else -1.0
        x_in = 1.75 if route == "left" else 5.25
        y_out = 1.75 if route == "left" else -5.25
        y_start = y_out - radius
        y = np.arange(-60.0, y_start, step)
        pieces.append(np.stack([np.full_like(y, x_in), y, np.zeros_like(y), np.zeros_like(y)], 1))
        centre = np.array([x_in - sign * radius, y_start])
        n = math.ceil(radius * math.pi / 2 / step)
        phi = np.linspace(0.0, math.pi / 2, n + 1)[:-1]  # heading turned so far, steps just under `step`
        # On the arc: position = centre + radius * (sign*cos(phi), sin(phi)) for left (mirror for right)
        px = centre[0] + sign * radius * np.cos(phi)
        py = centre[1] + radius * np.sin(phi)
        pieces.append(np.stack([px, py, sign * phi, np.full_like(phi, sign / radius)], 1))
        x_end = centre[0]
        d = np.arange(0.0, 45.0, step)
        px = x_end - sign * d
        pieces.append(np.stack([px, np.full_like(d, y_out), np.full_like(d, sign * math.pi / 2), 0 * d], 1))
    return np.concatenate(pieces, 0)


@dataclass
class Agent:
    """A moving object: class, size (length, width, height) and a constant-velocity motion, either
    along a path (P, 4) at `speed` from arclength `s`, or straight from (x, y) heading `yaw`."""

    cls: int
    size: tuple[float, float, float]
    speed: float
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    path: np.ndarray | None = None
    s: float = 0.0

    def pose(self) -> tuple[float, float, float]:
        """(x, y, yaw) now, in the canonical frame."""
        if self.path is None:
            return self.x, self.y, self.yaw
        i = int(np.clip(round(self.s / 0.25), 0, len(self.path) - 1))
        x, y, yaw, _ = self.path[i]
        return float(x), float(y), float(yaw)

    def advance(self, dt: float) -> None:
        """Move on for dt seconds."""
        if self.path is not None:
            self.s += self.speed * dt
        else:
            self.x -= self.speed * dt * math.sin(self.yaw)
            self.y += self.speed * dt * math.cos(self.yaw)


@dataclass
class Frame:
    """One training frame: the ego's canonical pose, its world heading, the objects (ego-frame boxes
    (N, 5) x, y, yaw, length, width; heights (N,); classes (N,)) and the expert's action."""

    ego_heading: float
    boxes: np.ndarray
    heights: np.ndarray
    classes: np.ndarray
    action: int
    ego_canonical: tuple[float, float, float]
    route: str = "straight"
    meta: dict = field(default_factory=dict)


def to_ego(boxes_canonical: np.ndarray, ego: tuple[float, float, float]) -> np.ndarray:
    """Canonical-frame boxes (N, 5) into the ego frame (ego at the origin heading +Y)."""
    x, y, psi = ego
    c, s = math.cos(-psi), math.sin(-psi)
    dx, dy = boxes_canonical[:, 0] - x, boxes_canonical[:, 1] - y
    out = boxes_canonical.copy()
    out[:, 0] = c * dx - s * dy
    out[:, 1] = s * dx + c * dy
    out[:, 2] = np.mod(boxes_canonical[:, 2] - psi, 2 * math.pi)
    return out


def expert_action(path: np.ndarray, ego: tuple[float, float, float], boxes: np.ndarray, classes) -> int:
    """The expert's action for the ego at canonical pose `ego` on route `path` (route_path's output),
    with the other objects' canonical boxes (N, 5) and classes (0 vehicle, 1 pedestrian).

    Steering, pure pursuit: the route point LOOKAHEAD m past the nearest one, seen from the ego at an
    angle beyond +-STEER_DEADBAND, gives left (positive, counter-clockwise) or right. Speed: an object
    within PATH_HALF_WIDTH of the next HORIZON m of route (its footprint approximated by a disc of
    half its width) stops the ego when its gap is below STOP_GAP (PED_STOP_GAP for pedestrians), slows
    it below SLOW_GAP (PED_SLOW_GAP); on or just before a curve the ego goes slow."""
    x, y, psi = ego
    boxes = np.asarray(boxes, float).reshape(-1, 5)
    classes = np.asarray(classes).reshape(-1)
    near = int(np.argmin(np.hypot(path[:, 0] - x, path[:, 1] - y)))
    step = float(np.hypot(*(path[1, :2] - path[0, :2])))
    target = path[min(near + round(LOOKAHEAD / step), len(path) - 1)]
    ahead = to_ego(np.array([[target[0], target[1], 0.0, 1.0, 1.0]]), ego)[0]
    angle = math.atan2(-ahead[0], ahead[1])  # counter-clockwise from the ego's heading
    steer = "left" if angle > STEER_DEADBAND else "right" if angle < -STEER_DEADBAND else "straight"

    speed = "fast"
    upcoming = path[near : near + round(HORIZON / step)]
    if np.any(upcoming[: round(8.0 / step), 3] != 0.0):
        speed = "slow"
    if len(boxes):
        # distance of each object to each upcoming route point, (N, P)
        d = np.hypot(boxes[:, None, 0] - upcoming[None, :, 0], boxes[:, None, 1] - upcoming[None, :, 1])
        on = d <= PATH_HALF_WIDTH + boxes[:, None, 4] / 2
        for i in np.flatnonzero(on.any(1)):
            first = int(np.argmax(on[i]))
            gap = first * step - EGO_LENGTH / 2 - boxes[i, 3] / 2
            stop_gap, slow_gap = (
                (PED_STOP_GAP, PED_SLOW_GAP) if classes[i] == PEDESTRIAN else (STOP_GAP, SLOW_GAP)
            )
            if gap < stop_gap:
                speed = "stop"
            elif gap < slow_gap and speed == "fast":
                speed = "slow"
    return action_index(steer, speed)


def _size(rng: np.random.Generator, cls: int) -> tuple[float, float, float]:
    if cls == VEHICLE:
        return float(rng.uniform(3.8, 5.0)), float(rng.uniform(1.7, 2.0)), float(rng.uniform(1.4, 1.8))
    return float(rng.uniform(0.5, 0.7)), float(rng.uniform(0.5, 0.7)), float(rng.uniform(1.6, 1.9))


def _agents(rng: np.random.Generator, path: np.ndarray, ego_s: float, lane_x: float) -> list[Agent]:
    """Other traffic for one episode, in the canonical frame."""
    agents: list[Agent] = []
    if rng.random() < 0.7:  # a lead vehicle on the ego's route, often slow or stopped
        speed = 0.0 if rng.random() < 0.4 else float(rng.uniform(1.0, 6.0))
        s = ego_s + float(rng.uniform(6.0, 45.0))
        agents.append(Agent(VEHICLE, _size(rng, VEHICLE), speed, path=path, s=s))
    other_lane = 5.25 if lane_x < 3.5 else 1.75
    for _ in range(rng.integers(0, 3)):  # same direction, the other lane
        agents.append(
            Agent(
                VEHICLE,
                _size(rng, VEHICLE),
                float(rng.uniform(2, 10)),
                other_lane,
                float(rng.uniform(-60, 40)),
            )
        )
    for _ in range(rng.integers(0, 4)):  # oncoming
        lx = -1.75 if rng.random() < 0.5 else -5.25
        agents.append(
            Agent(
                VEHICLE,
                _size(rng, VEHICLE),
                float(rng.uniform(3, 10)),
                lx,
                float(rng.uniform(-40, 60)),
                math.pi,
            )
        )
    for _ in range(rng.integers(0, 4)):  # cross traffic, eastbound on y < 0, westbound on y > 0
        ly = float(rng.choice([-5.25, -1.75, 1.75, 5.25]))
        yaw = -math.pi / 2 if ly < 0 else math.pi / 2  # -pi/2 heads +X (east)
        speed = 0.0 if rng.random() < 0.3 else float(rng.uniform(3, 9))
        start = float(rng.uniform(-50, 10))
        x0 = start if ly < 0 else -start
        agents.append(Agent(VEHICLE, _size(rng, VEHICLE), speed, x0, ly, yaw))
    for _ in range(rng.integers(0, 5)):  # pedestrians on the sidewalks of the north-south road
        side = ROAD_HALF + SIDEWALK / 2
        px = side if rng.random() < 0.5 else -side
        yaw = 0.0 if rng.random() < 0.5 else math.pi
        agents.append(
            Agent(
                PEDESTRIAN,
                _size(rng, PEDESTRIAN),
                float(rng.uniform(0.8, 1.8)),
                px,
                float(rng.uniform(-50, 40)),
                yaw,
            )
        )
    if rng.random() < 0.45:  # someone on the crosswalk in front of the ego's stop line
        px = float(rng.uniform(-ROAD_HALF - 2, ROAD_HALF + 2))
        yaw = -math.pi / 2 if rng.random() < 0.5 else math.pi / 2
        agents.append(Agent(PEDESTRIAN, _size(rng, PEDESTRIAN), float(rng.uniform(0.8, 1.6)), px, -9.0, yaw))
    return agents


def generate_episodes(seed: int, episodes: int, frames_per_episode: int = 8, dt: float = 0.5) -> list[Frame]:
    """Drive `episodes` episodes of `frames_per_episode` frames each; the ego follows the expert, with a
    random recovery perturbation now and then (the paper's DAgger-like noise: the label stays the
    expert's). Returns the frames in order."""
    rng = np.random.default_rng(seed)
    frames: list[Frame] = []
    for episode in range(episodes):
        route = ROUTES[int(rng.integers(0, 3))]
        lane_x = 1.75 if route == "left" else 5.25 if route == "right" else float(rng.choice([1.75, 5.25]))
        path = route_path(route, lane_x)
        ego_s = float(rng.uniform(10.0, 85.0))  # from 50 m before to past the intersection
        i = int(round(ego_s / 0.25))
        px, py, ph, _ = path[i]
        ph += float(rng.normal(0.0, 0.07))
        # Lateral offset to the lane's left (positive) or right.
        off = float(rng.normal(0.0, 0.4))
        ex, ey = px - off * math.cos(ph), py - off * math.sin(ph)
        ego = (float(ex), float(ey), float(ph))
        agents = _agents(rng, path, ego_s, lane_x)
        turn = int(rng.integers(0, 4)) * math.pi / 2  # canonical -> world
        for _ in range(frames_per_episode):
            canon, classes = _canonical_boxes(agents), _classes(agents)
            heights = np.array([a.size[2] for a in agents], float)
            action = expert_action(path, ego, canon, classes)
            boxes = to_ego(canon, ego)
            frames.append(
                Frame(
                    ego_heading=float((ego[2] + turn) % (2 * math.pi)),
                    boxes=boxes,
                    heights=heights,
                    classes=classes,
                    action=action,
                    ego_canonical=ego,
                    route=route,
                    meta={"episode": episode},
                )
            )
            perturb = rng.random() < 0.15  # perturb the steering for this interval, keep the speed
            forced = int(rng.integers(0, 3))
            for _ in range(CONTROL_STEPS):  # the expert re-decides CONTROL_STEPS times per frame
                executed = expert_action(path, ego, _canonical_boxes(agents), _classes(agents))
                if perturb:
                    executed = 3 * forced + executed % 3
                ego = _drive(ego, executed, dt / CONTROL_STEPS)
                for a in agents:
                    a.advance(dt / CONTROL_STEPS)
    return frames


def _canonical_boxes(agents: list[Agent]) -> np.ndarray:
    """The agents' boxes (N, 5) now, canonical frame."""
    if not agents:
        return np.zeros((0, 5))
    return np.array([[*a.pose(), a.size[0], a.size[1]] for a in agents], float)


def _classes(agents: list[Agent]) -> np.ndarray:
    return np.array([a.cls for a in agents], np.int64)


def _drive(ego: tuple[float, float, float], action: int, dt: float) -> tuple[float, float, float]:
    """The ego's unicycle step under a discrete action."""
    x, y, psi = ego
    v = SPEED_OF[SPEEDS[action % 3]]
    kappa = (TURN_CURVATURE, 0.0, -TURN_CURVATURE)[action // 3]
    psi_new = psi + kappa * v * dt
    mid = 0.5 * (psi + psi_new)
    return x - v * dt * math.sin(mid), y + v * dt * math.cos(mid), psi_new
