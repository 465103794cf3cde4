#!/usr/bin/env python3
"""Regenerates the tables of BENCHMARKS.md from the raw Google Benchmark JSON.

Usage (normally through scripts/run-benchmarks):
  bench_table.py --json BENCHMARKS.json --stack-ci STEP_STACK.ci --md BENCHMARKS.md
  bench_table.py --json BENCHMARKS.json --stack-ci STEP_STACK.ci --report

The generated part of the Markdown file is everything between the lines
'<!-- bench:begin -->' and '<!-- bench:end -->'; the rest is left as written.
Figures are medians over the repetitions when the run had repetitions, else
the single run. The stack figures come from GCC's -fcallgraph-info=su file of
tests/bench/step_stack.cpp (worst path through the call graph) and from the
stack-painting measurement the suite stores in the JSON context.
Python 3 standard library only.
"""
import argparse
import json
import re
import sys

BEGIN = "<!-- bench:begin -->"
END = "<!-- bench:end -->"

# Floating-point operations of one steady-state fixed-lag step (window 5, paper mode), counted
# by scripts/firmware-budget from the bare-metal trace (VFP instructions the step executes) and
# read from its --save-json file with --fp-ops: {"double": Cortex-M7 image, "float": M4F}.
FP_OPS_STEP = None
FP_OPS_SOURCE = None
# Assumed scalar peak: 2 FP multiplies + 2 FP adds per cycle (no FMA: the
# project builds with -ffp-contract=off) at the nominal clock of the JSON context.
FLOPS_PER_CYCLE = 4

TO_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def index_runs(doc):
    """name -> {'median': ns, 'cv': fraction or None, 'reps': n}."""
    runs = {}
    singles = {}
    for b in doc["benchmarks"]:
        unit = TO_NS[b.get("time_unit", "ns")]
        # Benchmarks with a fixed iteration/repetition count carry it in the name.
        name = re.sub(r"/(iterations|repeats):\d+", "", b.get("run_name", b["name"]))
        if b.get("run_type") == "aggregate":
            entry = runs.setdefault(name, {"median": None, "cv": None,
                                           "reps": b.get("repetitions", 0)})
            agg = b.get("aggregate_name")
            if agg == "median":
                entry["median"] = b["real_time"] * unit
                entry["median_cpu"] = b["cpu_time"] * unit
            elif agg == "cv":
                entry["cv"] = b["real_time"]
        else:
            singles.setdefault(name, []).append((b["cpu_time"] * unit, b["real_time"] * unit))
    for name, times in singles.items():
        if name not in runs or runs[name]["median"] is None:
            cpu = sorted(t[0] for t in times)
            wall = sorted(t[1] for t in times)
            runs[name] = {"median": wall[len(wall) // 2], "median_cpu": cpu[len(cpu) // 2],
                          "cv": None, "reps": len(times)}
    return runs


def parse_ci(path):
    """Worst stack path (bytes) from each stack_step_* root of a GCC .ci file."""
    try:
        text = open(path, encoding="utf-8").read()
    except OSError:
        return None
    nodes = {}
    for m in re.finditer(r'node: \{ title: "([^"]*)" label: "([^"]*)"', text):
        title, label = m.group(1), m.group(2)
        size = re.search(r"(\d+) bytes \((static|dynamic[^)]*)\)", label)
        nodes[title] = (label.split("\\n")[0], int(size.group(1)) if size else None)
    edges = {}
    for m in re.finditer(r'edge: \{ sourcename: "([^"]*)" targetname: "([^"]*)"', text):
        edges.setdefault(m.group(1), set()).add(m.group(2))

    def worst(title, seen):
        label, size = nodes.get(title, (title, None))
        own = size or 0
        best, best_path, unknown = 0, [], set()
        if size is None:
            unknown.add(label)
        for t in edges.get(title, ()):
            if t in seen:
                continue
            d, p, u = worst(t, seen | {t})
            unknown |= u
            if d > best:
                best, best_path = d, p
        return own + best, [(label, own)] + best_path, unknown

    out = {}
    for title, (label, _) in nodes.items():
        m = re.search(r"stack_step_(\w+)\(", label)
        if m:
            out[m.group(1)] = worst(title, {title})
    return out


def ns(v):
    if v is None:
        return "—"
    if v >= 1e6:
        return f"{v / 1e6:,.1f} ms"
    if v >= 1e4:
        return f"{v / 1e3:,.1f} µs"
    return f"{v:,.0f} ns"


def ratio(a, b):
    if a is None or b is None or b == 0:
        return "—"
    return f"{a / b:.2f}×"


def cv(entry):
    return "—" if entry is None or entry.get("cv") is None else f"{100 * entry['cv']:.1f} %"


# Which median the tables use: CPU time of the benchmark thread by default,
# because the machine is shared and wall time includes the time other
# processes held the core; wall time is shown beside it.
def get(runs, name, wall=False):
    e = runs.get(name)
    if e is None:
        return None
    return e["median"] if wall else e.get("median_cpu")


def counter(doc, name, key):
    """A user counter of benchmark `name`: its median aggregate, else its first run."""
    found = None
    for b in doc["benchmarks"]:
        run = re.sub(r"/(iterations|repeats):\d+", "", b.get("run_name", b["name"]))
        if run != name or key not in b:
            continue
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                return b[key]
        elif found is None:
            found = b[key]
    return found


def batch_sizes(runs):
    sizes = set()
    for name in runs:
        m = re.match(r"batch/.*/N:(\d+)", name)
        if m:
            sizes.add(int(m.group(1)))
    return sorted(sizes)


# Rows of the one-step table: (label, scalar, benchmark name).
STEP_ROWS = [
    ("fixed-lag `paper`, with its consistency monitor (the ECU's)", "double",
     "step/fixed_lag/paper/double/M:5"),
    ("fixed-lag `marginal`, with its consistency monitor (as `--estimator fgls` runs)", "double",
     "step/fixed_lag/marginal/double/M:5"),
    ("fixed-lag `paper`, with its consistency monitor", "float", "step/fixed_lag/paper/float/M:5"),
    ("fixed-lag `marginal`, with its consistency monitor", "float",
     "step/fixed_lag/marginal/float/M:5"),
    ("fixed-lag `paper`, plain (the paper's smoother, `--no-monitor`)", "double",
     "step/fixed_lag_plain/paper/double/M:5"),
    ("fixed-lag `marginal`, plain (`--no-monitor`)", "double",
     "step/fixed_lag_plain/marginal/double/M:5"),
    ("dense Eigen LLT, fixed-size 22×12 A, with σ", "double",
     "step/dense_llt_fixed/with_sigma/double"),
    ("dense Eigen LLT, fixed-size, solve only", "double",
     "step/dense_llt_fixed/solve_only/double"),
    ("dense Eigen LLT, dynamic MatrixXd, with σ", "double",
     "step/dense_llt_dynamic/with_sigma/double"),
    ("dense Eigen LLT, dynamic MatrixXd, solve only", "double",
     "step/dense_llt_dynamic/solve_only/double"),
    ("Kalman baseline (the paper's; its consistency monitor off)", "double", "step/kalman/double"),
    ("Kalman baseline (the paper's; its consistency monitor off)", "float", "step/kalman/float"),
    ("Kalman filter with its consistency monitor (as `--estimator kf` runs)", "double",
     "step/kalman_monitored/double"),
    ("saturating smoother, lag 0, 3 Gauss-Newton iterations (`--estimator nonlinear`)", "double",
     "step/saturating/double"),
    ("saturating smoother, lag 0", "float", "step/saturating/float"),
    ("blend: Kalman filter + saturating smoother (`--estimator blend`)", "double",
     "step/blend/double"),
    ("blend", "float", "step/blend/float"),
]
# The pipeline row with a reader thread: timed on the wall (the CPU time of the benchmark thread
# leaves the reader's out), and Google Benchmark names it .../real_time.
STREAM_ROW = "pipeline/asc_stream_to_estimate/double/real_time"
# Whole-pipeline rows: (label, benchmark name).
PIPELINE_ROWS = [
    ("frames in memory → E2E → decode → samples → estimate → output frame",
     "pipeline/frames_to_estimate/double"),
    ("candump text → parse (CandumpScanner, streamed) → the same",
     "pipeline/candump_text_to_estimate/double"),
    ("Vector ASC text → parse (AscScanner, streamed) → the same",
     "pipeline/asc_scanner_to_estimate/double"),
    ("Vector ASC text → `read_asc` into records → the same (read in one go, as "
     "`estimate --log --inputs` reads)", "pipeline/asc_text_to_estimate/double"),
    ("Vector ASC text → `canlog::LogStream` (parsed on a reader thread while the ECU runs) → the "
     "same (`sideslip estimate --log lap.asc`); **wall time**, two threads",
     STREAM_ROW),
]
# Parser rows: (label, benchmark name); each benchmark has a "lines" counter.
PARSE_ROWS = [
    ("`CandumpScanner` (zero-copy views, what the pipeline row uses)",
     "parse/candump_scanner/lap"),
    ("`read_candump` into `LogFrame` records (what `sideslip estimate --log` does)",
     "parse/read_candump_records/lap"),
    ("the getline parser it replaced (test reference)", "parse/old_getline_parser/lap"),
    ("`AscScanner` (the lap as Vector ASC text; zero-copy views, streamed)",
     "parse/asc_scanner/lap"),
    ("`read_asc` into `LogFrame` records (the lap as Vector ASC text)",
     "parse/read_asc_records/lap"),
]
# Decode rows: (label, benchmark name); each benchmark has a "frames" counter.
DECODE_ROWS = [
    ("generated codec (`sideslip-dbcgen`, what the ECU runs): decode + to_input",
     "decode/generated_codec/lap"),
    ("run-time input map (`--inputs`, the same layout): its `CarLayout` built from the DBC at "
     "run time, binding lookup + `car_decode_input` (as `CarBusTranscoder` runs it)",
     "decode/input_map_runtime/lap"),
]
# Stack rows: (.ci root key, label, JSON context key of the painted figure).
STACK_ROWS = [
    ("fixed_lag_double", "`FixedLagSmoother<double, 5>::step`",
     "stack_painted FixedLagSmoother<double, 5>::step (bytes)"),
    ("fixed_lag_float", "`FixedLagSmoother<float, 5>::step`",
     "stack_painted FixedLagSmoother<float, 5>::step (bytes)"),
    ("kalman_double", "`LinearKalmanFilter<double>::step`",
     "stack_painted LinearKalmanFilter<double>::step (bytes)"),
]


def verdict(ok):
    return "yes" if ok else "**no**"


def section_intro(doc, runs, stack):
    """Provenance, machine, data and how the figures were taken."""
    ctx = doc["context"]
    L = []
    add = L.append
    cmd = ctx.get("command", "(run without scripts/run-benchmarks)")
    add(f"Generated by `scripts/bench_table.py` from `{cmd}` "
        f"(raw JSON beside this file); date {ctx.get('date', '?')}.")
    add("")
    add("**Machine:** " + f"{ctx.get('cpu_model', '?')}, {ctx.get('num_cpus', '?')} logical CPUs "
        f"(shared with other builds: load average at start "
        f"{', '.join(f'{x:.2f}' for x in ctx.get('load_avg', []))}), "
        f"{ctx.get('mhz_per_cpu', '?')} MHz nominal; compiler {ctx.get('compiler', '?')}; "
        f"flags `{ctx.get('build_flags', '?')}`; Google Benchmark library "
        f"{ctx.get('library_build_type', '?')} build.")
    add("")
    add(f"**Data:** {ctx.get('data_source', '?')}.")
    add("")
    add("**Baselines solve the same problems** (checked by the suite before timing, "
        "the run fails otherwise): dense LLT vs the core's `paper` mode, "
        f"max |Δ| = {ctx.get('check dense LLT vs core paper mode, max |diff|', '?')} "
        "(β and σβ over 20,000 steps); SimplicialLDLT vs the core batch, "
        f"max |Δ| = {ctx.get('check SimplicialLDLT vs core batch, max |diff|', '?')} (N = 10,000).")
    add("")
    reps = max((e.get("reps", 1) for e in runs.values()), default=1)
    add(f"Times are medians over {reps} repetitions (fewer where noted) of the CPU time "
        "of the benchmark thread (the machine is shared: wall time also counts the time "
        "other processes held the core, and is given beside it); ratios and target "
        "verdicts use CPU time. CV = coefficient of variation of wall time over the "
        "repetitions.")
    add("")
    return L


def section_step(doc, runs, stack):
    """One fixed-lag step against dense LLT and the Kalman filter."""
    L = []
    add = L.append
    dense = get(runs, "step/dense_llt_fixed/with_sigma/double")
    dense_solve = get(runs, "step/dense_llt_fixed/solve_only/double")
    kalman = get(runs, "step/kalman/double")
    add("### One step (window M = 5, cycling through the lap)")
    add("")
    add("| estimator | scalar | median / step (CPU) | wall | CV | vs dense LLT (with σ) | "
        "vs dense LLT (solve only) | vs Kalman |")
    add("|---|---|---|---|---|---|---|---|")
    for label, scalar, name in STEP_ROWS:
        t = get(runs, name)
        add(f"| {label} | {scalar} | {ns(t)} | {ns(get(runs, name, wall=True))} | "
            f"{cv(runs.get(name))} | "
            f"{ratio(dense, t)} faster | {ratio(dense_solve, t)} faster | "
            f"{ratio(t, kalman)} the cost |")
    add("")
    add("\"vs dense\" = dense time / this time (how many times faster); \"vs Kalman\" = this "
        "time / Kalman time.")
    add("")
    return L


def section_pipeline(doc, runs, stack):
    """The whole host pipeline per lap."""
    L = []
    add = L.append
    add("Whole host pipeline on the converted lap (55,001 samples, 192,504 frames; "
        "the firmware's EcuApplication, paper mode, window 5):")
    add("")
    add("| pipeline | median per lap (CPU, unless marked wall) | samples per second |")
    add("|---|---|---|")
    for label, name in PIPELINE_ROWS:
        t = get(runs, name, wall=name == STREAM_ROW)
        if t is None:
            add(f"| {label} | not run | — |")
        else:
            add(f"| {label} | {t / 1e6:.1f} ms | {55001 / (t * 1e-9) / 1e6:.2f} million |")
    add("")
    return L


def section_parse(doc, runs, stack):
    """Candump parsing alone."""
    L = []
    add = L.append
    add("Parsing alone, the same lap as candump (or Vector ASC) text in memory (CPU time):")
    add("")
    add("| parser | per lap | per line |")
    add("|---|---|---|")
    for label, name in PARSE_ROWS:
        t = get(runs, name)
        lines = counter(doc, name, "lines")
        if t is None or not lines:
            add(f"| {label} | not run | — |")
        else:
            add(f"| {label} | {t / 1e6:.2f} ms | {t / lines:.1f} ns |")
    add("")
    return L


def section_decode(doc, runs, stack):
    """Frame decoding: generated codec against the run-time input map."""
    L = []
    add = L.append
    add("Decoding each frame of the converted lap to its estimator input (SI), CPU time; both "
        "paths give the same bits (`InputMap.SelfMapDecodesBitExactLikeTheGeneratedCodec`):")
    add("")
    add("| decoder | per lap | per frame | × generated |")
    add("|---|---|---|---|")
    base = get(runs, DECODE_ROWS[0][1])
    for label, name in DECODE_ROWS:
        t = get(runs, name)
        frames = counter(doc, name, "frames")
        if t is None or not frames:
            add(f"| {label} | not run | — | — |")
        else:
            ratio = f"{t / base:.2f}" if base else "—"
            add(f"| {label} | {t / 1e6:.2f} ms | {t / frames:.1f} ns | {ratio} |")
    add("")
    return L


def section_flops(doc, runs, stack):
    """Achieved fraction of the assumed scalar peak."""
    ctx = doc["context"]
    L = []
    add = L.append
    mhz = float(ctx.get("mhz_per_cpu", 0) or 0)
    peak = mhz * 1e6 * FLOPS_PER_CYCLE
    add("### Achieved fraction of the assumed scalar peak (double, M = 5)")
    add("")
    add(f"Assumed peak: {mhz:.0f} MHz (nominal, from the JSON context; the VM does not expose "
        f"boost clocks) × {FLOPS_PER_CYCLE} scalar FP operations per cycle = "
        f"{peak / 1e9:.2f} GFLOP/s.")
    add("")
    if not FP_OPS_STEP or "double" not in FP_OPS_STEP:
        add("Not in this table: the FP operations per step are counted from the bare-metal trace "
            "(`scripts/firmware-budget --save-json build/cross-budget.json`, run by "
            "scripts/run-cross) and passed with `bench_table.py --fp-ops`.")
        add("")
        return L
    add(f"FP operations per step: the median count of the Cortex-M7 (double) image's paper-mode "
        f"step, VFP add, sub, mul, div and sqrt it executes (multiply-accumulate 2), from "
        f"`{FP_OPS_SOURCE}` (scripts/firmware-budget; the M4F float step: "
        f"{FP_OPS_STEP.get('float', '?')}). The same source and scalar type as this row, compiled "
        f"for another target; the marginal step is not traced there, so it has no row.")
    add("")
    add("| mode | FP ops / step | median | achieved | fraction of peak |")
    add("|---|---|---|---|---|")
    t = get(runs, "step/fixed_lag/paper/double/M:5")
    if t and peak:
        ops = FP_OPS_STEP["double"]
        rate = ops / (t * 1e-9)
        add(f"| `paper` | {ops} | {ns(t)} | {rate / 1e9:.2f} GFLOP/s | {100 * rate / peak:.1f} % |")
    add("")
    return L


def section_batch(doc, runs, stack):
    """Batch smoother against SimplicialLDLT, per sample."""
    L = []
    add = L.append
    add("### Batch over N samples (the lap repeated), CPU time per sample")
    add("")
    add("| N | core, σ (double) | core, no σ (double) | core, σ (float) | "
        "SimplicialLDLT AMD factor+solve | SimplicialLDLT natural factor+solve | "
        "triplet assembly | LDLT AMD / core no σ | LDLT natural / core no σ | core σ total (CPU) |")
    add("|---|---|---|---|---|---|---|---|---|---|")
    for n in batch_sizes(runs):
        def per(name):
            t = get(runs, name)
            return None if t is None else t / n
        cs = per(f"batch/core/with_sigma/double/N:{n}/sigma:1")
        cn = per(f"batch/core/no_sigma/double/N:{n}/sigma:0")
        cf = per(f"batch/core/with_sigma/float/N:{n}/sigma:1")
        la = per(f"batch/eigen_ldlt_amd/factor_solve/double/N:{n}")
        ln = per(f"batch/eigen_ldlt_natural/factor_solve/double/N:{n}")
        asm = per(f"batch/eigen_ldlt/assembly/double/N:{n}")

        def f(v):
            return "—" if v is None else f"{v:,.1f} ns"
        total = get(runs, f"batch/core/with_sigma/double/N:{n}/sigma:1")
        total_wall = get(runs, f"batch/core/with_sigma/double/N:{n}/sigma:1", wall=True)
        add(f"| {n:,} | {f(cs)} | {f(cn)} | {f(cf)} | {f(la)} | {f(ln)} | {f(asm)} | "
            f"{ratio(la, cn)} | {ratio(ln, cn)} | {ns(total)} ({ns(total_wall)} wall) |")
    add("")
    return L


def section_streaming(doc, runs, stack):
    """Streaming batch (solve_streaming)."""
    L = []
    add = L.append
    add("Streaming batch (`BatchSmoother::solve_streaming`): the samples are pulled from a "
        "functor that generates the lap repeated, so there is no N-sized input array; stored "
        "per sample are the cell and the output `Estimate` only.")
    add("")
    add("| N | streaming, σ (double) | streaming, no σ (double) | LDLT AMD / streaming no σ | "
        "streaming σ total (CPU) | bytes per sample (cell + output) |")
    add("|---|---|---|---|---|---|")
    for n in batch_sizes(runs):
        sname = f"batch/core_streaming/with_sigma/double/N:{n}/sigma:1"
        ts = get(runs, sname)
        tn = get(runs, f"batch/core_streaming/no_sigma/double/N:{n}/sigma:0")
        if ts is None and tn is None:
            continue
        la = get(runs, f"batch/eigen_ldlt_amd/factor_solve/double/N:{n}")
        bps = counter(doc, sname, "bytes_per_sample")
        add(f"| {n:,} | {'—' if ts is None else f'{ts / n:,.1f} ns'} | "
            f"{'—' if tn is None else f'{tn / n:,.1f} ns'} | {ratio(la, tn)} | "
            f"{ns(ts)} ({ns(get(runs, sname, wall=True))} wall) | "
            f"{'—' if bps is None else f'{bps:.0f}'} |")
    add("")
    add("N = 1e7 runs one iteration per repetition (core: 3 repetitions; Eigen: 1, a "
        "SimplicialLDLT of 2e7 unknowns takes tens of seconds). The Eigen times exclude the "
        "triplet assembly (its own column); the core times include everything "
        "(gating, factor terms, factor, solve).")
    add("")
    return L


def section_window(doc, runs, stack):
    """Step time against the window length."""
    L = []
    add = L.append
    add("### Fixed-lag step vs window length (double)")
    add("")
    add("| M | `paper` (CPU) | `marginal` (CPU) | `paper` per block (M+1) |")
    add("|---|---|---|---|")
    for m in range(2, 21):
        p = get(runs, f"window/paper/double/M:{m}")
        q = get(runs, f"window/marginal/double/M:{m}")
        if p is None and q is None:
            continue
        add(f"| {m} | {ns(p)} | {ns(q)} | {ns(None if p is None else p / (m + 1))} |")
    add("")
    return L


def section_memory(doc, runs, stack):
    """Object sizes and the stack of one step."""
    ctx = doc["context"]
    L = []
    add = L.append
    add("### Memory")
    add("")
    add("| object | bytes |")
    add("|---|---|")
    for k in sorted(ctx):
        if k.startswith("sizeof "):
            add(f"| `{k[7:]}` | {ctx[k]} |")
    add("")
    add("Batch storage per sample: `solve()` needs one `BatchCell` (see above) for the solver, "
        "plus the caller's input `Sample` and output `Estimate` arrays; `solve_streaming()` "
        "pulls its input from a functor and needs the cell and the output only.")
    add("")
    add("Worst stack depth of one step on the host (x86-64, this build):")
    add("")
    add("| step | GCC -fcallgraph-info=su, worst path | stack painting |")
    add("|---|---|---|")
    for key, label, painted in STACK_ROWS:
        s = (stack or {}).get(key)
        static = "—" if s is None else f"{s[0]} bytes" + (
            f" + external {', '.join(sorted(s[2]))}" if s[2] else "")
        add(f"| {label} | {static} | {ctx.get(painted, '—')} bytes |")
    add("")
    add("Stack painting: the step runs on a thread whose 256 KiB stack was filled with a "
        "pattern; the figure is the high-water mark minus that of an empty job on the same "
        f"kind of thread ({ctx.get('stack_painted thread baseline (bytes)', '?')} bytes: glibc's "
        "thread descriptor and TLS sit at the top of a user stack). It includes the loop frame "
        "of the job and the return-value slot of the wrapper, so it is an upper bound.")
    add("")
    return L


def section_targets(doc, runs, stack):
    """The issue targets, with verdicts."""
    ctx = doc["context"]
    dense = get(runs, "step/dense_llt_fixed/with_sigma/double")
    dense_solve = get(runs, "step/dense_llt_fixed/solve_only/double")
    L = []
    add = L.append
    add("### Targets (host, double, release, one core)")
    add("")
    add("| target | measured | met? |")
    add("|---|---|---|")

    for mode, prefix, what in (("paper", "step/fixed_lag_plain", ", plain"),
                               ("marginal", "step/fixed_lag_plain", ", plain"),
                               ("paper", "step/fixed_lag", ", with the monitor"),
                               ("marginal", "step/fixed_lag", ", with the monitor")):
        t = get(runs, f"{prefix}/{mode}/double/M:5")
        if t is not None:
            tw = get(runs, f"{prefix}/{mode}/double/M:5", wall=True)
            add(f"| one complete fixed-lag step (`{mode}`{what}) ≤ 200 ns median | {ns(t)} CPU "
                f"({ns(tw)} wall) | {verdict(t <= 200)} on CPU time, "
                f"{verdict(tw <= 200)} on wall time |")
            if dense:
                add(f"| `{mode}` step ≥ 5× faster than dense LLT with σ | {ratio(dense, t)} | "
                    f"{verdict(dense / t >= 5)} |")
            if dense_solve:
                add(f"| `{mode}` step ≥ 5× faster than dense LLT solve only | "
                    f"{ratio(dense_solve, t)} | {verdict(dense_solve / t >= 5)} |")
    sizes = batch_sizes(runs)
    per_sample = [get(runs, f"batch/core/with_sigma/double/N:{n}/sigma:1") for n in sizes]
    per_sample = [None if t is None else t / n for t, n in zip(per_sample, sizes)]
    if per_sample and all(v is not None for v in per_sample):
        spread = max(per_sample) / min(per_sample)
        add(f"| batch flat time per sample {sizes[0]:,} … {sizes[-1]:,} (max/min) | "
            f"{spread:.2f} | {verdict(spread <= 1.5)} (flat = within 1.5×) |")
    ratios = []
    for n in sizes:
        la = get(runs, f"batch/eigen_ldlt_amd/factor_solve/double/N:{n}")
        cn = get(runs, f"batch/core/no_sigma/double/N:{n}/sigma:0")
        if la and cn:
            ratios.append((n, la / cn))
    if ratios:
        worst = min(ratios, key=lambda x: x[1])
        add(f"| batch ≥ 5× faster than SimplicialLDLT (AMD, default), every N | "
            f"worst {worst[1]:.2f}× at N = {worst[0]:,} | {verdict(worst[1] >= 5)} |")
    t7 = get(runs, "batch/core/with_sigma/double/N:10000000/sigma:1")
    if t7 is not None:
        t7w = get(runs, "batch/core/with_sigma/double/N:10000000/sigma:1", wall=True)
        add(f"| 1e7 samples < 2 s (with σ) | {ns(t7)} CPU ({ns(t7w)} wall) | "
            f"{verdict(t7 < 2e9)} on CPU time, {verdict(t7w < 2e9)} on wall time |")
    else:
        add("| 1e7 samples < 2 s | not run (quick mode) | — |")
    cell = int(ctx.get("sizeof BatchCell<double>", 0))
    add(f"| ≤ 100 bytes per sample (solver storage, `BatchCell<double>`) | {cell} | "
        f"{verdict(cell <= 100)} |")
    inout = cell + int(ctx.get("sizeof Sample<double>", 0)) + int(
        ctx.get("sizeof Estimate<double>", 0))
    add(f"| … counting the caller's input and output arrays too | {inout} | "
        f"{verdict(inout <= 100)} |")
    ssizes = [n for n in sizes
              if get(runs, f"batch/core_streaming/with_sigma/double/N:{n}/sigma:1") is not None]
    sper = [get(runs, f"batch/core_streaming/with_sigma/double/N:{n}/sigma:1") / n
            for n in ssizes]
    if sper:
        spread = max(sper) / min(sper)
        add(f"| streaming batch flat time per sample {ssizes[0]:,} … {ssizes[-1]:,} (max/min) | "
            f"{spread:.2f} | {verdict(spread <= 1.5)} (flat = within 1.5×) |")
    sratios = []
    for n in ssizes:
        la = get(runs, f"batch/eigen_ldlt_amd/factor_solve/double/N:{n}")
        tn = get(runs, f"batch/core_streaming/no_sigma/double/N:{n}/sigma:0")
        if la and tn:
            sratios.append((n, la / tn))
    if sratios:
        worst = min(sratios, key=lambda x: x[1])
        add(f"| streaming batch ≥ 5× faster than SimplicialLDLT (AMD), every N | "
            f"worst {worst[1]:.2f}× at N = {worst[0]:,} | {verdict(worst[1] >= 5)} |")
    s7 = get(runs, "batch/core_streaming/with_sigma/double/N:10000000/sigma:1")
    if s7 is not None:
        s7w = get(runs, "batch/core_streaming/with_sigma/double/N:10000000/sigma:1", wall=True)
        add(f"| streaming, 1e7 samples < 2 s (with σ) | {ns(s7)} CPU ({ns(s7w)} wall) | "
            f"{verdict(s7 < 2e9)} on CPU time, {verdict(s7w < 2e9)} on wall time |")
    if ssizes:
        bps = counter(doc, f"batch/core_streaming/with_sigma/double/N:{ssizes[0]}/sigma:1",
                      "bytes_per_sample")
        if bps is not None:
            add(f"| ≤ 100 bytes per sample, streaming (cell + output, no input array) | "
                f"{bps:.0f} | {verdict(bps <= 100)} |")
    for label, name in [("frames in memory", "pipeline/frames_to_estimate/double"),
                        ("candump text", "pipeline/candump_text_to_estimate/double")]:
        t = get(runs, name)
        if t is not None:
            rate = 55001 / (t * 1e-9)
            add(f"| host pipeline from {label} ≥ 2 million samples/s (lap < 27.5 ms) | "
                f"{t / 1e6:.1f} ms CPU, {rate / 1e6:.2f} million/s | {verdict(rate >= 2e6)} |")
    for label, name in [("streamed (`AscScanner`), one thread",
                         "pipeline/asc_scanner_to_estimate/double"),
                        ("read into records, one thread", "pipeline/asc_text_to_estimate/double"),
                        ("`canlog::LogStream`, parsing on a reader thread (`sideslip estimate "
                         "--log`)", STREAM_ROW)]:
        wall = name == STREAM_ROW
        t = get(runs, name, wall=wall)
        if t is not None:
            rate = 55001 / (t * 1e-9)
            add(f"| host pipeline from Vector ASC text, {label}, ≥ 1 million samples/s "
                f"(lap < 55 ms) | {t / 1e6:.1f} ms {'wall' if wall else 'CPU'}, "
                f"{rate / 1e6:.2f} million/s | {verdict(rate >= 1e6)} |")
    t = get(runs, "pipeline/asc_scanner_to_estimate/double")
    f = get(runs, "pipeline/frames_to_estimate/double")
    if t is not None and f is not None:
        add(f"| … the same streamed ASC pipeline / frames in memory (same run: what parsing "
            f"adds; machine speed cancels) | {t / f:.2f} × | (no target) |")
    g = get(runs, "decode/generated_codec/lap")
    m = get(runs, "decode/input_map_runtime/lap")
    if g is not None and m is not None:
        add(f"| run-time input map ≤ 2 × the generated codec per frame (same run) | "
            f"{m / g:.2f} × | {verdict(m <= 2 * g)} |")
    for name, what in (("FixedLagSmootherWithoutMonitor<double, 5>", "plain"),
                       ("FixedLagSmoother<double, 5>", "with the monitor's 100-step ring")):
        if f"sizeof {name}" not in ctx:
            continue
        st = int(ctx[f"sizeof {name}"])
        add(f"| estimator state ≤ 1 KiB (`{name}`, {what}) | {st} bytes | "
            f"{verdict(st <= 1024)} |")
    add("")
    return L


SECTIONS = [section_intro, section_step, section_pipeline, section_parse, section_decode,
            section_flops,
            section_batch, section_streaming, section_window, section_memory, section_targets]


def generate(doc, stack):
    runs = index_runs(doc)
    lines = []
    for section in SECTIONS:
        lines += section(doc, runs, stack)
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", required=True)
    ap.add_argument("--stack-ci", required=True)
    ap.add_argument("--md")
    ap.add_argument("--fp-ops", help="scripts/firmware-budget --save-json output (FP ops per step)")
    ap.add_argument("--report", action="store_true")
    a = ap.parse_args()
    doc = load(a.json)
    stack = parse_ci(a.stack_ci)
    if a.fp_ops:
        global FP_OPS_STEP, FP_OPS_SOURCE
        with open(a.fp_ops, encoding="utf-8") as f:
            budget = json.load(f)
        FP_OPS_STEP = {r["scalar"]: r["step_fp_ops"]["median"] for r in budget
                       if "step_fp_ops" in r}
        FP_OPS_SOURCE = a.fp_ops
    if a.report:
        ctx = doc["context"]
        print("sizeof (bytes):")
        for k in sorted(ctx):
            if k.startswith("sizeof "):
                print(f"  {k[7:]:40s} {ctx[k]}")
        print("stack painting (bytes above the empty-thread baseline):")
        for k in sorted(ctx):
            if k.startswith("stack_painted"):
                print(f"  {k[14:]:50s} {ctx[k]}")
        print(f"worst call-graph stack path ({a.stack_ci}):")
        for key, (depth, path, unknown) in sorted((stack or {}).items()):
            print(f"  {key}: {depth} bytes")
            for label, own in path:
                print(f"      {own:5d}  {label}")
            if unknown:
                print(f"      external (no figure): {', '.join(sorted(unknown))}")
        return 0
    if not a.md:
        ap.error("--md or --report required")
    text = open(a.md, encoding="utf-8").read()
    if BEGIN not in text or END not in text:
        sys.exit(f"bench_table.py: {a.md}: markers {BEGIN} / {END} not found")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    with open(a.md, "w", encoding="utf-8") as f:
        f.write(head + BEGIN + "\n" + generate(doc, stack) + "\n" + END + tail)
    return 0


if __name__ == "__main__":
    sys.exit(main())
