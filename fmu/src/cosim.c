/* The generic co-simulation layer shared by fmi2.c and fmi3.c (see cosim.h): the FMI state machine,
 * argument checks with logged sentences, logging and its categories, the experiment (start and stop time),
 * variables by value reference with their declared types and bounds, and the FMU state.  Nothing here
 * knows the burrower: the model's part is model.c, reached through the hooks declared in cosim.h. */
#include "cosim.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const MODE_NAMES[] = {"instantiated", "initialization mode", "step mode", "terminated",
                                         "error"};
#define SERIAL_MAGIC "OBUR0002"
/* A step may end this far (relative to the stop time + 1 s) past the stop time: the roundoff of an
 * importer that sums its steps. */
#define STOP_TOL 1e-9

BUR_API void cs_log(Cosim *c, CsStatus status, const char *fmt, ...)
{
    if (!c->logger) return;
    if (status == CS_OK && !(c->log_mask & (1u << LOG_EVENTS))) return;
    if (status == CS_WARNING && !(c->log_mask & (1u << LOG_STATUS_WARNING))) return;
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    const char *cat = status == CS_ERROR ? "logStatusError" : status == CS_WARNING ? "logStatusWarning" : "logEvents";
    c->logger(c->env, c->name, status, cat, msg);
}

BUR_API CsStatus cs_allowed(Cosim *c, const char *fn, unsigned mask)
{
    if (mask & IN(c->mode)) return CS_OK;
    cs_log(c, CS_ERROR, "%s must not be called in %s.", fn, MODE_NAMES[c->mode]);
    return CS_ERROR;
}

static void set_defaults(CsData *d)
{
    memset(d, 0, sizeof *d);
    for (unsigned vr = 1; vr <= N_VARS; vr++) d->v[vr] = VARS[vr].start;
}

#define ALL_LOG_CATEGORIES ((1u << N_LOG_CATEGORIES) - 1u)
/* warnings and errors are reported unless switched off; the events need logging on */
#define DEFAULT_LOG_MASK ((1u << LOG_STATUS_WARNING) | (1u << LOG_STATUS_ERROR))

BUR_API CsStatus cs_set_debug_logging(Cosim *c, const char *fn, int logging_on, size_t n, const char *const names[])
{
    if (n > 0 && !names) {
        cs_log(c, CS_ERROR, "%s: nCategories = %zu but categories is null.", fn, n);
        return CS_ERROR;
    }
    unsigned mask = n == 0 ? ALL_LOG_CATEGORIES : 0u;
    for (size_t i = 0; i < n; i++) {
        int k = -1;
        for (int j = 0; j < N_LOG_CATEGORIES; j++)
            if (names[i] && strcmp(names[i], LOG_CATEGORY_NAMES[j]) == 0) k = j;
        if (k < 0) {
            cs_log(c, CS_ERROR, "%s: there is no log category \"%s\" (allowed: %s, %s, %s).", fn,
                   names[i] ? names[i] : "(null)", LOG_CATEGORY_NAMES[0], LOG_CATEGORY_NAMES[1],
                   LOG_CATEGORY_NAMES[2]);
            return CS_ERROR;
        }
        mask |= 1u << k;
    }
    c->log_mask = logging_on ? (n == 0 ? ALL_LOG_CATEGORIES : c->log_mask | mask) : c->log_mask & ~mask;
    return CS_OK;
}

BUR_API Cosim *cs_new(const char *name, CsLogger logger, void *env, int logging_on)
{
    Cosim *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->name = malloc(strlen(name ? name : "") + 1);
    if (!c->name) { free(c); return NULL; }
    strcpy(c->name, name ? name : "");
    c->logger = logger;
    c->env = env;
    c->log_mask = logging_on ? ALL_LOG_CATEGORIES : DEFAULT_LOG_MASK;
    c->mode = MODE_INSTANTIATED;
    set_defaults(&c->d);
    return c;
}

BUR_API void cs_free(Cosim *c)
{
    if (!c) return;
    free(c->name);
    free(c);
}

BUR_API CsStatus cs_reset(Cosim *c)
{
    set_defaults(&c->d);
    c->mode = MODE_INSTANTIATED;
    return CS_OK;
}

BUR_API CsStatus cs_setup_experiment(Cosim *c, const char *fn, double start_time, int stop_defined, double stop_time)
{
    if (cs_allowed(c, fn, IN(MODE_INSTANTIATED))) return CS_ERROR;
    if (!isfinite(start_time)) {
        cs_log(c, CS_ERROR, "%s: startTime must be finite, got %g.", fn, start_time);
        return CS_ERROR;
    }
    if (stop_defined && !(isfinite(stop_time) && stop_time >= start_time)) {
        cs_log(c, CS_ERROR, "%s: stopTime must be finite and >= startTime = %.17g s, got %g.", fn, start_time,
               stop_time);
        return CS_ERROR;
    }
    c->d.t0 = c->d.t = start_time;
    c->d.stop_defined = stop_defined != 0;
    c->d.stop = stop_defined ? stop_time : 0.0;
    return CS_OK;
}

BUR_API CsStatus cs_enter_init(Cosim *c, const char *fn)
{
    if (cs_allowed(c, fn, IN(MODE_INSTANTIATED))) return CS_ERROR;
    c->mode = MODE_INIT;
    return CS_OK;
}

/* ---- variables ---------------------------------------------------------------------------------- */
static const char *type_name(VarType t)
{
    return t == VT_REAL ? "Real/Float64" : t == VT_INT ? "Integer" : t == VT_BOOL ? "Boolean" : "Enumeration";
}

static CsStatus check_vr(Cosim *c, const char *fn, unsigned vr, VarType type, int enum_as_int)
{
    if (vr < 1 || vr > N_VARS) {
        cs_log(c, CS_ERROR, "%s: there is no variable with value reference %u.", fn, vr);
        return CS_ERROR;
    }
    VarType t = VARS[vr].type;
    if (t == type || (enum_as_int && type == VT_INT && t == VT_ENUM)) return CS_OK;
    cs_log(c, CS_ERROR, "%s: variable %s (value reference %u) is of type %s, not %s.", fn, VARS[vr].name, vr,
           type_name(t), type_name(type));
    return CS_ERROR;
}

BUR_API CsStatus cs_get(Cosim *c, const char *fn, unsigned vr, VarType type, int enum_as_int, double *value)
{
    if (check_vr(c, fn, vr, type, enum_as_int)) return CS_ERROR;
    *value = VARS[vr].causality == VC_INDEPENDENT ? c->d.t : c->d.v[vr];
    return CS_OK;
}

static void range_text(const VarInfo *v, char *buf, size_t n)
{
    if (v->type == VT_BOOL) { snprintf(buf, n, "false or true"); return; }
    snprintf(buf, n, "[%.10g, %.10g]%s%s", v->min, v->max, v->unit[0] ? " " : "", v->unit);
}

BUR_API CsStatus cs_set(Cosim *c, const char *fn, unsigned vr, VarType type, int enum_as_int, double value)
{
    if (check_vr(c, fn, vr, type, enum_as_int)) return CS_ERROR;
    const VarInfo *v = &VARS[vr];
    if (v->causality == VC_OUTPUT || v->causality == VC_INDEPENDENT) {
        cs_log(c, CS_ERROR, "%s: %s is %s and cannot be set.", fn, v->name,
               v->causality == VC_OUTPUT ? "an output" : "the independent variable");
        return CS_ERROR;
    }
    if (v->causality == VC_PARAMETER && !(IN(c->mode) & (IN(MODE_INSTANTIATED) | IN(MODE_INIT)))) {
        cs_log(c, CS_ERROR, "%s: %s is a fixed parameter; it can be set only before the end of initialisation "
               "(the FMU is in %s).", fn, v->name, MODE_NAMES[c->mode]);
        return CS_ERROR;
    }
    if (!(IN(c->mode) & (IN(MODE_INSTANTIATED) | IN(MODE_INIT) | IN(MODE_STEP)))) {
        cs_log(c, CS_ERROR, "%s: %s cannot be set in %s.", fn, v->name, MODE_NAMES[c->mode]);
        return CS_ERROR;
    }
    char range[128];
    range_text(v, range, sizeof range);
    if (!isfinite(value)) {
        cs_log(c, CS_ERROR, "%s: %s must be finite (allowed %s), got %g.", fn, v->name, range, value);
        return CS_ERROR;
    }
    int bad = value < v->min || value > v->max;
    if (v->type != VT_REAL && value != floor(value)) bad = 1;
    const char *refused = bad ? NULL : model_refuse_value(vr, value);
    if (bad || refused) {
        if (refused)
            cs_log(c, CS_ERROR, "%s: %s, got %g.", fn, refused, value);
        else
            cs_log(c, CS_ERROR, "%s: %s must be in %s, got %.17g.", fn, v->name, range, value);
        return CS_ERROR;
    }
    c->d.v[vr] = value;
    c->d.user_set[vr] = 1;
    /* in step mode the parameters are fixed, so an input the mode ignores is known now (before: at the end
     * of initialisation) */
    const char *why = c->mode == MODE_STEP && v->causality == VC_INPUT && value != v->start
                          ? model_input_ignored(&c->d, vr) : NULL;
    if (why) {
        cs_log(c, CS_WARNING, "%s: %s = %g is ignored: %s.", fn, v->name, value, why);
        return CS_WARNING;
    }
    return CS_OK;
}

BUR_API CsStatus cs_exit_init(Cosim *c, const char *fn)
{
    if (cs_allowed(c, fn, IN(MODE_INIT))) return CS_ERROR;
    CsStatus s = model_exit_init(c, fn);
    if (s != CS_ERROR) c->mode = MODE_STEP;
    return s;
}

BUR_API CsStatus cs_terminate(Cosim *c, const char *fn)
{
    if (cs_allowed(c, fn, IN(MODE_STEP) | IN(MODE_INIT))) return CS_ERROR;
    c->mode = MODE_TERMINATED;
    return CS_OK;
}

BUR_API CsStatus cs_do_step(Cosim *c, const char *fn, double t, double h)
{
    if (cs_allowed(c, fn, IN(MODE_STEP))) return CS_ERROR;
    CsData *d = &c->d;
    if (!isfinite(t) || !isfinite(h) || h <= 0.0) {
        cs_log(c, CS_ERROR, "%s: the communication point and step size must be finite and the step > 0 (FMI: "
               "communicationStepSize > 0), got t = %g s, h = %g s.", fn, t, h);
        return CS_ERROR;
    }
    if (fabs(t - d->t) > 1e-9 * (fabs(d->t) + 1.0)) {
        cs_log(c, CS_ERROR, "%s: currentCommunicationPoint = %.17g s differs from the FMU's time %.17g s.", fn, t,
               d->t);
        return CS_ERROR;
    }
    if (d->stop_defined && t + h > d->stop + STOP_TOL * (fabs(d->stop) + 1.0)) {
        cs_log(c, CS_ERROR, "%s: the step from t = %.17g s by h = %.17g s ends past the stop time %.17g s given "
               "at set-up; nothing was changed.", fn, t, h, d->stop);
        return CS_ERROR;
    }
    CsStatus s = model_do_step(c, fn, t, h);
    if (s == CS_ERROR) {
        c->mode = MODE_ERROR;
        return s;
    }
    d->t = t + h;
    for (unsigned vr = 1; vr <= N_VARS; vr++) {
        if (VARS[vr].causality == VC_OUTPUT && !isfinite(d->v[vr])) {
            cs_log(c, CS_ERROR, "%s: output %s is not finite at t = %g s; the parameters leave the model without "
                   "a valid solution.", fn, VARS[vr].name, d->t);
            c->mode = MODE_ERROR;
            return CS_ERROR;
        }
    }
    return s;
}

/* ---- FMU state ---------------------------------------------------------------------------------- */
BUR_API void cs_state_store(const Cosim *c, CsData *s)
{
    *s = c->d;
    s->mode = c->mode == MODE_TERMINATED ? MODE_STEP : (int)c->mode;
}

BUR_API CsData *cs_state_new(const Cosim *c)
{
    CsData *s = malloc(sizeof *s);
    if (s) cs_state_store(c, s);
    return s;
}

BUR_API void cs_state_restore(Cosim *c, const CsData *s)
{
    c->d = *s;
    c->mode = (CsMode)s->mode;
}

BUR_API size_t cs_serialized_size(void) { return 8 + sizeof(MODEL_GUID) + sizeof(CsData); }

BUR_API void cs_serialize(const CsData *s, unsigned char *buf)
{
    memcpy(buf, SERIAL_MAGIC, 8);
    memcpy(buf + 8, MODEL_GUID, sizeof(MODEL_GUID));
    memcpy(buf + 8 + sizeof(MODEL_GUID), s, sizeof *s);
}

BUR_API CsStatus cs_deserialize(Cosim *c, const char *fn, const unsigned char *buf, size_t size, CsData *s)
{
    if (!buf || size != cs_serialized_size() || memcmp(buf, SERIAL_MAGIC, 8) != 0 ||
        memcmp(buf + 8, MODEL_GUID, sizeof(MODEL_GUID)) != 0) {
        cs_log(c, CS_ERROR, "%s: the serialized state (%zu bytes) was not written by this FMU (expected %zu bytes).",
               fn, size, cs_serialized_size());
        return CS_ERROR;
    }
    memcpy(s, buf + 8 + sizeof(MODEL_GUID), sizeof *s);
    if (s->mode < MODE_INSTANTIATED || s->mode > MODE_ERROR) {
        cs_log(c, CS_ERROR, "%s: the serialized state is corrupt (mode %d).", fn, s->mode);
        return CS_ERROR;
    }
    return CS_OK;
}
