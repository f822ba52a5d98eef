/* ForceSignal: the second, small component of the coupling example (no state of its own). */
#ifndef MODEL_H
#define MODEL_H

typedef struct {
    int unused;
} ModelState;

#endif
