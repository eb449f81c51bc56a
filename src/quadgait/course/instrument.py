"""A declared package function watched from inside: its own first statement reports who called it.

:func:`watch` compiles the function again from its source with one more
first statement, a call of the monitor's function, and gives the function
object that code (its ``__code__``). The monitor's function is one of the
new code's *constants* (it is not looked up by name, so no global can be
set to switch it off), and the function object stays the same: every
reference to it (an alias, a ``from ... import`` made before, a default
argument, a registry, a ``functools.partial``) calls the watched code, and
no copy of the unwatched code is left in the process to find. For a
function behind ``functools.lru_cache`` the cached function is watched (a
cache hit returns without running it). A function that is not Python code
(a compiled numba kernel) is watched where it is fetched instead: its
module's attribute of that name, read by the student's code
(:func:`watch_access`).

:func:`trust` decides whether a call is allowed, from the frame that made
it. The stack is read outward, through the package's and the libraries'
frames, to the first frame of other code: a handed-out cell (or a public
test) may call the function (directly only when its own code names the
function); anything else (a student's cell, a module the notebook wrote,
a thread or a callback with no cell below it) is the student's call. So a
package function that the student's code calls, and that calls a declared
function for it (a computation that needs it, a helper handed a
``functools.partial`` of it, a thin wrapper), counts as the student's call
too: the questions tell the student that the package functions using a
declared one are not allowed either.
"""

from __future__ import annotations

import ast
import inspect
import re
import textwrap
import types
import warnings

#: The text standing for the monitor's function in the compiled code, replaced by it among the code's constants.
SENTINEL = "__quadgait watch__"
_PRIVATE = re.compile(r"\b__\w*[^_\W]\b")  # a mangled name (__x, not __x__): compiled outside its class it differs


def _inner(fn):
    """The Python function that runs: the function itself, or the one behind an ``lru_cache``."""
    inner = fn.__wrapped__ if hasattr(fn, "cache_info") and hasattr(fn, "__wrapped__") else fn
    if not isinstance(inner, types.FunctionType):
        raise TypeError(f"{fn!r} is not a Python function (it cannot be watched)")
    return inner


def watchable(fn) -> bool:
    """Whether :func:`watch` can watch ``fn`` (a Python function, or one behind an ``lru_cache``)."""
    try:
        _inner(fn)
    except TypeError:
        return False
    return True


def watched_code(fn, label: str, hook):
    """The code of ``fn`` with ``hook(label)`` as its first statement (``TypeError`` if it cannot be made)."""
    inner = _inner(fn)
    lines, start = inspect.getsourcelines(inner)
    src = textwrap.dedent("".join(lines))
    if _PRIVATE.search(src):
        raise TypeError(f"{inner.__qualname__} uses a mangled name: it cannot be compiled outside its class")
    tree = ast.parse(src)
    node = tree.body[0]
    if not isinstance(node, ast.FunctionDef) or node.name != inner.__name__:
        raise TypeError(f"{inner.__qualname__}: its source is not one function definition")
    node.decorator_list = []  # the code only: decorators, defaults and annotations stay those of the function
    node.returns = None
    args = node.args
    for a in [*args.posonlyargs, *args.args, *args.kwonlyargs, args.vararg, args.kwarg]:
        if a is not None:
            a.annotation = None
    args.defaults = [ast.Constant(None) for _ in args.defaults]
    args.kw_defaults = [None if d is None else ast.Constant(None) for d in args.kw_defaults]
    call = ast.Expr(ast.Call(ast.Constant(SENTINEL), [ast.Constant(label)], []))  # "constant"(label)
    node.body.insert(0, ast.copy_location(call, node.body[0]))
    ast.fix_missing_locations(tree)
    ast.increment_lineno(tree, start - 1)
    scope: dict = {}
    with warnings.catch_warnings():  # "str object is not callable": it is about to be a function
        warnings.simplefilter("ignore", SyntaxWarning)
        module = compile(tree, inner.__code__.co_filename, "exec", dont_inherit=True)
    exec(module, inner.__globals__, scope)  # a def statement: it only makes the function
    code = scope[node.name].__code__
    if code.co_freevars != inner.__code__.co_freevars:
        raise TypeError(f"{inner.__qualname__} has a closure of its own: it cannot be watched this way")
    consts = tuple(hook if c == SENTINEL and type(c) is str else c for c in code.co_consts)
    return code.replace(co_consts=consts)


def watch(fn, label: str, hook):
    """Make ``fn`` call ``hook(label)`` first, in place (see the module docstring); returns the watched function."""
    inner = _inner(fn)
    inner.__code__ = watched_code(fn, label, hook)
    return inner


class WatchedModule(types.ModuleType):
    """A module whose attributes named in ``watched`` report who reads them (the class a module is given)."""

    def __getattribute__(self, name):
        value = super().__getattribute__(name)
        if name in type(self).watched:
            type(self).report(name, value)
        return value


def watch_access(module, names: dict, report) -> None:
    """``report(name, value)`` whenever one of ``names`` (``{attribute: label}``) is read from ``module``."""
    body = {"watched": frozenset(names), "report": staticmethod(report)}
    module.__class__ = type(f"Watched({module.__name__})", (WatchedModule,), body)


def frame_kinds(package: str, roots: tuple, files: dict, given: frozenset):
    """``kind(code)``: ``"package"``, ``"given"`` (a handed-out cell or a public test), ``"student"`` (a cell of
    the student's, a file the notebook wrote, the grader's own helpers) or ``"library"`` (installed code, code
    generated at run time and read when it ran)."""
    inside = package.rstrip("/") + "/"
    ours = inside + "course/"
    roots = tuple(r.rstrip("/") + "/" for r in roots)

    def kind(code) -> str:
        name = code.co_filename
        if name.startswith(inside):
            return "student" if name.startswith(ours) else "package"
        if name.startswith(roots):  # installed code (compiled again where its .pyc is stale, too)
            return "library"
        cell = files.get(name)
        if cell is not None:
            return "given" if cell in given else "student"
        return "library" if name.startswith("<") else "student"

    return kind


def trust(kind):
    """``allowed(frame, name) -> (allowed, frame to blame)`` for a call of the watched function called ``name``,
    made from ``frame`` (see the module docstring)."""

    def allowed(frame, name):
        f, direct = frame, True
        while f is not None:
            k = kind(f.f_code)
            if k == "given":
                # a handed-out cell calls it through the package, or names it itself (not a name rebound to it)
                return (not direct or name in f.f_code.co_names), f
            if k == "student":
                return False, f
            f, direct = f.f_back, False
        return False, frame  # no cell below it: a thread or a callback the student set up

    return allowed
