"""One student's kernel, seen from the grader: started in its sandbox, armed, fed cells, asked, killed.

:class:`Kernel` talks to an IPython kernel over the Jupyter protocol (Unix
sockets in the connection folder) and reads the monitor's records from a
pipe. Messages over :data:`MAX_MESSAGE` bytes drop the connection. What a
cell shows (its output channel) is kept as data only, for the executed
notebook the TA's packet shows, and bounded (:func:`output`): text
(streams, ``text/plain``, errors) and PNG images, at most
:data:`MAX_OUTPUT` characters a cell; nothing of it is ever run or decides
a grade. A cell
that outlives its time limit is interrupted (SIGINT); one that ignores the
interrupt for :data:`INTERRUPT_GRACE` seconds ends the kernel, and with it
every process of its sandbox.
"""

from __future__ import annotations

import ast
import contextlib
import json
import os
import re
import signal
import subprocess
import threading
import time
import uuid
from dataclasses import dataclass, field

from . import watch, wire
from .monitor import EXIT_TAMPERED
from .sandbox import Launcher, Paths

#: Seconds a kernel has to start.
START_SECONDS = 60.0
#: Seconds a cell has, after the interrupt, to stop before its kernel is ended.
INTERRUPT_GRACE = 5.0
#: The largest message the grader takes from a kernel, in bytes.
MAX_MESSAGE = wire.MAX_BYTES + (1 << 20)
_ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")
#: The characters of output kept of one cell (text and PNG images in base64 together).
MAX_OUTPUT = 1 << 20
#: Messages of the output channel the grader's socket holds before it drops more (a flood is dropped).
OUTPUT_QUEUE = 200
_BASE64 = re.compile(r"[A-Za-z0-9+/=\s]+")


class KernelGone(RuntimeError):
    """The kernel ended (or was ended) and cannot answer."""


@dataclass
class Outcome:
    """What became of one cell: ``ok``, ``error``, ``timeout`` (interrupted), ``killed`` (ignored the
    interrupt, so the kernel was ended) or ``died`` (the kernel ended by itself)."""

    status: str
    ename: str = ""
    evalue: str = ""
    line: int | None = None
    seconds: float = 0.0
    exit_code: int | None = None
    outputs: list = field(default_factory=list)  # what the cell showed, as a notebook's outputs (:func:`output`)


@dataclass
class Kernel:
    """A kernel in ``launcher`` with the folders ``paths``, armed with the monitor ``config`` (a dict)."""

    launcher: Launcher
    paths: Paths
    config: dict
    records: list = field(default_factory=list)
    tampered: list = field(default_factory=list)

    def __post_init__(self):
        self._proc = self._shell = self._ctx = self._session = self._iopub = None
        self._pid = self._record_fd = None
        self._log = []
        self._killed_by_us = False
        self._watch = None
        self._records_thread = None

    # ------------------------------------------------------------------------------------------- life

    def start(self) -> None:
        """Start, connect and arm the kernel (``KernelGone`` if it does not come up)."""
        import zmq  # start-up: the grader's side of the Jupyter protocol, imported to grade only
        from jupyter_client.session import Session  # start-up: as above

        key = uuid.uuid4().hex
        conn = {"transport": "ipc", "ip": f"{self.launcher.connection_dir(self.paths)}/k", "key": key}
        conn |= {"signature_scheme": "hmac-sha256", "kernel_name": "quadgait"}
        conn |= {f"{n}_port": i + 1 for i, n in enumerate(("shell", "iopub", "stdin", "control", "hb"))}
        (self.paths.ipc / "kernel.json").write_text(json.dumps(conn))
        rec_r, rec_w = os.pipe()
        self._record_fd = rec_w  # the same number inside: bwrap and Popen pass descriptors as they are
        info_r, info_w = os.pipe() if self.launcher.isolated else (None, None)
        env = self.launcher.environment(self.paths, rec_w)
        program = ["-m", "quadgait.course.boot", f"{self.launcher.connection_dir(self.paths)}/kernel.json"]
        cmd = self.launcher.command(self.paths, env, program, info_fd=info_w)
        fds = [fd for fd in (rec_w, info_w) if fd is not None]
        try:
            self._proc = subprocess.Popen(
                cmd, pass_fds=fds, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                env=None if self.launcher.isolated else env, cwd=str(self.paths.home), start_new_session=True,
            )  # fmt: skip
        finally:
            for fd in fds:
                os.close(fd)
        self._stderr_thread = threading.Thread(target=self._read_stderr, daemon=True)
        self._stderr_thread.start()
        self._records_thread = threading.Thread(target=self._read_records, args=(rec_r,), daemon=True)
        self._records_thread.start()
        self._pid = self._read_pid(info_r) if info_r is not None else self._proc.pid
        self._ctx = zmq.Context()
        self._ctx.setsockopt(zmq.MAXMSGSIZE, MAX_MESSAGE)
        self._ctx.setsockopt(zmq.LINGER, 0)
        self._session = Session(key=key.encode(), signature_scheme="hmac-sha256", username="grader")
        self._shell = self._ctx.socket(zmq.DEALER)
        self._shell.connect(f"ipc://{self.paths.ipc / 'k'}-{conn['shell_port']}")
        self._iopub = self._ctx.socket(zmq.SUB)
        self._iopub.setsockopt(zmq.RCVHWM, OUTPUT_QUEUE)
        self._iopub.setsockopt(zmq.SUBSCRIBE, b"")
        self._iopub.connect(f"ipc://{self.paths.ipc / 'k'}-{conn['iopub_port']}")
        self._wait_ready()
        self._watch = watch.watch(self.paths.ipc, watch.CHANGES)
        self._arm()

    def _read_pid(self, fd: int) -> int:
        with os.fdopen(fd, "rb") as fh:
            text = b""
            deadline = time.monotonic() + START_SECONDS
            while time.monotonic() < deadline and b"}" not in text:
                chunk = fh.read1(4096)
                if not chunk:
                    break
                text += chunk
        try:
            return int(json.loads(text.decode())["child-pid"])
        except (ValueError, KeyError):
            self.kill()
            raise KernelGone(f"the sandbox did not start ({self.log_tail()})") from None

    def _read_stderr(self) -> None:
        """The kernel's own error output, its last lines kept (read in pieces: a line without end is bounded)."""
        stream = self._proc.stderr
        while True:
            try:
                piece = stream.readline(4096)
            except (OSError, ValueError):  # closed when the kernel is
                return
            if not piece:
                return
            self._log = (self._log + [piece.decode("utf-8", "replace").rstrip()])[-20:]

    def log_tail(self) -> str:
        lines = [ln for ln in self._log if ln.strip()]
        return lines[-1][:200] if lines else "no message"

    def _read_records(self, fd: int) -> None:
        """The monitor's records: lines of known kinds only, each kept once (a flood of other lines is dropped,
        and lines of a known kind cannot push out others: every one of them is a finding against the notebook)."""
        labels = {t[2] for t in self.config.get("targets", [])}
        seen = set()
        with os.fdopen(fd, "rb") as fh:
            while True:
                raw = fh.readline(4096)
                if not raw:
                    return
                rec = raw.decode("utf-8", "replace").rstrip("\n").split("\t")
                kind = rec[0]
                ok = (kind == "call" and len(rec) == 4 and rec[1] in labels) or (
                    kind in ("process", "tamper", "armed") and len(rec) == 3
                )
                key = tuple(rec[:2])
                if ok and tuple(rec) not in seen and sum(1 for k in seen if k[:2] == key) < 20:
                    seen.add(tuple(rec))
                    self.records.append(rec)

    def _send(self, msg_type: str, content: dict) -> str:
        return self._session.send(self._shell, msg_type, content)["header"]["msg_id"]

    def _reply(self, msg_ids, timeout: float):
        """The first shell reply to one of ``msg_ids`` within ``timeout`` seconds (``None`` if none comes).

        Replies to other requests (a ``kernel_info_request`` asked again while the kernel started) are dropped.
        """
        msg_ids = {msg_ids} if isinstance(msg_ids, str) else set(msg_ids)
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            if not self._shell.poll(max(0, int(left * 1000))):
                return None
            try:
                _, msg = self._session.recv(self._shell)
            except Exception:  # noqa: BLE001, S112 - a message the session cannot read (bad signature): dropped
                continue
            if msg is not None and msg.get("parent_header", {}).get("msg_id") in msg_ids:
                return msg

    def _wait_ready(self) -> None:
        deadline, asked = time.monotonic() + START_SECONDS, []
        while time.monotonic() < deadline:  # kernel_info is asked again until the kernel's socket is up
            if self._proc.poll() is not None:
                raise KernelGone(f"the kernel did not start ({self.log_tail()})")
            asked.append(self._send("kernel_info_request", {}))
            if self._reply(asked, 0.5) is not None:
                return
        self.kill()
        raise KernelGone("the kernel did not start within a minute")

    def _arm(self) -> None:
        config = json.dumps({**self.config, "fd": self._record_fd})
        out = self.run(f"import quadgait.course.monitor as _m\n_m.arm({config!r})\ndel _m\n", START_SECONDS)
        deadline = time.monotonic() + 10
        while out.status == "ok" and not self._armed() and time.monotonic() < deadline:
            time.sleep(0.02)
        if out.status != "ok" or not self._armed():
            self.kill()
            raise KernelGone(f"the kernel could not be armed ({out.ename}: {out.evalue or self.log_tail()})")

    def _armed(self) -> bool:
        return any(r[0] == "armed" for r in self.records)

    @property
    def alive(self) -> bool:
        return self._proc is not None and self._proc.poll() is None

    def kill(self) -> None:
        """End the kernel and every process of its sandbox (or, without one, of its session)."""
        if self._proc is None:
            return
        for target in (self._pid, self._proc.pid):
            if target:
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.kill(target, signal.SIGKILL)
        if not self.launcher.isolated:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(self._proc.pid, signal.SIGKILL)
        with contextlib.suppress(subprocess.TimeoutExpired):
            self._proc.wait(timeout=10)

    def close(self) -> None:
        self.kill()
        if self._shell is not None:
            self._shell.close(linger=0)
        if self._iopub is not None:
            self._iopub.close(linger=0)
        if self._proc is not None and self._proc.stderr is not None:
            self._stderr_thread.join(timeout=5)
            self._proc.stderr.close()
        if self._watch is not None:
            self._watch.close()
        if self._ctx is not None:
            self._ctx.destroy(linger=0)
        if self._records_thread is not None:
            self._records_thread.join(timeout=5)

    # -------------------------------------------------------------------------------------- running

    def _check_folder(self) -> None:
        """A write into the connection folder after start-up (filling the grader's disk) ends the kernel."""
        events = self._watch.events() if self._watch is not None else []
        if events and self.alive:
            self.tampered.append(f"wrote into the grader's connection folder ({events[0][1]!r})")
            self.kill()

    def _request(self, code: str, timeout: float, user_expressions=None, silent=False) -> tuple[dict | None, Outcome]:
        if not self.alive:
            raise KernelGone("the kernel has ended")
        self._killed_by_us = False
        start = time.monotonic()
        content = {"code": code, "silent": silent, "store_history": not silent, "allow_stdin": False}
        content |= {"user_expressions": user_expressions or {}, "stop_on_error": False}
        msg_id = self._send("execute_request", content)
        deadline, interrupted, shown = start + timeout, None, Shown()
        while True:
            self._check_folder()
            self._outputs(msg_id, shown)
            if not self.alive:
                code_ = self._proc.returncode
                status = "killed" if self._killed_by_us else "died"
                return None, Outcome(status, seconds=time.monotonic() - start, exit_code=code_, outputs=shown.outputs)
            msg = self._reply(msg_id, 0.1)
            if msg is not None:
                content = msg["content"]
                out = _outcome(content, time.monotonic() - start)
                if interrupted is not None:
                    out.status = "timeout"
                self._outputs(msg_id, shown, until_idle=0.0 if silent else 0.5)  # a question of the grader's shows
                # nothing: what is queued is read (and dropped), without waiting
                out.outputs = shown.outputs
                return content, out
            now = time.monotonic()
            if interrupted is None and now > deadline:
                interrupted = now
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.kill(self._pid, signal.SIGINT)
            elif interrupted is not None and now > interrupted + INTERRUPT_GRACE:
                self._killed_by_us = True
                self.kill()

    def _outputs(self, msg_id: str, shown: Shown, until_idle: float = 0.0) -> None:
        """Read the output channel: what the request ``msg_id`` shows into ``shown`` (the rest is dropped); with
        ``until_idle``, wait up to that many seconds for the kernel to say it is done with the request."""
        end = time.monotonic() + until_idle
        stop = end + 0.2  # a kernel that floods the channel does not keep the grader here
        while self._iopub is not None and time.monotonic() < stop:
            left = end - time.monotonic()
            if not self._iopub.poll(max(0, int(left * 1000))):
                return
            try:
                _, msg = self._session.recv(self._iopub)
            except Exception:  # noqa: BLE001, S112 - a message the session cannot read: dropped
                continue
            if msg is None or msg.get("parent_header", {}).get("msg_id") != msg_id:
                continue
            content = msg.get("content") or {}
            if msg.get("msg_type") == "status" and content.get("execution_state") == "idle":
                return
            shown.add(output(msg.get("msg_type", ""), content))

    def run(self, code: str, timeout: float) -> Outcome:
        """Run one cell with ``timeout`` seconds; a kernel that ends takes the cell with it."""
        _, out = self._request(code, timeout)
        if out.status == "died" and out.exit_code == EXIT_TAMPERED:
            self.tampered.append("closed or replaced the grader's record pipe")
        return out

    def ask(self, request: dict, timeout: float) -> dict:
        """The monitor's :func:`~quadgait.course.monitor.answer` to ``request``, decoded (``KernelGone``, or
        a reply ``{"error": [...]}`` for a call that timed out)."""
        expr = f"__import__('quadgait.course.monitor', fromlist=['answer']).answer({wire.encode(request)!r})"
        content, out = self._request("", timeout, user_expressions={"r": expr}, silent=True)
        if content is None:
            if out.exit_code == EXIT_TAMPERED:
                self.tampered.append("closed or replaced the grader's record pipe")
            raise KernelGone(f"the kernel ended while answering ({out.status})")
        if out.status == "timeout":
            return {"error": ["TimeoutError", f"still running after {timeout:g} s"]}
        result = (content.get("user_expressions") or {}).get("r") or {}
        if result.get("status") != "ok":
            return {"error": [str(result.get("ename", "Error"))[:80], str(result.get("evalue", ""))[:300]]}
        text = (result.get("data") or {}).get("text/plain", "")
        try:
            reply = wire.decode(ast.literal_eval(text)) if len(text) <= MAX_MESSAGE else None
        except (ValueError, SyntaxError, MemoryError, RecursionError, wire.WireError):
            reply = None
        if not isinstance(reply, dict):
            return {"error": ["WireError", "the answer is not plain data"]}
        return reply


@dataclass
class Shown:
    """The outputs of one cell as they come, kept to :data:`MAX_OUTPUT` characters in all."""

    outputs: list = field(default_factory=list)
    size: int = 0
    cut: bool = False

    def add(self, out: dict | None) -> None:
        if out is None or self.cut:
            return
        size = len(json.dumps(out))
        if self.size + size > MAX_OUTPUT or len(self.outputs) >= 1000:
            self.cut = True
            note = f"[the grader kept the first {MAX_OUTPUT // 1024} kB of this cell's output]"
            self.outputs.append({"output_type": "stream", "name": "stderr", "text": note})
            return
        self.size += size
        self.outputs.append(out)


def _text(value) -> str:
    text = "".join(value) if isinstance(value, list) else value
    return _ANSI.sub("", text) if isinstance(text, str) else ""


def output(kind: str, content: dict) -> dict | None:
    """One message of the output channel as a notebook's output: text and PNG images only (``None`` for others).

    A stream keeps its name (``stdout`` or ``stderr``) and text; a result or a display keeps its
    ``text/plain`` and its ``image/png`` (when that is base64), nothing else (no HTML, no script); an error
    keeps its name, value and traceback, without terminal colours.
    """
    if kind == "stream":
        name = content.get("name") if content.get("name") in ("stdout", "stderr") else "stdout"
        return {"output_type": "stream", "name": name, "text": _text(content.get("text"))}
    if kind in ("execute_result", "display_data"):
        data = content.get("data") if isinstance(content.get("data"), dict) else {}
        kept = {"text/plain": _text(data["text/plain"])} if "text/plain" in data else {}
        png = data.get("image/png")
        if isinstance(png, str) and _BASE64.fullmatch(png):
            kept["image/png"] = png
        if not kept:
            return None
        out = {"output_type": kind, "data": kept, "metadata": {}}
        return out | ({"execution_count": None} if kind == "execute_result" else {})
    if kind == "error":
        trace = content.get("traceback") if isinstance(content.get("traceback"), list) else []
        return {"output_type": "error", "ename": _text(content.get("ename"))[:200],
                "evalue": _text(content.get("evalue"))[:2000],
                "traceback": [_text(t) for t in trace[:200]]}  # fmt: skip
    return None


def _outcome(content: dict, seconds: float) -> Outcome:
    if content.get("status") == "ok":
        return Outcome("ok", seconds=seconds)
    ename = str(content.get("ename", "Error"))[:80]
    evalue = _ANSI.sub("", str(content.get("evalue", "")))[:300]
    line = None
    if ename in ("SyntaxError", "IndentationError", "TabError"):
        found = re.search(r"line (\d+)", evalue) or re.search(
            r"line (\d+)", _ANSI.sub("", " ".join(content.get("traceback") or []))
        )
        line = int(found.group(1)) if found else None
    return Outcome("error", ename=ename, evalue=evalue, line=line, seconds=seconds)
