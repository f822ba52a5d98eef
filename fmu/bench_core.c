/* Benchmark of the C core alone: internal steps (bur_move_to, one exact split each) per second, for the
 * paper's run (45-FJ from the generated preset table, 100 mm stroke, 50 samples per half-stroke).
 *   bench_core [SECONDS]   prints: steps steps_per_s translation_ratio
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "burrower.h"
#include "model_vars.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static double preset(int p, unsigned vr)
{
    for (int j = 0; j < N_DESIGN_FIELDS; j++)
        if (DESIGN_FIELD_VR[j] == vr) return PRESET_VALUES[p][j];
    return 0.0;
}

int main(int argc, char **argv)
{
    double seconds = argc > 1 ? atof(argv[1]) : 1.0;
    int p = 0;
    while (p < N_PRESETS && PRESET_NAMES[p][0] != '4') p++;       /* 45-FJ */
    BurDesign d = {preset(p, VR_theta_max_rad), preset(p, VR_theta_min_rad), preset(p, VR_l_m), preset(p, VR_h_m),
                   preset(p, VR_w_c_m), preset(p, VR_depth_m), preset(p, VR_zeta), preset(p, VR_opening_distance_m),
                   preset(p, VR_closing_distance_m), 0, {0, 0, 0}, {0, 0, 0, 0}};
    const double stroke = 0.1;
    const int n = 50;
    long steps = 0;
    double t0 = now(), rt = 0.0;
    Burrower b;
    while (now() - t0 < seconds) {
        bur_init(&b, &d, 0.0, 1, 0, 0.0, 0, 0.0);
        for (int k = 0; k < 8; k++) {
            for (int sign = 1; sign >= -1; sign -= 2) {
                bur_begin_half(&b, sign);
                for (int j = 1; j <= n; j++) {
                    bur_move_to(&b, sign > 0 ? stroke * j / n : stroke * (n - j) / n);
                    steps++;
                }
            }
        }
        bur_begin_half(&b, +1);
        BurOutputs o;
        bur_outputs(&b, &o);
        rt = o.translation_ratio;
    }
    double dt = now() - t0;
    printf("%ld %.6g %.15g\n", steps, steps / dt, rt);
    return 0;
}
