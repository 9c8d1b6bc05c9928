/* sg_controller: the onboard control loop of subgoal as a reference firmware program: LCM I/O and
 * model loading around the receding-horizon executive (subgoal/executive.h) and the protocol's
 * state machines (subgoal/link.h). docs/lcm-loop.md, "The protocol" and "sg_controller".
 *
 *   build/bin/sg_controller --models DIR [--lcm-url URL] [--world W] [--timeout S] [--max-age S]
 *                           [--retry-ms MS] [--retry-max-ms MS] [--query-ms MS] [--max-budget N]
 *                           [--stats FILE] [--verbose]
 *
 * A chain request (SUBGOAL_CHAIN_REQUEST) is decoded and checked, rejected when stale (utime
 * outside --max-age), built into a chain with the model tables loaded at start and started in
 * the executive, which refines it. The executive's current step goes out as an action request
 * (SUBGOAL_ACTION_REQUEST), retransmitted (attempt 1, 2, ...) with backoff until the executor
 * acknowledges it and again as a query after a silence (sg_link_step). Every action status and
 * state is classified (take, other, duplicate, stale, unsent, out of order, mismatch) and
 * counted; a step's taken final status, with the state the action ended in, goes to the
 * executive (sg_exec_report: binding by catalogue role, re-refinement) and the next step's
 * request goes out at once. The chain result (SUBGOAL_CHAIN_RESULT) is published with
 * STATUS_RUNNING when the chain is accepted and after every step, and finally when it ends.
 *
 * Chain requests are deduplicated by request id: a copy of the running chain's request gets its
 * RUNNING result, a copy of one of the last 8 answered requests its final result again; another
 * chain while one runs is REJECTED (SG_E_CAPACITY) under its own id.
 *
 * Memory: everything is static or on the stack, sized by the message capacities (16 actions,
 * 256 ids) and checked at start; the controller never calls the allocator (liblcm does, for its
 * buffers; stdio and opendir at start). Every loop iteration handles at most one message and is
 * bounded (the refinement budget bounds a report; --max-budget bounds the budget). Logs of
 * ignored messages are rate-limited per kind. --stats FILE: counters and the loop overhead
 * samples (status in -> next request out, CLOCK_MONOTONIC) as JSON at exit.
 *
 * This file: the command line, setting up, the select loop; controller.h lists the others. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>

#include "controller.h"

/* The command line. */
typedef struct {
    const char *url, *dir, *world, *stats;
    double timeout, max_age, retry_ms, retry_max_ms, query_ms, budget;
} options;

static sgc_models g_models;
static sgc g_ctl;
static volatile sig_atomic_t g_stop;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

/* --- options ---------------------------------------------------------------------------------- */

static void usage(FILE *f)
{
    fprintf(f,
            "usage: sg_controller --models DIR [--lcm-url URL] [--world W] [--timeout S]\n"
            "                     [--max-age S] [--retry-ms MS] [--retry-max-ms MS]\n"
            "                     [--query-ms MS] [--max-budget N] [--stats FILE] [--verbose]\n"
            "The onboard loop of subgoal: runs chain requests (SUBGOAL_CHAIN_REQUEST) through the\n"
            "receding-horizon executive: sends their actions one by one (SUBGOAL_ACTION_REQUEST,\n"
            "retransmitted until acknowledged), binds the state each action ended in (its final\n"
            "SUBGOAL_ACTION_STATUS) by catalogue role, re-refines the rest and publishes the chain\n"
            "result (SUBGOAL_CHAIN_RESULT: RUNNING while it runs, then the final one).\n"
            "  --models DIR      model tables DIR/*.sgmt (with --world W only W-*.sgmt)\n"
            "  --timeout S       no sign of life of the running step for S s: TIMEOUT (default 30)\n"
            "  --max-age S       messages whose utime is more than S s off the clock are stale\n"
            "                    (default 10)\n"
            "  --retry-ms MS     first retransmission of an unacknowledged request (default 100),\n"
            "                    doubling up to --retry-max-ms (default 1000)\n"
            "  --query-ms MS     acknowledged, then silent this long: send it again (default 300)\n"
            "  --max-budget N    reject chain requests with a larger eval_budget (default %d)\n"
            "  --stats FILE      counters and loop overhead samples (us) as JSON at exit\n"
            "  --verbose         also log statuses and states of other steps and chains\n"
            "Stops on SIGINT/SIGTERM (a running chain ends FAILED, \"controller stopped\").\n",
            SGC_DEFAULT_MAX_BUDGET);
}

/* A number in [lo, hi], the whole argument. */
static int parse_num(const char *s, double lo, double hi, double *out)
{
    char *end = NULL;
    double v;
    errno = 0;
    v = strtod(s, &end);
    if (end == s || *end != '\0' || errno != 0 || !(v >= lo && v <= hi))
        return -1;
    *out = v;
    return 0;
}

/* -1 to run, else the exit status (0 after --help, 2 for a usage error). */
static int parse_options(int argc, char **argv, options *o, sgc *c)
{
    int i;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i];
        int bad = 0;
        if (strcmp(a, "--lcm-url") == 0 && i + 1 < argc)
            o->url = argv[++i];
        else if (strcmp(a, "--models") == 0 && i + 1 < argc)
            o->dir = argv[++i];
        else if (strcmp(a, "--world") == 0 && i + 1 < argc)
            o->world = argv[++i];
        else if (strcmp(a, "--timeout") == 0 && i + 1 < argc)
            bad = parse_num(argv[++i], 1e-3, 1e6, &o->timeout);
        else if (strcmp(a, "--max-age") == 0 && i + 1 < argc)
            bad = parse_num(argv[++i], 1e-3, 1e9, &o->max_age);
        else if (strcmp(a, "--retry-ms") == 0 && i + 1 < argc)
            bad = parse_num(argv[++i], 1.0, 1e6, &o->retry_ms);
        else if (strcmp(a, "--retry-max-ms") == 0 && i + 1 < argc)
            bad = parse_num(argv[++i], 1.0, 1e6, &o->retry_max_ms);
        else if (strcmp(a, "--query-ms") == 0 && i + 1 < argc)
            bad = parse_num(argv[++i], 1.0, 1e6, &o->query_ms);
        else if (strcmp(a, "--max-budget") == 0 && i + 1 < argc)
            bad = parse_num(argv[++i], 1.0, 2147483647.0, &o->budget);
        else if (strcmp(a, "--stats") == 0 && i + 1 < argc)
            o->stats = argv[++i];
        else if (strcmp(a, "--verbose") == 0)
            c->verbose = 1;
        else if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return 0;
        } else {
            fprintf(stderr, "sg_controller: unknown or incomplete option %s\n", a);
            usage(stderr);
            return 2;
        }
        if (bad) {
            if (strcmp(a, "--timeout") == 0)
                fprintf(stderr, "sg_controller: --timeout must be a positive number of seconds\n");
            else
                fprintf(stderr, "sg_controller: %s %s: not a number in the allowed range\n", a,
                        argv[i]);
            return 2;
        }
    }
    if (!o->dir) {
        fprintf(stderr, "sg_controller: --models DIR is required\n");
        usage(stderr);
        return 2;
    }
    if (o->retry_max_ms < 0.0)
        o->retry_max_ms = o->retry_ms > 1000.0 ? o->retry_ms : 1000.0;
    if (o->retry_max_ms < o->retry_ms) {
        fprintf(stderr, "sg_controller: --retry-max-ms must be at least --retry-ms\n");
        return 2;
    }
    return -1;
}

static void configure(sgc *c, const options *o)
{
    sg_link_defaults(&c->cfg);
    c->cfg.retry_us = (int64_t)(o->retry_ms * 1e3);
    c->cfg.retry_max_us = (int64_t)(o->retry_max_ms * 1e3);
    c->cfg.query_us = (int64_t)(o->query_ms * 1e3);
    c->cfg.timeout_us = (int64_t)(o->timeout * 1e6);
    c->cfg.max_age_us = (int64_t)(o->max_age * 1e6);
    c->timeout_s = o->timeout;
    c->max_budget = (int32_t)o->budget;
    sgc_log_init(c);
}

/* --- setting up ------------------------------------------------------------------------------- */

/* Static storage must hold the largest chain a message can carry, and its executive. 0, or 1
 * after a line on stderr; *chain_bytes: what the chain needs. */
static int init_storage(sgc *c, size_t *chain_bytes)
{
    sg_refine_options o;
    sg_status st;
    *chain_bytes = sg_chain_size(SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS);
    st = sg_chain_init(c->chain_mem, sizeof c->chain_mem, SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS,
                       &c->chain);
    if (st != SG_OK) {
        fprintf(stderr, "sg_controller: chain of %u bytes: %s\n", (unsigned)*chain_bytes,
                sg_strerror(st));
        return 1;
    }
    sg_msg_refine_options(NULL, &o); /* what a request may change does not size the workspace */
    c->exec_bytes = sg_exec_size(SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS, &o);
    if (c->exec_bytes == 0 || c->exec_bytes > sizeof c->exec_mem ||
        (st = sg_exec_init(c->exec_mem, sizeof c->exec_mem, SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS,
                           &o, &c->ex)) != SG_OK) {
        fprintf(stderr, "sg_controller: the executive needs %u bytes; %u are reserved\n",
                (unsigned)c->exec_bytes, (unsigned)sizeof c->exec_mem);
        return 1;
    }
    if (sg_registry_init(&c->reg, c->slots, SGC_REG_SLOTS) != SG_OK ||
        sg_registry_add_builtins(&c->reg) != SG_OK) {
        fprintf(stderr, "sg_controller: action registry\n");
        return 1;
    }
    return 0;
}

/* Storage, model tables, LCM and the signals: 0, or 1 after a line on stderr. */
static int set_up(sgc *c, const options *o)
{
    struct sigaction sa;
    size_t need;
    if (init_storage(c, &need) != 0)
        return 1;
    if (sgc_load_models(&g_models, o->dir, o->world) != 0)
        return 1;
    c->models = &g_models;
    if (g_models.n_models == 0)
        fprintf(stderr, "sg_controller: warning: no model tables in %s; every chain request will "
                        "be rejected (SG_E_NO_MODEL)\n", o->dir);
    c->lc = lcm_create(o->url);
    if (!c->lc) {
        fprintf(stderr, "sg_controller: cannot open LCM at %s\n",
                o->url ? o->url : "(default URL)");
        return 1;
    }
    lcm_subscribe(c->lc, SG_CHANNEL_CHAIN_REQUEST, sgc_on_chain_request, c);
    lcm_subscription_set_queue_capacity(
        lcm_subscribe(c->lc, SG_CHANNEL_ACTION_STATUS, sgc_on_status, c), 256);
    lcm_subscribe(c->lc, SG_CHANNEL_STATE, sgc_on_state, c);
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    fprintf(stderr, "sg_controller: %u models, chain %u bytes, executive %u bytes, timeout %.1f s, "
                    "retry %.0f-%.0f ms, query %.0f ms, max age %.1f s, on %s\n",
            (unsigned)g_models.n_models, (unsigned)need, (unsigned)c->exec_bytes, o->timeout,
            o->retry_ms, o->retry_max_ms, o->query_ms, o->max_age, o->url ? o->url : "default");
    return 0;
}

/* --- the loop --------------------------------------------------------------------------------- */

/* Until a signal: the running step's timers, then at most one message. 0, or 1 when LCM or
 * select() failed. */
static int run(sgc *c)
{
    while (!g_stop) {
        int fd = lcm_get_fileno(c->lc), r;
        fd_set fds;
        struct timeval tv;
        int64_t wait = sgc_step_timers(c, sgc_mono_us());
        if (wait < 0)
            continue; /* a chain ended or a request went out: look again */
        FD_ZERO(&fds);
        FD_SET(fd, &fds);
        tv.tv_sec = (time_t)(wait / 1000000);
        tv.tv_usec = (suseconds_t)(wait % 1000000);
        r = select(fd + 1, &fds, NULL, NULL, &tv);
        if (r > 0 && FD_ISSET(fd, &fds) && lcm_handle(c->lc) != 0) { /* one message */
            fprintf(stderr, "sg_controller: LCM receive failed\n");
            return 1;
        }
        if (r < 0 && errno != EINTR) {
            fprintf(stderr, "sg_controller: select: %s\n", strerror(errno));
            return 1;
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    options o = {NULL, NULL, NULL, NULL, 30.0, 10.0, 100.0, -1.0, 300.0, SGC_DEFAULT_MAX_BUDGET};
    sgc *c = &g_ctl;
    int rc = parse_options(argc, argv, &o, c);
    if (rc >= 0)
        return rc;
    configure(c, &o);
    if (set_up(c, &o) != 0)
        return 1;
    rc = run(c);
    if (c->active)
        sgc_abort_chain(c, SG_EXEC_ABORTED, SG_OK, "controller stopped");
    sgc_log_suppressed(c);
    if (o.stats)
        sgc_write_stats(c, o.stats);
    lcm_destroy(c->lc);
    fprintf(stderr, "sg_controller: stopped after %lu chains (%lu rejected, %lu messages "
                    "ignored, %lu log lines suppressed)\n", c->chains, c->rejected,
            sgc_ignored_count(c), sgc_suppressed_count(c));
    return rc;
}
