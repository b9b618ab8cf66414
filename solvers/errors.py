"""The ways a solver run can fail: bad input at the door, a solution that blew up, or a body that left the box."""


class SolverInputError(ValueError):
    """A parameter or geometry the solver cannot accept; the message names the field."""


class BlowUpError(RuntimeError):
    """The solution became non-finite or violated CFL; the message names the step and time."""

    def __init__(self, message: str, step: int, time: float) -> None:
        super().__init__(message)
        self.step = step
        self.time = time

    def __reduce__(self):  # so that it crosses a process pool or a Dask cluster intact
        return type(self), (self.args[0], self.step, self.time)


class LeftBoxError(BlowUpError):
    """A body's markers would leave the periodic box: not a numerical failure, but where the run must stop."""
