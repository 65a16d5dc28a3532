#!/usr/bin/env python3
"""Turns out/bbb-estimate/counts.json into the per-stage board estimate (markdown on stdout).

Per stage: instructions per run = (count(2K) - count(K)) / K, the same for each scalar VFP kind
and for the VFP-to-core transfers. Cycles are then bounded by

  low  = CPI_LOW  * ordinary + sum(VFP kind count * its low cycles)  + TO_CORE_LOW  * transfers
  high = CPI_HIGH * ordinary + sum(VFP kind count * its high cycles) + TO_CORE_HIGH * transfers

with `ordinary` every instruction that is not a scalar VFP data-processing one. The VFP cycles
are the Cortex-A8 TRM's (ARM DDI 0344K, 16.7.1, table 16.25, normal operands, including the two
decode cycles between VFP instructions). CPI_LOW = 0.5 is the dual-issue ideal of the in-order
Cortex-A8; CPI_HIGH = 2.0 and the transfer stall are assumptions (cache misses, mispredicted
branches, load-use and NEON-to-core stalls), not measurements. Time = cycles / 1 GHz.
"""
import json
import os
import sys

CPU_HZ = 1.0e9  # AM335x on the BeagleBone Black (rev C) at its 1 GHz operating point
FRAME_S = 1.0 / 30.0
CPI_LOW, CPI_HIGH = 0.5, 2.0
TO_CORE_LOW, TO_CORE_HIGH = 1, 20
# (low, high) cycles per kind, single and double precision (TRM table 16.25).
VFP_CYCLES = {
    "add.f32": (9, 10), "add.f64": (9, 10),
    "mul.f32": (10, 12), "mul.f64": (11, 17),
    "mac.f32": (18, 21), "mac.f64": (19, 26),
    "div.f32": (20, 37), "div.f64": (29, 65),
    "sqrt.f32": (19, 33), "sqrt.f64": (29, 60),
    "cmp.f32": (4, 7), "cmp.f64": (4, 7),
    "cvt.f32": (5, 9), "cvt.f64": (5, 9),
    "copy.f32": (4, 4), "copy.f64": (4, 4),
}


def labels(out):
    """Each stage's row label, from stages.tsv (`ibvs_stage_workload --list`: name, K, label)."""
    path = os.path.join(out, "stages.tsv")
    if not os.path.exists(path):
        return {}
    with open(path, encoding="utf-8") as f:
        return {name: label for name, _, label in (line.rstrip("\n").split("\t", 2) for line in f if line.strip())}


def per_run(entry):
    k = entry["k"]
    a, b = entry["run_k"], entry["run_2k"]
    total = (b["instructions"] - a["instructions"]) / k
    to_core = (b["to_core"] - a["to_core"]) / k
    kinds = set(a["vfp"]) | set(b["vfp"])
    vfp = {kind: (b["vfp"].get(kind, 0) - a["vfp"].get(kind, 0)) / k for kind in kinds}
    return total, to_core, {kind: n for kind, n in vfp.items() if n > 0}


def fmt_time(s):
    if s < 1e-3:
        return f"{s * 1e6:.1f} µs"
    return f"{s * 1e3:.2f} ms"


def main():
    out = sys.argv[1]
    counts = json.load(open(os.path.join(out, "counts.json")))
    label = labels(out)
    print("| stage | instructions per run | scalar VFP arithmetic | VFP→core transfers | "
          "estimated time on the board | share of 33.3 ms |")
    print("|---|---:|---:|---:|---:|---:|")
    for stage, entry in counts.items():
        total, to_core, vfp = per_run(entry)
        n_vfp = sum(vfp.values())
        ordinary = total - n_vfp
        lo = CPI_LOW * ordinary + TO_CORE_LOW * to_core + sum(n * VFP_CYCLES[k][0] for k, n in vfp.items())
        hi = CPI_HIGH * ordinary + TO_CORE_HIGH * to_core + sum(n * VFP_CYCLES[k][1] for k, n in vfp.items())
        t_lo, t_hi = lo / CPU_HZ, hi / CPU_HZ
        print(f"| {label.get(stage, stage)} | {total:,.0f} | {n_vfp:,.0f} | {to_core:,.0f} | "
              f"{fmt_time(t_lo)} – {fmt_time(t_hi)} | {100 * t_lo / FRAME_S:.3g} – {100 * t_hi / FRAME_S:.3g} % |")
    print()
    print("Scalar VFP instructions per run, by kind:")
    print()
    for stage, entry in counts.items():
        _, _, vfp = per_run(entry)
        kinds = ", ".join(f"{k} {n:,.0f}" for k, n in sorted(vfp.items())) or "none"
        print(f"- {stage}: {kinds}")
    cc = os.path.join(out, "crosscheck.json")
    if os.path.exists(cc):
        c = json.load(open(cc))
        one = (c["singlestep_2k"] - c["singlestep_k"]) / c["k"]
        total, _, _ = per_run(counts[c["stage"]])
        print()
        print(f"Crosscheck, {c['stage']}: {one:,.1f} instructions per run counted one instruction "
              f"per block (qemu-arm -singlestep) against {total:,.1f} from the block sums.")


if __name__ == "__main__":
    main()
