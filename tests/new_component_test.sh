#!/usr/bin/env bash
# tools/new_component.sh on a scratch copy of the template: the files it makes, the names it
# replaces, the two lines it adds, and the errors it gives.
# usage: new_component_test.sh SOURCE_DIR
set -uo pipefail
src=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/components" "$work/tests"
cp -r "$src/components/_template" "$work/components/"
cp -r "$src/tests/_template" "$work/tests/"
cp "$src/components/CMakeLists.txt" "$work/components/"
cp "$src/tests/CMakeLists.txt" "$work/tests/"
fail() { echo "FAIL: $*"; exit 1; }

"$src/tools/new_component.sh" lane_watch LaneWatch --root "$work" >/dev/null || fail "the script failed"
for f in components/lane_watch/lane_watch_component.cpp components/lane_watch/src/lane_watch_core.hpp \
  components/lane_watch/src/lane_watch_core.cpp components/lane_watch/CMakeLists.txt \
  components/lane_watch/params.yaml components/lane_watch/README.md \
  tests/lane_watch/CMakeLists.txt tests/lane_watch/lane_watch_test.cpp; do
  [[ -f $work/$f ]] || fail "$f was not made"
done
if grep -rn "skeleton\|EgoSpeedLimit\|_template" "$work/components/lane_watch" "$work/tests/lane_watch"; then
  fail "template names left in the copy"
fi
grep -q "IAHRL_REGISTER_COMPONENT(lane_watch::LaneWatch)" \
  "$work/components/lane_watch/lane_watch_component.cpp" || fail "no registration of lane_watch::LaneWatch"
[[ $(tail -n1 "$work/components/CMakeLists.txt") == "add_subdirectory(lane_watch)" ]] ||
  fail "components/CMakeLists.txt does not end with add_subdirectory(lane_watch)"
[[ $(tail -n1 "$work/tests/CMakeLists.txt") == "add_subdirectory(lane_watch)" ]] ||
  fail "tests/CMakeLists.txt does not end with add_subdirectory(lane_watch)"
changed=$(diff -rq "$src/components/_template" "$work/components/_template"; \
  diff -q "$src/components/CMakeLists.txt" "$work/components/CMakeLists.txt"; \
  diff -q "$src/tests/CMakeLists.txt" "$work/tests/CMakeLists.txt")
[[ $(grep -c . <<<"$changed") -eq 2 ]] || fail "it touched other existing files: $changed"

"$src/tools/new_component.sh" lane_watch Other --root "$work" 2>/dev/null && fail "an existing NAME was accepted"
"$src/tools/new_component.sh" LaneWatch2 X --root "$work" 2>/dev/null && fail "a CamelCase NAME was accepted"
"$src/tools/new_component.sh" ok lower --root "$work" 2>/dev/null && fail "a lower-case Class was accepted"
echo "new_component: every check passed"
