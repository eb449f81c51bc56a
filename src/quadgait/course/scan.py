"""A static reading of a submission's own cells: the constructs that could hide a call from the grader.

The monitor in the kernel sees every call of a declared package function
made the ordinary ways: directly, through an alias, a ``from ... import``,
``getattr`` with a written-out name, a thread, a helper of the student's.
What it cannot see is code that reaches behind it (its wrappers' closures,
frames, the garbage collector), code built from text (``eval``, ``exec``,
``compile``, ``timeit``, a pickle), code the notebook writes to a file and
imports, or a process. :func:`scan` finds those constructs in the cells the
student wrote (the handed-out cells are not read), and each
:class:`Finding` takes the points of every question that declares package
functions its answer must not call.

The reading follows IPython's own transformation of a cell (``%`` and
``!`` lines become calls), so a magic is seen as what it runs. It is a
list of known constructs, not a proof: it does not know every library
function that runs code from a string.
"""

from __future__ import annotations

import ast
import functools
import importlib.util
import sys
from dataclasses import dataclass

#: Modules whose import is flagged, by top-level name (ways to reach behind the monitor or to run text).
DENIED_MODULES = frozenset(
    """importlib imp ctypes _ctypes cffi gc inspect marshal pickle _pickle cPickle dill cloudpickle
    copyreg shelve joblib subprocess _posixsubprocess multiprocessing threading _thread concurrent runpy
    builtins code codeop pty pdb bdb trace timeit doctest cProfile profile _lsprof tracemalloc faulthandler
    zipimport pkgutil site sitecustomize py_compile compileall unittest posix _signal atexit _imp
    _frozen_importlib _frozen_importlib_external _io _operator operator copy_reg otter asyncio weakref sched
    _asyncio _weakref""".split()
)
#: Package modules whose import is flagged (the grader's own).
DENIED_PACKAGE = ("quadgait.course", "quadgait.assignments")  # the second, an alias of the first
#: Names whose use is flagged wherever they appear.
DENIED_NAMES = frozenset({"eval", "exec", "compile", "__import__", "breakpoint", "vars", "__builtins__", "__loader__",
                          "__spec__", "get_ipython"})  # fmt: skip
#: Built-ins allowed only as a direct call with a written-out attribute name.
ATTRIBUTE_BUILTINS = frozenset({"getattr", "setattr", "delattr"})
#: Attributes whose use is flagged (``x.__globals__``, ``getattr(x, "__globals__")``).
DENIED_ATTRIBUTES = frozenset(
    """__closure__ __code__ __globals__ __builtins__ __wrapped__ __defaults__ __kwdefaults__ __subclasses__
    __bases__ __base__ __mro__ __getattribute__ __loader__ __spec__ __func__ __reduce__ __reduce_ex__
    __dict__ __import__ cell_contents f_back f_globals f_locals f_builtins f_code f_trace gi_frame gi_code
    cr_frame cr_code ag_frame ag_code tb_frame tb_next co_consts co_code co_names setprofile settrace
    getprofile gettrace _getframe _current_frames addaudithook audit modules meta_path path_hooks
    path_importer_cache system popen fork forkpty execv execve execl execle execlp execlpe execvp execvpe
    spawnl spawnle spawnlp spawnlpe spawnv spawnve spawnvp spawnvpe posix_spawn posix_spawnp startfile
    exec_module load_module reload run_cell run_code run_line_magic run_cell_magic system_piped getoutput
    attrgetter methodcaller eval sympify parse_expr read_pickle to_pickle setitimer alarm set_wakeup_fd
    call_soon call_later call_at call_soon_threadsafe add_done_callback run_in_executor FunctionType CodeType
    LambdaType CellType MethodType get_field get_value Formatter course monitor answer __setattr__ __delattr__
    __class__""".split()
)
#: IPython magics allowed (``%matplotlib``, ``%config``, help with ``?``, and ``%time``/``%timeit``, whose code is
#: read as a cell's).
MAGICS = frozenset({"matplotlib", "config", "time", "timeit", "pinfo", "pinfo2", "pdoc", "pdef", "psource"})
#: The magics among them that run code.
TIMING = frozenset({"time", "timeit"})


@dataclass(frozen=True)
class Finding:
    """A construct in cell ``cell`` (its index in the notebook) at line ``line`` of that cell."""

    cell: int
    line: int
    what: str

    def __str__(self):
        return f"cell {self.cell + 1}, line {self.line}: {self.what}"


def scan(cells) -> list[Finding]:
    """The findings in ``cells``, pairs ``(index in the notebook, source)`` of the student's own cells."""
    out = []
    for index, source in cells:
        out += scan_cell(source, index)
    return out


def scan_source(source: str, cell: int = 0) -> list[Finding]:
    """The findings in Python text compiled at run time (no IPython syntax; none for text that does not parse)."""
    try:
        tree = ast.parse(source)
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        return []
    finder = _Finder(cell)
    finder.visit(tree)
    return finder.found


def scan_cell(source: str, cell: int = 0) -> list[Finding]:
    """The findings in one cell (none for a cell that does not parse: it cannot run)."""
    tree = _parse(source)
    if tree is None:
        return []
    finder = _Finder(cell)
    finder.visit(tree)
    return finder.found


@functools.cache
def _transformer():
    from IPython.core.inputtransformer2 import TransformerManager  # start-up: only to grade

    return TransformerManager()


def transformed(source: str) -> str:
    """A cell's text as IPython compiles it (``%`` and ``!`` lines made calls); the text itself if that fails."""
    try:
        return _transformer().transform_cell(source)
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        return source


def _parse(source: str):
    try:
        return ast.parse(transformed(source))
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        return None


@functools.cache
def _installed(top: str) -> bool:
    if top in sys.stdlib_module_names or top in sys.builtin_module_names:
        return True
    try:
        return importlib.util.find_spec(top) is not None
    except (ImportError, ValueError):
        return False


@functools.cache
def _is_module(name: str) -> bool:
    """Whether ``from a import b`` names a module ``a.b`` (not a function of ``a``); nothing is imported to tell."""
    if name.rpartition(".")[0] not in sys.modules:
        return False
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError, AttributeError):
        return False


class _Finder(ast.NodeVisitor):
    def __init__(self, cell: int):
        self.cell, self.found = cell, []
        self._allowed_calls: set[int] = set()
        self.modules = {"np", "qg", "sp", "plt", "math", "os", "sys"}  # names of modules: the usual ones, then imported
        self.own: set[str] = set()  # module names the cell itself binds (by import or from a module's attribute)

    def flag(self, node, what: str) -> None:
        self.found.append(Finding(self.cell, getattr(node, "lineno", 1), what))

    def _module(self, node, name: str) -> None:
        top = name.split(".")[0]
        if top in DENIED_MODULES:
            self.flag(node, f"imports {name}")
        elif any(name == p or name.startswith(p + ".") for p in DENIED_PACKAGE):
            self.flag(node, f"imports the grader's own module {name}")
        elif not _installed(top):
            self.flag(node, f"imports {name}, which is not an installed module (a file the notebook wrote?)")

    def visit_Import(self, node):
        for alias in node.names:
            self._module(node, alias.name)
            self.modules.add(alias.asname or alias.name.split(".")[0])
            self.own.add(alias.asname or alias.name.split(".")[0])

    def visit_ImportFrom(self, node):
        if node.level:
            self.flag(node, "a relative import")
        elif node.module:
            self._module(node, node.module)
            bound = {a.asname or a.name for a in node.names if _is_module(f"{node.module}.{a.name}")}
            self.modules |= bound
            self.own |= bound
            for alias in node.names:
                if alias.name in DENIED_ATTRIBUTES or alias.name in DENIED_NAMES:
                    self.flag(node, f"imports {alias.name} from {node.module}")
                elif node.module in ("quadgait", "quadgait.__init__") and alias.name in ("course", "assignments"):
                    self.flag(node, f"imports the grader's own module quadgait.{alias.name}")

    def visit_Name(self, node):
        if node.id in DENIED_NAMES and id(node) not in self._allowed_calls:
            self.flag(node, f"uses {node.id}")
        elif node.id in ATTRIBUTE_BUILTINS and id(node) not in self._allowed_calls:
            self.flag(node, f"uses {node.id} other than with a written-out attribute name")

    def visit_Attribute(self, node):
        if node.attr in DENIED_ATTRIBUTES:
            self.flag(node, f"uses .{node.attr}")
        self.generic_visit(node)

    def _rooted(self, node) -> bool:
        """Whether ``node`` is a module's name or an attribute (of an attribute...) of one."""
        while isinstance(node, ast.Attribute):
            node = node.value
        return isinstance(node, ast.Name) and node.id in self.modules

    def _store(self, target) -> None:
        """An assignment (or deletion) of an attribute of a module or of its contents: a library patched."""
        if isinstance(target, ast.Attribute) and self._rooted(target.value):
            self.flag(target, f"changes {ast.unparse(target)}, an attribute of a module")
        elif isinstance(target, ast.Name) and target.id in self.modules and target.id not in self.own:
            self.flag(target, f"gives the module name {target.id} another value")
        elif isinstance(target, (ast.Tuple, ast.List)):
            for t in target.elts:
                self._store(t)

    def visit_Assign(self, node):
        for t in node.targets:
            self._store(t)
            if isinstance(t, ast.Name) and self._rooted(node.value):  # m = qg.stability: m is a module too
                self.modules.add(t.id)
                self.own.add(t.id)
        self.generic_visit(node)

    def visit_Constant(self, node):
        if isinstance(node.value, str) and "__quadgait" in node.value:
            self.flag(node, "names the grader's monitor")

    def visit_AugAssign(self, node):
        self._store(node.target)
        self.generic_visit(node)

    def visit_Delete(self, node):
        for t in node.targets:
            self._store(t)
        self.generic_visit(node)

    def visit_FunctionDef(self, node):
        if node.name == "__del__":  # runs whenever the object is collected: in a handed-out cell, say
            self.flag(node, "defines __del__, which runs code at a moment the grader does not choose")
        self.generic_visit(node)

    visit_AsyncFunctionDef = visit_FunctionDef

    def visit_keyword(self, node):
        if node.arg == "allow_pickle" and not (isinstance(node.value, ast.Constant) and node.value.value is False):
            self.flag(node, "loads a pickle (allow_pickle)")
        self.generic_visit(node)

    def visit_Call(self, node):
        func = node.func
        if isinstance(func, ast.Attribute) and func.attr == "signal" and len(node.args) >= 2:
            handler = node.args[1]
            plain = isinstance(handler, ast.Attribute) and handler.attr in ("SIG_IGN", "SIG_DFL", "default_int_handler")
            if not plain:  # a handler of the student's runs at any moment, in a handed-out cell too
                self.flag(node, "installs a signal handler of its own")
        if (
            isinstance(func, ast.Name)
            and func.id in ("setattr", "delattr")
            and node.args
            and self._rooted(node.args[0])
        ):
            self.flag(node, f"uses {func.id} on a module")
        if isinstance(func, ast.Name) and func.id in ATTRIBUTE_BUILTINS:
            name = node.args[1] if len(node.args) >= 2 else None
            if isinstance(name, ast.Constant) and isinstance(name.value, str):
                self._allowed_calls.add(id(func))
                if name.value in DENIED_ATTRIBUTES:
                    self.flag(node, f"uses {func.id}(..., {name.value!r})")
        elif self._magic(node):
            return
        self.generic_visit(node)

    def _magic(self, node) -> bool:
        """``get_ipython().run_line_magic(name, line)`` / ``run_cell_magic(name, line, body)`` of an allowed magic:
        its code is read as a cell's, and the call itself is not flagged."""
        func = node.func
        if not (isinstance(func, ast.Attribute) and func.attr in ("run_line_magic", "run_cell_magic")):
            return False
        inner = func.value
        if not (isinstance(inner, ast.Call) and isinstance(inner.func, ast.Name) and inner.func.id == "get_ipython"):
            return False
        args = node.args
        if not args or not all(isinstance(a, ast.Constant) and isinstance(a.value, str) for a in args):
            return False
        name = args[0].value
        if name not in MAGICS:
            self.flag(node, f"runs the magic %{name}")
            return True
        if name not in TIMING:
            return True
        code = args[-1].value  # %time's line, or the body of %%time
        words = code.split()
        while name == "timeit" and words and words[0].startswith("-"):  # %timeit's options: -n 10 -r 3 ...
            words = words[2:] if words[0] in ("-n", "-r", "-p") else words[1:]
        code = " ".join(words) if name == "timeit" and "\n" not in code else code
        if _parse(code) is None:
            self.flag(node, f"runs %{name} on code the grader cannot read")
        for f in scan_cell(code, self.cell):
            self.found.append(Finding(self.cell, node.lineno, f.what))
        return True
