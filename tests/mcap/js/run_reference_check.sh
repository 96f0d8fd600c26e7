#!/usr/bin/env bash
# ctest driver: installs the pinned npm packages (npm ci from the committed
# lock file) into the build tree, writes fixture files with our writer, and
# reads them with the reference reader. No registry -> the test FAILS.
set -euo pipefail
fixture=$1 src=$2 work=$3
command -v node >/dev/null || { echo "FAIL: node not found (deploy/apt-packages.txt lists nodejs)"; exit 1; }
command -v npm >/dev/null || { echo "FAIL: npm not found (deploy/apt-packages.txt lists npm)"; exit 1; }
mkdir -p "$work/files"
cp "$src/package.json" "$src/package-lock.json" "$src/check_mcap.mjs" "$work/"
if ! (cd "$work" && npm ci --no-audit --no-fund --loglevel=error); then
  echo "FAIL: npm ci could not install the pinned reference reader; the npm registry must be reachable"
  exit 1
fi
"$fixture" "$work/files"
node "$work/check_mcap.mjs" "$work/files/expected.json" "$work/files/"*.mcap
