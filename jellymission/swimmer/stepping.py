"""How the swimmer's fluid steps: named presets of (coupling, dt) per grid resolution.

`reference` is what validation and the wall study use: explicit coupling where the authors'
bending stiffness allows it (dt = 1e-3 on d0/16; the explicit limit goes as h^2.5, so d0/32
needs 5e-4 and d0/64 5e-5) and implicit coupling beyond, at steps whose distance swum agrees
with explicit to 0.2% (docs/swimmer.md, the muscle model, time step). `fast` is what campaigns,
evaluations and missions use. On d0/16 it is the one-solve implicit coupling ("predicted":
one FFT solve a step, the markers' velocity without their own force predicted) at dt = 5e-3:
open water within 0.2%, wall deflections and torques within 6.3% of `reference`, the same
checks as the two-solve implicit coupling it replaced, for 0.6 of its step (docs/solver.md,
"Stepping presets"). No step above 2e-3 keeps every wall check within its tolerance: 1e-2,
four times cheaper than explicit, turns 30% less beside a wall at 1.5 d0 and reads the wall
torque at 3 d0 15% low. d0/8 is for fast tests only and keeps 1e-2; on d0/32 and d0/64 no
faster step was validated, so `fast` is `reference` there.
"""

from __future__ import annotations

from ..errors import ConfigError

PRESETS: dict[str, dict[int, tuple[str, float]]] = {
    "reference": {8: ("explicit", 1e-3), 16: ("explicit", 1e-3), 32: ("implicit", 4e-3), 64: ("implicit", 1e-3)},
    "fast": {8: ("predicted", 1e-2), 16: ("predicted", 5e-3), 32: ("implicit", 4e-3), 64: ("implicit", 1e-3)},
}
RESOLUTIONS = tuple(PRESETS["reference"])


def preset(name: str, resolution: int) -> tuple[str, float]:
    """(coupling, dt) of the named preset on the grid with `resolution` cells per d0."""
    if name not in PRESETS:
        raise ConfigError(f"stepping: must be one of {', '.join(PRESETS)}, got {name!r}")
    return PRESETS[name][resolution]
