/* FMI 3.0 Co-Simulation plumbing: translates FMI 3.0 calls to the shared layer (cosim.c).
 * Variables: Float64 (reals), Int32 (integers), Boolean, Enumeration (read and written as Int64). */
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "cosim.h"

typedef struct {
    Cosim *cs;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Fmi3Instance;

static void logger3(void *env, const char *instance, CsStatus status, const char *category, const char *msg)
{
    (void)instance;
    const Fmi3Instance *inst = env;
    fmi3Status s = status == CS_OK ? fmi3OK : status == CS_WARNING ? fmi3Warning : fmi3Error;
    if (inst->log) inst->log(inst->env, s, category, msg);
}

static fmi3Status st(CsStatus s) { return s == CS_OK ? fmi3OK : s == CS_WARNING ? fmi3Warning : fmi3Error; }

#define INST(c, fn)                                     \
    Fmi3Instance *inst = (Fmi3Instance *)(c);           \
    if (!inst) return fmi3Error;                        \
    Cosim *cs = inst->cs;                               \
    const char *FN = fn;                                \
    (void)cs; (void)FN

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    INST(instance, "fmi3SetDebugLogging");
    return st(cs_set_debug_logging(cs, FN, loggingOn, nCategories, (const char *const *)categories));
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    (void)resourcePath; (void)visible; (void)earlyReturnAllowed; (void)requiredIntermediateVariables;
    (void)nRequiredIntermediateVariables; (void)intermediateUpdate;
    if (!instantiationToken || strcmp(instantiationToken, MODEL_GUID) != 0 || eventModeUsed) {
        if (logMessage)
            logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                       eventModeUsed ? "fmi3InstantiateCoSimulation: this FMU has no event mode (hasEventMode is false)."
                                     : "fmi3InstantiateCoSimulation: the instantiation token does not match this FMU's "
                                       "model description.");
        return NULL;
    }
    Fmi3Instance *inst = calloc(1, sizeof *inst);
    if (!inst) return NULL;
    inst->env = instanceEnvironment;
    inst->log = logMessage;
    inst->cs = cs_new(instanceName, logger3, inst, loggingOn);
    if (!inst->cs) { free(inst); return NULL; }
    return inst;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                               "fmi3InstantiateModelExchange: this FMU supports Co-Simulation only.");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                               "fmi3InstantiateScheduledExecution: this FMU supports Co-Simulation only.");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance)
{
    Fmi3Instance *inst = instance;
    if (!inst) return;
    cs_free(inst->cs);
    free(inst);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    INST(instance, "fmi3EnterInitializationMode");
    (void)toleranceDefined; (void)tolerance;   /* quasi-static and exact: no tolerance to honour */
    if (cs_setup_experiment(cs, FN, startTime, stopTimeDefined, stopTime)) return fmi3Error;
    return st(cs_enter_init(cs, FN));
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    INST(instance, "fmi3ExitInitializationMode");
    return st(cs_exit_init(cs, FN));
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    INST(instance, "fmi3Terminate");
    return st(cs_terminate(cs, FN));
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    INST(instance, "fmi3Reset");
    return st(cs_reset(cs));
}

/* ---- getters and setters of the types this FMU has ---- */
#define GETTER(NAME, CTYPE, VT, CONV)                                                                        \
    fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, CTYPE values[], size_t n) \
    {                                                                                                        \
        INST(instance, #NAME);                                                                               \
        if (n != nvr || (nvr > 0 && (!vr || !values))) {                                                     \
            cs_log(cs, CS_ERROR, "%s: expected %zu values (all scalar) and non-null arrays.", FN, nvr);       \
            return fmi3Error;                                                                                \
        }                                                                                                    \
        for (size_t i = 0; i < nvr; i++) {                                                                   \
            double v;                                                                                        \
            if (cs_get(cs, FN, vr[i], VT, 0, &v)) return fmi3Error;                                          \
            values[i] = CONV;                                                                                \
        }                                                                                                    \
        return fmi3OK;                                                                                       \
    }
GETTER(fmi3GetFloat64, fmi3Float64, VT_REAL, v)
GETTER(fmi3GetInt32, fmi3Int32, VT_INT, (fmi3Int32)v)
GETTER(fmi3GetInt64, fmi3Int64, VT_ENUM, (fmi3Int64)v)
GETTER(fmi3GetBoolean, fmi3Boolean, VT_BOOL, v != 0.0)

#define SETTER(NAME, CTYPE, VT, CONV)                                                                              \
    fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const CTYPE values[], size_t n) \
    {                                                                                                              \
        INST(instance, #NAME);                                                                                     \
        if (n != nvr || (nvr > 0 && (!vr || !values))) {                                                           \
            cs_log(cs, CS_ERROR, "%s: expected %zu values (all scalar) and non-null arrays.", FN, nvr);             \
            return fmi3Error;                                                                                      \
        }                                                                                                          \
        CsStatus worst = CS_OK;                                                                                    \
        for (size_t i = 0; i < nvr; i++) {                                                                         \
            CsStatus s = cs_set(cs, FN, vr[i], VT, 0, CONV);                                                       \
            if (s == CS_ERROR) return fmi3Error;                                                                   \
            if (s > worst) worst = s;                                                                              \
        }                                                                                                          \
        return st(worst);                                                                                          \
    }
SETTER(fmi3SetFloat64, fmi3Float64, VT_REAL, values[i])
SETTER(fmi3SetInt32, fmi3Int32, VT_INT, (double)values[i])
SETTER(fmi3SetInt64, fmi3Int64, VT_ENUM, (double)values[i])
SETTER(fmi3SetBoolean, fmi3Boolean, VT_BOOL, values[i] ? 1.0 : 0.0)

/* types this FMU has no variables of: any value reference is an error */
static fmi3Status no_such(Cosim *cs, const char *fn, size_t nvr)
{
    if (nvr == 0) return fmi3OK;
    cs_log(cs, CS_ERROR, "%s: this FMU has no variables of this type.", fn);
    return fmi3Error;
}
#define NO_GETTER(NAME, CTYPE)                                                                               \
    fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, CTYPE values[], size_t n) \
    {                                                                                                        \
        INST(instance, #NAME);                                                                               \
        (void)vr; (void)values; (void)n;                                                                     \
        return no_such(cs, FN, nvr);                                                                         \
    }
#define NO_SETTER(NAME, CTYPE)                                                                                     \
    fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const CTYPE values[], size_t n) \
    {                                                                                                              \
        INST(instance, #NAME);                                                                                     \
        (void)vr; (void)values; (void)n;                                                                           \
        return no_such(cs, FN, nvr);                                                                               \
    }
NO_GETTER(fmi3GetFloat32, fmi3Float32)
NO_GETTER(fmi3GetInt8, fmi3Int8)
NO_GETTER(fmi3GetUInt8, fmi3UInt8)
NO_GETTER(fmi3GetInt16, fmi3Int16)
NO_GETTER(fmi3GetUInt16, fmi3UInt16)
NO_GETTER(fmi3GetUInt32, fmi3UInt32)
NO_GETTER(fmi3GetUInt64, fmi3UInt64)
NO_GETTER(fmi3GetString, fmi3String)
NO_SETTER(fmi3SetFloat32, fmi3Float32)
NO_SETTER(fmi3SetInt8, fmi3Int8)
NO_SETTER(fmi3SetUInt8, fmi3UInt8)
NO_SETTER(fmi3SetInt16, fmi3Int16)
NO_SETTER(fmi3SetUInt16, fmi3UInt16)
NO_SETTER(fmi3SetUInt32, fmi3UInt32)
NO_SETTER(fmi3SetUInt64, fmi3UInt64)
NO_SETTER(fmi3SetString, fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
                         fmi3Binary values[], size_t n)
{
    INST(instance, "fmi3GetBinary");
    (void)vr; (void)valueSizes; (void)values; (void)n;
    return no_such(cs, FN, nvr);
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const size_t valueSizes[],
                         const fmi3Binary values[], size_t n)
{
    INST(instance, "fmi3SetBinary");
    (void)vr; (void)valueSizes; (void)values; (void)n;
    return no_such(cs, FN, nvr);
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[])
{
    INST(instance, "fmi3GetClock");
    (void)vr; (void)values;
    return no_such(cs, FN, nvr);
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[])
{
    INST(instance, "fmi3SetClock");
    (void)vr; (void)values;
    return no_such(cs, FN, nvr);
}

/* ---- FMU state ---- */
fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    INST(instance, "fmi3GetFMUState");
    if (!FMUState) { cs_log(cs, CS_ERROR, "%s: null argument.", FN); return fmi3Error; }
    if (*FMUState) {
        cs_state_store(cs, (CsData *)*FMUState);
    } else {
        *FMUState = cs_state_new(cs);
        if (!*FMUState) { cs_log(cs, CS_ERROR, "%s: out of memory.", FN); return fmi3Error; }
    }
    return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    INST(instance, "fmi3SetFMUState");
    if (!FMUState) { cs_log(cs, CS_ERROR, "%s: the state is null.", FN); return fmi3Error; }
    if (cs_allowed(cs, FN, IN(MODE_INSTANTIATED) | IN(MODE_INIT) | IN(MODE_STEP) | IN(MODE_TERMINATED)))
        return fmi3Error;
    cs_state_restore(cs, FMUState);
    return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    INST(instance, "fmi3FreeFMUState");
    if (FMUState) { free(*FMUState); *FMUState = NULL; }
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size)
{
    INST(instance, "fmi3SerializedFMUStateSize");
    (void)FMUState;
    if (!size) { cs_log(cs, CS_ERROR, "%s: null argument.", FN); return fmi3Error; }
    *size = cs_serialized_size();
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[], size_t size)
{
    INST(instance, "fmi3SerializeFMUState");
    if (!FMUState || !serializedState || size < cs_serialized_size()) {
        cs_log(cs, CS_ERROR, "%s: needs a state and a buffer of %zu bytes.", FN, cs_serialized_size());
        return fmi3Error;
    }
    cs_serialize(FMUState, serializedState);
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState)
{
    INST(instance, "fmi3DeserializeFMUState");
    if (!FMUState) { cs_log(cs, CS_ERROR, "%s: null argument.", FN); return fmi3Error; }
    CsData *s = *FMUState ? (CsData *)*FMUState : cs_state_new(cs);
    if (!s) { cs_log(cs, CS_ERROR, "%s: out of memory.", FN); return fmi3Error; }
    if (cs_deserialize(cs, FN, serializedState, size, s)) {
        if (!*FMUState) free(s);
        return fmi3Error;
    }
    *FMUState = s;
    return fmi3OK;
}

/* ---- Co-Simulation ---- */
fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    INST(instance, "fmi3EnterStepMode");
    cs_log(cs, CS_ERROR, "%s: this FMU has no event mode; it is in step mode after fmi3ExitInitializationMode.", FN);
    return fmi3Error;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    INST(instance, "fmi3DoStep");
    (void)noSetFMUStatePriorToCurrentPoint;
    CsStatus s = cs_do_step(cs, FN, currentCommunicationPoint, communicationStepSize);
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    if (lastSuccessfulTime) *lastSuccessfulTime = cs->d.t;
    return st(s);
}

/* ---- not supported by this Co-Simulation FMU: a logged error each ---- */
#define UNSUPPORTED(NAME, ARGS, USE)                                              \
    fmi3Status NAME ARGS                                                          \
    {                                                                             \
        INST(instance, #NAME);                                                    \
        USE;                                                                      \
        cs_log(cs, CS_ERROR, "%s is not supported by this FMU.", FN);             \
        return fmi3Error;                                                         \
    }
UNSUPPORTED(fmi3EnterEventMode, (fmi3Instance instance), (void)0)
UNSUPPORTED(fmi3EnterConfigurationMode, (fmi3Instance instance), (void)0)
UNSUPPORTED(fmi3ExitConfigurationMode, (fmi3Instance instance), (void)0)
UNSUPPORTED(fmi3EvaluateDiscreteStates, (fmi3Instance instance), (void)0)
UNSUPPORTED(fmi3EnterContinuousTimeMode, (fmi3Instance instance), (void)0)
UNSUPPORTED(fmi3GetNumberOfVariableDependencies,
            (fmi3Instance instance, fmi3ValueReference valueReference, size_t *nDependencies),
            (void)valueReference; (void)nDependencies)
UNSUPPORTED(fmi3GetVariableDependencies,
            (fmi3Instance instance, fmi3ValueReference dependent, size_t elementIndicesOfDependent[],
             fmi3ValueReference independents[], size_t elementIndicesOfIndependents[],
             fmi3DependencyKind dependencyKinds[], size_t nDependencies),
            (void)dependent; (void)elementIndicesOfDependent; (void)independents; (void)elementIndicesOfIndependents;
            (void)dependencyKinds; (void)nDependencies)
UNSUPPORTED(fmi3GetDirectionalDerivative,
            (fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
             const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
             fmi3Float64 sensitivity[], size_t nSensitivity),
            (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
            (void)nSensitivity)
UNSUPPORTED(fmi3GetAdjointDerivative,
            (fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
             const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
             fmi3Float64 sensitivity[], size_t nSensitivity),
            (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
            (void)nSensitivity)
UNSUPPORTED(fmi3GetIntervalDecimal,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
             fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]),
            (void)valueReferences; (void)nValueReferences; (void)intervals; (void)qualifiers)
UNSUPPORTED(fmi3GetIntervalFraction,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
             fmi3UInt64 counters[], fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[]),
            (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions; (void)qualifiers)
UNSUPPORTED(fmi3GetShiftDecimal,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
             fmi3Float64 shifts[]),
            (void)valueReferences; (void)nValueReferences; (void)shifts)
UNSUPPORTED(fmi3GetShiftFraction,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
             fmi3UInt64 counters[], fmi3UInt64 resolutions[]),
            (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions)
UNSUPPORTED(fmi3SetIntervalDecimal,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
             const fmi3Float64 intervals[]),
            (void)valueReferences; (void)nValueReferences; (void)intervals)
UNSUPPORTED(fmi3SetIntervalFraction,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
             const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]),
            (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions)
UNSUPPORTED(fmi3SetShiftDecimal,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
             const fmi3Float64 shifts[]),
            (void)valueReferences; (void)nValueReferences; (void)shifts)
UNSUPPORTED(fmi3SetShiftFraction,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
             const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]),
            (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions)
UNSUPPORTED(fmi3UpdateDiscreteStates,
            (fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate, fmi3Boolean *terminateSimulation,
             fmi3Boolean *nominalsOfContinuousStatesChanged, fmi3Boolean *valuesOfContinuousStatesChanged,
             fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime),
            (void)discreteStatesNeedUpdate; (void)terminateSimulation; (void)nominalsOfContinuousStatesChanged;
            (void)valuesOfContinuousStatesChanged; (void)nextEventTimeDefined; (void)nextEventTime)
UNSUPPORTED(fmi3CompletedIntegratorStep,
            (fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *enterEventMode,
             fmi3Boolean *terminateSimulation),
            (void)noSetFMUStatePriorToCurrentPoint; (void)enterEventMode; (void)terminateSimulation)
UNSUPPORTED(fmi3SetTime, (fmi3Instance instance, fmi3Float64 time), (void)time)
UNSUPPORTED(fmi3SetContinuousStates,
            (fmi3Instance instance, const fmi3Float64 continuousStates[], size_t nContinuousStates),
            (void)continuousStates; (void)nContinuousStates)
UNSUPPORTED(fmi3GetContinuousStateDerivatives,
            (fmi3Instance instance, fmi3Float64 derivatives[], size_t nContinuousStates),
            (void)derivatives; (void)nContinuousStates)
UNSUPPORTED(fmi3GetEventIndicators, (fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators),
            (void)eventIndicators; (void)nEventIndicators)
UNSUPPORTED(fmi3GetContinuousStates, (fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates),
            (void)continuousStates; (void)nContinuousStates)
UNSUPPORTED(fmi3GetNominalsOfContinuousStates, (fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates),
            (void)nominals; (void)nContinuousStates)
UNSUPPORTED(fmi3GetNumberOfEventIndicators, (fmi3Instance instance, size_t *nEventIndicators), (void)nEventIndicators)
UNSUPPORTED(fmi3GetNumberOfContinuousStates, (fmi3Instance instance, size_t *nContinuousStates), (void)nContinuousStates)
UNSUPPORTED(fmi3GetOutputDerivatives,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
             const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues),
            (void)valueReferences; (void)nValueReferences; (void)orders; (void)values; (void)nValues)
UNSUPPORTED(fmi3ActivateModelPartition,
            (fmi3Instance instance, fmi3ValueReference clockReference, fmi3Float64 activationTime),
            (void)clockReference; (void)activationTime)
