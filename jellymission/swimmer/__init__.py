"""The swimmer: the bell, its four actions, its two force sensors, the bell in the fluid, and the
agent's state and reward computed from its raw records.

The names below load their modules on first use, so that importing a light part (swimmer.reward's
settings, say) does not load the solver."""

from importlib import import_module

_WHERE = {"FORCES": ".actions", "MIRROR": ".actions", "Action": ".actions", "regulate": ".actions",
          "Bell": ".bell", "BellParameters": ".bell", "ROW_FIELDS": ".swimmer", "FlowParameters": ".swimmer",
          "Record": ".swimmer", "Swimmer": ".swimmer"}
__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name in _WHERE:
        value = globals()[name] = getattr(import_module(_WHERE[name], __name__), name)
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
