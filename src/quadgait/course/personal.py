"""A body of its own for every student: drawn from the student's id, and the references that depend on it.

``python course/build.py --personal roster.csv`` gives each student of the
roster the body :func:`body_of` draws from their id, and writes it into
their notebooks (``metadata.quadgait.body``) and texts. Grading recomputes
the body from the id the gradebook files the notebook under (never from
the notebook's metadata, which the student can edit) and computes, here,
in the trusted grader, the references of the tests that depend on it
(:data:`REFERENCES`), cached per body (:func:`references`).

How the ranges were chosen
--------------------------
The body has four parameters, the ones the assignments move (the others
stay at the book's defaults):

- ``lb`` in [0.40, 0.49], with ``kr = (1 - lb) / lb``. Pronking exists only
  on balanced bodies (assignments 1, 6 and 12 ask about it), so ``kr``
  follows ``lb`` on the balance curve. The shipped body map
  (``book/data/body_map.zarr``, ``qg.open_map``; ``k = 10``, ``J = 2``) has
  two of its grid bodies on that curve from 0.40 to 0.50, the ends
  (``lb = 0.4, kr = 1.5``: assignment 1's body; ``lb = 0.5, kr = 1``: the
  default), and both hold all nine families of the book, pronking
  included; so does every grid body next to the curve between them but
  two (``lb = 0.45`` with ``kr = 1.25`` or ``1.375``: each misses one
  family, at a grid point off the curve). Below 0.40 some of the bodies near
  the curve lose families, so the range stops there; it stops at 0.49,
  short of the default, so that the COM has moved back, as assignment 12's
  text says. Assignment 12's reference builds each drawn body's atlas
  (:func:`families`), which the build does for every student.
- ``k`` in [11.5, 13.5] (assignment 6's ``k = 12.5``, stiffer legs than the
  book's): the map has ``k = 10`` only, so the range is checked instead by
  the reference itself: junction A of every drawn body is found between
  speeds 3 and 8 (:func:`junction_a`).
- ``J`` in [1.2, 1.8] (assignment 6's ``J = 1.5``, asked about in a question
  graded by hand): pronking does not pitch, so its family and its junction
  A do not depend on ``J`` at all (assignment 6's model answer), and the map
  (``J = 2`` only) cannot say more.

``lb`` is drawn to six decimals, ``k`` to four and ``J`` to three. Two
bodies whose ``lb`` are within 2e-5, or ``k`` within 5e-4, give numbers the
tests cannot tell apart (in a class of thirty, some pair is that close
with a chance of about one in five for each): the build warns of such
pairs.
"""

from __future__ import annotations

import hashlib
import json
import math
import threading
from pathlib import Path

import numpy as np

from .._files import atomic_write

#: The body parameters a student gets, with the range each is drawn from (``kr`` follows ``lb``: balanced).
RANGES = {"lb": (0.40, 0.49), "k": (11.5, 13.5), "J": (1.2, 1.8)}
#: Decimals each drawn parameter is rounded to.
DECIMALS = {"lb": 6, "k": 4, "J": 3}
#: The names of a personal body, in the order the gradebook's ``body`` column writes them.
NAMES = ("k", "J", "lb", "kr")


def _seed(student: str) -> int:
    """The seed of a student's body: the first eight bytes of the SHA-256 of their id (case and spaces aside)."""
    return int.from_bytes(hashlib.sha256(student.strip().casefold().encode("utf-8")).digest()[:8], "big")


def body_of(student: str) -> dict:
    """The body of the student ``student`` (their id in the roster): ``{k, J, lb, kr}``, always the same for an id.

    >>> body_of("alice") == body_of(" Alice ")
    True
    """
    if not isinstance(student, str) or not student.strip():
        raise ValueError("a personal body needs a student id (the roster's 'student')")
    rng = np.random.default_rng(_seed(student))
    body = {n: round(float(rng.uniform(*RANGES[n])), DECIMALS[n]) for n in ("lb", "k", "J")}
    body["kr"] = (1.0 - body["lb"]) / body["lb"]  # balanced_kr: pronking needs a balanced body
    return {n: body[n] for n in NAMES}


def label(body: dict) -> str:
    """A body as the gradebook's ``body`` column writes it (``k=12.3141 J=1.523 lb=0.437215 kr=1.28721``)."""
    return " ".join(f"{n}={body[n]:.6g}" for n in NAMES if n in body)


def same(a: dict, b: dict) -> bool:
    """Whether two bodies are one (the notebook's metadata against the id's body)."""
    try:
        return set(a) == set(b) and all(math.isclose(float(a[n]), float(b[n]), abs_tol=1e-12) for n in a)
    except (TypeError, ValueError):
        return False


def digest(body: dict) -> str:
    """A short name of a body, for its cache file."""
    text = json.dumps({n: float(body[n]) for n in sorted(body)}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


# ------------------------------------------------------------------------------------------- references


def _params(body: dict, *names: str):
    from ..model.params import Params  # start-up: the model only when a reference is computed

    return Params(**{n: float(body[n]) for n in names})


def leg_pair(body: dict) -> list:
    """Assignment 1: ``[k_hind, k_front]`` of one hind and one front leg for the body's ``kr`` and ``k = 10``."""
    kr = float(body["kr"])
    return [2 * 10.0 * kr / (1 + kr), 2 * 10.0 / (1 + kr)]


def junction_a(body: dict) -> float:
    """Assignment 6: the apex speed of the first branch point on pronking for the body's ``k`` (from speed 3)."""
    from ..gaits.branching import first_pronking_branch_point  # start-up: the continuation, as above

    speed = float(first_pronking_branch_point(_params(body, "k"), start=3.0, p_max=8.0))
    if not 3.0 < speed < 8.0:
        raise ValueError(f"no junction A between speeds 3 and 8 for k = {body['k']}")
    return speed


def families(body: dict) -> list:
    """Assignment 12: the sorted families of the atlas of the body's ``lb`` and its balanced ``kr``."""
    from ..atlas.builder import build_atlas  # start-up: as above

    atlas = build_atlas(_params(body, "lb", "kr"), progress=False)
    return sorted(atlas.families)


#: The references that depend on the body, by the name the assignments' tests give them. In a personal
#: build a test's ``REF["name"]`` becomes ``PERSONAL["name"]``, which the grader fills from these.
REFERENCES = {"leg_pair": leg_pair, "junction_A_k125": junction_a, "families_045": families}

_LOCK = threading.Lock()
_MEMORY: dict = {}


def references(names, body: dict, cache: Path | None = None) -> dict:
    """``{name: value}`` of the references ``names`` for ``body``, each computed once per body.

    With ``cache`` (a folder), they are kept there too, one JSON file per
    body, so that another grading (or the build that filled it) does not
    compute them again. A cache file that is not what this writes is
    ignored and written again.
    """
    unknown = sorted(set(names) - set(REFERENCES))
    if unknown:
        raise ValueError(f"no personal reference {', '.join(unknown)} (there are {', '.join(REFERENCES)})")
    key = digest(body)
    path = None if cache is None else Path(cache) / f"{key}.json"
    with _LOCK:
        have = _MEMORY.setdefault(key, {"body": dict(body), "values": {}})
        if path is not None and path.is_file():
            have["values"] |= _read(path, body)
        missing = [n for n in names if n not in have["values"]]
        for n in missing:
            have["values"][n] = REFERENCES[n](body)
        if missing and path is not None:
            _save(path, have)
        return {n: have["values"][n] for n in names}


def _read(path: Path, body: dict) -> dict:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return {}
    ok = isinstance(data, dict) and same(data.get("body", {}), body) and isinstance(data.get("values"), dict)
    return {k: v for k, v in data["values"].items() if k in REFERENCES} if ok else {}


def _save(path: Path, have: dict) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        text = json.dumps(have, indent=1).encode()
        atomic_write(path, lambda fh: fh.write(text))
    except (OSError, ValueError):  # a cache that cannot be written (atomic_write says so) is only slower
        pass
