/* Memory-check driver: loads a built FMU's shared library with dlopen and runs
 * instantiate -> initialise -> 1,000 steps -> get/set/serialize/deserialize state -> misuse -> free,
 * for FMI 2.0 or FMI 3.0.  Run under valgrind --error-exitcode=1 --leak-check=full.
 *
 *   memcheck LIBRARY.so 2|3 GUID
 */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmi3Functions.h"

static int n_messages = 0;

static void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String cat,
                 fmi2String msg, ...)
{
    (void)env; (void)name; (void)status; (void)cat; (void)msg;
    n_messages++;
}

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String cat, fmi3String msg)
{
    (void)env; (void)status; (void)cat; (void)msg;
    n_messages++;
}

#define LOAD(T, name)                                                   \
    T name = (T)dlsym(lib, #name);                                      \
    if (!name) { fprintf(stderr, "missing %s\n", #name); return 2; }

#define CHECK(expr, want)                                               \
    if ((expr) != (want)) { fprintf(stderr, "%s:%d: %s\n", __FILE__, __LINE__, #expr); return 1; }


static int run2(void *lib, const char *guid, unsigned vr_stroke, unsigned vr_x)
{
    LOAD(fmi2InstantiateTYPE *, fmi2Instantiate)
    LOAD(fmi2FreeInstanceTYPE *, fmi2FreeInstance)
    LOAD(fmi2SetupExperimentTYPE *, fmi2SetupExperiment)
    LOAD(fmi2EnterInitializationModeTYPE *, fmi2EnterInitializationMode)
    LOAD(fmi2ExitInitializationModeTYPE *, fmi2ExitInitializationMode)
    LOAD(fmi2DoStepTYPE *, fmi2DoStep)
    LOAD(fmi2SetRealTYPE *, fmi2SetReal)
    LOAD(fmi2GetRealTYPE *, fmi2GetReal)
    LOAD(fmi2GetFMUstateTYPE *, fmi2GetFMUstate)
    LOAD(fmi2SetFMUstateTYPE *, fmi2SetFMUstate)
    LOAD(fmi2FreeFMUstateTYPE *, fmi2FreeFMUstate)
    LOAD(fmi2SerializedFMUstateSizeTYPE *, fmi2SerializedFMUstateSize)
    LOAD(fmi2SerializeFMUstateTYPE *, fmi2SerializeFMUstate)
    LOAD(fmi2DeSerializeFMUstateTYPE *, fmi2DeSerializeFMUstate)
    LOAD(fmi2TerminateTYPE *, fmi2Terminate)
    LOAD(fmi2ResetTYPE *, fmi2Reset)
    fmi2CallbackFunctions cb = {logger2, calloc, free, NULL, NULL};
    CHECK(fmi2Instantiate("x", fmi2CoSimulation, "wrong guid", "", &cb, 0, 0) == NULL, 1)
    fmi2Component a = fmi2Instantiate("a", fmi2CoSimulation, guid, "", &cb, 0, 1);
    fmi2Component b = fmi2Instantiate("b", fmi2CoSimulation, guid, "", &cb, 0, 0);
    CHECK(a != NULL && b != NULL, 1)
    CHECK(fmi2DoStep(a, 0.0, 0.1, 1), fmi2Error)                 /* before initialisation */
    fmi2Real bad = 1.0 / 0.0, stroke = 0.07, x[2];
    CHECK(fmi2SetReal(a, &vr_stroke, 1, &bad), fmi2Error)
    CHECK(fmi2SetReal(a, &vr_stroke, 1, &stroke), fmi2OK)
    for (int i = 0; i < 2; i++) {
        fmi2Component c = i ? b : a;
        CHECK(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK)
        CHECK(fmi2EnterInitializationMode(c), fmi2OK)
        CHECK(fmi2ExitInitializationMode(c), fmi2OK)
    }
    double t = 0.0, h = 0.061;
    for (int k = 0; k < 1000; k++, t += h) {
        CHECK(fmi2DoStep(a, t, h, 1), fmi2OK)
        CHECK(fmi2DoStep(b, t, h, 1), fmi2OK)
    }
    CHECK(fmi2SetReal(a, &vr_stroke, 1, &stroke), fmi2Error)     /* fixed parameter after init */
    fmi2FMUstate s = NULL, s2 = NULL;
    CHECK(fmi2GetFMUstate(a, &s), fmi2OK)
    CHECK(fmi2GetFMUstate(a, &s), fmi2OK)                        /* reuse */
    size_t n = 0;
    CHECK(fmi2SerializedFMUstateSize(a, s, &n), fmi2OK)
    fmi2Byte *buf = malloc(n);
    CHECK(fmi2SerializeFMUstate(a, s, buf, n), fmi2OK)
    CHECK(fmi2DeSerializeFMUstate(b, buf, n - 1, &s2), fmi2Error)
    CHECK(fmi2DeSerializeFMUstate(b, buf, n, &s2), fmi2OK)
    for (int k = 0; k < 10; k++, t += h) CHECK(fmi2DoStep(a, t, h, 1), fmi2OK)
    CHECK(fmi2SetFMUstate(a, s), fmi2OK)
    CHECK(fmi2SetFMUstate(b, s2), fmi2OK)
    t -= 10 * h;
    CHECK(fmi2DoStep(a, t, h, 1), fmi2OK)
    CHECK(fmi2DoStep(b, t, h, 1), fmi2OK)
    CHECK(fmi2GetReal(a, &vr_x, 1, &x[0]), fmi2OK)
    CHECK(fmi2GetReal(b, &vr_x, 1, &x[1]), fmi2OK)
    CHECK(memcmp(&x[0], &x[1], sizeof x[0]), 0)
    free(buf);
    CHECK(fmi2FreeFMUstate(a, &s), fmi2OK)
    CHECK(fmi2FreeFMUstate(b, &s2), fmi2OK)
    CHECK(fmi2Terminate(a), fmi2OK)
    CHECK(fmi2DoStep(a, t, h, 1), fmi2Error)                     /* after terminate */
    CHECK(fmi2Reset(b), fmi2OK)
    fmi2FreeInstance(a);
    fmi2FreeInstance(b);
    return 0;
}

static int run3(void *lib, const char *guid, unsigned vr_stroke, unsigned vr_x)
{
    LOAD(fmi3InstantiateCoSimulationTYPE *, fmi3InstantiateCoSimulation)
    LOAD(fmi3FreeInstanceTYPE *, fmi3FreeInstance)
    LOAD(fmi3EnterInitializationModeTYPE *, fmi3EnterInitializationMode)
    LOAD(fmi3ExitInitializationModeTYPE *, fmi3ExitInitializationMode)
    LOAD(fmi3DoStepTYPE *, fmi3DoStep)
    LOAD(fmi3SetFloat64TYPE *, fmi3SetFloat64)
    LOAD(fmi3GetFloat64TYPE *, fmi3GetFloat64)
    LOAD(fmi3GetFMUStateTYPE *, fmi3GetFMUState)
    LOAD(fmi3SetFMUStateTYPE *, fmi3SetFMUState)
    LOAD(fmi3FreeFMUStateTYPE *, fmi3FreeFMUState)
    LOAD(fmi3SerializedFMUStateSizeTYPE *, fmi3SerializedFMUStateSize)
    LOAD(fmi3SerializeFMUStateTYPE *, fmi3SerializeFMUState)
    LOAD(fmi3DeserializeFMUStateTYPE *, fmi3DeserializeFMUState)
    LOAD(fmi3TerminateTYPE *, fmi3Terminate)
    LOAD(fmi3ResetTYPE *, fmi3Reset)
    CHECK(fmi3InstantiateCoSimulation("x", "wrong", "", 0, 0, 0, 0, NULL, 0, NULL, logger3, NULL) == NULL, 1)
    fmi3Instance a = fmi3InstantiateCoSimulation("a", guid, "", 0, 1, 0, 0, NULL, 0, NULL, logger3, NULL);
    fmi3Instance b = fmi3InstantiateCoSimulation("b", guid, "", 0, 0, 0, 0, NULL, 0, NULL, logger3, NULL);
    CHECK(a != NULL && b != NULL, 1)
    fmi3Boolean ev, term, early;
    fmi3Float64 last;
    CHECK(fmi3DoStep(a, 0.0, 0.1, 1, &ev, &term, &early, &last), fmi3Error)
    fmi3Float64 bad = 0.0 / 0.0, stroke = 0.07, x[2];
    CHECK(fmi3SetFloat64(a, &vr_stroke, 1, &bad, 1), fmi3Error)
    CHECK(fmi3SetFloat64(a, &vr_stroke, 1, &stroke, 1), fmi3OK)
    for (int i = 0; i < 2; i++) {
        fmi3Instance c = i ? b : a;
        CHECK(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), fmi3OK)
        CHECK(fmi3ExitInitializationMode(c), fmi3OK)
    }
    double t = 0.0, h = 0.061;
    for (int k = 0; k < 1000; k++, t += h) {
        CHECK(fmi3DoStep(a, t, h, 1, &ev, &term, &early, &last), fmi3OK)
        CHECK(fmi3DoStep(b, t, h, 1, &ev, &term, &early, &last), fmi3OK)
    }
    CHECK(fmi3SetFloat64(a, &vr_stroke, 1, &stroke, 1), fmi3Error)
    fmi3FMUState s = NULL, s2 = NULL;
    CHECK(fmi3GetFMUState(a, &s), fmi3OK)
    size_t n = 0;
    CHECK(fmi3SerializedFMUStateSize(a, s, &n), fmi3OK)
    fmi3Byte *buf = malloc(n);
    CHECK(fmi3SerializeFMUState(a, s, buf, n), fmi3OK)
    CHECK(fmi3DeserializeFMUState(b, buf, n, &s2), fmi3OK)
    for (int k = 0; k < 10; k++, t += h) CHECK(fmi3DoStep(a, t, h, 1, &ev, &term, &early, &last), fmi3OK)
    CHECK(fmi3SetFMUState(a, s), fmi3OK)
    CHECK(fmi3SetFMUState(b, s2), fmi3OK)
    t -= 10 * h;
    CHECK(fmi3DoStep(a, t, h, 1, &ev, &term, &early, &last), fmi3OK)
    CHECK(fmi3DoStep(b, t, h, 1, &ev, &term, &early, &last), fmi3OK)
    CHECK(fmi3GetFloat64(a, &vr_x, 1, &x[0], 1), fmi3OK)
    CHECK(fmi3GetFloat64(b, &vr_x, 1, &x[1], 1), fmi3OK)
    CHECK(memcmp(&x[0], &x[1], sizeof x[0]), 0)
    free(buf);
    CHECK(fmi3FreeFMUState(a, &s), fmi3OK)
    CHECK(fmi3FreeFMUState(b, &s2), fmi3OK)
    CHECK(fmi3Terminate(a), fmi3OK)
    CHECK(fmi3DoStep(a, t, h, 1, &ev, &term, &early, &last), fmi3Error)
    CHECK(fmi3Reset(b), fmi3OK)
    fmi3FreeInstance(a);
    fmi3FreeInstance(b);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 6) {
        fprintf(stderr, "usage: %s LIBRARY.so 2|3 GUID VR_stroke_m VR_x_body_m\n", argv[0]);
        return 2;
    }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    unsigned vr_stroke = (unsigned)atoi(argv[4]), vr_x = (unsigned)atoi(argv[5]);
    int rc = argv[2][0] == '2' ? run2(lib, argv[3], vr_stroke, vr_x) : run3(lib, argv[3], vr_stroke, vr_x);
    dlclose(lib);
    printf("memcheck FMI %s: %s, %d log messages\n", argv[2], rc ? "FAILED" : "ok", n_messages);
    return rc;
}
