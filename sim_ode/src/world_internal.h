/* sim_ode internal: the world struct and what the simulator's source files share.
 *
 * Layers (each file calls only the files below it; tests/python/test_sim_structure.py checks
 * that the objects never call each other in a cycle):
 *   action.c       the public action API: the table of actions, sim_action_begin/step, the
 *                  physics step of a running action, idle time (sim_world_advance)
 *   act_drive.c    the actions that drive a base: goto_pose, dribble_ball, goto_pose_arm
 *   act_reach.c    arm2's reach
 *   act_grasp.c    the kitchen's grip and put
 *   act_common.c   what the actions share: the end of an action (result), trajectory samples,
 *                  parameter errors
 *   world.c        world lifetime and ODE plumbing: creation, building the bodies from a state,
 *                  the collision callback, reading and validating states, reset and seed, the
 *                  ball and the tables and cups, options and names
 *   base.c         the bases (soccer Pioneer-like, kitchen B21-like): building, wheel control,
 *                  limits and tolerances, the pose controller's glue, the dribbler
 *   arm.c          the arms (arm2, the kitchen arm with its wrist lift): building, PID,
 *                  profiles, goal test, joint limits
 *   ctrl.c         controllers and the noise generator (no ODE, ctrl.h)
 * Numbers: docs/sim.md. */
#ifndef SIM_ODE_WORLD_INTERNAL_H
#define SIM_ODE_WORLD_INTERNAL_H

#include "sim_ode/sim.h"

#include <math.h>
#include <string.h>

#include <ode/ode.h>

#include "ctrl.h"
#include "subgoal/catalogue.h"

#define GRAVITY 9.81

/* --- geometry and limits (docs/sim.md) -------------------------------------------------------- */

/* arm2: PowerCube-like yaw (joint 1, vertical axis) + pitch (joint 2) */
#define ARM2_L1 0.20        /* joint 1 to joint 2, vertical */
#define ARM2_L2 0.45        /* joint 2 to the tip */
#define ARM2_M1 3.0
#define ARM2_M2 2.0
#define ARM2_REFL1 0.10     /* reflected rotor inertia through the harmonic drive, kg m^2 */
#define ARM2_REFL2 0.08
#define ARM2_TAU1 60.0      /* motor torque limits, N m */
#define ARM2_TAU2 40.0
#define ARM2_Q1_LIM 2.9
#define ARM2_Q2_LIM 1.6
#define ARM2_VISC 0.5       /* joint friction: viscous N m s/rad, Coulomb N m */
#define ARM2_COUL 0.4
#define ARM2_TOL_Q 0.01
#define ARM2_TOL_DQ 0.10

/* soccer: Pioneer-like, 2 driven wheels, rear caster, dribbler at the front */
#define SOC_WHEEL_R 0.0825
#define SOC_TRACK 0.38
#define SOC_WHEEL_TAU 2.5
#define SOC_MASS 9.0
#define SOC_HOLD_X 0.30     /* ball-holding point ahead of the axle centre */
#define BALL_R 0.11
#define BALL_M 0.43
#define SOC_HOLD_FMAX 1.2   /* dribbler roller pull, N */
#define SOC_NEAR_BALL 0.15  /* approachBall: ball this near the holding point: goal from the heading */
#define BALL_ROLL_DECEL 0.4 /* m/s^2 */

/* kitchen: B21-like round base, planar arm (catalogue geometry), wrist lift, gripper */
#define KIT_BASE_R 0.26
#define KIT_BASE_H 0.90
#define KIT_WHEEL_R 0.075
#define KIT_TRACK 0.36
#define KIT_WHEEL_TAU 15.0
#define KIT_MASS 60.0
#define KIT_SHOULDER_Z 1.00
#define KIT_M1 1.5
#define KIT_M2 1.0
#define KIT_REFL 0.05
#define KIT_TAU1 40.0
#define KIT_TAU2 25.0
#define KIT_LIFT_MAX 0.25
#define KIT_LIFT_V 0.20
#define KIT_GRIP_OPEN 0.14
#define KIT_GRIP_V 0.10
#define KIT_ARM_VC 1.2
#define KIT_ARM_ACC 2.5
#define KIT_TOL_Q 0.02
#define KIT_TOL_DQ 0.15
#define CUP_R 0.04
#define CUP_H 0.12
#define CUP_M 0.25
#define TABLE_H 0.72

/* What a geom is, for the collision callback (its ODE data points at the tag). */
enum { TAG_GROUND = 1, TAG_WHEEL, TAG_CASTER, TAG_CHASSIS, TAG_BAR, TAG_BALL, TAG_TABLE, TAG_CUP };

static inline void *sw_tag(int t)
{
    static int tags[] = {0, TAG_GROUND, TAG_WHEEL, TAG_CASTER, TAG_CHASSIS, TAG_BAR, TAG_BALL,
                         TAG_TABLE, TAG_CUP};
    return &tags[t];
}

enum act_kind { ACT_NONE = 0, ACT_GOTO_POSE, ACT_DRIBBLE, ACT_REACH, ACT_GOTO_POSE_ARM, ACT_GRIP,
                ACT_PUT, ACT_HOLD /* idle time between actions (sim_world_advance) */ };

/* An action's parameters decoded by the roles the catalogue declares (sg_param_info): the value
 * of each state variable at the start and at the goal, and the settings, each with a presence
 * flag. The simulator reads only these, never a parameter's index, so adding a parameter to a
 * type of the catalogue needs no edit here. */
typedef struct act_params {
    double start[SG_STATE_VAR_END], goal[SG_STATE_VAR_END], set[SG_VAR_END_];
    unsigned char has_start[SG_STATE_VAR_END], has_goal[SG_STATE_VAR_END], has_set[SG_VAR_END_];
} act_params;

/* The start value, goal value and setting of a variable, in a function with `ap` in scope. */
#define S_(v) ap->start[SG_VAR_##v]
#define G_(v) ap->goal[SG_VAR_##v]
#define SET_(v) ap->set[SG_VAR_##v]

/* What the controllers see in one physics step: the measured joints and pose (with noise) and
 * the true state of the base's controlled point (zero where the world has no arm or base). */
typedef struct sw_sense {
    double q[2], dq[2];           /* measured joint positions and velocities */
    double x, y, phi, v, om;      /* true controlled point (soccer: the holding point) */
    double mx, my, mphi;          /* measured pose */
} sw_sense;

/* One action type: the simulator's own knowledge of it (which worlds have it, the quantities it
 * needs from the parameters; the layout is the catalogue's) and its functions. The engine
 * (action.c) calls them in this order: check and, with SIM_FROM_PARAMS, start in
 * sim_action_begin, then begin; in every physics step done (before acting), drive (base
 * command), step (after the robot's own controllers) and lost (after the physics). */
typedef struct sw_action {
    const char *name; /* the catalogue's type name (NULL: internal, not found by name) */
    int act;          /* enum act_kind */
    unsigned worlds;  /* SW_WORLD_BIT of each world that has it */
    uint32_t need_start, need_goal, need_set; /* SW_VB of the variables needed at the start, the
                                                * goal, as settings */
    double time_limit; /* s; 0: the base-action default of the world */
    /* parameter ranges (the robot's limits); checked whatever the start flags */
    sim_status (*check)(sim_world *w, const act_params *ap);
    /* SIM_FROM_PARAMS: writes the start state the parameters describe into s (the world's
     * current state on entry); the engine validates and builds it */
    sim_status (*start)(sim_world *w, const act_params *ap, sim_state *s);
    /* sets up the controllers from st, the state the action starts in (w->ap is set); may
     * refuse (precondition: w->act back to ACT_NONE) or end the action at once (sw_finish) */
    sim_status (*begin)(sim_world *w, const sim_state *st);
    /* the goal condition on the measurements (may be NULL: never before acting) */
    int (*done)(sim_world *w, const sw_sense *m);
    /* the base's commanded speed and turn rate (NULL: stand still) */
    void (*drive)(sim_world *w, const sw_sense *m, double *v, double *om);
    /* the action's own sequence, kitchen only (lifted: the wrist lift is at its target); 1: done
     * after this step's physics, 0: go on, -1: ended (sw_finish was called) (may be NULL) */
    int (*step)(sim_world *w, const sw_sense *m, int lifted);
    /* after the physics: 1 if the action failed (it called sw_finish) (may be NULL) */
    int (*lost)(sim_world *w, const sw_sense *m);
} sw_action;

#define SW_WORLD_BIT(k) (1u << (unsigned)(k))
#define SW_VB(v) (1u << (unsigned)(v))

struct sim_world {
    sim_world_kind kind;
    sim_options opt;
    sim_rng rng;
    sim_rng vision_rng; /* grip's cup location: one draw per grip, not per physics step */
    unsigned long ode_seed;
    sim_state st; /* layout (tables) and the state the ODE world was last built from */

    dWorldID w;
    dSpaceID space;
    dJointGroupID contacts;
    dGeomID ground;
    dBodyID chassis, wheel[2];
    dJointID wheel_j[2];
    dBodyID ball;
    dGeomID ball_geom;
    dBodyID link[2], wrist;
    dJointID arm_j[2], lift_j, grasp_j;
    dGeomID table_geom[SIM_MAX_TABLES];
    dBodyID cup[SIM_MAX_CUPS];
    double com_off[3]; /* base: centre of mass relative to the axle centre on the ground */
    double grip;       /* finger opening */
    int held_cup;
    double t;
    int broken, collided;

    /* the running action */
    int act;
    const sw_action *def; /* its entry of the table (valid while act != ACT_NONE) */
    unsigned act_flags;
    act_params ap; /* its parameters by role */
    int phase;
    double t0, t_limit, phase_t;
    sim_pose_ctrl pose;
    sim_profile prof[2];
    sim_profile lift_prof;
    sim_pid pid[2], lift_pid;
    int arm_active;       /* arm follows prof[] (else holds hold_q) */
    double hold_q[2];
    double wheel_bias[2];
    double q_target[2];
    int joint_done[2]; /* latched: the joint passed its target within tolerance */
    int approach_ball; /* soccer goto_pose whose goal is the ball: track it, end in possession */
    int hold_init;     /* the idle controllers have been set up since the last action */
    int target_cup;
    double lift_target;
    sim_traj *traj;
    double next_sample;
    sim_result res;
    int have_result;
    double max_speed, max_dq[2];
    char err[200];
};

/* --- small helpers (inline: every layer uses them) --------------------------------------------- */

/* Sensor and actuator noise of the per-step stream. */
static inline double sw_noise(sim_world *w, double sd)
{
    return sd * w->opt.noise_scale * sim_rng_normal(&w->rng);
}

/* Perception noise (grip's cup location) from its own stream, see sim_world_seed. */
static inline double sw_vision_noise(sim_world *w, double sd)
{
    return sd * w->opt.noise_scale * sim_rng_normal(&w->vision_rng);
}

static inline void sw_rot_z(dMatrix3 R, double a) { dRFromAxisAndAngle(R, 0, 0, 1, a); }

static inline double sw_body_yaw(dBodyID b)
{
    const dReal *R = dBodyGetRotation(b);
    return atan2(R[4], R[0]);
}

/* velocity of a point rigidly attached to a planar-moving frame */
static inline void sw_planar_point_vel(double vx, double vy, double om, double rx, double ry,
                                       double *ox, double *oy)
{
    *ox = vx - om * ry;
    *oy = vy + om * rx;
}

/* The controlled point ahead of the axle centre: soccer reports the ball-holding point. */
static inline double sw_hold_offset(sim_world_kind k) { return k == SIM_WORLD_SOCCER ? SOC_HOLD_X : 0.0; }

/* --- arm.c ------------------------------------------------------------------------------------- */

void sw_arm2_build(sim_world *w, const double *q, const double *dq);
void sw_kitchen_arm_build(sim_world *w, double ax, double ay, double phi, double v, double om,
                          const double *q, const double *dq, double lift);
void sw_arm_pid_init(sim_world *w);
/* The arm holds the posture of st (and the lift its position) until an arm move starts. */
void sw_arm_hold(sim_world *w, const sim_state *st);
void sw_arm_move_start(sim_world *w, const double *q0, const double *dq0, const double *qg,
                       const double *dqg, const double *vc, const double *acc);
void sw_arm_sense(sim_world *w, double *q, double *dq);
void sw_arm_actuate(sim_world *w, const double *q, const double *dq);
int sw_arm_at_target(sim_world *w, const double *q, const double *dq, double tq, double tdq);
/* After the physics: the joints' top speeds; 1 if a joint reached its mechanical limit. */
int sw_arm_at_limit(sim_world *w);
int sw_lift_update(sim_world *w);
void sw_lift_start(sim_world *w, double target);

/* --- base.c ------------------------------------------------------------------------------------ */

void sw_axle_from_pose(sim_world_kind k, double x, double y, double phi, double *ax, double *ay);
void sw_base_build(sim_world *w, double ax, double ay, double phi, double v, double om);
/* True state of the base's controlled point (phi not wrapped). */
void sw_base_true(const sim_world *w, double *x, double *y, double *phi, double *v, double *om);
void sw_base_sense(sim_world *w, sw_sense *m);
sim_base_limits sw_base_limits(const sim_world *w, int dribble);
/* tolerances of the goal condition of the base actions */
double sw_pos_tol(const sim_world *w);
double sw_head_tol(const sim_world *w);
double sw_speed_tol(const sim_world *w);
/* The pose controller toward the goal of w->ap (for soccer given for the holding point). */
void sw_base_pose_begin(sim_world *w, const sim_base_limits *L, const sim_state *st);
void sw_base_drive_pose(sim_world *w, const sw_sense *m, double *v, double *om);
void sw_base_brake(sim_world *w, const sw_sense *m, double *v, double *om);
void sw_base_wheels(sim_world *w, double v, double om);
void sw_dribbler_force(sim_world *w);

/* --- world.c ----------------------------------------------------------------------------------- */

void sw_set_err(sim_world *w, const char *fmt, ...);
/* (Re)builds the ODE world from a state. */
void sw_build(sim_world *w, const sim_state *st);
void sw_read_state(const sim_world *w, sim_state *st);
sim_status sw_validate_state(sim_world *w, const sim_state *s);
/* Collisions, one ODE step (with the world's own seed of ODE's generator), time. */
void sw_physics_step(sim_world *w);
/* No body's position or velocity is non-finite or absurd. */
int sw_physics_ok(const sim_world *w);
void sw_ball_roll(sim_world *w);
void sw_cup_attach(sim_world *w, int i);
void sw_cup_detach(sim_world *w);
/* Distance along the heading from the base centre to the first table edge (or -1). */
double sw_edge_distance(const sim_world *w, double x, double y, double phi, int *table);
/* The table the point lies over, margin inside its edges (or -1). */
int sw_over_table(const sim_world *w, double x, double y, double margin);

/* --- act_common.c ------------------------------------------------------------------------------ */

/* Ends the running action with a failure (SIM_FAIL_NONE: success) and its reason. */
void sw_finish(sim_world *w, sim_failure f, const char *why);
sim_status sw_param_error(sim_world *w, const char *fmt, ...);
/* A trajectory sample when one is due (force: now). */
void sw_record(sim_world *w, int force);

/* --- the actions (act_drive.c, act_reach.c, act_grasp.c) ---------------------------------------- */

extern const sw_action sw_act_goto_pose, sw_act_dribble_ball, sw_act_goto_pose_arm;
extern const sw_action sw_act_reach;
extern const sw_action sw_act_grip, sw_act_put;

#endif
