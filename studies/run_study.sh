#!/bin/bash
# Run (or resume) one study: the rows of its table without a complete HDF5 file, then its summary.
#   studies/run_study.sh <name> [jobs=2] [table=params.table]
# Results, logs and summary.md go to studies/<name>/results/ (results_<stem>/ for another table).
set -euo pipefail
name=$1; jobs=${2:-2}; table_name=${3:-params.table}
repo=$(cd "$(dirname "$0")/.." && pwd)
study=$repo/studies/$name
[ -d "$study" ] || { echo "no study folder $study" >&2; exit 2; }
# the study's scene script and default table (studies/runs.py: STUDIES)
script=$repo/$(cd "$repo" && /usr/bin/python3 -c "from studies.runs import STUDIES; print(STUDIES['$name']['script'])")
table=$study/$table_name
if [ "$table_name" = params.table ]; then
  table=$(cd "$repo" && /usr/bin/python3 -c "from studies.runs import default_table; print(default_table('$study'))")
fi
out=$(cd "$repo" && /usr/bin/python3 -c "from studies.publish import folder_for; print(folder_for('$study', 'results', '$table_name'))")
mkdir -p "$out" && cd "$out"
if lines=$(/usr/bin/python3 -m studies.pending "$study" . --table "$table"); then
  start=$(date +%s)
  yade-batch -j "$jobs" --log '@.log' -l "$lines" "$table" "$script"
  echo "[run_study] $name: lines $lines in $(( $(date +%s) - start )) s with $jobs job(s) at once"
else
  echo "[run_study] $name: every row has its results"
fi
if [ "$name" = accuracy_cost ]; then
  /usr/bin/python3 -m studies.ladder "$study" "$out" --table "$table"
else
  /usr/bin/python3 -m studies.summarize "$study" "$out" --table "$table"
fi
