#!/usr/bin/env bash
# The controller core on an emulated Cortex-M4F (make test-qemu):
#  1. host: build the float core and record_vectors (CMakeLists.txt here), which
#     flies the two cases of replay.c and writes vectors_native.c and
#     vectors_reference.c (the two libm set-ups, see replay_main.c);
#  2. cross: build the core with the flags of core/embedded_check.sh, the
#     replay harness and each vector set into an ELF for the netduinoplus2
#     machine (STM32F405, Cortex-M4F at 168 MHz, the Crazyflie 2.1's MCU);
#  3. run it in qemu-system-arm with -icount (instruction counting, see
#     insn_counter.h); semihosting carries its output and its exit code.
# Usage: tests/embedded/qemu_test.sh [BUILD_DIR]   (default build/qemu). Exit 0 = both pass.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build/qemu}
CC=${ARM_CC:-arm-none-eabi-gcc}
ICOUNT_SHIFT=7  # insn_counter.h: INSN_ICOUNT_SHIFT

cmake -S "$here" -B "$build/host" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build/host" -j "$(nproc)" >/dev/null

mkdir -p "$build/m4f"
flags=(-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -O2 -DOSA_SINGLE
       -std=c99 -Wall -Wextra -Werror -Wdouble-promotion -ffunction-sections -fdata-sections
       -I "$root/core/include" -I "$here")
compile() { # compile SRC OBJ [FLAGS...]
  local src=$1 obj=$2; shift 2
  "$CC" "${flags[@]}" "$@" -c "$src" -o "$obj"
}
common=()
for src in "$root"/core/src/*.c "$here"/{startup,semihosting,insn_counter,replay}.c; do
  compile "$src" "$build/m4f/$(basename "$src" .c).o"
  common+=("$build/m4f/$(basename "$src" .c).o")
done
# native: the M4F with newlib's float libm against the host with glibc's (the real
# firmware; its instruction counts are the figures). reference: both sides with
# reference_math.c, the strict 4-ulp check of compiler and FPU.
for libm in native reference; do
  objs=("${common[@]}")
  compile "$build/host/vectors_$libm.c" "$build/m4f/vectors_$libm.o"
  objs+=("$build/m4f/vectors_$libm.o")
  if [ "$libm" = reference ]; then
    compile "$here/reference_math.c" "$build/m4f/reference_math.o"
    compile "$here/replay_main.c" "$build/m4f/replay_main_$libm.o" -DREPLAY_REFERENCE_MATH
    objs+=("$build/m4f/reference_math.o")
  else
    compile "$here/replay_main.c" "$build/m4f/replay_main_$libm.o"
  fi
  objs+=("$build/m4f/replay_main_$libm.o")
  "$CC" "${flags[@]}" -nostartfiles -T "$here/link.ld" -Wl,--gc-sections \
        -o "$build/m4f/replay_$libm.elf" "${objs[@]}" -lm -lc -lgcc
done

status=0
for libm in native reference; do
  timeout 600 qemu-system-arm -machine netduinoplus2 -nographic -monitor none -serial none \
    -semihosting-config enable=on,target=native -icount shift=$ICOUNT_SHIFT \
    -kernel "$build/m4f/replay_$libm.elf" || status=1
done
exit $status
