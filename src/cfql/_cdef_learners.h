/* cffi declarations of the learning core (core/include/cfql/common.h,
 * rewards.h, ql.h, cql.h, fql.h, cfql.h). Struct layouts come from the real
 * headers ("...;"); static inline functions are declared as functions. */

typedef enum {
    CFQL_OK = 0,
    CFQL_ERR_NULL = -1,
    CFQL_ERR_PARAM = -2,
    CFQL_ERR_RANGE = -3
} cfql_status_t;

static const int CFQL_RULES;
static const int CFQL_STATES;
static const int CFQL_ACTIONS;
static const int CFQL_SPEED_LIMIT;
static const int CFQL_IR_FAR_THRESHOLD;
static const int CFQL_LIGHT_NEAR_THRESHOLD;
static const int CFQL_Q_SHIFT;
static const int CFQL_CFQL_DEGREE_BITS;
static const int CFQL_CFQL_DEGREE_ONE;
static const int CFQL_CFQL_MF_MEDIUM;
static const int CFQL_CFQL_MF_NEAR;
static const int CFQL_FQL_SPEED_DEFAULT;

typedef struct {
    int16_t left;
    int16_t right;
} cfql_wheels_t;

typedef struct {
    uint32_t state;
} cfql_rng_t;

void cfql_rng_seed(cfql_rng_t *rng, uint32_t seed);
uint32_t cfql_rng_next(cfql_rng_t *rng);
uint8_t cfql_rng_action(cfql_rng_t *rng);

int8_t cfql_reward_avoid(uint16_t ir_left, uint16_t ir_right);
uint8_t cfql_reward_avoid_compact(uint16_t ir_left, uint16_t ir_right);
int8_t cfql_reward_seek(uint16_t light_left, uint16_t light_right);
uint8_t cfql_reward_seek_compact(uint16_t light_left, uint16_t light_right);

/* ---- QL ---- */
typedef struct {
    float alpha;
    float gamma;
    float epsilon;
    uint16_t low;
    uint16_t high;
    uint32_t seed;
    ...;
} cfql_ql_params_t;

typedef struct {
    float q[9][3];
    cfql_ql_params_t p;
    uint32_t epsilon_u32;
    cfql_rng_t rng;
    uint8_t last_state;
    uint8_t last_action;
    uint8_t has_last;
    ...;
} cfql_ql_t;

cfql_ql_params_t cfql_ql_default_params(uint16_t low, uint16_t high);
int cfql_ql_init(cfql_ql_t *s, const cfql_ql_params_t *p);
uint8_t cfql_ql_state(const cfql_ql_t *s, uint16_t in0, uint16_t in1);
uint8_t cfql_ql_greedy(const cfql_ql_t *s, uint8_t state);
uint8_t cfql_ql_act(cfql_ql_t *s, uint16_t in0, uint16_t in1);
void cfql_ql_learn(cfql_ql_t *s, float reward, uint16_t in0, uint16_t in1);
void cfql_ql_update(cfql_ql_t *s, uint8_t state, uint8_t action, float reward,
                    uint8_t next_state);

/* ---- compact QL ---- */
typedef struct {
    uint8_t alpha_shift;
    uint8_t gamma_shift;
    uint8_t epsilon;
    uint16_t low;
    uint16_t high;
    uint32_t seed;
    uint16_t q_init;
    ...;
} cfql_cql_params_t;

typedef struct {
    uint16_t rng;
    uint16_t q[9][3];
    uint16_t low;
    uint16_t high;
    uint8_t epsilon;
    uint8_t shifts;
    uint8_t last_state;
    uint8_t last_action;
    uint8_t has_last;
    ...;
} cfql_cql_t;

cfql_cql_params_t cfql_cql_default_params(uint16_t low, uint16_t high);
int cfql_cql_init(cfql_cql_t *s, const cfql_cql_params_t *p);
uint8_t cfql_cql_state(const cfql_cql_t *s, uint16_t in0, uint16_t in1);
uint8_t cfql_cql_greedy(const cfql_cql_t *s, uint8_t state);
uint8_t cfql_cql_act(cfql_cql_t *s, uint16_t in0, uint16_t in1);
void cfql_cql_learn(cfql_cql_t *s, uint8_t reward, uint16_t in0, uint16_t in1);
void cfql_cql_update(cfql_cql_t *s, uint8_t state, uint8_t action, uint8_t reward,
                     uint8_t next_state);

/* ---- FQL ---- */
typedef struct {
    float beta;
    float gamma;
    float epsilon;
    uint16_t mf_medium;
    uint16_t mf_near;
    int16_t actions[3][2];
    uint32_t seed;
    ...;
} cfql_fql_params_t;

typedef struct {
    float q[9][3];
    cfql_fql_params_t p;
    uint32_t epsilon_u32;
    cfql_rng_t rng;
    float last_phi[9];
    uint8_t last_choice[9];
    float last_q;
    uint8_t has_last;
    ...;
} cfql_fql_t;

cfql_fql_params_t cfql_fql_default_params(void);
int cfql_fql_init(cfql_fql_t *s, const cfql_fql_params_t *p);
void cfql_fql_membership(const cfql_fql_t *s, uint16_t ir, float mu[3]);
void cfql_fql_firing(const cfql_fql_t *s, uint16_t ir0, uint16_t ir1, float phi[9]);
cfql_wheels_t cfql_fql_act(cfql_fql_t *s, uint16_t ir0, uint16_t ir1);
cfql_wheels_t cfql_fql_act_choice(cfql_fql_t *s, uint16_t ir0, uint16_t ir1,
                                  const uint8_t choice[9]);
cfql_wheels_t cfql_fql_greedy(const cfql_fql_t *s, uint16_t ir0, uint16_t ir1);
float cfql_fql_value(const cfql_fql_t *s, uint16_t ir0, uint16_t ir1);
void cfql_fql_learn(cfql_fql_t *s, float reward, uint16_t ir0, uint16_t ir1);

/* ---- CFQL ---- */
typedef struct {
    uint8_t alpha_shift;
    uint8_t gamma_shift;
    uint8_t epsilon;
    uint8_t speed;
    uint32_t seed;
    uint16_t q_init;
    uint8_t spin;
    ...;
} cfql_cfql_params_t;

typedef struct {
    uint16_t q[9][3];
    uint16_t rng;
    uint16_t last_q;
    uint8_t epsilon;
    uint8_t speed;
    uint8_t shifts;
    uint8_t last_pos[2];
    uint8_t has_last;
    ...;
} cfql_cfql_t;

cfql_cfql_params_t cfql_cfql_default_params(void);
int cfql_cfql_init(cfql_cfql_t *s, const cfql_cfql_params_t *p);
cfql_wheels_t cfql_cfql_act(cfql_cfql_t *s, uint16_t ir0, uint16_t ir1);
cfql_wheels_t cfql_cfql_act_choice(cfql_cfql_t *s, uint16_t ir0, uint16_t ir1,
                                   const uint8_t choice[9]);
cfql_wheels_t cfql_cfql_greedy(const cfql_cfql_t *s, uint16_t ir0, uint16_t ir1);
void cfql_cfql_learn(cfql_cfql_t *s, uint8_t reward, uint16_t ir0, uint16_t ir1);
uint8_t cfql_cfql_position(uint16_t ir);
void cfql_cfql_membership(uint16_t ir, uint8_t mu[3]);
uint16_t cfql_cfql_value(const cfql_cfql_t *s, uint16_t ir0, uint16_t ir1);
uint16_t cfql_cfql_last_q(const cfql_cfql_t *s);
uint16_t cfql_cfql_rng_seed(uint32_t seed);
uint16_t cfql_cfql_rng_next(uint16_t *state);
