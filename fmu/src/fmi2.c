/* FMI 2.0 Co-Simulation plumbing: translates FMI 2.0 calls to the shared layer (cosim.c). */
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "cosim.h"

typedef struct {
    Cosim *cs;
    fmi2CallbackFunctions cb;
} Fmi2Instance;

static void logger2(void *env, const char *instance, CsStatus status, const char *category, const char *msg)
{
    const fmi2CallbackFunctions *cb = env;
    fmi2Status s = status == CS_OK ? fmi2OK : status == CS_WARNING ? fmi2Warning : fmi2Error;
    /* the message is passed as the format (importers such as ctypes-based ones cannot read variadic
     * arguments), with any '%' escaped so that a printf-style importer prints it unchanged */
    char esc[2048];
    size_t j = 0;
    for (size_t i = 0; msg[i] && j + 2 < sizeof esc; i++) {
        if (msg[i] == '%') esc[j++] = '%';
        esc[j++] = msg[i];
    }
    esc[j] = '\0';
    if (cb && cb->logger) cb->logger(cb->componentEnvironment, instance, s, category, esc);
}

static fmi2Status st(CsStatus s) { return s == CS_OK ? fmi2OK : s == CS_WARNING ? fmi2Warning : fmi2Error; }

#define INST(c, fn)                                     \
    Fmi2Instance *inst = (Fmi2Instance *)(c);           \
    if (!inst) return fmi2Error;                        \
    Cosim *cs = inst->cs;                               \
    const char *FN = fn;                                \
    (void)cs; (void)FN

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    (void)fmuResourceLocation; (void)visible;
    const char *name = instanceName ? instanceName : "";
    if (fmuType != fmi2CoSimulation || !fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        if (functions && functions->logger)
            functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                              fmuType != fmi2CoSimulation
                                  ? "fmi2Instantiate: this FMU supports Co-Simulation only."
                                  : "fmi2Instantiate: the GUID does not match this FMU's model description.");
        return NULL;
    }
    Fmi2Instance *inst = calloc(1, sizeof *inst);
    if (!inst) return NULL;
    if (functions) inst->cb = *functions;
    inst->cs = cs_new(name, logger2, &inst->cb, loggingOn);
    if (!inst->cs) { free(inst); return NULL; }
    return inst;
}

void fmi2FreeInstance(fmi2Component c)
{
    Fmi2Instance *inst = c;
    if (!inst) return;
    cs_free(inst->cs);
    free(inst);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    INST(c, "fmi2SetDebugLogging");
    return st(cs_set_debug_logging(cs, FN, loggingOn, nCategories, (const char *const *)categories));
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    INST(c, "fmi2SetupExperiment");
    (void)toleranceDefined; (void)tolerance;   /* quasi-static and exact: no tolerance to honour */
    return st(cs_setup_experiment(cs, FN, startTime, stopTimeDefined, stopTime));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    INST(c, "fmi2EnterInitializationMode");
    return st(cs_enter_init(cs, FN));
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    INST(c, "fmi2ExitInitializationMode");
    return st(cs_exit_init(cs, FN));
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    INST(c, "fmi2Terminate");
    return st(cs_terminate(cs, FN));
}

fmi2Status fmi2Reset(fmi2Component c)
{
    INST(c, "fmi2Reset");
    return st(cs_reset(cs));
}

/* ---- getters and setters ---- */
#define GETTER(NAME, CTYPE, VT, CONV)                                                              \
    fmi2Status NAME(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, CTYPE value[])     \
    {                                                                                              \
        INST(c, #NAME);                                                                            \
        if (nvr > 0 && (!vr || !value)) { cs_log(cs, CS_ERROR, "%s: null argument.", FN); return fmi2Error; } \
        for (size_t i = 0; i < nvr; i++) {                                                         \
            double v;                                                                              \
            if (cs_get(cs, FN, vr[i], VT, 1, &v)) return fmi2Error;                                \
            value[i] = CONV;                                                                       \
        }                                                                                          \
        return fmi2OK;                                                                             \
    }
GETTER(fmi2GetReal, fmi2Real, VT_REAL, v)
GETTER(fmi2GetInteger, fmi2Integer, VT_INT, (fmi2Integer)v)
GETTER(fmi2GetBoolean, fmi2Boolean, VT_BOOL, v != 0.0 ? fmi2True : fmi2False)

#define SETTER(NAME, CTYPE, VT, CONV)                                                                  \
    fmi2Status NAME(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const CTYPE value[])   \
    {                                                                                                  \
        INST(c, #NAME);                                                                                \
        if (nvr > 0 && (!vr || !value)) { cs_log(cs, CS_ERROR, "%s: null argument.", FN); return fmi2Error; } \
        CsStatus worst = CS_OK;                                                                        \
        for (size_t i = 0; i < nvr; i++) {                                                             \
            CsStatus s = cs_set(cs, FN, vr[i], VT, 1, CONV);                                           \
            if (s == CS_ERROR) return fmi2Error;                                                       \
            if (s > worst) worst = s;                                                                  \
        }                                                                                              \
        return st(worst);                                                                              \
    }
SETTER(fmi2SetReal, fmi2Real, VT_REAL, value[i])
SETTER(fmi2SetInteger, fmi2Integer, VT_INT, (double)value[i])
SETTER(fmi2SetBoolean, fmi2Boolean, VT_BOOL, value[i] ? 1.0 : 0.0)

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    INST(c, "fmi2GetString");
    (void)vr; (void)value;
    if (nvr == 0) return fmi2OK;
    cs_log(cs, CS_ERROR, "%s: this FMU has no String variables.", FN);
    return fmi2Error;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    INST(c, "fmi2SetString");
    (void)vr; (void)value;
    if (nvr == 0) return fmi2OK;
    cs_log(cs, CS_ERROR, "%s: this FMU has no String variables.", FN);
    return fmi2Error;
}

/* ---- FMU state ---- */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    INST(c, "fmi2GetFMUstate");
    if (!FMUstate) { cs_log(cs, CS_ERROR, "%s: null argument.", FN); return fmi2Error; }
    if (*FMUstate) {
        cs_state_store(cs, (CsData *)*FMUstate);
    } else {
        *FMUstate = cs_state_new(cs);
        if (!*FMUstate) { cs_log(cs, CS_ERROR, "%s: out of memory.", FN); return fmi2Error; }
    }
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    INST(c, "fmi2SetFMUstate");
    if (!FMUstate) { cs_log(cs, CS_ERROR, "%s: the state is null.", FN); return fmi2Error; }
    if (cs_allowed(cs, FN, IN(MODE_INSTANTIATED) | IN(MODE_INIT) | IN(MODE_STEP) | IN(MODE_TERMINATED)))
        return fmi2Error;
    cs_state_restore(cs, FMUstate);
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    INST(c, "fmi2FreeFMUstate");
    if (FMUstate) { free(*FMUstate); *FMUstate = NULL; }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    INST(c, "fmi2SerializedFMUstateSize");
    (void)FMUstate;
    if (!size) { cs_log(cs, CS_ERROR, "%s: null argument.", FN); return fmi2Error; }
    *size = cs_serialized_size();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    INST(c, "fmi2SerializeFMUstate");
    if (!FMUstate || !serializedState || size < cs_serialized_size()) {
        cs_log(cs, CS_ERROR, "%s: needs a state and a buffer of %zu bytes.", FN, cs_serialized_size());
        return fmi2Error;
    }
    cs_serialize(FMUstate, (unsigned char *)serializedState);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    INST(c, "fmi2DeSerializeFMUstate");
    if (!FMUstate) { cs_log(cs, CS_ERROR, "%s: null argument.", FN); return fmi2Error; }
    CsData *s = *FMUstate ? (CsData *)*FMUstate : cs_state_new(cs);
    if (!s) { cs_log(cs, CS_ERROR, "%s: out of memory.", FN); return fmi2Error; }
    if (cs_deserialize(cs, FN, (const unsigned char *)serializedState, size, s)) {
        if (!*FMUstate) free(s);
        return fmi2Error;
    }
    *FMUstate = s;
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    INST(c, "fmi2GetDirectionalDerivative");
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    cs_log(cs, CS_ERROR, "%s is not supported (providesDirectionalDerivative is false).", FN);
    return fmi2Error;
}

/* ---- Co-Simulation ---- */
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    INST(c, "fmi2SetRealInputDerivatives");
    (void)vr; (void)nvr; (void)order; (void)value;
    cs_log(cs, CS_ERROR, "%s is not supported (canInterpolateInputs is false).", FN);
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    INST(c, "fmi2GetRealOutputDerivatives");
    (void)vr; (void)nvr; (void)order; (void)value;
    cs_log(cs, CS_ERROR, "%s is not supported (maxOutputDerivativeOrder is 0).", FN);
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    INST(c, "fmi2DoStep");
    (void)noSetFMUStatePriorToCurrentPoint;
    return st(cs_do_step(cs, FN, currentCommunicationPoint, communicationStepSize));
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    INST(c, "fmi2CancelStep");
    cs_log(cs, CS_ERROR, "%s: doStep never returns fmi2Pending, there is nothing to cancel.", FN);
    return fmi2Error;
}

/* doStep never returns fmi2Pending, so the asynchronous kinds (fmi2DoStepStatus, fmi2PendingStatus) have
 * nothing to report: an error (logged, status fmi2Error), as for every call the FMU cannot serve. */
static fmi2Status no_status(Cosim *cs, const char *fn, fmi2StatusKind s)
{
    cs_log(cs, CS_ERROR, "%s: status kind %d is not available (doStep is synchronous and never returns "
           "fmi2Pending; available: fmi2LastSuccessfulTime by fmi2GetRealStatus, fmi2Terminated by "
           "fmi2GetBooleanStatus).", fn, (int)s);
    return fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    INST(c, "fmi2GetStatus");
    (void)value;
    return no_status(cs, FN, s);
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    INST(c, "fmi2GetRealStatus");
    if (s == fmi2LastSuccessfulTime && value) { *value = cs->d.t; return fmi2OK; }
    return no_status(cs, FN, s);
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    INST(c, "fmi2GetIntegerStatus");
    (void)value;
    return no_status(cs, FN, s);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    INST(c, "fmi2GetBooleanStatus");
    if (s == fmi2Terminated && value) { *value = fmi2False; return fmi2OK; }
    return no_status(cs, FN, s);
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    INST(c, "fmi2GetStringStatus");
    (void)value;
    return no_status(cs, FN, s);
}
