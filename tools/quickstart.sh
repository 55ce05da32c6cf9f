#!/usr/bin/env bash
# iahrl quick start.
#   tools/quickstart.sh demo   install missing Debian packages, build, run the main job
#   tools/quickstart.sh test   install missing Debian packages and the npm test readers, build,
#                              run the whole ctest suite (which then needs no registry), then
#                              build and run the fuzz targets (clang, a build directory of their own);
#                              IAHRL_SANITIZED_TESTS=1 (CI sets it): then the whole suite under
#                              ASan + UBSan (build-asan) and the threaded core under TSan (build-tsan)
#   tools/quickstart.sh extras   also install the @extra packages: PyTorch (golden values, the
#                                training benchmark)
# Both are idempotent: installed packages are skipped and the build is incremental.
# Environment: IAHRL_BUILD_DIR (default: build), CI=true turns warnings into errors.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
build_dir=${IAHRL_BUILD_DIR:-build}
packages_file=tools/deps/debian-packages.txt

log() { printf '[quickstart] %s\n' "$*"; }
die() { printf '[quickstart] error: %s\n' "$*" >&2; exit 1; }

usage() {
  sed -n '2,10p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
  exit 2
}

# 1. Install the Debian packages of tools/deps/debian-packages.txt that are missing.
install_packages() {
  local want=${1:-build} missing=() pkg cmd
  while read -r pkg cmd; do
    [[ -z "$pkg" || "$pkg" == \#* ]] && continue
    # "@extra" marks the packages of `quickstart.sh extras` only
    if [[ "${cmd:-}" == "@extra" ]]; then
      [[ "$want" == extras ]] || continue
      cmd=
    elif [[ "$want" == extras ]]; then
      continue
    fi
    if [[ -n "${cmd:-}" ]] && command -v "$cmd" >/dev/null 2>&1; then
      continue
    fi
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed'; then
      missing+=("$pkg")
    fi
  done < "$packages_file"
  if [[ ${#missing[@]} -eq 0 ]]; then
    log "all Debian packages present"
    return
  fi
  log "installing ${#missing[@]} Debian packages: ${missing[*]}"
  local sudo=()
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null 2>&1 || die "not root and no sudo: install ${missing[*]} by hand"
    sudo=(sudo)
  fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo[@]}" apt-get update -qq
  "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# 2. Configure (once) and build incrementally, Release, all cores.
build() {
  local werror=OFF
  [[ "${CI:-}" == "true" ]] && werror=ON
  if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
    log "configuring $build_dir (Release, IAHRL_WERROR=$werror)"
    cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DIAHRL_WERROR="$werror"
  else
    cmake -S . -B "$build_dir" -DIAHRL_WERROR="$werror" >/dev/null
  fi
  log "building with $(nproc) jobs"
  cmake --build "$build_dir" -j "$(nproc)"
}

# 3a. The main job: what the project can show end to end today. Discovery stays on this host
#     unless the caller set ROS_LOCALHOST_ONLY themselves.
run_demo() {
  export ROS_LOCALHOST_ONLY=${ROS_LOCALHOST_ONLY:-1}
  log "main job: IAHRL on the four-way intersection with the shipped policy (bringup/four_way_iahrl.yaml, 20 episodes)"
  "$build_dir/bin/iahrl" launch bringup/four_way_iahrl.yaml \
      --set metrics.episodes=20 --set metrics.output_dir="$build_dir/demo_results"
  log "proved: the whole stack ran in one container in lockstep — SUMO (libsumo) with traffic that" \
      "ignores right of way, the OMPL route, prediction, the Frenet imagination, the trained attention" \
      "SAC policy (bringup/policies/four_way_iahrl.policy) choosing behaviours every 30 steps, the" \
      "controller — and eval::Metrics printed AR/AS/SR/CR ($build_dir/demo_results/four_way_iahrl.{json,csv,md})." \
      "All tasks and methods: README, \"The driving stack\""
}

# 2b. What the tests need from the npm registry, installed here so that ctest never reaches a
#     registry: the independent MCAP readers of tests/recorder (pinned by its package-lock.json),
#     with `npm ci` into $build_dir/npm/bag_readers; skipped while the lockfile is unchanged.
install_test_tools() {
  local src=tests/recorder/npm dir="${1:-$build_dir}/npm/bag_readers"
  if [[ -f "$dir/package-lock.json" && -d "$dir/node_modules" ]] &&
    cmp -s "$src/package-lock.json" "$dir/package-lock.json"; then
    log "npm test readers present ($dir)"
    return
  fi
  log "installing the npm test readers into $dir (npm ci, pinned by $src/package-lock.json)"
  mkdir -p "$dir"
  cp "$src/package.json" "$src/package-lock.json" "$dir/"
  (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error) ||
    die "npm ci of the test readers failed (the npm registry is needed once, at install)"
}

# 3b. The whole ctest suite; ctest's exit code is ours.
run_tests() {
  log "running ctest"
  ctest --test-dir "$build_dir" --output-on-failure --timeout 600
}

# Configures a build directory of its own once (Release, Ninja, the given options); later runs
# build it incrementally.
configure_once() {
  local dir=$1 what=$2
  shift 2
  [[ -f "$dir/CMakeCache.txt" ]] && return
  log "configuring $dir ($what)"
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
}

# 3c. The fuzz targets (tests/fuzz): a clang build of their own (libFuzzer, ASan, UBSan) in
#     $fuzz_dir; each replays its corpus and its regressions, then runs a bounded number of new
#     inputs (IAHRL_FUZZ_RUNS, default 20000).
fuzz_dir=${IAHRL_FUZZ_BUILD_DIR:-build-fuzz}
run_fuzz() {
  configure_once "$fuzz_dir" "clang, libFuzzer, ASan + UBSan" -DIAHRL_FUZZ=ON \
    -DCMAKE_C_COMPILER=clang-16 -DCMAKE_CXX_COMPILER=clang++-16 \
    -DIAHRL_FUZZ_RUNS="${IAHRL_FUZZ_RUNS:-20000}"
  log "building the fuzz targets"
  cmake --build "$fuzz_dir" -j "$(nproc)"
  log "running the fuzz targets"
  ctest --test-dir "$fuzz_dir" --output-on-failure --timeout 900
}

# 3d. With IAHRL_SANITIZED_TESTS=1: the whole ctest suite again, built with AddressSanitizer and
#     UndefinedBehaviorSanitizer (-DIAHRL_SANITIZE=address,undefined) in $asan_dir. The
#     libraries iahrl runs on are uninstrumented Debian builds: tests/sanitizers/lsan.supp names
#     the leaks reported inside them (none is iahrl's), and new_delete_type_mismatch is off (Fast
#     DDS 2.9 deletes its statistics readers through a base of another size). README, "Sanitizers".
asan_dir=${IAHRL_ASAN_BUILD_DIR:-build-asan}
run_sanitized_tests() {
  [[ ${IAHRL_SANITIZED_TESTS:-0} == 1 ]] || return 0
  configure_once "$asan_dir" "ASan + UBSan" -DIAHRL_SANITIZE=address,undefined
  log "building the sanitized suite"
  cmake --build "$asan_dir" -j "$(nproc)"
  install_test_tools "$asan_dir"
  log "running ctest under ASan + UBSan"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:detect_odr_violation=0:new_delete_type_mismatch=0 \
    LSAN_OPTIONS="suppressions=$here/tests/sanitizers/lsan.supp:print_suppressions=0" \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir "$asan_dir" --output-on-failure --timeout 900
}

# 3e. With IAHRL_SANITIZED_TESTS=1: ThreadSanitizer on the threaded core (the executor and its
#     lazy wake, the container, StepSync, the recorder) in $tsan_dir, only those tests and what
#     they load built; tests/sanitizers/tsan.supp names the uninstrumented Debian libraries whose
#     own reports it hides.
tsan_dir=${IAHRL_TSAN_BUILD_DIR:-build-tsan}
tsan_tests=(graph_basics_test graph_container_test graph_step_sync_test recorder_test)
run_tsan_tests() {
  [[ ${IAHRL_SANITIZED_TESTS:-0} == 1 ]] || return 0
  configure_once "$tsan_dir" "TSan" -DIAHRL_SANITIZE=thread -DIAHRL_NATIVE=OFF
  log "building the TSan tests"
  cmake --build "$tsan_dir" -j "$(nproc)" --target "${tsan_tests[@]}" iahrl_demo_components \
    iahrl_bench_components iahrl_recorder
  local t bin domain=220  # after the suites, beside none of their domains (10 up)
  # Only what these tests load is built: the loader test that loads every indexed plugin runs in
  # the other suites. setarch -R: GCC 12's TSan cannot map its shadow with full ASLR on kernels
  # with more than 28 bits of mmap randomisation.
  local filter=--gtest_filter=-PluginLoader.EveryIndexedClassLoads
  for t in "${tsan_tests[@]}"; do
    bin=$(find "$tsan_dir/tests" -type f -name "$t" -perm -u+x 2>/dev/null | head -1 || true)
    [[ -n $bin ]] || die "no $t in $tsan_dir"
    log "running $t under TSan (domain $domain)"
    TSAN_OPTIONS="suppressions=$here/tests/sanitizers/tsan.supp:halt_on_error=1" \
      IAHRL_TEST_DOMAIN=$domain ROS_DOMAIN_ID=$domain ROS_LOCALHOST_ONLY=1 \
      setarch "$(uname -m)" -R "$bin" "$filter" ||
      die "$t failed under ThreadSanitizer"
    domain=$((domain + 1))
  done
}

[[ $# -eq 1 ]] || usage
case "$1" in
  demo) install_packages; build; run_demo ;;
  test) install_packages; build; install_test_tools; run_tests; run_fuzz; run_sanitized_tests
    run_tsan_tests ;;
  extras) install_packages; install_packages extras ;;
  -h|--help) usage ;;
  *) usage ;;
esac
