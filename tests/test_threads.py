"""Tier 1: the OpenMP wait policy that importing sim sets for YADE (sim/__init__.py)."""
import os
import subprocess
import sys

PRINT_POLICY = "import os, sim; print(os.environ['OMP_WAIT_POLICY'])"


def _policy(**env):
    base = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    return subprocess.run([sys.executable, "-c", PRINT_POLICY], env={**base, **env}, check=True,
                          capture_output=True, text=True).stdout.strip()


def test_importing_sim_makes_yades_threads_wait_passively():
    assert _policy() == "PASSIVE"


def test_a_policy_the_user_set_is_kept():
    assert _policy(OMP_WAIT_POLICY="ACTIVE") == "ACTIVE"
