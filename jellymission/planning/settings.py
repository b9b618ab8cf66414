"""The planner's settings: the maze, A*'s costs, frontier exploration and the navigator's own, as typed
models. Light to import (pydantic only): the mission schema reads them without loading the planner's
graph and image libraries (networkx, scipy.ndimage)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from ..geometry.sensing import SensingConfig
from ..scales import D0


class MazeConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    cell: float = Field(D0 / 2, gt=0, description="maze cell side, domain units (the paper's d0/2)")


class CostConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    penalty_weight: float = Field(
        6.0, ge=0, description="A* cost of entering a cell next to a blocked one, in cell steps"
    )
    penalty_radius: float = Field(
        2 * D0, gt=0, description="clearance beyond which a cell costs no penalty, domain units (the wall-effect range, 2 d0)"
    )
    sight_clearance: float = Field(
        D0, ge=0, description="the line to the pilot keeps to cells at least this far from blocked ones, domain units"
    )
    route_clearance: float = Field(
        0.15, ge=0, description="the route pulled taut for path-following controllers keeps its legs to cells "
        "at least this far from blocked ones, domain units (1.5 d0)"
    )
    switch_margin: float = Field(
        0.3, ge=0, description="a new path replaces the one being followed only when it is this fraction cheaper"
    )


class FrontierConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    gain_weight: float = Field(
        0.25, ge=0,
        description="cell steps of path one frontier cell of gain is worth; small values finish the "
        "nearest open end first, as the paper's swimmer does",
    )
    arrive_radius: float = Field(D0, gt=0, description="a goal this close that stays a frontier is blacklisted")
    blacklist_radius: float = Field(D0, ge=0, description="frontier cells this close to a blacklisted one are dropped")
    observe_margin: float = Field(
        D0, ge=0,
        description="free cells count as observed only within R minus this, so that a cell is not "
        "observed before the wall points beside it are within R",
    )
    goal_clearance: float = Field(
        2 * D0, ge=0,
        description="a cluster's goal is its cheapest cell among those farthest from a blocked cell, "
        "distances capped at this: in a corridor the centreline, not the side nearest the swimmer, so that "
        "a path-following swimmer is not drawn from wall to wall as the goal hops (the fork cave); domain units",
    )
    lead: float = Field(
        8 * D0, ge=0,
        description="the route given to path-following controllers runs on this far past the frontier goal, "
        "straight along its last leg: a frontier recedes as it is approached and is no place to arrive at; "
        "domain units",
    )
    turn_cost: float = Field(
        12.0, ge=0,
        description="cell steps a new frontier goal costs more when the way to it starts behind the bell (its "
        "motion over the last period), in proportion to the turn: a U-turn takes the bell some 14-24 T, so "
        "that a bell finishes the branch it is heading into before it turns to another; 0: turns are free",
    )
    patience: int = Field(
        240, gt=0, description="decisions (T/4 each; 240 are 60 periods) a frontier goal may be chased without "
        "getting closer before it is set aside, with the frontier within 1 d0 of it, for the other frontiers; what "
        "was set aside is chased again once no other frontier is left. Longer than the fluid bell's U-turn (some "
        "24 T)"
    )


class NavigationConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    sensing: SensingConfig = SensingConfig()
    maze: MazeConfig = MazeConfig()
    cost: CostConfig = CostConfig()
    frontier: FrontierConfig = FrontierConfig()
    goal_tolerance: float = Field(
        D0, gt=0, description="the target (or home) counts as reached within this distance of the mass centre, "
        "domain units")
    pilot_radius: float = Field(
        0.0, ge=0, description="the pilot's distance R along the path, domain units; 0: the sensing radius "
        "or 4 d0, whichever is longer. Within the sensing radius the line to the pilot is one the sensor has "
        "checked; with shorter sight (0.5 d0, say) a pilot that near is the swimmer's own cell, and it stops")
    edge_clearance: float = Field(
        D0, ge=0, description="maze cells whose centre lies within this distance of the domain's edge (the fluid "
        "box's, where the two coincide) cost 30 cell steps more, so that paths and pilots keep inside "
        "the box; domain units, 0: off")

    @classmethod
    def from_keys(cls, planner: dict, sensing: dict) -> NavigationConfig:
        """The configuration from a mission's flat `planner:` keys (PLANNER_KEYS) and its `sensing:` keys."""
        def pick(model):
            return model(**{k: v for k, v in planner.items() if PLANNER_KEYS.get(k) is model})
        return cls(sensing=SensingConfig(**sensing), maze=pick(MazeConfig), cost=pick(CostConfig),
                   frontier=pick(FrontierConfig), **{k: v for k, v in planner.items() if PLANNER_KEYS.get(k) is cls})


class TeamConfig(BaseModel):
    """How the bells of a team share what they see and split the frontiers among themselves."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    communication_range: float | None = Field(
        None, gt=0, description="bells pool their maps and their frontier claims with the bells within this "
        "distance of their mass centre, and with those bells' own partners in turn; domain units; "
        "none: every bell with every other, wherever they are")
    discount_radius: float | None = Field(
        None, ge=0, description="a frontier's gain is discounted for a bell by the nearness of the goals other "
        "bells hold, linearly from all of it at a claimed goal to none at this distance, so that bells spread "
        "out; domain units; none: the sensing radius")
    follow_distance: float | None = Field(
        2.5 * D0, ge=0, description="a bell whose every reachable frontier another bell holds swims after the nearest "
        "exploring bell and keeps within this distance of it (centre to centre), so that it is at hand when a "
        "frontier opens (a fork); domain units; 0 or none: it waits at home")
    finish: Literal["all", "any"] = Field(
        "all", description="the mission ends when every bell is home (all) or when the first bell is (any)")


# the planner settings a mission file may set, each declared once in the model that owns it
PLANNER_KEYS = {"cell": MazeConfig, "penalty_weight": CostConfig, "penalty_radius": CostConfig,
                "sight_clearance": CostConfig, "route_clearance": CostConfig, "gain_weight": FrontierConfig, "patience": FrontierConfig, "turn_cost": FrontierConfig,
                "goal_clearance": FrontierConfig, "lead": FrontierConfig,
                "goal_tolerance": NavigationConfig, "edge_clearance": NavigationConfig,
                "pilot_radius": NavigationConfig}
SENSING_KEYS = {"radius": SensingConfig, "marker_spacing": SensingConfig, "touch": SensingConfig}
TEAM_KEYS = {key: TeamConfig for key in TeamConfig.model_fields}
