"""Batch rows (list of dicts) into columns of numpy arrays, pandas-free."""
import numpy as np

_SKIP = ("parameters", "failure", "held", "trajectory", "herder_distance")


def columns(rows, sweep_keys=()):
    """One numpy array per scalar field of the rows, plus one per swept key: numbers as float64 (NaN where a
    row lacks the field), integer fields (trial, seed, steps) as int64, strings as str arrays."""
    keys = []
    for row in rows:
        keys.extend(k for k in row if k not in _SKIP and k not in keys)
    cols = {}
    for key in sweep_keys:
        cols[key] = _array([row["parameters"].get(key) for row in rows])
    for key in keys:
        cols[key] = _array([row.get(key) for row in rows])
    return cols


def _array(values):
    present = [v for v in values if v is not None]
    if not present:
        return np.full(len(values), np.nan)
    if present and all(isinstance(v, bool) for v in present) and len(present) == len(values):
        return np.array(values, dtype=bool)
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present) and len(present) == len(values):
        return np.array(values, dtype=np.int64)
    if present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return np.array([np.nan if v is None else float(v) for v in values], dtype=np.float64)
    return np.array(["" if v is None else str(v) for v in values], dtype=str)
