/* arm2's reach: both joints to way-points with way-point velocities, synchronised trapezoidal
 * profiles tracked by PID torque. An entry of the action table (action.c). */
#include "world_internal.h"

static sim_status check_reach(sim_world *w, const act_params *ap)
{
    static const sg_var q[2] = {SG_VAR_Q1, SG_VAR_Q2}, dq[2] = {SG_VAR_DQ1, SG_VAR_DQ2};
    static const sg_var vc[2] = {SG_VAR_VC1, SG_VAR_VC2}, acc[2] = {SG_VAR_ACC1, SG_VAR_ACC2};
    int j;
    for (j = 0; j < 2; ++j) {
        double lim = j ? ARM2_Q2_LIM : ARM2_Q1_LIM;
        if (fabs(ap->start[q[j]]) > lim - 0.02 || fabs(ap->goal[q[j]]) > lim - 0.02)
            return sw_param_error(w, "reach: joint %d positions must be within +-%.2f rad", j + 1, lim - 0.02);
        if (!(ap->set[vc[j]] > 0.0 && ap->set[vc[j]] <= 4.0))
            return sw_param_error(w, "reach: cruise speed vc%d must be in (0, 4] rad/s", j + 1);
        if (!(ap->set[acc[j]] > 0.0 && ap->set[acc[j]] <= 30.0))
            return sw_param_error(w, "reach: acceleration acc%d must be in (0, 30] rad/s^2", j + 1);
        if (fabs(ap->start[dq[j]]) > 4.0 || fabs(ap->goal[dq[j]]) > ap->set[vc[j]] + 1e-12)
            return sw_param_error(w, "reach: |dq%d| <= 4 and |dq%dg| <= vc%d required", j + 1, j + 1, j + 1);
    }
    return SIM_OK;
}

/* The joints at the start positions and velocities. */
static sim_status start_reach(sim_world *w, const act_params *ap, sim_state *s)
{
    (void)w;
    s->q[0] = S_(Q1); s->q[1] = S_(Q2); s->dq[0] = S_(DQ1); s->dq[1] = S_(DQ2);
    return SIM_OK;
}

static sim_status begin_reach(sim_world *w, const sim_state *st)
{
    const act_params *ap = &w->ap;
    double qg[2] = {G_(Q1), G_(Q2)}, dqg[2] = {G_(DQ1), G_(DQ2)};
    double vc[2] = {SET_(VC1), SET_(VC2)}, ac[2] = {SET_(ACC1), SET_(ACC2)};
    sw_arm_move_start(w, st->q, st->dq, qg, dqg, vc, ac);
    return SIM_OK;
}

static int reached(sim_world *w, const sw_sense *m)
{
    return sw_arm_at_target(w, m->q, m->dq, ARM2_TOL_Q, ARM2_TOL_DQ);
}

#define JOINT_VARS (SW_VB(SG_VAR_Q1) | SW_VB(SG_VAR_Q2) | SW_VB(SG_VAR_DQ1) | SW_VB(SG_VAR_DQ2))

const sw_action sw_act_reach = {
    "reach", ACT_REACH, SW_WORLD_BIT(SIM_WORLD_ARM2), JOINT_VARS, JOINT_VARS,
    SW_VB(SG_VAR_VC1) | SW_VB(SG_VAR_VC2) | SW_VB(SG_VAR_ACC1) | SW_VB(SG_VAR_ACC2), 10.0,
    check_reach, start_reach, begin_reach, reached, NULL, NULL, NULL};
