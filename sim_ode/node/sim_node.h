/* sim_ode node internal: what the node's files share (the node is described in sim_node.c).
 *   sim_node.c      the command line, setting up, the main loop
 *   node_proto.c    the protocol: requests, the running action, SUBGOAL_SIM_STATE, LCM input
 *   node_publish.c  states and statuses on LCM
 *   node_log.c      clocks, rate-limited lines on stderr, the --log file and the counters
 * Each file calls only the files below it in this list. */
#ifndef SIM_NODE_H
#define SIM_NODE_H

#include <signal.h>
#include <stdio.h>

#include <lcm/lcm.h>

#include "sim_ode/sim.h"
#include "subgoal/link.h"
#include "subgoal/messages.h"

#define SIM_CHANNEL_SIM_STATE "SUBGOAL_SIM_STATE"
#define SGX_TEXT 256          /* room for a composed text; messages keep the first 63 characters */
#define SIM_STATE_RECENT 16u  /* SUBGOAL_SIM_STATE request ids remembered */
#define LOG_BURST 5u          /* log lines per second and kind */
#define ANSWER_BURST 20u      /* answers to malformed requests per second */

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

/* set by SIGINT / SIGTERM: the node stops (node_proto.c) */
extern volatile sig_atomic_t g_stop;

/* --- node_log.c -------------------------------------------------------------------------------- */

double wall_now(void);
int64_t mono_us(void);
int64_t epoch_utime(void);
/* A rate-limited line on stderr ("sim_ode: ..."; says how many similar ones were held back). */
void say(node *n, int kind, const char *fmt, ...);
/* One line of the --log file per request that was started (at its end) or refused. */
void log_request(node *n, const subgoal_action_request_t *m, const char *action,
                 const char *outcome, const char *failure, const char *reason, double duration,
                 const subgoal_robot_state_t *s);
void print_counters(node *n, FILE *f, int json);

/* --- node_publish.c ---------------------------------------------------------------------------- */

/* Measures and publishes a state of (id, step); it becomes n->last. 0 if it could not be sent. */
int publish_state(node *n, int64_t id, int32_t step);
/* The state an action ended in: a new state of (id, step), published; if the world cannot be
 * measured (blown up), the last state published, under (id, step). */
void end_state(node *n, int64_t id, int32_t step, subgoal_robot_state_t *out);
void send_status(node *n, const subgoal_action_status_t *m);
/* Builds and publishes a status; state NULL: the last state published. */
void publish_status(node *n, int64_t id, int32_t step, int32_t attempt, int8_t status,
                    double duration, int32_t reason, const char *text,
                    const subgoal_robot_state_t *state, subgoal_action_status_t *out);

/* --- node_proto.c ------------------------------------------------------------------------------ */

/* Handles LCM traffic for up to timeout_s seconds (0: only what is waiting). */
int poll_lcm(node *n, double timeout_s);
/* One state period of the running action. */
void step_running(node *n);
/* The running action has ended (or is aborted: why != NULL): its final status, recorded. */
void end_running(node *n, const char *why);
/* LCM handlers of SUBGOAL_ACTION_REQUEST and SUBGOAL_SIM_STATE (user: the node). */
void on_action_request(const lcm_recv_buf_t *rbuf, const char *channel, void *user);
void on_sim_state(const lcm_recv_buf_t *rbuf, const char *channel, void *user);

#endif
