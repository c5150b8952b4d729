#!/usr/bin/env bash
# reflex quick start. Run as root on Debian 12 (it installs what is missing with apt-get).
#   ./run.sh vision [ARGS]  install, build, run the vision system on the synthetic field
#   ./run.sh test           install, build (normal, ASan+UBSan, TSan) and run every test
#   ./run.sh build          install and build only (build/release)
#   ./run.sh bench          install, build and run the benchmarks (results in build/release/bench)
set -euo pipefail
cd "$(dirname "$0")"
top=$PWD
jobs=$(nproc)
# ccache (when installed) keyed on paths relative to the checkout, so a second clone or CI reuses
# the objects of an earlier build of the same sources.
export CCACHE_BASEDIR="$top" CCACHE_NOHASHDIR=1

install_deps() {
  local missing=()
  while read -r pkg; do
    [[ -z "$pkg" || "$pkg" == \#* ]] && continue
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
  done < config/debian-packages.txt
  if ((${#missing[@]})); then
    if [[ $EUID -ne 0 ]]; then
      echo "run.sh: missing Debian packages: ${missing[*]} — run as root, or: sudo apt-get install ${missing[*]}" >&2
      exit 1
    fi
    echo "run.sh: installing ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}

# npm packages of the team's browser and MCAP tests (tests/linux_side/team/js: puppeteer-core,
# @mcap/core, @foxglove/omgidl-*; versions locked in its package-lock.json), installed into that
# folder when missing or older than the lock. Debian's npm is installed only when there is none.
install_npm() {
  local dir=tests/linux_side/team/js
  if ! command -v npm >/dev/null; then
    [[ $EUID -eq 0 ]] || { echo "run.sh: npm missing — the team's browser and MCAP tests will skip (sudo apt-get install npm)" >&2; return 0; }
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends npm
  fi
  if [[ ! -d $dir/node_modules || $dir/package-lock.json -nt $dir/node_modules ]]; then
    echo "run.sh: installing the npm packages of $dir"
    (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error) && touch "$dir/node_modules"
  fi
}

# Line tables only (-g1): stack traces keep file:line, compile and link stay fast on 2 cores.
release_flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG"
               "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG")
# Sanitizer builds: -O1 (fast to compile, still fast enough to run) with assertions on.
sanitizer_flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1"
                 "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1" -DREFLEX_BUILD_BENCH=OFF)

# configure_build DIR [cmake args...] [-- build args...]
configure_build() {
  local dir=$1; shift
  local cfg=() bld=()
  while (($#)); do [[ $1 == -- ]] && { shift; bld=("$@"); break; }; cfg+=("$1"); shift; done
  cmake -S "$top" -B "$dir" "${cfg[@]}" >/dev/null
  cmake --build "$dir" -j "$jobs" "${bld[@]}"
}

cmd=${1:-vision}; shift || true
case "$cmd" in
  build)
    install_deps
    configure_build build/release "${release_flags[@]}" -DREFLEX_WERROR=ON
    ;;
  vision)
    install_deps
    install_npm
    configure_build build/release "${release_flags[@]}" -DREFLEX_WERROR=ON
    exec build/release/bin/reflex-vision --config config/robot.yaml "$@"
    ;;
  test)
    install_deps
    install_npm
    SECONDS=0
    echo "== normal build (-Werror) =="
    configure_build build/release "${release_flags[@]}" -DREFLEX_WERROR=ON
    (cd build/release && ctest --output-on-failure -j "$jobs")
    echo "run.sh: normal build and tests took ${SECONDS}s"
    echo "== ASan+UBSan build =="
    configure_build build/asan "${sanitizer_flags[@]}" -DREFLEX_WERROR=ON -DREFLEX_SANITIZE=address,undefined
    (cd build/asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
       ctest --output-on-failure -j "$jobs" -LE no-asan)
    echo "run.sh: ASan+UBSan build and tests done at ${SECONDS}s"
    echo "== TSan build (concurrency tests) =="
    configure_build build/tsan "${sanitizer_flags[@]}" -DREFLEX_WERROR=ON -DREFLEX_SANITIZE=thread -- --target concurrency-tests
    (cd build/tsan && TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=$top/tests/tsan.supp \
       ctest --output-on-failure -j "$jobs" -L concurrency)
    echo "run.sh: all test builds passed in ${SECONDS}s"
    ;;
  bench)
    install_deps
    configure_build build/release "${release_flags[@]}" -DREFLEX_WERROR=ON
    tests/bench/run-all build/release
    ;;
  *)
    sed -n '2,7p' "$0" >&2; exit 2 ;;
esac
