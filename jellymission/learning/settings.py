"""The settings of learning: how episodes become transitions, offline SAC, the route policy's training in the
period map's world (distilling, Dyna, its rewards) and fine-tuning in the fluid. Each default is what the
shipped recipes use; the paper's values are missions/recipes/paper.yaml. No torch here: the command line
builds its flags from these models without loading it."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from .. import seeds
from ..config import Settings
from ..scales import D0


class Augmentation(Settings):
    """How raw episodes become transitions."""

    relabels: int = Field(20, description="targets drawn per episode", ge=1)
    half_width: float = Field(1.0, description="targets lie within a square of this half width about a path point, "
                              "domain units", gt=0)
    mirror: bool = Field(True, description="each (episode, target) also mirrored left-right")
    rotate: bool = Field(True, description="each (episode, target) turned by a random angle")
    pilot_radius: float | None = Field(4 * D0, description="the state sees targets through a pilot at most this far "
                                       "away, domain units (as missions show them); none: the target itself", gt=0)
    prior: Literal["heading"] | None = Field("heading", description="'heading': learn on top of the heading rule (KL "
                                             "to it instead of entropy); none: plain SAC")
    seed: int = Field(0, description="seed of the relabelled targets and rotations", ge=0)

    retired = {"to_choice": False}


class SACConfig(Settings):
    """Offline discrete SAC (learning/sac.py) of a policy trained on campaign datasets."""

    hidden: int = Field(128, description="width of the two hidden layers (128-LayerNorm-ReLU x2)", ge=1)
    lr: float = Field(1e-4, description="AdamW learning rate of the policy and the critics", gt=0)
    weight_decay: float = Field(0.01, description="AdamW weight decay", ge=0)
    gamma: float = Field(0.95, description="discount per decision", gt=0, lt=1)
    tau: float = Field(0.002, description="Polyak rate of the target critics", gt=0, le=1)
    batch: int = Field(256, description="transitions per gradient step", ge=1)
    steps: int = Field(50_000, description="gradient steps", ge=1)
    alpha_init: float = Field(0.1, description="initial entropy temperature (without a prior)", gt=0)
    alpha_lr: float = Field(1e-4, description="learning rate of the temperature (without a prior)", gt=0)
    # near 1 (log|A|) alpha runs away (a known pitfall): the target asks for a fairly decided policy
    target_entropy_ratio: float = Field(0.3, description="target entropy as a fraction of log 4 (without a prior)",
                                        gt=0, lt=1)
    prior_epsilon: float = Field(0.1, description="with a prior: the probability pi0 leaves to the rule's other "
                                 "actions", gt=0, lt=1)
    prior_alpha: float = Field(0.03, description="with a prior: the fixed weight of KL(pi || pi0)", gt=0)
    seed: int = Field(0, description="seed of the networks' initialisation and the batches", ge=0)
    threads: int = Field(1, description="torch threads", ge=1)
    log_every: int = Field(250, description="gradient steps between points of the training curves", ge=1)

    retired = {"cql": 0.0, "dueling": False, "symmetric": False}


class RouteSAC(SACConfig):
    """SAC of a route policy in the period map's world: gamma per period (some 30 periods ahead), a faster
    rate, and a heavier prior, which keeps the policy on the rule while the first critics are still noise."""

    gamma: float = Field(0.97, description="discount per period", gt=0, lt=1)
    lr: float = Field(3e-4, description="AdamW learning rate of the policy and the critics", gt=0)
    prior_alpha: float = Field(0.5, description="with a prior: the fixed weight of KL(pi || pi0)", gt=0)


class DistilConfig(Settings):
    """The prior a route policy learns on top of, and how mpc is distilled into a network for it."""

    teacher: Literal["rule", "mpc"] = Field("rule", description="'rule': the heading rule on the route, no "
                                            "distilling; 'mpc': the recipe map's mpc, distilled by the rounds below")
    rounds: int = Field(8, description="rounds of swimming, labelling and fitting", ge=1)
    courses: int = Field(9, description="courses drawn each round (the teacher labels a course's bells in one batch, "
                         "and batches of a few bells cost as much as batches of a hundred)", ge=1)
    bells: int = Field(64, description="bells placed on each of them", ge=1)
    periods: int = Field(40, description="periods each round's bells swim at most", ge=1)
    teacher_share: float = Field(0.5, description="round k's bells swim the teacher's stroke with probability "
                                 "this ** k", ge=0, le=1)
    at_start: float = Field(0.25, description="share of bells placed at a course's start and heading", ge=0, le=1)
    hidden: int = Field(128, description="width of the student's two hidden layers", ge=1)
    epochs: int = Field(20, description="passes over all labels after each round", ge=1)
    batch: int = Field(512, description="labels per gradient step", ge=1)
    lr: float = Field(1e-3, description="Adam's step size", gt=0)
    eval_periods: int = Field(120, description="period limit of the evaluations in the map", ge=1)
    seed: int = Field(0, description="seed of placement, mixing and the network", ge=0)


class DynaConfig(Settings):
    """Model-based SAC: branched rollouts of the period map from real histories (learning/dyna.py)."""

    simulated: int = Field(1_000_000, description="periods swum through the map in all (model transitions)", ge=1)
    bells: int = Field(2048, description="rollouts swum at once", ge=1)
    rollout: int = Field(12, description="map periods of each branched rollout after its real first period", ge=1)
    updates: float = Field(25.0, description="gradient steps per thousand simulated periods", gt=0)
    real_share: float = Field(0.05, description="share of each batch drawn from the real transitions", ge=0, le=1)
    disagreement_price: float = Field(2.0, description="price per unit of the members' spread (in output scatters)",
                                      ge=0)
    at_start: float = Field(0.25, description="share of rollouts that start at a course's start and heading", ge=0,
                            le=1)
    buffer: int = Field(400_000, description="model transitions kept (the newest)", ge=1)
    eval_every: int = Field(10, description="rounds between greedy evaluations of the policy in the map", ge=1)
    eval_periods: int = Field(120, description="period limit of those evaluations", ge=1)
    courses_first: int = Field(seeds.COURSES.start, description="first seed of the training courses (jellymission/"
                               "seeds.py: outside every suite split)", ge=0)
    courses_per_family: int = Field(12, description="training courses drawn from each family", ge=1)
    prior: bool = Field(True, description="learn on top of the heading rule on the route (sac.prior_epsilon, "
                        "prior_alpha)")
    seed: int = Field(0, description="seed of placement, rollouts and the networks", ge=0)


class Rewards(Settings):
    """The per-period reward in the period map's world: progress along the route, less the distance from it,
    the berth's shortfall and the period's time; contact ends the rollout at a price, arrival ends it."""

    progress: float = Field(1.0, description="reward per d0 of route made good", ge=0)
    off: float = Field(0.5, description="price per d0 of distance from the route, each period", ge=0)
    berth: float = Field(D0, description="a centre closer than this to a wall or the box edge is priced, domain units",
                         ge=0)
    shy: float = Field(10.0, description="price per d0 of shortfall from the berth, each period", ge=0)
    time: float = Field(0.2, description="price of each period", ge=0)
    contact: float = Field(0.6 * D0, description="a centre this close to a wall has touched it (its surface some 2 "
                           "cells off), domain units", gt=0)
    contact_price: float = Field(20.0, description="price of touching, which ends the rollout", ge=0)
    reach: float = Field(D0, description="passing within this of the route's end is arrival, domain units", gt=0)


class FinetuneConfig(Settings):
    """Fine-tuning a route policy in the real fluid (learning/finetune.py)."""

    decisions: int = Field(4000, description="real solver decisions (T/4) to collect in all", ge=1)
    episodes: int = Field(2, description="fluid episodes a round (as many as workers keep busy)", ge=1)
    updates: float = Field(2.0, description="gradient steps per real decision collected", ge=0)
    fluid_share: float = Field(0.25, description="share of each batch drawn from the fluid's transitions", ge=0, le=1)
    periods: float = Field(60.0, description="period limit of an episode", gt=0)
    first_seed: int = Field(seeds.FINETUNE.start, description="first seed of the episodes' missions "
                            "(jellymission/seeds.py: outside every suite split)", ge=0)
    seed: int = Field(0, description="seed of the sampled strokes", ge=0)
