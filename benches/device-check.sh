#!/usr/bin/env bash
# The GPU benchmarks and the CPU baselines of benches/gpu.rs in one go, for
# a machine with a real GPU: bulk transforms (f32, f64), expansion (60
# operators × 10^5 atoms), alignment and RMSDs to a reference (1,000 frames
# × 3,341 atoms: align, rmsd_to_reference), the RMSD
# matrix (1,000 × 1,000 frames of 214 atoms) — each on the CPU and on the
# device, beside the copy roofline and glam, in one criterion run. About
# 3–4 minutes of benchmarks after the build; a hard limit keeps it under 8.
#
#   benches/device-check.sh            # full sizes
#   benches/device-check.sh --quick    # small sizes, short times (a smoke test)
#
# ROT_BENCH_BIN=path runs a prebuilt bench binary (`cargo bench --bench gpu
# --no-run` prints its path) where the machine cannot build (no registry).
# Results: $OUT (or target/device-check): bench.txt (criterion's output),
# summary.txt (median throughput and the ratio to each group's baseline),
# device.txt (what the machine has).
set -euo pipefail
cd "$(dirname "$0")/.."
quick=0
[ "${1:-}" = "--quick" ] && quick=1
out="${OUT:-target/device-check}"
mkdir -p "$out"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp/xdg-runtime}"
mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
{
  date -u
  nproc
  (nvidia-smi --query-gpu=name,memory.total,clocks.max.memory --format=csv 2>/dev/null || echo "no nvidia-smi")
  (vulkaninfo --summary 2>/dev/null | grep -E "deviceName|deviceType|driverName" || echo "no vulkaninfo")
} >"$out/device.txt" 2>&1
cat "$out/device.txt"

if [ -n "${ROT_BENCH_BIN:-}" ]; then
  bin="$ROT_BENCH_BIN"
else
  cargo bench --bench gpu --no-run 2>&1 | tail -3
  bin=$(ls -t target/release/deps/gpu-* | grep -v '\.d$' | head -1)
fi
if [ "$quick" = 1 ]; then
  export ROT_BENCH_QUICK=1 ROT_BENCH_MAX=100000
  limit=120
else
  limit=420
fi
# Criterion's own settings come from benches/gpu.rs; --noplot saves time.
timeout "$limit" "$bin" --bench --noplot 2>&1 | tee "$out/bench.txt" || {
  echo "device-check: the benchmarks stopped (status $?); partial results kept" >&2
}

# Median throughput per entry, and its ratio to the group's baseline of the
# same size (copy / copy_f64; cpu for rmsd_matrix).
awk '
  /^[a-z_0-9]+\/[a-z_0-9]+\/[0-9x]+/ { name = $1; next }
  /thrpt:/ && name != "" {
    v = $4; u = $5
    if (u ~ /^K/) v *= 1e3; else if (u ~ /^M/) v *= 1e6; else if (u ~ /^G/) v *= 1e9
    split(name, p, "/"); key = p[1] "/" p[3]
    vals[name] = v; order[++n] = name
    if (p[2] == "copy" || p[2] == "copy_f64" || (p[1] == "rmsd_matrix" && p[2] == "cpu")) base[key] = v
    name = ""
  }
  END {
    printf "%-44s %14s %8s\n", "entry", "elements/s", "ratio"
    for (i = 1; i <= n; i++) {
      e = order[i]; split(e, p, "/"); key = p[1] "/" p[3]
      r = (key in base) ? sprintf("%.2f", vals[e] / base[key]) : "-"
      printf "%-44s %14.4g %8s\n", e, vals[e], r
    }
  }' "$out/bench.txt" | tee "$out/summary.txt"
