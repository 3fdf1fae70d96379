"""Names of the columns of the per-actor float arrays the runtime builds once per frame (issue 19: names,
not numbers): `kernel.actor_table` has the six input columns X … WIDTH (read by the input screen and
`ranges.count_errors`' neighbours), the monitor's prediction table adds the estimated controls ACCEL and
STEER (docs/specification.md §3)."""

from __future__ import annotations

from enum import IntEnum

__all__ = ["INPUT_COLUMNS", "PREDICTION_COLUMNS", "ActorColumn"]


class ActorColumn(IntEnum):
    """Column index of an actor array (an int, so it indexes numpy arrays directly)."""

    X = 0
    Y = 1
    HEADING = 2
    SPEED = 3
    LENGTH = 4
    WIDTH = 5
    ACCEL = 6  # the monitor's prediction table only: the estimated acceleration a (m/s²)
    STEER = 7  # the monitor's prediction table only: the estimated steering angle δ (rad)


INPUT_COLUMNS = 6  # X … WIDTH: `kernel.actor_table`
PREDICTION_COLUMNS = 8  # X … STEER: the monitor's table (ego first, then the actors)
