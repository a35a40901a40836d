#!/usr/bin/env bash
# scripts/device-check --quick here (PoCL, no GPU): every step runs, the selftest passes, and
# report.json and report.md hold the agreement per mode and the benchmark tables; a second
# selftest with image sampling and --peer fills the peer columns (GPU against PoCL on a GPU).
. "$(dirname "$0")/common.sh"
s=$(scratch_dir device_check)
"$src/scripts/device-check" --quick --keylight "$keylight" "$s/check" > "$s/log" 2>&1
status=$?
[ $status = 0 ] || { cat "$s/log"; fail "device-check --quick exited $status"; }
python=$(PATH=$(getconf PATH) command -v python3)
"$python" - "$s/check/report.json" <<'PY' || { cat "$s/log"; fail "report.json is incomplete"; }
import json, sys
r = json.load(open(sys.argv[1]))
assert r["ok"] is True
assert [s["step"] for s in r["steps"]] == ["devices", "selftest-cpu", "bench"], r["steps"]
modes = {a["mode"]: a for a in r["agreement_by_mode"]}
assert set(modes) == {"GI", "GI+L", "GI+O", "GI+L+O", "LOCAL", "RDRS10"}, modes.keys()
assert all(a["device_vs_reference_min_psnr"] >= 60 for a in modes.values())
assert r["selftest"]["cpu"]["cases_run"] >= 9
assert len(r["table1"]) >= 4 and r["latency"] and r["ceiling"]
PY
grep -q "## Agreement per mode" "$s/check/report.md" || fail "report.md has no agreement table"
ls "$s/check/selftest-cpu/"*.diff.png > /dev/null 2>&1 || fail "no difference images"
"$src/scripts/device-check" --quick --keylight "$keylight" "$s/check" > "$s/again.log" 2>&1
[ $? = 1 ] && grep -q "is not empty; pass --force" "$s/again.log" || fail "a non-empty report folder was not refused"

# A failing selftest fails the check, and the report says so.
printf '#!/bin/sh\n[ "$1" = selftest ] && exit 1\nexec "%s" "$@"\n' "$keylight" > "$s/failing-keylight"
chmod +x "$s/failing-keylight"
"$src/scripts/device-check" --quick --keylight "$s/failing-keylight" "$s/failing" > "$s/failing.log" 2>&1
[ $? = 1 ] || { cat "$s/failing.log"; fail "device-check with a failing selftest did not exit 1"; }
grep -q "# keylight device check: FAILED" "$s/failing/report.md" || fail "report.md does not say FAILED"

# The peer columns: PoCL's image sampling path against the buffer run above.
KEYLIGHT_SAMPLING='' "$keylight" selftest --quick --sampling image --goldens "$src/reference_images" \
  --datasets "$s/none" --peer "$s/check/selftest-cpu" --out "$s/peer" > "$s/peer.log" 2>&1 ||
  { cat "$s/peer.log"; fail "selftest --peer failed"; }
"$python" - "$s/peer/selftest.json" <<'PY' || fail "selftest --peer did not compare with the peer"
import json, sys
r = json.load(open(sys.argv[1]))
goldens = [c for c in r["cases"] if c["kind"] == "golden"]
assert goldens and all("opencl_vs_peer" in c and "peer_vs_reference" in c for c in goldens)
assert all(c["opencl_vs_peer"]["psnr"] >= 60 for c in goldens)
assert r["by_mode"]["GI"]["opencl_vs_peer_min_psnr"] >= 60
PY
echo "device-check --quick: passed; report and peer comparison complete"
