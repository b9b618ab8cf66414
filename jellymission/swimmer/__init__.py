"""The swimmer: the bell, its four actions, its two force sensors, the bell in the fluid, and the
agent's state and reward computed from its raw records."""

from .actions import FORCES, MIRROR, Action, regulate
from .bell import Bell, BellParameters
from .swimmer import ROW_FIELDS, FlowParameters, Record, Swimmer

__all__ = ["FORCES", "MIRROR", "ROW_FIELDS", "Action", "Bell", "BellParameters", "FlowParameters", "Record", "Swimmer",
           "regulate"]
