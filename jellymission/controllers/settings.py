"""The settings of the controllers that are made, not written: the period map's fit (MapConfig) and mpc's
search on it (Search). Each default is what the shipped mpc uses. No torch here: the command line builds
its flags from these models without loading it."""

from __future__ import annotations

from pydantic import Field, model_validator

from ..config import Settings
from ..scales import D0

# the heading rule's turning threshold and lookahead, chosen once on the four tuning layouts of
# tools/tune_heading.py at a1102b0 (seeds 10000-10003; docs/heading-tuning/runs.jsonl has the runs)
THRESHOLD_DEG = 10.0
LOOKAHEAD = 16
WALL_INPUTS = 3  # with map.walls: the nearest boundary point's distance and bearing in the bell's frame


class MapConfig(Settings):
    """The period map's fit (learning/fit_map.py): an ensemble of MLPs of one period's turn and travel."""

    history: int = Field(3, description="periods of motion and strokes the map reads: the turn's memory is a few periods", ge=1)
    members: int = Field(5, description="ensemble size (the map predicts the members' mean)", ge=1)
    hidden: int = Field(64, description="width of each member's two hidden layers", ge=1)
    steps: int = Field(4000, description="gradient steps per member", ge=1)
    batch: int = Field(256, description="training windows per gradient step", ge=1)
    lr: float = Field(1e-3, description="AdamW learning rate", gt=0)
    weight_decay: float = Field(1e-4, description="AdamW weight decay", ge=0)
    unroll: int = Field(6, description="periods each training window is rolled out through on the map's own "
                        "predictions (1: a one-step fit)", ge=1)
    holdout: float = Field(0.2, description="share of episodes held out to measure the fit (then refitted on all)",
                           gt=0, lt=1)
    seed: int = Field(0, description="seed of the fit", ge=0)
    walls: bool = Field(False, description="read the nearest boundary point, in the bell's frame, at each period's "
                        "start")
    sectors: int = Field(0, description="with walls, read as well the nearest boundary distance in each of this many "
                         "equal sectors round the bell's axis, where the nearest point alone cannot tell a corner or a "
                         "corridor from a straight wall; 0: the nearest point only", ge=0, le=32)

    @model_validator(mode="after")
    def _sectors_need_walls(self):
        if self.sectors and not self.walls:
            raise ValueError("sectors: the sectors are wall inputs; set walls too")
        return self

    @property
    def wall_inputs(self) -> int:
        return WALL_INPUTS + self.sectors if self.walls else 0


class Search(Settings):
    """mpc's search: plans rolled out through the period map along the planner's path, priced."""

    horizon: int = Field(24, description="periods rolled out: long enough to turn round (a U-turn takes some 24 T)", ge=1, le=40)
    free: int = Field(2, description="periods whose strokes are searched exhaustively (4^free plans); the rule "
                      "after", ge=0, le=5)
    corridor: float = Field(1.0, description="price of a unit of distance from the path, in units of progress "
                            "along it", ge=0)
    # the map cannot see obstacles, and contact is the bell within two cells, its centre some 0.6 d0 from the
    # surface. The berth must not exceed the path's own clearance (mostly 1.41 d0 from the nearest blocked
    # cell, at times 1.12), or following the path is priced and waiting looks cheaper for ever.
    berth: float = Field(1.0 * D0, description="a period end closer than this to a seen obstacle is priced, domain "
                         "units", ge=0)
    berth_to_boundary: bool = Field(False, description="measure the berth to the nearest seen boundary marker "
                                    "(the navigator's room) instead of the centre of the nearest blocked maze cell, "
                                    "which is off the wall by up to half a d0 either way")
    shy: float = Field(10.0, description="price of a unit of shortfall from the berth", ge=0)
    pilot_radius: float = Field(4 * D0, description="the tails' rule steers to the path point this far ahead, domain "
                                "units", gt=0)
    reach: float = Field(D0, description="within this distance of the path's end a plan has arrived, domain units",
                         gt=0)
    margin: float = Field(0.0, description="a plan must beat the rule's own by more than this to be taken", ge=0)
    rest: float = Field(1e-3 * D0, description="a bell that travelled less than this over the last period may not "
                        "begin a plan with a drift, domain units: near rest a drift leaves the state as it was, so a "
                        "plan that drifts first is priced as it was a period before", ge=0)
    threshold_deg: float = Field(THRESHOLD_DEG, description="the rule's turning threshold in the plans' tails, "
                                 "degrees", ge=0, lt=180)
    lookahead: float = Field(LOOKAHEAD, description="the rule's lookahead in the plans' tails, decisions", ge=0)

    retired = {"aim": "pilot"}

    @model_validator(mode="after")
    def _free_within_horizon(self):
        if self.free > self.horizon:
            raise ValueError(f"free: must not exceed horizon ({self.horizon}), got {self.free}")
        return self
