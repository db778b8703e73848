"""Re-run ``studies.summarize`` for every study folder that has results.

    /usr/bin/python3 -m studies.regenerate [--per-run]

A results folder is any sub-folder of ``studies/<name>/`` that holds ``*.h5`` files. It is
summarised against the study's table whose expected file names it holds most of
(``params.table`` on a tie, ``smoke.table`` when only the smoke runs are there, e.g.
``design.table`` for ``results_design/``).
"""
import glob
import os
import sys

from . import runs as R
from .summarize import summarize

STUDIES_DIR = os.path.dirname(os.path.abspath(__file__))


def tables_of(study_dir):
    """The default table first, then smoke.table, then the study's other tables by name."""
    default, smoke = R.default_table(study_dir), os.path.join(study_dir, "smoke.table")
    others = sorted(t for t in glob.glob(os.path.join(study_dir, "*.table")) if t not in (default, smoke))
    return [t for t in [default, smoke] + others if os.path.isfile(t)]


def results_dirs(study_dir):
    found = set()
    for h5 in glob.glob(os.path.join(study_dir, "**", "*.h5"), recursive=True):
        found.add(os.path.dirname(h5))
    return sorted(found)


def best_table(study_dir, results_dir):
    present = {os.path.splitext(os.path.basename(p))[0] for p in glob.glob(os.path.join(results_dir, "*.h5"))}
    scored = []
    for k, t in enumerate(tables_of(study_dir)):
        names = {stem for *_, stem in R.study_rows(study_dir, t)}
        scored.append((len(names & present), -k, t))
    return max(scored)[2] if scored else None


def regenerate(per_run=False):
    done = []
    for name in sorted(R.STUDIES):
        study_dir = os.path.join(STUDIES_DIR, name)
        if not os.path.isdir(study_dir):
            continue
        for rd in results_dirs(study_dir):
            table = best_table(study_dir, rd)
            res = summarize(study_dir, rd, table, per_run=per_run)
            print(f"{name}: {os.path.relpath(rd, study_dir)} ({os.path.basename(table)}): "
                  f"{len(res['done'])} runs, {len(res['missing'])} missing -> {res['summary']}")
            done.append(res["summary"])
    if not done:
        print("no study folder has results (*.h5) yet")
    return done


if __name__ == "__main__":
    regenerate("--per-run" in sys.argv[1:])
