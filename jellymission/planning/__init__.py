"""Planning on the maze: A*, the pilot point and frontier exploration, orchestrated by the Navigator; the kinematic preview and its trips."""

from .astar import CostConfig, astar, penalty
from .frontier import FrontierConfig
from .maze import Maze, MazeConfig
from .navigator import Decision, NavigationConfig, Navigator
from .pilot import line_of_sight, pilot

__all__ = [
    "CostConfig", "Decision", "FrontierConfig", "Maze", "MazeConfig", "NavigationConfig", "Navigator",
    "astar", "line_of_sight", "penalty", "pilot",
]
