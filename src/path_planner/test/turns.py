"""The turn limit and the turns of a path of cells, for the planner's tests."""
import math

from path_planner.evaluate import heading, turn_angle

LIMIT = math.radians(45)


def turns(cells):
    """Degrees of each heading change along a path of cells."""
    return [math.degrees(turn_angle(heading(*cells[i - 1], *cells[i]), heading(*cells[i], *cells[i + 1])))
            for i in range(1, len(cells) - 1)]
