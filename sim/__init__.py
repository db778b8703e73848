"""Scene core: frozen scene descriptions, engine assembly, reporters and run control."""
import os

# YADE's OpenMP threads sleep between parallel regions instead of spinning, so that where more
# threads want the cores than there are (rows, solvers and other jobs beside each other) a
# waiting thread does not hold a core another needs (bench/wait_policy.py). libgomp reads this
# when YADE loads, so it acts where sim is imported first (the project's scripts,
# studies.runner's rows, bench/, the tests); a value already set is kept. `yade -x` and
# `yade-batch` load YADE before the script: export it there.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
