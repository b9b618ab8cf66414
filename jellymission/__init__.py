"""jellymission: a jellyfish-like swimmer in immersed-boundary flow, its force sensors and its planner."""

__version__ = "0.1.0"
