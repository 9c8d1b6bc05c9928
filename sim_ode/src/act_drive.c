/* The actions that drive a base to a pose: goto_pose (soccer and kitchen; in soccer with its
 * goal at the ball it is approachBall), dribble_ball (soccer) and goto_pose_arm (kitchen: the
 * arm moves to a posture while the base drives). Entries of the action table (action.c). */
#include "world_internal.h"

/* --- parameters ------------------------------------------------------------------------------- */

static sim_status check_positions(sim_world *w, const act_params *ap)
{
    double lim = w->kind == SIM_WORLD_SOCCER ? 20.0 : 50.0;
    if (fabs(S_(X)) > lim || fabs(S_(Y)) > lim || fabs(G_(X)) > lim || fabs(G_(Y)) > lim)
        return sw_param_error(w, "positions must be within +-%g m", lim);
    return SIM_OK;
}

static sim_status check_speeds(sim_world *w, const act_params *ap, double vmax)
{
    if (S_(V) < 0.0 || S_(V) > vmax || G_(V) < 0.0 || G_(V) > vmax)
        return sw_param_error(w, "speeds v, vg must be in [0, %g] m/s", vmax);
    return SIM_OK;
}

static sim_status check_goto(sim_world *w, const act_params *ap)
{
    sim_status s = check_positions(w, ap);
    return s != SIM_OK ? s : check_speeds(w, ap, w->kind == SIM_WORLD_SOCCER ? 2.0 : 0.9);
}

static sim_status check_dribble(sim_world *w, const act_params *ap)
{
    sim_status s = check_positions(w, ap);
    if (s != SIM_OK)
        return s;
    if (S_(V) < 0.0 || S_(V) > 0.3)
        return sw_param_error(w, "dribble_ball: start speed v must be in [0, 0.3] m/s");
    return check_speeds(w, ap, w->opt.dribble_v_max);
}

static sim_status check_goto_arm(sim_world *w, const act_params *ap)
{
    sim_status s = check_goto(w, ap);
    if (s != SIM_OK)
        return s;
    if (fabs(S_(Q1)) > 2.7 || fabs(S_(Q2)) > 2.7 || fabs(G_(Q1)) > 2.7 || fabs(G_(Q2)) > 2.7)
        return sw_param_error(w, "goto_pose_arm: arm angles must be within +-2.7 rad");
    return SIM_OK;
}

/* --- the start state (SIM_FROM_PARAMS) ------------------------------------------------------- */

/* The base at the start pose and speed, not turning (the kitchen's arm at rest, the lift up
 * unless it holds a cup). */
static sim_status start_pose(sim_world *w, const act_params *ap, sim_state *s)
{
    s->x = S_(X); s->y = S_(Y); s->phi = sg_wrap_angle(S_(PHI)); s->v = S_(V); s->omega = 0.0;
    if (w->kind == SIM_WORLD_KITCHEN) {
        s->dq[0] = s->dq[1] = 0.0;
        if (s->held_cup < 0) s->lift = 0.0;
    }
    return SIM_OK;
}

/* The ball in the dribbler, rolling with the robot. */
static sim_status start_dribble(sim_world *w, const act_params *ap, sim_state *s)
{
    double c, sn;
    start_pose(w, ap, s);
    c = cos(s->phi);
    sn = sin(s->phi);
    s->ball_present = 1;
    s->ball[0] = s->x + 0.002 * c;
    s->ball[1] = s->y + 0.002 * sn;
    s->ball_v[0] = s->v * c;
    s->ball_v[1] = s->v * sn;
    return SIM_OK;
}

static sim_status start_goto_arm(sim_world *w, const act_params *ap, sim_state *s)
{
    s->q[0] = S_(Q1);
    s->q[1] = S_(Q2);
    return start_pose(w, ap, s);
}

/* --- begin ------------------------------------------------------------------------------------ */

static sim_status begin_goto(sim_world *w, const sim_state *st)
{
    const act_params *ap = &w->ap;
    sim_base_limits L = sw_base_limits(w, 0);
    sw_base_pose_begin(w, &L, st);
    /* approachBall: a goto_pose to the ball's position ends with the ball in the dribbler */
    w->approach_ball = w->kind == SIM_WORLD_SOCCER && st->ball_present &&
                       hypot(G_(X) - st->ball[0], G_(Y) - st->ball[1]) < 0.10;
    /* approachBall: slow at the ball with room ahead to speed up: speed up, do not back up
     * for a new run-up (the ball is ahead, not behind) */
    w->pose.runup_room = w->approach_ball;
    return SIM_OK;
}

static sim_status begin_dribble(sim_world *w, const sim_state *st)
{
    sim_base_limits L;
    if (w->act_flags & SIM_FROM_CURRENT) {
        double ex = st->ball[0] - st->x, ey = st->ball[1] - st->y;
        /* the start speed may exceed 0.3 m/s by the goal-speed tolerance of the approach */
        if (!st->ball_present || sqrt(ex * ex + ey * ey) > 0.06 || st->v > 0.3 + sw_speed_tol(w)) {
            w->act = ACT_NONE;
            sw_set_err(w, "dribble_ball: the ball must be within 0.06 m of the dribbler (is %.3f m) and "
                       "the speed <= 0.3 m/s (+0.2 tolerance; is %.3f m/s)", sqrt(ex * ex + ey * ey), st->v);
            return SIM_E_PRECONDITION;
        }
    }
    L = sw_base_limits(w, 1);
    sw_base_pose_begin(w, &L, st);
    return SIM_OK;
}

static sim_status begin_goto_arm(sim_world *w, const sim_state *st)
{
    const act_params *ap = &w->ap;
    sim_base_limits L = sw_base_limits(w, 0);
    double qg[2] = {G_(Q1), G_(Q2)}, z[2] = {0, 0};
    double vc[2] = {KIT_ARM_VC, KIT_ARM_VC}, ac[2] = {KIT_ARM_ACC, KIT_ARM_ACC};
    sw_base_pose_begin(w, &L, st);
    sw_arm_move_start(w, st->q, st->dq, qg, z, vc, ac);
    return SIM_OK;
}

/* --- the goal condition and the ball ---------------------------------------------------------- */

/* approachBall: the goal is the ball as perceived, and the controller's goal follows it. Returns
 * the measured offset of the ball from the holding point. */
static void track_ball(sim_world *w, const sw_sense *m, double *ex, double *ey)
{
    const dReal *b = dBodyGetPosition(w->ball);
    double bx = b[0] + sw_noise(w, 0.005), by = b[1] + sw_noise(w, 0.005), hphi;
    *ex = bx - m->mx;
    *ey = by - m->my;
    /* the goal condition is on the ball-to-holding-point distance; the axle's goal is the ball
     * seen from the goal heading, but at the ball from the measured heading: otherwise a
     * heading error inside the tolerance shifts the axle's goal sideways by SOC_HOLD_X
     * sin(error) (5 cm at 0.18 rad), the pose controller steers beside the ball, stops and
     * backs up for a new run-up (+3-4 s) */
    hphi = hypot(*ex, *ey) < SOC_NEAR_BALL ? m->mphi : w->pose.phig;
    w->pose.xg = bx - SOC_HOLD_X * cos(hphi);
    w->pose.yg = by - SOC_HOLD_X * sin(hphi);
}

/* The goal pose and speed within tolerance (measured pose, true speed). */
static int pose_reached(sim_world *w, const sw_sense *m)
{
    const act_params *ap = &w->ap;
    double ex = G_(X) - m->mx, ey = G_(Y) - m->my;
    if (w->approach_ball)
        track_ball(w, m, &ex, &ey);
    return sqrt(ex * ex + ey * ey) < (w->approach_ball ? 0.04 : sw_pos_tol(w)) &&
           fabs(sg_wrap_angle(m->mphi - G_(PHI))) < sw_head_tol(w) &&
           fabs(m->v - G_(V)) < sw_speed_tol(w);
}

static int pose_arm_reached(sim_world *w, const sw_sense *m)
{
    return pose_reached(w, m) && sw_arm_at_target(w, m->q, m->dq, KIT_TOL_Q, KIT_TOL_DQ);
}

static int ball_lost(sim_world *w, const sw_sense *m)
{
    const dReal *b = dBodyGetPosition(w->ball);
    double ex = b[0] - m->x, ey = b[1] - m->y;
    if (sqrt(ex * ex + ey * ey) > 0.10) {
        sw_finish(w, SIM_FAIL_BALL_LOST, "the ball left the dribbler");
        return 1;
    }
    return 0;
}

/* --- the table entries ------------------------------------------------------------------------ */

#define POSE_VARS (SW_VB(SG_VAR_X) | SW_VB(SG_VAR_Y) | SW_VB(SG_VAR_PHI) | SW_VB(SG_VAR_V))
#define ARM_VARS (SW_VB(SG_VAR_Q1) | SW_VB(SG_VAR_Q2))

const sw_action sw_act_goto_pose = {
    "goto_pose", ACT_GOTO_POSE, SW_WORLD_BIT(SIM_WORLD_SOCCER) | SW_WORLD_BIT(SIM_WORLD_KITCHEN),
    POSE_VARS, POSE_VARS, 0, 0.0,
    check_goto, start_pose, begin_goto, pose_reached, sw_base_drive_pose, NULL, NULL};

const sw_action sw_act_dribble_ball = {
    "dribble_ball", ACT_DRIBBLE, SW_WORLD_BIT(SIM_WORLD_SOCCER), POSE_VARS, POSE_VARS, 0, 40.0,
    check_dribble, start_dribble, begin_dribble, pose_reached, sw_base_drive_pose, NULL,
    ball_lost};

const sw_action sw_act_goto_pose_arm = {
    "goto_pose_arm", ACT_GOTO_POSE_ARM, SW_WORLD_BIT(SIM_WORLD_KITCHEN), POSE_VARS | ARM_VARS,
    POSE_VARS | ARM_VARS, 0, 0.0,
    check_goto_arm, start_goto_arm, begin_goto_arm, pose_arm_reached, sw_base_drive_pose, NULL,
    NULL};
