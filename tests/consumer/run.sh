#!/usr/bin/env bash
# The installed C library, used from outside (make test-install): installs the
# double build (build/) and the float build (build-float/) of the core and the
# baselines into two prefixes under WORK, then builds tests/consumer against
# each twice, with find_package(osampc) and with pkg-config, and runs it.
# The two build trees must be configured and their osampc_core and
# osampc_baselines built (the Makefile does that).
# Usage: tests/consumer/run.sh WORK   (e.g. build/install-test)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
work=$(mkdir -p "$1" && cd "$1" && pwd)
cc=${CC:-cc}

for real in double float; do
  case $real in double) tree=$root/build ;; float) tree=$root/build-float ;; esac
  prefix=$work/prefix-$real
  rm -rf "$prefix"
  cmake --install "$tree" --prefix "$prefix" >/dev/null
  echo "== $real build installed in $prefix:"
  (cd "$prefix" && find . -type f | sort | sed 's/^/   /')

  echo "== consumer, find_package(osampc), $real:"
  cmake -S "$here" -B "$work/consumer-cmake-$real" -DCMAKE_PREFIX_PATH="$prefix" \
        -DEXPECT_REAL=$real -DCMAKE_BUILD_TYPE=Release | grep 'osampc'
  cmake --build "$work/consumer-cmake-$real" >/dev/null
  "$work/consumer-cmake-$real/consumer"

  echo "== consumer, pkg-config osampc-baselines, $real:"
  pc_path=$(dirname "$(find "$prefix" -name osampc.pc)")
  flags=$(PKG_CONFIG_PATH=$pc_path pkg-config --cflags osampc-baselines)
  libs=$(PKG_CONFIG_PATH=$pc_path pkg-config --libs osampc-baselines)
  echo "   cflags: $flags"
  echo "   libs:   $libs"
  # shellcheck disable=SC2086  # word splitting of the pkg-config flags is intended
  "$cc" -std=c99 -Wall -Wextra -Werror -DEXPECT_REAL_$real $flags "$here/main.c" $libs \
        -o "$work/consumer-pkgconfig-$real"
  "$work/consumer-pkgconfig-$real"
done
