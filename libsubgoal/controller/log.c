/* sg_controller: clocks, rate-limited lines on stderr, the words of the log lines, the counters
 * and the --stats JSON (controller.h). */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "controller.h"

static const char *const k_kind_names[SGC_LK_END] = {
    "chain_rejected", "chain_copy", "chain_repeat", "retransmission", "query", "publish",
    "malformed_status", "malformed_state",
    "status_other", "status_duplicate", "status_stale", "status_unsent", "status_out_of_order",
    "status_mismatch",
    "state_other", "state_duplicate", "state_stale", "state_unsent", "state_out_of_order",
    "state_mismatch"};
/* JSON keys of the verdicts (sg_link_verdict order) */
static const char *const k_verdict_keys[SG_LINK_VERDICT_END_] = {
    "take", "other", "duplicate", "stale", "unsent", "out_of_order", "mismatch"};

/* --- clocks ----------------------------------------------------------------------------------- */

double sgc_mono_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int64_t sgc_mono_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000 + (int64_t)(ts.tv_nsec / 1000);
}

int64_t sgc_epoch_utime(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + (int64_t)(ts.tv_nsec / 1000);
}

/* --- words and lines -------------------------------------------------------------------------- */

const char *sgc_result_word(int8_t status)
{
    switch (status) {
    case SUBGOAL_CHAIN_RESULT_T_STATUS_SUCCEEDED: return "succeeded";
    case SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED: return "failed";
    case SUBGOAL_CHAIN_RESULT_T_STATUS_REJECTED: return "rejected";
    case SUBGOAL_CHAIN_RESULT_T_STATUS_TIMEOUT: return "timed out";
    case SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING: return "running";
    default: return "?";
    }
}

const char *sgc_status_word(int8_t status)
{
    switch (status) {
    case SUBGOAL_ACTION_STATUS_T_STATUS_ACCEPTED: return "ACCEPTED";
    case SUBGOAL_ACTION_STATUS_T_STATUS_RUNNING: return "RUNNING";
    case SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED: return "SUCCEEDED";
    case SUBGOAL_ACTION_STATUS_T_STATUS_FAILED: return "FAILED";
    default: return "?";
    }
}

const char *sgc_strategy_word(int8_t s)
{
    return s == SUBGOAL_CHAIN_REQUEST_T_STRATEGY_DEFAULT  ? "default"
           : s == SUBGOAL_CHAIN_REQUEST_T_STRATEGY_GREEDY ? "greedy"
                                                          : "refined";
}

void sgc_log_init(sgc *c)
{
    int k;
    for (k = 0; k < SGC_LK_END; ++k)
        sg_rate_limit_init(&c->rl[k], SGC_LOG_WINDOW_US, SGC_LOG_BURST);
    sg_rate_limit_init(&c->rl_anon, SGC_LOG_WINDOW_US, SGC_LOG_BURST);
}

void sgc_note(sgc *c, int kind, const char *fmt, ...)
{
    uint32_t suppressed = 0;
    va_list ap;
    if (!sg_rate_limit_allow(&c->rl[kind], sgc_mono_us(), &suppressed))
        return;
    fputs("sg_controller: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    if (suppressed)
        fprintf(stderr, " (%u similar suppressed)", (unsigned)suppressed);
    fputc('\n', stderr);
}

void sgc_log_suppressed(const sgc *c)
{
    int k;
    for (k = 0; k < SGC_LK_END; ++k)
        if (c->rl[k].suppressed)
            fprintf(stderr, "sg_controller: %u similar %s lines suppressed\n",
                    (unsigned)c->rl[k].suppressed, k_kind_names[k]);
}

/* --- counters and --stats ------------------------------------------------------------------- */

/* Statuses and states not acted on: malformed ones and every verdict but take, except states
 * of other steps (the stream between actions and of other chains is normal traffic). */
unsigned long sgc_ignored_count(const sgc *c)
{
    unsigned long n = c->malformed[SGC_CH_STATUS] + c->malformed[SGC_CH_STATE];
    int v;
    for (v = 1; v < SG_LINK_VERDICT_END_; ++v) {
        n += c->verdicts[SGC_CH_STATUS][v];
        if (v != SG_LINK_OTHER)
            n += c->verdicts[SGC_CH_STATE][v];
    }
    return n;
}

unsigned long sgc_suppressed_count(const sgc *c)
{
    unsigned long n = 0;
    int k;
    for (k = 0; k < SGC_LK_END; ++k)
        n += (unsigned long)c->rl[k].total_suppressed;
    return n;
}

static void write_verdicts(const sgc *c, FILE *f, int ch)
{
    int v;
    fputc('{', f);
    for (v = 0; v < SG_LINK_VERDICT_END_; ++v)
        fprintf(f, "\"%s\": %lu, ", k_verdict_keys[v], c->verdicts[ch][v]);
    fprintf(f, "\"malformed\": %lu}", c->malformed[ch]);
}

/* The counters of chain requests, statuses, states and requests sent. */
static void write_counts(const sgc *c, FILE *f)
{
    int v;
    fprintf(f, "{\"chains\": %lu, \"rejected\": %lu, \"ignored\": %lu,\n", c->chains,
            c->rejected, sgc_ignored_count(c));
    fprintf(f, " \"succeeded\": %lu, \"failed\": %lu, \"timed_out\": %lu,\n", c->succeeded,
            c->failed, c->timed_out);
    fprintf(f, " \"chain_requests\": {\"received\": %lu, \"accepted\": %lu, \"malformed\": %lu, "
               "\"stale\": %lu, \"busy\": %lu, \"copies\": %lu, \"repeats\": %lu, "
               "\"unanswered\": %lu},\n",
            c->cr_received, c->cr_accepted, c->cr_malformed, c->cr_stale, c->cr_busy,
            c->cr_copies, c->cr_repeats, c->cr_unanswered);
    fputc(' ', f);
    for (v = 1; v < SG_LINK_VERDICT_END_; ++v)
        fprintf(f, "\"%s\": %lu, ", k_verdict_keys[v],
                c->verdicts[SGC_CH_STATUS][v] + c->verdicts[SGC_CH_STATE][v]);
    fprintf(f, "\"malformed\": %lu,\n \"status\": ",
            c->malformed[SGC_CH_STATUS] + c->malformed[SGC_CH_STATE]);
    write_verdicts(c, f, SGC_CH_STATUS);
    fputs(",\n \"state\": ", f);
    write_verdicts(c, f, SGC_CH_STATE);
    fprintf(f, ",\n \"requests_sent\": %lu, \"retransmissions\": %lu, \"queries\": %lu, "
               "\"publish_failed\": %lu, \"unencodable\": %lu,\n",
            c->sent, c->retransmissions, c->queries, c->publish_failed, c->unencodable);
}

void sgc_write_stats(const sgc *c, const char *path)
{
    FILE *f = fopen(path, "w");
    size_t i;
    int k, first = 1;
    if (!f) {
        fprintf(stderr, "sg_controller: --stats %s: %s\n", path, strerror(errno));
        return;
    }
    write_counts(c, f);
    fprintf(f, " \"suppressed\": %lu, \"suppressed_by_kind\": {", sgc_suppressed_count(c));
    for (k = 0; k < SGC_LK_END; ++k) {
        if (c->rl[k].total_suppressed == 0)
            continue;
        fprintf(f, "%s\"%s\": %lu", first ? "" : ", ", k_kind_names[k],
                (unsigned long)c->rl[k].total_suppressed);
        first = 0;
    }
    fprintf(f, "},\n \"config\": {\"retry_ms\": %.3f, \"retry_max_ms\": %.3f, \"query_ms\": %.3f, "
               "\"timeout_s\": %.3f, \"max_age_s\": %.3f, \"max_budget\": %d},\n",
            (double)c->cfg.retry_us * 1e-3, (double)c->cfg.retry_max_us * 1e-3,
            (double)c->cfg.query_us * 1e-3, (double)c->cfg.timeout_us * 1e-6,
            (double)c->cfg.max_age_us * 1e-6, (int)c->max_budget);
    fputs(" \"overhead_us\": [", f);
    for (i = 0; i < c->n_overhead; ++i)
        fprintf(f, "%s%.3f", i ? ", " : "", c->overhead_us[i]);
    fprintf(f, "]}\n");
    fclose(f);
}
