#!/usr/bin/env bash
# The Python package's tests: a virtual environment of its own (target/py-venv, or
# $SPANWIND_VENV), the package built from this checkout by pip (maturin, from PyPI) with its
# test extras, then pytest over python/tests (CLI parity, array builders, errors, the example
# notebook). Needs python3 with venv and pip, and the Rust toolchain.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${SPANWIND_VENV:-target/py-venv}
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
fi
PIP=("$VENV/bin/python" -m pip install -q --disable-pip-version-check)
"${PIP[@]}" numpy pytest pandas xarray nbclient nbformat ipykernel matplotlib "dask[distributed]" pyarrow
# This checkout's package, rebuilt every time (maturin reuses cargo's target/ folder).
"${PIP[@]}" --force-reinstall --no-deps ./python
# The CLI the parity tests compare against (built already by `cargo test --release`).
cargo build --release --bin spanwind -q
"$VENV/bin/python" -m pytest -q python/tests "$@"
