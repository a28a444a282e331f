"""The world as data: a scene file per planning problem (domains/<d>/scenes/<problem>.toml).

The format is documented in domains/household/scenes/README.md; this module holds its
types and `load_scene`, which validates beyond the types: every error names the file,
the key (a path such as `$.objects[0].marker.id`) and the bad value.

Frames: the world frame has z up; lengths are metres, angles radians. A 2-D pose
(`Pose2D`) is a pose on the floor (x, y, yaw about z). A `Mount` is a pose in a parent
frame, its rotation given as roll, pitch, yaw (R = Rz(yaw) Ry(pitch) Rx(roll)).

The scene lives in the shared layer because more than one process reads it: the
simulation builds the world from it, and the region map of the knowledge base is
generated from it (services/world/region_map.py, `region_map_of`).
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Literal

import msgspec

from services.pddl import PddlError, Problem, load_domain, load_problem
from services.runtime.config import ConfigError, convert_config, load_toml
from services.world.region_map import Region as PlacementRegion
from services.world.region_map import RegionMap

Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]

APRILTAG_36H11_IDS = 587  # ids 0..586 exist in the 36h11 family
SURFACE_TOLERANCE_M = 1e-3


class Pose2D(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    x_m: float
    y_m: float
    yaw_rad: float = 0.0


class Mount(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    position_m: Vec3
    rpy_rad: Vec3 = (0.0, 0.0, 0.0)


class Box(
    msgspec.Struct,
    frozen=True,
    kw_only=True,
    forbid_unknown_fields=True,
    tag="box",
    tag_field="type",
):
    """A box of half extents `half_size_m`, centred at the shape's origin."""

    half_size_m: Vec3


class Cylinder(
    msgspec.Struct,
    frozen=True,
    kw_only=True,
    forbid_unknown_fields=True,
    tag="cylinder",
    tag_field="type",
):
    """An upright cylinder (axis along z) centred at the shape's origin."""

    radius_m: float
    height_m: float


Shape = Box | Cylinder


class Part(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """One static box of a piece of furniture, in world coordinates."""

    center_m: Vec3
    half_size_m: Vec3


class Bounds(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    min_m: Vec3
    max_m: Vec3


class Furniture(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    name: str  # the PDDL object
    room: str
    parts: list[Part]
    color_rgb: Vec3 = (0.6, 0.45, 0.3)
    region: Bounds | None = None  # required: checked by load_scene, to name the furniture
    dock: Pose2D  # where the robot's base stands to handle things on it


class Marker(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """An AprilTag 36h11 marker: `size_m` is the edge of its black square (what pose
    estimation needs); the rendered quad adds a white margin of one cell on each side.
    It is mounted at `mount` in the object's frame, facing the mount frame's +x with the
    tag's top towards +z."""

    id: int
    size_m: float
    mount: Mount


class SceneObject(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    name: str  # the PDDL object
    on: str  # the furniture it starts on: must match the problem's initial placement
    at_m: Vec2  # where on it (world x, y); it stands on the region's floor
    yaw_rad: float = 0.0
    shape: Shape
    mass_kg: float
    color_rgb: Vec3 = (0.8, 0.1, 0.1)
    marker: Marker


class Camera(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """A stationary pinhole camera at `position_m` looking at `look_at_m` (image up is
    world +z as far as possible)."""

    name: str
    position_m: Vec3
    look_at_m: Vec3
    width_px: int = 640
    height_px: int = 480
    fx_px: float
    fy_px: float
    cx_px: float
    cy_px: float
    near_m: float = 0.05
    far_m: float = 20.0
    rate_hz: float = 2.0


class Room(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    name: str  # the PDDL room
    min_m: Vec2
    max_m: Vec2


class Doorway(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """The gap in the wall between two rooms that share a boundary (x or y = const)."""

    rooms: tuple[str, str]
    center_m: Vec2
    width_m: float


class Walls(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    height_m: float = 1.2
    thickness_m: float = 0.1


class RobotConfig(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    name: str  # the PDDL robot
    model: Literal["fetch"] = "fetch"
    start: Pose2D


class Physics(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    dt_s: float = 0.01
    gravity_m_s2: float = 9.81
    friction: float = 0.8


class SceneFile(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    domain: str  # PDDL files, relative to the scene file
    problem: str
    physics: Physics = Physics()
    walls: Walls = Walls()
    robot: RobotConfig
    rooms: list[Room]
    doorways: list[Doorway] = []
    furniture: list[Furniture]
    objects: list[SceneObject] = []
    cameras: list[Camera] = []


class Scene(msgspec.Struct, frozen=True, kw_only=True):
    """A validated scene: the file's content, where it came from, and its problem."""

    path: Path
    spec: SceneFile
    problem: Problem

    def furniture(self, name: str) -> Furniture:
        found = next((f for f in self.spec.furniture if f.name == name), None)
        if found is None:
            raise KeyError(f"{self.path}: no furniture {name!r}")
        return found

    def object(self, name: str) -> SceneObject:
        found = next((o for o in self.spec.objects if o.name == name), None)
        if found is None:
            raise KeyError(f"{self.path}: no object {name!r}")
        return found

    def region(self, furniture: str) -> Bounds:
        region = self.furniture(furniture).region
        assert region is not None  # load_scene checked
        return region

    def room_of(self, x_m: float, y_m: float) -> Room | None:
        return next(
            (
                r
                for r in self.spec.rooms
                if r.min_m[0] <= x_m <= r.max_m[0] and r.min_m[1] <= y_m <= r.max_m[1]
            ),
            None,
        )


def load_scene(path: Path) -> Scene:
    """Read and validate a scene file and the PDDL problem it names."""
    spec = load_toml(path, SceneFile)
    try:
        problem = load_problem(path.parent / spec.problem, load_domain(path.parent / spec.domain))
    except (PddlError, OSError) as error:
        raise ConfigError(
            f"{path}: `$.domain`/`$.problem` = {(spec.domain, spec.problem)!r}: {error}"
        ) from None
    _Checker(path, spec, problem).check()
    return Scene(path=path, spec=spec, problem=problem)


def parse_scene(text: str, source: str, problem: Problem) -> Scene:
    """A scene from its text (as a recording carries it), for `problem` in place of the
    files it names; validated as `load_scene` does, errors naming `source`."""
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(source, f"not valid TOML: {error}") from None
    spec = convert_config(raw, SceneFile, source)
    _Checker(Path(source), spec, problem).check()
    return Scene(path=Path(source), spec=spec, problem=problem)


def region_map_of(scene: Scene) -> RegionMap:
    """The knowledge base's region map: one region per piece of furniture, as the scene
    gives it (margin and confirmation frames at their defaults; change them with
    `msgspec.structs.replace`)."""
    return RegionMap(
        regions=[
            PlacementRegion(base=f.name, min_m=region.min_m, max_m=region.max_m)
            for f in scene.spec.furniture
            if (region := f.region) is not None
        ]
    )


class _Checker:
    def __init__(self, path: Path, spec: SceneFile, problem: Problem) -> None:
        self.path, self.spec, self.problem = path, spec, problem
        self.rooms = {r.name: r for r in spec.rooms}
        self.furniture = {f.name: f for f in spec.furniture}

    def fail(self, where: str, value: object, why: str) -> ConfigError:
        return ConfigError(f"{self.path}: `{where}` = {value!r}: {why}")

    def check(self) -> None:
        self._names()
        self._rooms()
        for i, furniture in enumerate(self.spec.furniture):
            self._furniture(f"$.furniture[{i}]", furniture)
        markers: dict[int, str] = {}
        for i, obj in enumerate(self.spec.objects):
            self._object(f"$.objects[{i}]", obj, markers)
        for i, camera in enumerate(self.spec.cameras):
            self._camera(f"$.cameras[{i}]", camera)
        robot = self.spec.robot
        if self._room_at(robot.start) != self._init("in", robot.name):
            raise self.fail(
                "$.robot.start",
                (robot.start.x_m, robot.start.y_m),
                f"not in the room the problem puts {robot.name} in "
                f"({self._init('in', robot.name)})",
            )
        if self.spec.physics.dt_s <= 0:
            raise self.fail("$.physics.dt_s", self.spec.physics.dt_s, "must be positive")

    def _init(self, function: str, obj: str) -> str | None:
        return self.problem.init.value(function, (obj,))

    def _names(self) -> None:
        """Every named thing is an object of the problem, of the right type, named once."""
        typed = [
            ("$.robot.name", self.spec.robot.name, "robot"),
            *((f"$.rooms[{i}].name", r.name, "room") for i, r in enumerate(self.spec.rooms)),
            *(
                (f"$.furniture[{i}].name", f.name, "furniture")
                for i, f in enumerate(self.spec.furniture)
            ),
            *(
                (f"$.objects[{i}].name", o.name, "transportable")
                for i, o in enumerate(self.spec.objects)
            ),
        ]
        seen: dict[str, str] = {}
        objects = self.problem.all_objects()
        for where, name, kind in typed:
            if name in seen:
                raise self.fail(where, name, f"already named at `{seen[name]}`")
            seen[name] = where
            if name not in objects:
                raise self.fail(where, name, f"the problem {self.problem.name} has no such object")
            if not self.problem.domain.is_subtype(objects[name], kind):
                raise self.fail(where, name, f"is a {objects[name]} in the problem, not a {kind}")
        names = {c.name for c in self.spec.cameras}
        if len(names) != len(self.spec.cameras):
            raise self.fail("$.cameras", sorted(c.name for c in self.spec.cameras), "names repeat")

    def _rooms(self) -> None:
        for i, room in enumerate(self.spec.rooms):
            if any(lo >= hi for lo, hi in zip(room.min_m, room.max_m, strict=True)):
                raise self.fail(f"$.rooms[{i}].min_m", room.min_m, "must lie below max_m")
        for i, door in enumerate(self.spec.doorways):
            where = f"$.doorways[{i}]"
            for j, name in enumerate(door.rooms):
                if name not in self.rooms:
                    raise self.fail(f"{where}.rooms[{j}]", name, "no such room in the scene")
            a, b = (self.rooms[n] for n in door.rooms)
            wall = shared_wall(a, b)
            if wall is None:
                raise self.fail(f"{where}.rooms", door.rooms, "the rooms share no wall")
            axis, at = wall
            if abs(door.center_m[axis] - at) > SURFACE_TOLERANCE_M:
                raise self.fail(f"{where}.center_m", door.center_m, "not on the rooms' shared wall")
            if door.width_m <= 0:
                raise self.fail(f"{where}.width_m", door.width_m, "must be positive")

    def _room_at(self, pose: Pose2D) -> str | None:
        for room in self.spec.rooms:
            if (
                room.min_m[0] < pose.x_m < room.max_m[0]
                and room.min_m[1] < pose.y_m < room.max_m[1]
            ):
                return room.name
        return None

    def _furniture(self, where: str, furniture: Furniture) -> None:
        if furniture.room not in self.rooms:
            raise self.fail(f"{where}.room", furniture.room, "no such room in the scene")
        if self._init("in", furniture.name) != furniture.room:
            raise self.fail(
                f"{where}.room",
                furniture.room,
                f"the problem puts {furniture.name} in {self._init('in', furniture.name)}",
            )
        if not furniture.parts:
            raise self.fail(f"{where}.parts", [], f"{furniture.name} has no geometry")
        for j, part in enumerate(furniture.parts):
            if any(h <= 0 for h in part.half_size_m):
                raise self.fail(f"{where}.parts[{j}].half_size_m", part.half_size_m, "must be > 0")
        region = furniture.region
        if region is None:
            raise self.fail(f"{where}.region", None, f"furniture {furniture.name} has no region")
        if any(lo >= hi for lo, hi in zip(region.min_m, region.max_m, strict=True)):
            raise self.fail(f"{where}.region.min_m", region.min_m, "must lie below max_m")
        tops = [p.center_m[2] + p.half_size_m[2] for p in furniture.parts]
        if not any(abs(top - region.min_m[2]) <= SURFACE_TOLERANCE_M for top in tops):
            raise self.fail(
                f"{where}.region.min_m",
                region.min_m,
                f"its floor (z) must be a top surface of {furniture.name}'s parts "
                f"({', '.join(f'{t:.3f}' for t in tops)})",
            )
        if self._room_at(furniture.dock) != furniture.room:
            raise self.fail(
                f"{where}.dock",
                (furniture.dock.x_m, furniture.dock.y_m),
                f"not inside {furniture.name}'s room {furniture.room}",
            )

    def _object(self, where: str, obj: SceneObject, markers: dict[int, str]) -> None:
        marker_id = obj.marker.id
        if marker_id in markers:
            raise self.fail(
                f"{where}.marker.id", marker_id, f"marker id already used by {markers[marker_id]}"
            )
        markers[marker_id] = obj.name
        if not 0 <= marker_id < APRILTAG_36H11_IDS:
            raise self.fail(
                f"{where}.marker.id", marker_id, f"36h11 ids are 0..{APRILTAG_36H11_IDS - 1}"
            )
        if obj.marker.size_m <= 0:
            raise self.fail(f"{where}.marker.size_m", obj.marker.size_m, "must be positive")
        if obj.mass_kg <= 0:
            raise self.fail(f"{where}.mass_kg", obj.mass_kg, "must be positive")
        match obj.shape:
            case Box(half_size_m=half) if any(h <= 0 for h in half):
                raise self.fail(f"{where}.shape.half_size_m", half, "must be > 0")
            case Cylinder(radius_m=r, height_m=h) if r <= 0 or h <= 0:
                raise self.fail(f"{where}.shape", (r, h), "radius and height must be > 0")
        if obj.on not in self.furniture:
            raise self.fail(f"{where}.on", obj.on, "no such furniture in the scene")
        believed = self._init("position", obj.name)
        if believed != obj.on:
            raise self.fail(f"{where}.on", obj.on, f"the problem puts {obj.name} on {believed}")
        region = self.furniture[obj.on].region
        assert region is not None
        if not all(
            lo <= p <= hi
            for p, lo, hi in zip(obj.at_m, region.min_m[:2], region.max_m[:2], strict=True)
        ):
            raise self.fail(f"{where}.at_m", obj.at_m, f"outside {obj.on}'s region")

    def _camera(self, where: str, camera: Camera) -> None:
        if camera.position_m == camera.look_at_m:
            raise self.fail(f"{where}.look_at_m", camera.look_at_m, "equals position_m")
        if camera.width_px <= 0 or camera.height_px <= 0:
            raise self.fail(f"{where}.width_px", (camera.width_px, camera.height_px), "must be > 0")
        if not (0 <= camera.cx_px <= camera.width_px and 0 <= camera.cy_px <= camera.height_px):
            raise self.fail(f"{where}.cx_px", (camera.cx_px, camera.cy_px), "outside the image")
        if camera.fx_px <= 0 or camera.fy_px <= 0:
            raise self.fail(f"{where}.fx_px", (camera.fx_px, camera.fy_px), "must be > 0")
        if not 0 < camera.near_m < camera.far_m:
            raise self.fail(f"{where}.near_m", (camera.near_m, camera.far_m), "need 0 < near < far")
        if camera.rate_hz <= 0:
            raise self.fail(f"{where}.rate_hz", camera.rate_hz, "must be positive")


def shared_wall(a: Room, b: Room) -> tuple[int, float] | None:
    """(axis, coordinate) of the wall rooms `a` and `b` share, if they touch: a's upper
    bound on that axis is b's lower bound (or the other way round) and they overlap
    along the other axis."""
    for axis in (0, 1):
        other = 1 - axis
        overlap = min(a.max_m[other], b.max_m[other]) - max(a.min_m[other], b.min_m[other])
        if overlap <= 0:
            continue
        if a.max_m[axis] == b.min_m[axis]:
            return axis, a.max_m[axis]
        if a.min_m[axis] == b.max_m[axis]:
            return axis, a.min_m[axis]
    return None
