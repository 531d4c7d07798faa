#!/usr/bin/env bash
# Campaign benchmarks for the README's performance section, every ratio
# measured in this one run on this machine:
#   tests/bench/bench_campaigns.sh [BUILD_DIR] [SAMPLES]
# The linear campaign is cases/liftoff.toml without its per-sample flight
# ([montecarlo.simulation] and what follows it cut off, in a copy); the
# nonlinear one is the shipped case as it is.
# 1. Linear Monte Carlo (SAMPLES, default 100, no plots): --jobs 1 against
#    --jobs 2, and lvlin-mpi on 2 ranks against --jobs 2;
# 2. the full 1000-sample linear campaign with --jobs 2 (target: under 3
#    minutes), and lvlin-mpi on 2 ranks against it;
# 3. the 1000-sample nonlinear campaign with --jobs 2 (target: under 10
#    minutes): each sample flies 0-35 s through the gust, peaks over 15-35 s
#    (the shipped case with linear = false: the flights alone); and the
#    shipped campaign as it is (flight and linear verdicts), on SAMPLES;
# 4. the shipped sweep (19 times): one nominal flight plus the points,
#    against that flight plus one single-point run per time, on one thread.
set -euo pipefail
build=$(realpath "${1:-build}"); samples=${2:-100}
cd "$(dirname "$0")/../.."
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
now() { date +%s.%N; }
timed() { local t0; t0=$(now); "$@" >/dev/null; echo "$(now) - $t0" | bc -l; }
lv="$build/lvlin"
mkdir "$work/linear"
cp cases/liftoff_* cases/vega_slices.csv "$work/linear/"
sed '/^\[montecarlo.simulation\]/,$d' cases/liftoff.toml >"$work/linear/liftoff.toml"
linear="$work/linear/liftoff.toml"
t1=$(timed "$lv" montecarlo "$linear" --out "$work/j1" --samples "$samples" --jobs 1 --no-plots)
t2=$(timed "$lv" montecarlo "$linear" --out "$work/j2" --samples "$samples" --jobs 2 --no-plots)
cmp -s "$work/j1/samples.csv" "$work/j2/samples.csv" && same=yes || same=NO
printf 'montecarlo %s samples: --jobs 1 %.1f s, --jobs 2 %.1f s: speed-up %.2f (tables identical: %s)\n' \
  "$samples" "$t1" "$t2" "$(echo "$t1 / $t2" | bc -l)" "$same"
if [ -x "$build/lvlin-mpi" ]; then
  tm=$(timed mpirun --allow-run-as-root --oversubscribe -n 2 "$build/lvlin-mpi" montecarlo "$linear" \
       --out "$work/mpi" --samples "$samples" --no-plots)
  cmp -s "$work/j2/samples.csv" "$work/mpi/samples.csv" && same=yes || same=NO
  printf 'lvlin-mpi on 2 ranks: %.1f s, %.3f of --jobs 2 (tables identical: %s)\n' "$tm" "$(echo "$tm / $t2" | bc -l)" "$same"
fi
tf=$(timed "$lv" montecarlo "$linear" --out "$work/full" --jobs 2 --no-plots)
printf 'linear montecarlo 1000 samples, --jobs 2: %.1f s (%.3f s per sample)\n' "$tf" "$(echo "$tf / 1000" | bc -l)"
if [ -x "$build/lvlin-mpi" ]; then
  tm=$(timed mpirun --allow-run-as-root --oversubscribe -n 2 "$build/lvlin-mpi" montecarlo "$linear" \
       --out "$work/mpi_full" --no-plots)
  cmp -s "$work/full/samples.csv" "$work/mpi_full/samples.csv" && same=yes || same=NO
  printf 'lvlin-mpi on 2 ranks, 1000 samples: %.1f s, %.3f of --jobs 2 (tables identical: %s)\n' "$tm" \
    "$(echo "$tm / $tf" | bc -l)" "$same"
fi
mkdir "$work/nonlinear"
cp cases/liftoff_* cases/vega_slices.csv "$work/nonlinear/"
sed 's/^\[montecarlo\]$/[montecarlo]\nlinear = false/' cases/liftoff.toml >"$work/nonlinear/liftoff.toml"
tn=$(timed "$lv" montecarlo "$work/nonlinear/liftoff.toml" --out "$work/flights" --jobs 2 --no-plots)
printf 'nonlinear montecarlo 1000 samples (flights 0-35 s alone), --jobs 2: %.1f s (%.3f s per sample)\n' "$tn" \
  "$(echo "$tn / 1000" | bc -l)"
tb=$(timed "$lv" montecarlo cases/liftoff.toml --out "$work/both" --samples "$samples" --jobs 2 --no-plots)
printf 'shipped montecarlo (flight and linear verdicts), %s samples, --jobs 2: %.1f s (%.3f s per sample)\n' \
  "$samples" "$tb" "$(echo "$tb / $samples" | bc -l)"
dp=$(timed "$lv" simulate cases/liftoff.toml --t1 110 --method dopri --out "$work/sim_dp" --no-plots)
rk=$(timed "$lv" simulate cases/liftoff.toml --t1 110 --out "$work/sim_rk" --no-plots)
printf 'simulate 0-110 s: dopri %.2f s (%.1fx real time), rk4 1 ms %.2f s (%.1fx)\n' "$dp" "$(echo "110 / $dp" | bc -l)" \
  "$rk" "$(echo "110 / $rk" | bc -l)"
out=$("$lv" sweep cases/liftoff.toml --out "$work/sweep" --jobs 1 --no-plots)
flight=$(sed -E 's/.*nominal flight ([0-9.]+) s.*/\1/' <<<"$out"); points=$(sed -E 's/.*points ([0-9.]+) s.*/\1/' <<<"$out")
count=$(sed -E 's/.*: ([0-9]+) flight times.*/\1/' <<<"$out")
run=$(timed "$lv" run cases/liftoff.toml --out "$work/run" --no-plots)
printf 'sweep of %s times, --jobs 1: nominal flight %.1f s + points %.1f s; one lvlin run %.2f s: sweep / (flight + %s runs) = %.2f\n' \
  "$count" "$flight" "$points" "$run" "$count" "$(echo "($flight + $points) / ($flight + $count * $run)" | bc -l)"
