/* sim_ode/sim.h: the ODE simulator of the paper's robots, as a C API.
 *
 * Three worlds (docs/sim.md has every dimension, limit and noise figure):
 *   SIM_WORLD_ARM2     two joints of a PowerCube-like arm (yaw + pitch), PID torque control;
 *                      action "reach".
 *   SIM_WORLD_SOCCER   a Pioneer-like differential-drive robot with a dribbler and a ball;
 *                      actions "goto_pose", "dribble_ball".
 *   SIM_WORLD_KITCHEN  a B21-like round base with a planar 2-link arm, wrist lift and gripper,
 *                      two axis-aligned tables and cups; actions "goto_pose", "goto_pose_arm",
 *                      "grip", "put".
 * Action parameter layouts are those of the libsubgoal catalogue (subgoal/catalogue.h): the
 * simulator finds the type among sg_builtin_types() by name and reads each parameter by its role
 * and variable (the start or goal value of x, y, phi, v, q1, q2, dq1, dq2; settings vc, acc, tx,
 * ty), never by index. grip and put are world-frame: the base pose (x, y, phi), the target point
 * (tx, ty) and the arm posture (q1, q2); see docs/sim.md, "Actions".
 *
 * Usage: sim_options_default(); sim_world_create(); then either sim_execute() (one call per
 * action) or sim_action_begin() + sim_action_step() ... + sim_action_result() (step-wise, e.g.
 * to publish the state at a fixed rate while an action runs). sim_world_get_state() may be called
 * at any time. Fixed time step; the same seed, state and calls give bit-identical results.
 *
 * Threads: ODE keeps a little global state (its random generator, which the solver uses), which
 * the simulator saves and restores around each step; use worlds from one thread (or from
 * separate processes), not from several threads at once.
 *
 * Units: m, rad, s, m/s, rad/s. Angles are wrapped to [-pi, pi) in states. */
#ifndef SIM_ODE_SIM_H
#define SIM_ODE_SIM_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SIM_VERSION_MAJOR 0
#define SIM_VERSION_MINOR 1

/* Errors of the API (the caller's fault or the world's condition); distinct from the outcome of
 * an action, which is a sim_failure in sim_result. */
typedef enum sim_status {
    SIM_OK = 0,
    SIM_E_NULL = 1,           /* a required pointer is NULL */
    SIM_E_ARGUMENT = 2,       /* an argument is out of range (world kind, option, step count) */
    SIM_E_UNKNOWN_ACTION = 3, /* no action of that name */
    SIM_E_WRONG_WORLD = 4,    /* the action does not exist in this world */
    SIM_E_PARAM_COUNT = 5,    /* wrong number of parameters for the action */
    SIM_E_PARAM_RANGE = 6,    /* a parameter is non-finite or outside its documented range */
    SIM_E_PRECONDITION = 7,   /* the action's precondition does not hold (see sim_last_error) */
    SIM_E_STATE = 8,          /* a state given to set_state is invalid (non-finite, overlaps) */
    SIM_E_NEEDS_RESET = 9,    /* the last action failed with a blow-up: reset or set a state */
    SIM_E_BUSY = 10,          /* an action is running: step it to its end or abort it */
    SIM_E_IDLE = 11,          /* no action is running */
    SIM_E_NOMEM = 12,         /* allocation failed */
    SIM_E_TRAJ = 13,          /* a trajectory buffer is inconsistent (count > capacity, ...) */
    SIM_STATUS_END_
} sim_status;

/* How an action ended. */
typedef enum sim_failure {
    SIM_FAIL_NONE = 0,        /* goal condition reached within tolerance: success */
    SIM_FAIL_TIMEOUT = 1,     /* goal not reached within the action's time limit */
    SIM_FAIL_BALL_LOST = 2,   /* dribble: the ball left the dribbler */
    SIM_FAIL_COLLISION = 3,   /* the base touched furniture (kitchen tables) */
    SIM_FAIL_BLOWUP = 4,      /* the physics state became non-finite or absurd (|x| or |v| > 1e5) */
    SIM_FAIL_UNREACHABLE = 5, /* grip/put: target outside the arm's workspace, or no cup there */
    SIM_FAIL_GRASP = 6,       /* grip: the fingers closed without the cup between them */
    SIM_FAIL_JOINT_LIMIT = 7, /* an arm joint hit its mechanical limit */
    SIM_FAIL_END_
} sim_failure;

typedef enum sim_world_kind {
    SIM_WORLD_ARM2 = 0,
    SIM_WORLD_SOCCER = 1,
    SIM_WORLD_KITCHEN = 2,
    SIM_WORLD_END_
} sim_world_kind;

/* sim_action_begin/sim_execute flags. */
#define SIM_FROM_PARAMS 0u  /* set the robot to the start state the parameters describe first
                             * (grip/put: the base at (x, y, phi) facing a table 0.40-0.80 m
                             * away; grip: cup 0 at (tx, ty); put: cup 0 in the gripper) */
#define SIM_FROM_CURRENT 1u /* start from the world's current state (chains); the start
                              * parameters are then only checked (finite, in range) */

#define SIM_MAX_TABLES 2
#define SIM_MAX_CUPS 4

typedef struct sim_options {
    double dt;            /* physics and control step, s (default per world: docs/sim.md) */
    double time_limit;    /* per action, s; 0 = the action's default */
    double noise_scale;   /* multiplies every noise standard deviation; 0 = noiseless */
    double gain_scale;    /* multiplies the arm PID gains (1 = as designed) */
    double torque_scale;  /* multiplies the motor torque limits of arm joints and wheels */
    /* dribble controller limits (soccer); defaults are within the dribbler's grip */
    double dribble_v_max;   /* m/s */
    double dribble_acc;     /* m/s^2 (accelerating and braking) */
    double dribble_lat_acc; /* m/s^2, bounds v*omega */
    double dribble_omega_max; /* rad/s */
    uint32_t solver_iterations; /* ODE quickstep iterations */
    int exact_solver;     /* 1: dWorldStep (exact LCP), 0: dWorldQuickStep (iterative) */
} sim_options;

/* Fills the defaults of a world kind. */
sim_status sim_options_default(sim_world_kind kind, sim_options *options);

typedef struct sim_table {
    double x, y;   /* centre of the top, m */
    double sx, sy; /* extent along x and y, m (tables are axis-aligned) */
    double h;      /* height of the top, m */
} sim_table;

typedef struct sim_cup {
    double x, y, z; /* centre of the cup, m */
} sim_cup;

/* The full state of a world. Fields a world lacks are zero (and ignored by set_state). */
typedef struct sim_state {
    double t;                   /* simulated time since the last reset, s */
    double x, y, phi;           /* base pose; soccer: the ball-holding point, 0.30 m ahead of
                                   the axle centre; kitchen: the base centre */
    double v, omega;            /* forward speed (m/s) and turn rate (rad/s) */
    double q[2], dq[2];         /* arm joints (arm2, kitchen), rad and rad/s */
    double lift;                /* kitchen: wrist lowered by this much, m (0 = up) */
    double grip;                /* kitchen: finger opening, m */
    int ball_present;           /* soccer: 1 if the ball is on the field */
    double ball[2], ball_v[2];  /* soccer: ball centre and velocity in the plane */
    uint32_t n_tables;          /* kitchen */
    sim_table tables[SIM_MAX_TABLES];
    uint32_t n_cups;            /* kitchen */
    sim_cup cups[SIM_MAX_CUPS];
    int held_cup;               /* kitchen: index of the cup in the gripper, or -1 */
} sim_state;

/* One recorded sample (a trajectory point for plots). */
typedef struct sim_sample {
    double t;
    double x, y, phi, v, omega;
    double q1, q2, dq1, dq2;
    double ball_x, ball_y;
    double ref1, ref2; /* arm: the profile generator's reference positions */
} sim_sample;

/* A caller-owned trajectory buffer: set samples/capacity/period, count = 0. Recording stops at
 * capacity (truncated = 1). period <= 0 records every step. */
typedef struct sim_traj {
    sim_sample *samples;
    size_t capacity;
    size_t count;
    double period;
    int truncated;
} sim_traj;

typedef struct sim_result {
    int success;           /* 1 iff failure == SIM_FAIL_NONE */
    sim_failure failure;
    double duration;       /* simulated time from the start of the action to its end, s */
    uint64_t steps;        /* physics steps taken */
    double max_speed;      /* largest |v| of the base during the action, m/s */
    double max_joint_speed[2]; /* largest |dq| per arm joint, rad/s */
    sim_state final_state;
} sim_result;

typedef struct sim_world sim_world;

/* Creates a world in its default state (sim_default_state) with the given seed; options NULL
 * means the defaults. */
sim_status sim_world_create(sim_world_kind kind, const sim_options *options, uint64_t seed,
                            sim_world **world);
void sim_world_destroy(sim_world *world);

/* Back to the default state with a new seed (also clears a failure and aborts an action). */
sim_status sim_world_reset(sim_world *world, uint64_t seed);
/* Reseeds the noise generator without touching the state. */
sim_status sim_world_seed(sim_world *world, uint64_t seed);

/* The default state of a world kind (robot at the origin, tables and cups of scenario 1). */
sim_status sim_default_state(sim_world_kind kind, sim_state *state);
/* Places everything as described (also clears a failure). t is taken from the state. */
sim_status sim_world_set_state(sim_world *world, const sim_state *state);
/* The true (noise-free) current state. */
sim_status sim_world_get_state(const sim_world *world, sim_state *state);

sim_world_kind sim_world_kind_of(const sim_world *world);
const sim_options *sim_world_options(const sim_world *world);

/* Number of parameters of an action in this world: the catalogue type's (0 and SIM_E_* if the
 * action is not available here). */
sim_status sim_action_param_count(sim_world_kind kind, const char *action, size_t *n);

/* Starts an action. traj (may be NULL) receives samples while it runs; it must stay valid until
 * the action ends. On an error nothing changes. */
sim_status sim_action_begin(sim_world *world, const char *action, const double *params,
                            size_t n_params, unsigned flags, sim_traj *traj);
/* Advances the running action by up to max_steps physics steps; *running = 0 once it ended. */
sim_status sim_action_step(sim_world *world, uint32_t max_steps, int *running);
/* Lets idle time pass while no action runs: the base brakes to rest within its limits, the arm
 * holds its posture, the ball rolls on (SIM_E_BUSY while an action runs; a blow-up while idle
 * returns SIM_E_NEEDS_RESET). For nodes that publish the state at a fixed rate between actions. */
sim_status sim_world_advance(sim_world *world, uint32_t steps);
/* Ends the running action now (it reports SIM_FAIL_TIMEOUT with the time so far). */
sim_status sim_action_abort(sim_world *world);
/* The result of the last action that ended (SIM_E_IDLE if none since the last reset). */
sim_status sim_action_result(const sim_world *world, sim_result *result);
/* begin + step to the end + result. */
sim_status sim_execute(sim_world *world, const char *action, const double *params,
                       size_t n_params, unsigned flags, sim_traj *traj, sim_result *result);

/* The physics step of the world, s. */
double sim_world_dt(const sim_world *world);

/* A human-readable detail of the last error or failure of this world (never NULL). */
const char *sim_last_error(const sim_world *world);

const char *sim_strerror(sim_status status);
const char *sim_failure_name(sim_failure failure);
const char *sim_world_name(sim_world_kind kind);
/* SIM_E_ARGUMENT if the name is unknown. */
sim_status sim_world_kind_from_name(const char *name, sim_world_kind *kind);

#ifdef __cplusplus
}
#endif
#endif
