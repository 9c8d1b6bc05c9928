/* sim_ode LCM node: the simulator as the executor of subgoal action requests (docs/lcm-loop.md,
 * "The protocol").
 *
 *   build/bin/sim_ode --world soccer --lcm-url URL [--realtime] [--seed S] [--rate HZ]
 *                     [--min-gap MS] [--max-age S] [--log FILE] [--verbose]
 *
 * Requests. Subscribes SUBGOAL_ACTION_REQUEST (action_request_t) and runs each request from the
 * world's current state (SIM_FROM_CURRENT: the controller binds the measured state into its
 * chain). Every decoded request is classified by the executor side of subgoal/link.h:
 *   new      it runs: ACCEPTED, RUNNING (at the start, then once per simulated second), then
 *            SUCCEEDED or FAILED with the simulated duration and a reason;
 *   running  a copy of the running request: answered RUNNING (the copy's attempt echoed);
 *   done     a copy of the last request that ended: its final status again (new utime, the
 *            copy's attempt, the same state);
 *   busy     a different request while one runs: FAILED / INVALID_REQUEST "busy with ...";
 *   old      of an earlier step or chain; stale: utime outside --max-age: ignored (counted).
 * A request that cannot start (an action of another world, wrong parameter count, a value out of
 * range, a precondition) gets FAILED / INVALID_REQUEST with the simulator's text, and that status
 * is its final one (a copy gets the same answer; it is never tried again). Bytes that do not
 * decode are answered FAILED / INVALID_REQUEST "bad request: ..." under the id read from them,
 * at most 20 answers per second, with the state under no action (request 0, step -1), so that no
 * controller takes one for the end of its step. No step ever runs twice.
 *
 * Statuses echo request_id, step and the attempt they answer (unsolicited ones the latest heard)
 * and carry the measured state: the last state published (ACCEPTED: the state the action starts
 * from, measured last; a refusal while busy: the running action's); SUCCEEDED and FAILED the
 * state the action ended in, which is also the last SUBGOAL_STATE published for the step (same
 * seq; for a request that could not start, a state of it published then).
 *
 * States. robot_state_t on SUBGOAL_STATE every 1/rate s of simulated time while an action runs
 * (request_id and step of the action; the last one right before its final status) and every 1/rate s of wall time while idle (request_id 0, step -1). Each state has the
 * next seq (1, 2, ... per node process) and a utime above the previous one. Joints: arm2 q1 q2;
 * kitchen q1 q2 lift grip (m). Objects: soccer "ball"; kitchen "table0", "table1" (centre, top
 * height), "cup0".. (centre).
 *
 * Time. Without --realtime the world is paused between actions (no simulated time passes while
 * idle), so network delays and retransmissions cannot change any result: a run is deterministic
 * whatever the network does. Actions run as fast as the CPU allows, but a fast action would
 * publish hundreds of states within milliseconds and overflow the receivers' UDP buffers, so the
 * simulation waits until --min-gap ms of wall time (default 0.2) have passed since the previous
 * state: every state is sent, at most 5000 per second. With --realtime simulated time follows
 * the wall clock, and the wall time between actions passes in the world too (sim_world_advance:
 * the base brakes, the arm holds).
 *
 * The episode's world: SUBGOAL_SIM_STATE (a robot_state_t of this node's own, not part of the
 * controller protocol; `subgoal lcm-run` sends it before the chain request) places the robot
 * (pose, speeds, joints) and objects by the names above (table sizes stay those of the default
 * world; the message's cups replace the world's). Its request_id (if > 0) reseeds the world with
 * seed + request_id, so an episode replays identically. A stale one is ignored; one whose
 * request_id is among the last 16 applied is not applied again. Every applied or repeated one is
 * acknowledged by a robot_state_t on SUBGOAL_STATE with request_id = its request_id and
 * step = -1 (published after applying), so the host can retransmit until it sees that.
 *
 * Logs: every line about a bad or ignored message is rate-limited (5 per second per kind; the
 * next line says how many similar ones were suppressed) and counted; the counters go to stderr
 * at exit. --log FILE writes one JSON line per action request that was started or refused
 * (chain, step, attempt, action, params, outcome, failure, reason, duration, the end state and
 * its seq) and the counters as its last line.
 *
 * SIGINT / SIGTERM stop the node cleanly (the running action is aborted: FAILED / ABORTED). */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>

#include <lcm/lcm.h>

#include "sim_ode/sim.h"
#include "subgoal/link.h"
#include "subgoal/messages.h"

#define SIM_CHANNEL_SIM_STATE "SUBGOAL_SIM_STATE"
#define SGX_TEXT 256          /* room for a composed text; messages keep the first 63 characters */
#define SIM_STATE_RECENT 16u  /* SUBGOAL_SIM_STATE request ids remembered */
#define LOG_BURST 5u          /* log lines per second and kind */
#define ANSWER_BURST 20u      /* answers to malformed requests per second */

static volatile sig_atomic_t g_stop = 0;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

/* Kinds of rate-limited log lines. */
enum log_kind { LOG_MALFORMED, LOG_STALE, LOG_OLD, LOG_BUSY, LOG_REFUSED, LOG_SIM_STATE,
                LOG_OBJECT, LOG_KINDS };

typedef struct counters {
    uint64_t requests;       /* decoded action requests */
    uint64_t started;        /* ... that ran */
    uint64_t succeeded, failed; /* how those ended (failed includes aborted) */
    uint64_t refused;        /* could not start (precondition, parameters, world) */
    uint64_t busy;           /* a different request while one ran */
    uint64_t running_copies, done_copies, old, stale;
    uint64_t malformed;      /* bytes that did not decode as a valid request */
    uint64_t sim_applied, sim_repeated, sim_stale, sim_malformed, sim_rejected;
    uint64_t states, statuses; /* published */
} counters;

typedef struct node {
    lcm_t *lc;
    sim_world *w;
    sim_world_kind kind;
    int realtime;
    int verbose;
    uint64_t seed;
    double period;       /* state period, s of simulated time */
    uint32_t period_steps;
    sg_link_config link;
    sg_link_executor ex;
    /* the running action */
    int busy;
    uint64_t serial;     /* actions started so far */
    subgoal_action_request_t cur; /* its request, as it started */
    char cur_name[SG_MSG_NAME_BYTES];
    double t_start;      /* simulated time at its start */
    double wall_start;   /* wall clock at its start (realtime pacing) */
    uint32_t samples;    /* state periods stepped during it */
    double wall_idle;    /* wall clock of the last idle sample */
    double min_gap;      /* without --realtime: least wall time between published states, s */
    double wall_pub;     /* wall clock of the last state published during an action */
    /* measurements */
    int64_t seq;         /* of the last state published */
    int64_t last_utime;
    subgoal_robot_state_t last; /* the last state published */
    /* SUBGOAL_SIM_STATE ids applied recently */
    int64_t sim_ids[SIM_STATE_RECENT];
    uint32_t n_sim_ids, next_sim_id;
    sg_rate_limit rl[LOG_KINDS];
    sg_rate_limit answer_rl;
    counters c;
    FILE *log;
    uint8_t buf[SG_MSG_MAX_BYTES];
} node;

static double wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int64_t mono_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000 + (int64_t)(ts.tv_nsec / 1000);
}

static int64_t epoch_utime(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + (int64_t)(ts.tv_nsec / 1000);
}

/* A rate-limited line on stderr ("sim_ode: ..."; says how many similar ones were held back). */
static void say(node *n, int kind, const char *fmt, ...)
{
    uint32_t held = 0;
    va_list ap;
    if (!sg_rate_limit_allow(&n->rl[kind], mono_us(), &held))
        return;
    fputs("sim_ode: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    if (held)
        fprintf(stderr, " (%u similar suppressed)", (unsigned)held);
    fputc('\n', stderr);
}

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
static int publish_state(node *n, int64_t id, int32_t step)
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
static void end_state(node *n, int64_t id, int32_t step, subgoal_robot_state_t *out)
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

static void send_status(node *n, const subgoal_action_status_t *m)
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
static void publish_status(node *n, int64_t id, int32_t step, int32_t attempt, int8_t status,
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

/* --- the log file ------------------------------------------------------------------------------ */

static void json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; ++s) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\')
            fprintf(f, "\\%c", ch);
        else if (ch < 0x20 || ch >= 0x7f)
            fprintf(f, "\\u%04x", ch);
        else
            fputc(ch, f);
    }
    fputc('"', f);
}

static void json_number(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.17g", v);
    else
        fputs("null", f);
}

/* One line per request that was started (at its end) or refused. */
static void log_request(node *n, const subgoal_action_request_t *m, const char *action,
                        const char *outcome, const char *failure, const char *reason,
                        double duration, const subgoal_robot_state_t *s)
{
    FILE *f = n->log;
    int32_t i;
    if (!f)
        return;
    fprintf(f, "{\"chain\": %lld, \"step\": %d, \"attempt\": %d, \"action\": ",
            (long long)m->request_id, (int)m->step, (int)m->attempt);
    json_string(f, action);
    fputs(", \"params\": [", f);
    for (i = 0; i < m->n_params && i < (int32_t)SG_MAX_PARAMS; ++i) {
        if (i)
            fputs(", ", f);
        json_number(f, m->params[i]);
    }
    fputs("], \"outcome\": ", f);
    json_string(f, outcome);
    fputs(", \"failure\": ", f);
    json_string(f, failure);
    fputs(", \"reason\": ", f);
    json_string(f, reason);
    fputs(", \"duration\": ", f);
    json_number(f, duration);
    fprintf(f, ", \"seq\": %lld, \"state\": {\"x\": ", (long long)s->seq);
    json_number(f, s->x);
    fputs(", \"y\": ", f);
    json_number(f, s->y);
    fputs(", \"phi\": ", f);
    json_number(f, s->phi);
    fputs(", \"v\": ", f);
    json_number(f, s->v);
    fputs(", \"q1\": ", f);
    if (s->n_joints >= 2)
        json_number(f, s->q[0]);
    else
        fputs("null", f);
    fputs(", \"q2\": ", f);
    if (s->n_joints >= 2)
        json_number(f, s->q[1]);
    else
        fputs("null", f);
    fputs("}}\n", f);
    fflush(f);
}

static uint64_t suppressed_total(const node *n)
{
    uint64_t t = 0;
    int k;
    for (k = 0; k < LOG_KINDS; ++k)
        t += n->rl[k].total_suppressed;
    return t;
}

static void print_counters(node *n, FILE *f, int json)
{
    const counters *c = &n->c;
    const char *const names[] = {"requests", "started", "succeeded", "failed", "refused", "busy",
                                 "running_copies", "done_copies", "old", "stale", "malformed",
                                 "sim_state_applied", "sim_state_repeated", "sim_state_stale",
                                 "sim_state_malformed", "sim_state_rejected", "states",
                                 "statuses", "log_suppressed"};
    const uint64_t v[] = {c->requests, c->started, c->succeeded, c->failed, c->refused, c->busy,
                          c->running_copies, c->done_copies, c->old, c->stale, c->malformed,
                          c->sim_applied, c->sim_repeated, c->sim_stale, c->sim_malformed,
                          c->sim_rejected, c->states, c->statuses, suppressed_total(n)};
    size_t i;
    fputs(json ? "{\"counters\": {" : "sim_ode: counters:", f);
    for (i = 0; i < sizeof v / sizeof v[0]; ++i)
        fprintf(f, json ? "%s\"%s\": %llu" : " %s%s=%llu", json && i ? ", " : "", names[i],
                (unsigned long long)v[i]);
    fputs(json ? "}}\n" : "\n", f);
}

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
static void end_running(node *n, const char *why)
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

static int poll_lcm(node *n, double timeout_s);

/* One state period of the running action. */
static void step_running(node *n)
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

static void on_action_request(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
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

static void on_sim_state(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    node *n = (node *)user;
    subgoal_robot_state_t m;
    sg_msg_error err;
    sim_state s;
    sim_status ss;
    int32_t k;
    uint32_t cups = 0;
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
            say(n, LOG_OBJECT, "%s: object %s is not in the %s world (ignored)",
                SIM_CHANNEL_SIM_STATE, name, sim_world_name(n->kind));
        }
    }
    if (n->kind == SIM_WORLD_KITCHEN && cups > 0) {
        s.n_cups = cups;
        s.held_cup = -1;
    }
    ss = sim_world_set_state(n->w, &s);
    if (ss != SIM_OK) {
        ++n->c.sim_rejected;
        say(n, LOG_SIM_STATE, "%s %lld rejected: %s: %s", SIM_CHANNEL_SIM_STATE,
            (long long)m.request_id, sim_strerror(ss), sim_last_error(n->w));
        return;
    }
    if (m.request_id > 0) {
        sim_world_seed(n->w, n->seed + (uint64_t)m.request_id);
        n->sim_ids[n->next_sim_id] = m.request_id;
        n->next_sim_id = (n->next_sim_id + 1u) % SIM_STATE_RECENT;
        if (n->n_sim_ids < SIM_STATE_RECENT)
            ++n->n_sim_ids;
    }
    ++n->c.sim_applied;
    if (n->verbose)
        fprintf(stderr, "sim_ode: world state set (request %lld)\n", (long long)m.request_id);
    publish_state(n, m.request_id > 0 ? m.request_id : 0, -1); /* the acknowledgement */
}

/* --- main loop --------------------------------------------------------------------------------- */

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
            "               [--rate HZ] [--min-gap MS] [--max-age S] [--log FILE] [--verbose]\n"
            "Executes subgoal action requests (SUBGOAL_ACTION_REQUEST) in the ODE simulator and\n"
            "publishes SUBGOAL_ACTION_STATUS and SUBGOAL_STATE (HZ per s of simulated time while\n"
            "an action runs, per s of wall time while idle; default 50). A copy of the running\n"
            "request is answered RUNNING, a copy of the last one that ended with its final\n"
            "status again; no step runs twice. SUBGOAL_SIM_STATE (robot_state_t) sets the world\n"
            "for an episode and is acknowledged on SUBGOAL_STATE (its request_id, step -1).\n"
            "Without --realtime the world is paused between actions and actions run as fast as\n"
            "possible, at least MS ms of wall time apart between states (default 0.2); with it\n"
            "simulated time follows the wall clock. Messages whose utime is more than S s from\n"
            "the clock are ignored (default 10). --log FILE: one JSON line per request started\n"
            "or refused, the counters last. Stops on SIGINT/SIGTERM.\n");
}

int main(int argc, char **argv)
{
    static node n; /* large (message buffers): not on the stack */
    const char *url = NULL, *world = NULL, *log_path = NULL;
    double rate = 50.0, max_age = 10.0;
    sim_status ss;
    struct sigaction sa;
    int i, k, rc = 0;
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
        else if (strcmp(a, "--max-age") == 0 && i + 1 < argc)
            max_age = strtod(argv[++i], NULL);
        else if (strcmp(a, "--log") == 0 && i + 1 < argc)
            log_path = argv[++i];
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
    if (!(max_age > 0.0 && max_age <= 1e6)) {
        fprintf(stderr, "sim_ode: --max-age must be in (0, 1e6] s\n");
        return 2;
    }
    sg_link_defaults(&n.link);
    n.link.max_age_us = (int64_t)(max_age * 1e6);
    sg_link_executor_init(&n.ex);
    for (k = 0; k < LOG_KINDS; ++k)
        sg_rate_limit_init(&n.rl[k], 1000000, LOG_BURST);
    sg_rate_limit_init(&n.answer_rl, 1000000, ANSWER_BURST);
    if (log_path) {
        n.log = fopen(log_path, "w");
        if (!n.log) {
            fprintf(stderr, "sim_ode: cannot write %s: %s\n", log_path, strerror(errno));
            return 2;
        }
    }
    ss = sim_world_create(n.kind, NULL, n.seed, &n.w);
    if (ss != SIM_OK) {
        fprintf(stderr, "sim_ode: cannot create the %s world: %s\n", world, sim_strerror(ss));
        if (n.log)
            fclose(n.log);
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
        if (n.log)
            fclose(n.log);
        return 1;
    }
    lcm_subscribe(n.lc, SG_CHANNEL_ACTION_REQUEST, on_action_request, &n);
    lcm_subscribe(n.lc, SIM_CHANNEL_SIM_STATE, on_sim_state, &n);
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sg_msg_init_robot_state(&n.last);
    publish_state(&n, 0, -1); /* n.last is a state from now on */
    fprintf(stderr, "sim_ode: %s world, %s, states every %.3f s, on %s\n", world,
            n.realtime ? "real time" : "as fast as possible, paused between actions", n.period,
            url ? url : "default");
    n.wall_idle = wall_now();
    while (!g_stop) {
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
                if (n.realtime) { /* wall time passes in the world; without --realtime it is paused */
                    sim_status as = sim_world_advance(n.w, n.period_steps);
                    if (as == SIM_E_NEEDS_RESET) {
                        fprintf(stderr, "sim_ode: the world blew up while idle; reset\n");
                        sim_world_reset(n.w, n.seed);
                    }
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
    if (n.busy)
        end_running(&n, "executor shut down");
    print_counters(&n, stderr, 0);
    if (n.log) {
        print_counters(&n, n.log, 1);
        fclose(n.log);
    }
    lcm_destroy(n.lc);
    sim_world_destroy(n.w);
    fprintf(stderr, "sim_ode: stopped\n");
    return rc;
}
