"""A seccomp filter that forbids new processes: what :func:`~quadgait.course.monitor.arm` installs in a kernel.

After :func:`forbid_processes`, no thread of the calling process (and no
thread it starts later) can ``fork``, ``vfork``, ``execve``/``execveat`` or
``clone`` without ``CLONE_THREAD``: each fails with ``EPERM``. ``clone3``
fails with ``ENOSYS``, so that the C library starts threads with ``clone``,
whose flags the filter can read. Threads still start. System calls of any
other ABI than the machine's own (32-bit calls on x86-64, x32) fail with
``EPERM``. A filter cannot be removed: it holds for the life of the process.

The program is classic BPF written out by hand (:func:`program`), for
x86-64 and AArch64.
"""

from __future__ import annotations

import errno
import platform
import struct

# BPF opcodes (linux/bpf_common.h) and seccomp return values (linux/seccomp.h)
_LD_W_ABS, _JEQ, _JGE, _JSET, _RET = 0x20, 0x15, 0x35, 0x45, 0x06
_ALLOW, _ERRNO = 0x7FFF0000, 0x00050000
_CLONE_THREAD = 0x00010000
_X32_BIT = 0x40000000
#: Per machine, the audit architecture and the numbers of fork, vfork, execve, execveat, clone, clone3
#: (``None`` where the system call does not exist).
ARCHES = {
    "x86_64": (0xC000003E, 57, 58, 59, 322, 56, 435),
    "aarch64": (0xC00000B7, None, None, 221, 281, 220, 435),
}


def supported() -> bool:
    """Whether this machine has a filter here (Linux on x86-64 or AArch64)."""
    return platform.system() == "Linux" and platform.machine() in ARCHES


def _ins(code: int, k: int, jt: int = 0, jf: int = 0) -> bytes:
    return struct.pack("=HBBI", code, jt, jf, k)


def program(machine: str | None = None) -> bytes:
    """The filter as a BPF program (``struct sock_filter`` entries) for ``machine`` (default: this one)."""
    arch, fork, vfork, execve, execveat, clone, clone3 = ARCHES[machine or platform.machine()]
    eperm, enosys = _ERRNO | errno.EPERM, _ERRNO | errno.ENOSYS
    refused = [n for n in (fork, vfork, execve, execveat) if n is not None]
    # (opcode, k, jump-if-true label, jump-if-false label); a label names an instruction below
    code = [
        ("ld", 4, None, None),  # seccomp_data.arch
        ("jeq", arch, "nr", "eperm"),  # another ABI (32-bit calls on x86-64): refused
        ("nr:ld", 0, None, None),  # seccomp_data.nr
        ("jge", _X32_BIT, "eperm", "calls"),  # the x32 ABI: refused
    ]
    code += [("calls:jeq" if i == 0 else "jeq", nr, "eperm", None) for i, nr in enumerate(refused)]
    code += [
        ("jeq", clone3, "enosys", None),
        ("jeq", clone, "flags", "allow"),
        ("flags:ld", 16, None, None),  # the low 32 bits of args[0]: clone's flags
        ("jset", _CLONE_THREAD, "allow", "eperm"),  # a thread is allowed, a process is not
        ("eperm:ret", eperm, None, None),
        ("enosys:ret", enosys, None, None),
        ("allow:ret", _ALLOW, None, None),
    ]
    labels = {op.split(":")[0]: i for i, (op, *_) in enumerate(code) if ":" in op}
    ops = {"ld": _LD_W_ABS, "jeq": _JEQ, "jge": _JGE, "jset": _JSET, "ret": _RET}
    out = []
    for i, (op, k, yes, no) in enumerate(code):
        jt = labels[yes] - i - 1 if yes else 0
        jf = labels[no] - i - 1 if no else 0
        out.append(_ins(ops[op.split(":")[-1]], k, jt, jf))
    return b"".join(out)


def forbid_processes() -> None:
    """Install the filter on every thread of this process (``OSError`` if the kernel refuses it)."""
    import ctypes  # start-up: only a kernel being armed needs it

    if not supported():
        raise OSError(errno.ENOSYS, f"no seccomp filter for {platform.system()} on {platform.machine()}")
    libc = ctypes.CDLL(None, use_errno=True)
    prog = program()
    buf = ctypes.create_string_buffer(prog, len(prog))

    class SockFprog(ctypes.Structure):
        _fields_ = [("len", ctypes.c_ushort), ("filter", ctypes.c_void_p)]

    fprog = SockFprog(len(prog) // 8, ctypes.addressof(buf))
    pr_set_no_new_privs, seccomp_set_mode_filter, flag_tsync = 38, 1, 1
    if libc.prctl(pr_set_no_new_privs, 1, 0, 0, 0) != 0:
        raise OSError(ctypes.get_errno(), "prctl(PR_SET_NO_NEW_PRIVS) failed")
    nr_seccomp = {"x86_64": 317, "aarch64": 277}[platform.machine()]
    if libc.syscall(nr_seccomp, seccomp_set_mode_filter, flag_tsync, ctypes.byref(fprog)) != 0:
        raise OSError(ctypes.get_errno(), "seccomp(SECCOMP_SET_MODE_FILTER) failed")
