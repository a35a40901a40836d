# shellcheck shell=bash disable=SC2034
# Shared by the bundle tests: arguments, a fresh scratch folder, failing and skipping.
set -uo pipefail
src=$1
build=$2
keylight=$3
fail() { echo "FAILED: $*" >&2; exit 1; }
skip() { echo "SKIPPED: $*"; exit 77; }
scratch_dir() {
  local d="$build/test_scratch/$1"
  rm -rf "$d" && mkdir -p "$d" && echo "$d"
}
# An ICD folder with PoCL alone, for runs in an emptied environment.
pocl_icd() {
  local d=$1/icd
  [ -f /etc/OpenCL/vendors/pocl.icd ] || skip "PoCL's ICD /etc/OpenCL/vendors/pocl.icd not installed"
  mkdir -p "$d" && cp /etc/OpenCL/vendors/pocl.icd "$d/" && echo "$d"
}
