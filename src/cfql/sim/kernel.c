/*
 * kernel.c - sensors and kinematics of the cfql simulator (see kernel.h).
 *
 * The models follow Webots, which the paper used (DESIGN.md section 5):
 * DifferentialWheels kinematics, a ray-cast infra-red DistanceSensor and a
 * LightSensor with attenuation, incidence factor and occlusion, both read
 * through Webots lookup tables. The arithmetic is written in the same order
 * as the plain-Python reference in tests/sim/reference.py, which must agree
 * with this file exactly, so do not reorder expressions without changing
 * both.
 */
#include "kernel.h"

#include <math.h>
#include <stddef.h>

#ifdef _OPENMP
#include <omp.h>
#endif

/* Below this many robots the thread start-up costs more than it saves. */
#define CFQL_SIM_PARALLEL_MIN 256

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

/* The grid cell of a robot centre; centres outside the arena use the
 * nearest border cell, whose list covers everything within the margin. */
static inline int32_t cell_of(const cfql_sim_scene_t *s, double x, double y)
{
    int32_t ix = (int32_t)(x * s->grid_inv_cell);
    int32_t iy = (int32_t)(y * s->grid_inv_cell);
    if (x < 0.0 || ix < 0) ix = 0;
    if (ix >= s->grid_nx) ix = s->grid_nx - 1;
    if (y < 0.0 || iy < 0) iy = 0;
    if (iy >= s->grid_ny) iy = s->grid_ny - 1;
    return iy * s->grid_nx + ix;
}

/* Webots lookup: linear interpolation of output and noise between rows,
 * input clamped to the first and last rows. */
static inline double lookup(const double *tab, const double *inv_width, int32_t rows, double x,
                     double *noise)
{
    if (x <= tab[0]) {
        *noise = tab[2];
        return tab[1];
    }
    for (int32_t i = 1; i < rows; i++) {
        const double *r1 = tab + 3 * i;
        if (x < r1[0]) {
            const double *r0 = r1 - 3;
            double f = (x - r0[0]) * inv_width[i - 1];
            *noise = r0[2] + (r1[2] - r0[2]) * f;
            return r0[1] + (r1[1] - r0[1]) * f;
        }
    }
    *noise = tab[3 * rows - 1];
    return tab[3 * rows - 2];
}

/* A uniform number in (0, 1) from 32 random bits (never 0 or 1). */
static inline double unit_from_bits(uint32_t b)
{
    return ((double)b + 0.5) * (1.0 / 4294967296.0);
}

/* A standard normal deviate from 32 random bits, by inverting the normal
 * CDF with Acklam's rational approximation (relative error below 1.15e-9):
 * one uniform in, one deviate out, so the number of random bits a step uses
 * is fixed and the transform can run in parallel. */
static double normal_from_bits(uint32_t b)
{
    static const double a[6] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                -2.759285104469687e+02, 1.383577518672690e+02,
                                -3.066479806614716e+01, 2.506628277459239e+00};
    static const double bb[5] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
    static const double c[6] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                -2.400758277161838e+00, -2.549732539343734e+00,
                                4.374664141464968e+00, 2.938163982698783e+00};
    static const double d[4] = {7.784695709041462e-03, 3.224671290700398e-01,
                                2.445134137142996e+00, 3.754408661907416e+00};
    double p = unit_from_bits(b);
    if (p < 0.02425 || p > 0.97575) {
        double tail = p < 0.5 ? p : 1.0 - p;
        double q = sqrt(-2.0 * log(tail));
        double x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5])
                   / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
        return p < 0.5 ? x : -x;
    }
    double q = p - 0.5;
    double r = q * q;
    return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q
           / (((((bb[0] * r + bb[1]) * r + bb[2]) * r + bb[3]) * r + bb[4]) * r + 1.0);
}

void cfql_sim_normals(int32_t n, const uint32_t *bits, double *out)
{
    for (int32_t i = 0; i < n; i++) out[i] = normal_from_bits(bits[i]);
}

/* A reading as the robot's ADC gives it: relative Gaussian noise
 * value * (1 + noise * z) as in Webots, rounded half up and clamped. */
static uint16_t adc(const cfql_sim_scene_t *s, double value, double noise, const uint32_t *z)
{
    double v = value;
    /* A zero reading or a zero noise entry is unchanged by the noise, so the
     * deviate is only computed when it matters (its word is used either way). */
    if (z != NULL && value != 0.0 && noise != 0.0) v = value * (1.0 + noise * normal_from_bits(*z));
    /* Round half up and clamp. For v + 0.5 >= 0 truncation equals floor(),
     * and anything below rounds to 0 either way, so no floor() call is needed. */
    v = v + 0.5;
    if (!(v >= 1.0)) return 0;
    if (v >= s->adc_max) return (uint16_t)s->adc_max;
    return (uint16_t)(int32_t)v;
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

/* Overlap of the body disc centred at (x, y) with any primitive of its cell.
 * Touching (distance equal to the radius) is allowed. */
static int body_overlaps(const cfql_sim_scene_t *s, double x, double y)
{
    int32_t k = cell_of(s, x, y);
    double r2 = s->radius * s->radius;
    for (int32_t j = s->cell_start[k]; j < s->cell_start[k + 1]; j++) {
        int32_t it = s->cell_items[j];
        if (it >= 0) {
            if (seg_dist2(s->seg + 5 * it, x, y) < r2) return 1;
        } else {
            const double *c = s->circ + 3 * (-1 - it);
            double dx = x - c[0], dy = y - c[1];
            double rr = s->radius + c[2];
            if (dx * dx + dy * dy < rr * rr) return 1;
        }
    }
    return 0;
}

/* Unit contact normal at a refused position (x, y): from the closest point of
 * the most deeply penetrating primitive of its cell towards (x, y). Returns 0
 * when there is none or the centre lies exactly on a primitive. */
static int contact_normal(const cfql_sim_scene_t *s, double x, double y, double *n)
{
    int32_t k = cell_of(s, x, y);
    double best = 0.0, bx = 0.0, by = 0.0, bd = 0.0;
    for (int32_t j = s->cell_start[k]; j < s->cell_start[k + 1]; j++) {
        int32_t it = s->cell_items[j];
        double dx, dy, reach;
        if (it >= 0) {
            const double *sg = s->seg + 5 * it;
            double t = ((x - sg[0]) * sg[2] + (y - sg[1]) * sg[3]) * sg[4];
            if (t < 0.0) t = 0.0;
            if (t > 1.0) t = 1.0;
            dx = x - (sg[0] + t * sg[2]);
            dy = y - (sg[1] + t * sg[3]);
            reach = s->radius;
        } else {
            const double *c = s->circ + 3 * (-1 - it);
            dx = x - c[0];
            dy = y - c[1];
            reach = s->radius + c[2];
        }
        double d = sqrt(dx * dx + dy * dy);
        if (reach - d > best) {
            best = reach - d;
            bx = dx;
            by = dy;
            bd = d;
        }
    }
    if (best <= 0.0 || bd == 0.0) return 0;
    n[0] = bx / bd;
    n[1] = by / bd;
    return 1;
}

/* Distance along the unit ray o + t u to the first primitive of cell k,
 * or tmax when nothing is hit before it. */
static double ray_cast(const cfql_sim_scene_t *s, int32_t k, double ox, double oy,
                       double ux, double uy, double tmax)
{
    double best = tmax;
    for (int32_t j = s->cell_start[k]; j < s->cell_start[k + 1]; j++) {
        int32_t it = s->cell_items[j];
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
            if (denom < 0.0) {
                denom = -denom;
                tn = -tn;
                qn = -qn;
            }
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
 * obstacles of the robot's shadow-map cell k can, and bounding circles
 * reject most of those before their edges are tested. */
static int occluded(const cfql_sim_scene_t *s, int32_t k, double px, double py, double d2)
{
    int32_t first = s->occ_start[k], last = s->occ_start[k + 1];
    if (first == last) return 0;
    double ex = s->light_x - px, ey = s->light_y - py;
    double inv_len2 = 1.0 / d2;
    for (int32_t j = first; j < last; j++) {
        int32_t o = s->occ_items[j];
        const double *bc = s->obs_bound + 3 * o;
        double t = ((bc[0] - px) * ex + (bc[1] - py) * ey) * inv_len2;
        if (t < 0.0) t = 0.0;
        if (t > 1.0) t = 1.0;
        double dx = px + t * ex - bc[0], dy = py + t * ey - bc[1];
        if (dx * dx + dy * dy > bc[2] * bc[2]) continue;
        const int32_t *pr = s->obs_prims + 3 * o;
        if (pr[0] == 1) {
            /* A cylinder occludes when the segment passes inside it. */
            const double *c = s->circ + 3 * pr[1];
            t = ((c[0] - px) * ex + (c[1] - py) * ey) * inv_len2;
            if (t < 0.0) t = 0.0;
            if (t > 1.0) t = 1.0;
            dx = px + t * ex - c[0];
            dy = py + t * ey - c[1];
            if (dx * dx + dy * dy < c[2] * c[2]) return 1;
            continue;
        }
        for (int32_t i = pr[1]; i < pr[1] + pr[2]; i++) {
            const double *sg = s->seg + 5 * i;
            double denom = ex * sg[3] - ey * sg[2];
            if (fabs(denom) < 1e-15) continue;
            double wx = sg[0] - px, wy = sg[1] - py;
            double un = wx * sg[3] - wy * sg[2];
            double qn = wx * ey - wy * ex;
            if (denom < 0.0) {
                denom = -denom;
                un = -un;
                qn = -qn;
            }
            /* Both parameters un / denom and qn / denom in [0, 1]: they cross. */
            if (un >= 0.0 && un <= denom && qn >= 0.0 && qn <= denom) return 1;
        }
    }
    return 0;
}

/* Webots LightSensor irradiance E = att * (ambient + I * max(0, N.L)) with
 * att = 1 / (a1 + a2 d + a3 d^2); the direct term is dropped when an
 * obstacle is between the sensor and the light. With the unnormalised
 * ndotl = d * cos(incidence), a lit sensor's E is computed with a single
 * division as (ambient d + I ndotl) / (d (a1 + a2 d + a3 d^2)). */
static double irradiance(const cfql_sim_scene_t *s, int32_t k, double px, double py, double nx,
                         double ny)
{
    double lx = s->light_x - px, ly = s->light_y - py;
    double d2 = lx * lx + ly * ly;
    double d = sqrt(d2);
    double ndotl = nx * lx + ny * ly;
    double att = s->att[0] + s->att[1] * d + s->att[2] * d2;
    if (ndotl > 0.0 && !occluded(s, k, px, py, d2))
        return (s->light_ambient * d + s->light_intensity * ndotl) / (d * att);
    return s->light_ambient / att;
}

static void sense_one(const cfql_sim_scene_t *s, const double *p, const double *cs,
                      const uint32_t *z, uint16_t *out)
{
    double x = p[0], y = p[1];
    double c = cs[0], sn = cs[1];
    int32_t k = cell_of(s, x, y);
    double range = s->ir_table[3 * (s->ir_rows - 1)];
    double noise;
    for (int i = 0; i < 2; i++) {
        /* IR sensor i on the rim, looking along heading + angle_i. */
        double ux = c * s->ir_cos[i] - sn * s->ir_sin[i];
        double uy = sn * s->ir_cos[i] + c * s->ir_sin[i];
        double ox = x + s->radius * ux, oy = y + s->radius * uy;
        double dist = ray_cast(s, k, ox, oy, ux, uy, range);
        double v = lookup(s->ir_table, s->ir_inv_width, s->ir_rows, dist, &noise);
        out[i] = adc(s, v, noise, z != NULL ? z + i : NULL);
    }
    for (int i = 0; i < 2; i++) {
        double nx = c * s->light_cos[i] - sn * s->light_sin[i];
        double ny = sn * s->light_cos[i] + c * s->light_sin[i];
        double px = x + s->radius * nx, py = y + s->radius * ny;
        double e = irradiance(s, k, px, py, nx, ny);
        double v = lookup(s->light_table, s->light_inv_width, s->light_rows, e, &noise);
        out[2 + i] = adc(s, v, noise, z != NULL ? z + 2 + i : NULL);
    }
}

void cfql_sim_sense(const cfql_sim_scene_t *scene, int32_t n, const double *pose,
                    const double *cs, const uint32_t *noise, uint16_t *out)
{
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(scene->threads > 1 ? scene->threads : 1) \
    if (n >= CFQL_SIM_PARALLEL_MIN && scene->threads > 1)
#endif
    for (int32_t i = 0; i < n; i++)
        sense_one(scene, pose + 3 * i, cs + 2 * i, noise != NULL ? noise + 4 * i : NULL,
                  out + 4 * i);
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

static void step_one(const cfql_sim_scene_t *s, double *p, double *cs, const int16_t *w,
                     const uint32_t *slip, uint8_t *collided, int64_t *count)
{
    /* Wheel angular speeds in rad/s, with Webots' uniform slip noise. */
    double wl = clamp_speed(w[0], s->speed_limit) * s->speed_unit;
    double wr = clamp_speed(w[1], s->speed_limit) * s->speed_unit;
    if (slip != NULL) {
        /* Each wheel's speed is scaled by a uniform factor in 1 +- slip_noise. */
        wl = wl * (1.0 + s->slip_noise * (2.0 * unit_from_bits(slip[0]) - 1.0));
        wr = wr * (1.0 + s->slip_noise * (2.0 * unit_from_bits(slip[1]) - 1.0));
    }
    /* DifferentialWheels: v = R (wl + wr) / 2, omega = R (wr - wl) / L. */
    double v = s->wheel_radius * (wl + wr) * 0.5;
    double om = s->wheel_radius * (wr - wl) / s->axle;
    double dth = om * s->dt;
    double h = 0.5 * dth;
    /* Exact arc over the step: the chord v dt sin(h)/h runs along the mean
     * heading theta + h, whose cos and sin come from rotating the cached
     * cos and sin of theta by h. */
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
    double chord = v * s->dt * sinc;
    double nx = p[0] + chord * cm;
    double ny = p[1] + chord * sm;
    double nth = p[2] + dth;
    if (nth > M_PI) nth -= 2.0 * M_PI;
    else if (nth <= -M_PI) nth += 2.0 * M_PI;
    /* Kinematic mode: a move into a wall or obstacle is not applied as it is.
     * The body is a disc, so its turn never causes an overlap and is kept; of
     * the translation, only the part along the contact surface is kept (the
     * robot slides along the wall, as a Webots robot pushed against it does),
     * and only if that position is free. Either way it is a collision event. */
    if (body_overlaps(s, nx, ny)) {
        double n[2];
        *collided = 1;
        *count += 1;
        if (contact_normal(s, nx, ny, n)) {
            double dx = nx - p[0], dy = ny - p[1];
            double dn = dx * n[0] + dy * n[1];
            if (dn < 0.0) {
                double sx = p[0] + (dx - dn * n[0]);
                double sy = p[1] + (dy - dn * n[1]);
                if (!body_overlaps(s, sx, sy)) {
                    p[0] = sx;
                    p[1] = sy;
                }
            }
        }
    } else {
        *collided = 0;
        p[0] = nx;
        p[1] = ny;
    }
    if (dth != 0.0) {
        p[2] = nth;
        cs[0] = cos(nth);
        cs[1] = sin(nth);
    }
}

void cfql_sim_step(const cfql_sim_scene_t *scene, int32_t n, double *pose, double *cs,
                   const int16_t *wheels, const uint32_t *slip, uint8_t *collided,
                   int64_t *collisions)
{
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(scene->threads > 1 ? scene->threads : 1) \
    if (n >= CFQL_SIM_PARALLEL_MIN && scene->threads > 1)
#endif
    for (int32_t i = 0; i < n; i++)
        step_one(scene, pose + 3 * i, cs + 2 * i, wheels + 2 * i, slip != NULL ? slip + 2 * i : NULL,
                 collided + i, collisions + i);
}

void cfql_sim_overlap(const cfql_sim_scene_t *scene, int32_t n, const double *pose,
                      uint8_t *overlap)
{
    for (int32_t i = 0; i < n; i++)
        overlap[i] = (uint8_t)body_overlaps(scene, pose[3 * i], pose[3 * i + 1]);
}
