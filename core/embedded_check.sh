#!/usr/bin/env bash
# The controller core as a Cortex-M4F build (float, hard FPU): it must compile
# clean under -std=c99 -Wall -Wextra -Werror -Wdouble-promotion, have no
# writable data (no globals), and call nothing but single-precision libm and
# memcpy: no soft double (__aeabi_d*), no malloc, no I/O. Prints its size.
set -euo pipefail
CC=${ARM_CC:-arm-none-eabi-gcc}
here=$(cd "$(dirname "$0")" && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
flags=(-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -O2 -DOSA_SINGLE
       -std=c99 -Wall -Wextra -Werror -Wdouble-promotion -I "$here/include")
for src in "$here"/src/*.c; do
  "$CC" "${flags[@]}" -c "$src" -o "$out/$(basename "$src" .c).o"
done
allowed='^(sqrtf|sinf|cosf|expf|expm1f|asinf|atan2f|fmodf|fabsf|memcpy|memset|osa_[A-Za-z0-9_]+)$'
bad=$(arm-none-eabi-nm -u "$out"/*.o | awk 'NF == 2 {print $2}' | sort -u | grep -Ev "$allowed" || true)
if [ -n "$bad" ]; then
  echo "embedded check FAILED: the core calls outside single-precision libm:" >&2
  echo "$bad" >&2
  exit 1
fi
read -r text data bss _ < <(arm-none-eabi-size -t "$out"/*.o | tail -1)
if [ "$data" != 0 ] || [ "$bss" != 0 ]; then
  echo "embedded check FAILED: writable data $data B, bss $bss B (the core has no globals)" >&2
  exit 1
fi
echo "embedded check: Cortex-M4F float build OK, code $text B, no writable data, only float libm calls"
