#!/usr/bin/env bash
# Installs the Debian packages listed in deploy/apt-packages.txt that are not
# installed yet. Idempotent and quiet when nothing is missing, so `make test`
# and `make demo` can call it every time.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
mapfile -t wanted < <(grep -vE '^\s*(#|$)' "$here/apt-packages.txt")
missing=()
for entry in "${wanted[@]}"; do
  # "package:command" is satisfied when the command exists (npm ships inside
  # some nodejs builds, which then conflict with Debian's npm package).
  pkg=${entry%%:*}
  cmd=${entry#*:}
  if [[ "$entry" == *:* ]] && command -v "$cmd" > /dev/null 2>&1; then
    continue
  fi
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
