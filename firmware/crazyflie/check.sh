#!/usr/bin/env bash
# The Crazyflie out-of-tree controller's checks (make test-crazyflie):
#  1. src/core/ holds one wrapper per core source (core/src/*.c), each listed in its Kbuild;
#  2. the app's sources compile for the Crazyflie 2.x (STM32F405) with arm-none-eabi-gcc, the
#     firmware's flags (-std=gnu11, -Os, -Wall -Wmissing-braces -Wdouble-promotion) plus
#     -Wextra -Werror, in the three modes (box, rotor QP, osa-flight), against the firmware's interface headers at
#     CRAZYFLIE_BASE; no soft double calls, no malloc;
#  3. the host flight (tests/crazyflie/): the same sources fly the simulator.
# usage: check.sh [CRAZYFLIE_BASE] [BUILD_DIR]
# CRAZYFLIE_BASE defaults to the vendored headers beside the repository
# (../shared/vendor/crazyflie-firmware); if they are absent, nothing is run.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
# The calls the core may make on the M4F: the embedded check's list (core/embedded_check.sh).
allowed=$(sed -n "s/^allowed='\(.*\)'$/\1/p" "$root/core/embedded_check.sh")
[ -n "$allowed" ] || { echo "crazyflie check: no allowed-calls list in core/embedded_check.sh" >&2; exit 1; }
base=${1:-$root/../shared/vendor/crazyflie-firmware}
build=${2:-$root/build/crazyflie}
if [ ! -f "$base/src/modules/interface/stabilizer_types.h" ]; then
  echo "NOT RUN: Crazyflie checks need the firmware's interface headers at $base" \
       "(a crazyflie-firmware checkout, or ../shared/vendor/crazyflie-firmware)"
  exit 0
fi
base=$(cd "$base" && pwd)

# 1. The firmware build's copy of the core's source list.
want=$(cd "$root/core/src" && ls *.c | sort)
have=$(cd "$here/src/core" && ls *.c | sort)
listed=$(sed -n 's/^obj-y += \(.*\)\.o$/\1.c/p' "$here/src/core/Kbuild" | sort)
if [ "$want" != "$have" ] || [ "$want" != "$listed" ]; then
  echo "crazyflie check FAILED: firmware/crazyflie/src/core/ and its Kbuild must hold exactly" \
       "core/src/*.c:" >&2
  diff <(echo "$want") <(echo "$have") >&2 || true
  diff <(echo "$want") <(echo "$listed") >&2 || true
  exit 1
fi
for f in "$here"/src/core/*.c; do
  grep -q "^#include \"../../../../core/src/$(basename "$f")\"$" "$f" ||
    { echo "crazyflie check FAILED: $f does not include core/src/$(basename "$f")" >&2; exit 1; }
done

# 2. Cross compile, as the firmware's Kbuild would (its KBUILD_CFLAGS and ARCH_CFLAGS).
if command -v arm-none-eabi-gcc >/dev/null; then
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
  flags=(-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -fno-math-errno
         -std=gnu11 -Os -Wall -Wmissing-braces -Wdouble-promotion -Wextra -Werror
         -ffunction-sections -fdata-sections -DCRAZYFLIE_FW -DCONFIG_CONTROLLER_OOT=1 -DOSA_SINGLE
         -I "$here/src" -I "$root/core/include"
         -I "$base/src/modules/interface" -I "$base/src/modules/interface/controller"
         -I "$base/src/hal/interface" -I "$base/src/utils/interface/lighthouse")
  # The sources the Kbuild files name: src/Kbuild's objects and those of its src/core/.
  grep -qx 'obj-y += core/' "$here/src/Kbuild" ||
    { echo "crazyflie check FAILED: src/Kbuild does not build core/" >&2; exit 1; }
  mapfile -t srcs < <(sed -n "s|^obj-y += \(.*\)\.o\$|$here/src/\1.c|p" "$here/src/Kbuild";
                      sed -n "s|^obj-y += \(.*\)\.o\$|$here/src/core/\1.c|p" "$here/src/core/Kbuild")
  for mode in OSA_CF_FORCE OSA_CF_FORCE_TORQUE OSA_CF_FLIGHT; do
    mkdir -p "$out/$mode"
    for src in "${srcs[@]}"; do
      arm-none-eabi-gcc "${flags[@]}" -DOSA_CF_OUTPUT=$mode -c "$src" \
        -o "$out/$mode/$(basename "$src" .c).o"
    done
    bad=$(arm-none-eabi-nm -u "$out/$mode"/*.o | awk 'NF == 2 {print $2}' | sort -u |
          grep -Ev "$allowed" || true)
    if [ -n "$bad" ]; then
      echo "crazyflie check FAILED: the app calls outside float libm ($mode):" $bad >&2
      exit 1
    fi
    read -r text data bss _ < <(arm-none-eabi-size -t "$out/$mode"/*.o | tail -1)
    echo "crazyflie compile check ($mode): $(ls "$out/$mode" | wc -l) objects for the STM32F405," \
         "code $text B, data $data B, bss $bss B (the one static controller instance)"
  done
else
  echo "NOT RUN: the Crazyflie compile check needs arm-none-eabi-gcc (apt-get install gcc-arm-none-eabi)"
fi

# 3. Host flight.
cmake -S "$root/tests/crazyflie" -B "$build" -DCRAZYFLIE_BASE="$base" >/dev/null
cmake --build "$build" -j "${JOBS:-2}" >/dev/null
"$build/test_crazyflie_force"
"$build/test_crazyflie_force_torque"
"$build/test_crazyflie_flight"
