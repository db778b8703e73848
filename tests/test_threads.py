"""Tier 1: the OpenMP wait policy that importing sim sets for YADE (sim/__init__.py), as
libgomp itself reports it when YADE loads (OMP_DISPLAY_ENV=VERBOSE prints its spin count:
300,000 spins before a waiting thread sleeps by default, none when passive)."""
import os
import re
import subprocess
import sys


def _spin_count(code, **env):
    base = {k: v for k, v in os.environ.items() if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")}
    proc = subprocess.run([sys.executable, "-c", code], env={**base, "OMP_DISPLAY_ENV": "VERBOSE", **env},
                          check=True, capture_output=True, text=True)
    return int(re.search(r"GOMP_SPINCOUNT = '(\d+)'", proc.stderr).group(1))


def test_yades_threads_sleep_when_sim_is_imported_first():
    assert _spin_count("import yade") == 300000          # libgomp's own default: they spin
    assert _spin_count("import sim, yade") == 0


def test_a_policy_the_user_set_is_kept():
    assert _spin_count("import sim, yade", OMP_WAIT_POLICY="ACTIVE", GOMP_SPINCOUNT="300000") == 300000
