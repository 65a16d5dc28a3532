#!/usr/bin/env python3
"""Turns the Google Benchmark JSON files of scripts/bench into the Markdown tables of
docs/performance.md: ibvs vs ViSP with the ratios and the issue's targets, the control step in
every mode, and the pieces. Exits 1 if a benchmark reported an error."""
import json
import pathlib
import sys

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/bench")
runs = {}    # run name -> {"ns": median cpu time per iteration, "allocs": ..., counters}
errors = []  # (name, message)
to_ns = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}

for path in sorted(out.glob("*.json")):
    data = json.loads(path.read_text())
    for b in data.get("benchmarks", []):
        name = b.get("run_name", b["name"])
        if b.get("error_occurred"):
            errors.append((name, b.get("error_message", "")))
            continue
        # With repetitions, keep the median aggregate; a single run has only its iteration.
        is_median = b.get("run_type") == "aggregate" and b.get("aggregate_name") == "median"
        if b.get("run_type") == "aggregate" and not is_median:
            continue
        if not is_median and runs.get(name, {}).get("median"):
            continue
        entry = {k: v for k, v in b.items() if isinstance(v, (int, float))}
        entry["ns"] = b["cpu_time"] * to_ns[b.get("time_unit", "ns")]
        entry["median"] = is_median
        runs[name] = entry


def ns(name):
    r = runs.get(name)
    return r["ns"] if r else None


def fmt_ns(v):
    if v is None:
        return "—"
    return f"{v:.0f}" if v >= 100 else f"{v:.1f}"


def allocs(name):
    r = runs.get(name)
    if not r or "allocs_per_step" not in r:
        return None
    return r["allocs_per_step"]


def fmt_allocs(v):
    if v is None:
        return "—"
    return "0" if v == 0 else f"{v:.3g}"


def ratio(a, b):
    return a / b if a is not None and b else None


def fmt_ratio(v):
    return "—" if v is None else f"{v:.0f}×" if v >= 10 else f"{v:.1f}×"


lines = []
emit = lines.append

machine = out / "machine.md"
if machine.exists():
    emit("Machine and run:\n")
    emit(machine.read_text().rstrip() + "\n")

# --- ibvs vs ViSP --------------------------------------------------------------------------
targets = {"desired": 100.0, "current": 20.0}
if any(n.startswith("visp/") for n in runs) or any(n.startswith("visp/") for n, _ in errors):
    emit("### ibvs vs ViSP 3.5 `vpServo` (EYEINHAND_L_cVe_eJe), 4 points, joint inversion\n")
    emit("Same binary, same run, same views. ViSP/ibvs is how many times faster ibvs is. "
         "|Δω| is the largest difference between the two commands over all 64 views [rad/s].\n")
    emit("| interaction | ViSP double [ns] | ibvs double [ns] | ibvs float [ns] | ViSP/ibvs double | "
         "ViSP/ibvs float | target | met (double, float) | allocs/step ViSP | allocs/step ibvs (d, f) | "
         "max \\|Δω\\| double | max \\|Δω\\| float |")
    emit("|---|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|")
    for model in ("desired", "current", "mean"):
        v = f"visp/double/N4/{model}/joint"
        d = f"ibvs/double/N4/{model}/joint"
        f = f"ibvs/float/N4/{model}/joint"
        rd, rf = ratio(ns(v), ns(d)), ratio(ns(v), ns(f))
        t = targets.get(model)
        met = "—"
        if t is not None and rd is not None and rf is not None:
            met = f"{'yes' if rd >= t else 'NO'}, {'yes' if rf >= t else 'NO'}"
        diff_d = runs.get(d, {}).get("max_abs_diff")
        diff_f = runs.get(f, {}).get("max_abs_diff")
        emit(f"| {model} | {fmt_ns(ns(v))} | {fmt_ns(ns(d))} | {fmt_ns(ns(f))} | {fmt_ratio(rd)} | "
             f"{fmt_ratio(rf)} | {'≥ %d×' % t if t else '—'} | {met} | {fmt_allocs(allocs(v))} | "
             f"{fmt_allocs(allocs(d))}, {fmt_allocs(allocs(f))} | "
             f"{'—' if diff_d is None else f'{diff_d:.1e}'} | {'—' if diff_f is None else f'{diff_f:.1e}'} |")
    io = "visp/double/N4/inputs_only"
    if io in runs:
        emit(f"\nOf ViSP's step, {fmt_ns(ns(io))} ns ({fmt_allocs(allocs(io))} allocations) is the feature "
             "update and `set_eJe` alone, outside `computeControlLaw()`.\n")

# --- planar pose: PlanarPoseEstimator vs vpPose ------------------------------------------
pose_variants = [("lagrange_vvs", "Lagrange+VVS"), ("dementhon_vvs", "Dementhon+VVS"),
                 ("best_of_both_vvs", "best of both+VVS"), ("lagrange_vvs/eps_1e-16", "Lagrange+VVS, ε 1e-16")]
if any(n.startswith(("PlanarPose/", "PoseAccuracy/")) for n in runs) or \
        any(n.startswith(("PlanarPose/", "PoseAccuracy/")) for n, _ in errors):
    emit("### Planar pose: `PlanarPoseEstimator<double,4>` vs ViSP 3.5 `vpPose::computePose`, 4 points\n")
    emit("Same binary, same run, same 64 views of the paper's target (exact, or 20 draws of 0.5 px noise each). "
         "estimate: from the closed-form seed; seeded: 1 cm / 0.6° from the answer (the per-frame case). "
         "vpPose/ibvs: how many times faster ibvs is than Lagrange+VVS (ViSP's fastest here); target for the "
         "seeded fit ≥ 10×. ε: ViSP's VVS stopping threshold (default 1e-8).\n")
    emit("| pixels | ibvs estimate [ns] | ibvs seeded [ns] | " +
         " | ".join(f"vpPose {label} [ns]" for _, label in pose_variants) +
         " | vpPose/ibvs estimate | vpPose/ibvs seeded | met | allocs/step vpPose (Lagrange) | allocs/step ibvs |")
    emit("|---|" + "---:|" * (2 + len(pose_variants) + 2) + "---|---:|---:|")
    for suffix, label in (("", "exact"), ("/noise_0.5", "0.5 px noise")):
        est, seeded = f"PlanarPose/ibvs_estimate{suffix}", f"PlanarPose/ibvs_seeded{suffix}"
        lag = f"PlanarPose/visp_computePose/lagrange_vvs{suffix}"
        re, rs = ratio(ns(lag), ns(est)), ratio(ns(lag), ns(seeded))
        met = "—" if rs is None else "yes" if rs >= 10 else "NO"
        ours_allocs = [a for a in (allocs(est), allocs(seeded)) if a is not None]
        emit(f"| {label} | {fmt_ns(ns(est))} | {fmt_ns(ns(seeded))} | " +
             " | ".join(fmt_ns(ns(f"PlanarPose/visp_computePose/{v}{suffix}")) for v, _ in pose_variants) +
             f" | {fmt_ratio(re)} | {fmt_ratio(rs)} | {met} | {fmt_allocs(allocs(lag))} | "
             f"{fmt_allocs(max(ours_allocs) if ours_allocs else None)} |")
    park = "PlanarPose/ibvs_park_step"
    if park in runs:
        emit(f"\nOne `Parking::step` (seeded fit, filter, law) in the same run: {fmt_ns(ns(park))} ns, "
             f"{fmt_ratio(ratio(ns('PlanarPose/visp_computePose/lagrange_vvs'), ns(park)))} faster than "
             "Lagrange+VVS alone.")
    if any(n.startswith("PoseAccuracy/") for n in runs):
        emit("\nAccuracy: the same noisy pixels to both, 64 views × 20 draws of Gaussian noise σ on each "
             "coordinate (one view each at σ = 0); ibvs from the pixels alone; vpPose's 6-DoF cMo turned into "
             "(x, y, yaw) with the mount. Position error ‖(x, y) − truth‖ [mm], heading error [deg], "
             "median / 95th percentile; failed: fits that returned no pose.\n")
        emit("| σ [px] | vpPose method | ibvs position | vpPose position | ibvs heading | vpPose heading | "
             "failed (ibvs, vpPose) |")
        emit("|---:|---|---:|---:|---:|---:|---:|")

        def pair(r, who, what, unit_digits):
            med, p95 = r.get(f"{who}_{what}_med_{unit_digits[0]}"), r.get(f"{who}_{what}_p95_{unit_digits[0]}")
            if med is None or p95 is None:
                return "—"
            return f"{med:.{unit_digits[1]}g} / {p95:.{unit_digits[1]}g}"

        for sigma in ("0", "0.1", "0.5"):
            for v, label in pose_variants:
                r = runs.get(f"PoseAccuracy/noise_{sigma}/{v}/iterations:1") or runs.get(f"PoseAccuracy/noise_{sigma}/{v}")
                if r is None:
                    continue
                emit(f"| {sigma} | {label} | {pair(r, 'ibvs', 'pos', ('mm', 3))} | {pair(r, 'visp', 'pos', ('mm', 3))} | "
                     f"{pair(r, 'ibvs', 'head', ('deg', 3))} | {pair(r, 'visp', 'head', ('deg', 3))} | "
                     f"{r.get('ibvs_failed', 0):.0f}, {r.get('visp_failed', 0):.0f} |")
    emit("")

# --- vision: detection, tracking, the frame-to-command step ------------------------------
if any(n.startswith(("detect/", "memory_pass/", "track4/", "frame_to_command/", "visp/vpdot2/")) for n in runs):
    emit("### Dot detection on a full frame vs one memory pass\n")
    emit("Four rendered dots; `BlobDetector` as `ibvs_detect_dots` runs it (local threshold: its default and the "
         "tracker's full-frame mode; Otsu for comparison). memory pass: one loop summing every byte of the same "
         "frame. detect/pass: how many memory passes one detection costs (target for 640×480, local: ≤ 3).\n")
    emit("| frame | memory pass [ns] | local float [ns] | local double [ns] | Otsu float [ns] | Otsu double [ns] | "
         "local/pass (f, d) | Otsu/pass (f, d) | target | met | allocs/step |")
    emit("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|")
    for size in ("640x480", "1280x720"):
        mem = ns(f"memory_pass/{size}")
        names = {(m, sc): f"detect/{sc}/{size}/{m}" for m in ("local", "otsu") for sc in ("float", "double")}
        r = {k: ratio(ns(v), mem) for k, v in names.items()}
        worst_local = max((x for x in (r[("local", "float")], r[("local", "double")]) if x is not None), default=None)
        target = size == "640x480"
        met = "—" if not target or worst_local is None else "yes" if worst_local <= 3 else "NO"
        worst_allocs = max((allocs(v) for v in list(names.values()) + [f"memory_pass/{size}"] if allocs(v) is not None),
                           default=None)
        emit(f"| {size} | {fmt_ns(mem)} | " + " | ".join(fmt_ns(ns(names[(m, sc)])) for m in ("local", "otsu")
                                                        for sc in ("float", "double")) +
             f" | {fmt_ratio(r[('local', 'float')])}, {fmt_ratio(r[('local', 'double')])} | "
             f"{fmt_ratio(r[('otsu', 'float')])}, {fmt_ratio(r[('otsu', 'double')])} | {'≤ 3×' if target else '—'} | "
             f"{met} | {fmt_allocs(worst_allocs)} |")

    v = "visp/vpdot2/track4/640x480"
    if v in runs or any(n == v for n, _ in errors):
        emit("\n### Tracking four dots: `DotTracker<S,4>` vs four `vpDot2::track` (ViSP 3.5)\n")
        emit("Same binary, same run, same 640×480 frames of a moving target, both initialised on frame 0. "
             "vpDot2/ibvs is how many times faster ibvs is. Δ: the largest distance between the two trackers' "
             "centres over the sequence [px].\n")
        emit("| vpDot2 [ns] | ibvs double [ns] | ibvs float [ns] | vpDot2/ibvs double | vpDot2/ibvs float | target | "
             "met (double, float) | allocs/step vpDot2 | allocs/step ibvs (d, f) | max Δ double | max Δ float |")
        emit("|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|")
        d, f = "ibvs/double/track4/640x480", "ibvs/float/track4/640x480"
        rd, rf = ratio(ns(v), ns(d)), ratio(ns(v), ns(f))
        met = "—" if rd is None or rf is None else f"{'yes' if rd >= 5 else 'NO'}, {'yes' if rf >= 5 else 'NO'}"
        dd, df = runs.get(d, {}).get("max_diff_px"), runs.get(f, {}).get("max_diff_px")
        emit(f"| {fmt_ns(ns(v))} | {fmt_ns(ns(d))} | {fmt_ns(ns(f))} | {fmt_ratio(rd)} | {fmt_ratio(rf)} | ≥ 5× | {met} | "
             f"{fmt_allocs(allocs(v))} | {fmt_allocs(allocs(d))}, {fmt_allocs(allocs(f))} | "
             f"{'—' if dd is None else f'{dd:.3f}'} | {'—' if df is None else f'{df:.3f}'} |")

    emit("\n### The frame-to-wheel-command step, 640×480\n")
    emit("One loop period after the frame is grabbed: `DotTracker::track`, normalization (eq 45), `IbvsLaw::step` "
         "(desired interaction, joint inversion, wheel limits), `protocol::encode_wheel_command`. Tracking alone "
         "(ibvs_bench_vision) for comparison; share: tracking's part of the whole step.\n")
    emit("| scalar | tracking [ns] | frame to command [ns] | tracking share | allocs/step |")
    emit("|---|---:|---:|---:|---:|")
    for sc in ("float", "double"):
        t, w = ns(f"track4/{sc}/640x480"), ns(f"frame_to_command/{sc}/640x480")
        share = ratio(t, w)
        a = [x for x in (allocs(f"track4/{sc}/640x480"), allocs(f"frame_to_command/{sc}/640x480")) if x is not None]
        emit(f"| {sc} | {fmt_ns(t)} | {fmt_ns(w)} | {'—' if share is None else f'{100 * share:.0f} %'} | "
             f"{fmt_allocs(max(a) if a else None)} |")
    emit("")

# --- the control step, N = 4 ----------------------------------------------------------------
models = ("desired", "current", "mean")
inversions = ("factored", "joint")
extras = ("plain", "limits", "monitor", "limits+monitor")
emit("### Control step `IbvsLaw<S,4>::step` [ns], every mode\n")
emit("plain: the law alone; limits: with `LawOptions::limits` (10 rad/s, 60 rad/s²); monitor: plus "
     "`LyapunovMonitor::update(‖e‖²)` after the step. allocs: the largest allocs/step of the row.\n")
emit("| interaction | inversion | " + " | ".join(f"float {x}" for x in extras) + " | " +
     " | ".join(f"double {x}" for x in extras) + " | allocs |")
emit("|---|---|" + "---:|" * (2 * len(extras) + 1))
for m in models:
    for inv in inversions:
        cells, worst = [], None
        for s in ("float", "double"):
            for x in extras:
                n = f"step/{s}/N4/{m}/{inv}/{x}"
                cells.append(fmt_ns(ns(n)))
                a = allocs(n)
                if a is not None:
                    worst = a if worst is None else max(worst, a)
        emit(f"| {m} | {inv} | " + " | ".join(cells) + f" | {fmt_allocs(worst)} |")

# --- pieces --------------------------------------------------------------------------------
emit("\n### Building the law and each piece alone [ns]\n")
emit("| piece | float | double | allocs/step (f, d) |")
emit("|---|---:|---:|---:|")
names = sorted({n.split("/", 2)[2] for n in runs if n.startswith(("piece/", "construct/"))},
               key=lambda x: (x.split("/")[0], len(x), x))
for kind in ("construct", "piece"):
    for rest in names:
        f, d = f"{kind}/float/{rest}", f"{kind}/double/{rest}"
        if f not in runs and d not in runs:
            continue
        label = f"law construction {rest}" if kind == "construct" else rest
        emit(f"| {label} | {fmt_ns(ns(f))} | {fmt_ns(ns(d))} | {fmt_allocs(allocs(f))}, {fmt_allocs(allocs(d))} |")

# --- allocations and errors ----------------------------------------------------------------
ours = [n for n in runs if "visp" not in n and not n.startswith("PoseAccuracy/")]
allocating = [n for n in ours if (allocs(n) or 0) > 0]
emit("\n### Allocations\n")
if allocating:
    emit("ibvs benchmarks that allocated in their timed loop: " + ", ".join(f"`{n}` ({allocs(n):.3g})" for n in allocating))
else:
    emit(f"All {len(ours)} ibvs benchmarks: 0 heap allocations per step (operator new and the malloc family counted).")
if errors:
    emit("\n### Errors\n")
    for n, msg in errors:
        emit(f"- `{n}`: {msg}")

print("\n".join(lines))
sys.exit(1 if errors else 0)
