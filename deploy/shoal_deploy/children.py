# SPDX-License-Identifier: Apache-2.0
"""Child processes of the launchers: started so that none outlives its
parent, watched while they run, and stopped in steps.

A child gets PR_SET_PDEATHSIG (SIGTERM when its parent dies, even by
SIGKILL), its own process group (a Ctrl-C on the terminal reaches only the
parent, which passes it on) and its output in a log file, also echoed to
the terminal when asked. Stopping is in steps: a signal (SIGINT asks a shoal
process to end its run and write what it has, SIGTERM to leave), a grace
period to end by itself, then SIGKILL; every process is reaped.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def die_with_parent() -> None:
    """preexec_fn: the child gets SIGTERM when its parent dies."""
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)


def describe_exit(returncode: int | None) -> str:
    """'running', 'exit status N' or 'killed by SIGNAME' (Popen's returncode)."""
    if returncode is None:
        return "running"
    if returncode < 0:
        try:
            return f"killed by {signal.Signals(-returncode).name}"
        except ValueError:
            return f"killed by signal {-returncode}"
    return f"exit status {returncode}"


def tee(src, sinks) -> None:
    """Copies a child's output byte-wise (progress lines use '\\r') to sinks."""
    fd = src.fileno()
    while True:
        try:
            chunk = os.read(fd, 65536)
        except OSError:
            break
        if not chunk:
            break
        for sink in sinks:
            try:
                sink.write(chunk)
                sink.flush()
            except (OSError, ValueError):
                pass
    src.close()


@dataclass
class Child:
    """One process the launcher runs, across its restarts."""
    name: str
    argv: list[str]
    log_path: Path
    proc: subprocess.Popen | None = None
    tee_threads: list[threading.Thread] = field(default_factory=list)
    reported: bool = False
    respawnable: bool = False
    respawns: int = 0                 # times started again
    respawn_at: float | None = None   # monotonic time of the next start
    exits: list[str] = field(default_factory=list)  # how earlier processes ended
    cpu_s: float = 0.0         # CPU time (user + system) of this process so far
    cpu_before_s: float = 0.0  # of its earlier incarnations (respawns)
    peak_rss_kb: int = 0       # the largest resident set seen (VmHWM), any incarnation

    def start(self, env: dict[str, str], echo: bool, append: bool) -> None:
        """Starts the process, its output into log_path (appended to, for a
        restart) and, with echo, also to this process's stdout and stderr."""
        log = open(self.log_path, "ab" if append else "wb")
        if echo:
            self.proc = subprocess.Popen(self.argv, env=env, stdin=subprocess.DEVNULL,
                                         stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                         preexec_fn=die_with_parent, process_group=0)
            for src, term in ((self.proc.stdout, sys.stdout.buffer),
                              (self.proc.stderr, sys.stderr.buffer)):
                t = threading.Thread(target=tee, args=(src, [log, term]), daemon=True)
                t.start()
                self.tee_threads.append(t)
        else:
            self.proc = subprocess.Popen(self.argv, env=env, stdin=subprocess.DEVNULL,
                                         stdout=log, stderr=subprocess.STDOUT,
                                         preexec_fn=die_with_parent, process_group=0)
            log.close()

    def sample(self) -> None:
        """Reads CPU time and peak RSS from /proc; also from a process that
        has exited but is not reaped yet (waitid WNOWAIT), so the last CPU
        figure is exact. Call before anything that may reap the process."""
        p = self.proc
        if p is None or p.returncode is not None:
            return
        try:
            os.waitid(os.P_PID, p.pid, os.WEXITED | os.WNOHANG | os.WNOWAIT)
            with open(f"/proc/{p.pid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            ticks = os.sysconf("SC_CLK_TCK")
            self.cpu_s = (int(fields[11]) + int(fields[12])) / ticks
            with open(f"/proc/{p.pid}/status") as f:
                for line in f:
                    if line.startswith("VmHWM:"):
                        self.peak_rss_kb = max(self.peak_rss_kb, int(line.split()[1]))
        except (OSError, ChildProcessError, ValueError, IndexError):
            pass

    def poll(self):
        self.sample()
        return self.proc.poll()

    def describe_exit(self) -> str:
        return describe_exit(self.proc.returncode if self.proc else None)

    def tail(self, lines: int = 5) -> str:
        """The last lines of its log, indented (empty when unreadable)."""
        try:
            text = self.log_path.read_text(errors="replace").splitlines()
            return "\n".join("    " + line for line in text[-lines:])
        except OSError:
            return ""


def signal_all(procs, sig) -> None:
    """sig to every process of procs (Popen) still running."""
    for p in procs:
        if p is not None and p.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                p.send_signal(sig)


def still_running(children, within_s: float, poll_s: float = 0.05) -> list:
    """Waits up to within_s for every child (anything with poll(), a Child
    or a Popen) to end; returns those still running then."""
    deadline = time.monotonic() + within_s
    running = [c for c in children if c.poll() is None]
    while running and time.monotonic() < deadline:
        time.sleep(poll_s)
        running = [c for c in running if c.poll() is None]
    return running


def stop(procs, grace_s: float, sig=signal.SIGTERM) -> None:
    """sig to every process still running, grace_s for them to end, then
    SIGKILL to those that did not; all reaped."""
    procs = [p for p in procs if p is not None]
    signal_all(procs, sig)
    deadline = time.monotonic() + grace_s
    for p in procs:
        try:
            p.wait(timeout=max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def end(proc: subprocess.Popen, grace_s: float, sig=signal.SIGTERM):
    """One process stopped in steps, its pipes read meanwhile (communicate),
    so a full pipe cannot hold it: sig, grace_s to end, then SIGKILL.
    Returns communicate()'s (stdout, stderr)."""
    signal_all([proc], sig)
    try:
        return proc.communicate(timeout=grace_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        return proc.communicate()
