/* sim_ode LCM node: the simulator as an executor of subgoal action requests (issue 6).
 *
 *   build/bin/sim_ode --world soccer --lcm-url URL [--realtime] [--seed S] [--rate HZ]
 *
 * Subscribes SUBGOAL_ACTION_REQUEST (action_request_t) and executes each request from the world's
 * current state (SIM_FROM_CURRENT: the start parameters are only checked for finiteness, the
 * controller binds the measured state into its chain). Answers on SUBGOAL_ACTION_STATUS:
 * ACCEPTED, RUNNING (at the start and then once per simulated second), then SUCCEEDED or FAILED
 * with the simulated duration and a reason. A request that cannot run (malformed bytes, wrong
 * world, parameter count, non-finite value, precondition, busy) gets FAILED / INVALID_REQUEST with
 * the simulator's text, and the node keeps serving. Publishes robot_state_t on SUBGOAL_STATE every
 * 1/rate s of simulated time while an action runs (request_id and step of the action; the last
 * state of an action is published right before its final status) and while idle (request_id 0,
 * step -1; idle time passes with sim_world_advance: the base brakes, the arm holds).
 *
 * The episode's world (where the ball, tables and cups are) is set on SUBGOAL_SIM_STATE, a
 * robot_state_t of this node's own (not part of the subgoal protocol; `subgoal lcm-run` sends it
 * before the chain request): base pose and speeds, joints (arm2: q1 q2; kitchen: q1 q2 lift grip)
 * and objects by name: "ball" (x, y), "table0"/"table1" (centre x, y, top height; sizes stay
 * those of the default world), "cup0".."cup3" (x, y, z; the message's cups replace the world's).
 * Its request_id (if > 0) reseeds the world with seed + request_id, so an episode is reproducible.
 *
 * Time: with --realtime, simulated time follows the wall clock (actions run at real speed, idle
 * time is the wall time between actions). Without it, actions run as fast as the CPU allows and
 * idle time advances one state period per period of wall-clock idleness, so a controller that
 * answers within one period (20 ms at 50 Hz) continues a chain without the robot braking. A fast
 * simulation would publish hundreds of states within milliseconds and overflow the receivers'
 * UDP socket buffers (losing the final status with them), so without --realtime the simulation
 * waits until --min-gap ms of wall time (default 0.2) have passed since the previous state
 * before it publishes the next one: every state is sent, at most 5000 per second.
 *
 * SIGINT / SIGTERM stop the node cleanly (the running action is aborted). */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>

#include <lcm/lcm.h>

#include "sim_ode/sim.h"
#include "subgoal/messages.h"

#define SIM_CHANNEL_SIM_STATE "SUBGOAL_SIM_STATE"
#define SGX_TEXT 256 /* room for a composed text; messages keep the first 63 characters */

static volatile sig_atomic_t g_stop = 0;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

typedef struct node {
    lcm_t *lc;
    sim_world *w;
    sim_world_kind kind;
    int realtime;
    int verbose;
    uint64_t seed;
    double period;       /* state period, s of simulated time */
    uint32_t period_steps;
    /* a request waiting to start (taken by the handler, started by the main loop) */
    int have_pending;
    subgoal_action_request_t pending;
    /* the running action */
    int busy;
    int64_t cur_id;
    int32_t cur_step;
    double t_start;      /* simulated time at its start */
    double wall_start;   /* wall clock at its start (realtime pacing) */
    uint32_t samples;    /* state samples published during it */
    double wall_idle;    /* wall clock of the last idle sample */
    double min_gap;      /* without --realtime: least wall time between published states, s */
    double wall_pub;     /* wall clock of the last state published during an action */
    uint8_t buf[SG_MSG_MAX_BYTES];
} node;

static double wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int64_t epoch_utime(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + (int64_t)(ts.tv_nsec / 1000);
}

/* --- publishing ------------------------------------------------------------------------------- */

static void publish_status(node *n, int64_t id, int32_t step, int8_t status, double duration,
                           int32_t reason, const char *text)
{
    subgoal_action_status_t m;
    size_t len = 0;
    sg_status st;
    sg_msg_init_action_status(&m);
    m.utime = epoch_utime();
    m.request_id = id;
    m.step = step;
    m.status = status;
    m.duration = duration >= 0.0 && isfinite(duration) ? duration : 0.0;
    m.reason = reason;
    sg_msg_set_text(m.reason_text, SG_MSG_TEXT_BYTES, text ? text : "");
    st = sg_msg_encode_action_status(&m, n->buf, sizeof n->buf, &len);
    if (st != SG_OK) {
        fprintf(stderr, "sim_ode: cannot encode a status: %s\n", sg_strerror(st));
        return;
    }
    lcm_publish(n->lc, SG_CHANNEL_ACTION_STATUS, n->buf, (unsigned)len);
}

static void publish_state(node *n, int64_t id, int32_t step)
{
    subgoal_robot_state_t m;
    sim_state s;
    size_t len = 0;
    uint32_t i, k = 0;
    sg_status st;
    if (sim_world_get_state(n->w, &s) != SIM_OK)
        return;
    sg_msg_init_robot_state(&m);
    m.utime = epoch_utime();
    m.request_id = id;
    m.step = step;
    m.x = s.x;
    m.y = s.y;
    m.phi = s.phi;
    m.v = s.v;
    m.omega = s.omega;
    if (n->kind != SIM_WORLD_SOCCER) {
        m.q[0] = s.q[0];
        m.q[1] = s.q[1];
        m.dq[0] = s.dq[0];
        m.dq[1] = s.dq[1];
        m.n_joints = 2;
    }
    if (n->kind == SIM_WORLD_KITCHEN) {
        m.q[2] = s.lift; /* prismatic: m */
        m.q[3] = s.grip;
        m.n_joints = 4;
        for (i = 0; i < s.n_tables && k < SG_MSG_MAX_OBJECTS; ++i, ++k) {
            char name[16];
            snprintf(name, sizeof name, "table%u", (unsigned)i);
            sg_msg_set_name(m.object_name[k], SG_MSG_NAME_BYTES, name);
            m.object_pos[k][0] = s.tables[i].x;
            m.object_pos[k][1] = s.tables[i].y;
            m.object_pos[k][2] = s.tables[i].h;
        }
        for (i = 0; i < s.n_cups && k < SG_MSG_MAX_OBJECTS; ++i, ++k) {
            char name[16];
            snprintf(name, sizeof name, "cup%u", (unsigned)i);
            sg_msg_set_name(m.object_name[k], SG_MSG_NAME_BYTES, name);
            m.object_pos[k][0] = s.cups[i].x;
            m.object_pos[k][1] = s.cups[i].y;
            m.object_pos[k][2] = s.cups[i].z;
        }
    }
    if (n->kind == SIM_WORLD_SOCCER && s.ball_present) {
        sg_msg_set_name(m.object_name[k], SG_MSG_NAME_BYTES, "ball");
        m.object_pos[k][0] = s.ball[0];
        m.object_pos[k][1] = s.ball[1];
        m.object_pos[k][2] = 0.11;
        ++k;
    }
    m.n_objects = (int32_t)k;
    st = sg_msg_encode_robot_state(&m, n->buf, sizeof n->buf, &len);
    if (st != SG_OK) {
        /* a blown-up state is non-finite: report once per occurrence, do not publish */
        if (n->verbose)
            fprintf(stderr, "sim_ode: state not published: %s\n", sg_strerror(st));
        return;
    }
    lcm_publish(n->lc, SG_CHANNEL_STATE, n->buf, (unsigned)len);
}

/* --- handlers ----------------------------------------------------------------------------------- */

static void on_action_request(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    node *n = (node *)user;
    subgoal_action_request_t m;
    sg_msg_error err;
    sg_status st;
    (void)channel;
    st = sg_msg_decode_action_request(rbuf->data, rbuf->data_size, &m, &err);
    if (st != SG_OK) {
        int64_t id = 0;
        int32_t step = 0;
        char text[SGX_TEXT]; /* composed, then cut to the 64-byte field */
        subgoal_action_request_t raw;
        if (sg_msg_peek_request_id(rbuf->data, rbuf->data_size, &id) != SG_OK)
            id = 0;
        /* the step, if the bytes decode at all and it is in range */
        if (rbuf->data_size == (uint32_t)subgoal_action_request_t_encoded_size(&raw) &&
            subgoal_action_request_t_decode(rbuf->data, 0, (int)rbuf->data_size, &raw) > 0 &&
            raw.step >= 0 && raw.step < (int32_t)SG_MSG_MAX_ACTIONS)
            step = raw.step;
        snprintf(text, sizeof text, "bad request: %s %s", sg_status_name(st), err.field);
        fprintf(stderr, "sim_ode: request %lld: %s\n", (long long)id, text);
        publish_status(n, id, step, SUBGOAL_ACTION_STATUS_T_STATUS_FAILED, 0.0,
                       SUBGOAL_ACTION_STATUS_T_REASON_INVALID_REQUEST, text);
        return;
    }
    if (n->busy || n->have_pending) {
        char text[SGX_TEXT]; /* composed, then cut to the 64-byte field */
        snprintf(text, sizeof text, "busy with request %lld step %d",
                 (long long)(n->busy ? n->cur_id : n->pending.request_id),
                 (int)(n->busy ? n->cur_step : n->pending.step));
        fprintf(stderr, "sim_ode: request %lld step %d refused: %s\n", (long long)m.request_id,
                (int)m.step, text);
        publish_status(n, m.request_id, m.step, SUBGOAL_ACTION_STATUS_T_STATUS_FAILED, 0.0,
                       SUBGOAL_ACTION_STATUS_T_REASON_INVALID_REQUEST, text);
        return;
    }
    n->pending = m;
    n->have_pending = 1;
}

static void abort_running(node *n, const char *why)
{
    sim_result r;
    if (!n->busy)
        return;
    sim_action_abort(n->w);
    memset(&r, 0, sizeof r);
    sim_action_result(n->w, &r);
    publish_status(n, n->cur_id, n->cur_step, SUBGOAL_ACTION_STATUS_T_STATUS_FAILED, r.duration,
                   SUBGOAL_ACTION_STATUS_T_REASON_ABORTED, why);
    n->busy = 0;
}

static void on_sim_state(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    node *n = (node *)user;
    subgoal_robot_state_t m;
    sg_msg_error err;
    sim_state s;
    sim_status ss;
    int32_t k;
    uint32_t cups = 0;
    sg_status st = sg_msg_decode_robot_state(rbuf->data, rbuf->data_size, &m, &err);
    (void)channel;
    if (st != SG_OK) {
        fprintf(stderr, "sim_ode: %s ignored: %s field %s\n", SIM_CHANNEL_SIM_STATE,
                sg_status_name(st), err.field);
        return;
    }
    abort_running(n, "world state set");
    n->have_pending = 0;
    sim_world_get_state(n->w, &s);
    s.x = m.x;
    s.y = m.y;
    s.phi = m.phi;
    s.v = m.v;
    s.omega = m.omega;
    if (n->kind != SIM_WORLD_SOCCER && m.n_joints >= 2) {
        s.q[0] = m.q[0];
        s.q[1] = m.q[1];
        s.dq[0] = m.dq[0];
        s.dq[1] = m.dq[1];
    }
    if (n->kind == SIM_WORLD_KITCHEN && m.n_joints >= 4) {
        s.lift = m.q[2];
        s.grip = m.q[3];
    }
    for (k = 0; k < m.n_objects; ++k) {
        char name[SG_MSG_NAME_BYTES];
        unsigned idx;
        const double *p = m.object_pos[k];
        if (sg_msg_get_name(m.object_name[k], SG_MSG_NAME_BYTES, name, sizeof name) != SG_OK)
            continue;
        if (n->kind == SIM_WORLD_SOCCER && strcmp(name, "ball") == 0) {
            s.ball_present = 1;
            s.ball[0] = p[0];
            s.ball[1] = p[1];
            s.ball_v[0] = s.ball_v[1] = 0.0;
        } else if (n->kind == SIM_WORLD_KITCHEN && sscanf(name, "table%u", &idx) == 1 &&
                   idx < s.n_tables) {
            s.tables[idx].x = p[0];
            s.tables[idx].y = p[1];
            s.tables[idx].h = p[2];
        } else if (n->kind == SIM_WORLD_KITCHEN && sscanf(name, "cup%u", &idx) == 1 &&
                   idx < SIM_MAX_CUPS) {
            s.cups[idx].x = p[0];
            s.cups[idx].y = p[1];
            s.cups[idx].z = p[2];
            if (idx + 1u > cups)
                cups = idx + 1u;
        } else {
            fprintf(stderr, "sim_ode: %s: object %s is not in the %s world (ignored)\n",
                    SIM_CHANNEL_SIM_STATE, name, sim_world_name(n->kind));
        }
    }
    if (n->kind == SIM_WORLD_KITCHEN && cups > 0) {
        s.n_cups = cups;
        s.held_cup = -1;
    }
    if (m.request_id > 0)
        sim_world_seed(n->w, n->seed + (uint64_t)m.request_id);
    ss = sim_world_set_state(n->w, &s);
    if (ss != SIM_OK)
        fprintf(stderr, "sim_ode: %s rejected: %s: %s\n", SIM_CHANNEL_SIM_STATE, sim_strerror(ss),
                sim_last_error(n->w));
    else if (n->verbose)
        fprintf(stderr, "sim_ode: world state set (request %lld)\n", (long long)m.request_id);
    publish_state(n, 0, -1);
}

/* --- actions ------------------------------------------------------------------------------------ */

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

static void start_pending(node *n)
{
    const subgoal_action_request_t *m = &n->pending;
    char name[SG_MSG_NAME_BYTES];
    sim_state s;
    sim_status ss;
    n->have_pending = 0;
    sg_msg_get_name(m->action_type, SG_MSG_NAME_BYTES, name, sizeof name); /* checked by decode */
    if (n->realtime) {
        /* the wall time since the last idle sample passed in the world too */
        double idle = wall_now() - n->wall_idle;
        uint32_t steps = (uint32_t)(idle / sim_world_dt(n->w));
        if (steps > 0 && steps < 1000000u)
            sim_world_advance(n->w, steps);
    }
    ss = sim_action_begin(n->w, name, m->params, (size_t)m->n_params, SIM_FROM_CURRENT, NULL);
    if (ss == SIM_E_NEEDS_RESET) {
        publish_status(n, m->request_id, m->step, SUBGOAL_ACTION_STATUS_T_STATUS_FAILED, 0.0,
                       SUBGOAL_ACTION_STATUS_T_REASON_SIMULATION,
                       "the world blew up earlier; reset to the default state");
        sim_world_reset(n->w, n->seed);
        return;
    }
    if (ss != SIM_OK) {
        char text[SGX_TEXT]; /* composed, then cut to the 64-byte field */
        snprintf(text, sizeof text, "%s: %s", sim_strerror(ss), sim_last_error(n->w));
        fprintf(stderr, "sim_ode: request %lld step %d (%s) refused: %s: %s\n",
                (long long)m->request_id, (int)m->step, name, sim_strerror(ss),
                sim_last_error(n->w));
        publish_status(n, m->request_id, m->step, SUBGOAL_ACTION_STATUS_T_STATUS_FAILED, 0.0,
                       SUBGOAL_ACTION_STATUS_T_REASON_INVALID_REQUEST, text);
        return;
    }
    sim_world_get_state(n->w, &s);
    n->busy = 1;
    n->cur_id = m->request_id;
    n->cur_step = m->step;
    n->t_start = s.t;
    n->wall_start = wall_now();
    n->samples = 0;
    if (n->verbose)
        fprintf(stderr, "sim_ode: request %lld step %d: %s started\n", (long long)m->request_id,
                (int)m->step, name);
    publish_status(n, n->cur_id, n->cur_step, SUBGOAL_ACTION_STATUS_T_STATUS_ACCEPTED, 0.0,
                   SUBGOAL_ACTION_STATUS_T_REASON_NONE, "");
    publish_status(n, n->cur_id, n->cur_step, SUBGOAL_ACTION_STATUS_T_STATUS_RUNNING, 0.0,
                   SUBGOAL_ACTION_STATUS_T_REASON_NONE, "");
}

static int poll_lcm(node *n, double timeout_s);

/* One state period of the running action. */
static void step_running(node *n)
{
    int running = 0;
    sim_status ss = sim_action_step(n->w, n->period_steps, &running);
    sim_state s;
    sim_world_get_state(n->w, &s);
    ++n->samples;
    if (ss != SIM_OK && ss != SIM_E_IDLE) {
        fprintf(stderr, "sim_ode: step failed: %s: %s\n", sim_strerror(ss), sim_last_error(n->w));
        running = 0;
    }
    if (running) {
        if (!n->realtime) /* bound the publish rate: wait out the rest of the gap */
            while (!g_stop && wall_now() < n->wall_pub + n->min_gap)
                if (poll_lcm(n, n->wall_pub + n->min_gap - wall_now()) < 0)
                    break;
        publish_state(n, n->cur_id, n->cur_step);
        n->wall_pub = wall_now();
        if (n->samples % (uint32_t)(1.0 / n->period + 0.5) == 0u)
            publish_status(n, n->cur_id, n->cur_step, SUBGOAL_ACTION_STATUS_T_STATUS_RUNNING,
                           s.t - n->t_start, SUBGOAL_ACTION_STATUS_T_REASON_NONE, "");
        return;
    }
    {
        sim_result r;
        memset(&r, 0, sizeof r);
        n->busy = 0;
        publish_state(n, n->cur_id, n->cur_step); /* the state the action ended in */
        if (sim_action_result(n->w, &r) != SIM_OK) {
            publish_status(n, n->cur_id, n->cur_step, SUBGOAL_ACTION_STATUS_T_STATUS_FAILED,
                           s.t - n->t_start, SUBGOAL_ACTION_STATUS_T_REASON_SIMULATION,
                           "no result from the simulator");
        } else if (r.success) {
            publish_status(n, n->cur_id, n->cur_step, SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED,
                           r.duration, SUBGOAL_ACTION_STATUS_T_REASON_NONE, "");
        } else {
            char text[SGX_TEXT]; /* composed, then cut to the 64-byte field */
            snprintf(text, sizeof text, "%s: %s", sim_failure_name(r.failure),
                     sim_last_error(n->w));
            publish_status(n, n->cur_id, n->cur_step, SUBGOAL_ACTION_STATUS_T_STATUS_FAILED,
                           r.duration, reason_of(r.failure), text);
        }
        if (n->verbose)
            fprintf(stderr, "sim_ode: request %lld step %d: %s after %.3f s\n",
                    (long long)n->cur_id, (int)n->cur_step,
                    r.success ? "succeeded" : sim_failure_name(r.failure), r.duration);
        n->wall_idle = wall_now();
        if (r.failure == SIM_FAIL_BLOWUP)
            sim_world_reset(n->w, n->seed);
    }
}

/* Handles LCM traffic for up to timeout_s seconds (0: only what is waiting). */
static int poll_lcm(node *n, double timeout_s)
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

static void usage(FILE *f)
{
    fprintf(f,
            "usage: sim_ode --world arm2|soccer|kitchen [--lcm-url URL] [--realtime] [--seed S]\n"
            "               [--rate HZ] [--min-gap MS] [--verbose]\n"
            "Executes subgoal action requests (SUBGOAL_ACTION_REQUEST) in the ODE simulator and\n"
            "publishes SUBGOAL_ACTION_STATUS and SUBGOAL_STATE (rate HZ in simulated time,\n"
            "default 50). SUBGOAL_SIM_STATE (robot_state_t) sets the world for an episode.\n"
            "--realtime paces simulated time to the wall clock; otherwise actions run as fast\n"
            "as possible, but at least MS ms of wall time apart between states (default 0.2).\n"
            "Stops on SIGINT/SIGTERM.\n");
}

int main(int argc, char **argv)
{
    node n;
    const char *url = NULL, *world = NULL;
    double rate = 50.0;
    sim_status ss;
    struct sigaction sa;
    int i, rc = 0;
    memset(&n, 0, sizeof n);
    n.seed = 1;
    n.min_gap = 2e-4;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (strcmp(a, "--world") == 0 && i + 1 < argc)
            world = argv[++i];
        else if (strcmp(a, "--lcm-url") == 0 && i + 1 < argc)
            url = argv[++i];
        else if (strcmp(a, "--seed") == 0 && i + 1 < argc)
            n.seed = strtoull(argv[++i], NULL, 10);
        else if (strcmp(a, "--rate") == 0 && i + 1 < argc)
            rate = strtod(argv[++i], NULL);
        else if (strcmp(a, "--min-gap") == 0 && i + 1 < argc)
            n.min_gap = 1e-3 * strtod(argv[++i], NULL);
        else if (strcmp(a, "--realtime") == 0)
            n.realtime = 1;
        else if (strcmp(a, "--verbose") == 0)
            n.verbose = 1;
        else if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return 0;
        } else {
            fprintf(stderr, "sim_ode: unknown or incomplete option %s\n", a);
            usage(stderr);
            return 2;
        }
    }
    if (!world || sim_world_kind_from_name(world, &n.kind) != SIM_OK) {
        fprintf(stderr, "sim_ode: --world must be arm2, soccer or kitchen%s%s\n",
                world ? ", not " : "", world ? world : "");
        return 2;
    }
    if (!(n.min_gap >= 0.0 && n.min_gap <= 1.0)) {
        fprintf(stderr, "sim_ode: --min-gap must be in [0, 1000] ms\n");
        return 2;
    }
    if (!(rate >= 1.0 && rate <= 1000.0)) {
        fprintf(stderr, "sim_ode: --rate must be in [1, 1000] Hz\n");
        return 2;
    }
    ss = sim_world_create(n.kind, NULL, n.seed, &n.w);
    if (ss != SIM_OK) {
        fprintf(stderr, "sim_ode: cannot create the %s world: %s\n", world, sim_strerror(ss));
        return 1;
    }
    n.period_steps = (uint32_t)(1.0 / (rate * sim_world_dt(n.w)) + 0.5);
    if (n.period_steps < 1u)
        n.period_steps = 1u;
    n.period = n.period_steps * sim_world_dt(n.w);
    n.lc = lcm_create(url);
    if (!n.lc) {
        fprintf(stderr, "sim_ode: cannot open LCM at %s\n", url ? url : "(default URL)");
        sim_world_destroy(n.w);
        return 1;
    }
    lcm_subscribe(n.lc, SG_CHANNEL_ACTION_REQUEST, on_action_request, &n);
    lcm_subscribe(n.lc, SIM_CHANNEL_SIM_STATE, on_sim_state, &n);
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    fprintf(stderr, "sim_ode: %s world, %s, states every %.3f s, on %s\n", world,
            n.realtime ? "real time" : "as fast as possible", n.period, url ? url : "default");
    n.wall_idle = wall_now();
    while (!g_stop) {
        if (n.have_pending && !n.busy)
            start_pending(&n);
        if (n.busy) {
            step_running(&n);
            if (n.realtime && n.busy) {
                double due = n.wall_start + n.samples * n.period;
                while (!g_stop && wall_now() < due)
                    if (poll_lcm(&n, due - wall_now()) < 0)
                        break;
            } else {
                while (poll_lcm(&n, 0.0) > 0) {
                }
            }
            continue;
        }
        {
            double due = n.wall_idle + n.period;
            if (wall_now() >= due) {
                sim_status as = sim_world_advance(n.w, n.period_steps);
                if (as == SIM_E_NEEDS_RESET) {
                    fprintf(stderr, "sim_ode: the world blew up while idle; reset\n");
                    sim_world_reset(n.w, n.seed);
                }
                publish_state(&n, 0, -1);
                n.wall_idle += n.period;
                if (wall_now() - n.wall_idle > 1.0) /* fell behind (stopped process): resync */
                    n.wall_idle = wall_now();
                continue;
            }
            if (poll_lcm(&n, due - wall_now()) < 0) {
                fprintf(stderr, "sim_ode: LCM receive failed\n");
                rc = 1;
                break;
            }
        }
    }
    abort_running(&n, "executor shut down");
    lcm_destroy(n.lc);
    sim_world_destroy(n.w);
    fprintf(stderr, "sim_ode: stopped\n");
    return rc;
}
