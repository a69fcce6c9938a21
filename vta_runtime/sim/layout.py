"""The home's layout table: rooms, walls with doorways, furniture, objects, places, the user and other people.

Pure data (metres, degrees). `scene.py` turns it into MJCF; `HomeSim` reads names, rooms and
places from it. The house spans x in [0, 10], y in [0, 8]:

    y=8 +-----------+----------------------+
        |  kitchen  |     living room      |
    4.5 +--  ----  -+------  ----  --------+   (doorways)
        |            hallway            [C]|   C = charging station
    3.0 +--  ----+--  --+------  ----------+
        | bedroom |bath |      office      |
    y=0 +---------+-----+------------------+
        x=0      4     6                  10
"""
from __future__ import annotations

from dataclasses import dataclass, field

WALL_T = 0.1  # wall thickness
WALL_H = 1.2  # low walls: the head can see over nothing, but a free camera can look in
HOUSE_X = 10.0
HOUSE_Y = 8.0


@dataclass(frozen=True)
class Room:
    """An axis-aligned room rectangle."""

    name: str
    x0: float
    y0: float
    x1: float
    y1: float


@dataclass(frozen=True)
class FurnitureSpec:
    """A box with a top surface (centre, half sizes, height) and optional extra boxes (backrests)."""

    name: str
    x: float
    y: float
    hx: float
    hy: float
    top: float
    rgba: tuple[float, float, float, float]
    extras: tuple[tuple[float, float, float, float, float, float], ...] = ()  # (dx,dy,cz,hx,hy,hz)


@dataclass(frozen=True)
class ObjectSpec:
    """A movable object resting on a piece of furniture: shape, size, colour, mass."""

    name: str
    kind: str
    color: str
    on: str
    x: float
    y: float
    shape: str  # box | cylinder | sphere
    size: tuple[float, ...]  # MJCF half sizes: box (hx,hy,hz), cylinder (r, half_h), sphere (r,)
    rgba: tuple[float, float, float, float]
    mass: float = 0.15
    category: str = ""  # what kind of thing it is ("tableware", "drink", ...): written into the MJCF

    @property
    def half_height(self) -> float:
        """Half of the object's vertical extent."""
        if self.shape == "box":
            return self.size[2]
        if self.shape == "cylinder":
            return self.size[1]
        return self.size[0]


ROOMS: tuple[Room, ...] = (
    Room("kitchen", 0.0, 4.5, 4.0, 8.0),
    Room("living room", 4.0, 4.5, 10.0, 8.0),
    Room("hallway", 0.0, 3.0, 10.0, 4.5),
    Room("bedroom", 0.0, 0.0, 4.0, 3.0),
    Room("bathroom", 4.0, 0.0, 6.0, 3.0),
    Room("office", 6.0, 0.0, 10.0, 3.0),
)

# Wall lines with their doorway gaps: (x0, y0, x1, y1, [(gap_from, gap_to), ...]) along the line.
WALLS: tuple[tuple[float, float, float, float, tuple[tuple[float, float], ...]], ...] = (
    (0.0, 0.0, 10.0, 0.0, ()),
    (0.0, 8.0, 10.0, 8.0, ()),
    (0.0, 0.0, 0.0, 8.0, ()),
    (10.0, 0.0, 10.0, 8.0, ()),
    (0.0, 4.5, 10.0, 4.5, ((1.4, 2.6), (5.6, 7.0))),  # kitchen door, living-room door
    (0.0, 3.0, 10.0, 3.0, ((1.4, 2.6), (4.4, 5.6), (7.2, 8.4))),  # bedroom, bathroom, office
    (4.0, 4.5, 4.0, 8.0, ((4.9, 6.1),)),  # kitchen <-> living room
    (4.0, 0.0, 4.0, 3.0, ()),
    (6.0, 0.0, 6.0, 3.0, ()),
)

WOOD = (0.55, 0.38, 0.22, 1.0)
FURNITURE: tuple[FurnitureSpec, ...] = (
    FurnitureSpec("kitchen counter", 0.36, 6.6, 0.3, 1.2, 0.9, (0.85, 0.85, 0.8, 1.0)),
    FurnitureSpec("kitchen table", 2.4, 6.4, 0.45, 0.35, 0.75, WOOD),
    FurnitureSpec("sofa", 8.4, 7.5, 1.0, 0.4, 0.45, (0.3, 0.35, 0.6, 1.0),
                  extras=((0.0, 0.3, 0.75, 1.0, 0.1, 0.3),)),
    FurnitureSpec("coffee table", 8.4, 6.3, 0.5, 0.3, 0.45, WOOD),
    FurnitureSpec("shelf", 4.26, 7.3, 0.2, 0.5, 1.0, (0.45, 0.3, 0.2, 1.0)),
    FurnitureSpec("bed", 1.05, 1.0, 1.0, 0.8, 0.5, (0.8, 0.8, 0.9, 1.0)),
    FurnitureSpec("desk", 8.4, 0.41, 0.7, 0.35, 0.75, WOOD),
)

OBJECTS: tuple[ObjectSpec, ...] = (
    ObjectSpec("red cup", "cup", "red", "kitchen table", 2.25, 6.12, "cylinder", (0.035, 0.05),
               (0.85, 0.1, 0.1, 1.0), 0.12, "tableware"),
    ObjectSpec("blue cup", "cup", "blue", "kitchen table", 2.6, 6.12, "cylinder", (0.035, 0.05),
               (0.1, 0.2, 0.85, 1.0), 0.12, "tableware"),
    ObjectSpec("glass", "glass", "", "kitchen counter", 0.55, 6.9, "cylinder", (0.03, 0.055),
               (0.8, 0.9, 0.95, 0.5), 0.1, "tableware"),
    ObjectSpec("water bottle", "water bottle", "", "kitchen counter", 0.55, 6.2, "cylinder",
               (0.035, 0.11), (0.6, 0.8, 1.0, 0.7), 0.3, "drink"),
    ObjectSpec("blue book", "book", "blue", "shelf", 4.38, 7.1, "box", (0.07, 0.05, 0.015),
               (0.1, 0.25, 0.8, 1.0), 0.25, "book"),
    ObjectSpec("red book", "book", "red", "desk", 8.1, 0.65, "box", (0.07, 0.05, 0.015),
               (0.8, 0.15, 0.1, 1.0), 0.25, "book"),
    ObjectSpec("apple", "apple", "red", "coffee table", 8.2, 6.1, "sphere", (0.04,),
               (0.8, 0.05, 0.05, 1.0), 0.15, "fruit"),
    ObjectSpec("phone", "phone", "", "coffee table", 8.65, 6.1, "box", (0.04, 0.075, 0.008),
               (0.1, 0.1, 0.1, 1.0), 0.15, "electronics"),
    ObjectSpec("keys", "keys", "", "desk", 8.7, 0.65, "box", (0.04, 0.025, 0.01),
               (0.75, 0.7, 0.3, 1.0), 0.05, "personal item"),
    ObjectSpec("green ball", "ball", "green", "bed", 1.6, 1.6, "sphere", (0.05,),
               (0.1, 0.75, 0.2, 1.0), 0.1, "toy"),
)

# Places the robot can stand at: (x, y, yaw_deg). The charging station is home.
PLACES: dict[str, tuple[float, float, float]] = {
    "kitchen": (2.0, 5.4, 90.0),
    "living room": (6.5, 5.6, 0.0),
    "bedroom": (2.4, 2.2, -90.0),
    "bathroom": (5.0, 1.8, -90.0),
    "office": (7.8, 1.8, -90.0),
    "hallway": (5.0, 3.75, 180.0),
    "charging station": (9.3, 3.75, 180.0),
}

USER_START = (7.0, 6.6, -90.0)  # standing in the living room, facing south

POSTURES = ("standing", "sitting", "lying")
GESTURES = ("", "waving", "raising left arm", "raising right arm", "pointing left", "pointing right")
MAX_PEOPLE = 6  # person slots in the MJCF (mocap bodies); the layout or the settings say who fills them


@dataclass(frozen=True)
class PersonSpec:
    """Someone in the home besides the user: where, how (posture, gesture) and the gender word the data needs."""

    name: str
    x: float
    y: float
    yaw: float = 0.0  # degrees
    posture: str = "standing"  # one of POSTURES
    gesture: str = ""  # one of GESTURES ("" none)
    gender: str = ""  # "female" | "male" | ""


PEOPLE: tuple[PersonSpec, ...] = (
    PersonSpec("alex", 3.4, 7.4, -135.0, "standing", "waving", "male"),
    PersonSpec("robin", 9.1, 7.35, -90.0, "sitting", "", "female"),
    PersonSpec("jamie", 5.6, 7.5, -60.0, "standing", "raising left arm", "male"),
    PersonSpec("tracy", 1.0, 1.4, 180.0, "lying", "", "female"),
    PersonSpec("morgan", 9.3, 1.9, 180.0, "standing", "pointing right", "female"),
)


@dataclass(frozen=True)
class Layout:
    """The whole table in one record (so tests or a caller could swap in another home)."""

    rooms: tuple[Room, ...] = ROOMS
    walls: tuple = WALLS
    furniture: tuple[FurnitureSpec, ...] = FURNITURE
    objects: tuple[ObjectSpec, ...] = OBJECTS
    places: dict[str, tuple[float, float, float]] = field(default_factory=lambda: dict(PLACES))
    user_start: tuple[float, float, float] = USER_START
    people: tuple[PersonSpec, ...] = PEOPLE


def room_of(x: float, y: float, rooms: tuple[Room, ...] = ROOMS) -> str:
    """Name of the room containing (x, y), "" outside the house."""
    for r in rooms:
        if r.x0 <= x <= r.x1 and r.y0 <= y <= r.y1:
            return r.name
    return ""


def body_name(name: str) -> str:
    """MJCF-safe body name for a world name ("red cup" -> "red_cup")."""
    return name.replace(" ", "_")
