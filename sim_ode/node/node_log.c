/* The node's clocks, its rate-limited lines on stderr, the --log file (one JSON line per request
 * started or refused) and the counters. */
#define _POSIX_C_SOURCE 200809L

#include "sim_node.h"

#include <math.h>
#include <stdarg.h>
#include <time.h>

double wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int64_t mono_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000 + (int64_t)(ts.tv_nsec / 1000);
}

int64_t epoch_utime(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + (int64_t)(ts.tv_nsec / 1000);
}

/* A rate-limited line on stderr ("sim_ode: ..."; says how many similar ones were held back). */
void say(node *n, int kind, const char *fmt, ...)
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
void log_request(node *n, const subgoal_action_request_t *m, const char *action,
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

void print_counters(node *n, FILE *f, int json)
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

