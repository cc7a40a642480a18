#!/bin/sh
# The study's trainings as independent jobs run by GNU parallel on this
# machine, then merged into one results folder (docs/study.md, "Many
# trainings as independent jobs").
#
#   examples/parallel_reproduce.sh [OUT] [STUDY OPTIONS...]
#   examples/parallel_reproduce.sh results --quick
#   JOBS=4 examples/parallel_reproduce.sh results --study data/studies/paper.toml
#
# OUT defaults to "results"; the study options (--quick or --study FILE) are
# given to the plan and the merge alike. Run from the repository folder (the
# paper study's sensitivity vehicle is a relative path). ROADPROF names the
# binary (default: roadprof on PATH); JOBS the jobs at once (default: one per
# core). Debian: apt-get install parallel.
set -eu
roadprof=${ROADPROF:-roadprof}
out=${1:-results}
[ $# -gt 0 ] && shift

"$roadprof" reproduce "$@" --plan --quiet --out "$out"
# Each line of the plan is a shell command; parallel runs each in a shell.
# --halt: stop starting jobs once one fails (the merge would refuse anyway).
parallel --jobs "${JOBS:-100%}" --halt soon,fail=1 < "$out.plan"
"$roadprof" reproduce "$@" --merge --out "$out"
