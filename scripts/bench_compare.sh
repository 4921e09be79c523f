#!/usr/bin/env bash
# Measures the core's speed side by side with the baselines named in the
# project's issue, in one run on this machine:
#   - a plain C RK4 ensemble loop (gcc -O3 -march=native, one core), streamed
#     through memory and blocked (256 particles kept in L1 for all steps,
#     built preferring 256-bit and 512-bit vectors),
#   - the cloud's WGSL compute path on whatever adapter wgpu finds (on a
#     machine without a GPU, Mesa's lavapipe: a CPU, not a GPU figure),
#   - the 512x1024 fate grid on that GPU path against the CPU path (the same
#     starts, and the share of fates they agree on),
#   - SciPy's DOP853 on the paper's Case I trajectory (rtol 1e-10),
#   - the RK4 ensemble of systems typed as formulas (blocks of the formula
#     tape) against the built-in rigid body and hand-written twins
#     (examples/bench_formulas.rs: (a)-(d), the goal 0.5x each),
#   - a typed fate map and a fate map on R^n, one start at a time against
#     lock step over blocks (examples/bench_fates.rs).
# Prints every figure and the ratios. Installs SciPy into target/bench-venv.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p target/bench
echo "==> casimir-core (release)"
cargo run -q --release -p casimir-core --example bench_figures | tee target/bench/rust.txt
echo "==> formulas over blocks (release): the RK4 ensemble, typed against built-in and hand-written"
cargo run -q --release -p casimir-core --example bench_formulas | tee target/bench/formulas.txt
echo "==> fate maps, typed and on R^n (release): every start alone against starts in lock step over blocks"
cargo run -q --release -p casimir-core --example bench_fates | tee target/bench/fates.txt
echo "==> C baseline (gcc -O3 -march=native)"
gcc -O3 -march=native -o target/bench/rk4_ensemble benches/compare/rk4_ensemble.c
target/bench/rk4_ensemble | tee target/bench/c.txt
for w in 256 512; do
  gcc -O3 -march=native -mprefer-vector-width=$w -DWIDTH=$w -o target/bench/rk4_blocked_$w benches/compare/rk4_ensemble.c
  target/bench/rk4_blocked_$w | tee target/bench/c_blocked_$w.txt
done
gcc -O3 -march=native -mprefer-vector-width=512 -DWIDTH=512 -DCROSS -o target/bench/rk4_blocked_cross_512 benches/compare/rk4_ensemble.c
target/bench/rk4_blocked_cross_512 | tee target/bench/c_blocked_cross_512.txt
echo "==> the cloud's GPU path (casimir fate --device gpu, 20 000 starts to t = 100)"
cargo build -q --release --bin casimir
if line=$(target/release/casimir fate --n 20000 --t-max 100 --device gpu 2>&1 >/dev/null | grep 'particle-steps/s'); then
  echo "$line"
  echo "$line" | sed -E 's/.*\(([0-9.e+]+) particle-steps\/s[,)].*/cloud_gpu_particle_steps_per_s \1/' | tee target/bench/gpu.txt
else
  echo "no adapter that computes: cloud_gpu_particle_steps_per_s not measured" | tee target/bench/gpu.txt
fi
echo "==> the fate map on a 512x1024 grid: the GPU path against the CPU path, the same starts"
seconds() { sed -nE 's/.*; ([0-9.]+) s on .*/\1/p'; }
cpu_s=$(target/release/casimir fate --grid 512x1024 --device cpu 2>&1 >target/bench/grid_cpu.csv | seconds)
echo "fate_grid_512x1024_cpu_seconds $cpu_s" | tee target/bench/grid.txt
if gpu_line=$(target/release/casimir fate --grid 512x1024 --device gpu 2>&1 >target/bench/grid_gpu.csv); then
  gpu_s=$(echo "$gpu_line" | seconds)
  echo "fate_grid_512x1024_gpu_seconds $gpu_s" | tee -a target/bench/grid.txt
  same=$(paste -d, target/bench/grid_cpu.csv target/bench/grid_gpu.csv | awk -F, 'NR > 1 { n++; if ($6 == $13) s++ } END { printf "%.4f", s / n }')
  echo "fate_grid_512x1024_gpu_cpu_same_fate $same" | tee -a target/bench/grid.txt
  awk -v c="$cpu_s" -v g="$gpu_s" 'BEGIN { printf "fate grid 512x1024: GPU path %.2fx the CPU path'"'"'s time\n", g / c }'
else
  echo "no adapter that computes: fate_grid_512x1024_gpu_seconds not measured" | tee -a target/bench/grid.txt
fi
echo "==> compiled peer: ode_solvers' DOP853 beside casimir's (release)"
cargo run -q --release --manifest-path benches/peer/Cargo.toml --target-dir target/peer | tee target/bench/peer.txt
echo "==> SciPy DOP853 baseline"
if [ ! -x target/bench-venv/bin/python ]; then
  python3 -m venv target/bench-venv
  target/bench-venv/bin/pip install -q numpy scipy
fi
target/bench-venv/bin/python benches/compare/dop853.py | tee target/bench/scipy.txt
val() { awk -v k="$1" '$1 == k { print $2 }' target/bench/*.txt; }
threads=$(nproc)
echo "==> ratios (this run)"
awk -v r1="$(val ensemble_particle_steps_per_s_1_threads)" -v rn="$(val "ensemble_particle_steps_per_s_${threads}_threads")" \
    -v c="$(val c_particle_steps_per_s)" -v n="$threads" \
    -v b256="$(val c_blocked_256_particle_steps_per_s)" -v b512="$(val c_blocked_512_particle_steps_per_s)" \
    -v x512="$(val c_blocked_cross_512_particle_steps_per_s)" \
    -v re="$(val dp54_rhs_evals)" -v se="$(val scipy_dop853_rhs_evals)" \
    -v rt="$(val dp54_wall_ms)" -v st="$(val scipy_dop853_wall_ms)" \
    -v fs="$(val formula_rhs_slowdown)" -v fi="$(val formula_interpreted_rhs_slowdown)" \
    -v fb="$(val formula_ensemble_b_over_a)" -v fbs="$(val formula_ensemble_b_scalar_over_a)" \
    -v fc="$(val formula_ensemble_c_over_hand)" -v fcs="$(val formula_ensemble_c_scalar_over_hand)" \
    -v fd="$(val formula_ensemble_d_over_hand)" -v fds="$(val formula_ensemble_d_scalar_over_hand)" 'BEGIN {
  printf "RK4 ensemble, 1 thread:  %.2fx the C loop\n", r1 / c
  printf "RK4 ensemble, 1 thread:  %.2fx the blocked C loop (256-bit), %.2fx (512-bit)\n", r1 / b256, r1 / b512
  printf "RK4 ensemble, 1 thread:  %.2fx the blocked 512-bit C loop with the same cross-product field\n", r1 / x512
  printf "RK4 ensemble, %d threads: %.2fx the C loop\n", n, rn / c
  printf "rigid body as formulas: %.2fx the built-in field time (quadratic path; the issue asks for at most 2x), %.2fx (stack machine, with abs)\n", fs, fi
  printf "formula ensemble (b) rigid body typed: %.2fx the built-in kernel (goal 0.5x; %.2fx point by point)\n", fb, fbs
  printf "formula ensemble (c) sin/exp/abs typed: %.2fx its hand-written twin (goal 0.5x; %.2fx point by point)\n", fc, fcs
  printf "formula ensemble (d) heavy top typed: %.2fx its hand-written twin (goal 0.5x; %.3fx point by point)\n", fd, fds
  printf "single trajectory: %d RHS evaluations vs DOP853 %d (%.2fx), %.3f ms vs %.3f ms (%.0fx faster)\n", re, se, re / se, rt, st, st / rt
}'
awk -v ce="$(val casimir_dop853_rhs_evals)" -v pe="$(val ode_solvers_dop853_rhs_evals)" -v se="$(val scipy_dop853_rhs_evals)" \
    -v ct="$(val casimir_dop853_wall_ms)" -v pt="$(val ode_solvers_dop853_wall_ms)" 'BEGIN {
  printf "DOP853: casimir %d RHS evaluations, ode_solvers %d (%.3fx), SciPy %d (%.3fx)\n", ce, pe, ce / pe, se, ce / se
  printf "DOP853 wall time: casimir %.4f ms, ode_solvers %.4f ms (casimir %.2fx the time)\n", ct, pt, ct / pt
}'
# The README's "end states agree" figure: max |x_casimir − x_scipy| at t = 200,
# computed here from the two printed end states, never copied by hand.
read -r -a a <<<"$(awk '$1 == "dp54_end" { print $2, $3, $4 }' target/bench/rust.txt)"
read -r -a b <<<"$(awk '$1 == "scipy_dop853_end" { print $2, $3, $4 }' target/bench/scipy.txt)"
awk -v a1="${a[0]}" -v a2="${a[1]}" -v a3="${a[2]}" -v b1="${b[0]}" -v b2="${b[1]}" -v b3="${b[2]}" 'function abs(v) { return v < 0 ? -v : v }
BEGIN {
  d = abs(a1 - b1); if (abs(a2 - b2) > d) d = abs(a2 - b2); if (abs(a3 - b3) > d) d = abs(a3 - b3)
  printf "end_state_max_difference %.2e\n", d
  if (d > 1e-9) { print "end states disagree"; exit 1 }
}'
