#!/usr/bin/env bash
# ctest driver of the HMI tests.
#   run.sh setup SRC WORK          npm ci of the pinned packages (package-lock.json) into WORK
#   run.sh test SRC WORK SCRIPT VACGRASP SOURCE_DIR TEST_PLUGIN_DIR DOMAIN HMI_PORT WS_PORT ARTEFACTS
# No npm registry, no node or no Debian chromium -> the test FAILS (never skips).
set -euo pipefail
mode=$1 src=$2 work=$3
command -v node >/dev/null || { echo "FAIL: node not found (deploy/apt-packages.txt lists nodejs)"; exit 1; }
if [[ $mode == setup ]]; then
  command -v npm >/dev/null || { echo "FAIL: npm not found (deploy/apt-packages.txt lists npm)"; exit 1; }
  mkdir -p "$work"
  cp "$src/package.json" "$src/package-lock.json" "$work/"
  if ! (cd "$work" && npm ci --no-audit --no-fund --loglevel=error); then
    echo "FAIL: npm ci could not install the pinned packages; the npm registry must be reachable"
    exit 1
  fi
  exit 0
fi
[[ -x /usr/bin/chromium ]] || { echo "FAIL: /usr/bin/chromium not found (deploy/apt-packages.txt lists chromium)"; exit 1; }
[[ -d "$work/node_modules" ]] || { echo "FAIL: $work/node_modules missing: run Hmi.NpmPackagesInstallFromTheLockFile first"; exit 1; }
script=$4
cp "$src"/*.mjs "$src"/*.html "$src/graph.yaml.in" "$work/"
export VACGRASP_EXE=$5 VACGRASP_SOURCE_DIR=$6 VACGRASP_TEST_PLUGIN_DIR=$7 HMI_DOMAIN=$8 HMI_PORT=$9 WS_PORT=${10} HMI_ARTEFACTS=${11}
mkdir -p "$HMI_ARTEFACTS"
cd "$work"
exec node "$work/$script"
