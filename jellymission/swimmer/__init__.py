"""The swimmer: the bell, its four actions, its two force sensors, the bell in the fluid, and the
agent's state and reward computed from its raw records.

The names below load their modules on first use, so that importing a light part (swimmer.reward's
settings, say) does not load the solver."""

from ..lazy import lazy_names

_WHERE = {"FORCES": ".actions", "MIRROR": ".actions", "Action": ".actions", "regulate": ".actions",
          "Bell": ".bell", "BellParameters": ".bell", "FlowParameters": ".flow", "RHO": ".flow", "ROW_FIELDS": ".swimmer",
          "Record": ".swimmer", "Swimmer": ".swimmer"}
__all__ = sorted(_WHERE)

__getattr__ = lazy_names(__name__, _WHERE)
