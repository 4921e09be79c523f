/* The baseline of the ensemble benchmark: a plain C RK4 loop over 10^6
 * independent Case I trajectories (structure of arrays), built with
 * gcc -O3 -march=native by scripts/bench_compare.sh. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define N 1000000
#define STEPS 20

static double i1 = 1.0 / 4.0, i2 = 1.0 / 1.5, i3 = 1.0;

static inline void rhs(double x, double y, double z, double *fx, double *fy, double *fz) {
    double wx = x * i1, wy = y * i2, wz = z * i3;
    double wdotx = wx * x + wy * y + wz * z;
    double ww = wx * wx + wy * wy + wz * wz;
    *fx = y * wz - z * wy + wdotx * wx - ww * x;
    *fy = z * wx - x * wz + wdotx * wy - ww * y;
    *fz = x * wy - y * wx + wdotx * wz - ww * z;
}

int main(void) {
    double *x = malloc(N * sizeof(double)), *y = malloc(N * sizeof(double)), *z = malloc(N * sizeof(double));
    double dt = 0.01, best = 1e30;
    for (int rep = 0; rep < 5; rep++) {
        for (int i = 0; i < N; i++) {
            double s = (double)i / N;
            x[i] = -0.1 + 0.01 * s; y[i] = 0.2 - 0.02 * s; z[i] = 0.175 + 0.01 * s;
        }
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        for (int step = 0; step < STEPS; step++) {
            for (int i = 0; i < N; i++) {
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
        clock_gettime(CLOCK_MONOTONIC, &b);
        double t = (b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec);
        if (t < best) best = t;
    }
    printf("c_particle_steps_per_s %.4e\n", (double)N * STEPS / best);
    printf("c_check %.15e\n", x[N / 2] + y[N / 2] + z[N / 2]);
    return 0;
}
