#!/usr/bin/env bash
# One entry of the `distributed` label (tests/distributed/CMakeLists.txt):
#   distributed_test.sh KEYLIGHT BUILT NAME NP VOLUME [render flags...]
# renders VOLUME (raw field, nrrd field or the built-in scene; tests/distributed/make_volume.py)
# with `mpirun -np NP keylight render --distributed` and checks the image against the
# single-process render of the same flags: PSNR >= 60 dB with the same parameters, and max
# |difference| <= 2e-4 against the single process with --early-termination 0 (which a part cannot
# apply; docs/model.md "Distributed rendering"). Exit 77 (skip) without the component or mpirun.
set -uo pipefail
keylight=$1 built=$2 name=$3 np=$4 volume=$5
shift 5
if [ "$built" != "ON" ]; then
    echo "SKIP: keylight was built without MPI and IceT (KEYLIGHT_DISTRIBUTED; libopenmpi-dev, paraview-dev)"
    exit 77
fi
if ! command -v mpirun >/dev/null; then
    echo "SKIP: mpirun not found (openmpi-bin)"
    exit 77
fi
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/keylight-distributed-$name.XXXXXX")
trap 'rm -rf "$work"' EXIT
python=$(PATH=$(getconf PATH) command -v python3)
"$python" "$here/make_volume.py" "$work" || { echo "FAIL: could not make the volumes"; exit 1; }
case "$volume" in
raw) input=("$work/field.raw" --dims 61,53,67 --type uint16 --spacing 1,0.8,1.3) ;;
cut) input=("$work/field_cut.raw" --dims 61,53,67 --type uint16 --spacing 1,0.8,1.3) ;;
nrrd) input=("$work/field.nrrd") ;;
oblique) input=("$work/field_oblique.nrrd") ;;
mha) input=("$work/field_flip.mha") ;;
nhdr) input=("$work/field_skip.nhdr") ;;
scene) input=(--scene-size 48) ;;
tiny) input=(--scene-size 8) ;;
*) echo "FAIL: unknown volume $volume"; exit 1 ;;
esac
common=(--size 64x64 --tf bonsai -q --force)
mpi=(mpirun --allow-run-as-root --oversubscribe -np "$np")
psnr() { "$keylight" diff "$1" "$2" | "$python" -c 'import json,sys; d=json.load(sys.stdin); print(d["psnr"] if not d["psnr_is_inf"] else 999, d["max_abs"])'; }

if [ "$name" = fail-no-launcher ]; then # --distributed outside mpirun: a message, exit 1
    out=$("$keylight" render "${input[@]}" "${common[@]}" -o "$work/d.pfm" --distributed 2>&1)
    rc=$?
    echo "$out"
    [ $rc -eq 1 ] && grep -q "mpirun" <<<"$out" && [ ! -e "$work/d.pfm" ] && { echo PASS; exit 0; }
    echo "FAIL: expected exit 1 and a message naming mpirun (rc $rc)"; exit 1
fi
if [[ "$name" == refuse-* ]]; then # refused by every rank before MPI starts: a message, no image
    out=$(timeout 60 "${mpi[@]}" "$keylight" render "${input[@]}" "${common[@]}" -o "$work/d.pfm" --distributed "$@" 2>&1)
    rc=$?
    echo "$out"
    if [ $rc -ne 0 ] && [ $rc -ne 124 ] && grep -q -e "${FAIL_EXPECT:?}" <<<"$out" && [ ! -e "$work/d.pfm" ]; then
        echo PASS; exit 0
    fi
    echo "FAIL: expected a non-zero exit, a message matching '$FAIL_EXPECT' and no image (rc $rc)"
    exit 1
fi
if [[ "$name" == fail-* ]]; then # a rank cannot read its part: one message, every rank ends
    run=("${mpi[@]}" "$keylight" render "${input[@]}" "${common[@]}" -o "$work/d.pfm" --distributed "$@")
    if [ "$name" = fail-memory ]; then # only the last rank has a memory limit (MPMD)
        run=(mpirun --allow-run-as-root --oversubscribe
            -np $((np - 1)) "$keylight" render "${input[@]}" "${common[@]}" -o "$work/d.pfm" --distributed "$@"
            : -np 1 env KEYLIGHT_MEMORY_LIMIT=1M
            "$keylight" render "${input[@]}" "${common[@]}" -o "$work/d.pfm" --distributed "$@")
    fi
    out=$(timeout 60 "${run[@]}" 2>&1)
    rc=$?
    echo "$out"
    lines=$(grep -c "^keylight: rank" <<<"$out")
    if [ $rc -eq 124 ]; then echo "FAIL: hung (timeout)"; exit 1; fi
    if [ $rc -ne 0 ] && [ "$lines" -eq 1 ] && grep -q "${FAIL_EXPECT:?}" <<<"$out" &&
        [ ! -e "$work/d.pfm" ]; then
        echo PASS; exit 0
    fi
    echo "FAIL: expected a non-zero exit, one 'keylight: rank' message matching '$FAIL_EXPECT' and no image (rc $rc, $lines messages)"
    exit 1
fi

"$keylight" render "${input[@]}" "${common[@]}" -o "$work/single.pfm" "$@" || { echo "FAIL: single-process render"; exit 1; }
"$keylight" render "${input[@]}" "${common[@]}" -o "$work/exact.pfm" --early-termination 0 "$@" ||
    { echo "FAIL: single-process render"; exit 1; }
timeout 120 "${mpi[@]}" "$keylight" render "${input[@]}" "${common[@]}" -o "$work/dist.pfm" \
    --distributed --profile "$@" || { echo "FAIL: distributed render (rc $?)"; exit 1; }
read -r p1 m1 <<<"$(psnr "$work/single.pfm" "$work/dist.pfm")"
read -r p2 m2 <<<"$(psnr "$work/exact.pfm" "$work/dist.pfm")"
echo "$name, $np ranks: PSNR $p1 dB (max abs $m1) against the single process; without early termination PSNR $p2 dB, max abs $m2"
if "$python" -c "import sys; sys.exit(0 if $p1 >= 60 and $m2 <= 2e-4 else 1)"; then
    echo PASS; exit 0
fi
echo "FAIL: needs PSNR >= 60 dB and max abs <= 2e-4 without early termination"
exit 1
