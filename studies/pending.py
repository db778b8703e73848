"""The table lines of a study whose run has no complete HDF5 file yet, in ``yade-batch -l``
form, so that an interrupted study goes on where it stopped:

    cd studies/<name>/results &&
      yade-batch -l $(/usr/bin/python3 -m studies.pending .. .) ../params.table ../../../yade_scripts/debris_impact.py

A file is complete once its run has written ``wall_time_s`` (``sim.run`` does at the end).
Prints nothing (and exits 1) when every row is done.
"""
import argparse
import sys

import h5py

from . import runs as R


def complete(path):
    """Whether the run wrote its end mark; a file being flushed as it is read counts as not."""
    try:
        with h5py.File(path, "r") as f:
            return "wall_time_s" in f.attrs
    except (OSError, RuntimeError):
        return False


def pending_lines(study_dir, results_dir, table=None):
    out = []
    for line, _, _, stem in R.study_rows(study_dir, table):
        path = R.find_h5(stem, [results_dir])
        if path is None or not complete(path):
            out.append(line)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study_dir")
    ap.add_argument("results_dir")
    ap.add_argument("--table")
    a = ap.parse_args(argv)
    lines = pending_lines(a.study_dir, a.results_dir, a.table)
    if not lines:
        return 1
    print(",".join(str(n) for n in lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
