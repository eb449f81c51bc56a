"""The package is built in layers (its docstring lists them): every import points down, none in a cycle.

Also checked here, as habits of the code base: modules of at most 500 lines
(but the generated one), functions of at most 80 lines (but the compiled
kernels), and a comment on every import inside a function saying that it is
there to save start-up time.
"""

import ast
import re
from pathlib import Path

import pytest

import quadgait

SRC = Path(quadgait.__file__).parent
#: Modules, and subpackages (a folder with an ``__init__.py``), which count as one module of the layers.
PACKAGES = sorted(d.name for d in SRC.iterdir() if (d / "__init__.py").is_file())
MODULES = sorted([p.stem for p in SRC.glob("*.py")] + PACKAGES)
MAX_MODULE_LINES = 500
MAX_FUNCTION_LINES = 80


def _layers() -> dict:
    """``module -> layer number`` from the package docstring's numbered list."""
    block = quadgait.__doc__.split("How the package is built")[1]
    out = {}
    # an entry may go on over indented lines
    for number, names in re.findall(r"^(\d+)\. (.+(?:\n {3}.+)*)$", block, flags=re.M):
        for name in re.findall(r"``(\w+)``", names):
            out[name] = int(number)
    return out


LAYERS = _layers()


def _files(name):
    """The source files of a module, or of every module of a subpackage."""
    return sorted((SRC / name).glob("*.py")) if name in PACKAGES else [SRC / f"{name}.py"]


def _label(path):
    return path.relative_to(SRC).as_posix()


def _tree(name):
    """One syntax tree of the module (of all a subpackage's modules together)."""
    body = []
    for path in _files(name):
        body += ast.parse(path.read_text(), filename=_label(path)).body
    return ast.Module(body=body, type_ignores=[])


def _imports(name):
    """``(imported module, line, inside a function)`` for every import of a package module in ``name``.

    Inside a subpackage, ``from .x import`` names its own modules (not counted) and ``from ..x import`` the
    package's.
    """
    out = []
    for path in _files(name):
        out += _file_imports(ast.parse(path.read_text()), own=name, level=2 if name in PACKAGES else 1)
    return out


def _file_imports(tree, own, level):
    in_function = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for sub in ast.walk(node):
                if isinstance(sub, (ast.Import, ast.ImportFrom)):
                    in_function.add(id(sub))
    out = []
    for node in ast.walk(tree):
        targets = []
        if isinstance(node, ast.ImportFrom):
            if node.level == level:  # from . import x / from .x import y (from .. in a subpackage)
                targets = [node.module.split(".")[0]] if node.module else [a.name for a in node.names]
            elif node.module and node.module.split(".")[0] == "quadgait":
                parts = node.module.split(".")
                targets = [parts[1]] if len(parts) > 1 else [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            targets = [a.name.split(".")[1] for a in node.names if a.name.startswith("quadgait.")]
        for t in targets:
            if t in MODULES and t != own:
                out.append((t, node.lineno, id(node) in in_function))
    return out


def test_every_module_has_a_layer():
    assert set(LAYERS) == set(MODULES) - {"__init__"}, "list every module once in the package docstring's layers"


@pytest.mark.parametrize("name", [m for m in MODULES if m != "__init__"])
def test_imports_point_down(name):
    for target, line, _ in _imports(name):
        assert LAYERS[target] < LAYERS[name], (
            f"{name}.py:{line} imports {target} (layer {LAYERS[target]}), not below {name} (layer {LAYERS[name]})"
        )


def test_the_import_graph_has_no_cycle():
    graph = {m: {t for t, _, _ in _imports(m)} for m in MODULES if m != "__init__"}
    state = {}

    def visit(m, path):
        state[m] = "open"
        for t in graph[m]:
            assert state.get(t) != "open", "import cycle: " + " -> ".join([*path, m, t])
            if t not in state:
                visit(t, [*path, m])
        state[m] = "done"

    for m in graph:
        if m not in state:
            visit(m, [])


@pytest.mark.parametrize("name", MODULES)
def test_imports_inside_functions_say_why(name):
    for path in _files(name):
        lines = path.read_text().splitlines()
        for node in ast.walk(ast.parse("\n".join(lines))):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for sub in ast.walk(node):
                if isinstance(sub, (ast.Import, ast.ImportFrom)):
                    here = lines[sub.lineno - 1] + " " + lines[sub.lineno - 2]
                    assert "start-up" in here, (
                        f"{_label(path)}:{sub.lineno}: a function-level import needs a comment on why"
                    )


@pytest.mark.parametrize("name", [m for m in MODULES if m != "_generated"])
def test_modules_are_short(name):
    for path in _files(name):
        n = len(path.read_text().splitlines())
        assert n <= MAX_MODULE_LINES, f"{_label(path)} has {n} lines (at most {MAX_MODULE_LINES})"


def _is_kernel(node) -> bool:
    """A compiled kernel (``@kernel``, ``@kernel(...)`` or numba's ``njit``): one loop kept whole for speed."""
    return any(ast.unparse(d).split("(")[0] in ("kernel", "njit") for d in node.decorator_list)


@pytest.mark.parametrize("name", [m for m in MODULES if m != "_generated"])
def test_functions_are_short(name):
    for node in ast.walk(_tree(name)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and not _is_kernel(node):
            n = node.end_lineno - node.lineno + 1
            assert n <= MAX_FUNCTION_LINES, f"{name}.py:{node.lineno} {node.name} has {n} lines"


def test_modules_are_not_shadowed_by_functions():
    # `import quadgait.engine.core as e` must give the module; the package top re-exports functions under other names
    for name in MODULES:
        if name.startswith("__"):
            continue
        value = getattr(quadgait, name, None)
        assert value is None or isinstance(value, type(quadgait)), f"quadgait.{name} is not the module {name}"


def test_only_the_derivation_imports_sympy_and_only_the_figures_matplotlib():
    for name in MODULES:
        text = "\n".join(p.read_text() for p in _files(name))
        if name not in ("derive", "codegen"):
            assert not re.search(r"^\s*(import|from) sympy", text, re.M), name
        if name not in ("drawing", "plotting", "mapplots"):
            assert not re.search(r"^\s*(import|from) matplotlib", text, re.M), name


def test_the_layers_can_fail():
    # a made-up import upwards is caught by the same rule
    assert LAYERS["params"] < LAYERS["stride"]
    assert not LAYERS["atlas"] < LAYERS["stability"]


def test_every_public_module_has_an_api_page_and_a_line_in_the_module_map():
    book = Path(__file__).parents[1] / "book"
    toc = (Path(__file__).parents[1] / "_toc.yml").read_text()
    module_map = (book / "package.md").read_text()
    for name in MODULES:
        if name.startswith("__"):
            continue
        if name.startswith("_"):
            assert f"`{name}`" in module_map, f"book/package.md: no line for {name}"
            continue
        page = book / "api" / f"{name}.md"
        assert page.exists() and f"automodule:: quadgait.{name}" in page.read_text(), f"no API page for {name}"
        assert f"book/api/{name}" in toc, f"_toc.yml: the API page of {name} is not in the book"
        assert f"{{mod}}`quadgait.{name}`" in module_map, f"book/package.md: no line for {name}"
