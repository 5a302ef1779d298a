#!/usr/bin/env bash
# Install ocqs with its test dependencies, then run every Rust and Python test.
# The README's test command; CI (.ci/run) calls exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet --disable-pip-version-check ".[test]"
cargo test -p ocqs-core --all-targets
cargo test -p ocqs-core --doc
python3 -m pytest tests
