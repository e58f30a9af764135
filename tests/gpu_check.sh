#!/usr/bin/env bash
# scripts/gpu-check on this GPU-less machine: the pack holds the binaries, every non-system
# library they need (the ocl-icd loader among them) and the data; the packed binaries run on
# the packed libraries alone; the check says plainly that no OpenCL GPU was found, exits 2 and
# leaves gpu-check.json, with the driver's ICD alone and with this machine's ICDs (PoCL: a CPU).
set -euo pipefail
build=$1 source=$2
work="$build/tests/scratch/gpu_check"
rm -rf "$work" && mkdir -p "$work"
"$source/scripts/gpu-check" --pack "$work/pack" "$build" | tee "$work/pack.log"
for f in bin/surfdiff bin/surfdiff_bench lib/libOpenCL.so.1 gpu-check data/tim/1if2.pdb kernels/gvf.cl; do
  [[ -e $work/pack/$f ]] || { echo "pack lacks $f"; exit 1; }
done
[[ $(ls "$work/pack/data/tim"/*.pdb | wc -l) -eq 17 ]] || { echo "pack lacks TIM members"; exit 1; }
# Every library the binaries load resolves inside the pack, except glibc's.
LD_LIBRARY_PATH="$work/pack/lib" ldd "$work/pack/bin/surfdiff" "$work/pack/bin/surfdiff_bench" >"$work/ldd.txt"
if grep -q "not found" "$work/ldd.txt"; then cat "$work/ldd.txt"; exit 1; fi
outside=$(awk '/=>/ && $3 !~ /^\// {next} /=>/ {print $3}' "$work/ldd.txt" | grep -v "^$work/pack/lib/" |
          grep -vE '/(libc|libm|libdl|libpthread|librt|libresolv|libutil)\.so|ld-linux' || true)
[[ -z $outside ]] || { echo "loaded from outside the pack: $outside"; exit 1; }

expect_no_gpu() {  # OUT, then the environment to run the packed check with
  local out=$1; shift
  local rc=0
  env "$@" "$work/pack/gpu-check" "$out" >"$out.log" 2>&1 || rc=$?
  cat "$out.log"
  [[ $rc -eq 2 ]] || { echo "expected exit status 2, got $rc"; exit 1; }
  grep -q "gpu-check: no OpenCL GPU found" "$out.log"
  grep -q '"gpu": false' "$out/gpu-check.json"
}
expect_no_gpu "$work/out_driver_only" GPU_CHECK_REPEATS=1
grep -q "libnvidia-opencl.so.1" "$work/out_driver_only/icd/nvidia.icd"
grep -q "no OpenCL platform found" "$work/out_driver_only/devices.txt"
expect_no_gpu "$work/out_pocl" GPU_CHECK_VENDORS=/etc/OpenCL/vendors
grep -q " cpu " "$work/out_pocl/devices.txt"  # the packed binaries ran on a real OpenCL device
rm -rf "$work/pack"  # 250 MB of libraries: not kept between runs

# The archive the device tool carries: unpacked elsewhere, its check runs the same way (xz's
# fastest preset here: the test is about what the archive holds, not its size).
GPU_CHECK_XZ=0 "$source/scripts/gpu-check" --archive "$work/pack.tar.xz" "$build" | tee "$work/archive.log"
grep -q "archived the pack into $work/pack.tar.xz" "$work/archive.log"
mkdir -p "$work/unpacked" && tar -xJf "$work/pack.tar.xz" -C "$work/unpacked"
expect_no_gpu_in() {
  local rc=0
  env GPU_CHECK_REPEATS=1 "$work/unpacked/gpu-pack/gpu-check" "$work/out_archive" >"$work/out_archive.log" 2>&1 || rc=$?
  cat "$work/out_archive.log"
  [[ $rc -eq 2 ]] && grep -q "gpu-check: no OpenCL GPU found" "$work/out_archive.log"
}
expect_no_gpu_in || { echo "the archived pack did not run"; exit 1; }
rm -rf "$work/unpacked" "$work/pack.tar.xz"
echo "gpu-check: pack, archive and no-GPU report OK"
