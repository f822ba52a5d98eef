"""Stopping a campaign's LIGGGHTS children when the campaign is interrupted (a SIGINT, SIGTERM or SIGHUP).

A campaign (``dem reference``) runs its (case, seed) runs in threads, each of which starts its LIGGGHTS children
through validation.run.lifecycle.Child: in a session of their own, so a terminal's Ctrl-C reaches this process
only.  On the signal the main thread stops every child of this process (each child's own process group:
SIGTERM, then SIGKILL after a grace time) again and again until the run threads have all returned, so that a
child one of them starts while the others stop is stopped too.  The children are found in /proc (their parent
is this process); the lifecycle's watchdogs (``sh -c ... watchdog PID``) are left to exit by themselves once
their child is gone.  A stopped run ends in a LiggghtsError that its run did not report itself (not
reproducible), so nothing is archived for it.
"""
from __future__ import annotations

import os
import signal
import time
from pathlib import Path


def children(pid: int | None = None) -> list[int]:
    """The pids of the running children of ``pid`` (this process by default), watchdogs excluded."""
    pid = os.getpid() if pid is None else pid
    out = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
            ppid = int(stat[stat.rindex(")") + 2:].split()[1])
            if ppid != pid or stat[stat.rindex(")") + 2] in "ZX":
                continue
            argv = (d / "cmdline").read_bytes().split(b"\0")
        except (OSError, ValueError, IndexError):
            continue                    # gone meanwhile
        if len(argv) > 3 and argv[0] == b"sh" and argv[3] == b"watchdog":
            continue
        out.append(int(d.name))
    return out


def stop_children_until(done, grace_s: float = 2.0, timeout_s: float = 120.0) -> None:
    """Stop this process's children (their process groups: SIGTERM, then SIGKILL once a child has had
    ``grace_s``) until ``done()`` is true (the run threads have returned) or ``timeout_s`` has passed."""
    first_seen: dict[int, float] = {}
    t_end = time.monotonic() + timeout_s
    while not done() and time.monotonic() < t_end:
        now = time.monotonic()
        for pid in children():
            seen = first_seen.setdefault(pid, now)
            try:
                os.killpg(pid, signal.SIGKILL if now - seen >= grace_s else signal.SIGTERM)
            except (ProcessLookupError, PermissionError):
                pass
        time.sleep(0.1)
