#!/usr/bin/env bash
# Quick start, command 1: install what is missing, build, and run the demo job (the built-in scene
# on the seed dissertation's printer). Leaves hogel files, manifest.json and stats.json in out/demo.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
scripts/build.sh
build/bin/hogel run jobs/demo.toml
echo
echo "hogel files: out/demo/row_*/   manifest: out/demo/manifest.json   stats: out/demo/stats.json"
