/* The quasi-static two-pair burrower: physics only, no FMI types.
 *
 * A C port of rft_model (the project's Python reference): kinematics.py (hysteretic foot angle),
 * forces.py (RFT stage forces, Eq. 2-5), locomotion.py (RftHalfStroke, split, Burrower).
 * Kim, Treers, Huh, Stuart, Front. Robot. AI 10:1214160 (2023), Sec. 3.3.1.  SI units: m, rad, N, J.
 *
 * Every struct here is plain data without pointers, so a whole Burrower can be copied with memcpy
 * (the FMU state and its serialisation rely on it).
 */
#ifndef BURROWER_H
#define BURROWER_H

#include <math.h>

#include "rft_constants.h"

/* Linkage of the FMU's internal functions: external by default; the one-translation-unit builds
 * (static_fmi2.c, static_fmi3.c) define it as static, so that several FMUs, each compiled with its own
 * FMI2_FUNCTION_PREFIX / FMI3_FUNCTION_PREFIX, link into one program without clashing. */
#ifndef BUR_API
#define BUR_API
#endif
/* math.h constants that strict C modes leave out, for every source of the FMU */
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#ifndef M_E
#define M_E 2.7182818284590452354
#endif

/* One foot design, as rft_model.designs.FootDesign (the fields the physics uses). */
typedef struct {
    double theta_max_rad, theta_min_rad;
    double l_m, h_m, w_c_m, depth_m, zeta;
    double opening_distance_m, closing_distance_m;
    int use_fitted;         /* 1: O and C below are used; 0: calibrated from the distances */
    double O[3];            /* opening law O1 rad/m^2, O2 rad/m, O3 rad */
    double C[4];            /* closing law C1 rad, C2 1/m, C3 rad, C4 1/m */
} BurDesign;

/* Foot kinematics (FootKinematics). */
typedef struct {
    double theta_min, theta_max, O[3], C[4], theta_sat;
} BurKin;

/* RFT stage forces of a pair with its intruder (StageForces). */
typedef struct {
    double k_N_per_m;       /* alpha_x z h */
    double plate_N;         /* alpha_x z l h */
    double intruder_N;      /* alpha_x z h w_c */
    double l_m, w_c_m;
} BurForces;

typedef struct {
    double theta;
    int last_dir;           /* +1 / -1: direction of its last motion, 0: never moved */
    double s_since_rev;     /* displacement since its last reversal, m (mobilisation) */
    double K;               /* mobilisation slope set at that reversal, N/m */
} BurPair;

enum { BUR_ANCHOR = 0, BUR_PENETRATE = 1 };
enum { BUR_LAW_RFT = 0, BUR_LAW_EXTERNAL = 1, BUR_LAW_DEM = 2 };

/* The DEM-calibrated law's constants (rft_model.dem_law.DemLawParameters), SI: per side the steady force
 * R(theta) = c0 + c1 sin(theta), N, and the mobilisation length d(s_prev) = d_0 + (d_inf - d_0)
 * (1 - exp(-s_prev / lambda)), m. */
typedef struct {
    double anchor_N[2], penetrate_N[2];   /* c0, c1 */
    double anchor_m[3], penetrate_m[3];   /* d_0, d_inf, lambda */
} BurDemLaw;

/* Nodes of the DEM law's half-stroke table: the grid of rft_model.dem_law plus at most two kinks. */
#define BUR_TAB_MAX (DEM_GRID_NODES + DEM_TAIL_NODES + 2)

/* One pair's resistance law along one half-stroke (RftHalfStroke, or the external-force law). */
typedef struct {
    int kind, mode, direction, mob;
    double theta0, x0;      /* start angle; its abscissa on the active law (cached) */
    double s0, K;           /* mobilisation: displacement since reversal at the start, slope */
    double s_sat, cap, s_cap;
    int n_kinks;
    double kinks[3];
    /* the DEM law (kind BUR_LAW_DEM): r(s) tabulated once at the half-stroke's start (TabulatedHalfStroke):
     * nodes, values, running maximum, work integral */
    int n_tab;
    double tab_s[BUR_TAB_MAX], tab_r[BUR_TAB_MAX], tab_M[BUR_TAB_MAX], tab_W[BUR_TAB_MAX];
} BurHalf;

/* The dynamic coupling mode (bur_dyn_init / bur_dyn_step): each pair a body of mass m, the actuator a
 * PD element F_a = k (e - (x_f - x_r)) + c (de/dt - (v_f - v_r)) between them tracking the commanded
 * extension e; each pair's medium force is the external input (signed, +x) or its RFT resistance as a
 * rigid-plastic (Coulomb-like) force with the half-stroke laws above.  One semi-implicit (symplectic)
 * Euler step per call: v' = v + h (F_a,pair + F_medium) / m, x' = x + h v'. */
typedef struct {
    int on;
    double m_kg, k_N_per_m, c_N_s_per_m;
    double x[2], v[2];      /* pair positions (0 at the start) and velocities, m, m/s (0 front, 1 rear) */
    double e;               /* commanded extension now, m */
    double Fa;              /* actuator force over the last step, N (pushes the front +x, the rear -x) */
    double Fm[2];           /* medium force on each pair over the last step, N, signed along +x */
    int dir[2];             /* direction of the open half-stroke law of an RFT pair (0: none open) */
    double s[2];            /* its displacement along that law, m */
    double W_act, W_med[2]; /* work of the actuator on the pairs; work absorbed by each pair's medium, J */
    int cmd_sign;           /* sign of the last change of the commanded extension */
} BurDyn;

typedef struct {
    /* fixed by bur_init */
    BurKin kin;
    BurForces F;
    double d_m;             /* mobilisation length, m (0 = off) */
    int orientation;        /* +1 / -1 */
    int external[2];        /* per pair (0 front, 1 rear): 1 = resistance is the external force */
    double F_ext[2];        /* the external force magnitudes now in use, N */
    int law;                /* BUR_LAW_RFT (the paper's, default) or BUR_LAW_DEM (bur_set_dem_law) */
    BurDemLaw dem;
    double k_s;             /* series spring of the two pairs' compliances, k / 2, N/m (0: rigid) */
    double F_start;         /* the spring's force at the start of the half-stroke, in its sense, N */
    /* state */
    BurPair front, rear;
    double ext;             /* actuator extension, m */
    int sign;               /* +1 extending, -1 contracting, 0 not yet moved */
    int started;            /* a half-stroke has begun (rft_model: hf is not None) */
    BurHalf hf, hr;
    double u, sf, sr, force;
    double xf0, xr0, work0;
    /* cycles: the last complete one, and the running one */
    long n_cycles;
    double last_disp_m, last_stroke_m, last_work_J;
    int has_cyc;
    double cyc_x0, cyc_w0, cyc_lo, cyc_hi;
    /* the paper's cycle window from rest (locomotion.paper_window): sums over cycles 1..PAPER_WINDOW_CYCLES */
    double pw_disp_m, pw_stroke_m;
    int error;              /* a root finder failed (should not happen); outputs are then invalid */
    BurDyn dyn;             /* the dynamic coupling mode (bur_dyn_*); unused in the quasi-static mode */
} Burrower;

typedef struct {
    double x_front, x_rear, x_body, theta_front, theta_rear, force_front, force_rear, actuator_force;
    double ext, work, translation_ratio, cycle_work;
    double translation_ratio_paper_window;  /* mean R_T of the cycles from rest in the paper's window so far */
    long cycles;
    /* signed medium forces (+x) and velocities; the dynamic mode's energies and lost travel */
    double medium_front, medium_rear, v_front, v_rear, kinetic, medium_work, lost_travel;
} BurOutputs;

/* Checks a design; returns NULL if usable, else a sentence naming the offending quantity (into buf). */
BUR_API const char *bur_check_design(const BurDesign *d, double mobilisation_m, char *buf, int len);
/* Sets up a burrower at rest (both pairs closed at theta_min, extension 0). Call bur_check_design first. */
BUR_API void bur_init(Burrower *b, const BurDesign *d, double mobilisation_m, int orientation,
              int front_external, double front_force_N, int rear_external, double rear_force_N);
/* The DEM-calibrated law for both pairs' internal resistance (after bur_init; bur_check_dem_law first). */
BUR_API const char *bur_check_dem_law(const BurDemLaw *p, char *buf, int len);
BUR_API void bur_set_dem_law(Burrower *b, const BurDemLaw *p);
/* A series compliance of compliance_n_per_m (N/m) behind each pair (after bur_init; 0: rigid). */
BUR_API void bur_set_compliance(Burrower *b, double compliance_n_per_m);
BUR_API void bur_begin_half(Burrower *b, int sign);
BUR_API void bur_move_to(Burrower *b, double ext_m);
/* Changes an external force (pair 0 front, 1 rear); a running half-stroke is closed and reopened. */
BUR_API void bur_set_external_force(Burrower *b, int pair, double force_N);
BUR_API void bur_outputs(const Burrower *b, BurOutputs *o);

/* The dynamic mode: call after bur_init (with the same external flags); masses and PD law of BurDyn. */
BUR_API void bur_dyn_init(Burrower *b, double pair_mass_kg, double stiffness_N_per_m, double damping_N_s_per_m);
/* One step of h seconds to the commanded extension e_next; F_ext: each external pair's medium force, N,
 * signed along +x (ignored for RFT pairs). */
BUR_API void bur_dyn_step(Burrower *b, double h, double e_next, const double F_ext[2]);
/* A cycle begins here (cycles run from one start of extension to the next): closes the running one.  Called
 * by bur_dyn_step when the command turns to extension, or by the drive at its turning point t0 + k period. */
BUR_API void bur_dyn_cycle_start(Burrower *b);
/* omega = sqrt(k (1/m_f + 1/m_r)) of the actuator between two free pairs, its damping ratio, and the
 * largest stable step of the scheme, h omega < 2 (sqrt(1 + zeta^2) - zeta) */
BUR_API double bur_dyn_omega(const Burrower *b);
BUR_API double bur_dyn_zeta(const Burrower *b);
BUR_API double bur_dyn_stable_step(const Burrower *b);

/* pieces exposed for tests of the stage forces */
BUR_API double bur_pair_anchor(const BurForces *F, double theta);
BUR_API double bur_pair_penetrate(const BurForces *F, double theta);

#endif
