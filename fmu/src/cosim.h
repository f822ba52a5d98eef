/* The generic co-simulation layer shared by the FMI 2.0 and FMI 3.0 wrappers (cosim.c): state machine,
 * argument checks, logging, the experiment, variables by value reference, the FMU state.  The model's part
 * (model.c: the burrower glue, its drive and outputs) is reached through the model_* hooks below.
 * No FMI types here: fmi2.c and fmi3.c translate.
 */
#ifndef COSIM_H
#define COSIM_H

#include <stddef.h>

/* internal linkage for the one-translation-unit builds (see burrower.h) */
#ifndef BUR_API
#define BUR_API
#endif

#include "model.h"
#include "model_vars.h"

typedef enum { CS_OK = 0, CS_WARNING = 1, CS_ERROR = 3 } CsStatus;
typedef enum { MODE_INSTANTIATED, MODE_INIT, MODE_STEP, MODE_TERMINATED, MODE_ERROR } CsMode;
/* FMU state: a restored state brings back the mode it was taken in (terminated comes back as step mode) */

/* logger: status is a CsStatus; the message is one sentence */
typedef void (*CsLogger)(void *env, const char *instance, CsStatus status, const char *category, const char *msg);

/* Everything a restored FMU state must bring back: plain data, copied with memcpy. */
typedef struct {
    double v[N_VARS + 1];                 /* every variable's value, by value reference */
    unsigned char user_set[N_VARS + 1];   /* set explicitly by the importer */
    double t0, t;                         /* start time and current time, s */
    int stop_defined;                     /* a stop time was given at set-up ... */
    double stop;                          /* ... this one, s: no step may end past it */
    ModelState m;                         /* the model's own state (model.h) */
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

/* ---- hooks the model implements (model.c) ---- */
/* End of initialisation: set the model up from the parameters in c->d.v and write the outputs at t0.
 * CS_OK, CS_WARNING (logged) or CS_ERROR (logged; the caller stays in initialisation mode). */
BUR_API CsStatus model_exit_init(Cosim *c, const char *fn);
/* One communication step from t by h > 0 (already checked): advance and write the outputs at t + h. */
BUR_API CsStatus model_do_step(Cosim *c, const char *fn, double t, double h);
/* NULL if the model accepts value for vr (already within the declared bounds), else the sentence
 * "<name> must ..." saying what is allowed */
BUR_API const char *model_refuse_value(unsigned vr, double value);
/* NULL if the current parameters use input vr, else why not (one clause) */
BUR_API const char *model_input_ignored(const CsData *d, unsigned vr);

#endif
