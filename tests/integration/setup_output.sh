#!/usr/bin/env bash
# deploy/shoal's own output (issue 17, friction 2), on a copy of the script in a small project of
# its own (so the suite never builds shoal inside itself): a first set-up says it configures and
# shows the build's progress; a second one, with nothing changed, builds nothing and prints
# nothing; after a source file changes, it builds again.
# Usage: setup_output.sh SOURCE_DIR
set -euo pipefail
src=$(cd "$1" && pwd)
work=$(mktemp -d /tmp/shoal-setup.XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

root=$work/project
mkdir -p "$root/deploy/mcap/node_modules" "$root/common"
cp "$src/deploy/shoal" "$root/deploy/shoal"
# The MCAP writer's packages as installed (npm ci is not this test's).
cp "$src/deploy/mcap/package.json" "$src/deploy/mcap/package-lock.json" "$root/deploy/mcap/"
touch "$root/deploy/mcap/node_modules/.package-lock.json"
cat >"$root/CMakeLists.txt" <<'EOF'
cmake_minimum_required(VERSION 3.20)
project(setup_output C)
option(SHOAL_SANITIZE "deploy/shoal passes it" OFF)
foreach(i RANGE 1 12)
  file(WRITE ${CMAKE_BINARY_DIR}/gen${i}.c "int f${i}(void) { return ${i}; }\n")
  add_library(part${i} STATIC ${CMAKE_BINARY_DIR}/gen${i}.c)
endforeach()
add_executable(tool ${CMAKE_SOURCE_DIR}/common/main.c)
target_link_libraries(tool part1 part2 part3 part4 part5 part6 part7 part8 part9 part10 part11 part12)
EOF
printf 'int main(void) { return 0; }\n' >"$root/common/main.c"

setup() {  # LABEL: deploy/shoal setup, its stderr and stdout into LABEL.out
  SHOAL_JOBS=2 "$root/deploy/shoal" setup >"$work/$1.out" 2>&1 || { cat "$work/$1.out" >&2; fail "deploy/shoal setup ($1) failed"; }
}

setup first
grep -q "^shoal: configuring $root/build" "$work/first.out" || { cat "$work/first.out" >&2; fail "the first set-up does not say it configures"; }
grep -q "^shoal: building build: [0-9]* %" "$work/first.out" || { cat "$work/first.out" >&2; fail "the first build shows no progress"; }
if grep -qE "Built target|Building C object|Linking C" "$work/first.out"; then
  cat "$work/first.out" >&2; fail "the build's own target lines came through"
fi
[ -x "$root/build/tool" ] || fail "the first set-up built nothing"
echo "ok: a first set-up: $(grep -c '' "$work/first.out") lines: $(tr '\n' '|' <"$work/first.out" | cut -c1-300)"

built=$(stat -c %Y "$root/build/tool")
sleep 1.1  # mtimes in whole seconds on some file systems
setup second
[ ! -s "$work/second.out" ] || { cat "$work/second.out" >&2; fail "a set-up with nothing changed printed something"; }
[ "$(stat -c %Y "$root/build/tool")" = "$built" ] || fail "a set-up with nothing changed rebuilt the tool"
echo "ok: a second set-up with nothing changed printed nothing and built nothing"

printf 'int main(void) { return 1 - 1; }\n' >"$root/common/main.c"
setup third
[ "$(stat -c %Y "$root/build/tool")" != "$built" ] || { cat "$work/third.out" >&2; fail "a changed source was not rebuilt"; }
echo "ok: after a source changed, set-up built again"
