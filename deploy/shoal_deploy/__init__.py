# SPDX-License-Identifier: Apache-2.0
"""What the deploy scripts share, each defined once.

  paths      the repository's folders and files: build, scenarios, scripts,
             DDS configurations, run folders
  constants  exit statuses, grace periods, DDS domain ranges
  dds_ports  the fixed RTPS ports of each domain against the kernel's
             ephemeral range (deploy/dds-ports.py reserves them)
  children   child processes: started so that none outlives its parent,
             watched, stopped in steps (signal, grace, SIGKILL)
  keystore   the DDS Security keystore of a run (made by deploy/keystore.py)
  runs       reading a run folder: summary.json, CSV files; the supervisor's
             view of a scenario's vehicles

The scripts in deploy/ import it as they are (their folder is on sys.path
when they run); those in deploy/scripts/ put deploy/ on sys.path first.
"""
