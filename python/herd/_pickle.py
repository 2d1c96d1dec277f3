"""Reconstructors named by the compiled classes' __reduce__ (Python functions: pickle stores them by name, which
it cannot do for a compiled function)."""


def scenario(text, file):
    from ._herd import _scenario_from_pickle
    return _scenario_from_pickle(text, file)


def result(text, nonfinite=None):
    from ._herd import _result_from_pickle
    return _result_from_pickle(text, nonfinite)


def world_load(path, unknown):
    from ._herd import World
    return World.load(path, unknown)


def world_grid(cells, resolution, origin, unknown):
    from ._herd import World
    return World.from_grid(cells, resolution, origin, unknown)
