#!/usr/bin/env bash
# Runs `agvplan experiment` into a scratch folder and compares every file it writes with the
# committed one in results/, byte for byte; fails on the first file that differs, showing its
# first differing lines. The one place that lists the files exempt (they record times):
TIMING_FILES="experiment-times.csv solve-times.md"
# The commit in a file's provenance line (its first, src/provenance.rs) is not compared: results are committed
# after the code that wrote them. Usage: scripts/check_results.sh [AGVPLAN_BINARY]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/agvplan}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$bin" experiment --quiet --out-dir "$out/results" > "$out/log" 2>&1 || {
  echo "check_results: agvplan experiment failed:"; cat "$out/log"; exit 1; }
normalise() { sed -E '1s/\(commit ([0-9a-f]{12}|unknown)\)/(commit -)/' "$1"; }
compared=0
while IFS= read -r fresh; do
  rel=${fresh#"$out/"}
  case " $TIMING_FILES " in *" $(basename "$rel") "*) continue ;; esac
  if [ ! -f "$rel" ]; then
    echo "check_results: the experiment writes $rel, which is not committed"
    exit 1
  fi
  compared=$((compared + 1))
  case "$rel" in
    *.png | *.svg) same() { cmp -s "$rel" "$fresh"; } ;;
    *) same() { cmp -s <(normalise "$rel") <(normalise "$fresh"); } ;;
  esac
  if ! same; then
    echo "check_results: $rel differs from what the code writes (committed <, fresh >):"
    case "$rel" in
      *.png) echo "  (a picture: $(cmp "$rel" "$fresh" | head -1))" ;;
      *) diff <(normalise "$rel") <(normalise "$fresh") | head -6 || true ;;
    esac
    echo "Regenerate with: target/release/agvplan experiment --force (or scripts/reproduce.sh)"
    exit 1
  fi
done < <(find "$out/results" -type f | sort)
echo "check_results: $compared files equal to results/ (timing files exempt: $TIMING_FILES)"
