#!/bin/sh
# The population workload side by side: seekbench (whole process, JSON output) against
# the fastest batched scipy lfilter form in benches/scipy_population.py (its default,
# --form folded), on the same
# members (read from seekbench's own output), with the scipy script's cross-check of
# every member's minimum settle time.
#
#   sh benches/compare_scipy.sh [MEMBERS]      (default 10000; needs numpy and scipy)
set -eu
members="${1:-10000}"
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/seekbench
tmp="${TMPDIR:-/tmp}/seekbench-compare-$$"
mkdir -p "$tmp"
trap 'rm -rf "$tmp"' EXIT
"$bin" --batch disk-drive --population --members "$members" --format json > "$tmp/members.json"
seeks=$((members * 29 * 2))
best=""
for run in 1 2 3 4 5; do
    start=$(date +%s.%N)
    "$bin" --batch disk-drive --population --members "$members" --format json > "$tmp/run.json"
    end=$(date +%s.%N)
    t=$(echo "$end - $start" | bc -l)
    if [ -z "$best" ] || [ "$(echo "$t < $best" | bc -l)" = 1 ]; then best=$t; fi
done
echo "seekbench: $members members, $seeks seeks, best of 5 whole-process runs: ${best} s, $(echo "$seeks / $best" | bc) seeks/s"
python3 benches/scipy_population.py --members-from "$tmp/members.json" --out "$tmp/scipy.json" > "$tmp/scipy.txt"
echo "scipy:     $(cat "$tmp/scipy.txt")"
scipy_rate=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['seeks_per_second'])" "$tmp/scipy.txt")
echo "ratio:     $(echo "$seeks / $best / $scipy_rate" | bc -l | cut -c1-5)x"
