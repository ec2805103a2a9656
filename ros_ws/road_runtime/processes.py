"""Child processes of ROAD: started tied to their parent, stopped together with a grace period.

Every process ROAD starts (a launcher's nodes, a trainer's simulators, an experiment's trainers, a
benchmark's nodes, the knowledge graph's server) goes through :func:`start_child`: Linux sends it
SIGTERM when its parent dies, so a parent killed without any cleanup (SIGKILL, a crash) never
leaves its children running. :func:`stop_children` is the cleanup when the parent does get to run
it: SIGTERM to all at once, one grace period shared by all, then SIGKILL for whatever is left.
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import time
from collections.abc import Callable, Iterable

PR_SET_PDEATHSIG = 1
"""prctl option: the signal this process gets when its parent thread exits (linux/prctl.h)."""


def _libc():
    try:
        return ctypes.CDLL("libc.so.6", use_errno=True)
    except OSError as exc:
        raise OSError(f"cannot tie child processes to their parent: libc.so.6 is not loadable ({exc})") from exc


def start_child(argv: list[str], **popen_kwargs) -> subprocess.Popen:
    """``subprocess.Popen(argv, **popen_kwargs)`` whose process gets SIGTERM when this one dies.

    SIGTERM, not SIGKILL: every ROAD process stops cleanly on it (nodes destroy themselves, the KG
    server saves its dump) and passes it on to children of its own, which are tied the same way.
    """
    if "preexec_fn" in popen_kwargs:
        raise TypeError("start_child sets preexec_fn itself (the parent-death signal)")
    prctl = _libc().prctl  # loaded here: between fork and exec only async-signal-safe work belongs

    def tie_to_parent() -> None:
        prctl(PR_SET_PDEATHSIG, signal.SIGTERM)

    return subprocess.Popen(argv, preexec_fn=tie_to_parent, **popen_kwargs)


def stop_children(children: Iterable[subprocess.Popen], grace_s: float,
                  on_kill: Callable[[subprocess.Popen], None] | None = None) -> None:
    """SIGTERM every child still running, wait up to ``grace_s`` for all of them together, then
    SIGKILL each one still there (``on_kill(child)`` first, to say so) and reap it."""
    children = list(children)
    for child in children:
        if child.poll() is None:
            child.send_signal(signal.SIGTERM)
    end = time.monotonic() + grace_s
    for child in children:
        try:
            child.wait(timeout=max(0.1, end - time.monotonic()))
        except subprocess.TimeoutExpired:
            if on_kill is not None:
                on_kill(child)
            child.kill()
            child.wait()


def resident_mb(pid: int | None = None) -> float | None:
    """Resident memory of a process [MB] (VmRSS; this process by default), None once it is gone."""
    try:
        with open(f"/proc/{pid or 'self'}/status") as status:
            for line in status:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def child_processes(parent: int | None = None) -> dict[int, str]:
    """The running children of a process (this one by default): pid -> the command line's first
    words (the program's name without its directory). Read from /proc, so it sees children started by any library."""
    parent = parent or os.getpid()
    children = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as stat:
                # The command name is in parentheses and may hold spaces: the parent pid follows its ")".
                ppid = int(stat.read().rsplit(")", 1)[1].split()[1])
            if ppid != parent:
                continue
            with open(f"/proc/{entry}/cmdline", "rb") as cmdline:
                words = [word.decode(errors="replace") for word in cmdline.read().split(b"\0") if word]
        except (OSError, IndexError, ValueError):
            continue  # it ended while we looked
        if words:
            words[0] = os.path.basename(words[0])  # "python", not the interpreter's path on this machine
        children[int(entry)] = " ".join(words[:7])
    return children
