"""A declared package function watched from inside: its own first statement reports who called it.

:func:`watch` compiles the function again from its source with one more
first statement, ``__quadgait_watch__("label")``, and gives the function
object that code (its ``__code__``). The function object stays the same,
so every reference to it (an alias, a ``from ... import`` made before, a
default argument, a registry, a ``functools.partial``) calls the watched
code, and no copy of the unwatched code is left in the process to find.
For a function behind ``functools.lru_cache`` the cached function is
watched (a cache hit returns without running it).

:func:`trust` decides whether a call is allowed, from the frame that made
it:

- the package calling the function by its own name (``nontrivial(m)``,
  ``self.leg_stiffness()``, an alias in its module): part of a computation
  of the package's, allowed;
- otherwise the stack is read outward, through the package's and the
  libraries' frames, to the first frame of a notebook cell or of other
  code: a handed-out cell (or a public test) is allowed, anything else (a
  student's cell, a module the notebook wrote, a thread with no cell
  below it) is not. So the package calling a function it was *handed*
  (``functools.partial(qg.classify, ...)`` given to a helper of the
  package) counts as the student's call.
"""

from __future__ import annotations

import ast
import inspect
import re
import textwrap
import types

#: The name of the monitor's function in a watched function's globals.
HOOK = "__quadgait_watch__"
_PRIVATE = re.compile(r"\b__\w*[^_\W]\b")  # a mangled name (__x, not __x__): compiled outside its class it differs


def _inner(fn):
    """The Python function that runs: the function itself, or the one behind an ``lru_cache``."""
    inner = fn.__wrapped__ if hasattr(fn, "cache_info") and hasattr(fn, "__wrapped__") else fn
    if not isinstance(inner, types.FunctionType):
        raise TypeError(f"{fn!r} is not a Python function (it cannot be watched)")
    return inner


def watched_code(fn, label: str):
    """The code of ``fn`` with the monitor's call as its first statement (``TypeError`` if it cannot be made)."""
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
    call = ast.Expr(ast.Call(ast.Name(HOOK, ast.Load()), [ast.Constant(label)], []))
    node.body.insert(0, ast.copy_location(call, node.body[0]))
    ast.fix_missing_locations(tree)
    ast.increment_lineno(tree, start - 1)
    scope: dict = {}
    exec(compile(tree, inner.__code__.co_filename, "exec", dont_inherit=True), inner.__globals__, scope)  # a def
    code = scope[node.name].__code__
    if code.co_freevars != inner.__code__.co_freevars:
        raise TypeError(f"{inner.__qualname__} has a closure of its own: it cannot be watched this way")
    return code


def watch(fn, label: str, hook) -> None:
    """Make ``fn`` call ``hook(label)`` first, in place (see the module docstring)."""
    inner = _inner(fn)
    code = watched_code(fn, label)
    inner.__globals__[HOOK] = hook
    inner.__code__ = code


def frame_kinds(package: str, roots: tuple, files: dict, given: frozenset):
    """``kind(code)``: ``"package"``, ``"given"`` (a handed-out cell or a public test), ``"student"`` (a cell of
    the student's, a file the notebook wrote, the grader's own helpers) or ``"library"`` (installed code, code
    generated at run time and read when it was compiled)."""
    inside = package.rstrip("/") + "/"
    ours = inside + "course/"
    roots = tuple(r.rstrip("/") + "/" for r in roots)

    def kind(code) -> str:
        name = code.co_filename
        if name.startswith(inside):
            return "student" if name.startswith(ours) else "package"
        cell = files.get(name)
        if cell is not None:
            return "given" if cell in given else "student"
        if name.startswith(roots) or name.startswith("<"):
            return "library"
        return "student"

    return kind


def trust(kind):
    """``allowed(frame, fn) -> (allowed, frame to blame)`` for a call of the watched ``fn`` made from ``frame``."""

    def allowed(frame, fn):
        code = frame.f_code
        if kind(code) == "package":
            names = code.co_names
            if fn.__name__ in names or any(frame.f_globals.get(n) is fn for n in names):
                return True, None
        f = frame
        while f is not None:
            k = kind(f.f_code)
            if k == "given":
                return True, None
            if k == "student":
                return False, f
            f = f.f_back
        return False, frame  # no cell below it: a thread or a callback the student set up

    return allowed
