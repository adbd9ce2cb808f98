#!/usr/bin/env bash
# Runs every fuzz target under libFuzzer for SECONDS seconds each (default 60), starting from
# its seed corpus (fuzz/corpus/<target>, copied to fuzz/scratch/ so the seeds stay as they
# are). Fails on the first crash; the crashing input lands in fuzz/artifacts/<target>/ — copy
# it to fuzz/regressions/<target>/ and fix the cause (tests replay that folder).
#
# cargo-fuzz on the stable toolchain needs `-s none` (no sanitizer); it is installed from
# crates.io when missing.
set -euo pipefail
cd "$(dirname "$0")"
seconds=${1:-60}
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
cargo fuzz build -s none
for target in config simulate agent checkpoint; do
    rm -rf "scratch/$target"
    mkdir -p "scratch/$target"
    cp corpus/"$target"/* "scratch/$target/"
    echo "fuzz: $target for ${seconds} s"
    status=0
    cargo fuzz run -s none "$target" "scratch/$target" -- \
        -max_total_time="$seconds" -rss_limit_mb=4096 -timeout=10 -print_final_stats=1 \
        > "scratch/$target.log" 2>&1 || status=$?
    grep -aE "^(stat::number_of_executed_units|Done|thread|SUMMARY|artifact)" \
        "scratch/$target.log" || true
    if [ "$status" -ne 0 ]; then
        echo "fuzz: $target failed (exit $status); see fuzz/scratch/$target.log"
        exit 1
    fi
done
