"""The base every case model shares: strict fields and finite, bounded coordinates."""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

# Every number in a case is finite (Strict refuses NaN and infinities) and within a bound the
# physics allows, so that no arithmetic on a case can overflow (a kilometre-scale scene at
# most; any coordinate, velocity or acceleration beyond this is a mistake).
MAX_COORD = 1e6
Coord = Annotated[float, Field(ge=-MAX_COORD, le=MAX_COORD)]
Vec3 = Annotated[
    tuple[Coord, Coord, Coord],
    Field(description="A point or vector [x, y, z] in metres (2D cases lie in the x-z plane)."),
]


class Strict(BaseModel):
    """Base: unknown fields are errors, assignments are validated."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)
