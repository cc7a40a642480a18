#!/bin/bash
# The study's trainings as a Slurm array job, one task per line of the plan,
# then the merge as a job that starts once every task has succeeded
# (docs/study.md, "Many trainings as independent jobs").
#
# On the login node, from the repository folder (a folder the compute nodes
# share, with roadprof at the same path there):
#
#   examples/slurm_reproduce.sh [OUT] [STUDY OPTIONS...]
#   examples/slurm_reproduce.sh results --study data/studies/paper.toml
#
# OUT defaults to "results"; the study options (--quick or --study FILE; no
# spaces) are given to the plan and the merge alike. ROADPROF names the
# binary (default: roadprof on PATH, resolved here). SBATCH_OPTIONS adds
# sbatch options to both submissions (e.g. "--partition=short --time=1:00:00").
#
# The same script is the body of the array tasks and of the merge job: sbatch
# passes the environment on, and ROADPROF_STEP says which part to run.
set -euo pipefail

case "${ROADPROF_STEP:-submit}" in
  train)
    # Task k runs line k of the plan: a complete shell command.
    line=$(sed -n "${SLURM_ARRAY_TASK_ID}p" "$ROADPROF_PLAN")
    [ -n "$line" ] || { echo "no line ${SLURM_ARRAY_TASK_ID} in $ROADPROF_PLAN" >&2; exit 2; }
    exec sh -c "$line"
    ;;
  merge)
    cd "$ROADPROF_WORKDIR"
    # shellcheck disable=SC2086  # the study options are words
    exec "$ROADPROF" reproduce $ROADPROF_STUDY_ARGS --merge --out "$ROADPROF_OUT"
    ;;
esac

out=${1:-results}
[ $# -gt 0 ] && shift
roadprof=$(command -v "${ROADPROF:-roadprof}")
"$roadprof" reproduce "$@" --plan --quiet --out "$out"
plan="$(cd "$(dirname "$out")" && pwd)/$(basename "$out").plan"
tasks=$(wc -l < "$plan")
export ROADPROF="$roadprof" ROADPROF_PLAN="$plan" ROADPROF_OUT="$out"
export ROADPROF_WORKDIR="$PWD" ROADPROF_STUDY_ARGS="$*"
# shellcheck disable=SC2086  # SBATCH_OPTIONS are words
train=$(ROADPROF_STEP=train sbatch --parsable ${SBATCH_OPTIONS:-} --job-name=roadprof-train \
  --array="1-$tasks" --ntasks=1 --cpus-per-task=1 --output="$out.train.%a.log" "$0")
train=${train%%;*}  # --parsable prints "ID" or "ID;CLUSTER"
# shellcheck disable=SC2086
merge=$(ROADPROF_STEP=merge sbatch --parsable ${SBATCH_OPTIONS:-} --job-name=roadprof-merge \
  --dependency="afterok:$train" --ntasks=1 --cpus-per-task=2 --output="$out.merge.log" "$0")
echo "submitted $tasks training tasks (array job $train) and the merge (job ${merge%%;*});"
echo "results in $out when the merge has run (log: $out.merge.log)"
