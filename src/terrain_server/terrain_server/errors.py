"""Errors raised for bad input. Each message names the parameter, file or field at fault."""


class TerrainInputError(ValueError):
    """Bad terrain, threat or query input; the message says what is wrong and where."""
