/* The burrower behind the generic co-simulation layer (the hooks of cosim.h): parameters -> design and
 * burrower (the named designs' table rows or the design parameters), the drive (time -> extension with
 * its turning points, or the external extension input), the coupling force inputs, and the outputs.
 * The split of cosim.c (generic FMI plumbing) and model.c follows the Reference FMUs' cosimulation.c /
 * model.c. */
#include "cosim.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* A step may cross at most this many turning points of the internal drive. */
#define MAX_TURNS_PER_STEP 1000000L
/* A communication point this close to a turning point (in half-periods) is on it. */
#define TURN_SNAP 1e-9
/* Dynamic mode: above this fraction of the stable step the step is accepted with a warning (the measured
 * error of R_T there: documentation page, validation/reference-data/hybrid/). */
#define DYN_WARN_FRACTION 0.5

/* A mode switch's item in use: its Integer twin when set (non-zero; importers without Enumerations), else
 * the Enumeration.  v: the variables by value reference. */
static int switch_item(const double *v, unsigned vr_enum, unsigned vr_int)
{
    int i = (int)v[vr_int];
    return i != 0 ? i : (int)v[vr_enum];
}
#define DESIGN_OF(v) switch_item(v, VR_design, VR_design_int)
#define DRIVE_OF(v) switch_item(v, VR_drive_mode, VR_drive_mode_int)
#define WAVEFORM_OF(v) switch_item(v, VR_waveform, VR_waveform_int)
#define COUPLING_OF(v) switch_item(v, VR_coupling_mode, VR_coupling_mode_int)
#define FORCE_LAW_OF(v) switch_item(v, VR_force_law, VR_force_law_int)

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
    d->v[VR_v_front_m_per_s] = o->v_front;
    d->v[VR_v_rear_m_per_s] = o->v_rear;
    d->v[VR_medium_force_front_N] = o->medium_front;
    d->v[VR_medium_force_rear_N] = o->medium_rear;
    d->v[VR_kinetic_energy_J] = o->kinetic;
    d->v[VR_medium_work_J] = o->medium_work;
    d->v[VR_lost_travel_m] = o->lost_travel;
}

static void write_cycle_outputs(CsData *d, const BurOutputs *o)
{
    const ModelState *m = &d->m;
    d->v[VR_translation_ratio] = o->translation_ratio;
    d->v[VR_cycle_count] = (double)o->cycles;
    d->v[VR_cycle_work_J] = o->cycle_work;
    d->v[VR_translation_ratio_paper_window] = o->translation_ratio_paper_window;
    double T = DRIVE_OF(d->v) == DRIVE_INTERNAL ? d->v[VR_period_s] : m->last_cycle_s;
    d->v[VR_mean_power_W] = (o->cycles > 0 && T > 0.0) ? o->cycle_work / T : 0.0;
}

static void refresh(CsData *d)
{
    ModelState *m = &d->m;
    BurOutputs o;
    bur_outputs(&m->bur, &o);
    write_outputs(d, &o);
    write_cycle_outputs(d, &o);
}

BUR_API CsStatus model_exit_init(Cosim *c, const char *fn)
{
    CsData *d = &c->d;
    ModelState *m = &d->m;
    CsStatus status = CS_OK;
    /* the design in use: a named design's table row, or the design parameters as set */
    double v[N_VARS + 1];
    memcpy(v, d->v, sizeof v);
    static const unsigned SWITCHES[][2] = {{VR_design, VR_design_int}, {VR_drive_mode, VR_drive_mode_int},
                                           {VR_waveform, VR_waveform_int}, {VR_coupling_mode, VR_coupling_mode_int},
                                           {VR_force_law, VR_force_law_int}};
    for (size_t i = 0; i < sizeof SWITCHES / sizeof SWITCHES[0]; i++) {   /* the two forms of a switch agree */
        unsigned e = SWITCHES[i][0], n = SWITCHES[i][1];
        if ((int)v[n] != 0 && d->user_set[e] && v[e] != VARS[e].start && v[e] != v[n]) {
            cs_log(c, CS_ERROR, "%s: %s = %d and its Integer form %s = %d select different items; set one of "
                   "them (%s = 0 follows %s).", fn, VARS[e].name, (int)v[e], VARS[n].name, (int)v[n], VARS[n].name,
                   VARS[e].name);
            return CS_ERROR;
        }
    }
    int design = DESIGN_OF(v);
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
    int dynamic = COUPLING_OF(v) == COUPLING_DYNAMIC;
    static const unsigned DYN_PARAMS[] = {VR_pair_mass_kg, VR_actuator_stiffness_N_per_m,
                                          VR_actuator_damping_N_s_per_m, VR_substeps};
    for (size_t i = 0; !dynamic && i < sizeof DYN_PARAMS / sizeof DYN_PARAMS[0]; i++) {
        unsigned vr = DYN_PARAMS[i];
        if (d->user_set[vr] && v[vr] != VARS[vr].start) {
            cs_log(c, CS_WARNING, "%s: %s = %g is not used: coupling_mode is quasi_static (set coupling_mode = "
                   "dynamic to use it).", fn, VARS[vr].name, v[vr]);
            status = CS_WARNING;
        }
    }
    static const unsigned INPUTS[] = {VR_actuator_extension_m, VR_front_force_input_N, VR_rear_force_input_N};
    for (size_t i = 0; i < sizeof INPUTS / sizeof INPUTS[0]; i++) {
        unsigned vr = INPUTS[i];
        const char *why = model_input_ignored(d, vr);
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
    int dem = FORCE_LAW_OF(v) == FORCE_LAW_DEM_CALIBRATED;
    BurDemLaw law = {{v[VR_dem_anchor_c0_N], v[VR_dem_anchor_c1_N]}, {v[VR_dem_penetrate_c0_N], v[VR_dem_penetrate_c1_N]},
                     {v[VR_dem_anchor_d0_m], v[VR_dem_anchor_d_inf_m], v[VR_dem_anchor_lambda_m]},
                     {v[VR_dem_penetrate_d0_m], v[VR_dem_penetrate_d_inf_m], v[VR_dem_penetrate_lambda_m]}};
    if (dem) {
        if (dynamic) {
            cs_log(c, CS_ERROR, "%s: force_law = dem_calibrated is available in the quasi-static coupling mode only "
                   "(set coupling_mode = quasi_static, or force_law = paper for the dynamic mode).", fn);
            return CS_ERROR;
        }
        char unset[512] = "";
        size_t len = 0;
        for (int j = 0; j < N_DEM_PARAMETERS; j++)
            if (!d->user_set[DEM_PARAMETER_VR[j]] && len + 40 < sizeof unset)
                len += (size_t)snprintf(unset + len, sizeof unset - len, "%s%s", len ? ", " : "",
                                        VARS[DEM_PARAMETER_VR[j]].name);
        if (!DEM_CALIBRATION_AVAILABLE && len) {
            cs_log(c, CS_ERROR, "%s: force_law = dem_calibrated needs the DEM calibration, which was not archived "
                   "when this FMU was generated (rft_model/calibration/dem_calibrated.json is missing: build it "
                   "with `make dem-calibration`, then `make fmu`), or all ten dem_* parameters set explicitly "
                   "(not set: %s).", fn, unset);
            return CS_ERROR;
        }
        const char *bad = bur_check_dem_law(&law, buf, sizeof buf);
        if (bad) {
            cs_log(c, CS_ERROR, "%s: %s.", fn, bad);
            return CS_ERROR;
        }
        if (d->user_set[VR_mobilisation_length_m] && v[VR_mobilisation_length_m] != VARS[VR_mobilisation_length_m].start) {
            cs_log(c, CS_WARNING, "%s: mobilisation_length_m = %g is not used: force_law is dem_calibrated (its "
                   "mobilisation is the dem_*_d0_m, d_inf_m, lambda_m parameters).", fn, v[VR_mobilisation_length_m]);
            status = CS_WARNING;
        }
    } else {
        for (int j = 0; j < N_DEM_PARAMETERS; j++) {
            unsigned vr = DEM_PARAMETER_VR[j];
            if (d->user_set[vr] && v[vr] != VARS[vr].start) {
                cs_log(c, CS_WARNING, "%s: %s = %g is not used: force_law is paper (set force_law = dem_calibrated "
                       "to use it).", fn, VARS[vr].name, v[vr]);
                status = CS_WARNING;
            }
        }
    }
    double compliance = v[VR_compliance_n_per_m];
    if (dynamic && compliance != 0.0) {
        cs_log(c, CS_WARNING, "%s: compliance_n_per_m = %g is not used: coupling_mode is dynamic (its actuator "
               "stiffness actuator_stiffness_N_per_m is the series element there).", fn, compliance);
        status = CS_WARNING;
        compliance = 0.0;
    }
    double mobilisation = dem ? 0.0 : v[VR_mobilisation_length_m];
    const char *err = bur_check_design(&des, mobilisation, buf, sizeof buf);
    if (err) {
        cs_log(c, CS_ERROR, "%s: %s.", fn, err);
        return CS_ERROR;
    }
    bur_init(&m->bur, &des, mobilisation, (int)v[VR_orientation],
             v[VR_front_force_external] != 0.0, v[VR_front_force_input_N],
             v[VR_rear_force_external] != 0.0, v[VR_rear_force_input_N]);
    if (dem) bur_set_dem_law(&m->bur, &law);
    bur_set_compliance(&m->bur, compliance);
    if (dynamic)
        bur_dyn_init(&m->bur, v[VR_pair_mass_kg], v[VR_actuator_stiffness_N_per_m],
                     v[VR_actuator_damping_N_s_per_m]);
    m->half = 0;
    m->warned_step = 0;
    m->cycles_seen = 0;
    m->had_cyc = 0;
    m->last_cycle_s = 0.0;
    d->v[VR_stable_step_s] = dynamic ? bur_dyn_stable_step(&m->bur) * v[VR_substeps] : 0.0;
    refresh(d);                          /* t0: at rest, no force yet (rft_model.burrow's first row) */
    if (!dynamic && DRIVE_OF(v) == DRIVE_INTERNAL) {  /* the first half-stroke starts at t0, as burrow() */
        bur_begin_half(&m->bur, +1);
        m->had_cyc = 1;
    }
    if (dynamic)
        cs_log(c, CS_OK, "%s: dynamic coupling mode: pair mass %g kg, actuator k = %g N/m, c = %g N s/m "
               "(omega = %g rad/s, zeta = %g), stable communication step %g s.", fn, v[VR_pair_mass_kg],
               v[VR_actuator_stiffness_N_per_m], v[VR_actuator_damping_N_s_per_m], bur_dyn_omega(&m->bur),
               bur_dyn_zeta(&m->bur), d->v[VR_stable_step_s]);
    cs_log(c, CS_OK, "%s: force law %s%s%s, series compliance %s%g N/m per pair.", fn,
           dem ? "dem_calibrated" : "paper", dem && DEM_CALIBRATION_AVAILABLE ? ", calibration archive digest " : "",
           dem && DEM_CALIBRATION_AVAILABLE ? DEM_CALIBRATION_DIGEST : "", compliance > 0.0 ? "" : "none (rigid), ",
           compliance);
    cs_log(c, CS_OK, "%s: design %s (theta %.4g..%.4g deg), %s drive%s, front pair %s, rear pair %s.", fn,
           design == DESIGN_PARAMETERS ? "from the design parameters" : PRESET_NAMES[design - 1],
           des.theta_min_rad * 180.0 / M_PI, des.theta_max_rad * 180.0 / M_PI,
           DRIVE_OF(v) == DRIVE_INTERNAL ? "internal" : "external",
           DRIVE_OF(v) != DRIVE_INTERNAL ? ""
               : WAVEFORM_OF(v) == WAVEFORM_SINE ? " (sine)" : " (triangle)",
           v[VR_front_force_external] != 0.0 ? "external force" : "RFT",
           v[VR_rear_force_external] != 0.0 ? "external force" : "RFT");
    return status;
}

/* ---- the drive ---------------------------------------------------------------------------------- */
/* internal drive: extension at fraction x in [0, 1] of half-stroke k (k even: extension) */
static double drive_extension(const CsData *d, long k, double x)
{
    double stroke = d->v[VR_stroke_m];
    x = x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
    if (WAVEFORM_OF(d->v) == WAVEFORM_SINE) {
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
    ModelState *m = &d->m;
    Burrower *b = &m->bur;
    double half_T = 0.5 * d->v[VR_period_s];
    double tau = t_end - d->t0;
    double tol = TURN_SNAP * half_T + 4.0 * DBL_EPSILON * fabs(tau);
    if (tau / half_T - (double)m->half > (double)MAX_TURNS_PER_STEP) {   /* refused before any change */
        cs_log(c, CS_ERROR, "%s: the communication step crosses more than %ld turning points of the drive "
               "(period_s = %g s); use a shorter step.", fn, MAX_TURNS_PER_STEP, d->v[VR_period_s]);
        return CS_ERROR;
    }
    for (;;) {
        long k = m->half;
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
        m->half = k + 1;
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
    ModelState *m = &d->m;
    Burrower *b = &m->bur;
    bur_move_to(b, d->v[VR_actuator_extension_m]);  /* zero-order hold: the input set before the step */
    if (b->has_cyc && !m->had_cyc) {
        m->had_cyc = 1;
        m->cyc_t_start = t_cp;
    }
    if (b->n_cycles != m->cycles_seen) {
        m->cycles_seen = b->n_cycles;
        m->last_cycle_s = t_cp - m->cyc_t_start;
        m->cyc_t_start = t_cp;
    }
    refresh(d);
    return CS_OK;
}


/* internal drive: the commanded extension at tau = t - t0 */
static double drive_at(const CsData *d, double tau)
{
    double half_T = 0.5 * d->v[VR_period_s];
    double q = tau / half_T;
    long k = (long)floor(q + TURN_SNAP);
    if (k < 0) k = 0;
    return drive_extension(d, k, q - (double)k);
}

/* Dynamic mode: substeps semi-implicit Euler steps over [t, t + h]; the force inputs held over the step, the
 * internal drive sampled at every substep, the external extension ramped linearly from its last value. */
static CsStatus advance_dynamic(Cosim *c, const char *fn, double t, double h)
{
    CsData *d = &c->d;
    ModelState *m = &d->m;
    Burrower *b = &m->bur;
    int n = (int)d->v[VR_substeps];
    double hs = h / n, stable = bur_dyn_stable_step(b);
    if (hs > stable) {                                    /* refused before any change */
        cs_log(c, CS_ERROR, "%s: the step h = %g s (%d substeps of %g s) is past the stable step of the dynamic "
               "mode, %g s per substep (h omega < 2 (sqrt(1 + zeta^2) - zeta), omega = sqrt(2 k / m) = %g rad/s, "
               "zeta = %g): use h <= %g s, more substeps, or a softer actuator.", fn, h, n, hs, stable,
               bur_dyn_omega(b), bur_dyn_zeta(b), stable * n);
        return CS_ERROR;
    }
    CsStatus status = CS_OK;
    if (hs > DYN_WARN_FRACTION * stable && !m->warned_step) {
        cs_log(c, CS_WARNING, "%s: the step h = %g s (%d substeps) is above %g of the stable step %g s of the "
               "dynamic mode: stable, but its error grows (see the documentation's step-size advice).", fn, h, n,
               DYN_WARN_FRACTION, stable * n);
        m->warned_step = 1;
        status = CS_WARNING;
    }
    double F_ext[2] = {d->v[VR_front_force_input_N], d->v[VR_rear_force_input_N]};
    int internal = DRIVE_OF(d->v) == DRIVE_INTERNAL;
    double e0 = b->dyn.e, e1 = d->v[VR_actuator_extension_m];
    for (int j = 1; j <= n; j++) {
        double e = internal ? drive_at(d, t + j * hs - d->t0) : e0 + (e1 - e0) * (double)j / n;
        bur_dyn_step(b, hs, e, F_ext);
    }
    if (internal) {                     /* a step ending on a start of extension closes the cycle there */
        double q = (t + h - d->t0) / d->v[VR_period_s];
        if (q >= 1.0 - TURN_SNAP && fabs(q - floor(q + 0.5)) <= TURN_SNAP) bur_dyn_cycle_start(b);
    }
    if (!internal) {
        if (b->has_cyc && !m->had_cyc) {
            m->had_cyc = 1;
            m->cyc_t_start = t;
        }
        if (b->n_cycles != m->cycles_seen) {
            m->cycles_seen = b->n_cycles;
            m->last_cycle_s = t - m->cyc_t_start;
            m->cyc_t_start = t;
        }
    }
    refresh(d);
    return status;
}

BUR_API CsStatus model_do_step(Cosim *c, const char *fn, double t, double h)
{
    CsData *d = &c->d;
    Burrower *b = &d->m.bur;
    if (b->dyn.on) {
        CsStatus s = advance_dynamic(c, fn, t, h);
        if (s != CS_ERROR && b->error) {
            cs_log(c, CS_ERROR, "%s: a root finder of the half-stroke laws did not converge at t = %g s.", fn, t + h);
            return CS_ERROR;
        }
        return s;
    }
    if (b->external[0]) bur_set_external_force(b, 0, d->v[VR_front_force_input_N]);
    if (b->external[1]) bur_set_external_force(b, 1, d->v[VR_rear_force_input_N]);
    int internal = DRIVE_OF(d->v) == DRIVE_INTERNAL;
    CsStatus s = internal ? advance_internal(c, fn, t + h) : advance_external(c, t);
    if (s != CS_OK) return s;
    if (b->error) {
        cs_log(c, CS_ERROR, "%s: a root finder of the stroke split did not converge at t = %g s.", fn, t + h);
        return CS_ERROR;
    }
    return CS_OK;
}

BUR_API const char *model_refuse_value(unsigned vr, double value)
{
    if (vr == VR_orientation && value == 0.0) return "orientation must be +1 or -1";
    return NULL;
}

/* ---- hooks of cosim.h ---------------------------------------------------------------------------- */
BUR_API const char *model_input_ignored(const CsData *d, unsigned vr)
{
    if (vr == VR_actuator_extension_m && DRIVE_OF(d->v) != DRIVE_EXTERNAL)
        return "drive_mode is internal (the FMU drives the actuator; set drive_mode = external to use it)";
    if (vr == VR_front_force_input_N && d->v[VR_front_force_external] == 0.0)
        return "front_force_external is false (the front pair's resistance is RFT; set it true to use the input)";
    if (vr == VR_rear_force_input_N && d->v[VR_rear_force_external] == 0.0)
        return "rear_force_external is false (the rear pair's resistance is RFT; set it true to use the input)";
    return NULL;
}

