"""Copy a study's summary and figures from its results folder to ``studies/<name>/reference/``
(committed, so that a user sees what to expect) with where they came from.

    /usr/bin/python3 -m studies.publish <name> [<name> ...] [--study-wall-s S] [--table T] [--jobs J]

A table other than ``params.table`` publishes from ``results_<its stem>/`` to
``reference_<its stem>/`` (e.g. ``design.table``: ``reference_design/``), next to the default
table's reference.

``reference/README.md`` records the command, the date, the machine, how many runs the summary
used and their summed wall and CPU time (from the HDF5 files' ``wall_time_s`` and
``cpu_time_s``), and the study's own wall time when given (``run_study.sh`` prints it).
"""
import argparse
import datetime
import glob
import os
import platform
import shutil

import h5py

from base.host import cpu_model

from . import runs as R
from .runs import folder_for
from .pending import complete

STUDIES_DIR = os.path.dirname(os.path.abspath(__file__))


def run_times(study, results, table):
    """(runs, summed wall s, summed CPU s) over the complete HDF5 files of the table's rows
    (in the results folder, else kept)."""
    wall = cpu = 0.0
    n = 0
    for _, _, _, stem in R.study_rows(study, table):
        path = R.find_h5(stem, [results, R.kept_folder(study, table)], accept=complete)
        if path is None:
            continue
        with h5py.File(path, "r", locking=False) as f:
            wall += float(f.attrs.get("wall_time_s", 0.0))
            cpu += float(f.attrs.get("cpu_time_s", 0.0))
        n += 1
    return n, wall, cpu


def machine():
    return f"{platform.platform()}, {os.cpu_count()} cores ({cpu_model()}), Python {platform.python_version()}"


def publish(name, study_wall_s=None, table_name="params.table", jobs=1):
    study = os.path.join(STUDIES_DIR, name)
    _, info = R.study_info(study)
    results, ref = folder_for(study, "results", table_name), folder_for(study, "reference", table_name)
    if not os.path.isfile(os.path.join(results, "summary.md")):
        raise FileNotFoundError(f"{results}/summary.md: run the study first (studies/run_study.sh {name})")
    shutil.rmtree(ref, ignore_errors=True)
    os.makedirs(ref)
    for path in glob.glob(os.path.join(results, "*.png")) + [os.path.join(results, "summary.md")]:
        shutil.copy(path, ref)
    table = None if table_name == "params.table" else os.path.join(study, table_name)  # None: the study's default
    n, wall, cpu = run_times(study, results, table)
    summariser = "studies.ladder" if info["kind"] == "accuracy_cost" else "studies.summarize"
    lines = [f"# Reference results of `{name}`", "",
             f"Made on {datetime.date.today().isoformat()} on {machine()}, from the table's rows run by",
             "", f"    studies/run_study.sh {name} {jobs} {table_name}", "",
             (f"({jobs} jobs at once" if jobs > 1 else "(one job at a time")
             + f", beside other work on the machine), summarised by `{summariser}`.",
             f"{n} runs: {wall / 60:.1f} min of wall time and {cpu / 60:.1f} min of CPU summed over the runs"
             + (f"; the study took {study_wall_s / 60:.1f} min." if study_wall_s else "."),
             "With two jobs on an idle 2-core machine expect about half the summed CPU time.",
             "", "`summary.md` is the study's summary; the figures are the ones it lists."]
    with open(os.path.join(ref, "README.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    return ref


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("names", nargs="+")
    ap.add_argument("--study-wall-s", type=float)
    ap.add_argument("--table", default="params.table")
    ap.add_argument("--jobs", type=int, default=1)
    a = ap.parse_args(argv)
    for name in a.names:
        print(publish(name, a.study_wall_s, a.table, a.jobs))


if __name__ == "__main__":
    main()
