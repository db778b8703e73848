"""Test-wide settings. YADE runs on one thread in the tests: with OpenMP the order in which
contact forces are summed varies between runs, and tests that compare two runs need
determinism (set before any test imports YADE)."""
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
