#!/usr/bin/env bash
# Rebuilds the default terrain graph, dataset and both learners from the shipped DEM, and prints
# the calibration figures quoted in the README. Writes into results/ (and a scratch dataset).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
A=target/release/agvplan
data=${DATA:-target/default-dataset.csv}
$A terrain --out target/jacksboro.json --map results/jacksboro-map.png --force
cmp target/jacksboro.json instances/jacksboro.json && echo "instances/jacksboro.json is up to date"
$A simulate --graph instances/jacksboro.json --out "$data" --force
for learner in mlp logistic; do
  $A train --quiet --model $learner --data "$data" --out results/model-$learner.json \
    --metrics results/metrics-$learner.json --force
done
$A bench-predict --model results/model-mlp.json --out results/bench-predict.md
