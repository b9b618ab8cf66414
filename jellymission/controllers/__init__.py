"""What steers the bell: the Controller protocol, the loader by name, and each controller.

- `heading`: the transparent rule, turning on the predicted heading error theta - n Omega;
- `mpc`: the rule improved by rollouts through the learned period map, along the planner's path;
- learned SAC policies (force15, baseline12) and their ensembles.
"""

from .base import Controller
from .heading import HeadingController
from .load import NAMES, SHIPPED, SHIPPED_DIR, load
from .mpc import MPCController, Search
from .policy import EnsembleController, PolicyController

__all__ = ["NAMES", "SHIPPED", "SHIPPED_DIR", "Controller", "EnsembleController", "HeadingController", "MPCController",
           "PolicyController", "Search", "load"]
