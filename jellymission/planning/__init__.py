"""Planning on the maze: A*, the pilot point and frontier exploration, orchestrated by the Navigator; the kinematic preview and its trips.

The names below load their modules on first use, so that reading the settings (planning.settings, for the
mission schema) does not load networkx and scipy.ndimage. The functions astar and pilot,
which share their modules' names, are imported from those modules (a loaded submodule is an attribute of
its package and would stand in for them)."""

from ..lazy import lazy_names

_WHERE = {"CostConfig": ".settings", "FrontierConfig": ".settings", "MazeConfig": ".settings",
          "NavigationConfig": ".settings", "TeamConfig": ".settings", "Team": ".team", "penalty": ".astar", "Maze": ".maze", "Decision": ".navigator",
          "Navigator": ".navigator", "line_of_sight": ".pilot"}
__all__ = sorted(_WHERE)

__getattr__ = lazy_names(__name__, _WHERE)
