#!/usr/bin/env bash
# Batch runs from a shell script: the same study twice, as a loop of `solve` calls that
# branches on the exit codes, and as one `jerkplan sweep`.
#
#   bash examples/batch.sh [OUT]        (default OUT: out/batch)
#
# Exit codes of `jerkplan solve` and `jerkplan sweep`: 0 feasible, 3 no trajectory met every
# limit (files still written), 2 bad input (nothing written), 130 interrupted, 1 a bug.
set -uo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/batch}
read -ra JERKPLAN <<< "${JERKPLAN:-jerkplan}"   # e.g. JERKPLAN=".venv/bin/jerkplan"
# One BLAS thread, as every sweep run has: a multi-threaded BLAS sums in another order, so
# the last digits of a result depend on the thread count.
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
rm -rf "$OUT"
mkdir -p "$OUT/loop"

# 1. A loop over configs and seeds, with --set instead of one file per variant.
feasible=0 infeasible=0
for knots in 1 2; do
  for seed in 1 2; do
    name="knots=${knots}_seed=${seed}"
    "${JERKPLAN[@]}" solve configs/planar2dof.yaml -o "$OUT/loop/$name.csv" --quiet \
      --set task.knots="$knots" --set task.durations=6 --set ga.seed="$seed" \
      --set ga.population=40 --set ga.generations=60 --set sampling.per_segment=20
    case $? in
      0) feasible=$((feasible + 1)) ;;
      3) infeasible=$((infeasible + 1)); echo "$name: no trajectory met every limit" ;;
      2) echo "$name: bad input" >&2; exit 2 ;;
      130) echo "interrupted" >&2; exit 130 ;;
      *) echo "$name: jerkplan failed" >&2; exit 1 ;;
    esac
  done
done
echo "loop: $feasible feasible, $infeasible infeasible"

# 2. The same study as one sweep: one folder per run, runs.csv, sweep.json, the figure.
"${JERKPLAN[@]}" sweep examples/planar-study.yaml -o "$OUT/sweep" --workers 2 --plots
status=$?
if [ "$status" -ne 0 ] && [ "$status" -ne 3 ]; then
  exit "$status"
fi

# Both give the same trajectories, byte for byte (same problem, same seed).
for csv in "$OUT"/loop/*.csv; do
  name=$(basename "$csv" .csv)
  cmp -s "$csv" "$OUT/sweep/$name/result.csv" || { echo "$name differs" >&2; exit 1; }
done
echo "the loop and the sweep wrote the same trajectories"

# 3. The sweep split in two shards (as a CI matrix would) and merged back.
"${JERKPLAN[@]}" sweep examples/planar-study.yaml -o "$OUT/shard-1" --shard 1/2 --workers 1 --quiet
"${JERKPLAN[@]}" sweep examples/planar-study.yaml -o "$OUT/shard-2" --shard 2/2 --workers 1 --quiet
"${JERKPLAN[@]}" sweep --merge "$OUT/shard-1" "$OUT/shard-2" -o "$OUT/merged"
merged=$?
cut -d, -f1-11 "$OUT/sweep/runs.csv" > "$OUT/a.txt"
cut -d, -f1-11 "$OUT/merged/runs.csv" > "$OUT/b.txt"
cmp -s "$OUT/a.txt" "$OUT/b.txt" || { echo "merged manifest differs" >&2; exit 1; }
echo "the merged shards give the sweep's manifest"
# 0 (all feasible) and 3 (some not) are both results; anything else is a failure
[ "$merged" -eq 0 ] || [ "$merged" -eq 3 ]
