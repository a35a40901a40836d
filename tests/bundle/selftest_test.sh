#!/usr/bin/env bash
# keylight selftest must fail, with exit status 1 and the case named, when the OpenCL image or the
# reference disagree; here a golden altered by 1e-3 in one pixel (over its 5e-4 bound) and an
# unaltered one. Also its refusals: a non-empty --out, a missing --peer.
. "$(dirname "$0")/common.sh"
s=$(scratch_dir selftest)
g=$s/goldens
mkdir -p "$g" "$s/no-datasets"
for name in scene_gi scene_local; do cp "$src/reference_images/$name".{json,pfm} "$g/"; done
# One pixel of scene_gi, brighter by 1e-3: PFM is a text header then little-endian floats.
python=$(PATH=$(getconf PATH) command -v python3)
"$python" - "$g/scene_gi.pfm" <<'PY' || fail "could not alter the golden"
import struct, sys
data = bytearray(open(sys.argv[1], "rb").read())
header = 0
for _ in range(3):
    header = data.index(b"\n", header) + 1
at = header + 4 * (3 * (40 * 96 + 48))
value, = struct.unpack_from("<f", data, at)
struct.pack_into("<f", data, at, value + 1e-3)
open(sys.argv[1], "wb").write(data)
PY
"$keylight" selftest --quick --goldens "$g" --datasets "$s/no-datasets" --out "$s/out" > "$s/log" 2>&1
status=$?
[ $status = 1 ] || { cat "$s/log"; fail "selftest with an altered golden exited $status, expected 1"; }
grep -q "FAIL scene_gi: the reference rendered here differs from the golden" "$s/log" ||
  { cat "$s/log"; fail "the altered golden's case is not named"; }
"$python" - "$s/out/selftest.json" <<'PY' || fail "selftest.json does not say which case failed"
import json, sys
r = json.load(open(sys.argv[1]))
cases = {c["name"]: c for c in r["cases"]}
assert r["ok"] is False and r["failed"] == 1, r["failed"]
assert not cases["scene_gi"]["passed"] and cases["scene_local"]["passed"]
assert cases["scene_gi"]["opencl_vs_reference"]["max_abs"] <= 5e-4
assert r["skipped"][0]["dataset"] == "bucky"
PY
[ -f "$s/out/scene_gi.diff.png" ] && [ -f "$s/out/scene_gi.opencl.png" ] || fail "no difference images"
grep -q "FAIL" "$s/out/selftest.md" || fail "selftest.md does not show the failure"

"$keylight" selftest --quick --goldens "$g" --out "$s/out" > "$s/refuse.log" 2>&1
[ $? = 1 ] && grep -q "is not empty; pass --force" "$s/refuse.log" || { cat "$s/refuse.log"; fail "a non-empty --out was not refused"; }
"$keylight" selftest --goldens "$g" --peer "$s/missing" --out "$s/out2" > "$s/peer.log" 2>&1
[ $? = 1 ] && grep -q "\-\-peer '$s/missing': folder not found" "$s/peer.log" || { cat "$s/peer.log"; fail "a missing --peer was not refused"; }
"$keylight" selftest --goldens "$g" --out "$g/out" > "$s/inside.log" 2>&1
[ $? = 1 ] && grep -q "is inside the goldens folder" "$s/inside.log" || { cat "$s/inside.log"; fail "--out inside the goldens was not refused"; }
[ ! -e "$g/out" ] || fail "selftest wrote into the goldens folder"
echo "selftest: fails on an altered golden, refuses bad --out and --peer"
