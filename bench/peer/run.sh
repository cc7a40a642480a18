#!/bin/sh
# The peer ratio  in one run: the paper's NARX (29-6-6-4, LM) on one
# run file, by `roadprof train` and by a numpy trainlm (trainlm_numpy.py).
# Needs python3-numpy (Debian). Usage: bench/peer/run.sh [EPOCHS]
set -eu
epochs=${1:-100}
R=${ROADPROF:-build/bin/roadprof}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
$R road --class E --band 0.1,1 --length 1000 --seed 31 --out "$dir/road.csv" >/dev/null
$R simulate --road "$dir/road.csv" --out "$dir/run.csv" >/dev/null
start=$(date +%s.%N)
$R train --data "$dir/run.csv" --input-delays 0:2 --feedback-delays 1:2 --epochs "$epochs" \
  --max-fail 100000 --out "$dir/m.json" >"$dir/train.txt" 2>&1
end=$(date +%s.%N)
done_epochs=$(sed -n 's/.* \([0-9][0-9]*\) epochs.*/\1/p' "$dir/train.txt" | head -1)
echo "roadprof train (whole command): ${done_epochs:-?} epochs in $(echo "$end - $start" | bc) s"
grep -m1 -i "epochs" "$dir/train.txt" || true
/usr/bin/python3 "$(dirname "$0")/trainlm_numpy.py" "$dir/run.csv" "$epochs"
