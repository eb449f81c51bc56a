"""What the grader runs inside the sandbox, in the student's kernel, before the first of the student's cells.

The grader's first cell calls :func:`arm`, which

- imports what every assignment needs (so that the student's cells start
  from a warm interpreter and the libraries have started their threads);
- sets the kernel's resource limits (memory, file size, open files);
- watches each *declared* package function (the ones a question's answer
  must not call) from inside (:mod:`.instrument`): a call from the
  student's code writes a record to a pipe whose other end only the grader
  reads;
- installs an audit hook (which Python code cannot remove) that records a
  try to start a process, a change of the profile or trace function, a
  walk through the garbage collector's objects, code objects and functions
  made by the student's code, and code loaded from files the notebook
  wrote; that tells the handed-out cells from the student's by the text
  each cell is compiled from; and that reads, before it runs, every piece
  of code that is neither a cell of the notebook nor installed (code a
  library makes from a string, a module the notebook wrote) for the names
  of :data:`RUNTIME_NAMES`;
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

This module imports nothing of the package but :mod:`.wire` and
:mod:`.instrument` until :func:`arm` is called.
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
#: Audit events that make code (recorded when the student's own code, not a library's, makes it).
MAKE_EVENTS = frozenset({"marshal.loads", "code.__new__", "function.__new__"})
#: Files whose opening outside the installed folders loads code without compiling it.
CODE_FILES = (".pyc", ".pyo", ".zip", ".egg", ".whl")
#: Names whose presence in code made at run time (a library's code from a string, a module the notebook wrote) is
#: recorded: what reaches behind the monitor or runs more hidden code.
RUNTIME_NAMES = frozenset(
    """__closure__ __globals__ cell_contents __code__ __wrapped__ __defaults__ __kwdefaults__ f_back f_globals
    f_locals f_builtins gi_frame tb_frame co_consts _getframe _current_frames setprofile settrace getprofile gettrace
    addaudithook get_field get_value __quadgait_watch__ course monitor modules meta_path path_hooks FunctionType
    CodeType CellType marshal ctypes _ctypes gc importlib subprocess threading _thread eval exec compile __import__
    getattr setattr vars __dict__ __builtins__ __subclasses__ __bases__ __mro__ system popen fork""".split()
)
_WATCHED = (
    PROCESS_EVENTS
    | TAMPER_EVENTS
    | MAKE_EVENTS
    | {"compile", "open", "exec", "object.__getattr__", "object.__setattr__", "object.__delattr__"}
)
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
        if line in sent:  # a call in a loop is one record
            return
        if len(sent) < 5000:
            sent.add(line)
        try:
            if fstat(fd).st_ino != ino:
                exit_(EXIT_TAMPERED)
            write(fd, (line + "\n").encode("utf-8", "replace"))
        except OSError:
            exit_(EXIT_TAMPERED)

    return record


def _process_detail(args) -> str:
    """What a process event was about, from its arguments of plain types only (nothing of the student's runs)."""
    words = []
    for a in args:
        if type(a) in (str, bytes):
            words.append(a if type(a) is str else a.decode("utf-8", "replace"))
        elif type(a) in (list, tuple):
            words += [w if type(w) is str else w.decode("utf-8", "replace") for w in a if type(w) in (str, bytes)]
    return " ".join(words)[:200]


class _Hook:
    """The audit hook and its state (see the module docstring); ``self.busy`` keeps it from watching itself."""

    def __init__(self, cfg: dict, record, files: dict, kind, watched: dict):
        self.watched = watched  # id -> a watched function (its code and attributes are the monitor's)
        self.record, self.files, self.kind = record, files, kind
        self.given, self.cells = frozenset(cfg.get("given", [])), frozenset(cfg.get("cells", []))
        self.roots = tuple(r.rstrip("/") + "/" for r in cfg.get("roots", []))
        self.writable = tuple(w.rstrip("/") + "/" for w in cfg.get("writable", []))
        self.getframe = sys._getframe
        self.busy = set()
        import threading  # start-up: as above

        self.ident = threading.get_ident

    def __call__(self, event, args):
        if event not in _WATCHED:
            return
        me = self.ident()
        if me in self.busy:
            return
        self.busy.add(me)
        try:
            self._event(event, args)
        except Exception:  # noqa: S110 - a hook must never fail the operation it watches
            pass
        finally:
            self.busy.discard(me)

    def _event(self, event, args) -> None:
        if event == "compile":
            self._compile(*args)
        elif event == "open":
            path = args[0] if type(args[0]) in (str, bytes) else None
            path = path.decode("utf-8", "replace") if type(path) is bytes else path
            if path and path.endswith(CODE_FILES) and not os.path.abspath(path).startswith(self.roots):  # a file
                self.record("tamper", "loads code from a file", path)
        elif event == "exec":
            self._exec(args[0])
        elif event.startswith("object."):
            if id(args[0]) in self.watched:  # a watched function's code or attributes, read or changed
                reading = event == "object.__getattr__"
                if not reading or (args[1] == "__code__" and self.kind(self.getframe(2).f_code) == "student"):
                    self.record("tamper", f"{'read' if reading else 'changed'} {args[1]} of a declared function", "")
        elif event in PROCESS_EVENTS:
            self.record("process", event, _process_detail(args))
        elif event in MAKE_EVENTS:
            caller = self.getframe(2).f_code  # 0: this method, 1: __call__, 2: who made the code
            if self.kind(caller) == "student":
                self.record("tamper", f"used {event}", "")
        else:
            self.record("tamper", f"used {event}", "")

    def _compile(self, source, filename) -> None:
        # the source arrives as bytes (an AST compile has no file name here, and its text was compiled before)
        if type(source) not in (str, bytes) or type(filename) is not str:
            return
        text = source if type(source) is str else source.decode("utf-8", "surrogateescape")
        h = digest(text)
        old = self.files.get(filename)
        # a name compiled from two texts is never trusted again (nor is code compiled under it before)
        self.files[filename] = h if old is None or old == h else "(recompiled)"
        path = os.path.normpath(filename) if filename.startswith("/") else ""
        if path.startswith(self.writable) and not path.startswith(self.roots) and h not in self.cells:
            self.record("tamper", "runs a file the notebook wrote", filename)

    def _exec(self, code) -> None:
        """Code about to run that is neither a cell of the notebook nor installed: what does it use?"""
        if type(code) is not _CODE:
            return
        name = code.co_filename
        if name.startswith(self.roots) or self.files.get(name) in self.cells or self.files.get(name) in self.given:
            return
        if code.co_names == ("__import__", "answer") and code.co_consts[:1] == ("quadgait.course.monitor",):
            return  # the grader's own question (kernel.Kernel.ask)
        used = _names(code) & RUNTIME_NAMES
        if used:
            self.record("tamper", f"made code at run time that uses {', '.join(sorted(used))}", name)


_CODE = type(_recorder.__code__)


def _names(code, depth: int = 0) -> set:
    """The names a code object and the code objects it holds use (globals, attributes, imported modules)."""
    out = set(code.co_names)
    if depth < 30:
        for c in code.co_consts:
            if type(c) is _CODE:
                out |= _names(c, depth + 1)
    return out


def _watcher(record, files: dict, kind, registry: dict):
    """The function a watched package function calls first (:mod:`.instrument`), and the one a watched module
    attribute calls when it is read."""
    from .instrument import trust  # start-up: only in an armed kernel

    allowed, getframe = trust(kind), sys._getframe

    def blame(label: str, frame) -> None:
        code = frame.f_code
        record("call", label, files.get(code.co_filename, code.co_filename), frame.f_lineno)

    def watch(label: str) -> None:
        name = registry.get(label)
        if name is not None:
            ok, frame = allowed(getframe(2), name)  # 0: here, 1: the watched function, 2: its caller
            if not ok:
                blame(label, frame)

    def read(name: str, value) -> None:
        frame = getframe(2)  # 0: here, 1: the module's __getattribute__, 2: the code that reads the attribute
        label = registry.get(("attribute", name))
        if label is not None and kind(frame.f_code) == "student":
            blame(label, frame)

    return watch, read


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
    """Arm the kernel for grading (the grader's first cell; see the module docstring). Once per kernel.

    ``config`` (JSON) has ``fd`` (the record pipe), ``package`` (the package's folder), ``targets``
    (``[module, qualified name, label]``), ``given`` (digests of the handed-out cells and public tests),
    ``cells`` (digests of all the notebook's cells, as written and as IPython compiles them), ``roots``
    (the read-only folders of installed code), ``writable`` (the notebook's own folders), ``preload``,
    ``limits`` and ``seccomp``.
    """
    global _armed
    import json  # start-up: as in _resolve

    from . import instrument, seccomp  # start-up: as above

    if _armed:
        raise RuntimeError("the kernel is armed already")
    cfg = json.loads(config)
    sys.dont_write_bytecode = True
    for name in cfg.get("preload", []):
        __import__(name)
    record = _recorder(int(cfg["fd"]))
    files: dict = {}
    given = frozenset(cfg.get("given", []))
    kind = instrument.frame_kinds(cfg["package"], tuple(cfg.get("roots", [])), files, given)
    registry: dict = {}
    hook, read = _watcher(record, files, kind, registry)
    watched, by_module = {}, {}
    for module, qualname, label in cfg.get("targets", []):
        fn = _resolve(module, qualname)
        if instrument.watchable(fn):
            registry[label] = fn.__name__
            inner = instrument.watch(fn, label, hook)
            watched[id(inner)] = inner
            watched[id(fn)] = fn
        else:  # a compiled kernel: watched where the student's code fetches it
            registry[("attribute", qualname)] = label
            by_module.setdefault(module, {})[qualname] = label
    for module, names in by_module.items():
        instrument.watch_access(sys.modules[module], names, read)
    sys.addaudithook(_Hook(cfg, record, files, kind, watched))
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
