"""The constants of the agent's reward (swimmer.state.rewards). No solver here: the command line builds its
flags from this model without loading one."""

from __future__ import annotations

from pydantic import Field

from ..config import Settings


class RewardConstants(Settings):
    """r = -w min(theta^2, theta_cap) + clip(A v, 0, progress_cap) - B d (authors' code: A = 100, B = 1, w = 1).

    The heading weight w is ours: time to a target is the progress term's business, and the heading
    term, which is not a potential difference, can make a policy turn at the cost of progress."""

    a: float = Field(100.0, description="weight A of the progress term", ge=0)
    b: float = Field(1.0, description="weight B of the distance term", ge=0)
    heading: float = Field(1.0, description="weight w of the heading term -w min(theta^2, theta_cap)", ge=0)
    theta_cap: float = Field(3.0, description="cap of theta^2 in the heading term", gt=0)
    progress_cap: float = Field(3.0, description="cap of A v in the progress term", gt=0)
    done_distance: float = Field(0.1, description="arrival radius, domain units (a mission's 1 d0)", gt=0)
