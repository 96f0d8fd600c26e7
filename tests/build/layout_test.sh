#!/usr/bin/env bash
# Keeps docs/architecture.md true: the dependency rules of the layout, checked
# on the sources. Usage: layout_test.sh SOURCE_DIR
set -uo pipefail
src=$1
fail=0
check() {  # check "what" "pattern" paths...
  local what=$1 pattern=$2; shift 2
  local hits
  hits=$(grep -rnE --include='*.cc' --include='*.hpp' --include='*.h' --include='*.cpp' "$pattern" "$@" 2>/dev/null)
  if [[ -n "$hits" ]]; then
    echo "FAIL: $what:"; echo "$hits"; fail=1
  fi
}
dds='#include [<"](fastdds/|fastrtps/|dds/|ddsc/|ddsi/)'
# libs/: plain C++, no SDK, no runtime, no CLI, no DDS.
check "libs/ includes the component SDK" '#include [<"]vacgrasp/component\.hpp' "$src/libs"
check "libs/ includes a runtime header" '#include [<"]vacgrasp/(runtime|testing)/' "$src/libs"
check "libs/ includes a CLI header" '#include [<"](CLI/|cxxopts)' "$src/libs"
check "libs/ includes a DDS header" "$dds" "$src/libs"
# components/: no DDS header; time from ctx.now(), never the system clock.
check "a component includes a DDS header" "$dds" "$src/components"
check "a component reads the system clock (use ctx.now())" 'system_clock' "$src/components"
# The runtime core (runtime/src, runtime/include) includes no DDS header (the
# transports do) and no algorithm library.
check "the runtime core includes a DDS header" "$dds" "$src/runtime/src" "$src/runtime/include"
check "the runtime includes an algorithm library" '#include [<"]vacgrasp/(perception|grasp|grasp_planner|synthetic|cloud_io|gripper_sim)/' "$src/runtime"
# Fast DDS only in its transport folder, Cyclone only in its.
check "Fast DDS outside runtime/transport/fastdds" '#include [<"](fastdds/|fastrtps/)' "$src/runtime/src" "$src/runtime/transport/cyclonedds" "$src/tools" "$src/components" "$src/libs"
check "Cyclone DDS outside runtime/transport/cyclonedds" '#include [<"](dds/dds\.h|ddsc/|ddsi/)' "$src/runtime/src" "$src/runtime/transport/fastdds" "$src/tools" "$src/components" "$src/libs"
# No CLI verb outside tools/.
check "a CLI command outside tools/" '\brun_[a-z]+_command\b|int [a-z_]+_command\(' "$src/libs" "$src/runtime" "$src/components"
if [[ $fail -eq 0 ]]; then echo "layout: OK"; fi
exit $fail
