/* The baselines of the ensemble benchmark: RK4 over 10^6 independent Case I
 * trajectories (structure of arrays), the same workload as the core's
 * bench_figures (20 steps of 0.01 from the same starts). Two loops:
 *   - streamed: every step sweeps all 10^6 particles through memory
 *     (memory-bound; c_particle_steps_per_s);
 *   - blocked: blocks of BLOCK = 256 particles (6 KiB) stay in L1 for all
 *     steps, as the core's kernel keeps its 16-lane chunks in registers
 *     (c_blocked_<W>_particle_steps_per_s, W the vector width the build
 *     prefers: scripts/bench_compare.sh builds it with
 *     -mprefer-vector-width=256 and =512, -DWIDTH=256 / 512);
 *   - the blocked 512-bit loop with -DCROSS: the field in the core kernel's
 *     form, two cross products (c_blocked_cross_512_particle_steps_per_s), so
 *     the comparison of loops is also made with the same arithmetic.
 * Built with gcc -O3 -march=native by scripts/bench_compare.sh. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define N 1000000
#define STEPS 20
#define BLOCK 256
#ifndef WIDTH
#define WIDTH 0
#endif

static double i1 = 1.0 / 4.0, i2 = 1.0 / 1.5, i3 = 1.0;

#ifndef CROSS
/* Case I's field as the paper writes it: x × ω + ω(ω·x) − |ω|²x. */
static inline void rhs(double x, double y, double z, double *fx, double *fy, double *fz) {
    double wx = x * i1, wy = y * i2, wz = z * i3;
    double wdotx = wx * x + wy * y + wz * z;
    double ww = wx * wx + wy * wy + wz * wz;
    *fx = y * wz - z * wy + wdotx * wx - ww * x;
    *fy = z * wx - x * wz + wdotx * wy - ww * y;
    *fz = x * wy - y * wx + wdotx * wz - ww * z;
}
#else
/* The same field as the core's kernel computes it (-DCROSS): c + c × ω with
 * c = x × ω, since ω(ω·x) − |ω|²x = ω × (ω × x) = c × ω. */
static inline void rhs(double x, double y, double z, double *fx, double *fy, double *fz) {
    double wx = x * i1, wy = y * i2, wz = z * i3;
    double cx = y * wz - z * wy, cy = z * wx - x * wz, cz = x * wy - y * wx;
    *fx = cx + (cy * wz - cz * wy);
    *fy = cy + (cz * wx - cx * wz);
    *fz = cz + (cx * wy - cy * wx);
}
#endif
#ifdef CROSS
#define NAME "c_blocked_cross_"
#else
#define NAME "c_blocked_"
#endif

/* One RK4 step of particles [lo, hi). */
static inline void rk4_range(double *restrict x, double *restrict y, double *restrict z, int lo, int hi, double dt) {
    for (int i = lo; i < hi; i++) {
        double k1x, k1y, k1z, k2x, k2y, k2z, k3x, k3y, k3z, k4x, k4y, k4z;
        double px = x[i], py = y[i], pz = z[i];
        rhs(px, py, pz, &k1x, &k1y, &k1z);
        rhs(px + 0.5 * dt * k1x, py + 0.5 * dt * k1y, pz + 0.5 * dt * k1z, &k2x, &k2y, &k2z);
        rhs(px + 0.5 * dt * k2x, py + 0.5 * dt * k2y, pz + 0.5 * dt * k2z, &k3x, &k3y, &k3z);
        rhs(px + dt * k3x, py + dt * k3y, pz + dt * k3z, &k4x, &k4y, &k4z);
        x[i] = px + dt / 6.0 * (k1x + 2.0 * (k2x + k3x) + k4x);
        y[i] = py + dt / 6.0 * (k1y + 2.0 * (k2y + k3y) + k4y);
        z[i] = pz + dt / 6.0 * (k1z + 2.0 * (k2z + k3z) + k4z);
    }
}

static void seed(double *x, double *y, double *z) {
    for (int i = 0; i < N; i++) {
        double s = (double)i / N;
        x[i] = -0.1 + 0.01 * s; y[i] = 0.2 - 0.02 * s; z[i] = 0.175 + 0.01 * s;
    }
}

static double seconds(struct timespec a, struct timespec b) {
    return (b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec);
}

/* The blocked loop: best of 5, particle-steps per second. */
static double blocked(double *x, double *y, double *z, double dt) {
    double best = 1e30;
    for (int rep = 0; rep < 5; rep++) {
        seed(x, y, z);
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        for (int lo = 0; lo < N; lo += BLOCK) {
            int hi = lo + BLOCK < N ? lo + BLOCK : N;
            for (int step = 0; step < STEPS; step++) rk4_range(x, y, z, lo, hi, dt);
        }
        clock_gettime(CLOCK_MONOTONIC, &b);
        double t = seconds(a, b);
        if (t < best) best = t;
    }
    return (double)N * STEPS / best;
}

int main(void) {
    double *x = malloc(N * sizeof(double)), *y = malloc(N * sizeof(double)), *z = malloc(N * sizeof(double));
    double dt = 0.01, best = 1e30;
    for (int rep = 0; rep < 5; rep++) {
        seed(x, y, z);
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        for (int step = 0; step < STEPS; step++) rk4_range(x, y, z, 0, N, dt);
        clock_gettime(CLOCK_MONOTONIC, &b);
        double t = seconds(a, b);
        if (t < best) best = t;
    }
    double streamed_check = x[N / 2] + y[N / 2] + z[N / 2];
    if (WIDTH == 0) {
        printf("c_particle_steps_per_s %.4e\n", (double)N * STEPS / best);
        printf("c_check %.15e\n", streamed_check);
    } else {
        double rate = blocked(x, y, z, dt);
        /* The same arithmetic in another order of loops: the same end state. */
        double check = x[N / 2] + y[N / 2] + z[N / 2];
        printf(NAME "%d_particle_steps_per_s %.4e\n", WIDTH, rate);
        printf(NAME "%d_check %.15e\n", WIDTH, check);
        if (check != streamed_check) {
            printf("blocked and streamed loops disagree\n");
            return 1;
        }
    }
    free(x); free(y); free(z);
    return 0;
}
