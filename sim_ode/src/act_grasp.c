/* The kitchen's grip and put, in the world frame: the base pose (x, y, phi) facing a table edge,
 * the target point (tx, ty: the cup for grip, the place point for put) and the arm's start
 * posture. The arm moves to the IK posture over the target, the lift lowers, the fingers close
 * (grip) or open (put), the lift rises. Entries of the action table (action.c). */
#include "world_internal.h"

static sim_status check_grasp(sim_world *w, const act_params *ap)
{
    if (fabs(S_(X)) > 50.0 || fabs(S_(Y)) > 50.0 || fabs(SET_(TX)) > 50.0 || fabs(SET_(TY)) > 50.0)
        return sw_param_error(w, "positions must be within +-50 m");
    if (fabs(S_(Q1)) > 2.7 || fabs(S_(Q2)) > 2.7)
        return sw_param_error(w, "arm start angles must be within +-2.7 rad");
    return SIM_OK;
}

/* --- the start state (SIM_FROM_PARAMS) ------------------------------------------------------- */

/* The base at (x, y, phi) facing a table edge at 0.40-0.80 m, at rest, the arm at its start
 * posture; the target on a table (its index in *tb). */
static sim_status start_at_table(sim_world *w, const act_params *ap, sim_state *s,
                                 const char *name, int *tb)
{
    int table;
    double d = sw_edge_distance(w, S_(X), S_(Y), S_(PHI), &table);
    if (d < 0.40 - 1e-9 || d > 0.80 + 1e-9) {
        if (d < 0.0)
            sw_set_err(w, "%s: the base must face a table edge at 0.40-0.80 m (it faces no table)", name);
        else
            sw_set_err(w, "%s: the base must face a table edge at 0.40-0.80 m (d = %g)", name, d);
        return SIM_E_PRECONDITION;
    }
    if (s->n_cups < 1) {
        sw_set_err(w, "%s from parameters needs a cup", name);
        return SIM_E_PRECONDITION;
    }
    *tb = sw_over_table(w, SET_(TX), SET_(TY), CUP_R);
    if (*tb < 0)
        return sw_param_error(w, "%s: the target (tx, ty) = (%.3f, %.3f) is not on a table", name,
                              SET_(TX), SET_(TY));
    s->x = S_(X);
    s->y = S_(Y);
    s->phi = sg_wrap_angle(S_(PHI));
    s->v = s->omega = 0.0;
    s->q[0] = S_(Q1); s->q[1] = S_(Q2); s->dq[0] = s->dq[1] = 0.0;
    s->lift = 0.0;
    return SIM_OK;
}

/* Cup 0 stands on the table at the target, the fingers open. */
static sim_status start_grip(sim_world *w, const act_params *ap, sim_state *s)
{
    int tb;
    sim_status st = start_at_table(w, ap, s, "grip", &tb);
    if (st != SIM_OK)
        return st;
    s->held_cup = -1;
    s->grip = KIT_GRIP_OPEN;
    s->cups[0].x = SET_(TX);
    s->cups[0].y = SET_(TY);
    s->cups[0].z = s->tables[tb].h + 0.5 * CUP_H;
    return SIM_OK;
}

/* Cup 0 in the gripper. */
static sim_status start_put(sim_world *w, const act_params *ap, sim_state *s)
{
    int tb;
    sim_status st = start_at_table(w, ap, s, "put", &tb);
    if (st != SIM_OK)
        return st;
    s->held_cup = 0;
    s->grip = 2.0 * CUP_R;
    return SIM_OK;
}

/* --- begin ------------------------------------------------------------------------------------ */

/* The base faces a table edge at 0.35-0.85 m (its 0.06 m goal tolerance around 0.40-0.80), the
 * gripper holds a cup for put and none for grip. */
static sim_status check_start(sim_world *w, const sim_state *st)
{
    int table;
    double d = sw_edge_distance(w, st->x, st->y, st->phi, &table);
    if (d < 0.35 || d > 0.85) {
        w->act = ACT_NONE;
        sw_set_err(w, "%s: the base is %s from a table edge (needs 0.40-0.80 m)", w->def->name,
                   d < 0.0 ? "not facing a table" : "too near or too far");
        return SIM_E_PRECONDITION;
    }
    if (w->act == ACT_PUT && st->held_cup < 0) {
        w->act = ACT_NONE;
        sw_set_err(w, "put: no cup in the gripper");
        return SIM_E_PRECONDITION;
    }
    if (w->act == ACT_GRIP && st->held_cup >= 0) {
        w->act = ACT_NONE;
        sw_set_err(w, "grip: the gripper already holds a cup");
        return SIM_E_PRECONDITION;
    }
    return SIM_OK;
}

/* The arm to the IK posture over the world point (tx, ty) (w->lift_target is set). */
static sim_status reach_for(sim_world *w, const sim_state *st, double tx, double ty)
{
    double c = cos(st->phi), sn = sin(st->phi), rx, ry, qg[2];
    double z[2] = {0, 0}, vc[2] = {KIT_ARM_VC, KIT_ARM_VC}, ac[2] = {KIT_ARM_ACC, KIT_ARM_ACC};
    rx = c * (tx - st->x) + sn * (ty - st->y);
    ry = -sn * (tx - st->x) + c * (ty - st->y);
    if (!sg_kitchen_arm_ik(rx, ry, &qg[0], &qg[1]) || w->lift_target < 0.0 ||
        w->lift_target > KIT_LIFT_MAX) {
        sw_finish(w, SIM_FAIL_UNREACHABLE, "the target is outside the arm's workspace");
        return SIM_OK;
    }
    qg[0] = sg_wrap_angle(qg[0]);
    w->q_target[0] = qg[0];
    w->q_target[1] = qg[1];
    sw_arm_move_start(w, st->q, st->dq, qg, z, vc, ac);
    return SIM_OK;
}

/* The cup within 0.10 m of the target point, as the robot locates it (vision: 1 cm, 3 mm in
 * height, 1 sigma). */
static sim_status begin_grip(sim_world *w, const sim_state *st)
{
    const act_params *ap = &w->ap;
    double best = 0.10, tx, ty;
    uint32_t i;
    sim_status s = check_start(w, st);
    if (s != SIM_OK)
        return s;
    for (i = 0; i < st->n_cups; ++i) {
        double ex = st->cups[i].x - SET_(TX), ey = st->cups[i].y - SET_(TY), e = sqrt(ex * ex + ey * ey);
        if (e < best && st->cups[i].z > 0.3) {
            best = e;
            w->target_cup = (int)i;
        }
    }
    if (w->target_cup < 0) {
        sw_finish(w, SIM_FAIL_UNREACHABLE, "grip: no cup within 0.10 m of the target point");
        return SIM_OK;
    }
    tx = st->cups[w->target_cup].x + sw_vision_noise(w, 0.01);
    ty = st->cups[w->target_cup].y + sw_vision_noise(w, 0.01);
    w->lift_target = (KIT_SHOULDER_Z - 0.05) - (st->cups[w->target_cup].z + sw_vision_noise(w, 0.003));
    return reach_for(w, st, tx, ty);
}

/* The place point must lie over a table. */
static sim_status begin_put(sim_world *w, const sim_state *st)
{
    const act_params *ap = &w->ap;
    int tb;
    sim_status s = check_start(w, st);
    if (s != SIM_OK)
        return s;
    tb = sw_over_table(w, SET_(TX), SET_(TY), CUP_R);
    if (tb < 0) {
        sw_finish(w, SIM_FAIL_UNREACHABLE, "put: the place point is not over a table");
        return SIM_OK;
    }
    w->lift_target = (KIT_SHOULDER_Z - 0.05) - (w->st.tables[tb].h + 0.5 * CUP_H + 0.003);
    return reach_for(w, st, SET_(TX), SET_(TY));
}

/* --- the sequence ----------------------------------------------------------------------------- */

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
    tb = sw_over_table(w, cp[0], cp[1], 0.0);
    return tb >= 0 && cp[2] - 0.5 * CUP_H - w->st.tables[tb].h < 0.004;
}

/* grip: close until the fingers meet the cup (it is attached; then lift), or each other. */
static int close_fingers(sim_world *w)
{
    const dReal *wp = dBodyGetPosition(w->wrist), *cp = dBodyGetPosition(w->cup[w->target_cup]);
    double ex = cp[0] - wp[0], ey = cp[1] - wp[1], ez = cp[2] - wp[2];
    int between = sqrt(ex * ex + ey * ey) < 0.5 * KIT_GRIP_OPEN - CUP_R && fabs(ez) < 0.03;
    w->grip -= KIT_GRIP_V * w->opt.dt;
    if (between && w->grip <= 2.0 * CUP_R) {
        w->grip = 2.0 * CUP_R;
        sw_cup_attach(w, w->target_cup);
        w->phase = 3;
        sw_lift_start(w, 0.0);
    } else if (w->grip <= 0.0) {
        w->grip = 0.0;
        sw_finish(w, SIM_FAIL_GRASP, "grip: the fingers closed without the cup");
        return -1;
    }
    return 0;
}

/* put: open (the cup is released on the way), then lift. */
static void open_fingers(sim_world *w)
{
    w->grip += KIT_GRIP_V * w->opt.dt;
    if (w->grip >= 2.0 * CUP_R + 0.005 && w->held_cup >= 0)
        sw_cup_detach(w);
    if (w->grip >= KIT_GRIP_OPEN) {
        w->grip = KIT_GRIP_OPEN;
        w->phase = 3;
        sw_lift_start(w, 0.0);
    }
}

/* Phases: 0 arm to the target (grip: fingers open), 1 lower, 2 close or open, 3 lift. */
static int step_grasp(sim_world *w, const sw_sense *m, int lifted)
{
    int grip = w->act == ACT_GRIP;
    switch (w->phase) {
    case 0:
        if (grip)
            w->grip = fmin(KIT_GRIP_OPEN, w->grip + KIT_GRIP_V * w->opt.dt);
        if (sw_arm_at_target(w, m->q, m->dq, KIT_TOL_Q, KIT_TOL_DQ) &&
            (!grip || w->grip >= KIT_GRIP_OPEN)) {
            w->phase = 1;
            sw_lift_start(w, w->lift_target);
        }
        return 0;
    case 1: /* put: until the cup stands on the table */
        if (lifted || (!grip && held_cup_stands(w)))
            w->phase = 2;
        return 0;
    case 2:
        if (grip)
            return close_fingers(w);
        open_fingers(w);
        return 0;
    case 3:
        return lifted ? 1 : 0;
    default:
        return 0;
    }
}

#define GRASP_START (SW_VB(SG_VAR_X) | SW_VB(SG_VAR_Y) | SW_VB(SG_VAR_PHI) | SW_VB(SG_VAR_Q1) | \
                     SW_VB(SG_VAR_Q2))
#define GRASP_SET (SW_VB(SG_VAR_TX) | SW_VB(SG_VAR_TY))

const sw_action sw_act_grip = {
    "grip", ACT_GRIP, SW_WORLD_BIT(SIM_WORLD_KITCHEN), GRASP_START, 0, GRASP_SET, 20.0,
    check_grasp, start_grip, begin_grip, NULL, NULL, step_grasp, NULL};

const sw_action sw_act_put = {
    "put", ACT_PUT, SW_WORLD_BIT(SIM_WORLD_KITCHEN), GRASP_START, 0, GRASP_SET, 20.0,
    check_grasp, start_put, begin_put, NULL, NULL, step_grasp, NULL};
