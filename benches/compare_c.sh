#!/bin/sh
# The closed loop alone side by side: seekbench's loop (`cargo bench --bench loop_best`,
# 1 M samples of the disk drive's nominal PI seek, best of 20) against a C loop of the
# same drive (benches/c_loop.c: coefficients computed there from the preset's
# description, a generic-order and a fixed-order DF2T, best of 20 each), which first
# checks itself against seekbench's trace of that seek. Both are timed the same way and
# run in turns, five rounds, so that a machine whose speed moves compares in pairs; the
# ratio is printed per round and as the median. The C loop is also built with -O3 and
# with -O3 -march=native (gcc contracts to fused multiply-adds there) for reference.
#
#   sh benches/compare_c.sh        (needs a C compiler: cc)
set -eu
cd "$(dirname "$0")/.."
tmp="${TMPDIR:-/tmp}/seekbench-compare-c-$$"
mkdir -p "$tmp"
trap 'rm -rf "$tmp"' EXIT
cargo build --release --quiet
cargo bench --quiet --bench loop_best --no-run 2>/dev/null
target/release/seekbench --batch disk-drive --trace nominal --arch pi --td 1 > "$tmp/trace.csv"
for opt in "-O3" "-O3 -march=native"; do
    # shellcheck disable=SC2086 # the flags are words
    cc $opt -o "$tmp/c_loop_other" benches/c_loop.c -lm
    echo "== cc $opt (reference)"
    "$tmp/c_loop_other" "$tmp/trace.csv"
done
cc -O2 -o "$tmp/c_loop" benches/c_loop.c -lm
echo "== cc -O2 and seekbench, in turns"
: > "$tmp/ratios"
for round in 1 2 3 4 5; do
    "$tmp/c_loop" "$tmp/trace.csv" > "$tmp/c.txt"
    cargo bench --quiet --bench loop_best 2>/dev/null > "$tmp/rust.txt"
    grep 'samples/s' "$tmp/c.txt"
    cat "$tmp/rust.txt"
    rust=$(sed 's/.* \([0-9.]*\) M samples.*/\1/' "$tmp/rust.txt")
    for variant in "generic DF2T" "fixed-order DF2T"; do
        c=$(grep "$variant: 1000000" "$tmp/c.txt" | sed 's/.* \([0-9.]*\) M samples.*/\1/')
        ratio=$(echo "$rust / $c" | bc -l)
        printf "round %s: seekbench / C %s = %.2fx\n" "$round" "$variant" "$ratio"
        printf "%s %s\n" "$variant" "$ratio" >> "$tmp/ratios"
    done
done
for variant in "generic DF2T" "fixed-order DF2T"; do
    median=$(grep "^$variant " "$tmp/ratios" | sed 's/.* //' | sort -n | sed -n 3p)
    printf "median of 5 rounds: seekbench / C %s = %.2fx\n" "$variant" "$median"
done
