#!/usr/bin/env bash
# Quick start, command 2: install what is missing, build, and run the whole test suite.
#   scripts/test.sh              Release build in build/: every test, the mesh sweep over Debian's
#                                assimp-testmodels and the fuzz harnesses (2 000 inputs each) included
#   scripts/test.sh --sanitize   the same under AddressSanitizer and UndefinedBehaviorSanitizer in
#                                build-sanitize/, with 20 000 fuzz inputs per harness and without
#                                the mesh sweep (a sweep of 400 processes under the sanitizers
#                                takes longer than the rest of the suite together)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
if [ "${1:-}" = "--sanitize" ]; then
  scripts/build.sh --sanitize
  ctest --preset sanitize
else
  scripts/build.sh
  ctest --preset release
fi
