/* What the actions share: the end of an action (its result), parameter errors and the
 * trajectory samples. */
#include "world_internal.h"

#include <stdarg.h>
#include <stdio.h>

void sw_finish(sim_world *w, sim_failure f, const char *why)
{
    w->res.success = f == SIM_FAIL_NONE;
    w->res.failure = f;
    w->res.duration = w->t - w->t0;
    w->res.max_speed = w->max_speed;
    w->res.max_joint_speed[0] = w->max_dq[0];
    w->res.max_joint_speed[1] = w->max_dq[1];
    sw_read_state(w, &w->res.final_state);
    w->have_result = 1;
    w->hold_init = 0;
    w->act = ACT_NONE;
    if (f == SIM_FAIL_BLOWUP)
        w->broken = 1;
    if (why)
        sw_set_err(w, "%s", why);
    else if (f == SIM_FAIL_NONE)
        w->err[0] = '\0';
}

sim_status sw_param_error(sim_world *w, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(w->err, sizeof w->err, fmt, ap);
    va_end(ap);
    return SIM_E_PARAM_RANGE;
}

void sw_record(sim_world *w, int force)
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
    sw_read_state(w, &s);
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
