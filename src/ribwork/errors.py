"""Errors a user can act on."""


class RibworkInputError(ValueError):
    """Bad input: the message names the file, the field and the fix."""


class MeshLimitError(RibworkInputError):
    """A part's mesh misses a quality or fidelity limit (the message names the part and the limit):
    a denser mesh may meet it, where a bad surface would stay bad."""


class SimulationError(RuntimeError):
    """A simulation went wrong: the message names the element, the step and the likely cause."""
