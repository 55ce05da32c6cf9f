#!/usr/bin/env bash
# Every component depends on the framework (graph/), the messages (idl/) and the driving core
# (components/driving_core/) only: a quoted #include in components/<name>/ must name a file of
# that component, a framework or driving-core header, or a generated message header; and no
# component's CMakeLists.txt links another component's libraries.
# usage: components_layering_test.sh SOURCE_DIR
set -uo pipefail
root=$1
cd "$root/components" || exit 1
bad=0
for dir in */; do
  c=${dir%/}
  [[ $c == driving_core ]] && continue
  while IFS=: read -r file line include; do
    inc=$(sed -E 's/.*#include "([^"]+)".*/\1/' <<<"$include")
    case $inc in
      iahrl/graph/* | iahrl/driving/* | iahrl/idl/* | */msg/*) continue ;;
    esac
    # the component's own files, relative to the including file or to its src/
    [[ -e "$(dirname "$file")/$inc" || -e "$c/src/$inc" || -e "$c/$inc" ]] && continue
    echo "components/$file:$line: includes \"$inc\", which is not $c's own file, the framework's," \
      "the driving core's or a message header"
    bad=1
  done < <(grep -rn '^#include "' "$c" --include='*.cpp' --include='*.hpp' --include='*.inc')
  # libraries of other components: every iahrl_<x>_core / iahrl_sim named in its CMakeLists.txt
  for lib in $(grep -oE 'iahrl_[a-z]+(_core|_components)?\b' "$c/CMakeLists.txt" | sort -u); do
    case $lib in
      iahrl_driving_core | iahrl_driving_msgs | iahrl_warnings | iahrl_files | iahrl_${c}* | \
        iahrl_add_component) continue ;;
    esac
    if grep -rqE "add_library\($lib\b" --include=CMakeLists.txt .; then
      owner=$(grep -rlE "add_library\($lib\b" --include=CMakeLists.txt . | head -1)
      [[ $owner == ./$c/* ]] && continue
      echo "components/$c/CMakeLists.txt: links $lib of ${owner#./}"
      bad=1
    fi
  done
done
if [[ $bad -ne 0 ]]; then
  echo "layering: FAILED"
  exit 1
fi
echo "layering: every component depends on graph/, idl/ and components/driving_core/ only"
