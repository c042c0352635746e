#!/usr/bin/env bash
# install_example.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -eu
build=$1 src=$2 work=$3
rm -rf "$work"; mkdir -p "$work"
prefix="$work/prefix"
cmake --install "$build" --prefix "$prefix" >/dev/null
test -f "$prefix/include/racs/racs.h"
test -f "$prefix/lib/pkgconfig/racs.pc" || test -f "$prefix/lib64/pkgconfig/racs.pc" || {
  libdir=$(ls -d "$prefix"/lib/*/pkgconfig 2>/dev/null | head -n1); test -n "$libdir"; }

# 1. CMake: find_package(racs) -> racs::racs
cmake -S "$src/examples/integrator" -B "$work/cmake-build" -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$work/cmake-build" >/dev/null
out1=$(LD_LIBRARY_PATH="$prefix/lib" "$work/cmake-build/racs_integrator_example")
echo "cmake build:      $out1" | head -n 3

# 2. pkg-config + plain make, static and shared
pc=$(dirname "$(find "$prefix" -name racs.pc | head -n1)")
make -s -C "$src/examples/integrator" -f Makefile.pkgconfig OUT="$work/make-build" PKG_CONFIG_PATH="$pc"
out2=$(LD_LIBRARY_PATH="$prefix/lib" "$work/make-build/racs_integrator_example")
echo "pkg-config build: $out2" | head -n 3
# The shared build must resolve libracs through its SONAME.
readelf -d "$work/make-build/racs_integrator_example" | grep -q 'libracs.so.0' \
  || { echo "example is not linked against libracs.so.0" >&2; exit 1; }
[ "$out1" = "$out2" ] || { echo "the two builds disagree" >&2; exit 1; }
echo "installed library OK: both builds run and agree"
