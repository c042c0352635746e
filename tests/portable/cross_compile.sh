#!/usr/bin/env bash
# cross_compile.sh TARGET ROOT OUTDIR - compile every portable libracs source
# with a cross compiler, warnings as errors; print what it compiled.
set -eu
target=$1 root=$2 out=$3
mkdir -p "$out"
case $target in
  avr) cc=avr-gcc; flags=(-mmcu=atmega328p -Os) ;;
  arm) cc=arm-none-eabi-gcc; flags=(-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -O2) ;;
  *) echo "unknown target $target" >&2; exit 2 ;;
esac
command -v "$cc" >/dev/null || { echo "$cc not found: run scripts/deps.sh" >&2; exit 1; }
n=0; bytes=0
for src in "$root"/lib/libracs/src/*.c; do
  obj="$out/$(basename "${src%.c}").o"
  "$cc" "${flags[@]}" -std=c99 -Wall -Wextra -Wpedantic -Werror -DRACS_BUILDING_LIBRARY \
    -I"$root/lib/libracs/include" -I"$root/lib/libracs/src" -c "$src" -o "$obj"
  n=$((n + 1))
done
size=$(${cc%gcc}size -t "$out"/*.o | awk 'END {print $1 + $2}')
echo "$target: $n portable sources compiled with $cc, warning-free ($size bytes text+data)"
