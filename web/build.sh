#!/usr/bin/env bash
# Builds the teaching page into web/dist: the library compiled to WebAssembly (wasm-bindgen from
# crates.io, the target added by rustup) and the charting library vendored from the npm registry.
# Serve it with `spanwind demo` (or any static file server) and open http://localhost:8000.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
cd "$root"
rustup target add wasm32-unknown-unknown >/dev/null 2>&1 || rustup target add wasm32-unknown-unknown
# The wasm-bindgen command line must match the wasm-bindgen crate in Cargo.lock.
ver="$(awk '/^name = "wasm-bindgen"$/{getline; gsub(/version = |"/, ""); print; exit}' Cargo.lock)"
tools="$root/target/tools"
if ! "$tools/bin/wasm-bindgen" --version 2>/dev/null | grep -q " $ver\$"; then
  echo "installing wasm-bindgen-cli $ver from crates.io into $tools" >&2
  # Without its default TLS features: the command line never downloads anything here.
  cargo install --quiet wasm-bindgen-cli --version "$ver" --no-default-features --root "$tools"
fi
cargo build --quiet --release -p spanwind-web --target wasm32-unknown-unknown
dist="$here/dist"
rm -rf "$dist.tmp"
mkdir -p "$dist.tmp/pkg" "$dist.tmp/vendor"
"$tools/bin/wasm-bindgen" --target web --no-typescript --out-dir "$dist.tmp/pkg" \
  "$root/target/wasm32-unknown-unknown/release/spanwind_web.wasm"
(cd "$here" && npm ci --no-audit --no-fund --silent)
cp "$here/node_modules/uplot/dist/uPlot.iife.min.js" "$here/node_modules/uplot/dist/uPlot.min.css" "$dist.tmp/vendor/"
cp "$here/node_modules/uplot/LICENSE" "$dist.tmp/vendor/uPlot.LICENSE"
cp "$here"/www/* "$dist.tmp/"
rm -rf "$dist"
mv "$dist.tmp" "$dist"
echo "built $dist ($(du -sh "$dist" | cut -f1)); serve it with: spanwind demo" >&2
