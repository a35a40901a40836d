#!/usr/bin/env bash
# scripts/device-bundle from the test build: every library resolves inside the bundle (or to
# glibc), and the bundle's keylight runs with an emptied environment on PoCL, writes PNGs that the
# real OpenCV reads back pixel for pixel (the PNG stand-in), and writes an ICD file for an NVIDIA
# driver library that no ICD file names (PoCL standing in for the driver).
. "$(dirname "$0")/common.sh"
s=$(scratch_dir bundle)
b=$s/bundle
icd=$(pocl_icd "$s")
datasets=none
[ -f "${KEYLIGHT_DATASETS:-$src/../shared/datasets}/bucky/bucky.nhdr" ] && datasets=bucky
"$src/scripts/device-bundle" --from "$build" --out "$b" --datasets $datasets > "$s/bundle.log" 2>&1 ||
  { cat "$s/bundle.log"; fail "device-bundle failed"; }
cat "$s/bundle.log" | tail -n 1
for f in keylight bin/keylight lib/libOpenCL.so.1 lib/libopencv_imgcodecs.so.406 MANIFEST.txt; do
  [ -e "$b/$f" ] || fail "the bundle lacks $f"
done
size=$(du -sb "$b" | cut -f1)
[ "$size" -lt $((64 * 1048576)) ] || fail "the bundle is $size bytes, over 64 MiB"

# Every library the bundle's files need, resolved as on a machine that has glibc alone.
outside=$(env -i LD_LIBRARY_PATH="$b/lib:$b/lib/fallback" ldd "$b/bin/keylight" "$b"/lib/*.so* |
  awk '/=>/ {print $1, $3}' | sort -u | while read -r name path; do
    case $name in linux-vdso*|libc.so*|libm.so*|libdl.so*|libpthread.so*|librt.so*|ld-linux*|libresolv.so*|libmvec.so*) continue ;; esac
    case $path in "$b"/*) ;; *) echo "$name => $path" ;; esac
  done)
[ -z "$outside" ] || fail "libraries resolve outside the bundle: $outside"
grep -q gdal <<< "$(ldd "$b/lib/libopencv_imgcodecs.so.406")" && fail "the bundle's imgcodecs still needs GDAL"

run() { env -i OCL_ICD_VENDORS="$icd" "$b/keylight" "$@"; }
run devices > "$s/devices.txt" 2>&1 || { cat "$s/devices.txt"; fail "bundle: keylight devices failed"; }
grep -q "Portable Computing Language" "$s/devices.txt" || fail "bundle: PoCL not listed"
args=(render --scene-size 32 --size 48x40 --mode GI+L+O --force)
run "${args[@]}" -o "$s/bundle.png" --float "$s/bundle.pfm" 2> "$s/render.log" ||
  { cat "$s/render.log"; fail "bundle: render failed"; }
"$keylight" "${args[@]}" -o "$s/build.png" --float "$s/build.pfm" 2> /dev/null || fail "build: render failed"
# The stand-in's PNG read by Debian's OpenCV, and Debian's PNG read by the stand-in.
for pair in "$keylight diff $s/bundle.png $s/build.png" "run diff $s/build.png $s/bundle.png" \
            "$keylight diff $s/bundle.pfm $s/build.pfm"; do
  $pair > "$s/diff.json" 2>&1 || { cat "$s/diff.json"; fail "$pair failed"; }
  grep -q '"max_abs": 0.0,' "$s/diff.json" || { cat "$s/diff.json"; fail "$pair: images differ"; }
done
# selftest from the bundle: its child renders inherit the bundle's environment.
mkdir -p "$s/goldens" "$s/none"
cp "$src/reference_images/scene_local".{json,pfm} "$s/goldens/"
run selftest --goldens "$s/goldens" --datasets "$s/none" --out "$s/selftest" > "$s/selftest.log" 2>&1 ||
  { cat "$s/selftest.log" "$s/selftest/selftest.log"; fail "bundle: selftest failed"; }
grep -q '"ok": true' "$s/selftest/selftest.json" || fail "bundle: selftest.json does not say ok"
[ "$datasets" = bucky ] && { run render "$b/datasets/bucky/bucky.nhdr" --size 32x32 -o "$s/bucky.png" 2> /dev/null ||
  fail "bundle: the gzip NRRD copy of bucky does not render"; }

# An NVIDIA driver library that no ICD file names: the launcher writes one of its own.
pocl_lib=$({ ldconfig -p 2>/dev/null || /sbin/ldconfig -p; } | awk '$1 ~ /^libpocl\.so/ {print $NF; exit}')
[ -n "$pocl_lib" ] || fail "no PoCL library to stand in for the NVIDIA driver"
ln -s "$pocl_lib" "$s/libnvidia-opencl.so.1"
env -i KEYLIGHT_NVIDIA_OPENCL="$s/libnvidia-opencl.so.1" KEYLIGHT_BUNDLE_VERBOSE=1 "$b/keylight" devices > "$s/nv.txt" 2>&1 ||
  { cat "$s/nv.txt"; fail "bundle with the stand-in NVIDIA driver: devices failed"; }
grep -q "wrote $b/icd/keylight-nvidia.icd" "$s/nv.txt" || { cat "$s/nv.txt"; fail "the launcher wrote no ICD file"; }
[ "$(cat "$b/icd/keylight-nvidia.icd")" = "$s/libnvidia-opencl.so.1" ] || fail "the ICD file names the wrong library"
[ "$(grep -c 'Portable Computing Language' "$s/nv.txt")" -ge 2 ] || { cat "$s/nv.txt"; fail "the written ICD file was not used"; }

# A system libstdc++ too old for the bundle: the launcher takes the bundle's copy.
sed 's/^need_cxx=.*/need_cxx=GLIBCXX_99.0/' "$b/keylight" > "$b/keylight-old-system"
chmod +x "$b/keylight-old-system"
env -i OCL_ICD_VENDORS="$icd" KEYLIGHT_BUNDLE_VERBOSE=1 "$b/keylight-old-system" devices > "$s/old.txt" 2>&1 ||
  { cat "$s/old.txt"; fail "bundle with its own libstdc++: devices failed"; }
grep -q "libstdc++: the bundle's" "$s/old.txt" || { cat "$s/old.txt"; fail "the fallback libstdc++ was not chosen"; }
echo "bundle: $((size / 1048576)) MiB, runs in an emptied environment"
