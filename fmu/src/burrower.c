/* The quasi-static two-pair burrower: a faithful C port of rft_model (see burrower.h).
 * Paper: Kim, Treers, Huh, Stuart, Front. Robot. AI 10:1214160 (2023); equations and sections are the paper's.
 * Every branch mirrors the Python line it ports, including Python's min/max (which return the first
 * argument unless the second is strictly smaller/larger) and NumPy's NaN-propagating minimum/maximum.
 */
#include "burrower.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rft_constants.h"

/* glibc 2.29 gave exp and log new symbol versions; binding the x86_64 baseline ones (same results for
 * finite arguments) lets the library load on glibc 2.17 and later */
#if defined(__GLIBC__) && defined(__x86_64__) && defined(__ELF__)
__asm__(".symver exp,exp@GLIBC_2.2.5");
__asm__(".symver log,log@GLIBC_2.2.5");
#endif

/* Python builtins min(a, b) / max(a, b) */
static double py_min(double a, double b) { return (b < a) ? b : a; }
static double py_max(double a, double b) { return (b > a) ? b : a; }
/* numpy.minimum / numpy.maximum: NaN propagates */
static double np_min(double a, double b) { return (isnan(a) || isnan(b)) ? NAN : (a < b ? a : b); }
static double np_max(double a, double b) { return (isnan(a) || isnan(b)) ? NAN : (a > b ? a : b); }
static double np_clip01(double v) { return isnan(v) ? v : (v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v)); }

/* ---- Brent's bracketed root (the classic algorithm, as scipy.optimize.brentq) ------------------ */
typedef double (*RootFn)(double, void *);

static double brent(RootFn f, double xa, double xb, void *ctx, int *err)
{
    double xpre = xa, xcur = xb, xblk = 0.0, fblk = 0.0, spre = 0.0, scur = 0.0;
    double fpre = f(xpre, ctx), fcur = f(xcur, ctx);
    if (fpre == 0.0) return xpre;
    if (fcur == 0.0) return xcur;
    if (signbit(fpre) == signbit(fcur)) { *err = 1; return xcur; }
    for (int i = 0; i < ROOT_MAXITER; i++) {
        if (fpre != 0.0 && fcur != 0.0 && signbit(fpre) != signbit(fcur)) {
            xblk = xpre; fblk = fpre; spre = scur = xcur - xpre;
        }
        if (fabs(fblk) < fabs(fcur)) {          /* keep the best estimate in xcur */
            xpre = xcur; xcur = xblk; xblk = xpre;
            fpre = fcur; fcur = fblk; fblk = fpre;
        }
        double delta = (ROOT_XTOL + ROOT_RTOL * fabs(xcur)) / 2.0;
        double sbis = (xblk - xcur) / 2.0;
        if (fcur == 0.0 || fabs(sbis) < delta) return xcur;
        if (fabs(spre) > delta && fabs(fcur) < fabs(fpre)) {
            double stry;
            if (xpre == xblk) {                 /* secant */
                stry = -fcur * (xcur - xpre) / (fcur - fpre);
            } else {                            /* inverse quadratic */
                double dpre = (fpre - fcur) / (xpre - xcur);
                double dblk = (fblk - fcur) / (xblk - xcur);
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre));
            }
            double lim = fabs(spre) < 3.0 * fabs(sbis) - delta ? fabs(spre) : 3.0 * fabs(sbis) - delta;
            if (2.0 * fabs(stry) < lim) { spre = scur; scur = stry; }
            else { spre = sbis; scur = sbis; }
        } else {
            spre = sbis; scur = sbis;
        }
        xpre = xcur; fpre = fcur;
        xcur += fabs(scur) > delta ? scur : (sbis > 0.0 ? delta : -delta);
        fcur = f(xcur, ctx);
    }
    *err = 1;
    return xcur;
}

/* ---- media (Sec. 3.3.1): Treers et al. 2021 f_1, f_23 ------------------------------------------ */
/* |F~1| / |F~23| = A4 / B4, the ratio in the paper's F^_1 */
#define F1_OVER_F23 (TREERS_A[3] / TREERS_B[3])

static double f_1(double v_t)
{
    double v = np_clip01(v_t);
    return TREERS_A[0] * (tanh(TREERS_A[1] * v - TREERS_A[2]) + tanh(TREERS_A[2])) / TREERS_A[3];
}

/* v_n clamped to [0, 1]: atanh's argument B2 v_n - B3 stays inside [-0.974, 0.638] */
static double f_23(double v_n)
{
    double v = np_clip01(v_n);
    return TREERS_B[0] * (atanh(TREERS_B[1] * v - TREERS_B[2]) + atanh(TREERS_B[2])) / TREERS_B[3];
}

/* ---- stage forces (forces.py; angle convention: docs/references.md) ----------------------- */
BUR_API double bur_pair_anchor(const BurForces *F, double theta)
{
    /* RF_1, Eq. 2 (RF_2, Eq. 3, at theta_max): 2 alpha_x z h l sin(theta) + alpha_x z h w_c */
    return 2.0 * (F->k_N_per_m * F->l_m * sin(theta)) + F->intruder_N;
}

BUR_API double bur_pair_penetrate(const BurForces *F, double theta)
{
    /* RF_3, Eq. 4 (RF_4, Eq. 5, at theta_min): per plate F^_1(cos th) cos th + F^_23(sin th) sin th */
    double c = cos(theta), s = sin(theta);
    return 2.0 * (F->plate_N * (F1_OVER_F23 * f_1(c) * c + f_23(s) * s)) + F->intruder_N;
}

static double pair_anchor_inverse(const BurForces *F, double force_N)
{
    double sin_th = (force_N / F->k_N_per_m - F->w_c_m) / (2.0 * F->l_m);
    return asin(py_min(1.0, py_max(0.0, sin_th)));
}

/* ---- kinematics (kinematics.py, Sec. 3.3.1) --------------------------------------------------- */
static double theta_open(const BurKin *k, double x)
{
    return np_min(k->theta_sat, k->O[0] * x * x + k->O[1] * x + k->O[2]);
}

static double x_open(const BurKin *k, double theta)
{
    double dth = theta - k->O[2];
    double disc = np_max(k->O[1] * k->O[1] + 4.0 * k->O[0] * dth, 0.0);
    return 2.0 * dth / (k->O[1] + sqrt(disc));
}

static double closing_raw(const BurKin *k, double x)
{
    return k->C[0] * exp(k->C[1] * x) + k->C[2] * exp(k->C[3] * x);
}

static double theta_close(const BurKin *k, double x) { return np_max(k->theta_min, closing_raw(k, x)); }

typedef struct { const BurKin *k; double theta; } CloseCtx;
static double close_residual(double x, void *p)
{
    const CloseCtx *c = p;
    return closing_raw(c->k, x) - c->theta;
}

/* inverse of the closing law above theta_min: analytic when C4 = 0, else bracketed */
static double x_close(const BurKin *k, double theta, int *err)
{
    if (k->C[3] == 0.0) {
        if (k->C[1] == 0.0 || theta - k->C[2] <= 0.0 || k->C[0] == 0.0) return INFINITY;
        return log((theta - k->C[2]) / k->C[0]) / k->C[1];
    }
    CloseCtx c = {k, theta};
    double lo = 0.0, hi = 0.0, step = 0.01;
    while (close_residual(lo, &c) < 0.0) {
        lo -= step; step *= 2.0;
        if (step > 1e6) return -INFINITY;
    }
    step = 0.01;
    while (close_residual(hi, &c) > 0.0) {
        hi += step; step *= 2.0;
        if (step > 1e6) return INFINITY;
    }
    if (lo == hi) return lo;
    return brent(close_residual, lo, hi, &c, err);
}

/* ---- one pair over one half-stroke (RftHalfStroke, or the external-force law) ------------------ */
static double R(const Burrower *b, const BurHalf *h, double theta)
{
    return h->mode == BUR_ANCHOR ? bur_pair_anchor(&b->F, theta) : bur_pair_penetrate(&b->F, theta);
}

static double theta_at(const Burrower *b, const BurHalf *h, double s)
{
    const BurKin *k = &b->kin;
    if (h->kind == BUR_LAW_EXTERNAL) return h->theta0;
    if (h->mode == BUR_ANCHOR) {                      /* kin.opened */
        if (h->theta0 >= k->theta_sat) return h->theta0;
        return theta_open(k, h->x0 + s);
    }
    if (h->theta0 <= k->theta_min) return k->theta_min; /* kin.closed */
    if (!isfinite(h->x0)) return py_max(h->theta0, k->theta_min);
    return np_min(h->theta0, theta_close(k, h->x0 + s));
}

/* the DEM law's table (below) */
static double dem_force(const BurHalf *h, double s);
static double dem_envelope(const BurHalf *h, double s);
static double dem_s_of_force(const BurHalf *h, double F);
static double dem_work(const BurHalf *h, double s);

static double half_force(const Burrower *b, const BurHalf *h, double s)
{
    if (h->kind == BUR_LAW_EXTERNAL) return h->cap;
    if (h->kind == BUR_LAW_DEM) return dem_force(h, s);
    double r = R(b, h, theta_at(b, h, s));
    if (h->mob) r = py_min(r, h->K * (h->s0 + s));
    return r;
}

/* running maximum of the resistance over [0, s], for s <= s_cap */
static double envelope(const Burrower *b, const BurHalf *h, double s)
{
    if (h->kind == BUR_LAW_EXTERNAL) return h->cap;
    if (h->kind == BUR_LAW_DEM) return dem_envelope(h, s);
    if (h->mode == BUR_ANCHOR) return half_force(b, h, s);   /* non-decreasing */
    return h->mob ? h->K * (h->s0 + s) : h->cap;
}

/* displacement at which the envelope first exceeds F (F <= cap; at the cap, the left limit) */
static double s_of_force(const Burrower *b, const BurHalf *h, double F, int at_cap)
{
    if (h->kind == BUR_LAW_EXTERNAL) return 0.0;
    if (h->kind == BUR_LAW_DEM) return dem_s_of_force(h, F);
    if (h->mode == BUR_PENETRATE) return h->mob ? py_max(0.0, F / h->K - h->s0) : 0.0;
    double s_R;
    if (at_cap || F >= h->cap) {
        s_R = h->s_sat;
    } else {
        double th_F = pair_anchor_inverse(&b->F, F);
        s_R = th_F > h->theta0 ? py_min(h->s_sat, x_open(&b->kin, th_F) - h->x0) : 0.0;
    }
    if (h->mob) s_R = py_max(s_R, F / h->K - h->s0);
    return py_max(0.0, s_R);
}

typedef struct { const Burrower *b; const BurHalf *h; } RampCtx;
static double ramp_residual(double s, void *p)   /* K (s0 + s) - R(theta(s)) */
{
    const RampCtx *c = p;
    return c->h->K * (c->h->s0 + s) - R(c->b, c->h, theta_at(c->b, c->h, s));
}

static void add_kink(BurHalf *h, double k)
{
    if (!(0.0 < k && k < INFINITY)) return;
    int i = h->n_kinks++;
    while (i > 0 && h->kinks[i - 1] > k) { h->kinks[i] = h->kinks[i - 1]; i--; }
    h->kinks[i] = k;
}

/* ---- the DEM-calibrated law (rft_model.dem_law.TabulatedHalfStroke) ----------------------------- */
/* R_side(theta) = max(0, c0 + c1 sin(theta)) (DemLawParameters.steady) */
static double dem_steady(const Burrower *b, int mode, double theta)
{
    const double *c = mode == BUR_ANCHOR ? b->dem.anchor_N : b->dem.penetrate_N;
    return np_max(0.0, c[0] + c[1] * sin(theta));
}

static double dem_R(const Burrower *b, const BurHalf *h, double s)
{
    return dem_steady(b, h->mode, theta_at(b, h, s));
}

/* index i of the table segment [s_i, s_i+1] holding s: searchsorted(s_n, s, "right") - 1, clipped */
static int dem_seg(const BurHalf *h, double s)
{
    int lo = 0, hi = h->n_tab;                /* count of nodes <= s, by bisection */
    while (lo < hi) {
        int mid = lo + (hi - lo) / 2;
        if (h->tab_s[mid] <= s) lo = mid + 1; else hi = mid;
    }
    int i = lo - 1;
    if (i > h->n_tab - 2) i = h->n_tab - 2;
    return i < 0 ? 0 : i;
}

static double dem_force(const BurHalf *h, double s)
{
    int n = h->n_tab;
    if (s >= h->tab_s[n - 1]) return h->tab_r[n - 1];
    int i = dem_seg(h, s);
    double t = (s - h->tab_s[i]) / (h->tab_s[i + 1] - h->tab_s[i]);
    return h->tab_r[i] + t * (h->tab_r[i + 1] - h->tab_r[i]);
}

static double dem_envelope(const BurHalf *h, double s)
{
    if (s >= h->tab_s[h->n_tab - 1]) return h->cap;
    int i = dem_seg(h, s);
    return py_max(h->tab_M[i], dem_force(h, s));
}

static double dem_s_of_force(const BurHalf *h, double F)
{
    F = py_min(F, h->cap);
    int lo = 0, hi = h->n_tab;                /* searchsorted(M_n, F, "left"): count of M < F */
    while (lo < hi) {
        int mid = lo + (hi - lo) / 2;
        if (h->tab_M[mid] < F) lo = mid + 1; else hi = mid;
    }
    int j = lo;
    if (j == 0) return 0.0;
    double r0 = h->tab_r[j - 1], r1 = h->tab_r[j];
    double t = r1 > r0 ? (F - r0) / (r1 - r0) : 1.0;
    return h->tab_s[j - 1] + py_min(1.0, py_max(0.0, t)) * (h->tab_s[j] - h->tab_s[j - 1]);
}

static double dem_work(const BurHalf *h, double s)
{
    int n = h->n_tab;
    if (s <= 0.0) return 0.0;
    if (s >= h->tab_s[n - 1]) return h->tab_W[n - 1] + h->tab_r[n - 1] * (s - h->tab_s[n - 1]);
    int i = dem_seg(h, s);
    return h->tab_W[i] + 0.5 * (s - h->tab_s[i]) * (h->tab_r[i] + dem_force(h, s));
}

static double dem_ramp_residual(double s, void *p)   /* K (s0 + s) - R(s) */
{
    const RampCtx *c = p;
    return c->h->K * (c->h->s0 + s) - dem_R(c->b, c->h, s);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* numpy.linspace(start, stop, num) into out: start + i (stop - start) / (num - 1), the last one stop */
static void linspace(double *out, double start, double stop, int num)
{
    double delta = stop - start, step = delta / (double)(num - 1);
    for (int i = 0; i < num; i++)
        out[i] = step == 0.0 ? ((double)i / (double)(num - 1)) * delta + start : (double)i * step + start;
    out[num - 1] = stop;
}

/* The table of r(s) over this half-stroke: the same nodes (grid and kinks) as rft_model.dem_law. */
static void dem_start(Burrower *b, BurHalf *h, const BurPair *st, int *err)
{
    const BurKin *k = &b->kin;
    const double th0 = h->theta0;
    double s_kin;
    h->kind = BUR_LAW_DEM;
    if (h->mode == BUR_ANCHOR) {
        s_kin = th0 < k->theta_sat ? x_open(k, k->theta_sat) - x_open(k, th0) : 0.0;
    } else {                                  /* where the closing angle has crept to its limit */
        s_kin = 0.01;
        while (s_kin < 10.0 && theta_at(b, h, s_kin) - theta_at(b, h, 2.0 * s_kin) > 1e-12) s_kin *= 2.0;
    }
    if (st->last_dir != h->direction) {       /* a reversal (or the first motion): mobilise afresh */
        const double *m = h->mode == BUR_ANCHOR ? b->dem.anchor_m : b->dem.penetrate_m;
        double d = m[0] + (m[1] - m[0]) * (1.0 - exp(-py_max(0.0, st->s_since_rev) / m[2]));
        h->s0 = 0.0;
        h->K = d > 0.0 ? dem_steady(b, h->mode, th0) / d : INFINITY;
    } else {
        h->s0 = st->s_since_rev;
        h->K = st->K;
    }
    double kinks[2];
    int nk = 0;
    if (h->mode == BUR_ANCHOR && s_kin > 0.0) kinks[nk++] = s_kin;   /* saturation */
    double s_main = py_max(s_kin, 1e-3);
    if (isfinite(h->K) && h->K > 0.0) {
        double r_hi = py_max(dem_R(b, h, 0.0), dem_R(b, h, s_kin));
        double s_ramp = py_max(0.0, r_hi / h->K - h->s0);
        RampCtx c = {b, h};
        if (s_ramp > 0.0 && dem_ramp_residual(0.0, &c) < 0.0 && 0.0 < dem_ramp_residual(s_ramp, &c))
            kinks[nk++] = brent(dem_ramp_residual, 0.0, s_ramp, &c, err);
        s_main = py_max(s_main, s_ramp);
    }
    double kmax = 0.0;
    for (int i = 0; i < nk; i++) kmax = py_max(kmax, kinks[i]);
    double s_a = py_max(py_max(DEM_DENSE_TO_M, h->mode == BUR_ANCHOR ? s_main : 0.0), kmax + 0.01);
    s_a = py_min(s_main, s_a);
    double *s = h->tab_s;
    linspace(s, 0.0, s_a, DEM_GRID_NODES);
    linspace(s + DEM_GRID_NODES, s_a, s_main, DEM_TAIL_NODES);
    int n = DEM_GRID_NODES + DEM_TAIL_NODES;
    for (int i = 0; i < nk; i++) s[n++] = kinks[i];
    qsort(s, (size_t)n, sizeof *s, cmp_double);      /* numpy.unique: sorted, exact duplicates dropped */
    int m = 1;
    for (int i = 1; i < n; i++)
        if (s[i] != s[m - 1]) s[m++] = s[i];
    h->n_tab = m;
    int finite_K = isfinite(h->K);
    for (int i = 0; i < m; i++) {
        double r = dem_R(b, h, s[i]);
        if (finite_K) r = np_min(r, h->K * (h->s0 + s[i]));
        h->tab_r[i] = r;
        h->tab_M[i] = i ? np_max(h->tab_M[i - 1], r) : r;
        h->tab_W[i] = i ? h->tab_W[i - 1] + 0.5 * (s[i] - s[i - 1]) * (r + h->tab_r[i - 1]) : 0.0;
    }
    h->cap = h->tab_M[m - 1];
    h->s_cap = dem_s_of_force(h, h->cap);
    h->n_kinks = 0;
    for (int i = 0; i < nk; i++) add_kink(h, kinks[i]);
}


/* displacements where r(s) has a kink (RftHalfStroke._kinks), so that the work integral splits there */
static void find_kinks(Burrower *b, BurHalf *h)
{
    const BurKin *k = &b->kin;
    RampCtx c = {b, h};
    int err = 0;
    h->n_kinks = 0;
    if (h->mode == BUR_ANCHOR) {
        add_kink(h, h->s_sat);
        if (h->mob) {
            double hi = py_max(h->s_cap, 1e-12);
            if (ramp_residual(0.0, &c) < 0.0 && 0.0 < ramp_residual(hi, &c))
                add_kink(h, brent(ramp_residual, 0.0, hi, &c, &err));
        }
    } else {
        if (h->mob) add_kink(h, h->s_cap);
        double x0 = h->theta0 > k->theta_min ? x_close(k, h->theta0, &err) : INFINITY;
        double x_min = k->C[3] != 0.0 ? x_close(k, k->theta_min + 0.0, &err) : INFINITY;
        if (isfinite(x0) && isfinite(x_min)) add_kink(h, x_min - x0);
    }
    if (err) b->error = 1;
}

static void half_start(Burrower *b, BurHalf *h, const BurPair *st, int direction, int pair)
{
    const BurKin *k = &b->kin;
    int err = 0;
    memset(h, 0, sizeof *h);
    h->direction = direction;
    h->mode = direction * b->orientation > 0 ? BUR_PENETRATE : BUR_ANCHOR;
    h->theta0 = st->theta;
    if (b->external[pair]) {                 /* cap = force, s_cap = 0, envelope = cap, s_of_force = 0 */
        h->kind = BUR_LAW_EXTERNAL;
        h->cap = b->F_ext[pair];
        return;
    }
    h->kind = BUR_LAW_RFT;
    if (h->mode == BUR_ANCHOR)
        h->x0 = x_open(k, h->theta0);       /* unused (and may be NaN) when theta0 >= theta_sat */
    else
        h->x0 = h->theta0 > k->theta_min ? x_close(k, h->theta0, &err) : INFINITY;
    if (b->law == BUR_LAW_DEM) {
        dem_start(b, h, st, &err);
        if (err) b->error = 1;
        return;
    }
    h->mob = b->d_m > 0.0;
    if (h->mob) {
        if (st->last_dir != direction) {     /* a reversal (or the first motion): mobilise afresh */
            h->s0 = 0.0;
            h->K = R(b, h, h->theta0) / b->d_m;
        } else {
            h->s0 = st->s_since_rev;
            h->K = st->K;
        }
    }
    if (h->mode == BUR_ANCHOR) {
        double sat = k->theta_sat;
        h->s_sat = h->theta0 < sat ? py_max(0.0, x_open(k, sat) - h->x0) : 0.0;
        h->cap = R(b, h, py_max(h->theta0, sat));
        h->s_cap = s_of_force(b, h, h->cap, 1);
    } else {
        double R0 = R(b, h, h->theta0);
        if (h->mob && h->K * h->s0 < R0) {   /* peak where the mobilisation ramp meets the falling RFT value */
            RampCtx c = {b, h};
            double hi = R0 / h->K - h->s0;
            h->s_cap = ramp_residual(hi, &c) > 0.0 ? brent(ramp_residual, 0.0, hi, &c, &err) : hi;
            h->cap = h->K * (h->s0 + h->s_cap);
        } else {
            h->s_cap = 0.0;
            h->cap = R0;
        }
    }
    if (err) b->error = 1;
    find_kinks(b, h);
}

/* NumPy's pairwise summation for n <= 128 (np.sum of a contiguous array), to stay close to rft_model */
static double np_sum(const double *a, int n)
{
    double res = 0.0;
    if (n < 8) {
        for (int i = 0; i < n; i++) res += a[i];
        return res;
    }
    double r[8];
    int i;
    for (int j = 0; j < 8; j++) r[j] = a[j];
    for (i = 8; i < n - (n % 8); i += 8)
        for (int j = 0; j < 8; j++) r[j] += a[i + j];
    res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; i++) res += a[i];
    return res;
}

/* work (J) against this pair's resistance over [0, s]: Gauss-Legendre 16 on each smooth piece */
static double half_work(const Burrower *b, const BurHalf *h, double s)
{
    if (s <= 0.0) return 0.0;
    if (h->kind == BUR_LAW_EXTERNAL) return h->cap * s;
    if (h->kind == BUR_LAW_DEM) return dem_work(h, s);
    double edges[5], terms[4 * GL_N];
    int ne = 0;
    edges[ne++] = 0.0;
    for (int i = 0; i < h->n_kinks; i++)
        if (h->kinks[i] < s) edges[ne++] = h->kinks[i];
    edges[ne++] = s;
    int n = 0;
    for (int p = 0; p + 1 < ne; p++) {
        double a = edges[p], hw = 0.5 * (edges[p + 1] - a);
        for (int j = 0; j < GL_N; j++) {
            double node = a + hw * (GL_X[j] + 1.0);
            double r = R(b, h, theta_at(b, h, node));
            if (h->mob) r = np_min(r, h->K * (h->s0 + node));
            terms[n++] = hw * GL_W[j] * r;
        }
    }
    return np_sum(terms, n);
}

static BurPair end_state(const Burrower *b, const BurHalf *h, BurPair st, double s)
{
    if (s <= 0.0) return st;
    BurPair out = {theta_at(b, h, s), h->direction, 0.0, 0.0};
    if (h->mob || h->kind == BUR_LAW_DEM) { out.s_since_rev = h->s0 + s; out.K = h->K; }
    return out;
}

/* ---- the exact stroke split (locomotion.split) ------------------------------------------------ */
typedef struct { const Burrower *b; double u; } SplitCtx;
static double split_residual(double s, void *p)
{
    const SplitCtx *c = p;
    return envelope(c->b, &c->b->hf, s) - envelope(c->b, &c->b->hr, c->u - s);
}

static void split(Burrower *b, double u)
{
    const BurHalf *hf = &b->hf, *hr = &b->hr;
    if (u <= 0.0) { b->sf = b->sr = b->force = 0.0; return; }
    double c = py_min(hf->cap, hr->cap);
    int tie = fabs(hf->cap - hr->cap) <= TIE_RTOL * py_max(fabs(hf->cap), fabs(hr->cap));
    double sf_c = (tie || hf->cap <= hr->cap) ? hf->s_cap : s_of_force(b, hf, c, 0);
    double sr_c = (tie || hr->cap <= hf->cap) ? hr->s_cap : s_of_force(b, hr, c, 0);
    if (u >= sf_c + sr_c) {                              /* a pair runs away at the cap */
        double rest = u - sf_c - sr_c;
        if (tie) {
            b->sf = sf_c + 0.5 * rest; b->sr = sr_c + 0.5 * rest;
            b->force = half_force(b, hf, b->sf);
        } else if (hf->cap < hr->cap) {
            b->sf = sf_c + rest; b->sr = sr_c;
            b->force = half_force(b, hf, b->sf);
        } else {
            b->sf = sf_c; b->sr = sr_c + rest;
            b->force = half_force(b, hr, b->sr);
        }
        return;
    }
    /* both below the cap: the front's share solves env_f(s) = env_r(u - s), monotone in s */
    SplitCtx ctx = {b, u};
    double lo = py_max(0.0, u - sr_c), hi = py_min(u, sf_c), sf;
    int err = 0;
    if (split_residual(lo, &ctx) >= 0.0) sf = lo;
    else if (split_residual(hi, &ctx) <= 0.0) sf = hi;
    else sf = brent(split_residual, lo, hi, &ctx, &err);
    if (err) b->error = 1;
    b->sf = sf;
    b->sr = u - sf;
    b->force = sf > 0.0 ? envelope(b, hf, sf) : envelope(b, hr, b->sr);
}

/* ---- the split with a series spring (locomotion.split_compliant) ------------------------------ */
typedef struct { const Burrower *b; const BurHalf *h; double s_c, rest, ue, k_s; } SpringCtx;
static double tie_residual(double x, void *p)      /* both capped pairs run: 2 x + F(x) / k_s = rest */
{
    const SpringCtx *c = p;
    return 2.0 * x + half_force(c->b, c->h, c->s_c + x) / c->k_s - c->rest;
}
static double run_residual(double x, void *p)      /* one capped pair runs: x + F(x) / k_s = rest */
{
    const SpringCtx *c = p;
    return x + half_force(c->b, c->h, c->s_c + x) / c->k_s - c->rest;
}
static double alone_residual(double s, void *p)    /* one pair moves alone: s + env(s) / k_s = ue */
{
    const SpringCtx *c = p;
    return s + envelope(c->b, c->h, s) / c->k_s - c->ue;
}
typedef struct { const Burrower *b; double ue, k_s, sr_c; } BothCtx;
static double both_residual(double s, void *p)     /* env_f(s) = env_r(ue - s - env_f(s) / k_s) */
{
    const BothCtx *c = p;
    double Ff = envelope(c->b, &c->b->hf, s);
    return Ff - envelope(c->b, &c->b->hr, py_min(c->sr_c, py_max(0.0, c->ue - s - Ff / c->k_s)));
}

/* the one pair h that moves while the other (resistance r_other) stays stuck; 0 if both move */
static int spring_alone(Burrower *b, const BurHalf *h, double s_c, double r_other, double ue, double *s_out,
                        double *F_out)
{
    SpringCtx c = {b, h, 0.0, 0.0, ue, b->k_s};
    int err = 0;
    if (alone_residual(s_c, &c) < 0.0) return 0;
    double s = alone_residual(0.0, &c) >= 0.0 ? 0.0 : brent(alone_residual, 0.0, s_c, &c, &err);
    if (err) b->error = 1;
    double F = envelope(b, h, s);
    if (!(F <= r_other)) return 0;
    *s_out = s;
    *F_out = F;
    return 1;
}

static void split_compliant(Burrower *b, double u)
{
    const BurHalf *hf = &b->hf, *hr = &b->hr;
    const double k_s = b->k_s;
    double ue = u + b->F_start / k_s;                   /* travel beyond the spring's unloaded state */
    double c = py_min(hf->cap, hr->cap);
    int tie = fabs(hf->cap - hr->cap) <= TIE_RTOL * py_max(fabs(hf->cap), fabs(hr->cap));
    double sf_c = (tie || hf->cap <= hr->cap) ? hf->s_cap : s_of_force(b, hf, c, 0);
    double sr_c = (tie || hr->cap <= hf->cap) ? hr->s_cap : s_of_force(b, hr, c, 0);
    double r0f = envelope(b, hf, 0.0), r0r = envelope(b, hr, 0.0);
    int err = 0;
    if (ue <= 0.0 || k_s * ue <= py_min(r0f, r0r)) {   /* nobody moves: the spring takes it all */
        b->sf = b->sr = 0.0;
        b->force = k_s * ue;
        return;
    }
    if (ue >= sf_c + sr_c + c / k_s) {                  /* a pair runs away at the cap */
        double rest = ue - sf_c - sr_c;
        if (tie) {
            SpringCtx t = {b, hf, sf_c, rest, ue, k_s};
            double x = rest > 0.0 ? brent(tie_residual, 0.0, rest, &t, &err) : 0.0;
            b->sf = sf_c + x; b->sr = sr_c + x;
            b->force = half_force(b, hf, sf_c + x);
        } else {
            const BurHalf *run = hf->cap < hr->cap ? hf : hr;
            double s_c = run->s_cap;
            SpringCtx t = {b, run, s_c, rest, ue, k_s};
            double g0 = run_residual(0.0, &t), x;
            if (g0 < 0.0 && 0.0 < run_residual(rest, &t)) x = brent(run_residual, 0.0, rest, &t, &err);
            else x = g0 >= 0.0 ? 0.0 : rest;
            if (run == hf) { b->sf = s_c + x; b->sr = sr_c; }
            else { b->sf = sf_c; b->sr = s_c + x; }
            b->force = half_force(b, run, s_c + x);
        }
        if (err) b->error = 1;
        return;
    }
    double s1, F1;
    if (r0f >= r0r) {                                   /* the rear gives first */
        if (spring_alone(b, hr, sr_c, r0f, ue, &s1, &F1)) { b->sf = 0.0; b->sr = s1; b->force = F1; return; }
    } else {
        if (spring_alone(b, hf, sf_c, r0r, ue, &s1, &F1)) { b->sf = s1; b->sr = 0.0; b->force = F1; return; }
    }
    /* both move: the front's share solves env_f(s) = env_r(ue - s - env_f(s) / k_s), monotone in s */
    BothCtx g = {b, ue, k_s, sr_c};
    double sf;
    if (both_residual(0.0, &g) >= 0.0) sf = 0.0;
    else if (both_residual(sf_c, &g) <= 0.0) sf = sf_c;
    else sf = brent(both_residual, 0.0, sf_c, &g, &err);
    if (err) b->error = 1;
    double F = envelope(b, hf, sf);
    b->sf = sf;
    b->sr = py_max(0.0, ue - sf - F / k_s);
    b->force = F;
}

/* ---- the stepper (locomotion.Burrower) -------------------------------------------------------- */
static double x_front(const Burrower *b) { return b->xf0 + b->sign * b->sf; }
static double x_rear(const Burrower *b) { return b->xr0 - b->sign * b->sr; }

static double work_total(const Burrower *b)
{
    if (!b->started) return b->work0;
    return b->work0 + half_work(b, &b->hf, b->sf) + half_work(b, &b->hr, b->sr);
}

BUR_API const char *bur_check_design(const BurDesign *d, double mobilisation_m, char *buf, int len)
{
    const double *v[] = {&d->theta_max_rad, &d->theta_min_rad, &d->l_m, &d->h_m, &d->w_c_m, &d->depth_m,
                         &d->zeta, &d->opening_distance_m, &d->closing_distance_m};
    for (unsigned i = 0; i < sizeof v / sizeof v[0]; i++)
        if (!isfinite(*v[i])) { snprintf(buf, len, "design quantities must be finite"); return buf; }
    if (!(d->theta_min_rad <= d->theta_max_rad)) {
        snprintf(buf, len, "theta_min_rad must be in [0, theta_max_rad = %g] rad, got %g (theta_min_rad <= "
                 "theta_max_rad: a constraint across the two parameters, beyond their declared ranges, checked at "
                 "the end of initialisation)", d->theta_max_rad, d->theta_min_rad);
        return buf;
    }
    double a = d->zeta * LI2013_ALPHA_X_UNIT * N_PER_CM3_TO_N_PER_M3;
    double k = a * d->depth_m * d->h_m;
    if (!(k > 1e-300) || !(a * d->depth_m * d->l_m * d->h_m > 1e-300)) {
        snprintf(buf, len, "depth_m = %g m (with zeta = %g, h_m = %g m) gives no resistance: alpha_x z h = %g N/m "
                 "must be > 0; depth_m must be in (0, 100] m", d->depth_m, d->zeta, d->h_m, k);
        return buf;
    }
    if (d->use_fitted) {
        for (int i = 0; i < 3; i++)
            if (!isfinite(d->O[i])) { snprintf(buf, len, "O%d (opening law) must be finite", i + 1); return buf; }
        for (int i = 0; i < 4; i++)
            if (!isfinite(d->C[i])) { snprintf(buf, len, "C%d (closing law) must be finite", i + 1); return buf; }
        if (d->theta_max_rad > d->theta_min_rad && d->O[1] <= 0.0) {
            snprintf(buf, len, "O2_rad_per_m must be > 0 (the opening law must rise at its start), got %g", d->O[1]);
            return buf;
        }
        if (d->C[0] < 0.0 || d->C[1] > 0.0 || d->C[3] > 0.0) {
            snprintf(buf, len, "the closing law must fall: need C1_rad >= 0, C2_per_m <= 0, C4_per_m <= 0, got "
                     "%g, %g, %g", d->C[0], d->C[1], d->C[3]);
            return buf;
        }
    }
    if (mobilisation_m > 0.0 && d->w_c_m == 0.0 && d->theta_min_rad == 0.0) {
        snprintf(buf, len, "mobilisation_length_m > 0 needs a resistance at theta_min: w_c_m = 0 with "
                 "theta_min_rad = 0 gives a zero mobilisation slope; set w_c_m > 0 or theta_min_rad > 0");
        return buf;
    }
    return NULL;
}

BUR_API void bur_init(Burrower *b, const BurDesign *d, double mobilisation_m, int orientation,
              int front_external, double front_force_N, int rear_external, double rear_force_N)
{
    memset(b, 0, sizeof *b);
    /* FootKinematics.from_design */
    double span = d->theta_max_rad - d->theta_min_rad;
    BurKin *k = &b->kin;
    k->theta_min = d->theta_min_rad;
    k->theta_max = d->theta_max_rad;
    if (d->use_fitted) {
        memcpy(k->O, d->O, sizeof k->O);
        memcpy(k->C, d->C, sizeof k->C);
    } else {
        double D = d->opening_distance_m;
        k->O[0] = -span / (D * D);
        k->O[1] = 2.0 * span / D;
        k->O[2] = d->theta_min_rad;
        double rate = log(py_max(span, CLOSED_TOLERANCE_RAD * M_E) / CLOSED_TOLERANCE_RAD) / d->closing_distance_m;
        k->C[0] = span; k->C[1] = -rate; k->C[2] = d->theta_min_rad; k->C[3] = 0.0;
    }
    /* theta_sat: theta_max, or the quadratic's vertex if lower */
    k->theta_sat = k->O[0] < 0.0 ? py_min(k->theta_max, k->O[2] - k->O[1] * k->O[1] / (4.0 * k->O[0])) : k->theta_max;
    /* StageForces */
    double a = d->zeta * LI2013_ALPHA_X_UNIT * N_PER_CM3_TO_N_PER_M3;
    b->F.k_N_per_m = a * d->depth_m * d->h_m;
    b->F.plate_N = a * d->depth_m * d->l_m * d->h_m;
    b->F.intruder_N = b->F.k_N_per_m * d->w_c_m;
    b->F.l_m = d->l_m;
    b->F.w_c_m = d->w_c_m;
    b->d_m = mobilisation_m;
    b->orientation = orientation;
    b->external[0] = front_external;
    b->external[1] = rear_external;
    b->F_ext[0] = fabs(front_force_N);
    b->F_ext[1] = fabs(rear_force_N);
    b->front.theta = d->theta_min_rad;
    b->rear.theta = d->theta_min_rad;
}

static void reopen(Burrower *b, int sign)
{
    half_start(b, &b->hf, &b->front, +sign, 0);
    half_start(b, &b->hr, &b->rear, -sign, 1);
    b->u = b->sf = b->sr = b->force = 0.0;
    b->started = 1;
}

static void commit(Burrower *b)
{
    b->work0 = work_total(b);
    b->front = end_state(b, &b->hf, b->front, b->sf);
    b->rear = end_state(b, &b->hr, b->rear, b->sr);
    b->xf0 = x_front(b);
    b->xr0 = x_rear(b);
}

/* a cycle just closed: it counts towards the paper's window if it is one of its first cycles from rest */
static void paper_window_add(Burrower *b)
{
    if (b->n_cycles > PAPER_WINDOW_CYCLES) return;
    b->pw_disp_m += b->last_disp_m;
    b->pw_stroke_m += b->last_stroke_m;
}

/* A cycle starts (cycles run from one start of extension to the next): close the running one when close is
   set (its displacement, stroke and actuator work, and the paper's window), then open the next at this body
   position, actuator work and extension.  The one bookkeeping of the quasi-static and dynamic paths. */
static void cycle_start(Burrower *b, int close, double body, double work_J, double ext)
{
    if (close) {
        b->n_cycles++;
        b->last_disp_m = body - b->cyc_x0;
        b->last_stroke_m = b->cyc_hi - b->cyc_lo;
        b->last_work_J = work_J - b->cyc_w0;
        paper_window_add(b);
    }
    b->has_cyc = 1;
    b->cyc_x0 = body; b->cyc_w0 = work_J; b->cyc_lo = ext; b->cyc_hi = ext;
}

BUR_API const char *bur_check_dem_law(const BurDemLaw *p, char *buf, int len)
{
    static const char *const SIDE[2] = {"anchor", "penetrate"};
    const double *c[2] = {p->anchor_N, p->penetrate_N}, *m[2] = {p->anchor_m, p->penetrate_m};
    for (int i = 0; i < 2; i++) {
        if (!(isfinite(c[i][0]) && isfinite(c[i][1]) && isfinite(m[i][0]) && isfinite(m[i][1]) && isfinite(m[i][2]))) {
            snprintf(buf, len, "the DEM law's %s constants must be finite", SIDE[i]);
            return buf;
        }
        if (!(c[i][0] > 0.0) || !(c[i][0] + c[i][1] > 0.0)) {
            snprintf(buf, len, "dem_%s_c0_N = %g, dem_%s_c1_N = %g: the steady force c0 + c1 sin(theta) must be "
                     "> 0 N over 0-90 deg (need c0 > 0 and c0 + c1 > 0)", SIDE[i], c[i][0], SIDE[i], c[i][1]);
            return buf;
        }
        if (!(m[i][0] >= 0.0) || !(m[i][1] >= 0.0) || !(m[i][2] > 0.0)) {
            snprintf(buf, len, "dem_%s_d0_m = %g, dem_%s_d_inf_m = %g, dem_%s_lambda_m = %g: the mobilisation "
                     "length needs d_0 >= 0, d_inf >= 0 and lambda > 0 (m)", SIDE[i], m[i][0], SIDE[i], m[i][1],
                     SIDE[i], m[i][2]);
            return buf;
        }
    }
    return NULL;
}

BUR_API void bur_set_dem_law(Burrower *b, const BurDemLaw *p)
{
    b->law = BUR_LAW_DEM;
    b->dem = *p;
}

BUR_API void bur_set_compliance(Burrower *b, double compliance_n_per_m)
{
    b->k_s = compliance_n_per_m > 0.0 ? 0.5 * compliance_n_per_m : 0.0;   /* two pairs' springs in series */
    b->F_start = 0.0;
}

/* Start a half-stroke in direction sign (+1 extension) at the current extension. */
BUR_API void bur_begin_half(Burrower *b, int sign)
{
    if (b->started) commit(b);
    double body = 0.5 * (b->xf0 + b->xr0);
    if (sign > 0) cycle_start(b, b->has_cyc && b->sign < 0, body, b->work0, b->ext);
    if (b->k_s > 0.0) {                      /* the spring's force carries over, in the new half-stroke's sense */
        double F_now = b->u > 0.0 ? b->force : b->F_start;
        b->F_start = b->sign != sign ? -F_now : F_now;
    }
    b->sign = sign;
    reopen(b, sign);
}

/* Set the actuator extension (m); a change of direction begins a new half-stroke. */
BUR_API void bur_move_to(Burrower *b, double ext_m)
{
    double du = ext_m - b->ext;
    if (du == 0.0) return;
    int sign = du > 0.0 ? 1 : -1;
    if (sign != b->sign) bur_begin_half(b, sign);
    b->ext = ext_m;
    if (b->has_cyc) {
        b->cyc_lo = py_min(b->cyc_lo, ext_m);
        b->cyc_hi = py_max(b->cyc_hi, ext_m);
    }
    b->u += fabs(du);
    if (b->k_s > 0.0) split_compliant(b, b->u);
    else split(b, b->u);
}

BUR_API void bur_set_external_force(Burrower *b, int pair, double force_N)
{
    double F = fabs(force_N);
    if (!b->external[pair] || F == b->F_ext[pair]) return;
    if (b->started) commit(b);
    b->F_ext[pair] = F;
    if (b->k_s > 0.0) b->F_start = b->u > 0.0 ? b->force : b->F_start;
    if (b->started) reopen(b, b->sign);
}

/* ---- the dynamic coupling mode (BurDyn in burrower.h) ----------------------------------------- */
BUR_API void bur_dyn_init(Burrower *b, double pair_mass_kg, double stiffness_N_per_m, double damping_N_s_per_m)
{
    BurDyn *y = &b->dyn;
    memset(y, 0, sizeof *y);
    y->on = 1;
    y->m_kg = pair_mass_kg;
    y->k_N_per_m = stiffness_N_per_m;
    y->c_N_s_per_m = damping_N_s_per_m;
}

BUR_API double bur_dyn_omega(const Burrower *b)
{
    return sqrt(b->dyn.k_N_per_m * 2.0 / b->dyn.m_kg);
}

BUR_API double bur_dyn_zeta(const Burrower *b)
{
    /* relative coordinate of two equal masses: reduced mass m/2, c / (2 sqrt(k m/2)) */
    return b->dyn.c_N_s_per_m / (2.0 * sqrt(b->dyn.k_N_per_m * 0.5 * b->dyn.m_kg));
}

BUR_API double bur_dyn_stable_step(const Burrower *b)
{
    double z = bur_dyn_zeta(b);
    return 2.0 * (sqrt(1.0 + z * z) - z) / bur_dyn_omega(b);
}

static BurHalf *dyn_half(Burrower *b, int i) { return i == 0 ? &b->hf : &b->hr; }
static BurPair *dyn_pair(Burrower *b, int i) { return i == 0 ? &b->front : &b->rear; }

/* the pair's state as if its open law were closed now */
static BurPair dyn_state(const Burrower *b, int i)
{
    const BurDyn *y = &b->dyn;
    const BurPair *st = i == 0 ? &b->front : &b->rear;
    if (!y->dir[i]) return *st;
    return end_state(b, i == 0 ? &b->hf : &b->hr, *st, y->s[i]);
}

static double dyn_theta(const Burrower *b, int i)
{
    const BurDyn *y = &b->dyn;
    if (!y->dir[i]) return (i == 0 ? &b->front : &b->rear)->theta;
    return theta_at(b, i == 0 ? &b->hf : &b->hr, y->s[i]);
}

/* resistance (magnitude) an RFT pair offers to motion in direction d from its current state */
static double dyn_resistance(const Burrower *b, int i, int d)
{
    const BurDyn *y = &b->dyn;
    if (y->dir[i] == d) return half_force(b, i == 0 ? &b->hf : &b->hr, y->s[i]);
    BurPair st = dyn_state(b, i);      /* a new half-stroke in direction d would start from here */
    double R0 = d * b->orientation > 0 ? bur_pair_penetrate(&b->F, st.theta) : bur_pair_anchor(&b->F, st.theta);
    if (b->d_m > 0.0) return st.last_dir == d ? py_min(R0, st.K * st.s_since_rev) : 0.0;
    return R0;
}

/* an RFT pair moves in direction d: open the law of that direction if it is not the open one */
static void dyn_open(Burrower *b, int i, int d)
{
    BurDyn *y = &b->dyn;
    if (y->dir[i] == d) return;
    *dyn_pair(b, i) = dyn_state(b, i);
    half_start(b, dyn_half(b, i), dyn_pair(b, i), d, i);
    y->dir[i] = d;
    y->s[i] = 0.0;
}

static double dyn_body(const BurDyn *y) { return 0.5 * (y->x[0] + y->x[1]); }

BUR_API void bur_dyn_cycle_start(Burrower *b)
{
    BurDyn *y = &b->dyn;
    double body = dyn_body(y);
    cycle_start(b, b->has_cyc, body, y->W_act, y->e);
    y->cmd_sign = 1;
}

BUR_API void bur_dyn_step(Burrower *b, double h, double e_next, const double F_ext[2])
{
    BurDyn *y = &b->dyn;
    const double m = y->m_kg;
    double de = e_next - y->e;
    int cs = de > 0.0 ? 1 : (de < 0.0 ? -1 : 0);
    if (cs > 0 && y->cmd_sign <= 0) bur_dyn_cycle_start(b);
    if (cs != 0) y->cmd_sign = cs;
    double Fa = y->k_N_per_m * (y->e - (y->x[0] - y->x[1])) + y->c_N_s_per_m * (de / h - (y->v[0] - y->v[1]));
    double xn[2], vn[2];
    for (int i = 0; i < 2; i++) {
        double P = i == 0 ? Fa : -Fa;        /* the actuator's push on this pair */
        double Fm;
        if (b->external[i]) {
            Fm = F_ext[i];
            vn[i] = y->v[i] + h * (P + Fm) / m;
        } else {                             /* rigid-plastic: stick, or slip against the resistance */
            double vs = y->v[i] + h * P / m;
            int d = vs > 0.0 ? 1 : (vs < 0.0 ? -1 : 0);
            double R = d ? dyn_resistance(b, i, d) : 0.0;
            if (!d || m * fabs(vs) / h <= R) {
                Fm = -m * vs / h;
                vn[i] = 0.0;
            } else {
                Fm = -d * R;
                vn[i] = vs - d * h * R / m;
            }
        }
        y->Fm[i] = Fm;
        xn[i] = y->x[i] + h * vn[i];
    }
    y->W_act += Fa * ((xn[0] - y->x[0]) - (xn[1] - y->x[1]));
    for (int i = 0; i < 2; i++) {
        double dx = xn[i] - y->x[i];
        y->W_med[i] -= y->Fm[i] * dx;
        if (!b->external[i] && dx != 0.0) {
            dyn_open(b, i, dx > 0.0 ? 1 : -1);
            y->s[i] += fabs(dx);
        }
        y->x[i] = xn[i];
        y->v[i] = vn[i];
    }
    y->Fa = Fa;
    y->e = e_next;
    if (b->has_cyc) {
        b->cyc_lo = py_min(b->cyc_lo, e_next);
        b->cyc_hi = py_max(b->cyc_hi, e_next);
    }
    b->ext = e_next;
}

static void dyn_outputs(const Burrower *b, BurOutputs *o)
{
    const BurDyn *y = &b->dyn;
    o->x_front = y->x[0];
    o->x_rear = y->x[1];
    o->x_body = dyn_body(y);
    o->theta_front = dyn_theta(b, 0);
    o->theta_rear = dyn_theta(b, 1);
    o->medium_front = y->Fm[0];
    o->medium_rear = y->Fm[1];
    o->force_front = fabs(y->Fm[0]);
    o->force_rear = fabs(y->Fm[1]);
    o->actuator_force = y->Fa;
    o->ext = y->e;
    o->work = y->W_act;
    o->v_front = y->v[0];
    o->v_rear = y->v[1];
    o->kinetic = 0.5 * y->m_kg * (y->v[0] * y->v[0] + y->v[1] * y->v[1]);
    o->medium_work = y->W_med[0] + y->W_med[1];
    o->lost_travel = y->e - (y->x[0] - y->x[1]);
}

BUR_API void bur_outputs(const Burrower *b, BurOutputs *o)
{
    o->cycles = b->n_cycles;
    o->translation_ratio = (b->n_cycles > 0 && b->last_stroke_m > 0.0) ? b->last_disp_m / b->last_stroke_m : 0.0;
    o->cycle_work = b->n_cycles > 0 ? b->last_work_J : 0.0;
    o->translation_ratio_paper_window = b->pw_stroke_m > 0.0 ? b->pw_disp_m / b->pw_stroke_m : 0.0;
    if (b->dyn.on) {
        dyn_outputs(b, o);
        return;
    }
    o->v_front = o->v_rear = o->kinetic = o->lost_travel = 0.0;
    o->x_front = x_front(b);
    o->x_rear = x_rear(b);
    o->x_body = 0.5 * (o->x_front + o->x_rear);
    o->theta_front = b->started ? theta_at(b, &b->hf, b->sf) : b->front.theta;
    o->theta_rear = b->started ? theta_at(b, &b->hr, b->sr) : b->rear.theta;
    o->force_front = b->started ? half_force(b, &b->hf, b->sf) : 0.0;
    o->force_rear = b->started ? half_force(b, &b->hr, b->sr) : 0.0;
    o->actuator_force = b->force;
    o->ext = b->ext;
    o->work = work_total(b);
    o->medium_work = o->work;                /* quasi-static: all the actuator's work goes into the media */
    o->medium_front = -b->sign * o->force_front;   /* extending, the front moves +x and the rear -x */
    o->medium_rear = b->sign * o->force_rear;
}
