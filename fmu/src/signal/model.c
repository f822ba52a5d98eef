/* ForceSignal, the second component of the burrower's coupling example: a force that varies in time,
 * force_N = offset_N + amplitude_N sin(2 pi (t - t0) / period_s), the value at each communication point.
 * Behind the same generic co-simulation layer (cosim.c) as the burrower. */
#include "cosim.h"

#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static double force_at(const CsData *d, double t)
{
    return d->v[VR_offset_N] + d->v[VR_amplitude_N] * sin(2.0 * M_PI * (t - d->t0) / d->v[VR_period_s]);
}

BUR_API CsStatus model_exit_init(Cosim *c, const char *fn)
{
    (void)fn;
    c->d.v[VR_force_N] = force_at(&c->d, c->d.t0);
    return CS_OK;
}

BUR_API CsStatus model_do_step(Cosim *c, const char *fn, double t, double h)
{
    (void)fn;
    c->d.v[VR_force_N] = force_at(&c->d, t + h);
    return CS_OK;
}

BUR_API const char *model_refuse_value(unsigned vr, double value)
{
    (void)vr; (void)value;
    return NULL;
}

BUR_API const char *model_input_ignored(const CsData *d, unsigned vr)
{
    (void)d; (void)vr;
    return NULL;
}
