/* The ODE worlds and the action executor (API in sim_ode/sim.h, numbers in docs/sim.md).
 * Parameters are decoded by the catalogue's roles (act_params, decode_params); the simulator's
 * own knowledge is which actions exist in which world (k_actions) and the robots' limits. */
#include "sim_ode/sim.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ode/ode.h>

#include "ctrl.h"
#include "subgoal/catalogue.h"

#define PI_ 3.14159265358979323846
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

enum { TAG_GROUND = 1, TAG_WHEEL, TAG_CASTER, TAG_CHASSIS, TAG_BAR, TAG_BALL, TAG_TABLE, TAG_CUP };
static int k_tags[] = {0, TAG_GROUND, TAG_WHEEL, TAG_CASTER, TAG_CHASSIS, TAG_BAR, TAG_BALL,
                       TAG_TABLE, TAG_CUP};
#define TAGP(t) ((void *)&k_tags[t])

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

/* --- small helpers ---------------------------------------------------------------------------- */

static void set_err(sim_world *w, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(w->err, sizeof w->err, fmt, ap);
    va_end(ap);
}

static double clampd(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }
static double noise(sim_world *w, double sd)
{
    return sd * w->opt.noise_scale * sim_rng_normal(&w->rng);
}

/* Perception noise (grip's cup location) from its own stream, see sim_world_seed. */
static double vision_noise(sim_world *w, double sd)
{
    return sd * w->opt.noise_scale * sim_rng_normal(&w->vision_rng);
}

static int ode_ready;
static void ode_quiet(int errnum, const char *msg, va_list ap)
{
    (void)errnum;
    (void)msg;
    (void)ap;
}

static void ensure_ode(void)
{
    if (!ode_ready) {
        dInitODE2(0);
        dSetMessageHandler(ode_quiet);
        ode_ready = 1;
    }
}

static void rot_z(dMatrix3 R, double a) { dRFromAxisAndAngle(R, 0, 0, 1, a); }

static double body_yaw(dBodyID b)
{
    const dReal *R = dBodyGetRotation(b);
    return atan2(R[4], R[0]);
}

/* --- building the ODE world from a state ------------------------------------------------------ */

static void teardown(sim_world *w)
{
    if (w->contacts) dJointGroupDestroy(w->contacts);
    if (w->space) dSpaceDestroy(w->space); /* destroys its geoms (cleanup mode on) */
    if (w->w) dWorldDestroy(w->w);         /* destroys bodies and joints */
    w->contacts = NULL;
    w->space = NULL;
    w->w = NULL;
    w->chassis = w->wheel[0] = w->wheel[1] = w->ball = w->link[0] = w->link[1] = w->wrist = NULL;
    w->ball_geom = NULL;
    w->grasp_j = NULL;
    memset(w->cup, 0, sizeof w->cup);
    memset(w->table_geom, 0, sizeof w->table_geom);
}

/* velocity of a point rigidly attached to a planar-moving frame */
static void planar_point_vel(double vx, double vy, double om, double rx, double ry, double *ox,
                             double *oy)
{
    *ox = vx - om * ry;
    *oy = vy + om * rx;
}

typedef struct base_geo {
    double wheel_r, track, mass, tau, com_x, com_z, caster_x[2], caster_r;
    int n_casters;
} base_geo;

static base_geo geo_of(sim_world_kind k)
{
    base_geo g;
    memset(&g, 0, sizeof g);
    if (k == SIM_WORLD_SOCCER) {
        g.wheel_r = SOC_WHEEL_R; g.track = SOC_TRACK; g.mass = SOC_MASS; g.tau = SOC_WHEEL_TAU;
        g.com_x = -0.04; g.com_z = 0.15; g.caster_x[0] = -0.19; g.caster_r = 0.04; g.n_casters = 1;
    } else {
        g.wheel_r = KIT_WHEEL_R; g.track = KIT_TRACK; g.mass = KIT_MASS; g.tau = KIT_WHEEL_TAU;
        g.com_x = 0.0; g.com_z = 0.40; g.caster_x[0] = -0.19; g.caster_x[1] = 0.19;
        g.caster_r = 0.04; g.n_casters = 2;
    }
    return g;
}

/* Base at axle-centre pose (ax, ay, phi) with forward speed v and turn rate om. */
static void build_base(sim_world *w, double ax, double ay, double phi, double v, double om)
{
    base_geo g = geo_of(w->kind);
    dMass m;
    dMatrix3 R;
    double c = cos(phi), s = sin(phi);
    double vx = v * c, vy = v * s, px, py, ox, oy;
    int i;
    dGeomID gm;
    w->com_off[0] = g.com_x;
    w->com_off[1] = 0.0;
    w->com_off[2] = g.com_z;
    w->chassis = dBodyCreate(w->w);
    px = ax + c * g.com_x;
    py = ay + s * g.com_x;
    dBodySetPosition(w->chassis, px, py, g.com_z);
    rot_z(R, phi);
    dBodySetRotation(w->chassis, R);
    if (w->kind == SIM_WORLD_SOCCER)
        dMassSetBoxTotal(&m, g.mass, 0.44, 0.38, 0.20);
    else
        dMassSetCylinderTotal(&m, g.mass, 3, KIT_BASE_R, KIT_BASE_H);
    dBodySetMass(w->chassis, &m);
    planar_point_vel(vx, vy, om, c * g.com_x, s * g.com_x, &ox, &oy);
    dBodySetLinearVel(w->chassis, ox, oy, 0);
    dBodySetAngularVel(w->chassis, 0, 0, om);
    /* chassis geoms, positioned relative to the centre of mass */
    if (w->kind == SIM_WORLD_SOCCER) {
        gm = dCreateBox(w->space, 0.38, 0.30, 0.16);
        dGeomSetData(gm, TAGP(TAG_CHASSIS));
        dGeomSetBody(gm, w->chassis);
        dGeomSetOffsetPosition(gm, -0.02 - g.com_x, 0, 0.18 - g.com_z);
        /* dribbler: a flat bar whose front face is BALL_R behind the holding point, and two
         * short side guides */
        gm = dCreateBox(w->space, 0.02, 0.30, 0.08);
        dGeomSetData(gm, TAGP(TAG_BAR));
        dGeomSetBody(gm, w->chassis);
        dGeomSetOffsetPosition(gm, SOC_HOLD_X - BALL_R - 0.01 - g.com_x, 0, BALL_R - g.com_z);
        for (i = 0; i < 2; ++i) {
            double side = i ? -1.0 : 1.0;
            /* guides 0.07 long, inner faces 0.12 m from the axis: the ball has 1.75 cm of
             * lateral play before it rests on a guide's tip, 4 cm behind its centre */
            gm = dCreateBox(w->space, 0.07, 0.02, 0.08);
            dGeomSetData(gm, TAGP(TAG_BAR));
            dGeomSetBody(gm, w->chassis);
            dGeomSetOffsetPosition(gm, SOC_HOLD_X - BALL_R + 0.035 - g.com_x, side * 0.13, BALL_R - g.com_z);
        }
    } else {
        gm = dCreateCylinder(w->space, KIT_BASE_R, KIT_BASE_H - 0.05);
        dGeomSetData(gm, TAGP(TAG_CHASSIS));
        dGeomSetBody(gm, w->chassis);
        dGeomSetOffsetPosition(gm, -g.com_x, 0, 0.05 + 0.5 * (KIT_BASE_H - 0.05) - g.com_z);
    }
    for (i = 0; i < g.n_casters; ++i) {
        gm = dCreateSphere(w->space, g.caster_r);
        dGeomSetData(gm, TAGP(TAG_CASTER));
        dGeomSetBody(gm, w->chassis);
        dGeomSetOffsetPosition(gm, g.caster_x[i] - g.com_x, 0, g.caster_r - g.com_z);
    }
    /* wheels: spheres on hinges along the robot's y axis, driven by velocity servos */
    for (i = 0; i < 2; ++i) {
        double side = i ? -1.0 : 1.0; /* 0 = left, 1 = right */
        double wx = ax - s * side * 0.5 * g.track, wy = ay + c * side * 0.5 * g.track;
        double wvx, wvy, spin;
        w->wheel[i] = dBodyCreate(w->w);
        dBodySetPosition(w->wheel[i], wx, wy, g.wheel_r);
        dBodySetRotation(w->wheel[i], R);
        dMassSetSphereTotal(&m, w->kind == SIM_WORLD_SOCCER ? 0.5 : 2.0, g.wheel_r);
        dBodySetMass(w->wheel[i], &m);
        gm = dCreateSphere(w->space, g.wheel_r);
        dGeomSetData(gm, TAGP(TAG_WHEEL));
        dGeomSetBody(gm, w->wheel[i]);
        planar_point_vel(vx, vy, om, wx - ax, wy - ay, &wvx, &wvy);
        dBodySetLinearVel(w->wheel[i], wvx, wvy, 0);
        spin = (v - side * om * 0.5 * g.track) / g.wheel_r;
        dBodySetAngularVel(w->wheel[i], -s * spin, c * spin, om);
        w->wheel_j[i] = dJointCreateHinge(w->w, 0);
        dJointAttach(w->wheel_j[i], w->wheel[i], w->chassis);
        dJointSetHingeAnchor(w->wheel_j[i], wx, wy, g.wheel_r);
        dJointSetHingeAxis(w->wheel_j[i], -s, c, 0);
        dJointSetHingeParam(w->wheel_j[i], dParamFMax, g.tau);
        dJointSetHingeParam(w->wheel_j[i], dParamVel, spin);
    }
}

/* Kitchen arm on the chassis: links at q = 0 first (so joint angles count from there), then moved. */
static void kitchen_arm_place(sim_world *w, double ax, double ay, double phi, double v, double om,
                              const double *q, const double *dq, double lift)
{
    double c = cos(phi), s = sin(phi);
    double sx = ax + c * SG_KITCHEN_SHOULDER_X, sy = ay + s * SG_KITCHEN_SHOULDER_X;
    double a1 = phi + q[0], a2 = phi + q[0] + q[1];
    double ex = sx + SG_KITCHEN_LINK1 * cos(a1), ey = sy + SG_KITCHEN_LINK1 * sin(a1);
    double tx = ex + SG_KITCHEN_LINK2 * cos(a2), ty = ey + SG_KITCHEN_LINK2 * sin(a2);
    double vx = v * c, vy = v * s, vsx, vsy, vex, vey, vtx, vty, o1 = om + dq[0], o2 = o1 + dq[1];
    double vcx, vcy;
    dMatrix3 R;
    planar_point_vel(vx, vy, om, sx - ax, sy - ay, &vsx, &vsy);
    planar_point_vel(vsx, vsy, o1, ex - sx, ey - sy, &vex, &vey);
    planar_point_vel(vex, vey, o2, tx - ex, ty - ey, &vtx, &vty);
    rot_z(R, a1);
    dBodySetRotation(w->link[0], R);
    dBodySetPosition(w->link[0], 0.5 * (sx + ex), 0.5 * (sy + ey), KIT_SHOULDER_Z);
    planar_point_vel(vsx, vsy, o1, 0.5 * (ex - sx), 0.5 * (ey - sy), &vcx, &vcy);
    dBodySetLinearVel(w->link[0], vcx, vcy, 0);
    dBodySetAngularVel(w->link[0], 0, 0, o1);
    rot_z(R, a2);
    dBodySetRotation(w->link[1], R);
    dBodySetPosition(w->link[1], 0.5 * (ex + tx), 0.5 * (ey + ty), KIT_SHOULDER_Z);
    planar_point_vel(vex, vey, o2, 0.5 * (tx - ex), 0.5 * (ty - ey), &vcx, &vcy);
    dBodySetLinearVel(w->link[1], vcx, vcy, 0);
    dBodySetAngularVel(w->link[1], 0, 0, o2);
    dBodySetRotation(w->wrist, R);
    dBodySetPosition(w->wrist, tx, ty, KIT_SHOULDER_Z - 0.05 - lift);
    dBodySetLinearVel(w->wrist, vtx, vty, 0);
    dBodySetAngularVel(w->wrist, 0, 0, o2);
}

static void build_kitchen_arm(sim_world *w, double ax, double ay, double phi, double v, double om,
                              const double *q, const double *dq, double lift)
{
    static const double zero[2] = {0, 0};
    double c = cos(phi), s = sin(phi);
    double sx = ax + c * SG_KITCHEN_SHOULDER_X, sy = ay + s * SG_KITCHEN_SHOULDER_X;
    double ex = sx + SG_KITCHEN_LINK1 * c, ey = sy + SG_KITCHEN_LINK1 * s;
    dMass m;
    int i;
    for (i = 0; i < 2; ++i) {
        double L = i ? SG_KITCHEN_LINK2 : SG_KITCHEN_LINK1, M = i ? KIT_M2 : KIT_M1;
        w->link[i] = dBodyCreate(w->w);
        dMassSetBoxTotal(&m, M, L, 0.08, 0.08);
        m.I[10] += KIT_REFL; /* reflected rotor inertia about the joint's (z) axis */
        dBodySetMass(w->link[i], &m);
    }
    w->wrist = dBodyCreate(w->w);
    dMassSetBoxTotal(&m, 0.4, 0.06, 0.06, 0.10);
    dBodySetMass(w->wrist, &m);
    kitchen_arm_place(w, ax, ay, phi, 0, 0, zero, zero, 0.0);
    w->arm_j[0] = dJointCreateHinge(w->w, 0);
    dJointAttach(w->arm_j[0], w->link[0], w->chassis);
    dJointSetHingeAnchor(w->arm_j[0], sx, sy, KIT_SHOULDER_Z);
    dJointSetHingeAxis(w->arm_j[0], 0, 0, 1);
    w->arm_j[1] = dJointCreateHinge(w->w, 0);
    dJointAttach(w->arm_j[1], w->link[1], w->link[0]);
    dJointSetHingeAnchor(w->arm_j[1], ex, ey, KIT_SHOULDER_Z);
    dJointSetHingeAxis(w->arm_j[1], 0, 0, 1);
    for (i = 0; i < 2; ++i) {
        dJointSetHingeParam(w->arm_j[i], dParamLoStop, -2.8);
        dJointSetHingeParam(w->arm_j[i], dParamHiStop, 2.8);
    }
    w->lift_j = dJointCreateSlider(w->w, 0);
    dJointAttach(w->lift_j, w->wrist, w->link[1]);
    dJointSetSliderAxis(w->lift_j, 0, 0, -1);
    dJointSetSliderParam(w->lift_j, dParamLoStop, -0.01);
    dJointSetSliderParam(w->lift_j, dParamHiStop, KIT_LIFT_MAX + 0.01);
    kitchen_arm_place(w, ax, ay, phi, v, om, q, dq, lift);
}

static void build_arm2(sim_world *w, const double *q, const double *dq)
{
    dMass m;
    dMatrix3 R, R1, R2;
    double c1 = cos(q[0]), s1 = sin(q[0]);
    double ax2[3], cx, cy, cz, c2, s2, w2[3], r[3];
    w->link[0] = dBodyCreate(w->w);
    dMassSetCapsuleTotal(&m, ARM2_M1, 3, 0.06, ARM2_L1);
    m.I[10] += ARM2_REFL1;
    dBodySetMass(w->link[0], &m);
    dBodySetPosition(w->link[0], 0, 0, 0.5 * ARM2_L1);
    w->link[1] = dBodyCreate(w->w);
    dMassSetCapsuleTotal(&m, ARM2_M2, 1, 0.04, ARM2_L2);
    m.I[5] += ARM2_REFL2; /* about the body's y axis = joint 2's axis */
    dBodySetMass(w->link[1], &m);
    dBodySetPosition(w->link[1], 0.5 * ARM2_L2, 0, ARM2_L1);
    w->arm_j[0] = dJointCreateHinge(w->w, 0);
    dJointAttach(w->arm_j[0], w->link[0], 0);
    dJointSetHingeAnchor(w->arm_j[0], 0, 0, 0);
    dJointSetHingeAxis(w->arm_j[0], 0, 0, 1);
    w->arm_j[1] = dJointCreateHinge(w->w, 0);
    dJointAttach(w->arm_j[1], w->link[1], w->link[0]);
    dJointSetHingeAnchor(w->arm_j[1], 0, 0, ARM2_L1);
    dJointSetHingeAxis(w->arm_j[1], 0, -1, 0);
    dJointSetHingeParam(w->arm_j[0], dParamLoStop, -ARM2_Q1_LIM);
    dJointSetHingeParam(w->arm_j[0], dParamHiStop, ARM2_Q1_LIM);
    dJointSetHingeParam(w->arm_j[1], dParamLoStop, -ARM2_Q2_LIM);
    dJointSetHingeParam(w->arm_j[1], dParamHiStop, ARM2_Q2_LIM);
    /* move to q */
    rot_z(R1, q[0]);
    dBodySetRotation(w->link[0], R1);
    dBodySetAngularVel(w->link[0], 0, 0, dq[0]);
    ax2[0] = s1; ax2[1] = -c1; ax2[2] = 0; /* Rz(q1) (0,-1,0) */
    dRFromAxisAndAngle(R2, ax2[0], ax2[1], ax2[2], q[1]);
    dMultiply0_333(R, R2, R1);
    dBodySetRotation(w->link[1], R);
    c2 = cos(q[1]);
    s2 = sin(q[1]);
    cx = 0.5 * ARM2_L2 * c2 * c1;
    cy = 0.5 * ARM2_L2 * c2 * s1;
    cz = ARM2_L1 + 0.5 * ARM2_L2 * s2;
    dBodySetPosition(w->link[1], cx, cy, cz);
    w2[0] = dq[1] * ax2[0];
    w2[1] = dq[1] * ax2[1];
    w2[2] = dq[0];
    dBodySetAngularVel(w->link[1], w2[0], w2[1], w2[2]);
    r[0] = cx; r[1] = cy; r[2] = cz - ARM2_L1;
    dBodySetLinearVel(w->link[1], w2[1] * r[2] - w2[2] * r[1], w2[2] * r[0] - w2[0] * r[2],
                      w2[0] * r[1] - w2[1] * r[0]);
}

static void build_cup(sim_world *w, int i, double x, double y, double z)
{
    dMass m;
    dGeomID g;
    w->cup[i] = dBodyCreate(w->w);
    dMassSetCylinderTotal(&m, CUP_M, 3, CUP_R, CUP_H);
    dBodySetMass(w->cup[i], &m);
    dBodySetPosition(w->cup[i], x, y, z);
    g = dCreateCylinder(w->space, CUP_R, CUP_H);
    dGeomSetData(g, TAGP(TAG_CUP));
    dGeomSetBody(g, w->cup[i]);
    dBodySetAutoDisableFlag(w->cup[i], 1);
}

static void attach_cup(sim_world *w, int i)
{
    w->grasp_j = dJointCreateFixed(w->w, 0);
    dJointAttach(w->grasp_j, w->cup[i], w->wrist);
    dJointSetFixed(w->grasp_j);
    dBodyEnable(w->cup[i]);
    w->held_cup = i;
}

static void detach_cup(sim_world *w)
{
    if (w->grasp_j) {
        dJointDestroy(w->grasp_j);
        w->grasp_j = NULL;
    }
    w->held_cup = -1;
}

/* Axle centre from the reported pose (soccer reports the ball-holding point). */
static void axle_from_pose(sim_world_kind k, double x, double y, double phi, double *ax, double *ay)
{
    double off = k == SIM_WORLD_SOCCER ? SOC_HOLD_X : 0.0;
    *ax = x - off * cos(phi);
    *ay = y - off * sin(phi);
}

static void build(sim_world *w, const sim_state *st)
{
    dGeomID g;
    uint32_t i;
    double ax, ay;
    ensure_ode();
    teardown(w);
    w->w = dWorldCreate();
    w->space = dSimpleSpaceCreate(0);
    w->contacts = dJointGroupCreate(0);
    dWorldSetGravity(w->w, 0, 0, -GRAVITY);
    dWorldSetQuickStepNumIterations(w->w, (int)w->opt.solver_iterations);
    dWorldSetERP(w->w, 0.2);
    dWorldSetCFM(w->w, 1e-9);
    dWorldSetContactSurfaceLayer(w->w, 0.001);
    dWorldSetAutoDisableLinearThreshold(w->w, 0.005);
    dWorldSetAutoDisableAngularThreshold(w->w, 0.01);
    dWorldSetAutoDisableSteps(w->w, 20);
    w->t = st->t;
    w->hold_init = 0;
    w->held_cup = -1;
    w->collided = 0;
    w->grip = st->grip;
    if (w->kind == SIM_WORLD_ARM2) {
        build_arm2(w, st->q, st->dq);
        w->st = *st;
        return;
    }
    w->ground = dCreatePlane(w->space, 0, 0, 1, 0);
    dGeomSetData(w->ground, TAGP(TAG_GROUND));
    axle_from_pose(w->kind, st->x, st->y, st->phi, &ax, &ay);
    build_base(w, ax, ay, st->phi, st->v, st->omega);
    if (w->kind == SIM_WORLD_SOCCER) {
        dMass m;
        w->ball = dBodyCreate(w->w);
        dMassSetSphereTotal(&m, BALL_M, BALL_R);
        /* a hollow ball: I = 2/3 m r^2 */
        m.I[0] = m.I[5] = m.I[10] = 2.0 / 3.0 * BALL_M * BALL_R * BALL_R;
        dBodySetMass(w->ball, &m);
        w->ball_geom = dCreateSphere(w->space, BALL_R);
        dGeomSetData(w->ball_geom, TAGP(TAG_BALL));
        dGeomSetBody(w->ball_geom, w->ball);
        dBodySetAngularDamping(w->ball, 0.002);
        if (st->ball_present) {
            dBodySetPosition(w->ball, st->ball[0], st->ball[1], BALL_R);
            dBodySetLinearVel(w->ball, st->ball_v[0], st->ball_v[1], 0);
            /* rolling */
            dBodySetAngularVel(w->ball, -st->ball_v[1] / BALL_R, st->ball_v[0] / BALL_R, 0);
        } else {
            dBodySetPosition(w->ball, 100.0, 100.0, BALL_R);
            dBodyDisable(w->ball);
            dGeomDisable(w->ball_geom);
        }
    } else {
        for (i = 0; i < st->n_tables; ++i) {
            const sim_table *tb = &st->tables[i];
            g = dCreateBox(w->space, tb->sx, tb->sy, tb->h);
            dGeomSetData(g, TAGP(TAG_TABLE));
            dGeomSetPosition(g, tb->x, tb->y, 0.5 * tb->h);
            w->table_geom[i] = g;
        }
        build_kitchen_arm(w, ax, ay, st->phi, st->v, st->omega, st->q, st->dq, st->lift);
        for (i = 0; i < st->n_cups; ++i) {
            if ((int)i == st->held_cup) {
                const dReal *p = dBodyGetPosition(w->wrist);
                build_cup(w, (int)i, p[0], p[1], p[2]);
                dBodySetLinearVel(w->cup[i], dBodyGetLinearVel(w->wrist)[0],
                                  dBodyGetLinearVel(w->wrist)[1], 0);
                attach_cup(w, (int)i);
            } else {
                build_cup(w, (int)i, st->cups[i].x, st->cups[i].y, st->cups[i].z);
            }
        }
    }
    w->st = *st;
}

/* --- reading the state ------------------------------------------------------------------------ */

static double hinge_angle(dJointID j) { return dJointGetHingeAngle(j); }

static void read_state(const sim_world *w, sim_state *st)
{
    uint32_t i;
    *st = w->st; /* layout */
    st->t = w->t;
    st->held_cup = w->held_cup;
    st->grip = w->grip;
    if (w->kind == SIM_WORLD_ARM2) {
        st->q[0] = hinge_angle(w->arm_j[0]);
        st->q[1] = hinge_angle(w->arm_j[1]);
        st->dq[0] = dJointGetHingeAngleRate(w->arm_j[0]);
        st->dq[1] = dJointGetHingeAngleRate(w->arm_j[1]);
        return;
    }
    {
        const dReal *p = dBodyGetPosition(w->chassis), *lv = dBodyGetLinearVel(w->chassis);
        const dReal *av = dBodyGetAngularVel(w->chassis);
        double phi = body_yaw(w->chassis), c = cos(phi), s = sin(phi);
        double ax = p[0] - c * w->com_off[0], ay = p[1] - s * w->com_off[0];
        double vax, vay, off = w->kind == SIM_WORLD_SOCCER ? SOC_HOLD_X : 0.0;
        planar_point_vel(lv[0], lv[1], av[2], ax - p[0], ay - p[1], &vax, &vay);
        st->x = ax + off * c;
        st->y = ay + off * s;
        st->phi = sim_wrap(phi);
        st->v = vax * c + vay * s;
        st->omega = av[2];
    }
    if (w->kind == SIM_WORLD_SOCCER) {
        if (st->ball_present) {
            const dReal *b = dBodyGetPosition(w->ball), *bv = dBodyGetLinearVel(w->ball);
            st->ball[0] = b[0];
            st->ball[1] = b[1];
            st->ball_v[0] = bv[0];
            st->ball_v[1] = bv[1];
        }
        return;
    }
    st->q[0] = hinge_angle(w->arm_j[0]);
    st->q[1] = hinge_angle(w->arm_j[1]);
    st->dq[0] = dJointGetHingeAngleRate(w->arm_j[0]);
    st->dq[1] = dJointGetHingeAngleRate(w->arm_j[1]);
    st->lift = dJointGetSliderPosition(w->lift_j);
    for (i = 0; i < st->n_cups; ++i) {
        const dReal *p = dBodyGetPosition(w->cup[i]);
        st->cups[i].x = p[0];
        st->cups[i].y = p[1];
        st->cups[i].z = p[2];
    }
}

/* --- collisions ------------------------------------------------------------------------------- */

static int is_robot(int t)
{
    return t == TAG_WHEEL || t == TAG_CASTER || t == TAG_CHASSIS || t == TAG_BAR;
}

static void near_cb(void *data, dGeomID a, dGeomID b)
{
    sim_world *w = (sim_world *)data;
    int ta = *(int *)dGeomGetData(a), tb = *(int *)dGeomGetData(b);
    dContact c[4];
    int n, i, tmp;
    double mu = 0.5, bounce = 0.0;
    dGeomID gt;
    dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
    if (is_robot(ta) && is_robot(tb))
        return;
    if (ba && bb && dAreConnectedExcluding(ba, bb, dJointTypeContact))
        return;
    if (ta > tb) { tmp = ta; ta = tb; tb = tmp; gt = a; a = b; b = gt; }
    if (ta == TAG_TABLE && tb == TAG_TABLE)
        return;
    if (ta == TAG_GROUND && tb == TAG_TABLE)
        return;
    n = dCollide(a, b, 4, &c[0].geom, sizeof(dContact));
    if (n <= 0)
        return;
    if (ta == TAG_GROUND && tb == TAG_WHEEL) mu = 1.0;
    else if (ta == TAG_GROUND && tb == TAG_CASTER) mu = 0.0;
    else if (ta == TAG_GROUND && tb == TAG_BALL) mu = 0.8;
    else if (tb == TAG_BALL) { mu = 0.2; bounce = 0.1; }
    else if (tb == TAG_CUP) mu = 0.6;
    if ((ta == TAG_CHASSIS || ta == TAG_WHEEL || ta == TAG_CASTER) && tb == TAG_TABLE)
        w->collided = 1;
    for (i = 0; i < n; ++i) {
        dJointID j;
        c[i].surface.mode = dContactApprox1 | dContactSoftCFM | dContactSoftERP |
                            (bounce > 0 ? dContactBounce : 0);
        c[i].surface.mu = mu;
        c[i].surface.bounce = bounce;
        c[i].surface.bounce_vel = 0.1;
        c[i].surface.soft_cfm = 1e-7;
        c[i].surface.soft_erp = 0.5;
        j = dJointCreateContact(w->w, w->contacts, &c[i]);
        dJointAttach(j, dGeomGetBody(c[i].geom.g1), dGeomGetBody(c[i].geom.g2));
    }
}

/* --- options, defaults, names ----------------------------------------------------------------- */

sim_status sim_options_default(sim_world_kind kind, sim_options *o)
{
    if (!o)
        return SIM_E_NULL;
    if ((int)kind < 0 || kind >= SIM_WORLD_END_)
        return SIM_E_ARGUMENT;
    memset(o, 0, sizeof *o);
    o->dt = kind == SIM_WORLD_ARM2 ? 0.002 : 0.01;
    o->time_limit = 0.0;
    o->noise_scale = 1.0;
    o->gain_scale = 1.0;
    o->torque_scale = 1.0;
    o->dribble_v_max = 1.0;
    o->dribble_acc = 0.8;
    o->dribble_lat_acc = 0.8;
    o->dribble_omega_max = 1.0;
    o->solver_iterations = 10;
    /* the arm chains need the exact (LCP) solver: quickstep lets a 1 kg link on a 60 kg base sag */
    o->exact_solver = kind != SIM_WORLD_SOCCER;
    return SIM_OK;
}

static sim_status check_options(const sim_options *o)
{
    if (!(o->dt > 0.0 && o->dt <= 1.0) || !(o->time_limit >= 0.0 && o->time_limit <= 1e5) ||
        !(o->noise_scale >= 0.0 && o->noise_scale <= 100.0) || !(o->gain_scale > 0.0) ||
        !(o->torque_scale > 0.0) || !isfinite(o->gain_scale) || !isfinite(o->torque_scale) ||
        !(o->dribble_v_max > 0.0 && o->dribble_v_max <= 5.0) ||
        !(o->dribble_acc > 0.0 && o->dribble_acc <= 50.0) ||
        !(o->dribble_lat_acc > 0.0 && o->dribble_lat_acc <= 50.0) ||
        !(o->dribble_omega_max > 0.0 && o->dribble_omega_max <= 20.0) ||
        o->solver_iterations < 1 || o->solver_iterations > 1000)
        return SIM_E_ARGUMENT;
    return SIM_OK;
}

sim_status sim_default_state(sim_world_kind kind, sim_state *s)
{
    if (!s)
        return SIM_E_NULL;
    if ((int)kind < 0 || kind >= SIM_WORLD_END_)
        return SIM_E_ARGUMENT;
    memset(s, 0, sizeof *s);
    s->held_cup = -1;
    if (kind == SIM_WORLD_SOCCER) {
        s->x = -3.0;
        s->ball_present = 1;
        s->ball[0] = 0.0;
        s->ball[1] = 0.0;
    } else if (kind == SIM_WORLD_KITCHEN) {
        s->grip = KIT_GRIP_OPEN;
        s->q[0] = 1.2; /* arm folded in: q1 left, q2 back */
        s->q[1] = -2.4;
        s->n_tables = 2;
        s->tables[0].x = 2.0; s->tables[0].y = 0.0; s->tables[0].sx = 0.8; s->tables[0].sy = 1.2;
        s->tables[0].h = TABLE_H;
        s->tables[1].x = 0.0; s->tables[1].y = 2.5; s->tables[1].sx = 1.2; s->tables[1].sy = 0.8;
        s->tables[1].h = TABLE_H;
        s->n_cups = 1;
        s->cups[0].x = 1.75; s->cups[0].y = 0.1; s->cups[0].z = TABLE_H + 0.5 * CUP_H;
    }
    return SIM_OK;
}

const char *sim_strerror(sim_status s)
{
    switch (s) {
    case SIM_OK: return "ok";
    case SIM_E_NULL: return "a required pointer is NULL";
    case SIM_E_ARGUMENT: return "an argument is out of range";
    case SIM_E_UNKNOWN_ACTION: return "unknown action name";
    case SIM_E_WRONG_WORLD: return "the action does not exist in this world";
    case SIM_E_PARAM_COUNT: return "wrong number of action parameters";
    case SIM_E_PARAM_RANGE: return "an action parameter is non-finite or out of range";
    case SIM_E_PRECONDITION: return "the action's precondition does not hold";
    case SIM_E_STATE: return "invalid world state";
    case SIM_E_NEEDS_RESET: return "the world blew up: reset it or set a state";
    case SIM_E_BUSY: return "an action is running";
    case SIM_E_IDLE: return "no action is running or has ended";
    case SIM_E_NOMEM: return "out of memory";
    case SIM_E_TRAJ: return "inconsistent trajectory buffer";
    default: return "unknown sim_status";
    }
}

const char *sim_failure_name(sim_failure f)
{
    static const char *const names[] = {"none", "timeout", "ball_lost", "collision", "blowup",
                                        "unreachable", "grasp", "joint_limit"};
    return ((int)f >= 0 && f < SIM_FAIL_END_) ? names[f] : "unknown";
}

static const char *const k_world_names[] = {"arm2", "soccer", "kitchen"};

const char *sim_world_name(sim_world_kind k)
{
    return ((int)k >= 0 && k < SIM_WORLD_END_) ? k_world_names[k] : "unknown";
}

sim_status sim_world_kind_from_name(const char *name, sim_world_kind *k)
{
    int i;
    if (!name || !k)
        return SIM_E_NULL;
    for (i = 0; i < (int)SIM_WORLD_END_; ++i)
        if (strcmp(name, k_world_names[i]) == 0) {
            *k = (sim_world_kind)i;
            return SIM_OK;
        }
    return SIM_E_ARGUMENT;
}

/* The simulator's own knowledge of the actions: which worlds have them and which quantities it
 * needs from the parameters (by role and variable; the layout is the catalogue's). */
#define WORLD_BIT(k) (1u << (unsigned)(k))
#define VB(v) (1u << (unsigned)(v))
typedef struct sim_action_def {
    const char *name; /* the catalogue's type name */
    int act;
    unsigned worlds;  /* WORLD_BIT of each world that has it */
    uint32_t start, goal, set; /* VB of the variables needed at the start, the goal, settings */
} sim_action_def;

#define POSE_VARS (VB(SG_VAR_X) | VB(SG_VAR_Y) | VB(SG_VAR_PHI) | VB(SG_VAR_V))
#define ARM_VARS (VB(SG_VAR_Q1) | VB(SG_VAR_Q2))
#define JOINT_VARS (ARM_VARS | VB(SG_VAR_DQ1) | VB(SG_VAR_DQ2))
static const sim_action_def k_actions[] = {
    {"goto_pose", ACT_GOTO_POSE, WORLD_BIT(SIM_WORLD_SOCCER) | WORLD_BIT(SIM_WORLD_KITCHEN),
     POSE_VARS, POSE_VARS, 0},
    {"dribble_ball", ACT_DRIBBLE, WORLD_BIT(SIM_WORLD_SOCCER), POSE_VARS, POSE_VARS, 0},
    {"reach", ACT_REACH, WORLD_BIT(SIM_WORLD_ARM2), JOINT_VARS, JOINT_VARS,
     VB(SG_VAR_VC1) | VB(SG_VAR_VC2) | VB(SG_VAR_ACC1) | VB(SG_VAR_ACC2)},
    {"goto_pose_arm", ACT_GOTO_POSE_ARM, WORLD_BIT(SIM_WORLD_KITCHEN), POSE_VARS | ARM_VARS,
     POSE_VARS | ARM_VARS, 0},
    {"grip", ACT_GRIP, WORLD_BIT(SIM_WORLD_KITCHEN),
     VB(SG_VAR_X) | VB(SG_VAR_Y) | VB(SG_VAR_PHI) | ARM_VARS, 0, VB(SG_VAR_TX) | VB(SG_VAR_TY)},
    {"put", ACT_PUT, WORLD_BIT(SIM_WORLD_KITCHEN),
     VB(SG_VAR_X) | VB(SG_VAR_Y) | VB(SG_VAR_PHI) | ARM_VARS, 0, VB(SG_VAR_TX) | VB(SG_VAR_TY)}};
#undef POSE_VARS
#undef ARM_VARS
#undef JOINT_VARS

static const sg_action_type *catalogue_type(const char *name)
{
    size_t i, n = 0;
    const sg_action_type *const *t = sg_builtin_types(&n);
    for (i = 0; i < n; ++i)
        if (strcmp(t[i]->name, name) == 0)
            return t[i];
    return NULL;
}

/* The action of that name in world k: its definition and catalogue type. Returns the act code,
 * -1 if the action exists only in other worlds, -2 if the simulator does not know it (or the
 * catalogue has no such type). */
static int action_of(sim_world_kind k, const char *name, const sim_action_def **def,
                     const sg_action_type **type)
{
    size_t i;
    *def = NULL;
    *type = NULL;
    for (i = 0; i < sizeof k_actions / sizeof k_actions[0]; ++i) {
        if (strcmp(k_actions[i].name, name) != 0)
            continue;
        *type = catalogue_type(name);
        if (!*type)
            return -2;
        *def = &k_actions[i];
        return (k_actions[i].worlds & WORLD_BIT(k)) ? k_actions[i].act : -1;
    }
    return -2;
}

/* The parameters by role and variable (a SETTING without a variable is not read). */
static void decode_params(const sg_action_type *t, const double *p, act_params *ap)
{
    uint32_t j;
    memset(ap, 0, sizeof *ap);
    for (j = 0; j < t->n_params; ++j) {
        const sg_param_info *pi = &t->params[j];
        unsigned v = (unsigned)pi->var;
        if (pi->role == SG_ROLE_START && v >= 1u && v < (unsigned)SG_STATE_VAR_END) {
            ap->start[v] = p[j];
            ap->has_start[v] = 1;
        } else if (pi->role == SG_ROLE_GOAL && v >= 1u && v < (unsigned)SG_STATE_VAR_END) {
            ap->goal[v] = p[j];
            ap->has_goal[v] = 1;
        } else if (pi->role == SG_ROLE_SETTING && v >= 1u && v < (unsigned)SG_VAR_END_) {
            ap->set[v] = p[j];
            ap->has_set[v] = 1;
        }
    }
}

/* The first quantity the action needs that the decoded parameters lack: 0 if none, else the
 * variable, with its role in *role. */
static unsigned missing_var(const sim_action_def *d, const act_params *ap, sg_param_role *role)
{
    unsigned v;
    for (v = 1u; v < (unsigned)SG_VAR_END_; ++v) {
        if (v < (unsigned)SG_STATE_VAR_END && (d->start & VB(v)) && !ap->has_start[v]) {
            *role = SG_ROLE_START;
            return v;
        }
        if (v < (unsigned)SG_STATE_VAR_END && (d->goal & VB(v)) && !ap->has_goal[v]) {
            *role = SG_ROLE_GOAL;
            return v;
        }
        if ((d->set & VB(v)) && !ap->has_set[v]) {
            *role = SG_ROLE_SETTING;
            return v;
        }
    }
    return 0u;
}

sim_status sim_action_param_count(sim_world_kind kind, const char *action, size_t *n)
{
    int a;
    const sim_action_def *def;
    const sg_action_type *type;
    if (!action || !n)
        return SIM_E_NULL;
    *n = 0;
    a = action_of(kind, action, &def, &type);
    if (a > 0)
        *n = type->n_params;
    return a > 0 ? SIM_OK : (a == -1 ? SIM_E_WRONG_WORLD : SIM_E_UNKNOWN_ACTION);
}

/* --- world lifetime --------------------------------------------------------------------------- */

sim_status sim_world_create(sim_world_kind kind, const sim_options *options, uint64_t seed,
                            sim_world **out)
{
    sim_world *w;
    sim_state st;
    sim_status s;
    if (!out)
        return SIM_E_NULL;
    *out = NULL;
    if ((int)kind < 0 || kind >= SIM_WORLD_END_)
        return SIM_E_ARGUMENT;
    w = (sim_world *)calloc(1, sizeof *w);
    if (!w)
        return SIM_E_NOMEM;
    w->kind = kind;
    if (options)
        w->opt = *options;
    else
        sim_options_default(kind, &w->opt);
    s = check_options(&w->opt);
    if (s != SIM_OK) {
        free(w);
        return s;
    }
    sim_default_state(kind, &st);
    sim_world_seed(w, seed);
    build(w, &st);
    *out = w;
    return SIM_OK;
}

void sim_world_destroy(sim_world *w)
{
    if (!w)
        return;
    teardown(w);
    free(w);
}

sim_status sim_world_seed(sim_world *w, uint64_t seed)
{
    if (!w)
        return SIM_E_NULL;
    sim_rng_seed(&w->rng, seed);
    /* ODE's solver reorders constraints with its own generator: give each world its own seed */
    w->ode_seed = (unsigned long)(sim_rng_next(&w->rng) & 0xffffffffu);
    /* the vision stream: the n-th grip after seeding sees the n-th location error whatever ran
     * before it (the per-step sensor noise depends on how many steps that took) */
    sim_rng_seed(&w->vision_rng, seed ^ 0x5649534e5247ull);
    return SIM_OK;
}

sim_status sim_world_reset(sim_world *w, uint64_t seed)
{
    sim_state st;
    if (!w)
        return SIM_E_NULL;
    sim_default_state(w->kind, &st);
    sim_world_seed(w, seed);
    w->act = ACT_NONE;
    w->have_result = 0;
    w->broken = 0;
    w->err[0] = '\0';
    build(w, &st);
    return SIM_OK;
}

static int finite_state(const sim_state *s)
{
    const double *d = &s->t;
    size_t i, n = (size_t)((const char *)&s->ball_present - (const char *)&s->t) / sizeof(double);
    for (i = 0; i < n; ++i)
        if (!isfinite(d[i]))
            return 0;
    return isfinite(s->ball[0]) && isfinite(s->ball[1]) && isfinite(s->ball_v[0]) &&
           isfinite(s->ball_v[1]);
}

static sim_status validate_state(sim_world *w, const sim_state *s)
{
    uint32_t i;
    if (!finite_state(s)) {
        set_err(w, "state has a non-finite value");
        return SIM_E_STATE;
    }
    if (w->kind == SIM_WORLD_ARM2) {
        if (fabs(s->q[0]) > ARM2_Q1_LIM || fabs(s->q[1]) > ARM2_Q2_LIM) {
            set_err(w, "arm2 joints beyond their limits (|q1| <= %.2f, |q2| <= %.2f)", ARM2_Q1_LIM, ARM2_Q2_LIM);
            return SIM_E_STATE;
        }
        return SIM_OK;
    }
    if (s->v < 0.0 || s->v > 3.0 || fabs(s->omega) > 10.0) {
        set_err(w, "base speed %.3g m/s / turn rate %.3g rad/s out of range", s->v, s->omega);
        return SIM_E_STATE;
    }
    if (w->kind == SIM_WORLD_KITCHEN) {
        if (s->n_tables > SIM_MAX_TABLES || s->n_cups > SIM_MAX_CUPS || s->held_cup >= (int)s->n_cups ||
            s->held_cup < -1 || s->lift < 0.0 || s->lift > KIT_LIFT_MAX || s->grip < 0.0 ||
            s->grip > KIT_GRIP_OPEN) {
            set_err(w, "kitchen state: counts, held cup, lift or grip out of range");
            return SIM_E_STATE;
        }
        for (i = 0; i < s->n_tables; ++i)
            if (!(s->tables[i].sx > 0.05 && s->tables[i].sy > 0.05 && s->tables[i].h > 0.1 &&
                  isfinite(s->tables[i].x) && isfinite(s->tables[i].y))) {
                set_err(w, "table %u has a bad size", (unsigned)i);
                return SIM_E_STATE;
            }
        if (fabs(s->q[0]) > 2.8 || fabs(s->q[1]) > 2.8) {
            set_err(w, "kitchen arm joints beyond +-2.8 rad");
            return SIM_E_STATE;
        }
    }
    return SIM_OK;
}

sim_status sim_world_set_state(sim_world *w, const sim_state *s)
{
    sim_status st;
    if (!w || !s)
        return SIM_E_NULL;
    if (w->act != ACT_NONE)
        return SIM_E_BUSY;
    st = validate_state(w, s);
    if (st != SIM_OK)
        return st;
    w->broken = 0;
    build(w, s);
    return SIM_OK;
}

sim_status sim_world_get_state(const sim_world *w, sim_state *s)
{
    if (!w || !s)
        return SIM_E_NULL;
    read_state(w, s);
    return SIM_OK;
}

sim_world_kind sim_world_kind_of(const sim_world *w) { return w->kind; }
const sim_options *sim_world_options(const sim_world *w) { return &w->opt; }
double sim_world_dt(const sim_world *w) { return w->opt.dt; }
const char *sim_last_error(const sim_world *w) { return w && w->err[0] ? w->err : ""; }

/* --- actions ---------------------------------------------------------------------------------- */

static sim_base_limits base_limits(const sim_world *w, int act)
{
    sim_base_limits L;
    if (w->kind == SIM_WORLD_SOCCER && act == ACT_DRIBBLE) {
        L.v_max = w->opt.dribble_v_max;
        L.acc = L.dec = w->opt.dribble_acc;
        L.omega_max = w->opt.dribble_omega_max;
        L.alpha_max = 2.0 * w->opt.dribble_omega_max;
        L.lat_acc = w->opt.dribble_lat_acc;
    } else if (w->kind == SIM_WORLD_SOCCER) {
        L.v_max = 2.0;
        L.acc = 1.5;
        L.dec = 2.0;
        L.omega_max = 4.0;
        L.alpha_max = 10.0;
        L.lat_acc = 3.0;
    } else {
        L.v_max = 0.9;
        L.acc = 0.6;
        L.dec = 0.8;
        L.omega_max = 1.5;
        L.alpha_max = 3.0;
        L.lat_acc = 0.8;
    }
    return L;
}

/* tolerances of the goal condition of the base actions */
static double pos_tol(const sim_world *w) { return w->kind == SIM_WORLD_SOCCER ? 0.08 : 0.06; }
static double head_tol(const sim_world *w) { return w->kind == SIM_WORLD_SOCCER ? 0.20 : 0.15; }
static double speed_tol(const sim_world *w) { return w->kind == SIM_WORLD_SOCCER ? 0.20 : 0.10; }

static double default_time_limit(const sim_world *w, int act)
{
    if (w->opt.time_limit > 0.0)
        return w->opt.time_limit;
    switch (act) {
    case ACT_REACH: return 10.0;
    case ACT_DRIBBLE: return 40.0;
    case ACT_GRIP: case ACT_PUT: return 20.0;
    default: return w->kind == SIM_WORLD_SOCCER ? 30.0 : 60.0;
    }
}

static int all_finite(const double *p, size_t n)
{
    size_t i;
    for (i = 0; i < n; ++i)
        if (!isfinite(p[i]))
            return 0;
    return 1;
}

/* Distance along the heading from the base centre to the first table edge (or -1). */
static double edge_distance(const sim_world *w, double x, double y, double phi, int *table)
{
    double dx = cos(phi), dy = sin(phi), best = -1.0;
    uint32_t i;
    *table = -1;
    for (i = 0; i < w->st.n_tables; ++i) {
        const sim_table *t = &w->st.tables[i];
        double lo[2] = {t->x - 0.5 * t->sx, t->y - 0.5 * t->sy}, hi[2] = {t->x + 0.5 * t->sx, t->y + 0.5 * t->sy};
        double o[2] = {x, y}, d[2] = {dx, dy}, tin = -1e30, tout = 1e30;
        int k, ok = 1;
        for (k = 0; k < 2; ++k) {
            if (fabs(d[k]) < 1e-12) {
                if (o[k] < lo[k] || o[k] > hi[k]) ok = 0;
            } else {
                double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
                if (a > b) { double tmp = a; a = b; b = tmp; }
                if (a > tin) tin = a;
                if (b < tout) tout = b;
            }
        }
        if (ok && tin <= tout && tin >= 0.0 && (best < 0.0 || tin < best)) {
            best = tin;
            *table = (int)i;
        }
    }
    return best;
}

static int over_table(const sim_world *w, double x, double y, double margin)
{
    uint32_t i;
    for (i = 0; i < w->st.n_tables; ++i) {
        const sim_table *t = &w->st.tables[i];
        if (fabs(x - t->x) <= 0.5 * t->sx - margin && fabs(y - t->y) <= 0.5 * t->sy - margin)
            return (int)i;
    }
    return -1;
}

static void finish(sim_world *w, sim_failure f, const char *why)
{
    w->res.success = f == SIM_FAIL_NONE;
    w->res.failure = f;
    w->res.duration = w->t - w->t0;
    w->res.max_speed = w->max_speed;
    w->res.max_joint_speed[0] = w->max_dq[0];
    w->res.max_joint_speed[1] = w->max_dq[1];
    read_state(w, &w->res.final_state);
    w->have_result = 1;
    w->hold_init = 0;
    w->act = ACT_NONE;
    if (f == SIM_FAIL_BLOWUP)
        w->broken = 1;
    if (why)
        set_err(w, "%s", why);
    else if (f == SIM_FAIL_NONE)
        w->err[0] = '\0';
}

static sim_status param_error(sim_world *w, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(w->err, sizeof w->err, fmt, ap);
    va_end(ap);
    return SIM_E_PARAM_RANGE;
}

#define S_(v) ap->start[SG_VAR_##v]
#define G_(v) ap->goal[SG_VAR_##v]
#define SET_(v) ap->set[SG_VAR_##v]

/* Ranges of the decoded parameters (the robot's limits); checked whatever the start flags. */
static sim_status check_params(sim_world *w, int act, const act_params *ap)
{
    if (act == ACT_REACH) {
        static const sg_var q[2] = {SG_VAR_Q1, SG_VAR_Q2}, dq[2] = {SG_VAR_DQ1, SG_VAR_DQ2};
        static const sg_var vc[2] = {SG_VAR_VC1, SG_VAR_VC2}, acc[2] = {SG_VAR_ACC1, SG_VAR_ACC2};
        int j;
        for (j = 0; j < 2; ++j) {
            double lim = j ? ARM2_Q2_LIM : ARM2_Q1_LIM;
            if (fabs(ap->start[q[j]]) > lim - 0.02 || fabs(ap->goal[q[j]]) > lim - 0.02)
                return param_error(w, "reach: joint %d positions must be within +-%.2f rad", j + 1, lim - 0.02);
            if (!(ap->set[vc[j]] > 0.0 && ap->set[vc[j]] <= 4.0))
                return param_error(w, "reach: cruise speed vc%d must be in (0, 4] rad/s", j + 1);
            if (!(ap->set[acc[j]] > 0.0 && ap->set[acc[j]] <= 30.0))
                return param_error(w, "reach: acceleration acc%d must be in (0, 30] rad/s^2", j + 1);
            if (fabs(ap->start[dq[j]]) > 4.0 || fabs(ap->goal[dq[j]]) > ap->set[vc[j]] + 1e-12)
                return param_error(w, "reach: |dq%d| <= 4 and |dq%dg| <= vc%d required", j + 1, j + 1, j + 1);
        }
        return SIM_OK;
    }
    if (act == ACT_GOTO_POSE || act == ACT_DRIBBLE || act == ACT_GOTO_POSE_ARM) {
        double vmax = w->kind == SIM_WORLD_SOCCER ? 2.0 : 0.9;
        double lim = w->kind == SIM_WORLD_SOCCER ? 20.0 : 50.0;
        if (fabs(S_(X)) > lim || fabs(S_(Y)) > lim || fabs(G_(X)) > lim || fabs(G_(Y)) > lim)
            return param_error(w, "positions must be within +-%g m", lim);
        if (act == ACT_DRIBBLE) {
            if (S_(V) < 0.0 || S_(V) > 0.3)
                return param_error(w, "dribble_ball: start speed v must be in [0, 0.3] m/s");
            vmax = w->opt.dribble_v_max;
        }
        if (S_(V) < 0.0 || S_(V) > vmax || G_(V) < 0.0 || G_(V) > vmax)
            return param_error(w, "speeds v, vg must be in [0, %g] m/s", vmax);
        if (act == ACT_GOTO_POSE_ARM &&
            (fabs(S_(Q1)) > 2.7 || fabs(S_(Q2)) > 2.7 || fabs(G_(Q1)) > 2.7 || fabs(G_(Q2)) > 2.7))
            return param_error(w, "goto_pose_arm: arm angles must be within +-2.7 rad");
        return SIM_OK;
    }
    /* grip, put: the base pose and the target point in the world frame */
    if (fabs(S_(X)) > 50.0 || fabs(S_(Y)) > 50.0 || fabs(SET_(TX)) > 50.0 || fabs(SET_(TY)) > 50.0)
        return param_error(w, "positions must be within +-50 m");
    if (fabs(S_(Q1)) > 2.7 || fabs(S_(Q2)) > 2.7)
        return param_error(w, "arm start angles must be within +-2.7 rad");
    return SIM_OK;
}

/* Sets the start state the parameters describe. */
static sim_status apply_start(sim_world *w, int act, const act_params *ap)
{
    sim_state s;
    read_state(w, &s);
    s.t = w->t;
    if (act == ACT_REACH) {
        s.q[0] = S_(Q1); s.q[1] = S_(Q2); s.dq[0] = S_(DQ1); s.dq[1] = S_(DQ2);
    } else if (act == ACT_GOTO_POSE || act == ACT_DRIBBLE || act == ACT_GOTO_POSE_ARM) {
        s.x = S_(X); s.y = S_(Y); s.phi = sim_wrap(S_(PHI)); s.v = S_(V); s.omega = 0.0;
        if (act == ACT_GOTO_POSE_ARM) {
            s.q[0] = S_(Q1); s.q[1] = S_(Q2);
        }
        if (w->kind == SIM_WORLD_KITCHEN) {
            s.dq[0] = s.dq[1] = 0.0;
            if (s.held_cup < 0) s.lift = 0.0;
        }
        if (act == ACT_DRIBBLE) {
            double c = cos(s.phi), sn = sin(s.phi);
            s.ball_present = 1;
            s.ball[0] = s.x + 0.002 * c;
            s.ball[1] = s.y + 0.002 * sn;
            s.ball_v[0] = s.v * c;
            s.ball_v[1] = s.v * sn;
        }
    } else { /* grip, put: the base at (x, y, phi) facing a table, at rest; the target on a table */
        const char *name = act == ACT_GRIP ? "grip" : "put";
        int table, tb;
        double d = edge_distance(w, S_(X), S_(Y), S_(PHI), &table);
        if (d < 0.40 - 1e-9 || d > 0.80 + 1e-9) {
            if (d < 0.0)
                set_err(w, "%s: the base must face a table edge at 0.40-0.80 m (it faces no table)", name);
            else
                set_err(w, "%s: the base must face a table edge at 0.40-0.80 m (d = %g)", name, d);
            return SIM_E_PRECONDITION;
        }
        if (s.n_cups < 1) {
            set_err(w, "%s from parameters needs a cup", name);
            return SIM_E_PRECONDITION;
        }
        tb = over_table(w, SET_(TX), SET_(TY), CUP_R);
        if (tb < 0)
            return param_error(w, "%s: the target (tx, ty) = (%.3f, %.3f) is not on a table", name,
                               SET_(TX), SET_(TY));
        s.x = S_(X);
        s.y = S_(Y);
        s.phi = sim_wrap(S_(PHI));
        s.v = s.omega = 0.0;
        s.q[0] = S_(Q1); s.q[1] = S_(Q2); s.dq[0] = s.dq[1] = 0.0;
        s.lift = 0.0;
        if (act == ACT_GRIP) { /* cup 0 stands on the table at the target */
            s.held_cup = -1;
            s.grip = KIT_GRIP_OPEN;
            s.cups[0].x = SET_(TX);
            s.cups[0].y = SET_(TY);
            s.cups[0].z = s.tables[tb].h + 0.5 * CUP_H;
        } else {
            s.held_cup = 0;
            s.grip = 2.0 * CUP_R;
        }
    }
    {
        sim_status st = validate_state(w, &s);
        if (st != SIM_OK)
            return st;
    }
    build(w, &s);
    return SIM_OK;
}

static void arm_pid_init(sim_world *w)
{
    int j;
    double g = w->opt.gain_scale, tq = w->opt.torque_scale;
    for (j = 0; j < 2; ++j) {
        sim_pid *p = &w->pid[j];
        double inertia, wn;
        if (w->kind == SIM_WORLD_ARM2) {
            inertia = j ? 0.215 : 0.25;
            wn = 30.0;
            p->u_max = (j ? ARM2_TAU2 : ARM2_TAU1) * tq;
        } else {
            inertia = j ? 0.2 : 0.6;
            wn = 12.0;
            p->u_max = (j ? KIT_TAU2 : KIT_TAU1) * tq;
        }
        p->kp = g * inertia * wn * wn;
        p->kd = g * 2.0 * inertia * wn;
        p->ki = g * inertia * wn * wn * 2.0;
        p->i_max = 0.05;
        p->integral = 0.0;
    }
    w->lift_pid.kp = 300.0 * g;
    w->lift_pid.kd = 30.0 * g;
    w->lift_pid.ki = 200.0 * g;
    w->lift_pid.i_max = 0.05;
    w->lift_pid.u_max = 50.0 * tq;
    w->lift_pid.integral = 0.0;
}

static void start_arm_move(sim_world *w, const double *q0, const double *dq0, const double *qg,
                           const double *dqg, const double *vc, const double *acc)
{
    int j;
    double t[2], vcs[2] = {vc[0], vc[1]}, tw;
    /* synchronised: the joint that would arrive first cruises slower, so both arrive together */
    for (j = 0; j < 2; ++j)
        t[j] = sim_profile_duration(q0[j], dq0[j], qg[j], dqg[j], vc[j], acc[j], w->opt.dt, 60.0);
    if (t[0] > 0.0 && t[1] > 0.0) {
        tw = fmax(t[0], t[1]);
        for (j = 0; j < 2; ++j)
            if (t[j] < tw - w->opt.dt)
                vcs[j] = sim_profile_sync_vc(q0[j], dq0[j], qg[j], dqg[j], vc[j], acc[j], w->opt.dt, tw);
    }
    for (j = 0; j < 2; ++j) {
        sim_profile_init(&w->prof[j], q0[j], dq0[j], qg[j], dqg[j], vcs[j], acc[j]);
        w->joint_done[j] = 0;
    }
    w->arm_active = 1;
}

sim_status sim_action_begin(sim_world *w, const char *action, const double *params,
                            size_t n_params, unsigned flags, sim_traj *traj)
{
    size_t n;
    int act;
    sim_status s;
    sim_state st;
    const sim_action_def *def;
    const sg_action_type *type;
    act_params dec;
    const act_params *ap = &w->ap; /* after it is set below */
    sg_param_role role = SG_ROLE_SETTING;
    unsigned miss;
    static const char *const role_names[] = {"setting", "start", "goal"};
    if (!w || !action || (!params && n_params))
        return SIM_E_NULL;
    if (w->act != ACT_NONE)
        return SIM_E_BUSY;
    if (w->broken) {
        set_err(w, "the world blew up in its last action: reset it or set a state");
        return SIM_E_NEEDS_RESET;
    }
    if (flags & ~SIM_FROM_CURRENT)
        return SIM_E_ARGUMENT;
    act = action_of(w->kind, action, &def, &type);
    if (act == -2) {
        set_err(w, "unknown action '%s'", action);
        return SIM_E_UNKNOWN_ACTION;
    }
    if (act == -1) {
        set_err(w, "action '%s' does not exist in the %s world", action, sim_world_name(w->kind));
        return SIM_E_WRONG_WORLD;
    }
    n = type->n_params;
    if (n_params != n) {
        set_err(w, "%s takes %u parameters, got %u", action, (unsigned)n, (unsigned)n_params);
        return SIM_E_PARAM_COUNT;
    }
    if (traj && (traj->count > traj->capacity || (traj->capacity && !traj->samples) ||
                 !isfinite(traj->period)))
        return SIM_E_TRAJ;
    if (!all_finite(params, n))
        return param_error(w, "%s: a parameter is NaN or infinite", action);
    decode_params(type, params, &dec);
    miss = missing_var(def, &dec, &role);
    if (miss) {
        set_err(w, "%s: the catalogue's type has no %s parameter for %s", action,
                role_names[role], sg_var_name((sg_var)miss));
        return SIM_E_UNKNOWN_ACTION;
    }
    s = check_params(w, act, &dec);
    if (s != SIM_OK)
        return s;
    if (!(flags & SIM_FROM_CURRENT)) {
        s = apply_start(w, act, &dec);
        if (s != SIM_OK)
            return s;
    }
    w->ap = dec;
    w->act_flags = flags;
    w->phase = 0;
    w->t0 = w->t;
    w->phase_t = 0.0;
    w->t_limit = default_time_limit(w, act);
    w->traj = traj;
    w->next_sample = w->t;
    w->max_speed = 0.0;
    w->max_dq[0] = w->max_dq[1] = 0.0;
    w->have_result = 0;
    w->arm_active = 0;
    w->target_cup = -1;
    w->approach_ball = 0;
    w->wheel_bias[0] = noise(w, 0.005);
    w->wheel_bias[1] = noise(w, 0.005);
    memset(&w->res, 0, sizeof w->res);
    arm_pid_init(w);
    read_state(w, &st);
    w->hold_q[0] = st.q[0];
    w->hold_q[1] = st.q[1];
    sim_profile_init(&w->lift_prof, st.lift, 0.0, st.lift, 0.0, KIT_LIFT_V, 1.0);
    w->act = act;

    if (act == ACT_DRIBBLE && (flags & SIM_FROM_CURRENT)) {
        double ex = st.ball[0] - st.x, ey = st.ball[1] - st.y;
        /* the start speed may exceed 0.3 m/s by the goal-speed tolerance of the approach */
        if (!st.ball_present || sqrt(ex * ex + ey * ey) > 0.06 || st.v > 0.3 + speed_tol(w)) {
            w->act = ACT_NONE;
            set_err(w, "dribble_ball: the ball must be within 0.06 m of the dribbler (is %.3f m) and "
                    "the speed <= 0.3 m/s (+0.2 tolerance; is %.3f m/s)", sqrt(ex * ex + ey * ey), st.v);
            return SIM_E_PRECONDITION;
        }
    }
    if (act == ACT_GOTO_POSE || act == ACT_DRIBBLE || act == ACT_GOTO_POSE_ARM) {
        sim_base_limits L = base_limits(w, act);
        /* the controller steers the axle centre onto the goal of the axle centre (for soccer the
         * goal is given for the ball-holding point ahead of it) */
        double off = w->kind == SIM_WORLD_SOCCER ? SOC_HOLD_X : 0.0, pg = sim_wrap(G_(PHI));
        sim_pose_ctrl_init(&w->pose, &L, G_(X) - off * cos(pg), G_(Y) - off * sin(pg), pg,
                           G_(V), st.v, st.omega, pos_tol(w));
        w->pose.speed_tol = speed_tol(w);
        /* approachBall: a goto_pose to the ball's position ends with the ball in the dribbler */
        w->approach_ball = act == ACT_GOTO_POSE && w->kind == SIM_WORLD_SOCCER && st.ball_present &&
                           hypot(G_(X) - st.ball[0], G_(Y) - st.ball[1]) < 0.10;
        /* approachBall: slow at the ball with room ahead to speed up: speed up, do not back up
         * for a new run-up (the ball is ahead, not behind) */
        w->pose.runup_room = w->approach_ball;
        if (act == ACT_GOTO_POSE_ARM) {
            double qg[2] = {G_(Q1), G_(Q2)}, z[2] = {0, 0};
            double vc[2] = {KIT_ARM_VC, KIT_ARM_VC}, ac[2] = {KIT_ARM_ACC, KIT_ARM_ACC};
            start_arm_move(w, st.q, st.dq, qg, z, vc, ac);
        }
    } else if (act == ACT_REACH) {
        double qg[2] = {G_(Q1), G_(Q2)}, dqg[2] = {G_(DQ1), G_(DQ2)};
        double vc[2] = {SET_(VC1), SET_(VC2)}, ac[2] = {SET_(ACC1), SET_(ACC2)};
        start_arm_move(w, st.q, st.dq, qg, dqg, vc, ac);
    } else if (act == ACT_GRIP || act == ACT_PUT) {
        int table;
        double d = edge_distance(w, st.x, st.y, st.phi, &table);
        double c = cos(st.phi), sn = sin(st.phi), tx, ty, rx, ry, qg[2];
        double z[2] = {0, 0}, vc[2] = {KIT_ARM_VC, KIT_ARM_VC}, ac[2] = {KIT_ARM_ACC, KIT_ARM_ACC};
        if (d < 0.35 || d > 0.85) {
            w->act = ACT_NONE;
            set_err(w, "%s: the base is %s from a table edge (needs 0.40-0.80 m)", action,
                    d < 0.0 ? "not facing a table" : "too near or too far");
            return SIM_E_PRECONDITION;
        }
        if (act == ACT_PUT && st.held_cup < 0) {
            w->act = ACT_NONE;
            set_err(w, "put: no cup in the gripper");
            return SIM_E_PRECONDITION;
        }
        if (act == ACT_GRIP && st.held_cup >= 0) {
            w->act = ACT_NONE;
            set_err(w, "grip: the gripper already holds a cup");
            return SIM_E_PRECONDITION;
        }
        /* the target point in the world (grip: the cup expected there; put: the place point) */
        tx = SET_(TX);
        ty = SET_(TY);
        if (act == ACT_GRIP) {
            uint32_t i;
            double best = 0.10;
            for (i = 0; i < st.n_cups; ++i) {
                double ex = st.cups[i].x - tx, ey = st.cups[i].y - ty, e = sqrt(ex * ex + ey * ey);
                if (e < best && st.cups[i].z > 0.3) {
                    best = e;
                    w->target_cup = (int)i;
                }
            }
            if (w->target_cup < 0) {
                finish(w, SIM_FAIL_UNREACHABLE, "grip: no cup within 0.10 m of the target point");
                return SIM_OK;
            }
            /* the cup as the robot locates it (vision: 1 cm, 3 mm in height, 1 sigma) */
            tx = st.cups[w->target_cup].x + vision_noise(w, 0.01);
            ty = st.cups[w->target_cup].y + vision_noise(w, 0.01);
            w->lift_target = (KIT_SHOULDER_Z - 0.05) - (st.cups[w->target_cup].z + vision_noise(w, 0.003));
        } else {
            int tb = over_table(w, tx, ty, CUP_R);
            if (tb < 0) {
                finish(w, SIM_FAIL_UNREACHABLE, "put: the place point is not over a table");
                return SIM_OK;
            }
            w->lift_target = (KIT_SHOULDER_Z - 0.05) - (w->st.tables[tb].h + 0.5 * CUP_H + 0.003);
        }
        rx = c * (tx - st.x) + sn * (ty - st.y);
        ry = -sn * (tx - st.x) + c * (ty - st.y);
        if (!sg_kitchen_arm_ik(rx, ry, &qg[0], &qg[1]) || w->lift_target < 0.0 ||
            w->lift_target > KIT_LIFT_MAX) {
            finish(w, SIM_FAIL_UNREACHABLE, "the target is outside the arm's workspace");
            return SIM_OK;
        }
        qg[0] = sim_wrap(qg[0]);
        w->q_target[0] = qg[0];
        w->q_target[1] = qg[1];
        start_arm_move(w, st.q, st.dq, qg, z, vc, ac);
    }
    return SIM_OK;
}

#undef S_
#undef G_
#undef SET_

/* True state of the base's controlled point, and its measurement. */
static void base_true(const sim_world *w, double *x, double *y, double *phi, double *v, double *om)
{
    const dReal *p = dBodyGetPosition(w->chassis), *lv = dBodyGetLinearVel(w->chassis);
    const dReal *av = dBodyGetAngularVel(w->chassis);
    double ph = body_yaw(w->chassis), c = cos(ph), s = sin(ph);
    double ax = p[0] - c * w->com_off[0], ay = p[1] - s * w->com_off[0], vax, vay;
    double off = w->kind == SIM_WORLD_SOCCER ? SOC_HOLD_X : 0.0;
    planar_point_vel(lv[0], lv[1], av[2], ax - p[0], ay - p[1], &vax, &vay);
    *x = ax + off * c;
    *y = ay + off * s;
    *phi = ph;
    *v = vax * c + vay * s;
    *om = av[2];
}

static int body_ok(dBodyID b)
{
    const dReal *p = dBodyGetPosition(b), *v = dBodyGetLinearVel(b), *a = dBodyGetAngularVel(b);
    int i;
    for (i = 0; i < 3; ++i)
        if (!(fabs(p[i]) < 1e5) || !(fabs(v[i]) < 1e5) || !(fabs(a[i]) < 1e5))
            return 0;
    return 1;
}

static int physics_ok(const sim_world *w)
{
    int i;
    if (w->chassis && (!body_ok(w->chassis) || !body_ok(w->wheel[0]) || !body_ok(w->wheel[1])))
        return 0;
    for (i = 0; i < 2; ++i)
        if (w->link[i] && !body_ok(w->link[i]))
            return 0;
    if (w->ball && w->st.ball_present && !body_ok(w->ball))
        return 0;
    return 1;
}

static void record(sim_world *w, int force)
{
    sim_traj *tr = w->traj;
    sim_sample *sm;
    sim_state s;
    if (!tr || (!force && w->t + 1e-12 < w->next_sample))
        return;
    if (tr->count >= tr->capacity) {
        tr->truncated = 1;
        return;
    }
    read_state(w, &s);
    sm = &tr->samples[tr->count++];
    sm->t = w->t - w->t0;
    sm->x = s.x; sm->y = s.y; sm->phi = s.phi; sm->v = s.v; sm->omega = s.omega;
    sm->q1 = s.q[0]; sm->q2 = s.q[1]; sm->dq1 = s.dq[0]; sm->dq2 = s.dq[1];
    sm->ball_x = s.ball[0]; sm->ball_y = s.ball[1];
    sm->ref1 = w->prof[0].p; sm->ref2 = w->prof[1].p;
    if (tr->period > 0.0)
        while (w->next_sample <= w->t + 1e-12)
            w->next_sample += tr->period;
}

/* Arm joint torques from the PID (profile reference, or holding). */
static void arm_control(sim_world *w, const double *q, const double *dq)
{
    int j;
    for (j = 0; j < 2; ++j) {
        double ref, dref, ff = 0.0, tau;
        if (w->arm_active) {
            sim_profile_step(&w->prof[j], w->opt.dt);
            ref = w->prof[j].p;
            dref = w->prof[j].v;
        } else {
            ref = w->hold_q[j];
            dref = 0.0;
        }
        if (w->kind == SIM_WORLD_ARM2 && j == 1) /* nominal gravity compensation (5 % off) */
            ff = 1.05 * ARM2_M2 * GRAVITY * 0.5 * ARM2_L2 * cos(q[1]);
        tau = sim_pid_update(&w->pid[j], ref - q[j], dref - dq[j], ff, w->opt.dt);
        tau += noise(w, 0.1);
        dJointAddHingeTorque(w->arm_j[j], tau);
    }
}

static void apply_joint_friction(sim_world *w)
{
    int j;
    for (j = 0; j < 2; ++j) {
        double r = dJointGetHingeAngleRate(w->arm_j[j]);
        double visc = w->kind == SIM_WORLD_ARM2 ? ARM2_VISC : 0.3;
        double coul = w->kind == SIM_WORLD_ARM2 ? ARM2_COUL : 0.2;
        dJointAddHingeTorque(w->arm_j[j], -visc * r - coul * tanh(r / 0.01));
    }
}

static void dribbler_force(sim_world *w)
{
    const dReal *b = dBodyGetPosition(w->ball), *bv = dBodyGetLinearVel(w->ball);
    double x, y, phi, v, om, c, s, rx, ry, rvx, pvx, pvy, f;
    base_true(w, &x, &y, &phi, &v, &om);
    c = cos(phi);
    s = sin(phi);
    rx = c * (b[0] - x) + s * (b[1] - y);
    ry = -s * (b[0] - x) + c * (b[1] - y);
    if (rx < -0.02 || rx > 0.05 || fabs(ry) > 0.06)
        return;
    /* velocity of the ball relative to the holding point, along the robot's axis */
    planar_point_vel(v * c, v * s, om, SOC_HOLD_X * c, SOC_HOLD_X * s, &pvx, &pvy);
    rvx = c * (bv[0] - pvx) + s * (bv[1] - pvy);
    f = 80.0 * (rx + 0.005) + 6.0 * rvx;
    f = clampd(f, 0.0, SOC_HOLD_FMAX * w->opt.torque_scale);
    dBodyAddForce(w->ball, -f * c, -f * s, 0);
    dBodyAddForceAtPos(w->chassis, f * c, f * s, 0, b[0], b[1], BALL_R);
}

static int lift_update(sim_world *w)
{
    double pos = dJointGetSliderPosition(w->lift_j), rate = dJointGetSliderPositionRate(w->lift_j);
    double m = 0.4 + (w->held_cup >= 0 ? CUP_M : 0.0), f;
    sim_profile_step(&w->lift_prof, w->opt.dt);
    f = sim_pid_update(&w->lift_pid, w->lift_prof.p - pos, w->lift_prof.v - rate, -m * GRAVITY,
                       w->opt.dt);
    dJointAddSliderForce(w->lift_j, f);
    return w->lift_prof.arrived && fabs(w->lift_prof.target - pos) < 0.005 && fabs(rate) < 0.03;
}

/* put: the held cup stands on the table below it and the lowering has stopped. The lift's
 * target assumes the cup hangs at the wrist as grip meant to hold it, but grip attaches it where
 * the fingers met it (the height measured with 3 mm noise, the lift within 5 mm of its target),
 * so the cup may touch the table before the lift reaches its target; the lift then stalls (a
 * real arm feels the contact as the lift's effort). Without this test put waited for the stalled
 * lift until its time limit (Table II's put timeouts). */
static int held_cup_stands(const sim_world *w)
{
    const dReal *cp;
    int tb;
    if (w->held_cup < 0 || !w->lift_prof.arrived ||
        fabs(dJointGetSliderPositionRate(w->lift_j)) >= 0.03)
        return 0;
    cp = dBodyGetPosition(w->cup[w->held_cup]);
    tb = over_table(w, cp[0], cp[1], 0.0);
    return tb >= 0 && cp[2] - 0.5 * CUP_H - w->st.tables[tb].h < 0.004;
}

static void start_lift(sim_world *w, double target)
{
    double pos = dJointGetSliderPosition(w->lift_j), rate = dJointGetSliderPositionRate(w->lift_j);
    sim_profile_init(&w->lift_prof, pos, rate, target, 0.0, KIT_LIFT_V, 1.0);
}

/* Each joint counts as there once it passed its target within tolerance (position and
 * velocity) after its profile arrived; with a target velocity it moves on, as it would into the
 * next segment. */
static int arm_at_target(sim_world *w, const double *q, const double *dq, double tq, double tdq)
{
    int j;
    for (j = 0; j < 2; ++j)
        if (w->prof[j].arrived && fabs(q[j] - w->prof[j].target) <= tq &&
            fabs(dq[j] - w->prof[j].v_target) <= tdq)
            w->joint_done[j] = 1;
    return w->joint_done[0] && w->joint_done[1];
}

/* One physics step of the running action. Returns 1 while it keeps running. */
static int step_once(sim_world *w)
{
    double q[2] = {0, 0}, dq[2] = {0, 0}, x = 0, y = 0, phi = 0, v = 0, om = 0;
    double mx, my, mphi;
    int done = 0, j;
    const double dt = w->opt.dt;
    unsigned long saved;

    /* sensing (with noise) */
    if (w->link[0]) {
        for (j = 0; j < 2; ++j) {
            q[j] = dJointGetHingeAngle(w->arm_j[j]) + noise(w, 2e-4);
            dq[j] = dJointGetHingeAngleRate(w->arm_j[j]) + noise(w, 0.01);
        }
    }
    if (w->chassis) {
        base_true(w, &x, &y, &phi, &v, &om);
        mx = x + noise(w, 0.005);
        my = y + noise(w, 0.005);
        mphi = phi + noise(w, 0.005);
    } else {
        mx = my = mphi = 0.0;
    }

    /* goal condition (on measurements), checked before acting */
    switch (w->act) {
    case ACT_GOTO_POSE:
    case ACT_DRIBBLE:
    case ACT_GOTO_POSE_ARM: {
        double ex = w->ap.goal[SG_VAR_X] - mx, ey = w->ap.goal[SG_VAR_Y] - my;
        if (w->approach_ball) { /* the ball as perceived, and the controller's goal follows it */
            const dReal *b = dBodyGetPosition(w->ball);
            double bx = b[0] + noise(w, 0.005), by = b[1] + noise(w, 0.005);
            ex = bx - mx;
            ey = by - my;
            /* the goal condition is on the ball-to-holding-point distance; the axle's goal
             * is the ball seen from the goal heading, but at the ball from the measured
             * heading: otherwise a heading error inside the tolerance shifts the axle's goal
             * sideways by SOC_HOLD_X sin(error) (5 cm at 0.18 rad), the pose controller steers
             * beside the ball, stops and backs up for a new run-up (+3-4 s) */
            double hphi = hypot(ex, ey) < SOC_NEAR_BALL ? mphi : w->pose.phig;
            w->pose.xg = bx - SOC_HOLD_X * cos(hphi);
            w->pose.yg = by - SOC_HOLD_X * sin(hphi);
        }
        int base_done = sqrt(ex * ex + ey * ey) < (w->approach_ball ? 0.04 : pos_tol(w)) &&
                        fabs(sim_wrap(mphi - w->ap.goal[SG_VAR_PHI])) < head_tol(w) &&
                        fabs(v - w->ap.goal[SG_VAR_V]) < speed_tol(w);
        if (w->act == ACT_GOTO_POSE_ARM)
            base_done = base_done && arm_at_target(w, q, dq, KIT_TOL_Q, KIT_TOL_DQ);
        done = base_done;
        break;
    }
    case ACT_REACH:
        done = arm_at_target(w, q, dq, ARM2_TOL_Q, ARM2_TOL_DQ);
        break;
    default:
        break;
    }
    if (done) {
        finish(w, SIM_FAIL_NONE, NULL);
        return 0;
    }
    if (w->t - w->t0 >= w->t_limit - 1e-9) {
        finish(w, SIM_FAIL_TIMEOUT, "the goal was not reached within the time limit");
        return 0;
    }

    /* control */
    if (w->chassis) {
        base_geo g = geo_of(w->kind);
        double vc = 0.0, wc = 0.0;
        if (w->act == ACT_GOTO_POSE || w->act == ACT_DRIBBLE || w->act == ACT_GOTO_POSE_ARM) {
            double off = w->kind == SIM_WORLD_SOCCER ? SOC_HOLD_X : 0.0;
            sim_pose_ctrl_step(&w->pose, mx - off * cos(mphi), my - off * sin(mphi), mphi, dt, &vc, &wc);
        } else if (w->act == ACT_HOLD) { /* idle: brake to rest within the limits */
            const sim_base_limits *L = &w->pose.lim;
            w->pose.v_ref -= clampd(w->pose.v_ref, -L->dec * dt, L->dec * dt);
            w->pose.w_ref -= clampd(w->pose.w_ref, -L->alpha_max * dt, L->alpha_max * dt);
            vc = w->pose.v_ref;
            wc = w->pose.w_ref;
        }
        for (j = 0; j < 2; ++j) {
            double side = j ? -1.0 : 1.0;
            double spin = (vc - side * wc * 0.5 * g.track) / g.wheel_r;
            spin *= 1.0 + w->wheel_bias[j] + noise(w, 0.01);
            dJointSetHingeParam(w->wheel_j[j], dParamVel, spin);
            dJointSetHingeParam(w->wheel_j[j], dParamFMax, g.tau * w->opt.torque_scale);
        }
    }
    if (w->link[0]) {
        apply_joint_friction(w);
        arm_control(w, q, dq);
    }
    if (w->kind == SIM_WORLD_SOCCER && w->st.ball_present) {
        /* rolling resistance of the carpet: 0.4 m/s^2 against the ball's motion */
        const dReal *bv = dBodyGetLinearVel(w->ball);
        double sp = sqrt(bv[0] * bv[0] + bv[1] * bv[1]);
        if (sp > 1e-3) {
            double f = BALL_ROLL_DECEL * BALL_M * fmin(1.0, sp / 0.02);
            dBodyAddForce(w->ball, -f * bv[0] / sp, -f * bv[1] / sp, 0);
        }
        dribbler_force(w);
    }
    if (w->kind == SIM_WORLD_KITCHEN) {
        int lifted = lift_update(w);
        w->phase_t += dt;
        if (w->act == ACT_GRIP || w->act == ACT_PUT) {
            switch (w->phase) {
            case 0: /* arm to the target, fingers open (grip) */
                if (w->act == ACT_GRIP)
                    w->grip = fmin(KIT_GRIP_OPEN, w->grip + KIT_GRIP_V * dt);
                if (arm_at_target(w, q, dq, KIT_TOL_Q, KIT_TOL_DQ) &&
                    (w->act == ACT_PUT || w->grip >= KIT_GRIP_OPEN)) {
                    w->phase = 1;
                    start_lift(w, w->lift_target);
                }
                break;
            case 1: /* lower (put: until the cup stands on the table) */
                if (lifted || (w->act == ACT_PUT && held_cup_stands(w)))
                    w->phase = 2;
                break;
            case 2:
                if (w->act == ACT_GRIP) { /* close until the fingers meet the cup, or each other */
                    const dReal *wp = dBodyGetPosition(w->wrist), *cp = dBodyGetPosition(w->cup[w->target_cup]);
                    double ex = cp[0] - wp[0], ey = cp[1] - wp[1], ez = cp[2] - wp[2];
                    int between = sqrt(ex * ex + ey * ey) < 0.5 * KIT_GRIP_OPEN - CUP_R && fabs(ez) < 0.03;
                    w->grip -= KIT_GRIP_V * dt;
                    if (between && w->grip <= 2.0 * CUP_R) {
                        w->grip = 2.0 * CUP_R;
                        attach_cup(w, w->target_cup);
                        w->phase = 3;
                        start_lift(w, 0.0);
                    } else if (w->grip <= 0.0) {
                        w->grip = 0.0;
                        finish(w, SIM_FAIL_GRASP, "grip: the fingers closed without the cup");
                        return 0;
                    }
                } else {
                    w->grip += KIT_GRIP_V * dt;
                    if (w->grip >= 2.0 * CUP_R + 0.005 && w->held_cup >= 0)
                        detach_cup(w);
                    if (w->grip >= KIT_GRIP_OPEN) {
                        w->grip = KIT_GRIP_OPEN;
                        w->phase = 3;
                        start_lift(w, 0.0);
                    }
                }
                break;
            case 3:
                if (lifted) {
                    done = 1;
                }
                break;
            default:
                break;
            }
        }
    }

    /* physics */
    if (w->space) {
        dSpaceCollide(w->space, w, near_cb);
    }
    saved = dRandGetSeed();
    dRandSetSeed(w->ode_seed);
    if (w->opt.exact_solver)
        dWorldStep(w->w, dt);
    else
        dWorldQuickStep(w->w, dt);
    w->ode_seed = dRandGetSeed();
    dRandSetSeed(saved);
    if (w->contacts)
        dJointGroupEmpty(w->contacts);
    w->t += dt;

    /* outcome checks */
    if (w->act == ACT_HOLD) {
        w->collided = 0; /* idle: only a blow-up matters */
        if (!physics_ok(w)) {
            w->broken = 1;
            set_err(w, "the physics state became non-finite or absurd while idle");
            return 0;
        }
        return 1;
    }
    if (!physics_ok(w)) {
        finish(w, SIM_FAIL_BLOWUP, "the physics state became non-finite or absurd");
        return 0;
    }
    if (w->chassis) {
        base_true(w, &x, &y, &phi, &v, &om);
        if (fabs(v) > w->max_speed)
            w->max_speed = fabs(v);
    }
    if (w->link[0]) {
        for (j = 0; j < 2; ++j) {
            double a = dJointGetHingeAngle(w->arm_j[j]), r = fabs(dJointGetHingeAngleRate(w->arm_j[j]));
            double lim = w->kind == SIM_WORLD_ARM2 ? (j ? ARM2_Q2_LIM : ARM2_Q1_LIM) : 2.8;
            if (r > w->max_dq[j])
                w->max_dq[j] = r;
            if (fabs(a) > lim - 0.005) {
                record(w, 1);
                finish(w, SIM_FAIL_JOINT_LIMIT, "an arm joint reached its mechanical limit");
                return 0;
            }
        }
    }
    record(w, 0);
    if (w->collided) {
        finish(w, SIM_FAIL_COLLISION, "the base collided with a table");
        return 0;
    }
    if (w->act == ACT_DRIBBLE) {
        const dReal *b = dBodyGetPosition(w->ball);
        double ex = b[0] - x, ey = b[1] - y;
        if (sqrt(ex * ex + ey * ey) > 0.10) {
            finish(w, SIM_FAIL_BALL_LOST, "the ball left the dribbler");
            return 0;
        }
    }
    if (done) {
        finish(w, SIM_FAIL_NONE, NULL);
        return 0;
    }
    return 1;
}

sim_status sim_action_step(sim_world *w, uint32_t max_steps, int *running)
{
    uint32_t i;
    if (!w || !running)
        return SIM_E_NULL;
    *running = 0;
    if (w->act == ACT_NONE)
        return w->have_result ? SIM_OK : SIM_E_IDLE;
    if (max_steps == 0)
        return SIM_E_ARGUMENT;
    if (w->t == w->t0 && w->traj && w->traj->count == 0)
        record(w, 1);
    for (i = 0; i < max_steps; ++i) {
        w->res.steps++;
        if (!step_once(w))
            break;
    }
    *running = w->act != ACT_NONE;
    return SIM_OK;
}

sim_status sim_world_advance(sim_world *w, uint32_t steps)
{
    uint32_t i;
    if (!w)
        return SIM_E_NULL;
    if (w->act != ACT_NONE)
        return SIM_E_BUSY;
    if (w->broken)
        return SIM_E_NEEDS_RESET;
    if (!w->hold_init) {
        sim_state st;
        read_state(w, &st);
        arm_pid_init(w);
        w->arm_active = 0;
        w->hold_q[0] = st.q[0];
        w->hold_q[1] = st.q[1];
        sim_profile_init(&w->lift_prof, st.lift, 0.0, st.lift, 0.0, KIT_LIFT_V, 1.0);
        w->pose.lim = base_limits(w, ACT_GOTO_POSE);
        w->pose.v_ref = st.v;
        w->pose.w_ref = st.omega;
        w->wheel_bias[0] = w->wheel_bias[1] = 0.0;
        w->hold_init = 1;
    }
    w->act = ACT_HOLD;
    w->t0 = w->t;
    w->t_limit = 1e300;
    w->traj = NULL;
    for (i = 0; i < steps; ++i)
        if (!step_once(w))
            break;
    w->act = ACT_NONE;
    return w->broken ? SIM_E_NEEDS_RESET : SIM_OK;
}

sim_status sim_action_abort(sim_world *w)
{
    if (!w)
        return SIM_E_NULL;
    if (w->act == ACT_NONE)
        return SIM_E_IDLE;
    finish(w, SIM_FAIL_TIMEOUT, "aborted");
    return SIM_OK;
}

sim_status sim_action_result(const sim_world *w, sim_result *r)
{
    if (!w || !r)
        return SIM_E_NULL;
    if (!w->have_result)
        return SIM_E_IDLE;
    *r = w->res;
    return SIM_OK;
}

sim_status sim_execute(sim_world *w, const char *action, const double *params, size_t n_params,
                       unsigned flags, sim_traj *traj, sim_result *result)
{
    sim_status s;
    int running = 1;
    if (!result)
        return SIM_E_NULL;
    s = sim_action_begin(w, action, params, n_params, flags, traj);
    if (s != SIM_OK)
        return s;
    while (running) {
        s = sim_action_step(w, 100000u, &running);
        if (s != SIM_OK)
            return s;
    }
    return sim_action_result(w, result);
}
