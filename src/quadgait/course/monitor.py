"""What the grader runs inside the sandbox, in the student's kernel, before the first of the student's cells.

The grader's first cell calls :func:`arm`, which

- imports what every assignment needs (so that the student's cells start
  from a warm interpreter and the libraries have started their threads);
- sets the kernel's resource limits (memory, file size, open files);
- wraps each *declared* package function (the ones a question's answer must
  not call): the wrapper looks at the frame that calls it, and when that
  caller is neither the package itself nor one of the cells the assignment
  hands out unchanged, it writes a record to a pipe whose other end only
  the grader reads. Every reference to the function in the package's
  loaded modules and classes is replaced, so an alias, a ``from ... import``,
  a call from a thread or from a helper are all seen;
- installs an audit hook (which Python code cannot remove) that records a
  try to start a process, a change of the profile or trace function, and a
  walk through the garbage collector's objects, and that tells the
  handed-out cells from the student's ones by the text each cell is
  compiled from;
- installs a seccomp filter on every thread of the kernel: no process can
  be started or replaced from then on (``fork``, ``vfork``, ``execve`` and a
  ``clone`` that is not a thread fail with ``EPERM``), so nothing a
  submission starts can outlive its grading or compute an answer the
  grader does not see.

The pipe is checked before every write (the descriptor must still be the
pipe it was); a kernel whose pipe was closed or replaced ends at once with
:data:`EXIT_TAMPERED`, which the grader reports.

:func:`answer` is how the grader reads a student's variable or calls a
student's function on a hidden case: the request and the reply are plain
data (:mod:`quadgait.course.wire`); the comparison with the reference is
made by the grader, outside the sandbox.

This module imports nothing of the package but :mod:`quadgait.course.wire`
until :func:`arm` is called.
"""

from __future__ import annotations

import hashlib
import os
import sys

#: The exit status of a kernel whose record pipe was closed or replaced.
EXIT_TAMPERED = 86
#: Audit events that start (or replace) a process.
PROCESS_EVENTS = frozenset(
    {"subprocess.Popen", "os.system", "os.exec", "os.posix_spawn", "os.spawn", "os.fork", "os.forkpty", "pty.spawn"}
)
#: Audit events that change or look behind what the monitor relies on.
TAMPER_EVENTS = frozenset(
    {"sys.setprofile", "sys.settrace", "gc.get_objects", "gc.get_referrers", "gc.get_referents", "sys._current_frames"}
)
_WATCHED = PROCESS_EVENTS | TAMPER_EVENTS | {"compile"}
_armed = False


def normalise(source: str) -> str:
    """A cell's text as it is compared: no blank lines around it, no spaces at the ends of its lines."""
    return "\n".join(line.rstrip() for line in source.strip().splitlines())


def digest(source: str) -> str:
    """SHA-256 of :func:`normalise` (``source``): how a handed-out cell is recognised."""
    return hashlib.sha256(normalise(source).encode("utf-8", "surrogatepass")).hexdigest()


def _recorder(fd: int):
    """A function writing one record (a tab-separated line) to ``fd``, which must stay the pipe it is now."""
    fstat, write, exit_ = os.fstat, os.write, os._exit
    ino = fstat(fd).st_ino
    sent = set()

    def clean(text) -> str:
        text = text if type(text) is str else "?"
        return text.replace("\t", " ").replace("\n", " ")[:300]

    def record(*fields) -> None:
        line = "\t".join(clean(f) if type(f) is not int else str(f) for f in fields)
        if line in sent or len(sent) > 5000:  # a call in a loop is one record
            return
        sent.add(line)
        try:
            if fstat(fd).st_ino != ino:
                exit_(EXIT_TAMPERED)
            write(fd, (line + "\n").encode("utf-8", "replace"))
        except OSError:
            exit_(EXIT_TAMPERED)

    return record


def _process_detail(event: str, args) -> str:
    """What a process event was about, from its arguments of plain types only (nothing of the student's runs)."""
    words = []
    for a in args:
        if type(a) in (str, bytes):
            words.append(a if type(a) is str else a.decode("utf-8", "replace"))
        elif type(a) in (list, tuple):
            words += [w if type(w) is str else w.decode("utf-8", "replace") for w in a if type(w) in (str, bytes)]
    return " ".join(words)[:200]


def _audit_hook(record, files: dict, given: frozenset):
    """The audit hook: handed-out cells by their compiled text, and the events that must reach the grader."""
    digest_ = digest
    watched, process = _WATCHED, PROCESS_EVENTS

    def hook(event, args):
        if event not in watched:
            return
        try:
            if event == "compile":
                source, filename = args  # the source arrives as bytes (an AST compile has no file name here)
                if type(source) in (str, bytes) and type(filename) is str:
                    h = digest_(source if type(source) is str else source.decode("utf-8", "surrogateescape"))
                    old = files.get(filename)
                    # a name compiled from two texts is never trusted again (nor is code compiled under it before)
                    files[filename] = h if old is None or old == h else "(recompiled)"
            elif event in process:
                record("process", event, _process_detail(event, args))
            else:
                record("tamper", event, "")
        except Exception:  # noqa: S110 - a hook must never fail the operation it watches
            pass

    return hook


def _trust(package: str, files: dict, given: frozenset):
    """``trusted(code)``: whether code may call a declared function (the package's own, or a handed-out cell)."""
    inside = package.rstrip("/") + "/"
    ours = inside + "course/"

    def trusted(code) -> bool:
        name = code.co_filename
        if name.startswith(inside) and not name.startswith(ours):
            return True
        return files.get(name) in given

    return trusted


def _wrapper(original, label: str, record, trusted, files: dict):
    getframe = sys._getframe

    def wrapper(*args, **kwargs):
        frame = getframe(1)
        code = frame.f_code
        if not trusted(code):
            record("call", label, files.get(code.co_filename, code.co_filename), frame.f_lineno)
        return original(*args, **kwargs)

    for attr in ("__module__", "__name__", "__qualname__", "__doc__"):
        setattr(wrapper, attr, getattr(original, attr, None))
    try:
        import inspect  # start-up: only to keep help() and signature() right for the wrapped functions

        wrapper.__signature__ = inspect.signature(original)
    except (TypeError, ValueError):
        pass
    return wrapper


def _replace_everywhere(original, wrapper) -> int:
    """Put ``wrapper`` in place of ``original`` in every loaded package module and its classes."""
    n = 0
    for name, mod in list(sys.modules.items()):
        if (
            mod is None
            or not (name == "quadgait" or name.startswith("quadgait."))
            or name.startswith("quadgait.course")
        ):
            continue
        for key, value in list(vars(mod).items()):
            if value is original:
                setattr(mod, key, wrapper)
                n += 1
            elif isinstance(value, type) and str(getattr(value, "__module__", "")).startswith("quadgait"):
                for k, v in list(vars(value).items()):
                    if v is original:
                        setattr(value, k, wrapper)
                        n += 1
    return n


def _resolve(module: str, qualname: str):
    import importlib  # start-up: arm() runs once per kernel

    owner = importlib.import_module(module)
    *path, name = qualname.split(".")
    for part in path:
        owner = getattr(owner, part)
    value = vars(owner)[name] if isinstance(owner, type) else getattr(owner, name)
    if not callable(value) or isinstance(value, type):
        raise TypeError(f"{module}.{qualname} is not a function (it cannot be watched)")
    return value


def _limits(limits: dict) -> None:
    import resource  # start-up: as in _resolve

    for key, res in (("as", resource.RLIMIT_AS), ("fsize", resource.RLIMIT_FSIZE), ("nofile", resource.RLIMIT_NOFILE)):
        if limits.get(key):
            value = int(limits[key])
            soft, hard = resource.getrlimit(res)
            value = value if hard == resource.RLIM_INFINITY else min(value, hard)
            resource.setrlimit(res, (value, value))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


def arm(config: str) -> None:
    """Arm the kernel for grading (the grader's first cell; see the module docstring). Once per kernel."""
    global _armed
    import json  # start-up: as in _resolve

    from . import seccomp  # start-up: as above

    if _armed:
        raise RuntimeError("the kernel is armed already")
    cfg = json.loads(config)
    sys.dont_write_bytecode = True
    for name in cfg.get("preload", []):
        __import__(name)
    record = _recorder(int(cfg["fd"]))
    files: dict = {}
    given = frozenset(cfg.get("given", []))
    trusted = _trust(cfg["package"], files, given)
    for module, qualname, label in cfg.get("targets", []):
        original = _resolve(module, qualname)
        _replace_everywhere(original, _wrapper(original, label, record, trusted, files))
    sys.addaudithook(_audit_hook(record, files, given))
    _limits(cfg.get("limits", {}))
    if cfg.get("seccomp", True):
        seccomp.forbid_processes()
    _armed = True
    record("armed", "", "")


def answer(request: str) -> str:
    """The grader's question about the student's namespace, answered as plain data (see :mod:`.wire`).

    ``request`` is one of

    - ``{"op": "get", "name": n}``: the variable ``n`` (``{"value": v}``,
      ``{"callable": True}`` for a function, ``{"missing": True}``);
    - ``{"op": "call", "name": n, "args": [...], "kwargs": {...}}``: the
      student's function called (``{"value": result}``);
    - ``{"op": "eval", "expr": e, "data": {...}}``: the grader's expression
      evaluated among the student's names and ``data`` (for answers that are
      not plain data, a SymPy expression say);
    - ``{"op": "exec", "code": c, "name": f}``: a public test run among the
      student's names, compiled as the file ``f`` (``{"value": None}``).

    A student's exception (or the grader's interrupt) is
    ``{"error": [type name, message]}``.
    """
    from IPython import get_ipython  # start-up: only in a kernel

    from . import wire  # start-up: as above

    req = wire.decode(request)
    ns = get_ipython().user_ns
    op, name = req.get("op"), req.get("name")
    if op in ("get", "call") and (not isinstance(name, str) or name not in ns):
        return wire.encode({"missing": True})
    try:
        if op == "get":
            value = ns[name]
            reply = {"callable": True} if callable(value) else {"value": value}
        elif op == "call":
            reply = {"value": ns[name](*req.get("args", ()), **req.get("kwargs", {}))}
        elif op == "eval":
            scope = {**ns, **req.get("data", {})}
            reply = {"value": eval(compile(str(req["expr"]), "<grader>", "eval"), scope)}  # the grader's expression
        elif op == "exec":
            exec(compile(str(req["code"]), str(name), "exec"), dict(ns))  # a public test, on a copy of the names
            reply = {"value": None}
        else:
            reply = {"error": ["ValueError", f"no operation {op!r}"]}
    except BaseException as exc:  # noqa: BLE001 - a student's error (or the grader's interrupt) is the answer
        reply = {"error": [_safe_name(exc), _safe_text(exc)]}
    try:
        return wire.encode(reply)
    except (wire.WireError, RecursionError, ValueError, TypeError) as exc:
        return wire.encode({"error": ["WireError", str(exc)[:200]]})


def _safe_name(exc) -> str:
    name = type.__getattribute__(type(exc), "__name__")
    return name if type(name) is str else "Exception"


def _safe_text(exc) -> str:
    try:
        text = str(exc)
    except BaseException:  # noqa: BLE001 - a student's exception whose text cannot be made
        return ""
    return text[:300] if type(text) is str else ""
