#!/usr/bin/env bash
# The GPU checks that need a real GPU, as one script.
#
#   tools/device-check.sh prepare   on the development machine: builds the release binary and
#                                   fetches the Vulkan loader packages into .device/ (ignored),
#                                   for a GPU machine that has no Rust toolchain and no network
#   tools/device-check.sh [check]   on the GPU machine: builds there if cargo is present (else
#                                   uses .device/bin), then
#     1. CPU/GPU byte identity of every kernel at GPU scale, through the binary users run:
#        energy_sink (dualspin, 1e7 samples), cubic (dualspin-linear, 1e6), penetration (1e7),
#        coning (dualspin-sim, 1e4 trajectories, Lawson's integrator and RK4): samples.csv of
#        both backends, by SHA-256;
#     2. the run store on the GPU: 2 shards of the default study (the second killed after its
#        first checkpoint and resumed), merged, against one GPU run: summary.json (but for its
#        time fields) and samples.csv identical;
#     3. the device reduction: summary.json of the default and penetration studies at 1e8
#        samples with samples.csv off, identical on CPU and GPU (but for the backend fields),
#        with the GPU's transfer line;
#     4. the bench table with the GPU rows (each integrator's trajectory row as a fraction of
#        the GPU's f32 peak, and on the host CPU its AVX-512 and AVX2 rows) and the run store's
#        cost on the GPU; then the closed-form GPU rows alone at 1e9 samples (the pipeline
#        over its kernel, the bytes read back per sample).
#
# A rehearsal on a software GPU: SAMPLES=1e5 LINEAR=1e4 TRAJ=64 BENCH_SAMPLES=1e5 REDUCE=2e6
# HUGE=2e6 BENCH_FLAGS=--software-gpu tools/device-check.sh
# Everything it prints is also written to $OUT/device-check.log when OUT is set.
set -euo pipefail
cd "$(dirname "$0")/.."

SAMPLES=${SAMPLES:-1e7}
REDUCE=${REDUCE:-1e8}
HUGE=${HUGE:-1e9}
LINEAR=${LINEAR:-1e6}
TRAJ=${TRAJ:-1e4}
BENCH_SAMPLES=${BENCH_SAMPLES:-1e7}

if [ "${1:-check}" = prepare ]; then
    cargo build --release
    mkdir -p .device/bin .device/gl
    cp target/release/dispersion .device/bin/
    strip .device/bin/dispersion 2>/dev/null || true
    if ! ls .device/gl/*.deb >/dev/null 2>&1; then
        apt_lists=/tmp/device-apt-lists
        mkdir -p "$apt_lists/partial"
        o="-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=$apt_lists"
        # shellcheck disable=SC2086
        apt-get $o update -qq
        # shellcheck disable=SC2086
        (cd .device/gl && apt-get $o download libvulkan1)
    fi
    du -sh .device
    exit 0
fi

log=${OUT:-/tmp}/device-check.log
exec > >(tee "$log") 2>&1
start=$(date +%s)

for f in .device/gl/*.deb; do
    [ -e "$f" ] && dpkg -x "$f" /
done
ldconfig
nvidia_icd=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
[ -e "$nvidia_icd" ] && export VK_DRIVER_FILES="$nvidia_icd"
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
nvidia-smi --query-gpu=name,clocks.max.sm,memory.total --format=csv 2>/dev/null || true

if command -v cargo >/dev/null; then
    cargo build --release
    B=target/release/dispersion
else
    B=.device/bin/dispersion
fi
[ -x "$B" ] || { echo "no binary: run 'tools/device-check.sh prepare' first"; exit 1; }

# The data-sheet f32 peak (TFLOP/s, an FMA counted as two) of the GPUs we are lent.
gpu_name=$(nvidia-smi --query-gpu=name --format=csv,noheader 2>/dev/null | head -1 || true)
case "$gpu_name" in
    *H100*PCIe*) peak=51.2 ;;
    *H100* | *H200*) peak=66.9 ;;
    *) peak= ;;
esac

work=$(mktemp -d)
fail=0
# identity NAME STUDY ARGS...: run on both backends, compare samples.csv by hash.
identity() {
    local name=$1 study=$2
    shift 2
    local sums=()
    for backend in cpu gpu; do
        local t0
        t0=$(date +%s%N)
        "$B" run "$study" --backend "$backend" --samples-csv true --out "$work/$name-$backend" \
            "$@" >"$work/$name-$backend.txt" 2>&1 || {
            echo "$name: the $backend run failed"
            tail -5 "$work/$name-$backend.txt"
            fail=1
            return
        }
        sums+=("$(sha256sum <"$work/$name-$backend/samples.csv" | cut -c1-16)")
        printf '%-12s %-4s %8d ms  %s rows\n' "$name" "$backend" \
            $((($(date +%s%N) - t0) / 1000000)) \
            "$(($(wc -l <"$work/$name-$backend/samples.csv") - 1))"
    done
    if [ "${sums[0]}" = "${sums[1]}" ]; then
        echo "$name: samples.csv identical on CPU and GPU (sha256 ${sums[0]}...)"
    else
        echo "$name: samples.csv DIFFERS: cpu ${sums[0]} gpu ${sums[1]}"
        fail=1
    fi
    rm -rf "$work/$name-cpu" "$work/$name-gpu"
}

"$B" default-study >"$work/default.toml"
identity energy_sink "$work/default.toml" --samples "$SAMPLES"
identity cubic studies/dualspin_linear.toml --samples "$LINEAR"
identity penetration studies/penetration_steel_2024.toml --samples "$SAMPLES"
identity coning studies/dualspin_sim.toml --samples "$TRAJ"
sed 's/^integrator = "lawson"/integrator = "rk4"/' studies/dualspin_sim.toml >"$work/sim_rk4.toml"
identity coning-rk4 "$work/sim_rk4.toml" --samples "$TRAJ"

# The run store on the GPU: shards, a kill and resume, a merge, against one run.
"$B" run "$work/default.toml" --backend gpu --samples "$SAMPLES" --samples-csv true \
    --out "$work/whole" >/dev/null 2>&1 || { echo "store: the whole run failed"; fail=1; }
"$B" run "$work/default.toml" --backend gpu --adapter 0 --samples "$SAMPLES" --samples-csv true \
    --shard 0/2 --out "$work/s0" >/dev/null 2>&1 || { echo "store: shard 0 failed"; fail=1; }
"$B" run "$work/default.toml" --backend gpu --samples "$SAMPLES" --samples-csv true \
    --shard 1/2 --checkpoint-every 0 --out "$work/s1" >/dev/null 2>&1 &
killed=$!
while [ ! -e "$work/s1/state.bin" ] && kill -0 $killed 2>/dev/null; do sleep 0.05; done
kill -9 $killed 2>/dev/null || true
wait $killed 2>/dev/null || true
"$B" resume "$work/s1" >/dev/null 2>&1 || { echo "store: resume failed"; fail=1; }
"$B" merge "$work/s1" "$work/s0" --out "$work/merged" >/dev/null 2>&1 || { echo "store: merge failed"; fail=1; }
strip_time() { grep -v -e '"started_utc"' -e '"wall_time_s"' "$1" | sed '/"command_line"/,/\]/d'; }
if cmp -s "$work/merged/samples.csv" "$work/whole/samples.csv" \
    && [ "$(strip_time "$work/merged/summary.json")" = "$(strip_time "$work/whole/summary.json")" ]; then
    echo "store: 2 GPU shards (one killed and resumed) merge to the bytes of one GPU run"
else
    echo "store: the merged run DIFFERS from the whole run"
    fail=1
fi
rm -rf "$work/whole" "$work/s0" "$work/s1" "$work/merged"

# The device reduction: samples.csv off, summaries identical but for the backend fields.
reduced() {
    local name=$1 study=$2
    for backend in cpu gpu; do
        "$B" run "$study" --backend "$backend" --samples "$REDUCE" --samples-csv false \
            --no-report --out "$work/r-$name-$backend" 2>"$work/r-$name-$backend.txt" >/dev/null || {
            echo "$name: the $backend run at $REDUCE failed"
            tail -5 "$work/r-$name-$backend.txt"
            fail=1
            return
        }
    done
    grep '^gpu: ' "$work/r-$name-gpu.txt" || true
    local fields='"started_utc"|"wall_time_s"|"backend"|"name"|"device_type"|"driver"'
    if [ "$(strip_time "$work/r-$name-cpu/summary.json" | grep -Ev "$fields")" \
        = "$(strip_time "$work/r-$name-gpu/summary.json" | grep -Ev "$fields")" ]; then
        echo "$name: summary.json at $REDUCE identical on CPU and GPU (reduced on the device)"
    else
        echo "$name: summary.json at $REDUCE DIFFERS between CPU and GPU"
        fail=1
    fi
    rm -rf "$work/r-$name-cpu" "$work/r-$name-gpu"
}
reduced energy_sink "$work/default.toml"
reduced penetration studies/penetration_steel_2024.toml

echo
# shellcheck disable=SC2086
"$B" bench --samples "$BENCH_SAMPLES" --trajectories "$TRAJ" --repeat 1 ${BENCH_FLAGS:-} \
    ${peak:+--gpu-peak-tflops "$peak"}
echo
# shellcheck disable=SC2086
"$B" bench --gpu-only --samples "$HUGE" --study dualspin --study penetration --repeat 1 \
    --trajectories 0 ${BENCH_FLAGS:-}

echo
echo "device check: $(($(date +%s) - start)) s, $([ $fail = 0 ] && echo PASSED || echo FAILED)"
exit $fail
