/* The co-simulation layer shared by the FMI 2.0 and FMI 3.0 wrappers: state machine, argument checks,
 * logging, variables by value reference, the drive (time -> extension, turning points) and the FMU state.
 * No FMI types here: fmi2.c and fmi3.c translate.
 */
#ifndef COSIM_H
#define COSIM_H

#include <stddef.h>

#include "burrower.h"
#include "model_vars.h"

typedef enum { CS_OK = 0, CS_WARNING = 1, CS_ERROR = 3 } CsStatus;
typedef enum { MODE_INSTANTIATED, MODE_INIT, MODE_STEP, MODE_TERMINATED, MODE_ERROR } CsMode;
/* FMU state: a restored state brings back the mode it was taken in (terminated comes back as step mode) */

/* logger: status is a CsStatus; the message is one sentence */
typedef void (*CsLogger)(void *env, const char *instance, CsStatus status, const char *category, const char *msg);

/* Everything a restored FMU state must bring back: plain data, copied with memcpy. */
typedef struct {
    double v[N_VARS + 1];                 /* every variable's value, by value reference */
    unsigned char user_set[N_VARS + 1];   /* set explicitly by the importer (wins over the preset) */
    Burrower bur;
    double t0, t;                         /* start time and current time, s */
    int stop_defined;                     /* a stop time was given at set-up ... */
    double stop;                          /* ... this one, s: no step may end past it */
    long half;                            /* internal drive: index of the running half-stroke */
    double cyc_t_start, last_cycle_s;     /* external drive: start time / duration of the cycles */
    long cycles_seen;
    int had_cyc;
    int mode;                             /* the CsMode when the state was taken (restored with it) */
} CsData;

typedef struct {
    char *name;
    CsLogger logger;
    void *env;
    unsigned log_mask;                    /* bit LOG_x: category LOG_x is reported (errors always are) */
    CsMode mode;
    CsData d;
} Cosim;

BUR_API Cosim *cs_new(const char *name, CsLogger logger, void *env, int logging_on);
/* fmi2SetDebugLogging / fmi3SetDebugLogging: n = 0 means every category; an unknown name is an error */
BUR_API CsStatus cs_set_debug_logging(Cosim *c, const char *fn, int logging_on, size_t n, const char *const names[]);
BUR_API void cs_free(Cosim *c);
BUR_API void cs_log(Cosim *c, CsStatus status, const char *fmt, ...);
BUR_API CsStatus cs_reset(Cosim *c);
/* the experiment: start time, and the stop time if stop_defined (doStep refuses to pass it) */
BUR_API CsStatus cs_setup_experiment(Cosim *c, const char *fn, double start_time, int stop_defined, double stop_time);
BUR_API CsStatus cs_enter_init(Cosim *c, const char *fn);
BUR_API CsStatus cs_exit_init(Cosim *c, const char *fn);
BUR_API CsStatus cs_terminate(Cosim *c, const char *fn);
BUR_API CsStatus cs_do_step(Cosim *c, const char *fn, double t, double h);
/* values travel as double; type is the FMI type the caller uses (VT_INT also accepts VT_ENUM when
 * enum_as_int) */
BUR_API CsStatus cs_get(Cosim *c, const char *fn, unsigned vr, VarType type, int enum_as_int, double *value);
BUR_API CsStatus cs_set(Cosim *c, const char *fn, unsigned vr, VarType type, int enum_as_int, double value);
/* returns CS_ERROR (logged) unless the call is allowed in the current mode; mask: 1 << CsMode */
BUR_API CsStatus cs_allowed(Cosim *c, const char *fn, unsigned mask);
#define IN(m) (1u << (m))
#define ANY_MODE (IN(MODE_INSTANTIATED) | IN(MODE_INIT) | IN(MODE_STEP) | IN(MODE_TERMINATED) | IN(MODE_ERROR))

/* FMU state */
BUR_API CsData *cs_state_new(const Cosim *c);
BUR_API void cs_state_store(const Cosim *c, CsData *s);
BUR_API void cs_state_restore(Cosim *c, const CsData *s);
BUR_API size_t cs_serialized_size(void);
BUR_API void cs_serialize(const CsData *s, unsigned char *buf);
BUR_API CsStatus cs_deserialize(Cosim *c, const char *fn, const unsigned char *buf, size_t size, CsData *s);

#endif
