# tests/fuzz/cov_env.sh: sourced by the coverage scripts (tests/fuzz/coverage.sh,
# tests/link/coverage.sh): the repository root as working directory, the output roots and
# llvm's profile tools (Debian's versioned names as a fallback).
set -eu
cd "$(dirname "$0")/../.."
HOSTBUILD=${HOSTBUILD:-build/host}
O=${O:-build}
PROFDATA=$(command -v llvm-profdata || command -v llvm-profdata-14)
COV=$(command -v llvm-cov || command -v llvm-cov-14)
