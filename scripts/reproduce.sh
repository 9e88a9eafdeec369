#!/usr/bin/env bash
# Rebuilds every experiment result from the shipped DEM: terrain graph, dataset, both learners,
# benchmark instances, runs, tables and pictures. The timing benchmarks (bench engines, bench pareto)
# are separate: they take longer and their figures vary between machines.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
A=target/release/agvplan
start=$(date +%s)
log=results/reproduce-log.txt
: > "$log"
run() { echo "+ $*" | tee -a "$log"; "$@" 2>&1 | tee -a "$log"; }
run $A terrain --out instances/jacksboro.json --map results/jacksboro-map.png --force
run $A simulate --graph instances/jacksboro.json --out target/default-dataset.csv --force
for learner in mlp logistic; do
  run $A train --quiet --model $learner --data target/default-dataset.csv \
    --out results/model-$learner.json --metrics results/metrics-$learner.json --force
done
run $A bench predict --model results/model-mlp.json --out results/bench-predict.md
run $A benchmark-instances --force
run $A experiment --quiet --force
echo "reproduce.sh: $(( $(date +%s) - start )) s after the build" | tee -a "$log"
