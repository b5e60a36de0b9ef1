#!/usr/bin/env bash
# Configures (once) and builds hogel (Ninja). Incremental after the first run.
#   scripts/build.sh              Release, in build/
#   scripts/build.sh --sanitize   AddressSanitizer + UndefinedBehaviorSanitizer, in build-sanitize/
set -euo pipefail
cd "$(dirname "$0")/.."
preset=release
dir=build
if [ "${1:-}" = "--sanitize" ]; then
  preset=sanitize
  dir=build-sanitize
fi
if [ ! -f "$dir/build.ninja" ]; then
  cmake --preset "$preset" >/dev/null
fi
cmake --build "$dir" --parallel "$(nproc)"
