"""A planar laser scanner in the protocol's world: ranges from the robot's centre to the obstacles.

What a ``sensor_msgs/LaserScan`` in ``base_link`` would measure: one beam per angle, the distance
(metres) from the robot's centre to the first obstacle surface the beam meets (obstacles are disks
of :data:`~ebn_core.worlds.protocol.OBSTACLE_RADIUS_MM`), ``inf`` where it meets none within
``range_max`` (REP 117). The ball is too low for the scanner and is not seen. Plain ``math``: 360
beams among ten obstacles take about a millisecond.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

from ebn_core.worlds.protocol import OBSTACLE_RADIUS_MM

DEFAULT_BEAMS: Final = 360
DEFAULT_RANGE_MAX_M: Final = 5.0
RANGE_MIN_M: Final = 0.05


@dataclass(frozen=True)
class ScanLayout:
    """The scanner's beams: ``beams`` angles from ``angle_min`` in steps of ``angle_increment`` (rad)."""

    beams: int = DEFAULT_BEAMS
    angle_min: float = -math.pi
    range_max: float = DEFAULT_RANGE_MAX_M

    @property
    def angle_increment(self) -> float:
        """The angle between two beams (a full turn over ``beams``)."""
        return 2.0 * math.pi / self.beams

    @property
    def angle_max(self) -> float:
        """The last beam's angle."""
        return self.angle_min + (self.beams - 1) * self.angle_increment


def scan_ranges(
    obstacles: Sequence[tuple[float, float]],
    layout: ScanLayout = ScanLayout(),
    radius_m: float = OBSTACLE_RADIUS_MM / 1000.0,
) -> list[float]:
    """The range of each beam (metres, ``inf``: no return) to the obstacle disks centred at
    ``obstacles`` (base_link, metres)."""
    ranges = []
    squared_radius = radius_m * radius_m
    circles = [(x, y, x * x + y * y - squared_radius) for x, y in obstacles]
    for beam in range(layout.beams):
        angle = layout.angle_min + beam * layout.angle_increment
        dx, dy = math.cos(angle), math.sin(angle)
        nearest = math.inf
        for x, y, offset in circles:
            along = dx * x + dy * y
            discriminant = along * along - offset
            if discriminant < 0.0:
                continue
            distance = along - math.sqrt(discriminant)
            if distance < 0.0:
                distance = 0.0 if offset <= 0.0 else math.inf  # inside a disk: touching
            nearest = min(nearest, distance)
        ranges.append(nearest if RANGE_MIN_M <= nearest <= layout.range_max else math.inf)
    return ranges
