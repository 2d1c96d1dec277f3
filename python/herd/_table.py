"""Batch rows (list of dicts) into columns of numpy arrays, pandas-free."""
import numpy as np

_SKIP = ("parameters", "failure", "held", "trajectory", "herder_distance")


def flatten(row, skip=_SKIP):
    """A row's fields with nested objects spelt as dotted keys ({"collisions": {"herders": 0}} ->
    {"collisions.herders": 0}); lists and the `skip` fields are left out."""
    out = {}

    def walk(prefix, d):
        for k, v in d.items():
            key = f"{prefix}.{k}" if prefix else k
            if not prefix and k in skip:
                continue
            if isinstance(v, dict):
                walk(key, v)
            elif not isinstance(v, list):
                out[key] = v

    walk("", row)
    return out


def columns(rows, sweep_keys=()):
    """One numpy array per scalar field of the rows (nested objects as dotted keys, e.g. collisions.herders),
    plus one per swept key: numbers as float64 (NaN where a row lacks the field), integer fields (trial, seed,
    steps) as int64, booleans as bool, strings as str arrays."""
    flat = [flatten(row) for row in rows]
    keys = []
    seen = set()
    for row in flat:
        for k in row:
            if k not in seen:
                seen.add(k)
                keys.append(k)
    cols = {}
    for key in sweep_keys:
        cols[key] = _array([row["parameters"].get(key) for row in rows])
    for key in keys:
        if key not in cols:
            cols[key] = _array([row.get(key) for row in flat])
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
