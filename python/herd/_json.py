"""JSON of Python values for the bindings: numpy scalars and arrays as numbers and lists, and the dotted key of
a value JSON cannot hold (NaN, inf) so that the error can name it."""
import json
import math

import numpy as np


def _default(o):
    if isinstance(o, np.bool_):
        return bool(o)
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.floating):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"Object of type {type(o).__name__} is not JSON serializable")


def dumps(obj):
    """JSON text of `obj` (numpy scalars and arrays accepted); ValueError for NaN and inf."""
    return json.dumps(obj, allow_nan=False, default=_default)


def nonfinite(obj, prefix=""):
    """(dotted key, value) of the first NaN or inf in `obj` (list items as KEY[i]), or None."""
    stack = [(prefix, obj)]
    while stack:
        key, v = stack.pop()
        if isinstance(v, np.ndarray):
            v = v.tolist()
        if isinstance(v, (float, np.floating)):
            if not math.isfinite(float(v)):
                return key, float(v)
        elif isinstance(v, dict):
            stack.extend(reversed([(f"{key}.{k}" if key else str(k), x) for k, x in v.items()]))
        elif isinstance(v, (list, tuple)):
            stack.extend(reversed([(f"{key}[{i}]", x) for i, x in enumerate(v)]))
    return None
