#!/usr/bin/env bash
# Configures and builds a variant of the tree with some folders excluded
# (-DVACGRASP_EXCLUDE=...), then checks what the variant's CLI offers.
# Usage: build_variant_test.sh SOURCE_DIR WORK_DIR "EXCLUDED;FOLDERS" "VERBS;THAT;MUST;EXIST" "VERBS;THAT;MUST;NOT"
set -euo pipefail
src=$1; work=$2; exclude=$3; present=$4; absent=$5
rm -rf "$work"; mkdir -p "$work"
launcher=()
if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache); fi
if ! cmake -S "$src" -B "$work" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" \
    -DVACGRASP_EXCLUDE="$exclude" -DVACGRASP_BUILD_TESTS=OFF -DVACGRASP_BUILD_BENCH=OFF > "$work/configure.log" 2>&1; then
  cat "$work/configure.log"; echo "FAIL: configure with VACGRASP_EXCLUDE=$exclude"; exit 1
fi
# Nothing excluded may be required: the configure log names what was left out.
grep "left out" "$work/configure.log" || true
if ! cmake --build "$work" -j2 > "$work/build.log" 2>&1; then
  tail -40 "$work/build.log"; echo "FAIL: build with VACGRASP_EXCLUDE=$exclude"; exit 1
fi
help=$("$work/bin/vacgrasp" --help)
IFS=';' read -ra want <<< "$present"
for verb in "${want[@]}"; do
  echo "$help" | grep -qE "^  $verb " || { echo "$help"; echo "FAIL: verb '$verb' missing from the variant"; exit 1; }
done
IFS=';' read -ra unwanted <<< "$absent"
for verb in "${unwanted[@]}"; do
  if echo "$help" | grep -qE "^  $verb "; then echo "$help"; echo "FAIL: verb '$verb' present although its library is excluded"; exit 1; fi
done
"$work/bin/vacgrasp" plugins > "$work/plugins.txt"
echo "variant VACGRASP_EXCLUDE=$exclude: OK"
cat "$work/plugins.txt"
