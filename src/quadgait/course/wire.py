"""Plain data across the sandbox's edge: what the grader hands a student's function, and what comes back.

Only data crosses, as JSON text: ``None``, booleans, integers, floats (NaN
and infinities too), complex numbers, strings, lists, tuples, dicts, NumPy
scalars and arrays of numbers or strings, and the package's
:class:`~quadgait.Params`. :func:`encode` writes anything else as an
``Unsupported`` marker (never pickled, never evaluated), and :func:`decode`
builds nothing but those types, so that a value a student's code returns
cannot run code in the grader. Both refuse text over :data:`MAX_BYTES`,
nesting deeper than :data:`MAX_DEPTH` and more than :data:`MAX_ITEMS`
items.

Every JSON object in the text is one tagged value (``{"$tuple": [...]}``),
so a student's own dict cannot pass for a tag.
"""

from __future__ import annotations

import base64
import json
import math

#: The largest encoded value, in bytes.
MAX_BYTES = 16 << 20
#: The deepest nesting of lists, tuples and dicts.
MAX_DEPTH = 32
#: The most items (list entries, dict entries, array elements of a string array) in one value.
MAX_ITEMS = 1_000_000
_NUMERIC = "biufc"  # NumPy dtype kinds that travel as raw bytes


class WireError(ValueError):
    """A value that cannot cross: too large, too deep, or not plain data."""


class Unsupported:
    """Stands for a value of a type that does not cross (a student's object, a function, a file...).

    It equals nothing, not even another ``Unsupported``, and has no
    arithmetic, so a test that compares it with a reference fails.
    """

    __slots__ = ("type_name",)

    def __init__(self, type_name: str):
        self.type_name = type_name

    def __eq__(self, other):
        return False

    def __ne__(self, other):
        return True

    __hash__ = None

    def __bool__(self):
        return False

    def __repr__(self):
        return f"<a {self.type_name} (not plain data)>"


def encode(value) -> str:
    """``value`` as JSON text (see the module docstring for what crosses)."""
    counter = [0]
    text = json.dumps(_enc(value, 0, counter), allow_nan=False, separators=(",", ":"))
    if len(text) > MAX_BYTES:
        raise WireError(f"the value is {len(text)} bytes as plain data, more than {MAX_BYTES}")
    return text


def decode(text):
    """The value that :func:`encode` wrote (``WireError`` for anything else)."""
    if not isinstance(text, str):
        raise WireError("plain data must arrive as text")
    if len(text) > MAX_BYTES:
        raise WireError(f"{len(text)} bytes of plain data, more than {MAX_BYTES}")
    try:
        raw = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise WireError(f"not plain data ({type(exc).__name__})") from None
    return _dec(raw, 0, [0])


def _count(counter, n=1):
    counter[0] += n
    if counter[0] > MAX_ITEMS:
        raise WireError(f"more than {MAX_ITEMS} items")


def _float(x: float):
    return x if math.isfinite(x) else {"$float": repr(x)}


def _enc(v, depth, counter):  # noqa: C901 - one branch per type that crosses
    if depth > MAX_DEPTH:
        raise WireError(f"nested deeper than {MAX_DEPTH}")
    _count(counter)
    t = type(v)
    if v is None or t is bool or t is str:
        return v
    if t is int:
        if abs(v) >= 1 << 1000:
            return {"$unsupported": "int of more than 1000 bits"}
        return v
    if t is float:
        return _float(v)
    if t is complex:
        return {"$complex": [_float(v.real), _float(v.imag)]}
    if t is list:
        return [_enc(x, depth + 1, counter) for x in v]
    if t is tuple:
        return {"$tuple": [_enc(x, depth + 1, counter) for x in v]}
    if t is dict:
        return {"$dict": [[_enc(k, depth + 1, counter), _enc(x, depth + 1, counter)] for k, x in v.items()]}
    return _enc_other(v, depth, counter)


def _enc_other(v, depth, counter):
    import numpy as np  # start-up: NumPy is only needed once there is an array to write

    if isinstance(v, np.generic) and type(v).__module__ == "numpy":
        return _enc(v.item(), depth, counter)
    if type(v) is np.ndarray:
        if v.nbytes > MAX_BYTES:
            raise WireError(f"an array of {v.nbytes} bytes, more than {MAX_BYTES}")
        if v.dtype.kind in _NUMERIC and not v.dtype.hasobject:
            data = np.ascontiguousarray(v)
            raw = base64.b64encode(data.tobytes()).decode("ascii")
            return {"$ndarray": {"dtype": data.dtype.str, "shape": list(data.shape), "b64": raw}}
        if v.dtype.kind == "U":
            _count(counter, v.size)
            return {"$ndarray": {"dtype": v.dtype.str, "shape": list(v.shape), "items": v.ravel().tolist()}}
        return {"$unsupported": f"array of {v.dtype.kind!r} dtype"}
    params = _params_type()
    if params is not None and type(v) is params:
        from dataclasses import fields  # start-up: as above

        return {"$params": {f.name: _enc(getattr(v, f.name), depth + 1, counter) for f in fields(v)}}
    return {"$unsupported": _type_name(v)}


def _type_name(v) -> str:
    t = type(v)
    module, name = type.__getattribute__(t, "__module__"), type.__getattribute__(t, "__qualname__")
    text = f"{module}.{name}" if isinstance(module, str) and module != "builtins" else str(name)
    return text[:80]


def _params_type():
    import sys  # start-up: as above

    mod = sys.modules.get("quadgait.model.params")
    return getattr(mod, "Params", None) if mod is not None else None


def _dec(v, depth, counter):
    if depth > MAX_DEPTH:
        raise WireError(f"nested deeper than {MAX_DEPTH}")
    _count(counter)
    if v is None or isinstance(v, (bool, int, str)):
        return v
    if isinstance(v, float):
        return v
    if isinstance(v, list):
        return [_dec(x, depth + 1, counter) for x in v]
    if not isinstance(v, dict) or len(v) != 1:
        raise WireError("a JSON object that is not one tagged value")
    ((tag, body),) = v.items()
    if tag == "$float":
        if body not in ("nan", "inf", "-inf"):
            raise WireError(f"not a float: {body!r}"[:80])
        return float(body)
    if tag == "$complex":
        if not (isinstance(body, list) and len(body) == 2):
            raise WireError("a complex number is a pair")
        re_, im = (_dec(x, depth + 1, counter) for x in body)
        if not all(isinstance(x, float | int) and not isinstance(x, bool) for x in (re_, im)):
            raise WireError("a complex number is a pair of numbers")
        return complex(re_, im)
    if tag == "$tuple":
        return tuple(_dec(_list(body), depth, counter))
    if tag == "$dict":
        out = {}
        for pair in _list(body):
            if not (isinstance(pair, list) and len(pair) == 2):
                raise WireError("a dict entry is a pair")
            key = _dec(pair[0], depth + 1, counter)
            try:
                out[key] = _dec(pair[1], depth + 1, counter)
            except TypeError:
                raise WireError("a dict key that cannot be hashed") from None
        return out
    if tag == "$ndarray":
        return _dec_array(body, counter)
    if tag == "$params":
        return _dec_params(body, depth, counter)
    if tag == "$unsupported":
        return Unsupported(str(body)[:80])
    raise WireError(f"unknown tag {tag!r}"[:80])


def _list(body):
    if not isinstance(body, list):
        raise WireError("a list was expected")
    return body


def _dec_array(body, counter):
    import numpy as np  # start-up: as in _enc_other

    if not (isinstance(body, dict) and isinstance(body.get("dtype"), str) and isinstance(body.get("shape"), list)):
        raise WireError("an array needs a dtype and a shape")
    shape = body["shape"]
    if len(shape) > 32 or not all(isinstance(n, int) and not isinstance(n, bool) and 0 <= n for n in shape):
        raise WireError("an array's shape is a list of sizes")
    try:
        dtype = np.dtype(body["dtype"])
    except (TypeError, ValueError):
        raise WireError("not a dtype") from None
    size = math.prod(shape)
    if size * dtype.itemsize > MAX_BYTES or dtype.itemsize > MAX_BYTES:  # a small message for a huge array: no
        raise WireError(f"an array of {size * dtype.itemsize} bytes, more than {MAX_BYTES}")
    if dtype.kind in _NUMERIC and not dtype.hasobject and isinstance(body.get("b64"), str):
        raw = base64.b64decode(body["b64"], validate=True)
        if len(raw) != size * dtype.itemsize:
            raise WireError("an array's bytes do not match its shape")
        return np.frombuffer(raw, dtype=dtype).reshape(shape).copy()
    if dtype.kind == "U" and isinstance(body.get("items"), list):
        items = body["items"]
        _count(counter, len(items))
        if len(items) != size or not all(isinstance(s, str) for s in items):
            raise WireError("a string array's items do not match its shape")
        return np.array(items, dtype=dtype).reshape(shape)
    raise WireError(f"arrays of dtype {dtype.str} do not cross")


def _dec_params(body, depth, counter):
    from ..model.params import Params  # start-up: the model is imported when Params cross

    if not isinstance(body, dict) or not body:
        raise WireError("Params are a set of fields")
    values = {}
    for name, raw in body.items():
        value = _dec(raw, depth + 1, counter)
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            raise WireError("Params fields are numbers")
        values[str(name)] = value
    try:
        return Params(**values)
    except (TypeError, ValueError) as exc:
        raise WireError(f"not Params: {exc}"[:120]) from None
