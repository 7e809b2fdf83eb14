#!/bin/sh
# The closed loop alone side by side: seekbench's loop (`cargo bench --bench core --
# loop/samples`, 1 M samples of the disk drive's nominal PI seek) against a C loop of the
# same drive (benches/c_loop.c: coefficients computed there from the preset's
# description, a generic-order and a fixed-order DF2T), which first checks itself against
# seekbench's trace of that seek. The C loop is built three ways (-O2, -O3, and -O3
# -march=native, which lets gcc contract to fused multiply-adds as seekbench's loop
# uses them) and the best of each form is compared.
#
#   sh benches/compare_c.sh        (needs a C compiler: cc)
set -eu
cd "$(dirname "$0")/.."
tmp="${TMPDIR:-/tmp}/seekbench-compare-c-$$"
mkdir -p "$tmp"
trap 'rm -rf "$tmp"' EXIT
cargo build --release --quiet
target/release/seekbench --batch disk-drive --trace nominal --arch pi --td 1 > "$tmp/trace.csv"
for opt in "-O2" "-O3" "-O3 -march=native"; do
    # shellcheck disable=SC2086 # the flags are words
    cc $opt -o "$tmp/c_loop" benches/c_loop.c -lm
    echo "== cc $opt"
    "$tmp/c_loop" "$tmp/trace.csv" | tee -a "$tmp/c.txt"
done
echo "== seekbench (cargo bench --bench core -- loop/samples)"
cargo bench --quiet --bench core -- loop/samples 2>/dev/null > "$tmp/rust.txt" || true
rust=$(grep -m1 'thrpt:' "$tmp/rust.txt" | sed 's/.*\[[^ ]* [^ ]* \([0-9.]*\) Melem.*/\1/')
echo "seekbench loop: $rust M samples/s (criterion's median)"
for variant in "generic DF2T" "fixed-order DF2T"; do
    c=$(grep "$variant: 1000000" "$tmp/c.txt" | sed 's/.* \([0-9.]*\) M samples.*/\1/' | sort -n | tail -1)
    printf "ratio against the best C %s (%s M samples/s): %.2fx\n" "$variant" "$c" "$(echo "$rust / $c" | bc -l)"
done
