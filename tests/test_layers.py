"""The package's architecture: subpackages by concept, with contracts between them that `lint-imports` checks.

The contracts (``[tool.importlinter]`` in ``pyproject.toml``): the subpackages
are in layers, each importing only the ones below it, and the continuation
engine imports nothing else of the package. Also checked here: at most six
helper modules beside the subpackages, a docstring in every subpackage
saying what it owns and what it may import, every module of the earlier flat
layout still importable under its old name with its old names, functions of
at most 80 lines (but the compiled kernels), and a comment on every import
inside a function saying that it is there to save start-up time.
"""

import ast
import importlib
import json
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import quadgait

SRC = Path(quadgait.__file__).parent
ROOT = Path(__file__).parents[1]
#: The subpackages (a folder with an ``__init__.py``) and every module, as dotted names under ``quadgait``.
PACKAGES = sorted(d.name for d in SRC.iterdir() if (d / "__init__.py").is_file())
FILES = sorted(p for p in SRC.rglob("*.py") if "__pycache__" not in p.parts)
FLAT = sorted(p.stem for p in SRC.glob("*.py"))
#: Beside the helpers, the flat modules the package has anyway.
ALWAYS_FLAT = {"__init__", "__main__", "_version", "cli"}
MAX_FLAT_HELPERS = 6
MAX_FUNCTION_LINES = 80
#: Each module of the flat layout (before the subpackages) and the public names it had
#: (its ``__all__``, or its public functions, classes and constants); written from that layout's sources.
FLAT_LAYOUT = json.loads((Path(__file__).with_name("data") / "flat_layout.json").read_text())
CONTRACTS = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"]


def _label(path):
    return path.relative_to(SRC).as_posix()


def _lint_imports(src_parent: Path) -> subprocess.CompletedProcess:
    """``lint-imports`` on the package found in ``src_parent``, with this repository's contracts."""
    exe = Path(sys.executable).with_name("lint-imports")
    env = {**os.environ, "PYTHONPATH": str(src_parent)}
    args = [str(exe), "--config", str(ROOT / "pyproject.toml"), "--no-cache"]
    return subprocess.run(args, capture_output=True, text=True, env=env, cwd=src_parent, timeout=300)


def test_the_contracts_between_the_subpackages_hold():
    run = _lint_imports(SRC.parent)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    assert f"{len(CONTRACTS)} kept, 0 broken" in run.stdout


def test_the_contracts_catch_an_import_upwards_and_one_out_of_the_engine(tmp_path):
    shutil.copytree(SRC, tmp_path / "quadgait", ignore=shutil.ignore_patterns("__pycache__"))
    with open(tmp_path / "quadgait" / "model" / "params.py", "a") as f:
        f.write("\nfrom ..atlas import core  # noqa\n")
    with open(tmp_path / "quadgait" / "engine" / "corrector.py", "a") as f:
        f.write("\nfrom .._checks import jobs  # noqa\n")
    run = _lint_imports(tmp_path)
    assert run.returncode != 0
    assert "2 broken" in run.stdout, run.stdout[-3000:]
    assert "quadgait.model.params -> quadgait.atlas.core" in run.stdout
    assert "quadgait.engine.corrector -> quadgait._checks" in run.stdout


def test_every_subpackage_and_helper_is_in_the_layers():
    layers = next(c for c in CONTRACTS if c["type"] == "layers")["layers"]
    named = {m.strip().removeprefix("quadgait.") for line in layers for m in re.split(r"[|:]", line)}
    assert named == set(PACKAGES) | (set(FLAT) - {"__init__", "__main__"}), "pyproject.toml: list it in the layers"


def test_few_modules_are_left_flat():
    helpers = set(FLAT) - ALWAYS_FLAT
    assert len(helpers) <= MAX_FLAT_HELPERS, f"{sorted(helpers)}: put a module into the subpackage it belongs to"
    assert len(PACKAGES) >= 6


@pytest.mark.parametrize("name", PACKAGES)
def test_each_subpackage_says_what_it_owns_and_what_it_may_import(name):
    doc = importlib.import_module(f"quadgait.{name}").__doc__ or ""
    assert len(doc.split()) > 20 and "May import" in doc, f"quadgait/{name}/__init__.py: say what it owns and imports"


@pytest.mark.parametrize("old", sorted(FLAT_LAYOUT))
def test_the_modules_of_the_flat_layout_keep_their_names(old):
    module = importlib.import_module(f"quadgait.{old}")
    assert getattr(quadgait, old) is module
    if old in quadgait.MOVED:
        assert module is importlib.import_module(f"quadgait.{quadgait.MOVED[old]}")
        assert module.__spec__.name == module.__name__ == f"quadgait.{quadgait.MOVED[old]}"
    missing = [n for n in FLAT_LAYOUT[old] if not hasattr(module, n)]
    assert not missing, f"quadgait.{old} lost {missing}"


def test_the_paths_earlier_issues_named_still_import():
    from quadgait.branching import switch  # noqa: F401
    from quadgait.morphology import body_map  # noqa: F401
    from quadgait.plotting import gait_sheet  # noqa: F401
    from quadgait.stability import locate_change  # noqa: F401

    assert quadgait.open_map is importlib.import_module("quadgait.maps.store").open_map


def test_no_module_is_shadowed_by_a_function():
    # `import quadgait.engine.core as e` must give the module: no package exports a function of a module's name
    for path in FILES:
        parts = path.relative_to(SRC).with_suffix("").parts
        if parts[-1].startswith("__"):
            continue
        parent = importlib.import_module(".".join(["quadgait", *parts[:-1]]))
        importlib.import_module(".".join(["quadgait", *parts]))
        value = getattr(parent, parts[-1])
        assert isinstance(value, type(quadgait)), f"quadgait.{'.'.join(parts)} is not a module"


@pytest.mark.parametrize("path", FILES, ids=_label)
def test_imports_inside_functions_say_why(path):
    lines = path.read_text().splitlines()
    for node in ast.walk(ast.parse("\n".join(lines))):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        for sub in ast.walk(node):
            if isinstance(sub, (ast.Import, ast.ImportFrom)):
                here = lines[sub.lineno - 1] + " " + lines[sub.lineno - 2]
                where = f"{_label(path)}:{sub.lineno}"
                assert "start-up" in here, f"{where}: a function-level import needs a comment on why"


def _is_kernel(node) -> bool:
    """A compiled kernel (``@kernel``, ``@kernel(...)`` or numba's ``njit``): one loop kept whole for speed."""
    return any(ast.unparse(d).split("(")[0] in ("kernel", "njit") for d in node.decorator_list)


@pytest.mark.parametrize("path", [p for p in FILES if p.stem != "_generated"], ids=_label)
def test_functions_are_short(path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and not _is_kernel(node):
            n = node.end_lineno - node.lineno + 1
            assert n <= MAX_FUNCTION_LINES, f"{_label(path)}:{node.lineno} {node.name} has {n} lines"


def test_only_the_derivation_imports_sympy_and_only_the_figures_matplotlib():
    for path in FILES:
        text, label = path.read_text(), _label(path)
        if label not in ("model/derive.py", "model/codegen.py"):
            assert not re.search(r"^\s*(import|from) sympy", text, re.M), label
        if not label.startswith("figures/"):
            assert not re.search(r"^\s*(import|from) matplotlib", text, re.M), label


def test_every_module_has_an_api_page_and_a_line_in_the_module_map():
    book = ROOT / "book"
    toc = (ROOT / "_toc.yml").read_text()
    module_map = (book / "package.md").read_text()
    for name in PACKAGES:
        page = book / "api" / f"{name}.md"
        assert page.exists(), f"no API page for the subpackage {name}"
        assert f"book/api/{name}" in toc, f"_toc.yml: the API page of {name} is not in the book"
        assert f"{{mod}}`quadgait.{name}`" in module_map, f"book/package.md: no line for {name}"
    for path in FILES:
        parts = path.relative_to(SRC).with_suffix("").parts
        if parts[-1].startswith("__") or parts[0] == "course":
            continue
        dotted = ".".join(["quadgait", *parts])
        if parts[-1].startswith("_") or len(parts) == 1:
            assert f"`{parts[-1]}`" in module_map, f"book/package.md: no line for {dotted}"
            continue
        assert f"automodule:: {dotted}\n" in (book / "api" / f"{parts[0]}.md").read_text(), f"no API entry: {dotted}"
        assert f"{{mod}}`{dotted}`" in module_map, f"book/package.md: no line for {dotted}"
