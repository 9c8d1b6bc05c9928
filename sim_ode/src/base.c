/* The bases: soccer (Pioneer-like, two driven wheels, rear caster, dribbler) and kitchen
 * (B21-like round base, casters front and back). Building them, their state, the wheel servos,
 * limits and goal tolerances, the glue to the pose controller (ctrl.c) and the dribbler. */
#include "world_internal.h"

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

void sw_axle_from_pose(sim_world_kind k, double x, double y, double phi, double *ax, double *ay)
{
    double off = sw_hold_offset(k);
    *ax = x - off * cos(phi);
    *ay = y - off * sin(phi);
}

static dGeomID chassis_geom(sim_world *w, dGeomID gm, int tag, double x, double y, double z)
{
    dGeomSetData(gm, sw_tag(tag));
    dGeomSetBody(gm, w->chassis);
    dGeomSetOffsetPosition(gm, x, y, z);
    return gm;
}

/* The chassis' geoms, positioned relative to the centre of mass. */
static void chassis_geoms(sim_world *w, const base_geo *g)
{
    int i;
    if (w->kind == SIM_WORLD_SOCCER) {
        chassis_geom(w, dCreateBox(w->space, 0.38, 0.30, 0.16), TAG_CHASSIS, -0.02 - g->com_x, 0,
                     0.18 - g->com_z);
        /* dribbler: a flat bar whose front face is BALL_R behind the holding point, and two
         * short side guides */
        chassis_geom(w, dCreateBox(w->space, 0.02, 0.30, 0.08), TAG_BAR,
                     SOC_HOLD_X - BALL_R - 0.01 - g->com_x, 0, BALL_R - g->com_z);
        for (i = 0; i < 2; ++i) {
            double side = i ? -1.0 : 1.0;
            /* guides 0.07 long, inner faces 0.12 m from the axis: the ball has 1.75 cm of
             * lateral play before it rests on a guide's tip, 4 cm behind its centre */
            chassis_geom(w, dCreateBox(w->space, 0.07, 0.02, 0.08), TAG_BAR,
                         SOC_HOLD_X - BALL_R + 0.035 - g->com_x, side * 0.13, BALL_R - g->com_z);
        }
    } else {
        chassis_geom(w, dCreateCylinder(w->space, KIT_BASE_R, KIT_BASE_H - 0.05), TAG_CHASSIS,
                     -g->com_x, 0, 0.05 + 0.5 * (KIT_BASE_H - 0.05) - g->com_z);
    }
    for (i = 0; i < g->n_casters; ++i)
        chassis_geom(w, dCreateSphere(w->space, g->caster_r), TAG_CASTER,
                     g->caster_x[i] - g->com_x, 0, g->caster_r - g->com_z);
}

/* Wheel i (0 = left, 1 = right): a sphere on a hinge along the robot's y axis, driven by a
 * velocity servo, rolling with the base at axle-centre pose (ax, ay, phi), speed v, turn rate om. */
static void build_wheel(sim_world *w, const base_geo *g, int i, double ax, double ay, double phi,
                        double v, double om, const dReal *R)
{
    double c = cos(phi), s = sin(phi), vx = v * c, vy = v * s;
    double side = i ? -1.0 : 1.0;
    double wx = ax - s * side * 0.5 * g->track, wy = ay + c * side * 0.5 * g->track;
    double wvx, wvy, spin;
    dMass m;
    dGeomID gm;
    w->wheel[i] = dBodyCreate(w->w);
    dBodySetPosition(w->wheel[i], wx, wy, g->wheel_r);
    dBodySetRotation(w->wheel[i], R);
    dMassSetSphereTotal(&m, w->kind == SIM_WORLD_SOCCER ? 0.5 : 2.0, g->wheel_r);
    dBodySetMass(w->wheel[i], &m);
    gm = dCreateSphere(w->space, g->wheel_r);
    dGeomSetData(gm, sw_tag(TAG_WHEEL));
    dGeomSetBody(gm, w->wheel[i]);
    sw_planar_point_vel(vx, vy, om, wx - ax, wy - ay, &wvx, &wvy);
    dBodySetLinearVel(w->wheel[i], wvx, wvy, 0);
    spin = (v - side * om * 0.5 * g->track) / g->wheel_r;
    dBodySetAngularVel(w->wheel[i], -s * spin, c * spin, om);
    w->wheel_j[i] = dJointCreateHinge(w->w, 0);
    dJointAttach(w->wheel_j[i], w->wheel[i], w->chassis);
    dJointSetHingeAnchor(w->wheel_j[i], wx, wy, g->wheel_r);
    dJointSetHingeAxis(w->wheel_j[i], -s, c, 0);
    dJointSetHingeParam(w->wheel_j[i], dParamFMax, g->tau);
    dJointSetHingeParam(w->wheel_j[i], dParamVel, spin);
}

/* Base at axle-centre pose (ax, ay, phi) with forward speed v and turn rate om. */
void sw_base_build(sim_world *w, double ax, double ay, double phi, double v, double om)
{
    base_geo g = geo_of(w->kind);
    dMass m;
    dMatrix3 R;
    double c = cos(phi), s = sin(phi);
    double vx = v * c, vy = v * s, px, py, ox, oy;
    int i;
    w->com_off[0] = g.com_x;
    w->com_off[1] = 0.0;
    w->com_off[2] = g.com_z;
    w->chassis = dBodyCreate(w->w);
    px = ax + c * g.com_x;
    py = ay + s * g.com_x;
    dBodySetPosition(w->chassis, px, py, g.com_z);
    sw_rot_z(R, phi);
    dBodySetRotation(w->chassis, R);
    if (w->kind == SIM_WORLD_SOCCER)
        dMassSetBoxTotal(&m, g.mass, 0.44, 0.38, 0.20);
    else
        dMassSetCylinderTotal(&m, g.mass, 3, KIT_BASE_R, KIT_BASE_H);
    dBodySetMass(w->chassis, &m);
    sw_planar_point_vel(vx, vy, om, c * g.com_x, s * g.com_x, &ox, &oy);
    dBodySetLinearVel(w->chassis, ox, oy, 0);
    dBodySetAngularVel(w->chassis, 0, 0, om);
    chassis_geoms(w, &g);
    for (i = 0; i < 2; ++i)
        build_wheel(w, &g, i, ax, ay, phi, v, om, R);
}

void sw_base_true(const sim_world *w, double *x, double *y, double *phi, double *v, double *om)
{
    const dReal *p = dBodyGetPosition(w->chassis), *lv = dBodyGetLinearVel(w->chassis);
    const dReal *av = dBodyGetAngularVel(w->chassis);
    double ph = sw_body_yaw(w->chassis), c = cos(ph), s = sin(ph);
    double ax = p[0] - c * w->com_off[0], ay = p[1] - s * w->com_off[0], vax, vay;
    double off = sw_hold_offset(w->kind);
    sw_planar_point_vel(lv[0], lv[1], av[2], ax - p[0], ay - p[1], &vax, &vay);
    *x = ax + off * c;
    *y = ay + off * s;
    *phi = ph;
    *v = vax * c + vay * s;
    *om = av[2];
}

/* The true state and the measured pose (with noise). */
void sw_base_sense(sim_world *w, sw_sense *m)
{
    sw_base_true(w, &m->x, &m->y, &m->phi, &m->v, &m->om);
    m->mx = m->x + sw_noise(w, 0.005);
    m->my = m->y + sw_noise(w, 0.005);
    m->mphi = m->phi + sw_noise(w, 0.005);
}

sim_base_limits sw_base_limits(const sim_world *w, int dribble)
{
    sim_base_limits L;
    if (w->kind == SIM_WORLD_SOCCER && dribble) {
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

double sw_pos_tol(const sim_world *w) { return w->kind == SIM_WORLD_SOCCER ? 0.08 : 0.06; }
double sw_head_tol(const sim_world *w) { return w->kind == SIM_WORLD_SOCCER ? 0.20 : 0.15; }
double sw_speed_tol(const sim_world *w) { return w->kind == SIM_WORLD_SOCCER ? 0.20 : 0.10; }

void sw_base_pose_begin(sim_world *w, const sim_base_limits *L, const sim_state *st)
{
    const act_params *ap = &w->ap;
    /* the controller steers the axle centre onto the goal of the axle centre (for soccer the
     * goal is given for the ball-holding point ahead of it) */
    double off = sw_hold_offset(w->kind), pg = sg_wrap_angle(G_(PHI));
    sim_pose_ctrl_init(&w->pose, L, G_(X) - off * cos(pg), G_(Y) - off * sin(pg), pg, G_(V),
                       st->v, st->omega, sw_pos_tol(w));
    w->pose.speed_tol = sw_speed_tol(w);
}

/* The pose controller from the measured pose of the controlled point. */
void sw_base_drive_pose(sim_world *w, const sw_sense *m, double *v, double *om)
{
    double off = sw_hold_offset(w->kind);
    sim_pose_ctrl_step(&w->pose, m->mx - off * cos(m->mphi), m->my - off * sin(m->mphi), m->mphi,
                       w->opt.dt, v, om);
}

/* Idle: brake to rest within the limits. */
void sw_base_brake(sim_world *w, const sw_sense *m, double *v, double *om)
{
    const sim_base_limits *L = &w->pose.lim;
    const double dt = w->opt.dt;
    (void)m;
    w->pose.v_ref -= sim_clamp(w->pose.v_ref, -L->dec * dt, L->dec * dt);
    w->pose.w_ref -= sim_clamp(w->pose.w_ref, -L->alpha_max * dt, L->alpha_max * dt);
    *v = w->pose.v_ref;
    *om = w->pose.w_ref;
}

/* The wheel servos' speeds for the commanded (v, om), with the action's radius bias and noise. */
void sw_base_wheels(sim_world *w, double v, double om)
{
    base_geo g = geo_of(w->kind);
    int j;
    for (j = 0; j < 2; ++j) {
        double side = j ? -1.0 : 1.0;
        double spin = (v - side * om * 0.5 * g.track) / g.wheel_r;
        spin *= 1.0 + w->wheel_bias[j] + sw_noise(w, 0.01);
        dJointSetHingeParam(w->wheel_j[j], dParamVel, spin);
        dJointSetHingeParam(w->wheel_j[j], dParamFMax, g.tau * w->opt.torque_scale);
    }
}

/* The dribbler's roller pulls a ball near the holding point in (soccer). */
void sw_dribbler_force(sim_world *w)
{
    const dReal *b = dBodyGetPosition(w->ball), *bv = dBodyGetLinearVel(w->ball);
    double x, y, phi, v, om, c, s, rx, ry, rvx, pvx, pvy, f;
    sw_base_true(w, &x, &y, &phi, &v, &om);
    c = cos(phi);
    s = sin(phi);
    rx = c * (b[0] - x) + s * (b[1] - y);
    ry = -s * (b[0] - x) + c * (b[1] - y);
    if (rx < -0.02 || rx > 0.05 || fabs(ry) > 0.06)
        return;
    /* velocity of the ball relative to the holding point, along the robot's axis */
    sw_planar_point_vel(v * c, v * s, om, SOC_HOLD_X * c, SOC_HOLD_X * s, &pvx, &pvy);
    rvx = c * (bv[0] - pvx) + s * (bv[1] - pvy);
    f = 80.0 * (rx + 0.005) + 6.0 * rvx;
    f = sim_clamp(f, 0.0, SOC_HOLD_FMAX * w->opt.torque_scale);
    dBodyAddForce(w->ball, -f * c, -f * s, 0);
    dBodyAddForceAtPos(w->chassis, f * c, f * s, 0, b[0], b[1], BALL_R);
}
