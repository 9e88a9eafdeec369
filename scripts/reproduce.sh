#!/usr/bin/env bash
# Rebuilds every experiment result from the shipped DEM: terrain graph, the world's calibration,
# dataset, the learners (paper and extended features), benchmark instances, runs, tables,
# trade-off curves and pictures. The timing benchmarks (agvplan bench ...) are separate: they
# take longer and their figures vary between machines.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
A=target/release/agvplan
start=$(date +%s)
log=results/reproduce-log.txt
# The log's first line names the script and the agvplan that ran it (src/provenance.rs).
echo "# Written by \`bash scripts/reproduce.sh\` with $($A --version)." > "$log"
run() { echo "+ $*" | tee -a "$log"; "$@" 2>&1 | tee -a "$log"; }
run $A terrain --out instances/jacksboro.json --map results/jacksboro-map.png --force
# Exits 1 (and stops this script) if the world misses one of its design targets.
run $A calibrate --out results/calibration.md --json results/calibration.json
run $A simulate --graph instances/jacksboro.json --out target/default-dataset.csv --force
for learner in mlp logistic forest; do
  for features in paper extended; do
    suffix=$([ "$features" = paper ] && echo "" || echo "-extended")
    run $A train --quiet --model $learner --features $features --data target/default-dataset.csv \
      --out results/model-$learner$suffix.json --metrics results/metrics-$learner$suffix.json --force
  done
done
# The new-map protocol's learners: the same missions' count over the world's eight training
# maps (never the benchmark map).
run $A simulate --graph instances/jacksboro.json --training-maps --out target/new-map-dataset.csv --force
mkdir -p results/new-map
for learner in mlp logistic forest; do
  for features in paper extended; do
    suffix=$([ "$features" = paper ] && echo "" || echo "-extended")
    run $A train --quiet --model $learner --features $features --data target/new-map-dataset.csv \
      --out results/new-map/model-$learner$suffix.json \
      --metrics results/new-map/metrics-$learner$suffix.json --force
  done
done
# The decision-focused learners (issue 41): logistic regression and the network trained by
# SPO+ and PFYL through the budget decision, from their BCE twins; decisions on each
# protocol's training maps.
for model in logistic mlp; do
  for loss in spo pfyl; do
    flag=$([ "$loss" = spo ] && echo "spo+" || echo "pfyl")
    for features in paper extended; do
      suffix=$([ "$features" = paper ] && echo "" || echo "-extended")
      run $A train --quiet --model $model --loss $flag --features $features \
        --data target/default-dataset.csv --decision-graph instances/jacksboro.json \
        --out results/model-$model$suffix-$loss.json \
        --metrics results/metrics-$model$suffix-$loss.json --force
      run $A train --quiet --model $model --loss $flag --features $features \
        --data target/new-map-dataset.csv --decision-graph instances/jacksboro.json \
        --decision-training-maps --out results/new-map/model-$model$suffix-$loss.json \
        --metrics results/new-map/metrics-$model$suffix-$loss.json --force
    done
  done
done
# agvplan's own models here; scripts/bench_onnx.py (Python, its own venv) rewrites the file
# with these rows, the ONNX models' rows and onnxruntime's times beside them.
run $A bench predict --model results/model-mlp.json --model results/model-forest.json \
  --model results/model-forest-extended.json --data target/default-dataset.csv \
  --out results/bench-predict.md
run $A benchmark-instances --force
# Both protocols (results/new-map/, results/same-map/), their tables joined in results/.
run $A experiment --quiet --force
# The new-map learners over five benchmark maps, and the paper ceiling's own error.
run $A experiment --worlds 5 --force
run $A experiment --ceiling-error --force
echo "reproduce.sh: $(( $(date +%s) - start )) s after the build" | tee -a "$log"
