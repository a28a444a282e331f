"""What perception knows from the scene file: each marker's object, edge and mount, each
object's resting height, and the surfaces objects rest on (the furniture regions' floors).

It is the scene's model of the world's fixed parts, never its state: where an object is
comes from the images alone.
"""

from __future__ import annotations

from dataclasses import dataclass

from services.perception.transforms import Matrix, object_from_marker
from services.world.scene import Box, Cylinder, Scene, SceneObject


@dataclass(frozen=True)
class MarkedObject:
    name: str
    marker_id: int
    size_m: float  # edge of the tag's black square
    object_from_marker: Matrix
    rest_height_m: float  # the object's origin above the surface it stands on
    half_width_m: float  # widest horizontal half extent


@dataclass(frozen=True)
class Surface:
    """A horizontal surface objects rest on: the floor of a furniture's region."""

    base: str
    z_m: float
    min_xy: tuple[float, float]
    max_xy: tuple[float, float]

    def holds(self, x_m: float, y_m: float, grow_m: float) -> bool:
        return (
            self.min_xy[0] - grow_m <= x_m <= self.max_xy[0] + grow_m
            and self.min_xy[1] - grow_m <= y_m <= self.max_xy[1] + grow_m
        )


@dataclass(frozen=True)
class Catalogue:
    markers: dict[int, MarkedObject]
    surfaces: tuple[Surface, ...]

    @classmethod
    def of(cls, scene: Scene) -> Catalogue:
        return cls(
            markers={o.marker.id: _marked(o) for o in scene.spec.objects},
            surfaces=tuple(
                Surface(
                    base=f.name,
                    z_m=region.min_m[2],
                    min_xy=(region.min_m[0], region.min_m[1]),
                    max_xy=(region.max_m[0], region.max_m[1]),
                )
                for f in scene.spec.furniture
                if (region := f.region) is not None
            ),
        )


def _marked(obj: SceneObject) -> MarkedObject:
    match obj.shape:
        case Cylinder(radius_m=r, height_m=h):
            rest, half_width = h / 2, r
        case Box(half_size_m=(hx, hy, hz)):
            rest, half_width = hz, (hx * hx + hy * hy) ** 0.5
    return MarkedObject(
        name=obj.name,
        marker_id=obj.marker.id,
        size_m=obj.marker.size_m,
        object_from_marker=object_from_marker(obj.marker.mount),
        rest_height_m=rest,
        half_width_m=half_width,
    )
