# SPDX-License-Identifier: Apache-2.0
"""Exit statuses, grace periods and DDS domain ranges of the deploy tools,
each with what it is and why it has that value."""

from __future__ import annotations

# --- exit statuses -----------------------------------------------------------
# The supervisor's (agents/supervisor/supervisor_main.cpp), which the
# launchers pass on as theirs, so a script can tell the outcomes apart.
EXIT_OK = 0            # the run completed and met its checks
EXIT_ERROR = 1         # the tool itself failed, or a process crashed while the run was ok
EXIT_BAD_INPUT = 2     # bad scenario, flags or DDS configuration: nothing was started
EXIT_RUN_FAILED = 3    # the run failed its checks (summary.json says why)
EXIT_DEGRADED = 4      # the run completed, degraded
EXIT_INTERRUPTED = 130  # 128 + SIGINT: the shell's status for a Ctrl-C, kept by every process
# How a process ends by itself at the end of a run: done, or stopped as asked.
CLEAN_EXITS = (EXIT_OK, EXIT_INTERRUPTED)

# --- grace periods -----------------------------------------------------------
# After the supervisor has ended (it sent STOP), how long the other processes
# get to leave by themselves before they are stopped; it only bounds a hung
# one (a healthy process leaves at once on STOP). 20 s, the container swarm's
# value, not the launcher's former 15 s: there a service's exit is only seen
# through the engine (podman inspect, one call per container, every 0.5 s),
# and a drone restarted by its policy just before the end needs its
# container started and DDS discovery done before it sees the STOP.
EXIT_GRACE_S = 20.0
# After SIGTERM, before SIGKILL: a process that ignores SIGTERM for this long
# is hung. Each process's shutdown (DDS entities deleted, logs flushed)
# takes milliseconds.
TERM_GRACE_S = 5.0
# A container engine's stop: SIGINT, then SIGKILL after this long (podman
# stop -t, compose's stop_grace_period). The supervisor writes the run folder
# after SIGINT (summary, telemetry tail): seconds for a long run.
CONTAINER_STOP_GRACE_S = 15
# A launcher told to stop (SIGTERM): it passes SIGINT on, waits for the
# supervisor to write the run folder, then up to EXIT_GRACE_S + TERM_GRACE_S
# for the others. Past this it is hung and is killed.
LAUNCHER_STOP_GRACE_S = 60.0

# --- DDS domains ---------------------------------------------------------------
# The largest domain id with valid RTPS ports: port = 7400 + 250 * domain +
# offset must stay below 65536 (domain 233 would need port 65650).
MAX_DOMAIN = 232
# The DDS Security documents (governance, permissions: omg_shared_ca_*.xsd)
# take domain ids 0-230 only.
MAX_SECURE_DOMAIN = 230
# Where the launcher picks a domain when none is given. The tests take
# 100-229 (docs/contributing.md: the DDS unit tests 150-199, the system tests
# 100-149 and 200-229), so a run started by hand never meets a test's.
AUTO_DOMAINS = range(1, 100)
# The sweep's worker k runs on SWEEP_DOMAIN_BASE + k: clear of the launcher's
# automatic domains and of the DDS unit tests, and room for its 32 workers at
# most below MAX_DOMAIN. It shares 200-229 with the system tests: a sweep
# beside them needs another --domain-base.
SWEEP_DOMAIN_BASE = 200
