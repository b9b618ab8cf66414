"""The one exception for bad input: a one-line message naming the file or field and the problem."""

import difflib


class GeometryError(ValueError):
    """Bad geometry or position given by the user; the CLI maps it to exit code 2."""

    def __init__(self, source: str, problem: str):
        self.source = source
        self.problem = " ".join(problem.split())
        super().__init__(f"{source}: {self.problem}")

    def __reduce__(self):  # so that it crosses a process pool or a Dask cluster intact
        return type(self), (self.source, self.problem)


class ConfigError(ValueError):
    """A bad option or configuration value; the message names the field. The CLI maps it to exit code 2."""


class MissionError(ConfigError):
    """A mission that cannot run as given: one line per problem, each naming the field or the file."""

    def __init__(self, lines: list[str]):
        self.lines = [" ".join(line.split()) for line in lines]
        super().__init__("\n".join(self.lines))


def did_you_mean(word: object, choices, cutoff: float = 0.6) -> str:
    """'; did you mean 'x'?' when `word` is close to one of `choices`, else ''."""
    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=cutoff)
    return f"; did you mean '{close[0]}'?" if close else ""
