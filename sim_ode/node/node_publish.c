/* States (robot_state_t on SUBGOAL_STATE) and statuses (action_status_t on
 * SUBGOAL_ACTION_STATUS) of the node. */
#define _POSIX_C_SOURCE 200809L

#include "sim_node.h"

#include <math.h>

/* --- states ------------------------------------------------------------------------------------ */

/* The world's state as a robot_state_t of (id, step), with the next seq and utime. Returns 0 (and
 * consumes no seq) if it cannot be sent (a blown-up world is non-finite). */
static int measure(node *n, int64_t id, int32_t step, subgoal_robot_state_t *m)
{
    sim_state s;
    uint32_t i, k = 0;
    int64_t now = epoch_utime();
    if (sim_world_get_state(n->w, &s) != SIM_OK)
        return 0;
    sg_msg_init_robot_state(m);
    m->request_id = id;
    m->step = step;
    m->x = s.x;
    m->y = s.y;
    m->phi = s.phi;
    m->v = s.v;
    m->omega = s.omega;
    if (n->kind != SIM_WORLD_SOCCER) {
        m->q[0] = s.q[0];
        m->q[1] = s.q[1];
        m->dq[0] = s.dq[0];
        m->dq[1] = s.dq[1];
        m->n_joints = 2;
    }
    if (n->kind == SIM_WORLD_KITCHEN) {
        m->q[2] = s.lift; /* prismatic: m */
        m->q[3] = s.grip;
        m->n_joints = 4;
        for (i = 0; i < s.n_tables && k < SG_MSG_MAX_OBJECTS; ++i, ++k) {
            char name[16];
            snprintf(name, sizeof name, "table%u", (unsigned)i);
            sg_msg_set_name(m->object_name[k], SG_MSG_NAME_BYTES, name);
            m->object_pos[k][0] = s.tables[i].x;
            m->object_pos[k][1] = s.tables[i].y;
            m->object_pos[k][2] = s.tables[i].h;
        }
        for (i = 0; i < s.n_cups && k < SG_MSG_MAX_OBJECTS; ++i, ++k) {
            char name[16];
            snprintf(name, sizeof name, "cup%u", (unsigned)i);
            sg_msg_set_name(m->object_name[k], SG_MSG_NAME_BYTES, name);
            m->object_pos[k][0] = s.cups[i].x;
            m->object_pos[k][1] = s.cups[i].y;
            m->object_pos[k][2] = s.cups[i].z;
        }
    }
    if (n->kind == SIM_WORLD_SOCCER && s.ball_present) {
        sg_msg_set_name(m->object_name[k], SG_MSG_NAME_BYTES, "ball");
        m->object_pos[k][0] = s.ball[0];
        m->object_pos[k][1] = s.ball[1];
        m->object_pos[k][2] = 0.11;
        ++k;
    }
    m->n_objects = (int32_t)k;
    m->seq = n->seq + 1;
    m->utime = now > n->last_utime ? now : n->last_utime + 1;
    if (sg_msg_check_robot_state(m, NULL) != SG_OK)
        return 0;
    n->seq = m->seq;
    n->last_utime = m->utime;
    return 1;
}

/* Measures and publishes a state of (id, step); it becomes n->last. 0 if it could not be sent. */
int publish_state(node *n, int64_t id, int32_t step)
{
    subgoal_robot_state_t m;
    size_t len = 0;
    sg_status st;
    if (!measure(n, id, step, &m)) {
        if (n->verbose)
            fprintf(stderr, "sim_ode: state not published: it is not finite\n");
        return 0;
    }
    st = sg_msg_encode_robot_state(&m, n->buf, sizeof n->buf, &len);
    if (st != SG_OK) {
        fprintf(stderr, "sim_ode: cannot encode a state: %s\n", sg_strerror(st));
        return 0;
    }
    n->last = m;
    ++n->c.states;
    lcm_publish(n->lc, SG_CHANNEL_STATE, n->buf, (unsigned)len);
    return 1;
}

/* The state an action ended in: a new state of (id, step), published; if the world cannot be
 * measured (blown up), the last state published, under (id, step). */
void end_state(node *n, int64_t id, int32_t step, subgoal_robot_state_t *out)
{
    if (!publish_state(n, id, step)) {
        *out = n->last;
        out->request_id = id;
        out->step = step;
        return;
    }
    *out = n->last;
}

/* --- statuses ---------------------------------------------------------------------------------- */

void send_status(node *n, const subgoal_action_status_t *m)
{
    size_t len = 0;
    sg_status st = sg_msg_encode_action_status(m, n->buf, sizeof n->buf, &len);
    if (st != SG_OK) {
        fprintf(stderr, "sim_ode: cannot encode a status: %s\n", sg_strerror(st));
        return;
    }
    ++n->c.statuses;
    lcm_publish(n->lc, SG_CHANNEL_ACTION_STATUS, n->buf, (unsigned)len);
}

/* Builds and publishes a status; state NULL: the last state published. */
void publish_status(node *n, int64_t id, int32_t step, int32_t attempt, int8_t status,
                    double duration, int32_t reason, const char *text,
                    const subgoal_robot_state_t *state, subgoal_action_status_t *out)
{
    subgoal_action_status_t m;
    sg_msg_init_action_status(&m);
    m.utime = epoch_utime();
    m.request_id = id;
    m.step = step;
    m.attempt = attempt >= 0 ? attempt : 0;
    m.status = status;
    m.duration = duration >= 0.0 && isfinite(duration) ? duration : 0.0;
    m.reason = reason;
    sg_msg_set_text(m.reason_text, SG_MSG_TEXT_BYTES, text ? text : "");
    m.state = state ? *state : n->last;
    send_status(n, &m);
    if (out)
        *out = m;
}

