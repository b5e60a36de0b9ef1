#!/usr/bin/env bash
# Quick start, command 1: install what is missing, build, and run the demo job (the built-in scene
# on the seed dissertation's printer). Leaves hogel files, manifest.json and stats.json in out/demo,
# then previews it: a view with ground truth and error, and a sweep with its interactive page.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
scripts/build.sh
build/bin/hogel run jobs/demo.toml
build/bin/hogel preview out/demo
build/bin/hogel preview out/demo --sweep --quiet > out/demo/preview-sweep.txt
echo
echo "hogel files: out/demo/row_*/   manifest: out/demo/manifest.json   stats: out/demo/stats.json"
echo "preview:     out/demo/preview.png (with .truth.png, .error.png, .json)"
echo "sweep:       out/demo/preview/index.html (open in a browser), contact.png, sweep.gif, metrics.csv"
