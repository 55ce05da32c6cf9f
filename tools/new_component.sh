#!/usr/bin/env bash
# Makes a new component from components/_template/ (and its test from tests/_template/):
#   tools/new_component.sh NAME Class [--root DIR]
# NAME (snake_case) becomes the folder, the C++ namespace (NAME::Class, iahrl::NAME for the core)
# and the file names; Class (CamelCase) the component class. It adds one add_subdirectory() line
# to components/CMakeLists.txt and one to tests/CMakeLists.txt, the only existing files it touches.
# --root: the source tree to work in (default: this checkout).
set -euo pipefail

usage() {
  sed -n '2,7p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
  exit 2
}
die() { printf 'new_component: %s\n' "$*" >&2; exit 1; }

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
args=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --root) root=$2; shift 2 ;;
    -h | --help) usage ;;
    *) args+=("$1"); shift ;;
  esac
done
[[ ${#args[@]} -eq 2 ]] || usage
name=${args[0]} class=${args[1]}
[[ $name =~ ^[a-z][a-z0-9_]*$ ]] || die "NAME must be snake_case ([a-z][a-z0-9_]*), got '$name'"
[[ $class =~ ^[A-Z][A-Za-z0-9]*$ ]] || die "Class must be CamelCase ([A-Z][A-Za-z0-9]*), got '$class'"
case $name in
  template | skeleton | driving_core | graph | idl | iahrl) die "'$name' is taken" ;;
esac
cd "$root"
[[ -d components/_template && -d tests/_template ]] || die "no components/_template in $root"
[[ ! -e components/$name ]] || die "components/$name exists"
[[ ! -e tests/$name ]] || die "tests/$name exists"

# 1. Copy, renaming files and identifiers (skeleton -> NAME, EgoSpeedLimit -> Class).
copy() {
  local from=$1 to=$2 f rel out
  while IFS= read -r -d '' f; do
    rel=${f#"$from"/}
    out="$to/${rel//skeleton/$name}"
    mkdir -p "$(dirname "$out")"
    sed -e "s/skeleton/$name/g" -e "s/EgoSpeedLimit/$class/g" -e "s/_template/$name/g" "$f" >"$out"
  done < <(find "$from" -type f -print0)
}
copy components/_template "components/$name"
copy tests/_template "tests/$name"

# 2. One line in each CMakeLists.txt.
echo "add_subdirectory($name)" >>components/CMakeLists.txt
echo "add_subdirectory($name)" >>tests/CMakeLists.txt

echo "new_component: components/$name/ ($name::$class) and tests/$name/; rebuild, then"
echo "  ctest --test-dir build -R ${name}_test"
echo "and replace the template's speed limit with your component's work (components/README.md)."
