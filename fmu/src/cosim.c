/* Co-simulation layer shared by fmi2.c and fmi3.c (see cosim.h). */
#include "cosim.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const MODE_NAMES[] = {"instantiated", "initialization mode", "step mode", "terminated",
                                         "error"};
/* A step may cross at most this many turning points of the internal drive. */
#define MAX_TURNS_PER_STEP 1000000L
/* A communication point this close to a turning point (in half-periods) is on it. */
#define TURN_SNAP 1e-9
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
    *value = vr == VR_time ? c->d.t : c->d.v[vr];
    return CS_OK;
}

static void range_text(const VarInfo *v, char *buf, size_t n)
{
    if (v->type == VT_BOOL) { snprintf(buf, n, "false or true"); return; }
    snprintf(buf, n, "[%.10g, %.10g]%s%s", v->min, v->max, v->unit[0] ? " " : "", v->unit);
}

/* NULL if the current parameters use input vr, else why not */
static const char *input_ignored(const CsData *d, unsigned vr)
{
    if (vr == VR_actuator_extension_m && (int)d->v[VR_drive_mode] != DRIVE_EXTERNAL)
        return "drive_mode is internal (the FMU drives the actuator; set drive_mode = external to use it)";
    if (vr == VR_front_force_input_N && d->v[VR_front_force_external] == 0.0)
        return "front_force_external is false (the front pair's resistance is RFT; set it true to use the input)";
    if (vr == VR_rear_force_input_N && d->v[VR_rear_force_external] == 0.0)
        return "rear_force_external is false (the rear pair's resistance is RFT; set it true to use the input)";
    return NULL;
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
    if (vr == VR_orientation && value == 0.0) bad = 1;
    if (bad) {
        if (vr == VR_orientation)
            cs_log(c, CS_ERROR, "%s: orientation must be +1 or -1, got %g.", fn, value);
        else
            cs_log(c, CS_ERROR, "%s: %s must be in %s, got %.17g.", fn, v->name, range, value);
        return CS_ERROR;
    }
    c->d.v[vr] = value;
    c->d.user_set[vr] = 1;
    /* in step mode the parameters are fixed, so an input the mode ignores is known now (before: at the end
     * of initialisation) */
    if (c->mode == MODE_STEP && v->causality == VC_INPUT && value != v->start && input_ignored(&c->d, vr)) {
        cs_log(c, CS_WARNING, "%s: %s = %g is ignored: %s.", fn, v->name, value, input_ignored(&c->d, vr));
        return CS_WARNING;
    }
    return CS_OK;
}

/* ---- outputs ------------------------------------------------------------------------------------ */
static void write_outputs(CsData *d, const BurOutputs *o)
{
    d->v[VR_x_front_m] = o->x_front;
    d->v[VR_x_rear_m] = o->x_rear;
    d->v[VR_x_body_m] = o->x_body;
    d->v[VR_theta_front_rad] = o->theta_front;
    d->v[VR_theta_rear_rad] = o->theta_rear;
    d->v[VR_force_front_N] = o->force_front;
    d->v[VR_force_rear_N] = o->force_rear;
    d->v[VR_actuator_force_N] = o->actuator_force;
    d->v[VR_extension_m] = o->ext;
    d->v[VR_net_displacement_m] = o->x_body;
    d->v[VR_actuator_work_J] = o->work;
}

static void write_cycle_outputs(CsData *d, const BurOutputs *o)
{
    d->v[VR_translation_ratio] = o->translation_ratio;
    d->v[VR_cycle_count] = (double)o->cycles;
    d->v[VR_cycle_work_J] = o->cycle_work;
    double T = (int)d->v[VR_drive_mode] == DRIVE_INTERNAL ? d->v[VR_period_s] : d->last_cycle_s;
    d->v[VR_mean_power_W] = (o->cycles > 0 && T > 0.0) ? o->cycle_work / T : 0.0;
}

static void refresh(CsData *d)
{
    BurOutputs o;
    bur_outputs(&d->bur, &o);
    write_outputs(d, &o);
    write_cycle_outputs(d, &o);
}

BUR_API CsStatus cs_exit_init(Cosim *c, const char *fn)
{
    if (cs_allowed(c, fn, IN(MODE_INIT))) return CS_ERROR;
    CsData *d = &c->d;
    CsStatus status = CS_OK;
    /* the design in use: a named design's table row, or the design parameters as set */
    double v[N_VARS + 1];
    memcpy(v, d->v, sizeof v);
    int design = (int)v[VR_design];
    if (design != DESIGN_PARAMETERS) {
        char ignored[512] = "";
        size_t len = 0;
        for (int j = 0; j < N_DESIGN_FIELDS; j++) {
            unsigned vr = DESIGN_FIELD_VR[j];
            if (d->user_set[vr] && v[vr] != VARS[vr].start && len + 40 < sizeof ignored)
                len += (size_t)snprintf(ignored + len, sizeof ignored - len, "%s%s", len ? ", " : "", VARS[vr].name);
            v[vr] = PRESET_VALUES[design - 1][j];
        }
        if (d->user_set[VR_use_fitted_coefficients] && v[VR_use_fitted_coefficients] != 0.0 &&
            len + 40 < sizeof ignored)
            len += (size_t)snprintf(ignored + len, sizeof ignored - len, "%suse_fitted_coefficients", len ? ", " : "");
        v[VR_use_fitted_coefficients] = 0.0;
        if (len) {
            cs_log(c, CS_WARNING, "%s: design = %s uses that design's table values; the design parameters set "
                   "to other values than their start values (%s) are not used (set design = parameters to use "
                   "them).", fn, PRESET_NAMES[design - 1], ignored);
            status = CS_WARNING;
        }
    }
    static const unsigned INPUTS[] = {VR_actuator_extension_m, VR_front_force_input_N, VR_rear_force_input_N};
    for (size_t i = 0; i < sizeof INPUTS / sizeof INPUTS[0]; i++) {
        unsigned vr = INPUTS[i];
        const char *why = input_ignored(d, vr);
        if (d->user_set[vr] && v[vr] != VARS[vr].start && why) {
            cs_log(c, CS_WARNING, "%s: %s = %g is ignored: %s.", fn, VARS[vr].name, v[vr], why);
            status = CS_WARNING;
        }
    }
    BurDesign des = {
        .theta_max_rad = v[VR_theta_max_rad], .theta_min_rad = v[VR_theta_min_rad], .l_m = v[VR_l_m],
        .h_m = v[VR_h_m], .w_c_m = v[VR_w_c_m], .depth_m = v[VR_depth_m], .zeta = v[VR_zeta],
        .opening_distance_m = v[VR_opening_distance_m], .closing_distance_m = v[VR_closing_distance_m],
        .use_fitted = v[VR_use_fitted_coefficients] != 0.0,
        .O = {v[VR_O1_rad_per_m2], v[VR_O2_rad_per_m], v[VR_O3_rad]},
        .C = {v[VR_C1_rad], v[VR_C2_per_m], v[VR_C3_rad], v[VR_C4_per_m]},
    };
    char buf[512];
    const char *err = bur_check_design(&des, v[VR_mobilisation_length_m], buf, sizeof buf);
    if (err) {
        cs_log(c, CS_ERROR, "%s: %s.", fn, err);
        return CS_ERROR;
    }
    bur_init(&d->bur, &des, v[VR_mobilisation_length_m], (int)v[VR_orientation],
             v[VR_front_force_external] != 0.0, v[VR_front_force_input_N],
             v[VR_rear_force_external] != 0.0, v[VR_rear_force_input_N]);
    d->half = 0;
    d->cycles_seen = 0;
    d->had_cyc = 0;
    d->last_cycle_s = 0.0;
    refresh(d);                          /* t0: at rest, no force yet (rft_model.burrow's first row) */
    if ((int)v[VR_drive_mode] == DRIVE_INTERNAL) {  /* the first half-stroke starts at t0, as burrow() */
        bur_begin_half(&d->bur, +1);
        d->had_cyc = 1;
    }
    cs_log(c, CS_OK, "%s: design %s (theta %.4g..%.4g deg), %s drive%s, front pair %s, rear pair %s.", fn,
           design == DESIGN_PARAMETERS ? "from the design parameters" : PRESET_NAMES[design - 1],
           des.theta_min_rad * 180.0 / M_PI, des.theta_max_rad * 180.0 / M_PI,
           (int)v[VR_drive_mode] == DRIVE_INTERNAL ? "internal" : "external",
           (int)v[VR_drive_mode] != DRIVE_INTERNAL ? ""
               : (int)v[VR_waveform] == WAVEFORM_SINE ? " (sine)" : " (triangle)",
           v[VR_front_force_external] != 0.0 ? "external force" : "RFT",
           v[VR_rear_force_external] != 0.0 ? "external force" : "RFT");
    c->mode = MODE_STEP;
    return status;
}

BUR_API CsStatus cs_terminate(Cosim *c, const char *fn)
{
    if (cs_allowed(c, fn, IN(MODE_STEP) | IN(MODE_INIT))) return CS_ERROR;
    c->mode = MODE_TERMINATED;
    return CS_OK;
}

/* ---- the drive ---------------------------------------------------------------------------------- */
/* internal drive: extension at fraction x in [0, 1] of half-stroke k (k even: extension) */
static double drive_extension(const CsData *d, long k, double x)
{
    double stroke = d->v[VR_stroke_m];
    x = x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
    if ((int)d->v[VR_waveform] == WAVEFORM_SINE) {
        double c = cos(M_PI * x);
        return k % 2 == 0 ? stroke * (1.0 - c) / 2.0 : stroke * (1.0 + c) / 2.0;
    }
    return k % 2 == 0 ? stroke * x : stroke * (1.0 - x);
}

/* Advance the internal drive to t_end; every turning point t0 + k T/2 in the step begins a new
 * half-stroke exactly as rft_model.burrow does (move to the end extension, then begin_half). */
static CsStatus advance_internal(Cosim *c, const char *fn, double t_end)
{
    CsData *d = &c->d;
    Burrower *b = &d->bur;
    double half_T = 0.5 * d->v[VR_period_s];
    double tau = t_end - d->t0;
    double tol = TURN_SNAP * half_T + 4.0 * DBL_EPSILON * fabs(tau);
    if (tau / half_T - (double)d->half > (double)MAX_TURNS_PER_STEP) {   /* refused before any change */
        cs_log(c, CS_ERROR, "%s: the communication step crosses more than %ld turning points of the drive "
               "(period_s = %g s); use a shorter step.", fn, MAX_TURNS_PER_STEP, d->v[VR_period_s]);
        return CS_ERROR;
    }
    for (;;) {
        long k = d->half;
        double tp = (double)(k + 1) * half_T;
        if (tau < tp - tol) {
            bur_move_to(b, drive_extension(d, k, (tau - (double)k * half_T) / half_T));
            refresh(d);
            return CS_OK;
        }
        bur_move_to(b, k % 2 == 0 ? d->v[VR_stroke_m] : 0.0);
        int at_end = tau <= tp + tol;
        BurOutputs before;
        if (at_end) bur_outputs(b, &before);
        bur_begin_half(b, k % 2 == 0 ? -1 : +1);
        d->half = k + 1;
        if (at_end) {
            /* at a turning point the outputs are the left limits (the end of the half-stroke that ends
             * here, as burrow() samples them); the cycle that closes here is already counted */
            BurOutputs after;
            bur_outputs(b, &after);
            write_outputs(d, &before);
            write_cycle_outputs(d, &after);
            return CS_OK;
        }
    }
}

static CsStatus advance_external(Cosim *c, double t_cp)
{
    CsData *d = &c->d;
    Burrower *b = &d->bur;
    bur_move_to(b, d->v[VR_actuator_extension_m]);  /* zero-order hold: the input set before the step */
    if (b->has_cyc && !d->had_cyc) {
        d->had_cyc = 1;
        d->cyc_t_start = t_cp;
    }
    if (b->n_cycles != d->cycles_seen) {
        d->cycles_seen = b->n_cycles;
        d->last_cycle_s = t_cp - d->cyc_t_start;
        d->cyc_t_start = t_cp;
    }
    refresh(d);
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
    Burrower *b = &d->bur;
    if (b->external[0]) bur_set_external_force(b, 0, d->v[VR_front_force_input_N]);
    if (b->external[1]) bur_set_external_force(b, 1, d->v[VR_rear_force_input_N]);
    int internal = (int)d->v[VR_drive_mode] == DRIVE_INTERNAL;
    CsStatus s = internal ? advance_internal(c, fn, t + h) : advance_external(c, t);
    if (s != CS_OK) {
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
    if (b->error) {
        cs_log(c, CS_ERROR, "%s: a root finder of the stroke split did not converge at t = %g s.", fn, d->t);
        c->mode = MODE_ERROR;
        return CS_ERROR;
    }
    return CS_OK;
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
