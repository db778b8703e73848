#!/bin/bash
# Run (or resume) one study: the rows of its table without a complete HDF5 file, then its summary.
#   studies/run_study.sh <name> [jobs=2] [table=params.table]
# Results, logs and summary.md go to studies/<name>/results/ (results_<stem>/ for another table);
# each finished row is also kept in studies/<name>/kept/ (kept_<stem>/): commit it (studies/keep.py).
# The rows run on studies.runner's `local` executor (no port opened); EXECUTOR=dask
# SCHEDULER=tcp://host:8786 or EXECUTOR=slurm run them on a cluster instead.
set -euo pipefail
name=$1; jobs=${2:-2}; table_name=${3:-params.table}
repo=$(cd "$(dirname "$0")/.." && pwd)
study=$repo/studies/$name
[ -d "$study" ] || { echo "no study folder $study" >&2; exit 2; }
table=$study/$table_name
if [ "$table_name" = params.table ]; then   # the study's default table (studies/runs.py: STUDIES)
  table=$(cd "$repo" && /usr/bin/python3 -c "from studies.runs import default_table; print(default_table('$study'))")
fi
cd "$repo"
start=$(date +%s); rc=0
/usr/bin/python3 -m studies.runner run "$table" --study "$name" -e "${EXECUTOR:-local}" -j "$jobs" --keep \
  ${SCHEDULER:+--scheduler "$SCHEDULER"} || rc=$?
echo "[run_study] $name: $table_name in $(( $(date +%s) - start )) s with $jobs job(s) at once"
exit $rc
