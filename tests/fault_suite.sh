#!/usr/bin/env bash
# The fault suite alone: the tests that try each fault, rogue input and damaged bag,
# then their tally (tests/fault_suite.py), which ends with `N passed, M failed`.
# `cargo test --workspace --release` runs the same tests; .ci/run tallies after it.
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
rm -rf target/fault-suite
cargo build --release --workspace || exit 1
cargo test --release --test dds_loop --test interrupt --test bag_faults --test bad_flags \
    --test malformed_params
cargo test --release -p acf_bag --test fuzz
python3 tests/fault_suite.py
