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

#include "sim_node.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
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


/* The command line's options that are not kept in the node. */
typedef struct options {
    const char *url, *world, *log_path;
    double rate, max_age;
} options;

/* The command line into n and o: -1 to go on, else the exit code (0: --help). */
static int parse_args(int argc, char **argv, node *n, options *o)
{
    int i;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (strcmp(a, "--world") == 0 && i + 1 < argc)
            o->world = argv[++i];
        else if (strcmp(a, "--lcm-url") == 0 && i + 1 < argc)
            o->url = argv[++i];
        else if (strcmp(a, "--seed") == 0 && i + 1 < argc)
            n->seed = strtoull(argv[++i], NULL, 10);
        else if (strcmp(a, "--rate") == 0 && i + 1 < argc)
            o->rate = strtod(argv[++i], NULL);
        else if (strcmp(a, "--min-gap") == 0 && i + 1 < argc)
            n->min_gap = 1e-3 * strtod(argv[++i], NULL);
        else if (strcmp(a, "--max-age") == 0 && i + 1 < argc)
            o->max_age = strtod(argv[++i], NULL);
        else if (strcmp(a, "--log") == 0 && i + 1 < argc)
            o->log_path = argv[++i];
        else if (strcmp(a, "--realtime") == 0)
            n->realtime = 1;
        else if (strcmp(a, "--verbose") == 0)
            n->verbose = 1;
        else if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return 0;
        } else {
            fprintf(stderr, "sim_ode: unknown or incomplete option %s\n", a);
            usage(stderr);
            return 2;
        }
    }
    return -1;
}

/* The options' ranges: 0 if they hold, else the exit code. */
static int check_args(node *n, const options *o)
{
    if (!o->world || sim_world_kind_from_name(o->world, &n->kind) != SIM_OK) {
        fprintf(stderr, "sim_ode: --world must be arm2, soccer or kitchen%s%s\n",
                o->world ? ", not " : "", o->world ? o->world : "");
        return 2;
    }
    if (!(n->min_gap >= 0.0 && n->min_gap <= 1.0)) {
        fprintf(stderr, "sim_ode: --min-gap must be in [0, 1000] ms\n");
        return 2;
    }
    if (!(o->rate >= 1.0 && o->rate <= 1000.0)) {
        fprintf(stderr, "sim_ode: --rate must be in [1, 1000] Hz\n");
        return 2;
    }
    if (!(o->max_age > 0.0 && o->max_age <= 1e6)) {
        fprintf(stderr, "sim_ode: --max-age must be in (0, 1e6] s\n");
        return 2;
    }
    return 0;
}

/* The link and log limits, the log file, the world and LCM with its subscriptions: 0, or the
 * exit code (everything opened is closed again). */
static int open_node(node *n, const options *o)
{
    int k;
    sim_status ss;
    sg_link_defaults(&n->link);
    n->link.max_age_us = (int64_t)(o->max_age * 1e6);
    sg_link_executor_init(&n->ex);
    for (k = 0; k < LOG_KINDS; ++k)
        sg_rate_limit_init(&n->rl[k], 1000000, LOG_BURST);
    sg_rate_limit_init(&n->answer_rl, 1000000, ANSWER_BURST);
    if (o->log_path) {
        n->log = fopen(o->log_path, "w");
        if (!n->log) {
            fprintf(stderr, "sim_ode: cannot write %s: %s\n", o->log_path, strerror(errno));
            return 2;
        }
    }
    ss = sim_world_create(n->kind, NULL, n->seed, &n->w);
    if (ss != SIM_OK) {
        fprintf(stderr, "sim_ode: cannot create the %s world: %s\n", o->world, sim_strerror(ss));
        if (n->log)
            fclose(n->log);
        return 1;
    }
    n->period_steps = (uint32_t)(1.0 / (o->rate * sim_world_dt(n->w)) + 0.5);
    if (n->period_steps < 1u)
        n->period_steps = 1u;
    n->period = n->period_steps * sim_world_dt(n->w);
    n->lc = lcm_create(o->url);
    if (!n->lc) {
        fprintf(stderr, "sim_ode: cannot open LCM at %s\n", o->url ? o->url : "(default URL)");
        sim_world_destroy(n->w);
        if (n->log)
            fclose(n->log);
        return 1;
    }
    lcm_subscribe(n->lc, SG_CHANNEL_ACTION_REQUEST, on_action_request, n);
    lcm_subscribe(n->lc, SIM_CHANNEL_SIM_STATE, on_sim_state, n);
    return 0;
}

/* One state period of the running action, then its pacing (--realtime: the wall clock; else the
 * LCM traffic waiting). */
static void run_busy(node *n)
{
    step_running(n);
    if (n->realtime && n->busy) {
        double due = n->wall_start + n->samples * n->period;
        while (!g_stop && wall_now() < due)
            if (poll_lcm(n, due - wall_now()) < 0)
                break;
    } else {
        while (poll_lcm(n, 0.0) > 0) {
        }
    }
}

/* Idle: a state every period of wall time (with --realtime that time passes in the world too;
 * without it the world is paused), LCM traffic in between. -1 if LCM fails. */
static int run_idle(node *n)
{
    double due = n->wall_idle + n->period;
    if (wall_now() >= due) {
        if (n->realtime) {
            sim_status as = sim_world_advance(n->w, n->period_steps);
            if (as == SIM_E_NEEDS_RESET) {
                fprintf(stderr, "sim_ode: the world blew up while idle; reset\n");
                sim_world_reset(n->w, n->seed);
            }
        }
        publish_state(n, 0, -1);
        n->wall_idle += n->period;
        if (wall_now() - n->wall_idle > 1.0) /* fell behind (stopped process): resync */
            n->wall_idle = wall_now();
        return 0;
    }
    if (poll_lcm(n, due - wall_now()) < 0) {
        fprintf(stderr, "sim_ode: LCM receive failed\n");
        return -1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    static node n; /* large (message buffers): not on the stack */
    options o;
    struct sigaction sa;
    int rc;
    memset(&n, 0, sizeof n);
    memset(&o, 0, sizeof o);
    n.seed = 1;
    n.min_gap = 2e-4;
    o.rate = 50.0;
    o.max_age = 10.0;
    rc = parse_args(argc, argv, &n, &o);
    if (rc >= 0)
        return rc;
    rc = check_args(&n, &o);
    if (rc == 0)
        rc = open_node(&n, &o);
    if (rc != 0)
        return rc;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sg_msg_init_robot_state(&n.last);
    publish_state(&n, 0, -1); /* n.last is a state from now on */
    fprintf(stderr, "sim_ode: %s world, %s, states every %.3f s, on %s\n", o.world,
            n.realtime ? "real time" : "as fast as possible, paused between actions", n.period,
            o.url ? o.url : "default");
    n.wall_idle = wall_now();
    while (!g_stop) {
        if (n.busy)
            run_busy(&n);
        else if (run_idle(&n) < 0) {
            rc = 1;
            break;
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
