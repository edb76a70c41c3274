#!/usr/bin/env bash
# Regenerates docs/performance.md's performance table from measurements on this machine: the criterion
# benches (medians with their 95 % confidence interval) and valgrind's callgrind instruction
# counts of the walking step and the closed-loop step (examples/instructions: N repetitions
# minus 0, divided by N — counts that do not drift with the machine's noise).
#
#   scripts/perf-table.sh              # every bench, short runs (about 10 minutes on 2 cores)
#   BENCHES="walker" scripts/perf-table.sh
#   CRITERION_ARGS="--measurement-time 10" scripts/perf-table.sh
#
# The table lies between the markers `<!-- perf-table:start -->` and `<!-- perf-table:end -->`
# in docs/performance.md; everything else in it is left as it is. Only the benches run by this
# invocation are listed (older results in target/criterion may be of other code). Not part of
# the test command.
set -euo pipefail
cd "$(dirname "$0")/.."

BENCHES=${BENCHES:-"walker devil_stick tour render"}
CRITERION_ARGS=${CRITERION_ARGS:-"--warm-up-time 1 --measurement-time 3"}
REPS=${REPS:-100}
export NODEVICE_SELECT=1
started=$(date +%s)

for b in $BENCHES; do
    # shellcheck disable=SC2086
    cargo bench --locked --bench "$b" -- $CRITERION_ARGS >&2
done

counts=$(mktemp)
trap 'rm -f "$counts" "$counts".cg.*' EXIT
if command -v valgrind >/dev/null; then
    cargo build --locked --release --example instructions >&2
    bin=target/release/examples/instructions
    for what in walk open lqr; do
        total() {
            valgrind --tool=callgrind --callgrind-out-file="$counts.cg.$1.$2" "$bin" "$1" "$2" 2>&1 \
                | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
        }
        base=$(total "$what" 0)
        many=$(total "$what" "$REPS")
        echo "$what $(( (many - base) / REPS ))" >>"$counts"
    done
    # One everything-on app frame at 1280x800 on lavapipe (all threads' instructions; the
    # first run also fills Mesa's shader cache, so the base is the second).
    if cargo build --locked --release --example frame_stats >&2 \
        && target/release/examples/frame_stats 1280x800 0 >/dev/null 2>&1; then
        frames=20
        fbin=target/release/examples/frame_stats
        # Each render profile (the software one is the adapter's here; the standard one is
        # what a GPU gets, its cost on lavapipe stated, not budgeted).
        for profile in software standard; do
            FRAME_PROFILE=$profile target/release/examples/frame_stats 1280x800 0 >/dev/null 2>&1 || true
            ftotal() {
                FRAME_PROFILE=$profile valgrind --tool=callgrind \
                    --callgrind-out-file="$counts.cg.frame.$profile.$1" "$fbin" 1280x800 "$1" 2>&1 \
                    | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
            }
            base=$(ftotal 0)
            many=$(ftotal "$frames")
            echo "frame_$profile $(( (many - base) / frames ))" >>"$counts"
        done
    else
        echo "no GPU adapter: the table gets no frame instruction count" >&2
    fi
else
    echo "valgrind not found: the table gets no instruction counts" >&2
fi

python3 - "$counts" "$started" <<'EOF'
import json, pathlib, sys

started = float(sys.argv[2])
counts = {}
for line in open(sys.argv[1]):
    what, n = line.split()
    counts[what] = int(n)

# What each bench measures (criterion ids; ids not listed are shown as they are).
WHAT = {
    "walk_step/tol_1e-10": "one passive gait step, tol 1e-10 (fresh start each step)",
    "linkage/compass_step_hand_written_tol_1e-10": "the same through the bare hybrid simulator",
    "linkage/compass_step_derived_tol_1e-10": "the compass derived from its linkage file, same step",
    "walk_step_variational/tol_1e-12": "one step with variational equations + saltation, tol 1e-12",
    "gait_cold/lecture_slope": "gait from a cold guess + exact Jacobian + multipliers",
    "continuation/period1_1000_slopes": "period-1 gait over 1000 slopes, multipliers, one bifurcation located",
    "continuation/basin_64x64_50_steps": "basin 64x64, up to 50 steps per point (2 threads)",
    "lqr/design_from_scratch_4.6deg": "hybrid transverse LQR design from scratch at 4.6 deg",
    "lqr/closed_loop_one_step": "one step under the transverse LQR, tol 1e-11",
    "lqr/open_loop_one_step": "the same step, controller off (same path and tolerance)",
    "transverse/vhc_from_gait": "constraint and reduced-dynamics series recovered from the gait",
    "transverse/linearization_1000": "transverse linearization: A(tau) on 1000 points, monodromy, L, A0",
    "torso/plan": "torso biped: planned cycle",
    "torso/lqr_design": "torso biped: linearization on 801 points, Riccati, gains",
    "torso/plan_and_design": "torso biped: both (goal <= 100 ms)",
    "torso/retune": "torso biped: retuning Q, R on the same linearization",
    "torso/lqr_one_step": "torso biped: one step under the LQR, tol 1e-10",
    "devil_stick/plan_with_search_400": "devil stick: plan with the shape search",
    "devil_stick/plan_fixed_shape": "devil stick: plan of a given shape",
    "devil_stick/linearize_riccati_gains": "devil stick: redesign (linearization, Riccati, gains; goal <= 10 ms)",
    "devil_stick/linearize_2001": "devil stick: its linearization on 2001 points (2 threads)",
    "devil_stick/riccati_gains_on_linearization": "devil stick: Riccati + gains on the kept linearization, from Q",
    "devil_stick/retune_from_previous": "devil stick: the app's Q/R retune (from the design's own P(T))",
    "devil_stick/closed_loop_revolution": "devil stick: one closed-loop revolution",
    "devil_stick/saturation_check": "devil stick: saturation check after a design",
    "devil_stick_app/tick_1_60_s": "devil stick in the app: one 60 Hz tick",
    "devil_stick_app/snapshot": "devil stick in the app: snapshot",
    "devil_stick_app/scene_build": "devil stick in the app: scene build",
    "worker/slope_to_gait": "slope change to the re-solved gait's snapshot",
    "frame/full_1280x720": "app frame 1280x720 offscreen on lavapipe (UI + scene + render + read-back)",
    "frame/full_everything_on_1280x720": "the same with every layer on",
    "record/compass_1s_30fps_1280x720": "record 1 s at 30 fps at 1280x720, GIF",
    "record/gif_encode_1280x720": "one frame's GIF quantization",
    "scene/build": "scene build",
}
# Families, by the id's beginning (the rest of the id says which).
WHAT_PREFIX = {
    "frame_part/": "the bare app frame plus one part (lavapipe); /compose: its CPU half",
    "tour_step/switch/": "tour step switch to this scenario: session, commands, first snapshot",
    "tour_step/ready/": "tour step until its background plan is ready",
    "frame/": "app frame on lavapipe, in parts",
}
COUNTS = {
    "walk": "callgrind: one passive gait step, tol 1e-10",
    "open": "callgrind: one step with the controller off, tol 1e-11",
    "lqr": "callgrind: one step under the transverse LQR, tol 1e-11",
    "frame_software": "callgrind: one everything-on app frame, 1280x800, lavapipe, software profile (all threads; examples/frame_stats)",
    "frame_standard": "callgrind: the same frame in the standard profile (egui-wgpu, egui's look)",
}

def describe(full_id):
    if full_id in WHAT:
        return WHAT[full_id]
    return next((w for p, w in WHAT_PREFIX.items() if full_id.startswith(p)), "")


def fmt_ns(ns):
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= scale:
            return f"{ns / scale:.3g} {unit}"
    return f"{ns:.3g} ns"

rows = []
for bench in sorted(pathlib.Path("target/criterion").glob("**/new/benchmark.json")):
    # Only this run's measurements (older ones in target/ may be of other code).
    if bench.stat().st_mtime < started:
        continue
    meta = json.loads(bench.read_text())
    est = json.loads((bench.parent / "estimates.json").read_text())
    med = est["median"]
    ci = med["confidence_interval"]
    full_id = meta["full_id"]
    rows.append(
        f"| `{full_id}` | {describe(full_id)} | {fmt_ns(med['point_estimate'])} "
        f"| {fmt_ns(ci['lower_bound'])} – {fmt_ns(ci['upper_bound'])} |"
    )
table = [
    "| bench | what it measures | median | 95 % interval |",
    "|---|---|---|---|",
    *rows,
]
if counts:
    table += ["", "| instructions (valgrind --tool=callgrind) | per repetition |", "|---|---|"]
    table += [f"| {COUNTS[w]} | {n:,} |".replace(f"{n:,}", f"{n:,}".replace(",", " "))
              for w, n in counts.items()]
if "lqr" in counts and "open" in counts:
    table += ["", f"Closed-loop step / the same step with the controller off: "
              f"{counts['lqr'] / counts['open']:.2f}x in instructions."]

readme = pathlib.Path("docs/performance.md")
text = readme.read_text()
start, end = "<!-- perf-table:start -->", "<!-- perf-table:end -->"
if start not in text or end not in text:
    sys.exit("docs/performance.md has no perf-table markers")
head, rest = text.split(start, 1)
_, tail = rest.split(end, 1)
readme.write_text(head + start + "\n" + "\n".join(table) + "\n" + end + tail)
print(f"docs/performance.md: {len(rows)} benches, {len(counts)} instruction counts", file=sys.stderr)
EOF
