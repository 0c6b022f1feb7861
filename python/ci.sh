#!/usr/bin/env bash
# CI of the Python bindings (called by .ci/run): a fresh virtual environment, the abi3 wheel
# built from source (needs the Rust toolchain), installed, then pytest.
#
#   bash python/ci.sh            # from the repository root (or from python/)
#
# Environment: PYTHON (default python3), MYODYN_CI_VENV (default python/.venv-ci; recreated),
# MYODYN_WHEEL_DIR (default python/target/wheels).
#
# The wheel is built with the "wheel" profile of python/Cargo.toml (release, thin LTO, 16
# codegen units) instead of the workspace's fat-LTO release profile: a fraction of the build
# time, same numbers (optimisation does not change the results: the comparison tests check the
# CLI's files digit for digit).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
cd "$here"
PY="${PYTHON:-python3}"
VENV="${MYODYN_CI_VENV:-$here/.venv-ci}"
WHEELS="${MYODYN_WHEEL_DIR:-$here/target/wheels}"

rm -rf "$VENV"
"$PY" -m venv "$VENV"
"$VENV/bin/python" -m pip install -q --upgrade pip
"$VENV/bin/python" -m pip install -q "maturin>=1.5,<2" numpy pandas pyarrow pytest matplotlib
# ezc3d is only for the comparison tests (they skip without it): it has no wheel for every
# platform, so a failed install is not a CI failure.
if ! "$VENV/bin/python" -m pip install -q ezc3d; then
    echo "ci.sh: ezc3d could not be installed; the ezc3d comparison tests will be skipped" >&2
fi

# The CLI the tests compare against: $MYODYN_CLI, else target/release/myodyn (it must be built
# from the same commit), else a release build of it (fat LTO: slow; set MYODYN_CLI to skip).
if [ -z "${MYODYN_CLI:-}" ]; then
    if [ ! -x "$here/../target/release/myodyn" ]; then
        (cd "$here/.." && cargo build --release -p myodyn --quiet)
    fi
    export MYODYN_CLI="$here/../target/release/myodyn"
fi

rm -rf "$WHEELS"
"$VENV/bin/maturin" build --interpreter "$VENV/bin/python" --out "$WHEELS"
wheel="$(ls "$WHEELS"/myodyn-*.whl | head -n 1)"
echo "ci.sh: built $wheel"
"$VENV/bin/python" -m pip install -q --force-reinstall --no-deps "$wheel"

# Run the tests from outside the source tree, so that `import myodyn` is the installed wheel.
cd "$here/tests"
set +e
"$VENV/bin/python" -m pytest -q "$here/tests"
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
    echo "ci.sh: pytest collected no tests: that is a failure" >&2
    exit 1
fi
exit "$rc"
