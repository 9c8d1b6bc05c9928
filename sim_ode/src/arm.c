/* The arms: arm2 (PowerCube-like yaw + pitch on a fixed base) and the kitchen arm (two planar
 * yaw joints on the base, a wrist lift slider). Building them, the joint PIDs with synchronised
 * trapezoidal profiles (ctrl.c), joint friction, the goal test and the joint limits. */
#include "world_internal.h"

/* Links at the origin at q = 0, then moved to q with velocities dq. */
void sw_arm2_build(sim_world *w, const double *q, const double *dq)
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
    sw_rot_z(R1, q[0]);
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
    sw_planar_point_vel(vx, vy, om, sx - ax, sy - ay, &vsx, &vsy);
    sw_planar_point_vel(vsx, vsy, o1, ex - sx, ey - sy, &vex, &vey);
    sw_planar_point_vel(vex, vey, o2, tx - ex, ty - ey, &vtx, &vty);
    sw_rot_z(R, a1);
    dBodySetRotation(w->link[0], R);
    dBodySetPosition(w->link[0], 0.5 * (sx + ex), 0.5 * (sy + ey), KIT_SHOULDER_Z);
    sw_planar_point_vel(vsx, vsy, o1, 0.5 * (ex - sx), 0.5 * (ey - sy), &vcx, &vcy);
    dBodySetLinearVel(w->link[0], vcx, vcy, 0);
    dBodySetAngularVel(w->link[0], 0, 0, o1);
    sw_rot_z(R, a2);
    dBodySetRotation(w->link[1], R);
    dBodySetPosition(w->link[1], 0.5 * (ex + tx), 0.5 * (ey + ty), KIT_SHOULDER_Z);
    sw_planar_point_vel(vex, vey, o2, 0.5 * (tx - ex), 0.5 * (ty - ey), &vcx, &vcy);
    dBodySetLinearVel(w->link[1], vcx, vcy, 0);
    dBodySetAngularVel(w->link[1], 0, 0, o2);
    dBodySetRotation(w->wrist, R);
    dBodySetPosition(w->wrist, tx, ty, KIT_SHOULDER_Z - 0.05 - lift);
    dBodySetLinearVel(w->wrist, vtx, vty, 0);
    dBodySetAngularVel(w->wrist, 0, 0, o2);
}

void sw_kitchen_arm_build(sim_world *w, double ax, double ay, double phi, double v, double om,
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

/* --- control ---------------------------------------------------------------------------------- */

void sw_arm_pid_init(sim_world *w)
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

void sw_arm_hold(sim_world *w, const sim_state *st)
{
    w->hold_q[0] = st->q[0];
    w->hold_q[1] = st->q[1];
    sim_profile_init(&w->lift_prof, st->lift, 0.0, st->lift, 0.0, KIT_LIFT_V, 1.0);
}

void sw_arm_move_start(sim_world *w, const double *q0, const double *dq0, const double *qg,
                       const double *dqg, const double *vc, const double *acc)
{
    int j, exact = w->kind == SIM_WORLD_ARM2; /* arm2: profiles that land on the way-point */
    double t[2], vcs[2] = {vc[0], vc[1]}, tw, dt = w->opt.dt;
    /* synchronised: the joint that would arrive first cruises slower, so both arrive together */
    for (j = 0; j < 2; ++j)
        t[j] = sim_profile_duration(q0[j], dq0[j], qg[j], dqg[j], vc[j], acc[j], dt, 60.0, exact);
    if (t[0] > 0.0 && t[1] > 0.0) {
        tw = fmax(t[0], t[1]);
        for (j = 0; j < 2; ++j)
            if (t[j] < tw - dt)
                vcs[j] = sim_profile_sync_vc(q0[j], dq0[j], qg[j], dqg[j], vc[j], acc[j], dt, tw, exact);
    }
    for (j = 0; j < 2; ++j) {
        sim_profile_init(&w->prof[j], q0[j], dq0[j], qg[j], dqg[j], vcs[j], acc[j]);
        w->prof[j].exact_end = exact;
        w->joint_done[j] = 0;
    }
    w->arm_active = 1;
}

/* Encoder positions and velocities with noise. */
void sw_arm_sense(sim_world *w, double *q, double *dq)
{
    int j;
    for (j = 0; j < 2; ++j) {
        q[j] = dJointGetHingeAngle(w->arm_j[j]) + sw_noise(w, 2e-4);
        dq[j] = dJointGetHingeAngleRate(w->arm_j[j]) + sw_noise(w, 0.01);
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

/* Joint friction, then the PID torques (profile reference, or holding). */
void sw_arm_actuate(sim_world *w, const double *q, const double *dq)
{
    int j;
    apply_joint_friction(w);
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
        tau += sw_noise(w, 0.1);
        dJointAddHingeTorque(w->arm_j[j], tau);
    }
}

/* Each joint counts as there once it passed its target within tolerance (position and
 * velocity) after its profile arrived; with a target velocity it moves on, as it would into the
 * next segment. */
int sw_arm_at_target(sim_world *w, const double *q, const double *dq, double tq, double tdq)
{
    int j;
    for (j = 0; j < 2; ++j)
        if (w->prof[j].arrived && fabs(q[j] - w->prof[j].target) <= tq &&
            fabs(dq[j] - w->prof[j].v_target) <= tdq)
            w->joint_done[j] = 1;
    return w->joint_done[0] && w->joint_done[1];
}

int sw_arm_at_limit(sim_world *w)
{
    int j;
    for (j = 0; j < 2; ++j) {
        double a = dJointGetHingeAngle(w->arm_j[j]), r = fabs(dJointGetHingeAngleRate(w->arm_j[j]));
        double lim = w->kind == SIM_WORLD_ARM2 ? (j ? ARM2_Q2_LIM : ARM2_Q1_LIM) : 2.8;
        if (r > w->max_dq[j])
            w->max_dq[j] = r;
        if (fabs(a) > lim - 0.005)
            return 1;
    }
    return 0;
}

/* --- the kitchen's wrist lift ----------------------------------------------------------------- */

/* The lift follows its profile (PID force with gravity feed-forward); 1 once it is there. */
int sw_lift_update(sim_world *w)
{
    double pos = dJointGetSliderPosition(w->lift_j), rate = dJointGetSliderPositionRate(w->lift_j);
    double m = 0.4 + (w->held_cup >= 0 ? CUP_M : 0.0), f;
    sim_profile_step(&w->lift_prof, w->opt.dt);
    f = sim_pid_update(&w->lift_pid, w->lift_prof.p - pos, w->lift_prof.v - rate, -m * GRAVITY,
                       w->opt.dt);
    dJointAddSliderForce(w->lift_j, f);
    return w->lift_prof.arrived && fabs(w->lift_prof.target - pos) < 0.005 && fabs(rate) < 0.03;
}

void sw_lift_start(sim_world *w, double target)
{
    double pos = dJointGetSliderPosition(w->lift_j), rate = dJointGetSliderPositionRate(w->lift_j);
    sim_profile_init(&w->lift_prof, pos, rate, target, 0.0, KIT_LIFT_V, 1.0);
}
