"""The chapters' prose: numbers come from the computation, references are roles the build resolves.

These read the stored notebooks (no execution): the text of their Markdown
cells with math, code and glue roles taken out. What a glue role pastes is
checked on the built pages (``tests/test_book.py``).
"""

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))

#: At most this many decimal numbers (two or more decimals) may be typed into the chapters' prose by hand: each
#: is a parameter the text sets, not a result.
MAX_TYPED = 10

_CODE_FENCE = re.compile(r"^(`{3,})(?!\{)[^\n]*\n.*?^\1\s*$", re.S | re.M)  # a code block, not a {directive}
_INLINE = re.compile(r"\{[\w:-]+\}`[^`]*`|`[^`]*`")  # roles (glue, numref, func...) and code spans
_MATH = re.compile(r"\$\$.*?\$\$|\$[^$\n]*\$", re.S)
DECIMAL = re.compile(r"(?<![\w.])[-+\u2212]?\d*\.\d{2,}(?![\w])")
CHAPTER = re.compile(r"\b[Cc]hapters? \d+")
API_NAME = re.compile(r"`quadgait\.[\w.]+(?:\(\))?`")


def prose(path: Path, keep_roles: bool = False) -> list[tuple[int, str]]:
    """``[(cell index, text), ...]`` of a notebook's Markdown cells, without code blocks, math and (unless
    ``keep_roles``) roles and code spans."""
    out = []
    for i, cell in enumerate(json.loads(path.read_text())["cells"]):
        if cell["cell_type"] != "markdown":
            continue
        text = _MATH.sub(" ", _CODE_FENCE.sub(" ", "".join(cell["source"])))
        if not keep_roles:
            text = _INLINE.sub(" ", text)
        out.append((i, text))
    return out


def typed_decimals(paths=NOTEBOOKS) -> list[str]:
    """Every decimal number with two or more decimals typed into the prose, as ``"file cell N: number"``."""
    return [f"{p.name} cell {i}: {m}" for p in paths for i, text in prose(p) for m in DECIMAL.findall(text)]


def test_few_numbers_are_typed_by_hand():
    found = typed_decimals()
    assert len(found) <= MAX_TYPED, f"{len(found)} numbers typed into the prose (glue them):\n" + "\n".join(found)


def _without_roles(path: Path) -> list[tuple[int, str]]:
    # roles removed, but plain code spans kept: an API name in backticks is a code span, not a role
    out = []
    for i, text in prose(path, keep_roles=True):
        out.append((i, re.sub(r"\{[\w:-]+\}`[^`]*`", " ", text)))
    return out


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_chapters_are_cited_by_reference(path):
    # "chapter 9" typed by hand is not checked by the build and does not follow a renumbering: {numref} is
    plain = [f"cell {i}: {m}" for i, text in _without_roles(path) for m in CHAPTER.findall(_INLINE.sub(" ", text))]
    assert not plain, f"{path.name} cites chapters by hand-typed numbers: {plain}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_api_names_are_roles(path):
    # a name in a role ({func}, {class}, {mod}...) fails the nitpicky build when it does not exist; in backticks not
    plain = [f"cell {i}: {m}" for i, text in _without_roles(path) for m in API_NAME.findall(text)]
    assert not plain, f"{path.name} names the API in plain code spans, unchecked: {plain}"


def test_the_checks_see_what_they_guard(tmp_path):
    # each check finds its defect in a made-up chapter, and ignores math, code and roles
    nb = {
        "cells": [
            {"cell_type": "markdown", "source": ["Junction A at 4.43, see chapter 9 and `quadgait.simulate`."]},
            {"cell_type": "markdown", "source": ["$y = 1.117$, {glue:text}`a:.2f`, {numref}`chapter %s <ch-atlas>`, "]},
            {"cell_type": "markdown", "source": ["{func}`quadgait.simulate`\n```python\nx = 0.25\n```\n"]},
            {"cell_type": "code", "source": ["x = 4.43  # chapter 9"]},
        ]
    }
    path = tmp_path / "99_made_up.ipynb"
    path.write_text(json.dumps(nb))
    assert typed_decimals([path]) == ["99_made_up.ipynb cell 0: 4.43"]
    assert [m for _, t in _without_roles(path) for m in CHAPTER.findall(_INLINE.sub(" ", t))] == ["chapter 9"]
    assert [m for _, t in _without_roles(path) for m in API_NAME.findall(t)] == ["`quadgait.simulate`"]
