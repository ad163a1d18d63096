"""Python values as TOML text, for studies built from dicts and for ``Study.set``.

Top-level keys one per line, nested tables and arrays inline, so that the study the C++ core
reads is exactly the dict (numbers with every digit: ``repr`` of a float round-trips).
"""

import math
import numbers


def value(v):
    """One Python value as a TOML value."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        x = float(v)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t") + '"'
    if isinstance(v, dict):
        return "{" + ", ".join(f"{key(k)} = {value(x)}" for k, x in v.items()) + "}"
    if hasattr(v, "tolist"):  # numpy arrays and scalars
        return value(v.tolist())
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} {v!r} as a TOML value (numbers, strings, booleans, lists and dicts can be)")


def key(k):
    if not isinstance(k, str):
        raise TypeError(f"study keys are strings, got {k!r}")
    if k and all(c.isalnum() or c in "_-" for c in k):
        return k
    return value(k)


def document(d):
    """A dict as a TOML document."""
    if not isinstance(d, dict):
        raise TypeError(f"a study is a dict of keys, got {type(d).__name__}")
    return "".join(f"{key(k)} = {value(v)}\n" for k, v in d.items())
