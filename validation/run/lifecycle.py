"""Child processes and temporary folders that never outlive the harness.

Every child the harness starts (a scene worker, LIGGGHTS, mpirun, the library-loop child) is started with
``spawn``: in a session of its own (so a terminal's Ctrl-C reaches the harness only, which then stops its
children itself), with the kernel's parent-death signal set (Linux prctl PR_SET_PDEATHSIG: SIGKILL when the
parent dies, even by SIGKILL), and with a watchdog that kills the child's whole process group when the
parent's end of a pipe closes (mpirun's ranks do not inherit a parent-death signal; the group kill reaches
them).  Temporary folders carry the creating process's id in their name (``.tmp-<pid>-...``), so a later
start can sweep the folders of processes that no longer exist.
"""
from __future__ import annotations

import ctypes
import os
import re
import shutil
import signal
import subprocess
import tempfile
import threading
import time
from pathlib import Path

_PR_SET_PDEATHSIG = 1
_TMP_NAME = re.compile(r"^\.tmp-(\d+)-")
_PID_MAX = 4_194_304          # the kernel's largest pid_max
#: Exit status of an interrupted run, by signal (128 + the signal number, as a shell reports it).
SIGNAL_EXIT = {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGHUP: 129}


class Interrupted(BaseException):
    """Raised in the main thread by a SIGINT, SIGTERM or SIGHUP handler (a BaseException, so that no
    ``except Exception`` of a runner swallows it)."""

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(signal.Signals(signum).name)

    @property
    def exit_status(self) -> int:
        return SIGNAL_EXIT.get(self.signum, 128 + self.signum)


def _raise_interrupted(signum, _frame):
    raise Interrupted(signum)


def install_signal_handlers():
    """SIGINT, SIGTERM and SIGHUP raise Interrupted in the main thread; returns the previous handlers."""
    return {s: signal.signal(s, _raise_interrupted) for s in SIGNAL_EXIT}


def restore_signal_handlers(previous: dict):
    for s, h in previous.items():
        signal.signal(s, h)


class signals_blocked:
    """SIGINT, SIGTERM and SIGHUP wait (pending) while the block runs: for cleanup that a second signal
    must not cut short, and for the last writes of a run.  On leaving, a pending signal is delivered (its
    handler raises Interrupted), or with ``collect=True`` taken off and kept in ``caught`` (the caller
    decides).  A no-op outside the main thread."""

    def __init__(self, collect: bool = False):
        self.collect = collect
        self.caught: list[int] = []

    def __enter__(self):
        self._on = threading.current_thread() is threading.main_thread()
        if self._on:
            signal.pthread_sigmask(signal.SIG_BLOCK, list(SIGNAL_EXIT))
        return self

    def __exit__(self, *exc):
        if self._on:
            if self.collect:
                while True:
                    info = signal.sigtimedwait(list(SIGNAL_EXIT), 0)
                    if info is None:
                        break
                    self.caught.append(info.si_signo)
            signal.pthread_sigmask(signal.SIG_UNBLOCK, list(SIGNAL_EXIT))
        return False


def _libc():
    try:
        return ctypes.CDLL(None, use_errno=True)
    except OSError:
        return None


_LIBC = _libc()


def _child_setup():
    """Runs in the child between fork and exec: die with the parent."""
    if _LIBC is not None:
        _LIBC.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    # the parent may have blocked or ignored signals; the child starts clean
    for s in SIGNAL_EXIT:
        signal.signal(s, signal.SIG_DFL)


#: The watchdog: waits on its stdin (the parent's pipe); EOF without "done" means the parent died, so it
#: kills the child's process group.  A shell, so that it costs nothing to start.
_WATCHDOG = 'read -r line; [ "$line" = done ] || kill -KILL -- "-$1" 2>/dev/null; exit 0'


#: util-linux's setpriv sets the parent-death signal and then execs the command, so no Python code runs
#: between fork and exec (a preexec_fn is unsafe in a process with threads); the fallback is the prctl call.
_SETPRIV = shutil.which("setpriv")


class Child:
    """A child process in its own process group, bound to this process's life (see module docstring)."""

    def __init__(self, cmd, **popen_kw):
        popen_kw.setdefault("stdin", subprocess.DEVNULL)
        if _SETPRIV:
            self.proc = subprocess.Popen([_SETPRIV, "--pdeathsig", "KILL", "--", *cmd], start_new_session=True,
                                         **popen_kw)
        else:
            self.proc = subprocess.Popen(cmd, start_new_session=True, preexec_fn=_child_setup, **popen_kw)
        self.pid = self.proc.pid
        try:
            self._dog = subprocess.Popen(["sh", "-c", _WATCHDOG, "watchdog", str(self.pid)], stdin=subprocess.PIPE,
                                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                         start_new_session=True)
        except OSError:
            self._dog = None

    #: After the child is reaped: its CPU seconds (user + system, with every descendant it waited for, such as
    #: mpirun's ranks) and its peak resident set, MB (the largest single process of them), from wait4(2).
    cpu_s: float | None = None
    peak_rss_mb: float | None = None

    def poll(self):
        if self.proc.returncode is None:
            self._reap(os.WNOHANG)
        return self.proc.returncode

    def _reap(self, flags: int) -> bool:
        try:
            pid, status, ru = os.wait4(self.pid, flags)
        except ChildProcessError:        # reaped elsewhere: Popen's own bookkeeping has the status
            self.proc.poll()
            return self.proc.returncode is not None
        if pid == 0:
            return False
        self.proc.returncode = os.waitstatus_to_exitcode(status)
        self.cpu_s = ru.ru_utime + ru.ru_stime
        self.peak_rss_mb = ru.ru_maxrss / 1024.0       # Linux: kB
        return True

    def wait(self, timeout=None):
        """Like Popen.wait (TimeoutExpired after ``timeout`` s), recording cpu_s and peak_rss_mb."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while self.proc.returncode is None and not self._reap(os.WNOHANG):
            if deadline is not None and time.monotonic() >= deadline:
                raise subprocess.TimeoutExpired(self.proc.args, timeout)
            time.sleep(0.02 if deadline is None else min(0.02, max(0.0, deadline - time.monotonic())))
        self._release()
        return self.proc.returncode

    def signal_group(self, sig: int):
        try:
            os.killpg(self.pid, sig)
        except (ProcessLookupError, PermissionError):
            pass

    def kill(self, grace_s: float = 0.0):
        """Stop the whole process group: SIGTERM and up to grace_s to finish, then SIGKILL."""
        if grace_s > 0 and self.proc.poll() is None:
            self.signal_group(signal.SIGTERM)
            try:
                self.proc.wait(grace_s)
            except subprocess.TimeoutExpired:
                pass
        self.signal_group(signal.SIGKILL)      # the group: mpirun's ranks, a worker's leftovers
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            pass
        self._release()

    def _release(self):
        """The child is gone: tell the watchdog so (it then exits without killing anything)."""
        if self._dog is not None:
            try:
                self._dog.stdin.write(b"done\n")
                self._dog.stdin.close()
            except (BrokenPipeError, OSError):
                pass
            try:
                self._dog.wait(5)
            except subprocess.TimeoutExpired:
                self._dog.kill()
            self._dog = None


def make_temp_dir(parent: Path, label: str = "") -> Path:
    """A temporary folder under parent named .tmp-<pid>-<label>-..., swept by ``sweep_stale`` once this
    process is gone."""
    parent = Path(parent)
    parent.mkdir(parents=True, exist_ok=True)
    return Path(tempfile.mkdtemp(prefix=f".tmp-{os.getpid()}-{label}{'-' if label else ''}", dir=parent))


def _alive(pid: int) -> bool:
    """Whether pid is a running process (a zombie, dead but not yet reaped, is not)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        return stat[stat.rindex(")") + 2] not in "ZX"
    except (OSError, ValueError, IndexError):
        return True


def sweep_stale(*parents: Path) -> list[Path]:
    """Remove the .tmp-<pid>-* folders under parents whose creating process no longer exists."""
    removed = []
    for parent in parents:
        try:
            entries = list(Path(parent).iterdir())
        except OSError:
            continue
        for p in entries:
            m = _TMP_NAME.match(p.name)
            if not m or int(m.group(1)) > _PID_MAX:      # not a folder named by this module
                continue
            if p.is_dir() and not p.is_symlink() and not _alive(int(m.group(1))):
                shutil.rmtree(p, ignore_errors=True)
                removed.append(p)
    return removed
