#!/usr/bin/env bash
# The teaching page's tests: the lessons natively (cargo), then the built page in headless
# Chromium (Debian's package, installed here if it can be) driven by playwright-core from npm.
# Without a Chromium the browser part is skipped with a message (the native tests still run).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
cd "$root"
cargo test --release -p spanwind-web
chromium="${CHROMIUM:-/usr/bin/chromium}"
if [ ! -x "$chromium" ] && command -v apt-get >/dev/null 2>&1; then
  echo "installing Debian's chromium for the browser test" >&2
  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium; } >/dev/null 2>&1 \
    || echo "could not install chromium" >&2
fi
if [ ! -x "$chromium" ]; then
  echo "browser test skipped: no Chromium at $chromium (set CHROMIUM=/path/to/chromium)" >&2
  exit 0
fi
"$here/build.sh"
cargo build --quiet --release --bin spanwind
CHROMIUM="$chromium" node "$here/test/browser.mjs"
