/* The node's side of the protocol (docs/lcm-loop.md): action requests classified by the
 * executor of subgoal/link.h, the running action stepped one state period at a time, its end,
 * SUBGOAL_SIM_STATE, and the LCM input. */
#define _POSIX_C_SOURCE 200809L

#include "sim_node.h"

#include <errno.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>

volatile sig_atomic_t g_stop = 0;

/* --- actions ----------------------------------------------------------------------------------- */

static int32_t reason_of(sim_failure f)
{
    switch (f) {
    case SIM_FAIL_NONE: return SUBGOAL_ACTION_STATUS_T_REASON_NONE;
    case SIM_FAIL_TIMEOUT: return SUBGOAL_ACTION_STATUS_T_REASON_TIMEOUT;
    case SIM_FAIL_BALL_LOST: return SUBGOAL_ACTION_STATUS_T_REASON_LOST_BALL;
    case SIM_FAIL_COLLISION: return SUBGOAL_ACTION_STATUS_T_REASON_COLLISION;
    case SIM_FAIL_BLOWUP: return SUBGOAL_ACTION_STATUS_T_REASON_SIMULATION;
    case SIM_FAIL_UNREACHABLE: return SUBGOAL_ACTION_STATUS_T_REASON_UNREACHABLE;
    default: return SUBGOAL_ACTION_STATUS_T_REASON_OTHER; /* grasp, joint_limit: named in text */
    }
}

static double sim_time(const node *n)
{
    sim_state s;
    return sim_world_get_state(n->w, &s) == SIM_OK ? s.t : 0.0;
}

/* A request that cannot start: FAILED under its id and step with the state it is in, recorded
 * as its final status. */
static void refuse(node *n, const subgoal_action_request_t *m, const char *name, int32_t reason,
                   const char *text)
{
    subgoal_robot_state_t s;
    subgoal_action_status_t f;
    end_state(n, m->request_id, m->step, &s);
    publish_status(n, m->request_id, m->step, m->attempt, SUBGOAL_ACTION_STATUS_T_STATUS_FAILED,
                   0.0, reason, text, &s, &f);
    sg_link_executor_finished(&n->ex, &f);
    ++n->c.refused;
    log_request(n, m, name, "refused", "", text, 0.0, &s);
}

static void start_request(node *n, const subgoal_action_request_t *m)
{
    char name[SG_MSG_NAME_BYTES];
    sim_status ss;
    sg_msg_get_name(m->action_type, SG_MSG_NAME_BYTES, name, sizeof name); /* checked by decode */
    sg_link_executor_started(&n->ex, m);
    if (n->realtime) {
        /* the wall time since the last idle sample passed in the world too */
        double idle = wall_now() - n->wall_idle;
        uint32_t steps = (uint32_t)(idle / sim_world_dt(n->w));
        if (steps > 0 && steps < 1000000u)
            sim_world_advance(n->w, steps);
    }
    ss = sim_action_begin(n->w, name, m->params, (size_t)m->n_params, SIM_FROM_CURRENT, NULL);
    if (ss == SIM_E_NEEDS_RESET) {
        const char *text = "the world blew up earlier; reset to the default state";
        say(n, LOG_REFUSED, "request %lld step %d (%s) refused: %s", (long long)m->request_id,
            (int)m->step, name, text);
        refuse(n, m, name, SUBGOAL_ACTION_STATUS_T_REASON_SIMULATION, text);
        sim_world_reset(n->w, n->seed);
        return;
    }
    if (ss != SIM_OK) {
        char text[SGX_TEXT]; /* composed, then cut to the 64-byte field */
        snprintf(text, sizeof text, "%s: %s", sim_strerror(ss), sim_last_error(n->w));
        say(n, LOG_REFUSED, "request %lld step %d (%s) refused: %s", (long long)m->request_id,
            (int)m->step, name, text);
        refuse(n, m, name, SUBGOAL_ACTION_STATUS_T_REASON_INVALID_REQUEST, text);
        return;
    }
    n->busy = 1;
    ++n->serial;
    ++n->c.started;
    n->cur = *m;
    memcpy(n->cur_name, name, sizeof n->cur_name);
    n->t_start = sim_time(n);
    n->wall_start = wall_now();
    n->wall_pub = n->wall_start;
    n->samples = 0;
    if (n->verbose)
        fprintf(stderr, "sim_ode: request %lld step %d attempt %d: %s started\n",
                (long long)m->request_id, (int)m->step, (int)m->attempt, name);
    publish_status(n, m->request_id, m->step, m->attempt, SUBGOAL_ACTION_STATUS_T_STATUS_ACCEPTED,
                   0.0, SUBGOAL_ACTION_STATUS_T_REASON_NONE, "", NULL, NULL);
    publish_status(n, m->request_id, m->step, m->attempt, SUBGOAL_ACTION_STATUS_T_STATUS_RUNNING,
                   0.0, SUBGOAL_ACTION_STATUS_T_REASON_NONE, "", NULL, NULL);
}

/* The running action has ended (or is aborted: why != NULL): its final status, recorded. */
void end_running(node *n, const char *why)
{
    sim_result r;
    subgoal_robot_state_t s;
    subgoal_action_status_t f;
    const subgoal_action_request_t *m = &n->cur;
    int32_t attempt = n->ex.attempt;
    int have;
    char text[SGX_TEXT]; /* composed, then cut to the 64-byte field */
    const char *failure;
    if (why)
        sim_action_abort(n->w);
    memset(&r, 0, sizeof r);
    have = sim_action_result(n->w, &r) == SIM_OK;
    n->busy = 0;
    end_state(n, m->request_id, m->step, &s);
    if (!have) {
        failure = "simulation";
        snprintf(text, sizeof text, "no result from the simulator");
        publish_status(n, m->request_id, m->step, attempt, SUBGOAL_ACTION_STATUS_T_STATUS_FAILED,
                       sim_time(n) - n->t_start, SUBGOAL_ACTION_STATUS_T_REASON_SIMULATION, text,
                       &s, &f);
    } else if (why) {
        failure = "aborted";
        snprintf(text, sizeof text, "%s", why);
        publish_status(n, m->request_id, m->step, attempt, SUBGOAL_ACTION_STATUS_T_STATUS_FAILED,
                       r.duration, SUBGOAL_ACTION_STATUS_T_REASON_ABORTED, text, &s, &f);
    } else if (r.success) {
        failure = "";
        text[0] = '\0';
        publish_status(n, m->request_id, m->step, attempt,
                       SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED, r.duration,
                       SUBGOAL_ACTION_STATUS_T_REASON_NONE, "", &s, &f);
    } else {
        failure = sim_failure_name(r.failure);
        snprintf(text, sizeof text, "%s: %s", failure, sim_last_error(n->w));
        publish_status(n, m->request_id, m->step, attempt, SUBGOAL_ACTION_STATUS_T_STATUS_FAILED,
                       r.duration, reason_of(r.failure), text, &s, &f);
    }
    sg_link_executor_finished(&n->ex, &f);
    if (f.status == SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED)
        ++n->c.succeeded;
    else
        ++n->c.failed;
    log_request(n, m, n->cur_name, f.status == SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED ?
                "succeeded" : "failed", failure, text, f.duration, &s);
    if (n->verbose)
        fprintf(stderr, "sim_ode: request %lld step %d: %s after %.3f s\n",
                (long long)m->request_id, (int)m->step, f.status ==
                SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED ? "succeeded" : failure, f.duration);
    n->wall_idle = wall_now();
    if (have && !why && r.failure == SIM_FAIL_BLOWUP)
        sim_world_reset(n->w, n->seed);
}


/* One state period of the running action. */
void step_running(node *n)
{
    int running = 0;
    uint64_t serial = n->serial;
    sim_status ss = sim_action_step(n->w, n->period_steps, &running);
    ++n->samples;
    if (ss != SIM_OK && ss != SIM_E_IDLE) {
        fprintf(stderr, "sim_ode: step failed: %s: %s\n", sim_strerror(ss), sim_last_error(n->w));
        running = 0;
    }
    if (!running) {
        end_running(n, NULL);
        return;
    }
    if (!n->realtime) /* bound the publish rate: wait out the rest of the gap */
        while (!g_stop && wall_now() < n->wall_pub + n->min_gap)
            if (poll_lcm(n, n->wall_pub + n->min_gap - wall_now()) < 0)
                break;
    if (!n->busy || n->serial != serial) /* aborted meanwhile (a SUBGOAL_SIM_STATE) */
        return;
    publish_state(n, n->cur.request_id, n->cur.step);
    n->wall_pub = wall_now();
    if (n->samples % (uint32_t)(1.0 / n->period + 0.5) == 0u)
        publish_status(n, n->cur.request_id, n->cur.step, n->ex.attempt,
                       SUBGOAL_ACTION_STATUS_T_STATUS_RUNNING, sim_time(n) - n->t_start,
                       SUBGOAL_ACTION_STATUS_T_REASON_NONE, "", NULL, NULL);
}

/* --- handlers ---------------------------------------------------------------------------------- */

static void on_malformed_request(node *n, const lcm_recv_buf_t *rbuf, sg_status st,
                                 const sg_msg_error *err)
{
    int64_t id = 0;
    int32_t step = 0, attempt = 0;
    char text[SGX_TEXT]; /* composed, then cut to the 64-byte field */
    subgoal_action_request_t raw;
    subgoal_robot_state_t s;
    ++n->c.malformed;
    if (sg_msg_peek_request_id(rbuf->data, rbuf->data_size, &id) != SG_OK)
        id = 0;
    /* the step and attempt, if the bytes decode at all and they are in range */
    if (rbuf->data_size == (uint32_t)subgoal_action_request_t_encoded_size(&raw) &&
        subgoal_action_request_t_decode(rbuf->data, 0, (int)rbuf->data_size, &raw) > 0) {
        if (raw.step >= 0 && raw.step < (int32_t)SG_MSG_MAX_ACTIONS)
            step = raw.step;
        if (raw.attempt >= 0)
            attempt = raw.attempt;
    }
    snprintf(text, sizeof text, "bad request: %s %s", sg_status_name(st), err->field);
    say(n, LOG_MALFORMED, "request %lld: %s", (long long)id, text);
    /* The answer carries the last state under no action (request 0, step -1): nothing ran, and
     * a controller never takes it as the end of a step (its state is not of the step), even if
     * the bytes name the running one. */
    s = n->last;
    s.request_id = 0;
    s.step = -1;
    if (sg_rate_limit_allow(&n->answer_rl, mono_us(), NULL))
        publish_status(n, id, step, attempt, SUBGOAL_ACTION_STATUS_T_STATUS_FAILED, 0.0,
                       SUBGOAL_ACTION_STATUS_T_REASON_INVALID_REQUEST, text, &s, NULL);
}

void on_action_request(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    node *n = (node *)user;
    subgoal_action_request_t m;
    sg_msg_error err;
    sg_status st;
    int64_t now = epoch_utime();
    (void)channel;
    st = sg_msg_decode_action_request(rbuf->data, rbuf->data_size, &m, &err);
    if (st != SG_OK) {
        on_malformed_request(n, rbuf, st, &err);
        return;
    }
    ++n->c.requests;
    switch (sg_link_executor_classify(&n->ex, &n->link, &m, now)) {
    case SG_LINK_REQ_NEW:
        start_request(n, &m);
        break;
    case SG_LINK_REQ_RUNNING:
        ++n->c.running_copies;
        publish_status(n, m.request_id, m.step, m.attempt, SUBGOAL_ACTION_STATUS_T_STATUS_RUNNING,
                       sim_time(n) - n->t_start, SUBGOAL_ACTION_STATUS_T_REASON_NONE, "", NULL,
                       NULL);
        break;
    case SG_LINK_REQ_DONE: {
        subgoal_action_status_t f = n->ex.final;
        ++n->c.done_copies;
        f.utime = now;
        f.attempt = m.attempt;
        send_status(n, &f);
        break;
    }
    case SG_LINK_REQ_BUSY: {
        char text[SGX_TEXT], name[SG_MSG_NAME_BYTES];
        ++n->c.busy;
        snprintf(text, sizeof text, "busy with request %lld step %d",
                 (long long)n->cur.request_id, (int)n->cur.step);
        sg_msg_get_name(m.action_type, SG_MSG_NAME_BYTES, name, sizeof name);
        say(n, LOG_BUSY, "request %lld step %d attempt %d refused: %s", (long long)m.request_id,
            (int)m.step, (int)m.attempt, text);
        /* not recorded: it may run once the executor is free. The state is the running
         * action's (the one measured last). */
        publish_status(n, m.request_id, m.step, m.attempt, SUBGOAL_ACTION_STATUS_T_STATUS_FAILED,
                       0.0, SUBGOAL_ACTION_STATUS_T_REASON_INVALID_REQUEST, text, NULL, NULL);
        log_request(n, &m, name, "refused", "", text, 0.0, &n->last);
        break;
    }
    case SG_LINK_REQ_OLD:
        ++n->c.old;
        say(n, LOG_OLD, "request %lld step %d attempt %d ignored: of an earlier step or chain",
            (long long)m.request_id, (int)m.step, (int)m.attempt);
        break;
    default:
        ++n->c.stale;
        say(n, LOG_STALE, "request %lld step %d attempt %d ignored: stale (utime %.3f s from "
            "the clock)", (long long)m.request_id, (int)m.step, (int)m.attempt,
            1e-6 * ((double)m.utime - (double)now));
        break;
    }
}

static int sim_id_applied(const node *n, int64_t id)
{
    uint32_t i;
    for (i = 0; i < n->n_sim_ids; ++i)
        if (n->sim_ids[i] == id)
            return 1;
    return 0;
}

/* The objects of a SUBGOAL_SIM_STATE by name (soccer "ball", kitchen "table<i>", "cup<i>"; the
 * message's cups replace the world's). */
static void place_objects(node *n, const subgoal_robot_state_t *m, sim_state *s)
{
    int32_t k;
    uint32_t cups = 0;
    for (k = 0; k < m->n_objects; ++k) {
        char name[SG_MSG_NAME_BYTES];
        unsigned idx;
        const double *p = m->object_pos[k];
        if (sg_msg_get_name(m->object_name[k], SG_MSG_NAME_BYTES, name, sizeof name) != SG_OK)
            continue;
        if (n->kind == SIM_WORLD_SOCCER && strcmp(name, "ball") == 0) {
            s->ball_present = 1;
            s->ball[0] = p[0];
            s->ball[1] = p[1];
            s->ball_v[0] = s->ball_v[1] = 0.0;
        } else if (n->kind == SIM_WORLD_KITCHEN && sscanf(name, "table%u", &idx) == 1 &&
                   idx < s->n_tables) {
            s->tables[idx].x = p[0];
            s->tables[idx].y = p[1];
            s->tables[idx].h = p[2];
        } else if (n->kind == SIM_WORLD_KITCHEN && sscanf(name, "cup%u", &idx) == 1 &&
                   idx < SIM_MAX_CUPS) {
            s->cups[idx].x = p[0];
            s->cups[idx].y = p[1];
            s->cups[idx].z = p[2];
            if (idx + 1u > cups)
                cups = idx + 1u;
        } else {
            say(n, LOG_OBJECT, "%s: object %s is not in the %s world (ignored)",
                SIM_CHANNEL_SIM_STATE, name, sim_world_name(n->kind));
        }
    }
    if (n->kind == SIM_WORLD_KITCHEN && cups > 0) {
        s->n_cups = cups;
        s->held_cup = -1;
    }
}

/* The world's state with the pose, speeds, joints and objects of the message. */
static void state_of_message(node *n, const subgoal_robot_state_t *m, sim_state *s)
{
    sim_world_get_state(n->w, s);
    s->x = m->x;
    s->y = m->y;
    s->phi = m->phi;
    s->v = m->v;
    s->omega = m->omega;
    if (n->kind != SIM_WORLD_SOCCER && m->n_joints >= 2) {
        s->q[0] = m->q[0];
        s->q[1] = m->q[1];
        s->dq[0] = m->dq[0];
        s->dq[1] = m->dq[1];
    }
    if (n->kind == SIM_WORLD_KITCHEN && m->n_joints >= 4) {
        s->lift = m->q[2];
        s->grip = m->q[3];
    }
    place_objects(n, m, s);
}

/* An applied SUBGOAL_SIM_STATE with a request id: the world is reseeded with seed + id (so an
 * episode replays identically) and the id is remembered (a copy is not applied again). */
static void remember_sim_id(node *n, int64_t id)
{
    sim_world_seed(n->w, n->seed + (uint64_t)id);
    n->sim_ids[n->next_sim_id] = id;
    n->next_sim_id = (n->next_sim_id + 1u) % SIM_STATE_RECENT;
    if (n->n_sim_ids < SIM_STATE_RECENT)
        ++n->n_sim_ids;
}

void on_sim_state(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    node *n = (node *)user;
    subgoal_robot_state_t m;
    sg_msg_error err;
    sim_state s;
    sim_status ss;
    int64_t now = epoch_utime();
    sg_status st = sg_msg_decode_robot_state(rbuf->data, rbuf->data_size, &m, &err);
    (void)channel;
    if (st != SG_OK) {
        ++n->c.sim_malformed;
        say(n, LOG_SIM_STATE, "%s ignored: %s field %s", SIM_CHANNEL_SIM_STATE,
            sg_status_name(st), err.field);
        return;
    }
    if (!sg_link_fresh(&n->link, m.utime, now)) {
        ++n->c.sim_stale;
        say(n, LOG_SIM_STATE, "%s %lld ignored: stale (utime %.3f s from the clock)",
            SIM_CHANNEL_SIM_STATE, (long long)m.request_id, 1e-6 * ((double)m.utime - (double)now));
        return;
    }
    if (m.request_id > 0 && sim_id_applied(n, m.request_id)) {
        ++n->c.sim_repeated;
        publish_state(n, m.request_id, -1); /* acknowledged again, not applied again */
        return;
    }
    if (n->busy)
        end_running(n, "world state set");
    state_of_message(n, &m, &s);
    ss = sim_world_set_state(n->w, &s);
    if (ss != SIM_OK) {
        ++n->c.sim_rejected;
        say(n, LOG_SIM_STATE, "%s %lld rejected: %s: %s", SIM_CHANNEL_SIM_STATE,
            (long long)m.request_id, sim_strerror(ss), sim_last_error(n->w));
        return;
    }
    if (m.request_id > 0)
        remember_sim_id(n, m.request_id);
    ++n->c.sim_applied;
    if (n->verbose)
        fprintf(stderr, "sim_ode: world state set (request %lld)\n", (long long)m.request_id);
    publish_state(n, m.request_id > 0 ? m.request_id : 0, -1); /* the acknowledgement */
}

/* --- LCM input --------------------------------------------------------------------------------- */

/* Handles LCM traffic for up to timeout_s seconds (0: only what is waiting). */
int poll_lcm(node *n, double timeout_s)
{
    int fd = lcm_get_fileno(n->lc);
    fd_set fds;
    struct timeval tv;
    int r;
    if (timeout_s < 0.0)
        timeout_s = 0.0;
    FD_ZERO(&fds);
    FD_SET(fd, &fds);
    tv.tv_sec = (time_t)timeout_s;
    tv.tv_usec = (suseconds_t)((timeout_s - (double)tv.tv_sec) * 1e6);
    r = select(fd + 1, &fds, NULL, NULL, &tv);
    if (r > 0 && FD_ISSET(fd, &fds))
        return lcm_handle(n->lc) == 0 ? 1 : -1;
    if (r < 0 && errno != EINTR)
        return -1;
    return 0;
}

