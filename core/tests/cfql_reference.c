/*
 * cfql_reference.c - the plain reference CFQL (cfql_reference.h).
 *
 * Notation as in docs/algorithms.md: ONE = 2^CFQL_CFQL_DEGREE_BITS, an
 * input's position p = ONE seg + t lies on segment seg (0 far/medium, 1
 * medium/near, 2 beyond) with degree t of the segment's upper set. The
 * firing rules are the cell's rules with a non-zero degree on both inputs.
 * Where the tuned learner rounds, this one rounds the same way, and says
 * so: lerps round towards their first end, a share is split by input 0's
 * degree first and then each side by input 1's.
 */
#include "cfql_reference.h"

#define ONE ((int32_t)CFQL_CFQL_DEGREE_ONE)

static uint16_t ref_next(uint16_t *x) /* xorshift16 (7, 9, 8) */
{
    *x = (uint16_t)(*x ^ (*x << 7));
    *x = (uint16_t)(*x ^ (*x >> 9));
    *x = (uint16_t)(*x ^ (*x << 8));
    return *x;
}

int cfql_ref_init(cfql_cfql_t *s, const cfql_cfql_params_t *p)
{
    int i;
    uint16_t folded;
    uint32_t q_init = p ? p->q_init : 0u; /* 32 bits: the check holds for 16-bit q too */
    if (s == NULL || p == NULL) {
        return CFQL_ERR_NULL;
    }
    if (p->alpha_shift > 15 || p->gamma_shift > 15 || p->speed < 1 || p->speed > 127 ||
        p->speed > CFQL_SPEED_LIMIT || p->spin > CFQL_CFQL_SPIN || q_init > CFQL_CFQL_Q_MAX ||
        p->epsilon_min > 15 || p->alpha_shift_max > 15 ||
        (!CFQL_CFQL_SCHEDULE && p->decay_period != 0)) {
        return CFQL_ERR_PARAM;
    }
    for (i = 0; i < (int)(CFQL_RULES * CFQL_ACTIONS); ++i) {
        s->q[i / 3][i % 3] = (cfql_cfql_q_t)p->q_init;
    }
    folded = (uint16_t)(p->seed ^ (p->seed >> 16));
    s->rng = (folded == 0) ? 0xACE1u : folded; /* 0 is xorshift's fixed point */
    s->last_q = 0;
    s->epsilon = p->epsilon;
    s->speed = (uint8_t)(p->speed + 128 * p->spin);
    s->shifts = (uint8_t)(p->alpha_shift + 16 * p->gamma_shift);
    s->last_pos[0] = 0;
    s->last_pos[1] = 0;
    s->has_last = 0;
#if CFQL_CFQL_SCHEDULE
    s->decay_period = p->decay_period;
    s->decay_left = p->decay_period;
    s->decay_limits = (uint8_t)(p->epsilon_min + 16 * p->alpha_shift_max);
#endif
    return CFQL_OK;
}

/* Fig. 7 with the exact integer degree floor(offset ONE / segment length). */
uint8_t cfql_ref_position(uint16_t ir)
{
    if (ir < CFQL_CFQL_MF_MEDIUM) {
        return (uint8_t)((uint32_t)ir * ONE / CFQL_CFQL_MF_MEDIUM);
    }
    if (ir < CFQL_CFQL_MF_NEAR) {
        return (uint8_t)(ONE + (uint32_t)(ir - CFQL_CFQL_MF_MEDIUM) * ONE /
                                   (CFQL_CFQL_MF_NEAR - CFQL_CFQL_MF_MEDIUM));
    }
    return (uint8_t)(2 * ONE);
}

void cfql_ref_membership(uint16_t ir, uint8_t mu[3])
{
    int p = cfql_ref_position(ir);
    int seg = (p > ONE) ? 1 : 0;
    mu[0] = mu[1] = mu[2] = 0;
    mu[seg + 1] = (uint8_t)(p - seg * ONE);
    mu[seg] = (uint8_t)(ONE - mu[seg + 1]);
}

/* One input of a cell: its lower set, the degree t of the set above, and the
 * lower set of the has_last numbering (cfql/cfql.h), (p > ONE). */
typedef struct {
    int low;
    int32_t t;
    int slot_low;
} ref_input_t;

static ref_input_t ref_input(uint8_t p)
{
    ref_input_t in;
    in.low = (p >= 2 * ONE) ? 2 : p / ONE;
    in.t = (in.low == 2) ? 0 : p % ONE;
    in.slot_low = (p > ONE) ? 1 : 0;
    return in;
}

/* Degree of set low + up (up 0 or 1) of one input. */
static int32_t ref_degree(ref_input_t in, int up)
{
    return up ? in.t : ONE - in.t;
}

/* a + (b - a) t / ONE, truncated towards a (C's division truncates to 0). */
static int32_t ref_lerp(int32_t a, int32_t b, int32_t t)
{
    return a + (b - a) * t / ONE;
}

/* Part up (0 or 1) of x split by degree t: floor(x t / ONE) and the rest. */
static int32_t ref_part(int32_t x, int32_t t, int up)
{
    return up ? x * t / ONE : x - x * t / ONE;
}

static int ref_rule(ref_input_t in0, ref_input_t in1, int a, int b)
{
    return 3 * (in0.low + a) + (in1.low + b);
}

static int ref_fires(ref_input_t in0, ref_input_t in1, int a, int b)
{
    return ref_degree(in0, a) > 0 && ref_degree(in1, b) > 0;
}

/* The rule's choice: the first maximal action; with exploration (a byte
 * below epsilon) a uniform draw over all three, and with random ties over
 * the tied maxima. Bytes come low then high from each draw, in rule order;
 * a draw over a set takes fresh draws' low two bits until one is in it. */
static int ref_choose(cfql_cfql_t *s, const cfql_cfql_q_t q[3], int epsilon, int *spare)
{
    int k = 0;
    int n = 0;
    int set = 0;
    int byte;
    int i;
    for (i = 1; i < 3; ++i) {
        k = (q[i] > q[k]) ? i : k;
    }
    if (epsilon == 0) {
        return k;
    }
    if (*spare >= 0) {
        byte = *spare;
        *spare = -1;
    } else {
        uint16_t x = ref_next(&s->rng);
        byte = x & 0xFF;
        *spare = x >> 8;
    }
    for (i = 0; i < 3; ++i) {
        int tied = CFQL_CFQL_RANDOM_TIES ? (q[i] == q[k]) : (i == k);
        if (byte < epsilon || tied) {
            set |= 1 << i;
            ++n;
        }
    }
    if (n == 1) {
        return k;
    }
    for (;;) {
        int draw = ref_next(&s->rng) & 3;
        if ((set >> draw) & 1) {
            return draw;
        }
    }
}

/* act(), act_choice() (choice) or greedy() (commit 0): every firing rule
 * chooses, Q(x, A) is the bilinear lerp of the chosen q-values, and v phi_j
 * drives both wheels except the one a turn stops (Fig. 9). */
static cfql_wheels_t ref_act(cfql_cfql_t *s, uint8_t p0, uint8_t p1, const uint8_t *choice,
                             int commit)
{
    ref_input_t in0 = ref_input(p0);
    ref_input_t in1 = ref_input(p1);
    int32_t v = s->speed & 127;
    int32_t wheel[2] = {0, 0};
    int32_t side[2] = {0, 0};
    int epsilon = (commit && choice == NULL) ? s->epsilon : 0;
    int spare = -1;
    int codes = 0x55; /* k + 1 per has_last slot, k = 0 where no rule fires */
    int a;
    int b;
    for (a = 0; a < 2; ++a) {
        int32_t q_rule[2] = {0, 0};
        for (b = 0; b < 2; ++b) {
            int rule = ref_rule(in0, in1, a, b);
            int32_t share = ref_part(ref_part(v, in0.t, a), in1.t, b);
            int slot = 2 * (in0.low + a - in0.slot_low) + (in1.low + b - in1.slot_low);
            int k;
            if (!ref_fires(in0, in1, a, b)) {
                continue;
            }
            k = (choice != NULL) ? (choice[rule] < 3 ? choice[rule] : 0)
                                 : ref_choose(s, s->q[rule], epsilon, &spare);
            q_rule[b] = s->q[rule][k];
            codes += k << (2 * slot);
            wheel[0] += (k != CFQL_ACTION_LEFT) ? share : 0;
            wheel[1] += (k != CFQL_ACTION_RIGHT) ? share : 0;
        }
        side[a] = ref_lerp(q_rule[0], q_rule[1], in1.t);
    }
    if (commit) {
        s->last_pos[0] = p0;
        s->last_pos[1] = p1;
        s->last_q = (uint16_t)ref_lerp(side[0], side[1], in0.t);
        s->has_last = (uint8_t)codes;
    }
    if (s->speed & 128) { /* spin: Fig. 8's actions, 2 w - v per wheel */
        wheel[0] = 2 * wheel[0] - v;
        wheel[1] = 2 * wheel[1] - v;
    }
    return (cfql_wheels_t){(int16_t)wheel[0], (int16_t)wheel[1]};
}

cfql_wheels_t cfql_ref_act(cfql_cfql_t *s, uint16_t ir0, uint16_t ir1)
{
    return ref_act(s, cfql_ref_position(ir0), cfql_ref_position(ir1), NULL, 1);
}

cfql_wheels_t cfql_ref_act_choice(cfql_cfql_t *s, uint16_t ir0, uint16_t ir1,
                                  const uint8_t choice[CFQL_RULES])
{
    return ref_act(s, cfql_ref_position(ir0), cfql_ref_position(ir1), choice, 1);
}

cfql_wheels_t cfql_ref_greedy(const cfql_cfql_t *s, uint16_t ir0, uint16_t ir1)
{
    cfql_cfql_t copy = *s;
    return ref_act(&copy, cfql_ref_position(ir0), cfql_ref_position(ir1), NULL, 0);
}

/* V(x): the bilinear lerp of the firing rules' row maxima. */
uint16_t cfql_ref_value(const cfql_cfql_t *s, uint16_t ir0, uint16_t ir1)
{
    ref_input_t in0 = ref_input(cfql_ref_position(ir0));
    ref_input_t in1 = ref_input(cfql_ref_position(ir1));
    int32_t side[2] = {0, 0};
    int a;
    int b;
    for (a = 0; a < 2; ++a) {
        int32_t best[2] = {0, 0};
        for (b = 0; b < 2; ++b) {
            if (ref_fires(in0, in1, a, b)) {
                const cfql_cfql_q_t *q = s->q[ref_rule(in0, in1, a, b)];
                best[b] = (q[0] > q[1]) ? q[0] : q[1];
                best[b] = (q[2] > best[b]) ? q[2] : best[b];
            }
        }
        side[a] = ref_lerp(best[0], best[1], in1.t);
    }
    return (uint16_t)ref_lerp(side[0], side[1], in0.t);
}

static int32_t ref_clamp(int32_t x)
{
    return (x < 0) ? 0 : (x > (int32_t)CFQL_CFQL_Q_MAX ? (int32_t)CFQL_CFQL_Q_MAX : x);
}

/* q_j[k_j] += beta e phi_j over the remembered firing rules, e = r +
 * gamma V(x') - Q(x, A) in fixed point with the target clamped to the
 * q range, beta = 2^-alpha and gamma = 1 - 2^-gamma_shift as shifts. beta
 * |e| is split like the wheels' v; every q-value clamps. */
/* The schedule: every decay_period-th update, before it, epsilon halves
 * (floor epsilon_min) and alpha_shift grows by 1 (ceiling alpha_shift_max). */
static void ref_decay(cfql_cfql_t *s)
{
#if CFQL_CFQL_SCHEDULE
    int lowest = s->decay_limits % 16;
    int highest = s->decay_limits / 16;
    if (s->decay_period == 0) {
        return;
    }
    s->decay_left = (uint16_t)(s->decay_left - 1);
    if (s->decay_left != 0) {
        return;
    }
    s->decay_left = s->decay_period;
    if (s->epsilon > lowest) {
        s->epsilon = (uint8_t)(s->epsilon / 2 < lowest ? lowest : s->epsilon / 2);
    }
    if (s->shifts % 16 < highest) {
        s->shifts = (uint8_t)(s->shifts + 1);
    }
#else
    (void)s;
#endif
}

void cfql_ref_learn(cfql_cfql_t *s, uint8_t reward, uint16_t ir0, uint16_t ir1)
{
    ref_input_t in0 = ref_input(s->last_pos[0]);
    ref_input_t in1 = ref_input(s->last_pos[1]);
    int codes = s->has_last;
    int32_t target = cfql_ref_value(s, ir0, ir1);
    int32_t error;
    int32_t step;
    int a;
    int b;
    s->has_last = 0;
    for (a = 0; a < 8; a += 2) {
        if (((codes >> a) & 3) == 0) {
            return; /* nothing remembered (a code is k + 1, never 0) */
        }
    }
    ref_decay(s);
    target -= target >> (s->shifts >> 4);
    target = ref_clamp(target + ((int32_t)reward << CFQL_Q_SHIFT));
    error = target - s->last_q;
    step = (error < 0 ? -error : error) >> (s->shifts & 15);
    for (a = 0; a < 2; ++a) {
        for (b = 0; b < 2; ++b) {
            int rule = ref_rule(in0, in1, a, b);
            int slot = 2 * (in0.low + a - in0.slot_low) + (in1.low + b - in1.slot_low);
            int32_t share = ref_part(ref_part(step, in0.t, a), in1.t, b);
            if (ref_fires(in0, in1, a, b)) {
                cfql_cfql_q_t *q = &s->q[rule][((codes >> (2 * slot)) & 3) - 1];
                *q = (cfql_cfql_q_t)ref_clamp(*q + (error < 0 ? -share : share));
            }
        }
    }
}

cfql_wheels_t cfql_ref_step(cfql_cfql_t *s, uint8_t reward, uint16_t ir0, uint16_t ir1)
{
    cfql_ref_learn(s, reward, ir0, ir1);
    return cfql_ref_act(s, ir0, ir1);
}

int cfql_ref_same_state(const cfql_cfql_t *a, const cfql_cfql_t *b)
{
    int i;
    for (i = 0; i < (int)(CFQL_RULES * CFQL_ACTIONS); ++i) {
        if (a->q[i / 3][i % 3] != b->q[i / 3][i % 3]) {
            return 0;
        }
    }
    return a->rng == b->rng && a->last_q == b->last_q && a->epsilon == b->epsilon &&
           a->speed == b->speed && a->shifts == b->shifts && a->last_pos[0] == b->last_pos[0] &&
           a->last_pos[1] == b->last_pos[1] && a->has_last == b->has_last
#if CFQL_CFQL_SCHEDULE
           && a->decay_left == b->decay_left && a->decay_period == b->decay_period &&
           a->decay_limits == b->decay_limits
#endif
        ;
}
