#!/usr/bin/env bash
# The README's test command: installs what the tests need, then runs every suite.
#   bash tests/run_all.sh
# Suites: rustfmt and clippy, the parity table (docs/parity.md against the front ends' sources), Rust (core and CLI: unit + integration, includes the header-in-sync test; the Rust
# example), C (API test under valgrind, header stands alone, exported symbols, the README's
# example, examples/c), Python (bindings/python, tests/python: pytest in .venv; examples/python
# and the README's snippet), C++ (include/gcfseg.hpp and the OpenMesh adapter: CTest,
# cross-checks against pymeshlab through .venv, so after Python; examples/cpp), MeshLab plugin
# (plugin/meshlab, tests/plugin: meshlabserver under Xvfb against the C API), the MeshLab 2025.07
# plugin through pymeshlab (pymeshlab.load_plugin, against the C API; after Python: its .venv).
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)

section() { printf '\n==== %s ====\n' "$*"; }

section "prerequisites"
need_apt=()
command -v cc >/dev/null || need_apt+=(build-essential)
command -v valgrind >/dev/null || need_apt+=(valgrind)
command -v nm >/dev/null || need_apt+=(binutils)
if [ ${#need_apt[@]} -gt 0 ]; then
    echo "installing: ${need_apt[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq && apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi
cargo --version
cc --version | head -1
valgrind --version

section "test meshes"
# tests/data holds the meshes the tests need (with CREDITS.md); ../shared/meshes is optional.
ls tests/data

section "Rust: formatting"
if cargo fmt --version >/dev/null 2>&1; then
    cargo fmt --all -- --check
else
    echo "rustfmt not installed: skipped"
fi

section "Rust: clippy (every target, warnings are errors)"
if cargo clippy --version >/dev/null 2>&1; then
    cargo clippy --workspace --all-targets --quiet -- -D warnings
else
    echo "clippy not installed: skipped"
fi

section "docs/parity.md: every front end calls what the table says it has"
python3 tests/check_parity.py

section "Rust: unit and integration tests (core and CLI)"
cargo test --release --all-targets --workspace

section "Rust: the example a user copies (examples/rust/segment.rs)"
mkdir -p build/rust
# Built with the workspace's features (a root-package-only `cargo run --example segment` would
# build faer again: its features unify differently without the CLI's dependencies).
cargo build --release --workspace --example segment
"${CARGO_TARGET_DIR:-target}"/release/examples/segment tests/data/decimated-knight.off build/rust/segment.labels
[ "$(wc -l <build/rust/segment.labels)" -eq 1000 ] || { echo "examples/rust/segment.rs: no 1000 labels"; exit 1; }

section "C: API test, valgrind, header, exported symbols, the C example"
bash tests/run_c_tests.sh

section "Python: binding against the C API, pymeshlab, threads, Ctrl-C"
bash tests/run_python_tests.sh

section "C++: wrapper, OpenMesh adapter, cross-checks against pymeshlab, CMake package"
bash tests/run_cpp_tests.sh

section "MeshLab 2020.09 plugin: meshlabserver scripts against the C API, bad meshes"
bash tests/run_plugin_tests.sh

section "MeshLab 2025.07 plugin through pymeshlab: filters against the C API, errors, a clean venv"
bash tests/run_pymeshlab_plugin_tests.sh

section "summary"
echo "all suites passed in $(( $(date +%s) - start ))s"
