/* The actions' engine (API in sim_ode/sim.h): the table of action types, decoding the
 * parameters by the catalogue's roles (act_params, decode_params: the one decoding), starting an
 * action, the physics step of the running one, idle time between actions, results. What each
 * action does is in its entry of the table (act_drive.c, act_reach.c, act_grasp.c). */
#include "world_internal.h"

/* The simulator's actions, one entry per catalogue type it executes. */
static const sw_action *const k_actions[] = {&sw_act_goto_pose, &sw_act_dribble_ball,
                                             &sw_act_reach, &sw_act_goto_pose_arm, &sw_act_grip,
                                             &sw_act_put};

/* Idle time between actions (sim_world_advance): the base brakes, the arm holds. */
static const sw_action k_hold = {NULL, ACT_HOLD, 0, 0, 0, 0, 0.0,
                                 NULL, NULL, NULL, NULL, sw_base_brake, NULL, NULL};

static const sg_action_type *catalogue_type(const char *name)
{
    size_t i, n = 0;
    const sg_action_type *const *t = sg_builtin_types(&n);
    for (i = 0; i < n; ++i)
        if (strcmp(t[i]->name, name) == 0)
            return t[i];
    return NULL;
}

/* The action of that name in world k: its entry and catalogue type. Returns the act code, -1 if
 * the action exists only in other worlds, -2 if the simulator does not know it (or the
 * catalogue has no such type). */
static int action_of(sim_world_kind k, const char *name, const sw_action **def,
                     const sg_action_type **type)
{
    size_t i;
    *def = NULL;
    *type = NULL;
    for (i = 0; i < sizeof k_actions / sizeof k_actions[0]; ++i) {
        if (strcmp(k_actions[i]->name, name) != 0)
            continue;
        *type = catalogue_type(name);
        if (!*type)
            return -2;
        *def = k_actions[i];
        return (k_actions[i]->worlds & SW_WORLD_BIT(k)) ? k_actions[i]->act : -1;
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
static unsigned missing_var(const sw_action *d, const act_params *ap, sg_param_role *role)
{
    unsigned v;
    for (v = 1u; v < (unsigned)SG_VAR_END_; ++v) {
        if (v < (unsigned)SG_STATE_VAR_END && (d->need_start & SW_VB(v)) && !ap->has_start[v]) {
            *role = SG_ROLE_START;
            return v;
        }
        if (v < (unsigned)SG_STATE_VAR_END && (d->need_goal & SW_VB(v)) && !ap->has_goal[v]) {
            *role = SG_ROLE_GOAL;
            return v;
        }
        if ((d->need_set & SW_VB(v)) && !ap->has_set[v]) {
            *role = SG_ROLE_SETTING;
            return v;
        }
    }
    return 0u;
}

sim_status sim_action_param_count(sim_world_kind kind, const char *action, size_t *n)
{
    int a;
    const sw_action *def;
    const sg_action_type *type;
    if (!action || !n)
        return SIM_E_NULL;
    *n = 0;
    a = action_of(kind, action, &def, &type);
    if (a > 0)
        *n = type->n_params;
    return a > 0 ? SIM_OK : (a == -1 ? SIM_E_WRONG_WORLD : SIM_E_UNKNOWN_ACTION);
}

/* --- starting an action ----------------------------------------------------------------------- */

static int all_finite(const double *p, size_t n)
{
    size_t i;
    for (i = 0; i < n; ++i)
        if (!isfinite(p[i]))
            return 0;
    return 1;
}

/* The checks of a call before its parameters are read: the world can start an action, the
 * action exists here with the catalogue's parameter count, the buffer is consistent, the values
 * are finite. */
static sim_status check_call(sim_world *w, const char *action, const double *params,
                             size_t n_params, unsigned flags, const sim_traj *traj,
                             const sw_action **def, const sg_action_type **type)
{
    int act;
    if (w->act != ACT_NONE)
        return SIM_E_BUSY;
    if (w->broken) {
        sw_set_err(w, "the world blew up in its last action: reset it or set a state");
        return SIM_E_NEEDS_RESET;
    }
    if (flags & ~SIM_FROM_CURRENT)
        return SIM_E_ARGUMENT;
    act = action_of(w->kind, action, def, type);
    if (act == -2) {
        sw_set_err(w, "unknown action '%s'", action);
        return SIM_E_UNKNOWN_ACTION;
    }
    if (act == -1) {
        sw_set_err(w, "action '%s' does not exist in the %s world", action, sim_world_name(w->kind));
        return SIM_E_WRONG_WORLD;
    }
    if (n_params != (*type)->n_params) {
        sw_set_err(w, "%s takes %u parameters, got %u", action, (unsigned)(*type)->n_params,
                   (unsigned)n_params);
        return SIM_E_PARAM_COUNT;
    }
    if (traj && (traj->count > traj->capacity || (traj->capacity && !traj->samples) ||
                 !isfinite(traj->period)))
        return SIM_E_TRAJ;
    if (!all_finite(params, n_params))
        return sw_param_error(w, "%s: a parameter is NaN or infinite", action);
    return SIM_OK;
}

/* SIM_FROM_PARAMS: the world is rebuilt in the start state the parameters describe. */
static sim_status apply_start(sim_world *w, const sw_action *def, const act_params *ap)
{
    sim_state s;
    sim_status st;
    sw_read_state(w, &s);
    s.t = w->t;
    st = def->start(w, ap, &s);
    if (st != SIM_OK)
        return st;
    st = sw_validate_state(w, &s);
    if (st != SIM_OK)
        return st;
    sw_build(w, &s);
    return SIM_OK;
}

static double time_limit(const sim_world *w, const sw_action *def)
{
    if (w->opt.time_limit > 0.0)
        return w->opt.time_limit;
    if (def->time_limit > 0.0)
        return def->time_limit;
    return w->kind == SIM_WORLD_SOCCER ? 30.0 : 60.0;
}

/* The running action's bookkeeping, its wheel radius bias and the idle controllers; *st is the
 * state it starts in. */
static void set_up(sim_world *w, const sw_action *def, const act_params *dec, unsigned flags,
                   sim_traj *traj, sim_state *st)
{
    w->ap = *dec;
    w->act_flags = flags;
    w->phase = 0;
    w->t0 = w->t;
    w->phase_t = 0.0;
    w->t_limit = time_limit(w, def);
    w->traj = traj;
    w->next_sample = w->t;
    w->max_speed = 0.0;
    w->max_dq[0] = w->max_dq[1] = 0.0;
    w->have_result = 0;
    w->arm_active = 0;
    w->target_cup = -1;
    w->approach_ball = 0;
    w->wheel_bias[0] = sw_noise(w, 0.005);
    w->wheel_bias[1] = sw_noise(w, 0.005);
    memset(&w->res, 0, sizeof w->res);
    sw_arm_pid_init(w);
    sw_read_state(w, st);
    sw_arm_hold(w, st);
    w->def = def;
    w->act = def->act;
}

sim_status sim_action_begin(sim_world *w, const char *action, const double *params,
                            size_t n_params, unsigned flags, sim_traj *traj)
{
    static const char *const role_names[] = {"setting", "start", "goal"};
    const sw_action *def = NULL;
    const sg_action_type *type = NULL;
    sg_param_role role = SG_ROLE_SETTING;
    act_params dec;
    sim_state st;
    sim_status s;
    unsigned miss;
    if (!w || !action || (!params && n_params))
        return SIM_E_NULL;
    s = check_call(w, action, params, n_params, flags, traj, &def, &type);
    if (s != SIM_OK)
        return s;
    decode_params(type, params, &dec);
    miss = missing_var(def, &dec, &role);
    if (miss) {
        sw_set_err(w, "%s: the catalogue's type has no %s parameter for %s", action,
                   role_names[role], sg_var_name((sg_var)miss));
        return SIM_E_UNKNOWN_ACTION;
    }
    s = def->check(w, &dec);
    if (s != SIM_OK)
        return s;
    if (!(flags & SIM_FROM_CURRENT)) {
        s = apply_start(w, def, &dec);
        if (s != SIM_OK)
            return s;
    }
    set_up(w, def, &dec, flags, traj, &st);
    return def->begin(w, &st);
}

/* --- the physics step of the running action --------------------------------------------------- */

static void sense(sim_world *w, sw_sense *m)
{
    memset(m, 0, sizeof *m);
    if (w->link[0])
        sw_arm_sense(w, m->q, m->dq);
    if (w->chassis)
        sw_base_sense(w, m);
}

/* The controllers of the robot and the action's own sequence: 1 if the action is done after
 * this step's physics, 0 if it goes on, -1 if it ended. */
static int control(sim_world *w, const sw_action *a, const sw_sense *m)
{
    if (w->chassis) {
        double vc = 0.0, wc = 0.0;
        if (a->drive)
            a->drive(w, m, &vc, &wc);
        sw_base_wheels(w, vc, wc);
    }
    if (w->link[0])
        sw_arm_actuate(w, m->q, m->dq);
    if (w->kind == SIM_WORLD_SOCCER && w->st.ball_present) {
        sw_ball_roll(w);
        sw_dribbler_force(w);
    }
    if (w->kind == SIM_WORLD_KITCHEN) {
        int lifted = sw_lift_update(w);
        w->phase_t += w->opt.dt;
        if (a->step)
            return a->step(w, m, lifted);
    }
    return 0;
}

/* After the physics: the failures, the top speeds, the trajectory, the end of the action.
 * Returns 1 while it keeps running. */
static int outcome(sim_world *w, const sw_action *a, sw_sense *m, int done)
{
    if (!sw_physics_ok(w)) {
        sw_finish(w, SIM_FAIL_BLOWUP, "the physics state became non-finite or absurd");
        return 0;
    }
    if (w->chassis) {
        sw_base_true(w, &m->x, &m->y, &m->phi, &m->v, &m->om);
        if (fabs(m->v) > w->max_speed)
            w->max_speed = fabs(m->v);
    }
    if (w->link[0] && sw_arm_at_limit(w)) {
        sw_record(w, 1);
        sw_finish(w, SIM_FAIL_JOINT_LIMIT, "an arm joint reached its mechanical limit");
        return 0;
    }
    sw_record(w, 0);
    if (w->collided) {
        sw_finish(w, SIM_FAIL_COLLISION, "the base collided with a table");
        return 0;
    }
    if (a->lost && a->lost(w, m))
        return 0;
    if (done) {
        sw_finish(w, SIM_FAIL_NONE, NULL);
        return 0;
    }
    return 1;
}

/* One physics step of the running action (or of idle time). Returns 1 while it keeps running. */
static int step_once(sim_world *w)
{
    const sw_action *a = w->def;
    sw_sense m;
    int done;
    sense(w, &m); /* goal condition (on measurements), checked before acting */
    if (a->done && a->done(w, &m)) {
        sw_finish(w, SIM_FAIL_NONE, NULL);
        return 0;
    }
    if (w->t - w->t0 >= w->t_limit - 1e-9) {
        sw_finish(w, SIM_FAIL_TIMEOUT, "the goal was not reached within the time limit");
        return 0;
    }
    done = control(w, a, &m);
    if (done < 0)
        return 0;
    sw_physics_step(w);
    if (w->act == ACT_HOLD) {
        w->collided = 0; /* idle: only a blow-up matters */
        if (!sw_physics_ok(w)) {
            w->broken = 1;
            sw_set_err(w, "the physics state became non-finite or absurd while idle");
            return 0;
        }
        return 1;
    }
    return outcome(w, a, &m, done);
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
        sw_record(w, 1);
    for (i = 0; i < max_steps; ++i) {
        w->res.steps++;
        if (!step_once(w))
            break;
    }
    *running = w->act != ACT_NONE;
    return SIM_OK;
}

/* The idle controllers, once after each action: the arm holds its posture, the base brakes. */
static void hold_init(sim_world *w)
{
    sim_state st;
    sw_read_state(w, &st);
    sw_arm_pid_init(w);
    w->arm_active = 0;
    sw_arm_hold(w, &st);
    w->pose.lim = sw_base_limits(w, 0);
    w->pose.v_ref = st.v;
    w->pose.w_ref = st.omega;
    w->wheel_bias[0] = w->wheel_bias[1] = 0.0;
    w->hold_init = 1;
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
    if (!w->hold_init)
        hold_init(w);
    w->act = ACT_HOLD;
    w->def = &k_hold;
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
    sw_finish(w, SIM_FAIL_TIMEOUT, "aborted");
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
