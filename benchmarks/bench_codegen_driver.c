/* Times the generated C of one robot (nedyn codegen): seconds per call of NAME_inverse_dynamics and
   NAME_joint_loads, the median of 7 runs of CALLS calls each, over 64 pseudo-random states in turn (so
   nothing is hoisted out of the loop).  Built and run by benchmarks/bench_codegen.py:

       cc -std=c99 -O2 -DPREFIX=ur5 -DHEADER='"ur5.h"' bench_codegen_driver.c ur5.c -lm
       ./a.out CALLS      -> "inverse_dynamics SECONDS\njoint_loads SECONDS\n"                        */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include HEADER

#define CAT2(a, b) a##b
#define CAT(a, b) CAT2(a, b)
#define FUNCTION(name) CAT(PREFIX, name)
#define DOF CAT(PREFIX, _DOF)
#define STATES 64
#define RUNS 7

static double q[STATES][DOF], qd[STATES][DOF], qdd[STATES][DOF];
static double tau[DOF], force[3 * DOF], moment[3 * DOF];
static volatile double sink;

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int by_value(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median_time(int loads, long calls) {
    double runs[RUNS];
    for (int r = 0; r < RUNS; ++r) {
        double start = now();
        for (long i = 0; i < calls; ++i) {
            int s = (int)(i % STATES);
            if (loads)
                FUNCTION(_joint_loads)(q[s], qd[s], qdd[s], tau, force, moment);
            else
                FUNCTION(_inverse_dynamics)(q[s], qd[s], qdd[s], tau);
            sink += tau[0];
        }
        runs[r] = (now() - start) / (double)calls;
    }
    qsort(runs, RUNS, sizeof runs[0], by_value);
    return runs[RUNS / 2];
}

int main(int argc, char **argv) {
    long calls = argc > 1 ? atol(argv[1]) : 200000;
    unsigned long seed = 12345;
    for (int s = 0; s < STATES; ++s)
        for (int i = 0; i < DOF; ++i) {
            seed = seed * 6364136223846793005UL + 1442695040888963407UL;
            q[s][i] = (double)(seed >> 11) / 9007199254740992.0 * 6.0 - 3.0;
            qd[s][i] = 0.5 * q[s][i] + 0.1;
            qdd[s][i] = 2.0 * q[s][i] - 0.3;
        }
    printf("inverse_dynamics %.6e\n", median_time(0, calls));
    printf("joint_loads %.6e\n", median_time(1, calls));
    return 0;
}
