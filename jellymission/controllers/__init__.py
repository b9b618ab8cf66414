"""What steers the bell: the Controller protocol, the loader by name, and each controller.

- `heading`: the transparent rule, turning on the predicted heading error theta - n Omega;
- `mpc`: the rule improved by rollouts through the learned period map, along the planner's path;
- learned SAC policies (force15, baseline12) and their ensembles.

The names below load their modules on first use, so that importing a light part (controllers.settings,
say) does not load torch."""

from ..lazy import lazy_names

_WHERE = {"Controller": ".base", "HeadingController": ".heading", "NAMES": ".loader", "SHIPPED": ".loader",
          "SHIPPED_DIR": ".loader", "load": ".loader", "shipped_fits": ".loader", "MPCController": ".mpc",
          "Search": ".settings", "EnsembleController": ".policy", "PolicyController": ".policy"}
__all__ = sorted(_WHERE)

__getattr__ = lazy_names(__name__, _WHERE)
