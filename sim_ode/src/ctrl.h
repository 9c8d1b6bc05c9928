/* sim_ode internal: the controllers of the simulated robots and the noise generator. Plain C99,
 * no ODE: the pose controller of the bases, the online trapezoidal profile generator and the PID
 * of the arm joints. Each is stepped at the physics rate by the world (base.c, arm.c). Angles are
 * wrapped with libsubgoal's sg_wrap_angle (subgoal/catalogue.h), the one definition. */
#ifndef SIM_ODE_CTRL_H
#define SIM_ODE_CTRL_H

#include <stdint.h>

/* xoshiro256** seeded by splitmix64; normal deviates by the polar method. */
typedef struct sim_rng {
    uint64_t s[4];
    int has_spare;
    double spare;
} sim_rng;

void sim_rng_seed(sim_rng *rng, uint64_t seed);
uint64_t sim_rng_next(sim_rng *rng);
double sim_rng_uniform(sim_rng *rng); /* [0, 1) */
double sim_rng_normal(sim_rng *rng);  /* N(0, 1) */

static inline double sim_clamp(double x, double lo, double hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

/* Online trapezoidal velocity profile of one joint: from (p, v) to the target position with the
 * target velocity, cruise speed vc and acceleration acc. Each step it accelerates (by at most
 * acc*dt) toward the velocity from which it could still brake to the target velocity exactly at
 * the target, capped at the cruise speed; a target velocity against the direction of travel
 * makes it overshoot and come back. Once it crosses the target with the right velocity it
 * snaps onto it and continues at the target velocity.
 *
 * Two ways of reading the braking curve v^2 = v_target^2 + 2 acc |d|:
 * - explicit (exact_end 0; the kitchen arm and lift): at the position where the step starts.
 *   The velocity at the end of the step is then the curve's value one step's travel back, so
 *   every step ends above the curve by acc (v + v') dt in v^2; braking at acc keeps that excess,
 *   and the reference crosses the target at about sqrt(v_target^2 + 2 acc vc dt) (0.09 rad/s at
 *   vc 1, acc 2, dt 2 ms). With v_target 0 that is beyond the 2 acc dt at which a crossing
 *   counts as stopped: it overshoots (2 mrad) and dithers back for tens of steps.
 * - exact (exact_end 1; arm2's reach): at the position where the step ends (the largest end
 *   velocity v' with v'^2 <= v_target^2 + 2 acc |d - (v + v') dt / 2|, the same on the curve of
 *   a joint that speeds up onto its target velocity), so a reference below the curve never gets
 *   above it, and on it brakes at exactly acc (trapezoidal integration is exact for constant
 *   acceleration). The step that contains the target lands on it: where the target is reached
 *   with the target velocity at |accel| <= acc within the step (at T <= dt), the step ends at
 *   the target (+ v_target (dt - T)) with v_target. A crossing that cannot land is an arrival
 *   when it is no faster than the target velocity plus one step of acceleration (so v_target 0
 *   and a small v_target arrive alike; slower: it arrives as fast as it can); faster, it
 *   overshoots and comes back. */
typedef struct sim_profile {
    double p, v, a;        /* reference position, velocity, acceleration */
    double target, v_target, vc, acc;
    int arrived;
    double t_arrived;      /* time since arrival, s */
    int exact_end;         /* 1: the braking curve read at the end of each step (above) */
} sim_profile;

/* The explicit profile (exact_end 0); set pr->exact_end = 1 after it for the exact one. */
void sim_profile_init(sim_profile *pr, double p0, double v0, double target, double v_target,
                      double vc, double acc);
void sim_profile_step(sim_profile *pr, double dt);

/* Time the profile needs to arrive (stepping it at dt), or -1 if not within t_max. */
double sim_profile_duration(double p0, double v0, double target, double v_target, double vc,
                            double acc, double dt, double t_max, int exact_end);
/* The cruise speed (<= vc) with which the profile arrives at about t_want: used to synchronise
 * several joints so that they pass their way-points together. */
double sim_profile_sync_vc(double p0, double v0, double target, double v_target, double vc,
                           double acc, double dt, double t_want, int exact_end);

/* PID torque with a clamped integral and a saturated output. */
typedef struct sim_pid {
    double kp, ki, kd, i_max, u_max;
    double integral;
} sim_pid;

double sim_pid_update(sim_pid *pid, double e, double de, double ff, double dt);

/* Limits of a base's pose controller. */
typedef struct sim_base_limits {
    double v_max;     /* m/s */
    double acc, dec;  /* m/s^2 */
    double omega_max; /* rad/s */
    double alpha_max; /* rad/s^2 */
    double lat_acc;   /* m/s^2: |v * omega| <= lat_acc */
} sim_base_limits;

/* Pose controller of a differential-drive base: steers the controlled point toward a heading
 * that bends the approach line onto the goal heading, brakes along a braking curve that ends at
 * the goal speed, and rate-limits the commanded (v, omega). */
typedef struct sim_pose_ctrl {
    sim_base_limits lim;
    double xg, yg, phig, vg;
    double k_line;   /* how strongly the approach line is bent toward the goal heading */
    double k_turn;   /* heading error -> turn rate, 1/s */
    double r_near;   /* inside this distance, only the goal heading is tracked */
    double pos_tol;  /* distance at which the braking curve reaches the goal speed */
    double speed_tol; /* the goal speed tolerance (for the run-up decision) */
    double v_ref, w_ref; /* commanded speed and turn rate (internal state) */
    int runup;       /* backing up for a run-up to the goal speed */
    double runup_d;
    int runup_room;  /* 1: no run-up while the distance left ahead suffices to accelerate to
                      * the goal speed (0: the older rule, any slow arrival backs up) */
} sim_pose_ctrl;

void sim_pose_ctrl_init(sim_pose_ctrl *c, const sim_base_limits *lim, double xg, double yg,
                        double phig, double vg, double v0, double w0, double pos_tol);
/* One step from the measured pose; writes the commanded speed and turn rate. */
void sim_pose_ctrl_step(sim_pose_ctrl *c, double x, double y, double phi, double dt, double *v,
                        double *w);

#endif
