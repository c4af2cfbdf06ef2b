/* cffi declarations of the controller (core/include/cfql/behaviours.h and
 * robot.h). Only controller types appear here; the learner structs are
 * declared in _cdef_learners.h, so the robots' learner parts are reached
 * through the untyped cfql_robot_*_params_* / *_q_* helpers. Robots are
 * stepped through the batch entry points (n = 1 for a single robot). */

typedef struct {
    int16_t speed;
    int16_t turn_speed;
    uint8_t turn_shift;
    uint8_t turn_bits;
    uint32_t seed;
    uint8_t stuck_steps;
    uint8_t stuck_band;
    uint8_t unstick_steps;
} cfql_wander_params_t;

typedef struct {
    uint16_t level;
    uint16_t bright_low;
    uint16_t bright_high;
    uint16_t diff_band;
} cfql_seek_params_t;
typedef struct {
    uint16_t level;
    uint8_t patience;
    uint8_t steps;
    uint8_t speed;
} cfql_escape_params_t;

typedef struct {
    uint8_t mode;
    uint8_t learning;
    uint16_t avoid_level;
    cfql_wander_params_t wander;
    cfql_seek_params_t seek_enc;
    int16_t avoid_actions[3][2];
    int16_t seek_actions[3][2];
    float seek_prior;
    cfql_escape_params_t escape;
    ...;
} cfql_robot_ql_params_t;

typedef struct {
    uint8_t mode;
    uint8_t learning;
    uint16_t avoid_level;
    cfql_wander_params_t wander;
    cfql_seek_params_t seek_enc;
    int16_t seek_actions[3][2];
    float seek_prior;
    cfql_escape_params_t escape;
    ...;
} cfql_robot_fql_params_t;

typedef struct {
    uint8_t mode;
    uint8_t learning;
    uint16_t avoid_level;
    cfql_wander_params_t wander;
    cfql_seek_params_t seek_enc;
    int16_t seek_actions[3][2];
    uint16_t seek_prior;
    cfql_escape_params_t escape;
    ...;
} cfql_robot_cfql_params_t;

typedef struct {
    cfql_robot_ql_params_t p;
    uint32_t steps;
    uint8_t last_behaviour;
    uint8_t last_learned;
    int8_t last_reward_avoid;
    int8_t last_reward_avoid_paper;
    int8_t last_reward_seek;
    int8_t last_reward_seek_paper;
    ...;
} cfql_robot_ql_t;

typedef struct {
    cfql_robot_fql_params_t p;
    uint32_t steps;
    uint8_t last_behaviour;
    uint8_t last_learned;
    int8_t last_reward_avoid;
    int8_t last_reward_avoid_paper;
    int8_t last_reward_seek;
    int8_t last_reward_seek_paper;
    ...;
} cfql_robot_fql_t;

typedef struct {
    cfql_robot_cfql_params_t p;
    uint32_t steps;
    uint8_t last_behaviour;
    uint8_t last_learned;
    int8_t last_reward_avoid;
    int8_t last_reward_avoid_paper;
    int8_t last_reward_seek;
    int8_t last_reward_seek_paper;
    ...;
} cfql_robot_cfql_t;

cfql_wander_params_t cfql_wander_default_params(void);
cfql_seek_params_t cfql_seek_default_params(void);

cfql_robot_ql_params_t cfql_robot_ql_default_params(void);
int cfql_robot_ql_init(cfql_robot_ql_t *r, const cfql_robot_ql_params_t *p);
void cfql_robot_ql_step_batch(cfql_robot_ql_t *robots, size_t n, const uint16_t *sensors,
                              int16_t *wheels, uint8_t *behaviours, int8_t *rewards_paper);
void cfql_robot_ql_set_seeds(cfql_robot_ql_params_t *p, uint32_t wander, uint32_t avoid,
                             uint32_t seek);
void *cfql_robot_ql_params_avoid(cfql_robot_ql_params_t *p);
void *cfql_robot_ql_params_seek(cfql_robot_ql_params_t *p);
void *cfql_robot_ql_q_avoid(cfql_robot_ql_t *r);
void *cfql_robot_ql_q_seek(cfql_robot_ql_t *r);

cfql_robot_fql_params_t cfql_robot_fql_default_params(void);
int cfql_robot_fql_init(cfql_robot_fql_t *r, const cfql_robot_fql_params_t *p);
void cfql_robot_fql_step_batch(cfql_robot_fql_t *robots, size_t n, const uint16_t *sensors,
                               int16_t *wheels, uint8_t *behaviours, int8_t *rewards_paper);
void cfql_robot_fql_set_seeds(cfql_robot_fql_params_t *p, uint32_t wander, uint32_t avoid,
                             uint32_t seek);
void *cfql_robot_fql_params_avoid(cfql_robot_fql_params_t *p);
void *cfql_robot_fql_params_seek(cfql_robot_fql_params_t *p);
void *cfql_robot_fql_q_avoid(cfql_robot_fql_t *r);
void *cfql_robot_fql_q_seek(cfql_robot_fql_t *r);

cfql_robot_cfql_params_t cfql_robot_cfql_default_params(void);
int cfql_robot_cfql_init(cfql_robot_cfql_t *r, const cfql_robot_cfql_params_t *p);
void cfql_robot_cfql_step_batch(cfql_robot_cfql_t *robots, size_t n, const uint16_t *sensors,
                                int16_t *wheels, uint8_t *behaviours, int8_t *rewards_paper);
void cfql_robot_cfql_set_seeds(cfql_robot_cfql_params_t *p, uint32_t wander, uint32_t avoid,
                             uint32_t seek);
void *cfql_robot_cfql_params_avoid(cfql_robot_cfql_params_t *p);
void *cfql_robot_cfql_params_seek(cfql_robot_cfql_params_t *p);
void *cfql_robot_cfql_q_avoid(cfql_robot_cfql_t *r);
void *cfql_robot_cfql_q_seek(cfql_robot_cfql_t *r);
