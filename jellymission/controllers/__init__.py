"""What steers the bell: the Controller protocol, the loader by name, and each controller.

- `heading`: the transparent rule, turning on the predicted heading error theta - n Omega;
- `mpc`: the rule improved by rollouts through the learned period map, along the planner's path;
- learned SAC policies (force15, baseline12) and their ensembles.

The names below load their modules on first use, so that importing a light part (controllers.settings,
say) does not load torch."""

from importlib import import_module

_WHERE = {"Controller": ".base", "HeadingController": ".heading", "NAMES": ".loader", "SHIPPED": ".loader",
          "SHIPPED_DIR": ".loader", "load": ".loader", "MPCController": ".mpc", "Search": ".settings",
          "EnsembleController": ".policy", "PolicyController": ".policy"}
__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name in _WHERE:
        value = globals()[name] = getattr(import_module(_WHERE[name], __name__), name)
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
