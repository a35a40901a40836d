#!/bin/sh
# keylight, from a device bundle made by scripts/device-bundle (docs/gpu.md). Runs bin/keylight
# with the bundle's libraries first on the library path and, where the NVIDIA OpenCL driver is
# installed but no ICD file names it (common in CUDA container images), an ICD file of its own.
# KEYLIGHT_BUNDLE_VERBOSE=1 prints what was decided; KEYLIGHT_NVIDIA_OPENCL names the driver
# library where it is installed somewhere unusual.
here=$(cd "$(dirname "$0")" && pwd)
PATH=${PATH:-/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin}
export PATH
say() { [ "${KEYLIGHT_BUNDLE_VERBOSE:-0}" = 1 ] && echo "keylight bundle: $*" >&2; return 0; }
ldcache() { { ldconfig -p 2>/dev/null || /sbin/ldconfig -p 2>/dev/null; } | awk -v n="$1" '$1 == n && /x86-64/ {print $NF}'; }

libpath="$here/lib"
# libstdc++ and libgcc_s: the system's when it has every symbol version the bundle needs (a
# newer one does), else the bundle's copies from the build machine.
need_cxx=@GLIBCXX@
sys_cxx=$(ldcache libstdc++.so.6 | head -n 1)
for f in $sys_cxx /usr/lib/x86_64-linux-gnu/libstdc++.so.6 /usr/lib64/libstdc++.so.6; do
  if [ -f "$f" ] && grep -qa "$need_cxx" "$f"; then sys_cxx=$f; break; fi
  sys_cxx=
done
if [ -n "$sys_cxx" ]; then
  say "libstdc++: the system's $sys_cxx (has $need_cxx)"
else
  libpath="$libpath:$here/lib/fallback"
  say "libstdc++: the bundle's (no system libstdc++.so.6 with $need_cxx)"
fi

# The NVIDIA OpenCL driver without an ICD file.
if [ -z "${OCL_ICD_VENDORS:-}" ]; then
  nv=
  for f in ${KEYLIGHT_NVIDIA_OPENCL:-} $(ldcache libnvidia-opencl.so.1) /usr/lib/x86_64-linux-gnu/libnvidia-opencl.so.1 \
           /usr/lib64/libnvidia-opencl.so.1 /usr/local/nvidia/lib64/libnvidia-opencl.so.1 \
           /usr/local/nvidia/lib/libnvidia-opencl.so.1 /usr/lib/nvidia/libnvidia-opencl.so.1 \
           /usr/local/cuda/compat/libnvidia-opencl.so.1 /usr/lib/wsl/lib/libnvidia-opencl.so.1; do
    if [ -f "$f" ]; then nv=$f; break; fi
  done
  if [ -n "$nv" ]; then
    nvdir=$(dirname "$nv")
    libpath="$libpath:$nvdir" # the driver dlopens its siblings (ptxjitcompiler, ...)
    if grep -qs libnvidia-opencl /etc/OpenCL/vendors/*.icd; then
      say "NVIDIA OpenCL: $nv, named by $(grep -ls libnvidia-opencl /etc/OpenCL/vendors/*.icd | head -n 1)"
    else
      icd="$here/icd"
      if ! mkdir -p "$icd" 2>/dev/null || [ ! -w "$icd" ]; then
        icd=$(mktemp -d "${TMPDIR:-/tmp}/keylight-icd.XXXXXX")
      fi
      for f in /etc/OpenCL/vendors/*.icd; do [ -f "$f" ] && cp "$f" "$icd/"; done
      echo "$nv" > "$icd/keylight-nvidia.icd"
      OCL_ICD_VENDORS=$icd
      export OCL_ICD_VENDORS
      say "NVIDIA OpenCL: $nv, no ICD file in /etc/OpenCL/vendors names it: wrote $icd/keylight-nvidia.icd, OCL_ICD_VENDORS=$icd"
    fi
  else
    say "no libnvidia-opencl.so.1 found; OpenCL devices from /etc/OpenCL/vendors"
  fi
else
  say "OCL_ICD_VENDORS=$OCL_ICD_VENDORS (given)"
fi

LD_LIBRARY_PATH="$libpath${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export LD_LIBRARY_PATH
exec "$here/bin/keylight" "$@"
