"""The project's exception types.

`SceneError` is raised when a scene (or a solver option) is invalid; `SolveError` when a
linear solve does not reach its residual tolerance. Both carry the offending values in their
message; the CLI prints the message and exits non-zero without a traceback.
"""


class SceneError(ValueError):
    """Invalid scene or solver input (the message names the offending values)."""


class SolveError(RuntimeError):
    """A linear solve failed or its relative residual is above the tolerance."""
