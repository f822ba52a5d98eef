/* The model's own part of the FMU state (model.c): plain data, copied with the rest of CsData. */
#ifndef MODEL_H
#define MODEL_H

#include "burrower.h"

typedef struct {
    Burrower bur;
    long half;                            /* internal drive: index of the running half-stroke */
    double cyc_t_start, last_cycle_s;     /* external drive: start time / duration of the cycles */
    long cycles_seen;
    int had_cyc;
    int warned_step;                      /* dynamic mode: the step-size warning was given */
} ModelState;

#endif
