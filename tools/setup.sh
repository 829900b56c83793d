#!/usr/bin/env bash
# Idempotent set-up for astrodeck on Debian 12 (run as root).
#
#   tools/setup.sh deps      install missing Debian packages only
#   tools/setup.sh build     deps + configure + build (default)
#   tools/setup.sh test      build + run the whole test suite with ctest, then the
#                            sanitizer stage below
#   tools/setup.sh sanitize  the sanitizer stage alone: the core, pipeline and io tests and
#                            the fuzz targets built with ASan+UBSan into build-asan/ and run
#   tools/setup.sh demo      build + run the end-to-end demo
#
# Environment: BUILD_DIR (default build), BUILD_TYPE (default RelWithDebInfo),
# ASTRODECK_SANITIZE=ON to build with AddressSanitizer and UBSan.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

BUILD_DIR="${BUILD_DIR:-build}"
BUILD_TYPE="${BUILD_TYPE:-RelWithDebInfo}"
SANITIZE="${ASTRODECK_SANITIZE:-OFF}"

# Every build and run dependency. Each is a Debian 12 package; nothing else is fetched.
# cyclonedds-dev, cyclonedds-tools: the Cyclone DDS interop test (tests/cyclone); iproute2: the
# network namespaces of the multi-host and Cyclone tests. libssl-dev, openssl: DDS Security
# (deploy/security/make_security.sh, the documents checked before Fast DDS reads them).
# chromium: the report test renders astrodeck report's HTML headless (tests/cli/test_report_cli.cpp).
PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools default-jre-headless
  libeigen3-dev libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libyaml-cpp-dev liberfa-dev libzstd-dev zlib1g-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  cyclonedds-dev cyclonedds-tools iproute2 libssl-dev openssl
  chromium
)
# The independent MCAP check (tools/mcap-check) runs on Node with npm packages pinned in its
# package-lock.json. Debian's nodejs and npm when no node is installed (a machine that has
# Node from elsewhere keeps it: Debian's npm would conflict with it).
NODE_PACKAGES=(nodejs npm)

log() { printf '[setup] %s\n' "$*" >&2; }

install_deps() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if [ ${#missing[@]} -eq 0 ]; then
    log "all ${#PACKAGES[@]} Debian packages present"
    return
  fi
  if [ "$(id -u)" -ne 0 ]; then
    log "missing packages: ${missing[*]}"
    log "run as root (or install them with sudo apt-get install) and retry"
    exit 1
  fi
  log "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
}

install_node_deps() {
  if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
    if [ "$(id -u)" -ne 0 ]; then
      log "node and npm are missing: run as root (apt-get install ${NODE_PACKAGES[*]}) and retry"
      exit 1
    fi
    log "installing: ${NODE_PACKAGES[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get install -y -q --no-install-recommends "${NODE_PACKAGES[@]}"
  fi
  # Exactly the locked versions, from the npm registry only; again only when the lock changed.
  local stamp="tools/mcap-check/node_modules/.astrodeck-lock"
  if [ ! -f "$stamp" ] || ! cmp -s tools/mcap-check/package-lock.json "$stamp"; then
    log "npm ci in tools/mcap-check (the MCAP check's pinned packages)"
    (cd tools/mcap-check && npm ci --no-audit --no-fund --ignore-scripts)
    cp tools/mcap-check/package-lock.json "$stamp"
  fi
}

# The sanitizer stage. A sanitized build of everything takes over 25 minutes on 2 cores, so
# this builds only what reads untrusted input or does the math (no DDS services or CLI tests):
# the core, pipeline and io tests and the fuzz targets (tests/fuzz), and runs their ctest
# labels. ASAN_BUILD_DIR (default build-asan).
sanitize_stage() {
  local dir="${ASAN_BUILD_DIR:-build-asan}" jobs start
  jobs="$(nproc 2>/dev/null || echo 2)"
  start=$(date +%s)
  # -O1 -g1: the sanitizers' usual optimisation (fast enough for the pipeline tests) and line
  # numbers in their reports, at about half the compile time of -O2 -g; assertions stay on.
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -g1" -DASTRODECK_SANITIZE=ON \
    -DASTRODECK_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build "$dir" -j "$jobs" --target astrodeck_core_tests astrodeck_identification_tests \
    astrodeck_io_tests astrodeck_mcap_tests astrodeck_fuzz
  log "sanitizer build: $(( $(date +%s) - start )) s"
  start=$(date +%s)
  # Fast DDS 2.9.1 itself mismatches new/delete when a participant is deleted (the CDR fuzz
  # target links it).
  ASAN_OPTIONS="${ASAN_OPTIONS:-new_delete_type_mismatch=0}" UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}" \
    ctest --test-dir "$dir" --output-on-failure -j 2 --timeout 900 -L '^(core|pipeline|io|fuzz)$'
  log "sanitizer tests: $(( $(date +%s) - start )) s"
}

configure_and_build() {
  local jobs
  jobs="$(nproc 2>/dev/null || echo 2)"
  cmake -S . -B "$BUILD_DIR" -G Ninja \
    -DCMAKE_BUILD_TYPE="$BUILD_TYPE" \
    -DASTRODECK_SANITIZE="$SANITIZE"
  cmake --build "$BUILD_DIR" -j "$jobs"
}

cmd="${1:-build}"
case "$cmd" in
  deps)  install_deps; install_node_deps ;;
  build) install_deps; configure_and_build ;;
  test)
    install_deps; install_node_deps; configure_and_build
    # Stale Fast DDS shared-memory segments from crashed runs can break discovery.
    command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
    if [ "$SANITIZE" = "ON" ]; then
      # Fast DDS 2.9.1 itself mismatches new/delete when a participant is deleted.
      export ASAN_OPTIONS="${ASAN_OPTIONS:-new_delete_type_mismatch=0}"
    fi
    ctest --test-dir "$BUILD_DIR" --output-on-failure -j 2 --timeout 600
    # A whole-tree sanitizer build (ASTRODECK_SANITIZE=ON) already covers the stage.
    if [ "$SANITIZE" != "ON" ]; then sanitize_stage; fi
    ;;
  sanitize)
    install_deps; sanitize_stage
    ;;
  demo)
    install_deps; configure_and_build
    "$here/tools/demo.sh" "$BUILD_DIR"
    ;;
  *) echo "usage: tools/setup.sh [deps|build|test|sanitize|demo]" >&2; exit 2 ;;
esac
