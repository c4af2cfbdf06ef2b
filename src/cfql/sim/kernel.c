/*
 * kernel.c - sensors and kinematics of the cfql simulator (see kernel.h).
 *
 * The models follow Webots, which the paper used (docs/simulator.md):
 * DifferentialWheels kinematics, a ray-cast infra-red DistanceSensor and a
 * LightSensor with attenuation, incidence factor and occlusion, both read
 * through Webots lookup tables. The arithmetic is written in the same order
 * as the plain-Python reference in tests/sim/reference.py, which must agree
 * with this file exactly, so do not reorder expressions without changing
 * both. The per-cell lists of the scene (scene.py) only decide which
 * primitives are tested; every test that is made is the reference's, and
 * the results (a minimum, an "any") do not depend on the order of the tests.
 */
#include "kernel.h"

#include <math.h>
#include <stddef.h>

#ifdef _OPENMP
#include <omp.h>
#endif

/* Below this many robots the thread start-up costs more than it saves. */
#define CFQL_SIM_PARALLEL_MIN 256

/* Robots are handled in blocks of this many, each block in passes (see
 * sense_range and step_range). */
#define CFQL_SIM_BLOCK 64

/* The search for how far a colliding step gets along its arc (contact_search): rounds of
 * splitting the interval into CFQL_SIM_CONTACT_SPLIT parts, so the fraction is found within
 * 8^-5 = 2^-15 of the step (CFQL_SIM_CONTACT_STEP), 78 nm at the largest default step
 * (2.56 mm). */
#define CFQL_SIM_CONTACT_SPLIT 8
#define CFQL_SIM_CONTACT_ROUNDS 5
#define CFQL_SIM_CONTACT_STEP (1.0 / 32768.0)

/* Regula falsi steps of the guess that usually spares the search (contact_guess). */
#define CFQL_SIM_CONTACT_SECANTS 2

/* Most primitives a contact tests by itself (contact_candidates); with more it uses the
 * grid's lists. A step reaches a few millimetres, so it meets one to three. */
#define CFQL_SIM_CONTACT_MAX 32

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

int32_t cfql_sim_threads(void)
{
#ifdef _OPENMP
    return (int32_t)omp_get_max_threads();
#else
    return 1;
#endif
}

#ifdef _OPENMP
/* True when a batch of n robots is worth splitting over several threads. */
static inline int use_threads(const cfql_sim_scene_t *s, int32_t n)
{
    return s->threads > 1 && n >= CFQL_SIM_PARALLEL_MIN;
}

/* The robots [lo, hi) of thread t of nt (contiguous, so each thread's work
 * and results are the same as a single thread's on those robots). */
static inline void share(int32_t n, int t, int nt, int32_t *lo, int32_t *hi)
{
    *lo = (int32_t)((int64_t)n * t / nt);
    *hi = (int32_t)((int64_t)n * (t + 1) / nt);
}
#endif

/* Machines with AVX2 or AVX-512 get builds of their own of the vectorised loops, picked at
 * load time (glibc's ifunc); they make the same IEEE operations in the same order, four or
 * eight at a time (no contraction into fused multiply-adds: -ffp-contract=off), so the
 * values are the same. Define CFQL_SIM_NO_CLONES to build the portable version only. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__GLIBC__) \
    && !defined(CFQL_SIM_NO_CLONES)
#define CFQL_SIM_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define CFQL_SIM_CLONES
#endif

/* a where mask is all ones, b where it is zero: a select done with bit
 * operations, which the compiler keeps free of branches and vectorises. */
static inline double select_bits(uint64_t mask, double a, double b)
{
    union {
        double d;
        uint64_t u;
    } ua, ub, r;
    ua.d = a;
    ub.d = b;
    r.u = (ua.u & mask) | (ub.u & ~mask);
    return r.d;
}

/* x with its sign flipped where mask is the sign bit (0 leaves it): -x exactly, without the
 * branch on the sign that a 50/50 case would mispredict. */
static inline double flip_sign(double x, uint64_t mask)
{
    union {
        double d;
        uint64_t u;
    } b;
    b.d = x;
    b.u ^= mask;
    return b.d;
}

/* The sign bit where x < 0, else 0 (the mask of flip_sign). */
static inline uint64_t sign_if_negative(double x)
{
    return ((uint64_t)0 - (uint64_t)(x < 0.0)) & ((uint64_t)1 << 63);
}

/* The grid cell of a robot centre; centres outside the arena use the
 * nearest border cell, whose lists reach outwards far enough. Clamping
 * before the conversion gives the cell that clamping the index would. */
static inline int32_t cell_of(const cfql_sim_scene_t *s, double x, double y)
{
    double fx = x * s->grid_inv_cell, fy = y * s->grid_inv_cell;
    double mx = (double)(s->grid_nx - 1), my = (double)(s->grid_ny - 1);
    fx = fx > 0.0 ? fx : 0.0;
    fx = fx < mx ? fx : mx;
    fy = fy > 0.0 ? fy : 0.0;
    fy = fy < my ? fy : my;
    return (int32_t)fy * s->grid_nx + (int32_t)fx;
}

/* Webots lookup: linear interpolation of output and noise between rows,
 * input clamped to the first and last rows. The interval j is the number of
 * interior rows with input <= x (the inputs increase), the interval a scan
 * for the first row above x finds. For x > 0 the search starts at the count
 * for x's binary exponent (bin), so with rows a factor 2 or more apart, as in
 * the light table, one comparison without a branch finishes it. */
static inline double lookup(const double *tab, const double *in, const double *inv_width,
                            const int16_t *bin, int32_t rows, double x, double *noise)
{
    int32_t j = 0, top = rows - 2;
    if (top > 0) {
        union {
            double d;
            uint64_t u;
        } bits;
        bits.d = x;
        if (x > 0.0) j = bin[bits.u >> 52];
        j += (j < top) & (x >= in[j + 1]);
        while (j < top && x >= in[j + 1]) j++;
    }
    const double *r0 = tab + 3 * j, *r1 = r0 + 3;
    double f = (x - r0[0]) * inv_width[j];
    double nz = r0[2] + (r1[2] - r0[2]) * f;
    double v = r0[1] + (r1[1] - r0[1]) * f;
    nz = x <= in[0] ? tab[2] : nz;
    v = x <= in[0] ? tab[1] : v;
    nz = x >= in[rows - 1] ? tab[3 * rows - 1] : nz;
    v = x >= in[rows - 1] ? tab[3 * rows - 2] : v;
    *noise = nz;
    return v;
}

/* Most interior rows of a table that lookup_block handles in its vectorised loops: one loop
 * for up to CFQL_SIM_LOOKUP_FEW (the default light table's 9), one for up to
 * CFQL_SIM_LOOKUP_ROWS; every row a loop has is tested, so the shorter loop is faster. */
#define CFQL_SIM_LOOKUP_FEW 9
#define CFQL_SIM_LOOKUP_ROWS 16

/* Inlined into each caller, so that a loop bound it is given as a constant unrolls. */
#if defined(__GNUC__)
#define CFQL_SIM_INLINE static inline __attribute__((always_inline))
#else
#define CFQL_SIM_INLINE static inline
#endif

/* One interval of a lookup table as lookup_block's loop reads it: the input that starts it
 * (at: NaN for the padding after the last interval, which nothing reaches), its first row's
 * input, output and noise, the inverse width, and the differences to the next row. */
typedef struct {
    double at, x0, w, v0, n0, dv, dn;
} lookup_row_t;

/* The compare-and-select loop of lookup_block over rows 1 .. nrows of rw (nrows a
 * constant where it is inlined, so that the row loop unrolls and the loop over the inputs
 * vectorises). */
CFQL_SIM_INLINE void lookup_select(const lookup_row_t *restrict rw, int32_t nrows, int32_t n,
                                   const double *restrict x, const double *restrict edge,
                                   double *restrict v, double *restrict nz)
{
    const double in_lo = edge[0], in_hi = edge[1];
    const double v_lo = edge[2], nz_lo = edge[3], v_hi = edge[4], nz_hi = edge[5];
    for (int32_t i = 0; i < n; i++) {
        double xi = x[i];
        double x0 = rw[0].x0, w = rw[0].w, v0 = rw[0].v0, n0 = rw[0].n0;
        double dv = rw[0].dv, dn = rw[0].dn;
#pragma GCC unroll 16
        for (int32_t r = 1; r <= nrows; r++) {
            uint64_t m = (uint64_t)0 - (uint64_t)(xi >= rw[r].at);
            x0 = select_bits(m, rw[r].x0, x0);
            w = select_bits(m, rw[r].w, w);
            v0 = select_bits(m, rw[r].v0, v0);
            n0 = select_bits(m, rw[r].n0, n0);
            dv = select_bits(m, rw[r].dv, dv);
            dn = select_bits(m, rw[r].dn, dn);
        }
        double f = (xi - x0) * w;
        double nzi = n0 + dn * f;
        double vi = v0 + dv * f;
        uint64_t below = (uint64_t)0 - (uint64_t)(xi <= in_lo);
        uint64_t above = (uint64_t)0 - (uint64_t)(xi >= in_hi);
        nz[i] = select_bits(above, nz_hi, select_bits(below, nz_lo, nzi));
        v[i] = select_bits(above, v_hi, select_bits(below, v_lo, vi));
    }
}

/* lookup() of n inputs x at once, into v (outputs) and nz (noise entries), with the same
 * operations in loops the compiler vectorises. The interval j, the number of interior rows
 * with input <= x, is the last row whose input x reaches (the inputs increase strictly, so
 * this is the interval lookup's search finds): each row of a table of up to
 * CFQL_SIM_LOOKUP_ROWS interior rows is compared and selected in turn, without branches.
 * The differences r1 - r0 are the same subtractions of the same rows as lookup's, made once.
 * Longer tables are left to lookup(). A two-row table (the IR table) needs no search. */
CFQL_SIM_CLONES static void lookup_block(const double *restrict tab, const double *restrict in,
                                         const double *restrict inv_width,
                                         const int16_t *restrict bin, int32_t rows, int32_t n,
                                         const double *restrict x, double *restrict v,
                                         double *restrict nz)
{
    const int32_t top = rows - 2;
    if (top > CFQL_SIM_LOOKUP_ROWS) {
        for (int32_t i = 0; i < n; i++) v[i] = lookup(tab, in, inv_width, bin, rows, x[i], nz + i);
        return;
    }
    const double in_lo = in[0], in_hi = in[rows - 1];
    const double v_lo = tab[1], nz_lo = tab[2], v_hi = tab[3 * rows - 2], nz_hi = tab[3 * rows - 1];
    if (top <= 0) {
        /* One interval: no search, and the same arithmetic with its row as constants. */
        const double x0 = tab[0], w0 = inv_width[0];
        const double dv = tab[4] - tab[1], dnz = tab[5] - tab[2];
        for (int32_t i = 0; i < n; i++) {
            double xi = x[i];
            double f = (xi - x0) * w0;
            double nzi = nz_lo + dnz * f;
            double vi = v_lo + dv * f;
            uint64_t below = (uint64_t)0 - (uint64_t)(xi <= in_lo);
            uint64_t above = (uint64_t)0 - (uint64_t)(xi >= in_hi);
            nz[i] = select_bits(above, nz_hi, select_bits(below, nz_lo, nzi));
            v[i] = select_bits(above, v_hi, select_bits(below, v_lo, vi));
        }
        return;
    }
    lookup_row_t rw[CFQL_SIM_LOOKUP_ROWS + 1];
    for (int32_t r = 0; r <= CFQL_SIM_LOOKUP_ROWS; r++) {
        int32_t k = r <= top ? r : top;
        const double *r0 = tab + 3 * k;
        rw[r].at = r <= top ? in[k] : NAN;
        rw[r].x0 = r0[0];
        rw[r].w = inv_width[k];
        rw[r].v0 = r0[1];
        rw[r].n0 = r0[2];
        rw[r].dv = r0[4] - r0[1];
        rw[r].dn = r0[5] - r0[2];
    }
    const double edge[6] = {in_lo, in_hi, v_lo, nz_lo, v_hi, nz_hi};
    if (top <= CFQL_SIM_LOOKUP_FEW) {
        lookup_select(rw, CFQL_SIM_LOOKUP_FEW, n, x, edge, v, nz);
    } else {
        lookup_select(rw, CFQL_SIM_LOOKUP_ROWS, n, x, edge, v, nz);
    }
}

/* n readings as the robot's ADC gives them, in a loop the compiler vectorises: relative
 * Gaussian noise value * (1 + noise * z) as in Webots, rounded half up and clamped. The
 * deviate z is finite, and 0 without noise, so the product is the value itself whenever the
 * value, the noise entry or z is 0, and needs no test. Rounding: for v + 0.5 >= 1,
 * truncation equals floor(), and anything below rounds to 0. */
CFQL_SIM_CLONES static void adc_block(const cfql_sim_scene_t *restrict s, int32_t n,
                                      const double *restrict value,
                                      const double *restrict noise, const double *restrict z,
                                      int32_t *restrict out)
{
    for (int32_t i = 0; i < n; i++) {
        double v = value[i] * (1.0 + noise[i] * z[i]);
        v = v + 0.5;
        v = !(v >= 1.0) ? 0.0 : v;
        v = v >= s->adc_max ? s->adc_max : v;
        out[i] = (int32_t)v;
    }
}

/* A uniform number in (0, 1) from 32 random bits (never 0 or 1). */
static inline double unit_from_bits(uint32_t b)
{
    return ((double)b + 0.5) * (1.0 / 4294967296.0);
}

/* Coefficients of Acklam's rational approximation of the inverse normal CDF. */
static const double acklam_a[6] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                   -2.759285104469687e+02, 1.383577518672690e+02,
                                   -3.066479806614716e+01, 2.506628277459239e+00};
static const double acklam_b[5] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                   -1.556989798598866e+02, 6.680131188771972e+01,
                                   -1.328068155288572e+01};
static const double acklam_c[6] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                   -2.400758277161838e+00, -2.549732539343734e+00,
                                   4.374664141464968e+00, 2.938163982698783e+00};
static const double acklam_d[4] = {7.784695709041462e-03, 3.224671290700398e-01,
                                   2.445134137142996e+00, 3.754408661907416e+00};

/* The central region of Acklam's approximation (0.02425 <= p <= 0.97575). */
static inline double normal_central(double p)
{
    const double *a = acklam_a, *bb = acklam_b;
    double q = p - 0.5;
    double r = q * q;
    return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q
           / (((((bb[0] * r + bb[1]) * r + bb[2]) * r + bb[3]) * r + bb[4]) * r + 1.0);
}

/* The tails of Acklam's approximation. */
static double normal_tail(double p)
{
    const double *c = acklam_c, *d = acklam_d;
    double tail = p < 0.5 ? p : 1.0 - p;
    double q = sqrt(-2.0 * log(tail));
    double x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5])
               / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    return p < 0.5 ? x : -x;
}

static inline int in_tail(double p)
{
    return p < 0.02425 || p > 0.97575;
}

/* A standard normal deviate from 32 random bits, by inverting the normal
 * CDF with Acklam's rational approximation (relative error below 1.15e-9):
 * one uniform in, one deviate out, so the number of random bits a step uses
 * is fixed and the transform can run in parallel. */
static double normal_from_bits(uint32_t b)
{
    double p = unit_from_bits(b);
    return in_tail(p) ? normal_tail(p) : normal_central(p);
}

void cfql_sim_normals(int32_t n, const uint32_t *bits, double *out)
{
    for (int32_t i = 0; i < n; i++) out[i] = normal_from_bits(bits[i]);
}

/* The central formula of Acklam's approximation for n words, in a loop
 * without branches that the compiler vectorises. */
CFQL_SIM_CLONES static void central_normals(int32_t n, const uint32_t *bits, double *z)
{
    for (int32_t j = 0; j < n; j++) {
        /* (double)b exactly, through a signed conversion that vectorises. */
        double bd = (double)(int32_t)(bits[j] ^ 0x80000000u) + 2147483648.0;
        z[j] = normal_central((bd + 0.5) * (1.0 / 4294967296.0));
    }
}

/* The deviates of the two light words (offsets 2 and 3 of each robot's four)
 * of m robots: the central formula for all of them in bulk, then the few
 * tail words redone one by one. */
static void light_normals(int32_t m, const uint32_t *noise, double *z)
{
    uint32_t words[2 * CFQL_SIM_BLOCK];
    for (int32_t i = 0; i < m; i++) {
        words[2 * i] = noise[4 * i + 2];
        words[2 * i + 1] = noise[4 * i + 3];
    }
    central_normals(2 * m, words, z);
    for (int32_t j = 0; j < 2 * m; j++) {
        double p = unit_from_bits(words[j]);
        if (in_tail(p)) z[j] = normal_tail(p);
    }
}

/* Squared distance from (px, py) to segment row sg (a, e = b - a, 1/|e|^2). */
static inline double seg_dist2(const double *sg, double px, double py)
{
    double t = ((px - sg[0]) * sg[2] + (py - sg[1]) * sg[3]) * sg[4];
    if (t < 0.0) t = 0.0;
    if (t > 1.0) t = 1.0;
    double dx = sg[0] + t * sg[2] - px;
    double dy = sg[1] + t * sg[3] - py;
    return dx * dx + dy * dy;
}

/* Overlap of the body disc centred at (x, y) with primitive it (reach r, r2 = r^2).
 * Touching (distance equal to the reach) is allowed. */
static inline int item_overlaps(const cfql_sim_scene_t *s, int32_t it, double x, double y,
                                double r, double r2)
{
    if (it >= 0) return seg_dist2(s->seg + 5 * it, x, y) < r2;
    const double *c = s->circ + 3 * (-1 - it);
    double dx = x - c[0], dy = y - c[1];
    double rr = r + c[2];
    return dx * dx + dy * dy < rr * rr;
}

/* Overlap of the body disc centred at (x, y) with any primitive of its
 * collision list. Touching (distance equal to the radius) is allowed. */
static int body_overlaps(const cfql_sim_scene_t *s, double x, double y)
{
    int32_t k = cell_of(s, x, y);
    int32_t first = s->col_start[k], last = s->col_start[k + 1];
    if (first == last) return 0;
    double r = s->radius, r2 = r * r;
    for (int32_t j = first; j < last; j++) {
        if (item_overlaps(s, s->col_items[j], x, y, r, r2)) return 1;
    }
    return 0;
}

/* Overlap of the body disc centred at (x, y) with any of the n primitives cand. */
static int cand_overlaps(const cfql_sim_scene_t *s, const int32_t *cand, int32_t n, double x,
                         double y)
{
    double r = s->radius, r2 = r * r;
    for (int32_t j = 0; j < n; j++) {
        if (item_overlaps(s, cand[j], x, y, r, r2)) return 1;
    }
    return 0;
}

/* A grid index along one axis, clamped as cell_of clamps (f in cell units). */
static inline int32_t cell_axis(double f, int32_t n)
{
    double m = (double)(n - 1);
    f = f > 0.0 ? f : 0.0;
    f = f < m ? f : m;
    return (int32_t)f;
}

/* The primitives a body centred anywhere within len of (x, y) can overlap: those of the
 * collision lists of every cell such a centre can fall in (the lists of the box (x, y) +-
 * len) that come within radius + len of (x, y), each once. A centre at distance d <= len
 * from (x, y) can only overlap a primitive nearer than radius + len to (x, y), and its own
 * cell's list is among those read, so any overlap test of such a centre against these
 * candidates gives what body_overlaps gives. Returns their number, or -1 when there are
 * more than max (the caller then uses body_overlaps). */
static int32_t contact_candidates(const cfql_sim_scene_t *s, double x, double y, double len,
                                  int32_t *cand, int32_t max)
{
    double g = s->grid_inv_cell, reach = s->radius + len;
    int32_t ix0 = cell_axis((x - len) * g, s->grid_nx), ix1 = cell_axis((x + len) * g, s->grid_nx);
    int32_t iy0 = cell_axis((y - len) * g, s->grid_ny), iy1 = cell_axis((y + len) * g, s->grid_ny);
    int32_t n = 0;
    for (int32_t iy = iy0; iy <= iy1; iy++) {
        for (int32_t ix = ix0; ix <= ix1; ix++) {
            int32_t k = iy * s->grid_nx + ix;
            for (int32_t j = s->col_start[k]; j < s->col_start[k + 1]; j++) {
                int32_t it = s->col_items[j], seen = 0;
                if (!item_overlaps(s, it, x, y, reach, reach * reach)) continue;
                for (int32_t q = 0; q < n; q++) seen |= cand[q] == it;
                if (seen) continue;
                if (n == max) return -1;
                cand[n++] = it;
            }
        }
    }
    return n;
}

/* The octant of direction (ux, uy), as scene.py numbers them: sign of ux,
 * sign of uy, and whether the direction is nearer the y than the x axis. */
static inline int32_t octant(double ux, double uy)
{
    return ((ux < 0.0) << 2) | ((uy < 0.0) << 1) | (fabs(ux) < fabs(uy));
}

/* Distance along the unit ray o + t u to the first primitive of ray list
 * j, or tmax when nothing is hit before it. */
static double ray_cast(const cfql_sim_scene_t *s, int32_t j, double ox, double oy, double ux,
                       double uy, double tmax)
{
    double best = tmax;
    for (int32_t q = s->ray_start[j]; q < s->ray_start[j + 1]; q++) {
        int32_t it = s->ray_items[q];
        if (it >= 0) {
            /* Solve o + t u = a + q e with 2D cross products, t = tn / denom and
             * q = qn / denom; the hit test compares numerators with the
             * (made positive) denominator, so only a hit costs a division. */
            const double *sg = s->seg + 5 * it;
            double denom = ux * sg[3] - uy * sg[2];
            if (fabs(denom) < 1e-15) continue;
            double wx = sg[0] - ox, wy = sg[1] - oy;
            double tn = wx * sg[3] - wy * sg[2];
            double qn = wx * uy - wy * ux;
            uint64_t neg = sign_if_negative(denom);
            denom = flip_sign(denom, neg);
            tn = flip_sign(tn, neg);
            qn = flip_sign(qn, neg);
            if (tn >= 0.0 && qn >= 0.0 && qn <= denom) {
                double t = tn / denom;
                if (t < best) best = t;
            }
        } else {
            const double *c = s->circ + 3 * (-1 - it);
            double mx = ox - c[0], my = oy - c[1];
            double b = mx * ux + my * uy;
            double cc = mx * mx + my * my - c[2] * c[2];
            if (cc <= 0.0) return 0.0; /* The sensor is inside the disc. */
            double disc = b * b - cc;
            if (disc < 0.0) continue;
            double t = -b - sqrt(disc);
            if (t >= 0.0 && t < best) best = t;
        }
    }
    return best;
}

/* True when an obstacle blocks the segment from p to the light. Only the
 * primitives of the cell's shadow list can, and the list puts the usual
 * occluders first, so in a shadowed cell the first test mostly decides. */
static int occluded(const cfql_sim_scene_t *s, int32_t k, double px, double py, double d2)
{
    int32_t first = s->occ_start[k], last = s->occ_start[k + 1];
    double ex = s->light_x - px, ey = s->light_y - py;
    double inv_len2 = 1.0 / d2;
    for (int32_t j = first; j < last; j++) {
        int32_t it = s->occ_items[j];
        if (it < 0) {
            /* A cylinder occludes when the segment passes inside it. */
            const double *c = s->circ + 3 * (-1 - it);
            double t = ((c[0] - px) * ex + (c[1] - py) * ey) * inv_len2;
            if (t < 0.0) t = 0.0;
            if (t > 1.0) t = 1.0;
            double dx = px + t * ex - c[0];
            double dy = py + t * ey - c[1];
            if (dx * dx + dy * dy < c[2] * c[2]) return 1;
            continue;
        }
        const double *sg = s->seg + 5 * it;
        double denom = ex * sg[3] - ey * sg[2];
        if (fabs(denom) < 1e-15) continue;
        double wx = sg[0] - px, wy = sg[1] - py;
        double un = wx * sg[3] - wy * sg[2];
        double qn = wx * ey - wy * ex;
        uint64_t neg = sign_if_negative(denom);
        denom = flip_sign(denom, neg);
        un = flip_sign(un, neg);
        qn = flip_sign(qn, neg);
        /* Both parameters un / denom and qn / denom in [0, 1]: they cross. */
        if (un >= 0.0 && un <= denom && qn >= 0.0 && qn <= denom) return 1;
    }
    return 0;
}

/* Webots LightSensor irradiance E = att * (ambient + I * max(0, N.L)) with
 * att = 1 / (a1 + a2 d + a3 d^2); the direct term is dropped when an
 * obstacle is between the sensor and the light. With the unnormalised
 * ndotl = d * cos(incidence), a lit sensor's E is computed with a single
 * division as (ambient d + I ndotl) / (d (a1 + a2 d + a3 d^2)).
 *
 * It is computed for a block of m robots in three passes: the geometry of
 * both light sensors of every robot (arithmetic only, which the compiler
 * vectorises), then which sensors are lit (facing the light, and not
 * occluded: the branchy part), then the division, whose operands are
 * selected rather than branched on. */
typedef struct {
    double px[2 * CFQL_SIM_BLOCK], py[2 * CFQL_SIM_BLOCK];
    double d2[2 * CFQL_SIM_BLOCK], d[2 * CFQL_SIM_BLOCK];
    double ndotl[2 * CFQL_SIM_BLOCK], att[2 * CFQL_SIM_BLOCK];
    int64_t lit[2 * CFQL_SIM_BLOCK];
} light_block_t;

CFQL_SIM_CLONES static void light_geometry(const cfql_sim_scene_t *s, int32_t m,
                                           const double *restrict pose,
                                           const double *restrict cs,
                                           light_block_t *restrict lb)
{
    /* Local copies of the constants: the compiler then knows that the stores
     * into the block cannot change them, and vectorises the loop. */
    const double lc0 = s->light_cos[0], ls0 = s->light_sin[0];
    const double lc1 = s->light_cos[1], ls1 = s->light_sin[1];
    const double r = s->radius, lxp = s->light_x, lyp = s->light_y;
    const double a1 = s->att[0], a2 = s->att[1], a3 = s->att[2];
    for (int32_t i = 0; i < m; i++) {
        double c = cs[2 * i], sn = cs[2 * i + 1], x = pose[3 * i], y = pose[3 * i + 1];
        for (int32_t side = 0; side < 2; side++) {
            /* The sensor on the rim, with its outward normal along its direction. */
            double lc = side ? lc1 : lc0, ls = side ? ls1 : ls0;
            double nx = c * lc - sn * ls;
            double ny = sn * lc + c * ls;
            double px = x + r * nx, py = y + r * ny;
            double lx = lxp - px, ly = lyp - py;
            double d2 = lx * lx + ly * ly;
            double d = sqrt(d2);
            int32_t j = 2 * i + side;
            lb->px[j] = px;
            lb->py[j] = py;
            lb->d2[j] = d2;
            lb->d[j] = d;
            lb->ndotl[j] = nx * lx + ny * ly;
            lb->att[j] = a1 + a2 * d + a3 * d2;
        }
    }
}

CFQL_SIM_CLONES static void light_irradiance(const cfql_sim_scene_t *s, int32_t n,
                                             const light_block_t *restrict lb,
                                             double *restrict e)
{
    const double amb = s->light_ambient, inten = s->light_intensity;
    for (int32_t j = 0; j < n; j++) {
        /* Both operand pairs are computed, then selected (no branch). */
        double lit_num = amb * lb->d[j] + inten * lb->ndotl[j];
        double lit_den = lb->d[j] * lb->att[j];
        uint64_t mask = (uint64_t)0 - (uint64_t)(lb->lit[j] != 0);
        e[j] = select_bits(mask, lit_num, amb) / select_bits(mask, lit_den, lb->att[j]);
    }
}

/* The grid cells of m robots and the origins of their IR sensors, on the rim where each
 * sensor's axis leaves the body (left, right), in a loop the compiler vectorises. Local
 * copies of the constants let it know that the stores cannot change them; the cell is
 * cell_of's. */
CFQL_SIM_CLONES static void ir_origins(const cfql_sim_scene_t *s, int32_t m,
                                       const double *restrict pose, const double *restrict cs,
                                       int32_t *restrict cell, double *restrict ox,
                                       double *restrict oy)
{
    const double a0 = s->ir_axis[0], a1 = s->ir_axis[1], a2 = s->ir_axis[2], a3 = s->ir_axis[3];
    const double r = s->radius, g = s->grid_inv_cell;
    const double mx = (double)(s->grid_nx - 1), my = (double)(s->grid_ny - 1);
    const int32_t nx = s->grid_nx;
    for (int32_t i = 0; i < m; i++) {
        double x = pose[3 * i], y = pose[3 * i + 1], c = cs[2 * i], sn = cs[2 * i + 1];
        double fx = x * g, fy = y * g;
        fx = fx > 0.0 ? fx : 0.0;
        fx = fx < mx ? fx : mx;
        fy = fy > 0.0 ? fy : 0.0;
        fy = fy < my ? fy : my;
        cell[i] = (int32_t)fy * nx + (int32_t)fx;
        double lx = c * a0 - sn * a1, ly = sn * a0 + c * a1;
        double rx = c * a2 - sn * a3, ry = sn * a2 + c * a3;
        ox[2 * i] = x + r * lx;
        oy[2 * i] = y + r * ly;
        ox[2 * i + 1] = x + r * rx;
        oy[2 * i + 1] = y + r * ry;
    }
}

/* The directions of ray r of both IR sensors of m robots and their ray lists (see
 * kernel.h), in a loop the compiler vectorises. */
CFQL_SIM_CLONES static void ir_directions(const cfql_sim_scene_t *s, int32_t m, int32_t r,
                                          const double *restrict cs,
                                          const int32_t *restrict cell, double *restrict ux,
                                          double *restrict uy, int32_t *restrict list)
{
    const int32_t nr = s->ir_rays, base = r * s->grid_nx * s->grid_ny;
    const double l0 = s->ir_dir[2 * r], l1 = s->ir_dir[2 * r + 1];
    const double r0 = s->ir_dir[2 * (nr + r)], r1 = s->ir_dir[2 * (nr + r) + 1];
    for (int32_t i = 0; i < m; i++) {
        double c = cs[2 * i], sn = cs[2 * i + 1];
        double lu = c * l0 - sn * l1, lv = sn * l0 + c * l1;
        double ru = c * r0 - sn * r1, rv = sn * r0 + c * r1;
        ux[2 * i] = lu;
        uy[2 * i] = lv;
        ux[2 * i + 1] = ru;
        uy[2 * i + 1] = rv;
        list[2 * i] = 8 * (base + cell[i]) + octant(lu, lv);
        list[2 * i + 1] = 8 * (base + cell[i]) + octant(ru, rv);
    }
}

/* The IR distances of m robots, and their grid cells. Ray by ray (the r-th
 * ray of both sensors of every robot), the rays are set up and those whose
 * list is not empty are listed (without branches); only those are cast, the
 * others see nothing. With several rays, each sensor's distance is then the
 * weighted sum of its rays' distances, added up in ray order (Webots). */
static void ir_block(const cfql_sim_scene_t *s, int32_t m, const double *pose, const double *cs,
                     double range, int32_t *cell, double *dist)
{
    double ox[2 * CFQL_SIM_BLOCK], oy[2 * CFQL_SIM_BLOCK];
    double ux[2 * CFQL_SIM_BLOCK], uy[2 * CFQL_SIM_BLOCK], d[2 * CFQL_SIM_BLOCK];
    int32_t list[2 * CFQL_SIM_BLOCK], todo[2 * CFQL_SIM_BLOCK];
    int32_t nr = s->ir_rays;
    ir_origins(s, m, pose, cs, cell, ox, oy);
    for (int32_t j = 0; j < 2 * m; j++) dist[j] = 0.0;
    for (int32_t r = 0; r < nr; r++) {
        int32_t nt = 0;
        ir_directions(s, m, r, cs, cell, ux, uy, list);
        for (int32_t j = 0; j < 2 * m; j++) {
            int32_t l = list[j];
            d[j] = range;
            todo[nt] = j;
            nt += s->ray_start[l] != s->ray_start[l + 1];
        }
        for (int32_t t = 0; t < nt; t++) {
            int32_t j = todo[t];
            d[j] = ray_cast(s, list[j], ox[j], oy[j], ux[j], uy[j], range);
        }
        if (nr == 1) {
            for (int32_t j = 0; j < 2 * m; j++) dist[j] = d[j];
        } else {
            for (int32_t j = 0; j < 2 * m; j++) dist[j] += d[j] * s->ir_weight[r];
        }
    }
}

/* The readings of m robots (rows of out) from their IR distances and light irradiances (two
 * per robot, left then right) and their noise words (NULL: noise off): the lookups and ADC
 * conversions of all of them in bulk. An IR deviate is only made for a non-zero reading with
 * noise, which is rare, so those are listed (without branches) and made one by one; the
 * light deviates are made in bulk (light_normals). Without a deviate z is 0 (adc_block). */
static void readings_block(const cfql_sim_scene_t *s, int32_t m, const double *dist,
                           const double *irr, const uint32_t *noise, uint16_t *out)
{
    double v[2 * CFQL_SIM_BLOCK], nz[2 * CFQL_SIM_BLOCK], z[2 * CFQL_SIM_BLOCK];
    int32_t ir[2 * CFQL_SIM_BLOCK], light[2 * CFQL_SIM_BLOCK], todo[2 * CFQL_SIM_BLOCK], nt = 0;
    lookup_block(s->ir_table, s->ir_in, s->ir_inv_width, s->ir_bin, s->ir_rows, 2 * m, dist, v,
                 nz);
    for (int32_t j = 0; j < 2 * m; j++) {
        z[j] = 0.0;
        todo[nt] = j;
        nt += noise != NULL && v[j] != 0.0 && nz[j] != 0.0;
    }
    for (int32_t t = 0; t < nt; t++) {
        int32_t j = todo[t];
        z[j] = normal_from_bits(noise[4 * (j >> 1) + (j & 1)]);
    }
    adc_block(s, 2 * m, v, nz, z, ir);
    lookup_block(s->light_table, s->light_in, s->light_inv_width, s->light_bin, s->light_rows,
                 2 * m, irr, v, nz);
    if (noise != NULL) {
        light_normals(m, noise, z);
    } else {
        for (int32_t j = 0; j < 2 * m; j++) z[j] = 0.0;
    }
    adc_block(s, 2 * m, v, nz, z, light);
    for (int32_t i = 0; i < m; i++) {
        out[4 * i] = (uint16_t)ir[2 * i];
        out[4 * i + 1] = (uint16_t)ir[2 * i + 1];
        out[4 * i + 2] = (uint16_t)light[2 * i];
        out[4 * i + 3] = (uint16_t)light[2 * i + 1];
    }
}

/* Senses robots [lo, hi) block by block, in passes over the block: the
 * geometry of every robot first, then the deviates of the light words, then
 * the lookups and ADC conversions. The robots of a pass are independent, so
 * the processor overlaps one robot's divisions and table searches with the
 * next robot's work instead of waiting for each in turn. */
static void sense_range(const cfql_sim_scene_t *s, int32_t lo, int32_t hi, const double *pose,
                        const double *cs, const uint32_t *noise, uint16_t *out)
{
    double dist[2 * CFQL_SIM_BLOCK], irr[2 * CFQL_SIM_BLOCK];
    int32_t cell[CFQL_SIM_BLOCK];
    light_block_t lb;
    double range = s->ir_in[s->ir_rows - 1];
    int noisy = noise != NULL;
    for (int32_t b = lo; b < hi; b += CFQL_SIM_BLOCK) {
        int32_t m = hi - b < CFQL_SIM_BLOCK ? hi - b : CFQL_SIM_BLOCK;
        ir_block(s, m, pose + 3 * b, cs + 2 * b, range, cell, dist);
        light_geometry(s, m, pose + 3 * b, cs + 2 * b, &lb);
        /* A sensor facing the light is lit unless an obstacle of its cell's
         * shadow list occludes it: the sensors that need the test are listed
         * first (without branches), then tested. */
        int32_t todo[2 * CFQL_SIM_BLOCK], nt = 0;
        for (int32_t j = 0; j < 2 * m; j++) {
            int32_t k = cell[j >> 1];
            int64_t facing = lb.ndotl[j] > 0.0;
            lb.lit[j] = facing;
            todo[nt] = j;
            nt += (int32_t)(facing & (s->occ_start[k] != s->occ_start[k + 1]));
        }
        for (int32_t t = 0; t < nt; t++) {
            int32_t j = todo[t];
            lb.lit[j] = !occluded(s, cell[j >> 1], lb.px[j], lb.py[j], lb.d2[j]);
        }
        light_irradiance(s, 2 * m, &lb, irr);
        readings_block(s, m, dist, irr, noisy ? noise + 4 * b : NULL, out + 4 * b);
    }
}

void cfql_sim_sense(const cfql_sim_scene_t *scene, int32_t n, const double *pose,
                    const double *cs, const uint32_t *noise, uint16_t *out)
{
#ifdef _OPENMP
    if (use_threads(scene, n)) {
#pragma omp parallel num_threads(scene->threads)
        {
            int32_t lo, hi;
            share(n, omp_get_thread_num(), omp_get_num_threads(), &lo, &hi);
            sense_range(scene, lo, hi, pose, cs, noise, out);
        }
        return;
    }
#endif
    sense_range(scene, 0, n, pose, cs, noise, out);
}

void cfql_sim_headings(int32_t n, const double *pose, double *cs)
{
    for (int32_t i = 0; i < n; i++) {
        cs[2 * i] = cos(pose[3 * i + 2]);
        cs[2 * i + 1] = sin(pose[3 * i + 2]);
    }
}

static inline double clamp_speed(int16_t cmd, int32_t limit)
{
    int32_t v = cmd;
    if (v > limit) v = limit;
    if (v < -limit) v = -limit;
    return (double)v;
}

/* cos and sin of a half-turn h with |h| < 0.1 rad by Taylor series to the
 * h^8 term: the first omitted term is below 3e-17, under half an ulp of 1,
 * and the step then needs no trigonometric call besides the new heading's. */
static inline void small_sincos(double h, double *sinc, double *ch)
{
    double h2 = h * h;
    *sinc = 1.0 - h2 * (1.0 / 6.0) * (1.0 - h2 * (1.0 / 20.0) * (1.0 - h2 * (1.0 / 42.0)
                * (1.0 - h2 * (1.0 / 72.0))));
    *ch = 1.0 - h2 * 0.5 * (1.0 - h2 * (1.0 / 12.0) * (1.0 - h2 * (1.0 / 30.0)
                * (1.0 - h2 * (1.0 / 56.0))));
}

/* The body's speed v (m/s) and the step's turn dth (rad) from the wheel commands, with
 * Webots' uniform slip noise: the same operations as kinematics_block's. */
static inline void wheel_motion(const cfql_sim_scene_t *s, const int16_t *w,
                                const uint32_t *slip, double *v, double *dth)
{
    /* Wheel angular speeds in rad/s; each scaled by a uniform factor in 1 +- slip_noise. */
    double wl = clamp_speed(w[0], s->speed_limit) * s->speed_unit;
    double wr = clamp_speed(w[1], s->speed_limit) * s->speed_unit;
    if (slip != NULL) {
        wl = wl * (1.0 + s->slip_noise * (2.0 * unit_from_bits(slip[0]) - 1.0));
        wr = wr * (1.0 + s->slip_noise * (2.0 * unit_from_bits(slip[1]) - 1.0));
    }
    /* DifferentialWheels: v = R (wl + wr) / 2, omega = R (wr - wl) / L. */
    *v = s->wheel_radius * (wl + wr) * 0.5;
    double om = s->wheel_radius * (wr - wl) / s->axle;
    *dth = om * s->dt;
}

/* The pose q at fraction t in [0, 1] of a step of speed v and turn dth from pose p (cached
 * cos and sin cs): the exact arc over the time t dt, whose chord v t dt sin(h)/h runs along
 * the mean heading theta + h, h = t dth / 2, the cos and sin of which come from rotating cs
 * by h. At t = 1 it is the whole step (1 * x is x exactly). */
static void arc_pose(const cfql_sim_scene_t *s, const double *p, const double *cs, double v,
                     double dth, double t, double *q)
{
    double turn = t * dth;
    double h = 0.5 * turn;
    double sinc, ch;
    if (fabs(h) < 0.1) {
        small_sincos(h, &sinc, &ch);
    } else {
        sinc = sin(h) / h;
        ch = cos(h);
    }
    double sh = h * sinc;
    double cm = cs[0] * ch - cs[1] * sh;
    double sm = cs[1] * ch + cs[0] * sh;
    double chord = v * (t * s->dt) * sinc;
    q[0] = p[0] + chord * cm;
    q[1] = p[1] + chord * sm;
    double nth = p[2] + turn;
    if (nth > M_PI) nth -= 2.0 * M_PI;
    else if (nth <= -M_PI) nth += 2.0 * M_PI;
    q[2] = nth;
}

/* The pose one robot would reach in one control step if nothing were in the
 * way: (x, y) and the new heading, with dth = 0 when it does not turn. */
static inline void kinematics_one(const cfql_sim_scene_t *s, const double *p, const double *cs,
                                  const int16_t *w, const uint32_t *slip, double *q,
                                  double *dth_out)
{
    double v, dth;
    wheel_motion(s, w, slip, &v, &dth);
    arc_pose(s, p, cs, v, dth, 1.0, q);
    *dth_out = dth;
}

/* Overlap test of a contact: against its candidates, or the grid's lists when there were
 * too many (nc < 0); the same result either way (contact_candidates). */
static inline int contact_overlaps(const cfql_sim_scene_t *s, const int32_t *cand, int32_t nc,
                                   const double *q)
{
    return nc >= 0 ? cand_overlaps(s, cand, nc, q[0], q[1]) : body_overlaps(s, q[0], q[1]);
}

/* One colliding robot's search (contact_block): its step's speed v and turn dth, and the
 * primitives it can meet. */
typedef struct {
    double v, dth;
    int32_t nc;
    int32_t cand[CFQL_SIM_CONTACT_MAX];
} contact_t;

/* The fraction of the step at which the arc first overlaps something, on the grid of
 * CFQL_SIM_CONTACT_SPLIT^-CFQL_SIM_CONTACT_ROUNDS (the end, fraction 1, overlaps): each
 * round splits the interval that holds it into CFQL_SIM_CONTACT_SPLIT parts, tests the
 * inner points (independent tests the processor overlaps, where a bisection would wait for
 * each) and keeps the part before the first that overlaps. q becomes the pose at the last
 * free point, lo (or stays the start), and the turn made, lo * dth, is returned. */
static double contact_search(const cfql_sim_scene_t *s, const double *p, const double *cs,
                             const contact_t *c, double *q)
{
    double lo = 0.0, width = 1.0;
    for (int k = 0; k < CFQL_SIM_CONTACT_ROUNDS; k++) {
        double at[3 * (CFQL_SIM_CONTACT_SPLIT - 1)];
        int32_t first = CFQL_SIM_CONTACT_SPLIT;
        width *= 1.0 / CFQL_SIM_CONTACT_SPLIT;
        for (int32_t j = CFQL_SIM_CONTACT_SPLIT - 1; j >= 1; j--) {
            double *m = at + 3 * (j - 1);
            arc_pose(s, p, cs, c->v, c->dth, lo + (double)j * width, m);
            first = contact_overlaps(s, c->cand, c->nc, m) ? j : first;
        }
        if (first > 1) {
            const double *m = at + 3 * (first - 2);
            q[0] = m[0];
            q[1] = m[1];
            q[2] = m[2];
        }
        lo += (double)(first - 1) * width;
    }
    return lo * c->dth;
}

/* Signed clearance of the body centred at (x, y) from the n primitives cand: the least
 * distance minus reach, negative when overlapping. Only contact_guess's estimate: the
 * overlap tests decide. */
static double cand_clearance(const cfql_sim_scene_t *s, const int32_t *cand, int32_t n,
                             double x, double y)
{
    double best = INFINITY, r = s->radius;
    for (int32_t j = 0; j < n; j++) {
        int32_t it = cand[j];
        double d;
        if (it >= 0) {
            d = sqrt(seg_dist2(s->seg + 5 * it, x, y)) - r;
        } else {
            const double *c = s->circ + 3 * (-1 - it);
            double dx = x - c[0], dy = y - c[1];
            d = sqrt(dx * dx + dy * dy) - (r + c[2]);
        }
        best = d < best ? d : best;
    }
    return best;
}

/* The secant through (tl, cl) and (th, ch): where the clearance, taken as linear in the
 * fraction of the step, is 0. NaN when the points do not bracket 0. */
static inline double secant(double tl, double cl, double th, double ch)
{
    return cl > ch ? tl + cl * (th - tl) / (cl - ch) : NAN;
}

/* A guess at the grid point before the first contact (the grid of contact_search), from the
 * clearance at the start and at the end pose `end` refined by CFQL_SIM_CONTACT_SECANTS
 * steps of regula falsi: exact for a straight path towards a flat wall, close for the short
 * arcs of a step. Returns the grid index j (the fraction j * CFQL_SIM_CONTACT_STEP), or -1
 * when there is no guess. */
static int32_t contact_guess(const cfql_sim_scene_t *s, const double *p, const double *cs,
                             const contact_t *e, const double *end)
{
    double tl = 0.0, cl = cand_clearance(s, e->cand, e->nc, p[0], p[1]);
    double th = 1.0, ch = cand_clearance(s, e->cand, e->nc, end[0], end[1]);
    for (int k = 0; k < CFQL_SIM_CONTACT_SECANTS; k++) {
        double m[3], t = secant(tl, cl, th, ch);
        if (!(t > tl && t < th)) break;
        arc_pose(s, p, cs, e->v, e->dth, t, m);
        double c = cand_clearance(s, e->cand, e->nc, m[0], m[1]);
        int clear = c >= 0.0;
        tl = clear ? t : tl;
        cl = clear ? c : cl;
        th = clear ? th : t;
        ch = clear ? ch : c;
    }
    double g = secant(tl, cl, th, ch) * (1.0 / CFQL_SIM_CONTACT_STEP);
    return g >= 0.0 && g < 1.0 / CFQL_SIM_CONTACT_STEP ? (int32_t)g : -1;
}

/* True when grid point j is free and j + 1 overlaps: then j is where contact_search ends
 * whenever the overlap, once begun, lasts to the end of the step. q becomes pose j. */
static int contact_check(const cfql_sim_scene_t *s, const double *p, const double *cs,
                         const contact_t *e, int32_t j, double *q)
{
    double lo[3], hi[3];
    arc_pose(s, p, cs, e->v, e->dth, (double)j * CFQL_SIM_CONTACT_STEP, lo);
    arc_pose(s, p, cs, e->v, e->dth, (double)(j + 1) * CFQL_SIM_CONTACT_STEP, hi);
    if (contact_overlaps(s, e->cand, e->nc, lo) || !contact_overlaps(s, e->cand, e->nc, hi))
        return 0;
    q[0] = lo[0];
    q[1] = lo[1];
    q[2] = lo[2];
    return 1;
}

/* Steps whose end pose overlaps something advance only as far along their own arcs as is
 * free, heading and position together: a wheeled robot's turn and its forward motion are one
 * motion, so there is no turn without its translation and no sliding. For each of the nc
 * robots rows[] of the block starting at robot b, the pose in q becomes the pose at the
 * last free fraction of the step before its first contact, found within
 * CFQL_SIM_CONTACT_SPLIT^-CFQL_SIM_CONTACT_ROUNDS of the step (contact_search), or the start
 * itself, and its dth the turn made (0 at the start). When the pose at the finest grid's
 * first point already overlaps, the robot stays at its start at once: the usual case of a
 * robot pressed against a wall. Otherwise a guess from the clearance (contact_guess) that
 * checks out (contact_check) saves the search: the same point whenever the overlap, once
 * begun, lasts to the end of the step. Every pose kept was tested free, so the body never ends
 * overlapping. A pure turn (v = 0) never comes here: its end centre is its start. The tests
 * read only the primitives the step can reach (contact_candidates): its path stays within
 * the arc length |v| dt of the start (padded against rounding). */
static void contact_block(const cfql_sim_scene_t *s, int32_t b, const int32_t *rows, int32_t nc,
                          const double *pose, const double *cs, const int16_t *wheels,
                          const uint32_t *slip, double *q, double *dth)
{
    for (int32_t j = 0; j < nc; j++) {
        int32_t i = rows[j], r = b + i;
        const double *p = pose + 3 * r, *c = cs + 2 * r;
        double *qi = q + 3 * i, first[3], end[3] = {qi[0], qi[1], qi[2]};
        contact_t e;
        wheel_motion(s, wheels + 2 * r, slip != NULL ? slip + 2 * r : NULL, &e.v, &e.dth);
        qi[0] = p[0];
        qi[1] = p[1];
        qi[2] = p[2];
        dth[i] = 0.0;
        arc_pose(s, p, c, e.v, e.dth, CFQL_SIM_CONTACT_STEP, first);
        if (body_overlaps(s, first[0], first[1])) continue;
        double len = fabs(e.v) * s->dt * (1.0 + 1e-6) + 1e-12;
        e.nc = contact_candidates(s, p[0], p[1], len, e.cand, CFQL_SIM_CONTACT_MAX);
        int32_t g = e.nc >= 0 ? contact_guess(s, p, c, &e, end) : -1;
        if (g > 0 && contact_check(s, p, c, &e, g, qi)) {
            dth[i] = (double)g * CFQL_SIM_CONTACT_STEP * e.dth;
            continue;
        }
        dth[i] = contact_search(s, p, c, &e, qi);
    }
}

/* The unobstructed moves of m robots (as kinematics_one) in one loop that
 * the compiler vectorises: integer clamps, the slip factors (1 without
 * slip, which leaves a wheel speed unchanged), the Taylor half-turn and the
 * heading wrap done with selects. Robots whose half-turn is 0.1 rad or more
 * (never with the default speed limit) are redone by kinematics_one. */
CFQL_SIM_CLONES static void kinematics_block(const cfql_sim_scene_t *s, int32_t m,
                                             const double *restrict pose,
                                             const double *restrict cs,
                                             const int16_t *restrict w,
                                             const uint32_t *restrict slip,
                                             double *restrict q, double *restrict dth)
{
    const int32_t lim = s->speed_limit;
    const double unit = s->speed_unit, sn = s->slip_noise, rw = s->wheel_radius;
    const double axle = s->axle, dt = s->dt, two_pi = 2.0 * M_PI;
    double fl[CFQL_SIM_BLOCK], fr[CFQL_SIM_BLOCK];
    if (slip != NULL) {
        for (int32_t i = 0; i < m; i++) {
            /* unit_from_bits, with (double)b through a signed conversion. */
            double bl = (double)(int32_t)(slip[2 * i] ^ 0x80000000u) + 2147483648.0;
            double br = (double)(int32_t)(slip[2 * i + 1] ^ 0x80000000u) + 2147483648.0;
            fl[i] = 1.0 + sn * (2.0 * ((bl + 0.5) * (1.0 / 4294967296.0)) - 1.0);
            fr[i] = 1.0 + sn * (2.0 * ((br + 0.5) * (1.0 / 4294967296.0)) - 1.0);
        }
    } else {
        for (int32_t i = 0; i < m; i++) fl[i] = fr[i] = 1.0;
    }
    for (int32_t i = 0; i < m; i++) {
        int32_t cl = w[2 * i], cr = w[2 * i + 1];
        cl = cl > lim ? lim : cl;
        cl = cl < -lim ? -lim : cl;
        cr = cr > lim ? lim : cr;
        cr = cr < -lim ? -lim : cr;
        double wl = (double)cl * unit * fl[i];
        double wr = (double)cr * unit * fr[i];
        double v = rw * (wl + wr) * 0.5;
        double om = rw * (wr - wl) / axle;
        double dt_th = om * dt;
        double h = 0.5 * dt_th;
        double h2 = h * h;
        double sinc = 1.0 - h2 * (1.0 / 6.0) * (1.0 - h2 * (1.0 / 20.0) * (1.0 - h2 * (1.0 / 42.0)
                      * (1.0 - h2 * (1.0 / 72.0))));
        double ch = 1.0 - h2 * 0.5 * (1.0 - h2 * (1.0 / 12.0) * (1.0 - h2 * (1.0 / 30.0)
                    * (1.0 - h2 * (1.0 / 56.0))));
        double shh = h * sinc;
        double c = cs[2 * i], snt = cs[2 * i + 1];
        double cm = c * ch - snt * shh;
        double sm = snt * ch + c * shh;
        double chord = v * dt * sinc;
        q[3 * i] = pose[3 * i] + chord * cm;
        q[3 * i + 1] = pose[3 * i + 1] + chord * sm;
        double nth = pose[3 * i + 2] + dt_th;
        double up = nth + two_pi, down = nth - two_pi;
        uint64_t over = (uint64_t)0 - (uint64_t)(nth > M_PI);
        uint64_t under = (uint64_t)0 - (uint64_t)(nth <= -M_PI);
        q[3 * i + 2] = select_bits(over, down, select_bits(under, up, nth));
        dth[i] = dt_th;
    }
}

/* Steps robots [lo, hi) block by block: the unobstructed moves of the whole
 * block first (independent arithmetic the processor overlaps), then the
 * collision tests, the contacts and the heading updates. */
static void step_range(const cfql_sim_scene_t *s, int32_t lo, int32_t hi, double *pose,
                       double *cs, const int16_t *wheels, const uint32_t *slip,
                       uint8_t *collided, int64_t *collisions)
{
    double q[3 * CFQL_SIM_BLOCK], dth[CFQL_SIM_BLOCK];
    for (int32_t b = lo; b < hi; b += CFQL_SIM_BLOCK) {
        int32_t m = hi - b < CFQL_SIM_BLOCK ? hi - b : CFQL_SIM_BLOCK;
        kinematics_block(s, m, pose + 3 * b, cs + 2 * b, wheels + 2 * b,
                         slip != NULL ? slip + 2 * b : NULL, q, dth);
        for (int32_t i = 0; i < m; i++) {
            if (fabs(0.5 * dth[i]) >= 0.1) {
                int32_t r = b + i;
                kinematics_one(s, pose + 3 * r, cs + 2 * r, wheels + 2 * r,
                               slip != NULL ? slip + 2 * r : NULL, q + 3 * i, dth + i);
            }
        }
        /* Kinematic mode: a move that would overlap a wall or obstacle stops where
         * its arc first meets it (contact_block), and it is a collision event. Only
         * moves ending in a cell with a non-empty collision list can overlap
         * anything: those are listed first (without branches), then tested; only
         * the robots that hit something pay for the contact (contact_block). */
        uint8_t hit[CFQL_SIM_BLOCK];
        int32_t todo[CFQL_SIM_BLOCK], nt = 0;
        for (int32_t i = 0; i < m; i++) {
            int32_t k = cell_of(s, q[3 * i], q[3 * i + 1]);
            hit[i] = 0;
            todo[nt] = i;
            nt += s->col_start[k] != s->col_start[k + 1];
        }
        int32_t rows[CFQL_SIM_BLOCK], nc = 0;
        for (int32_t t = 0; t < nt; t++) {
            int32_t i = todo[t];
            hit[i] = (uint8_t)body_overlaps(s, q[3 * i], q[3 * i + 1]);
            rows[nc] = i;
            nc += hit[i];
        }
        if (nc > 0) contact_block(s, b, rows, nc, pose, cs, wheels, slip, q, dth);
        for (int32_t i = 0; i < m; i++) {
            int32_t r = b + i;
            double *p = pose + 3 * r;
            collided[r] = hit[i];
            if (hit[i]) collisions[r] += 1;
            p[0] = q[3 * i];
            p[1] = q[3 * i + 1];
            if (dth[i] != 0.0) {
                /* A local copy lets the compiler make one sincos call of the two. */
                double nth = q[3 * i + 2];
                double cn = cos(nth), sn = sin(nth);
                p[2] = nth;
                cs[2 * r] = cn;
                cs[2 * r + 1] = sn;
            }
        }
    }
}

void cfql_sim_step(const cfql_sim_scene_t *scene, int32_t n, double *pose, double *cs,
                   const int16_t *wheels, const uint32_t *slip, uint8_t *collided,
                   int64_t *collisions)
{
#ifdef _OPENMP
    if (use_threads(scene, n)) {
#pragma omp parallel num_threads(scene->threads)
        {
            int32_t lo, hi;
            share(n, omp_get_thread_num(), omp_get_num_threads(), &lo, &hi);
            step_range(scene, lo, hi, pose, cs, wheels, slip, collided, collisions);
        }
        return;
    }
#endif
    step_range(scene, 0, n, pose, cs, wheels, slip, collided, collisions);
}

/* Steps, then senses, robots [lo, hi) block by block (each robot's sense
 * reads only its own new pose, so this equals a step pass and a sense pass). */
static void step_sense_range(const cfql_sim_scene_t *s, int32_t lo, int32_t hi, double *pose,
                             double *cs, const int16_t *wheels, const uint32_t *slip,
                             uint8_t *collided, int64_t *collisions, const uint32_t *noise,
                             uint16_t *out)
{
    for (int32_t b = lo; b < hi; b += CFQL_SIM_BLOCK) {
        int32_t e = hi - b < CFQL_SIM_BLOCK ? hi : b + CFQL_SIM_BLOCK;
        step_range(s, b, e, pose, cs, wheels, slip, collided, collisions);
        sense_range(s, b, e, pose, cs, noise, out);
    }
}

void cfql_sim_step_sense(const cfql_sim_scene_t *scene, int32_t n, double *pose, double *cs,
                         const int16_t *wheels, const uint32_t *slip, uint8_t *collided,
                         int64_t *collisions, const uint32_t *noise, uint16_t *out)
{
#ifdef _OPENMP
    if (use_threads(scene, n)) {
#pragma omp parallel num_threads(scene->threads)
        {
            int32_t lo, hi;
            share(n, omp_get_thread_num(), omp_get_num_threads(), &lo, &hi);
            step_sense_range(scene, lo, hi, pose, cs, wheels, slip, collided, collisions,
                             noise, out);
        }
        return;
    }
#endif
    step_sense_range(scene, 0, n, pose, cs, wheels, slip, collided, collisions, noise, out);
}

void cfql_sim_overlap(const cfql_sim_scene_t *scene, int32_t n, const double *pose,
                      uint8_t *overlap)
{
    for (int32_t i = 0; i < n; i++)
        overlap[i] = (uint8_t)body_overlaps(scene, pose[3 * i], pose[3 * i + 1]);
}
