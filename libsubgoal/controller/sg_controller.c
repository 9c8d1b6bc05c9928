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
 * samples (status in -> next request out, CLOCK_MONOTONIC) as JSON at exit. */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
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

#include "subgoal/executive.h"
#include "subgoal/link.h"
#include "subgoal/messages.h"

#define SGC_MAX_MODELS 64u
#define SGC_MODEL_ARENA (8u * 1024u * 1024u) /* bytes of all model tables together */
#define SGC_PATH 512u
#define SGC_CHAIN_BYTES (64u * 1024u)  /* >= sg_chain_size(16, 256), checked at start */
#define SGC_EXEC_BYTES (256u * 1024u)  /* >= sg_exec_size(16, 256, ...), checked at start */
#define SGC_MAX_SAMPLES 4096u
#define SGC_REG_SLOTS 32u
#define SGC_RING 8u                   /* final results kept for copies of their requests */
#define SGC_TEXT 256                  /* room for a composed text; messages keep 63 characters */
#define SGC_LOG_WINDOW_US 1000000     /* rate limit of ignored-message logs: per kind, */
#define SGC_LOG_BURST 5u              /* at most this many lines per window */
#define SGC_MAX_WAIT_US 200000        /* longest select(): signals reach the loop within this */
#define SGC_DEFAULT_MAX_BUDGET 100000

#ifdef __GNUC__
#define SGC_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define SGC_PRINTF(a, b)
#endif

typedef union {
    double d;
    long double ld;
    void *p;
    unsigned char b[1];
} sgc_align;

/* --- static storage ------------------------------------------------------------------------- */
static sgc_align g_arena[SGC_MODEL_ARENA / sizeof(sgc_align)];
static size_t g_arena_used;
static sg_model g_models[SGC_MAX_MODELS];
static char g_stem[SGC_MAX_MODELS][SG_MSG_NAME_BYTES];
static char g_short[SGC_MAX_MODELS][SG_MSG_NAME_BYTES];
static size_t g_n_models;
static sg_model_entry g_entries[2u * SGC_MAX_MODELS];
static size_t g_n_entries;

static const sg_action_type *g_slots[SGC_REG_SLOTS];
static sg_registry g_reg;

static sgc_align g_chain_mem[SGC_CHAIN_BYTES / sizeof(sgc_align)];
static sgc_align g_exec_mem[SGC_EXEC_BYTES / sizeof(sgc_align)];
static size_t g_exec_bytes;
static sg_chain *g_chain;
static sg_executive *g_ex;

static subgoal_chain_request_t g_in;  /* the request being handled */
static subgoal_chain_result_t g_out;  /* the result being published */
static subgoal_action_request_t g_ar; /* the action request being sent */
static unsigned char g_buf[SG_MSG_MAX_BYTES];

static subgoal_chain_result_t g_ring[SGC_RING]; /* the last answered requests' final results */
static size_t g_ring_n, g_ring_next;

static sg_link_step g_ls; /* the running step (after the chain: its last step, finished) */
static int64_t g_step_t0; /* monotonic us: its first transmission */

static double g_overhead_us[SGC_MAX_SAMPLES];
static size_t g_n_overhead;
static double g_chain_overhead[SG_MSG_MAX_ACTIONS];
static size_t g_n_chain_overhead;
static double g_t_out; /* monotonic s: when the last action request went out */

static volatile sig_atomic_t g_stop;

/* Logs that are rate-limited, one limiter per kind. */
enum {
    LK_REJECTED,
    LK_COPY,
    LK_REPEAT,
    LK_RETRANSMIT,
    LK_QUERY,
    LK_PUBLISH,
    LK_MALFORMED_STATUS,
    LK_MALFORMED_STATE,
    LK_STATUS_V, /* + verdict - 1, verdicts other .. mismatch */
    LK_STATE_V = LK_STATUS_V + (SG_LINK_VERDICT_END_ - 1),
    LK_END = LK_STATE_V + (SG_LINK_VERDICT_END_ - 1)
};
static const char *const k_kind_names[LK_END] = {
    "chain_rejected", "chain_copy", "chain_repeat", "retransmission", "query", "publish",
    "malformed_status", "malformed_state",
    "status_other", "status_duplicate", "status_stale", "status_unsent", "status_out_of_order",
    "status_mismatch",
    "state_other", "state_duplicate", "state_stale", "state_unsent", "state_out_of_order",
    "state_mismatch"};
/* JSON keys of the verdicts (sg_link_verdict order) */
static const char *const k_verdict_keys[SG_LINK_VERDICT_END_] = {
    "take", "other", "duplicate", "stale", "unsent", "out_of_order", "mismatch"};
static sg_rate_limit g_rl[LK_END];
/* Answers to bytes that name no request (id 0: not a subgoal message, or too short): a flood of
 * garbage must not become a flood of results. */
static sg_rate_limit g_rl_anon;

enum { CH_STATUS = 0, CH_STATE = 1 };

static struct {
    lcm_t *lc;
    sg_link_config cfg;
    int verbose;
    int32_t max_budget;
    /* the running chain */
    int active;
    int ever;         /* a chain was accepted: g_ls is (or was) its step */
    int64_t id;
    int8_t strategy;
    uint32_t n_steps;
    double t_start;   /* monotonic s */
    /* counters */
    unsigned long chains, succeeded, failed, timed_out, rejected;
    unsigned long cr_received, cr_accepted, cr_malformed, cr_stale, cr_busy, cr_copies, cr_repeats;
    unsigned long cr_unanswered;
    unsigned long verdicts[2][SG_LINK_VERDICT_END_];
    unsigned long malformed[2];
    unsigned long sent, retransmissions, queries, publish_failed, unencodable;
} g;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static double mono_now(void)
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

/* A rate-limited line "sg_controller: ...[ (N similar suppressed)]". */
static void note(int kind, const char *fmt, ...) SGC_PRINTF(2, 3);
static void note(int kind, const char *fmt, ...)
{
    uint32_t suppressed = 0;
    va_list ap;
    if (!sg_rate_limit_allow(&g_rl[kind], mono_us(), &suppressed))
        return;
    fputs("sg_controller: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    if (suppressed)
        fprintf(stderr, " (%u similar suppressed)", (unsigned)suppressed);
    fputc('\n', stderr);
}

static const char *result_word(int8_t status)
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

static const char *status_word(int8_t status)
{
    switch (status) {
    case SUBGOAL_ACTION_STATUS_T_STATUS_ACCEPTED: return "ACCEPTED";
    case SUBGOAL_ACTION_STATUS_T_STATUS_RUNNING: return "RUNNING";
    case SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED: return "SUCCEEDED";
    case SUBGOAL_ACTION_STATUS_T_STATUS_FAILED: return "FAILED";
    default: return "?";
    }
}

static const char *strategy_word(int8_t s)
{
    return s == SUBGOAL_CHAIN_REQUEST_T_STRATEGY_DEFAULT  ? "default"
           : s == SUBGOAL_CHAIN_REQUEST_T_STRATEGY_GREEDY ? "greedy"
                                                          : "refined";
}

/* --- models ----------------------------------------------------------------------------------- */

static int cmp_names(const void *a, const void *b)
{
    return strcmp((const char *)a, (const char *)b);
}

static int load_one(const char *dir, const char *file)
{
    char path[SGC_PATH];
    size_t len = strlen(file), got;
    FILE *f;
    long size;
    unsigned char *dst;
    sg_model *m = &g_models[g_n_models];
    sg_status st;
    const char *dash;
    if (g_n_models >= SGC_MAX_MODELS) {
        fprintf(stderr, "sg_controller: more than %u model tables in %s\n",
                (unsigned)SGC_MAX_MODELS, dir);
        return -1;
    }
    if (len - 5u >= SG_MSG_NAME_BYTES) {
        fprintf(stderr, "sg_controller: %s/%s: name longer than %u characters\n", dir, file,
                (unsigned)SG_MSG_NAME_BYTES - 1u);
        return -1;
    }
    if ((size_t)snprintf(path, sizeof path, "%s/%s", dir, file) >= sizeof path) {
        fprintf(stderr, "sg_controller: path too long: %s/%s\n", dir, file);
        return -1;
    }
    f = fopen(path, "rb");
    if (!f || fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fprintf(stderr, "sg_controller: %s: %s\n", path, strerror(errno));
        if (f)
            fclose(f);
        return -1;
    }
    g_arena_used = (g_arena_used + 15u) & ~(size_t)15u;
    if ((size_t)size > sizeof g_arena - g_arena_used) {
        fprintf(stderr, "sg_controller: %s: the model tables exceed the %u-byte arena\n", path,
                (unsigned)sizeof g_arena);
        fclose(f);
        return -1;
    }
    dst = (unsigned char *)g_arena + g_arena_used;
    got = fread(dst, 1, (size_t)size, f);
    fclose(f);
    if (got != (size_t)size) {
        fprintf(stderr, "sg_controller: %s: short read\n", path);
        return -1;
    }
    st = sg_model_view(dst, (size_t)size, m);
    if (st != SG_OK) {
        fprintf(stderr, "sg_controller: %s: not a valid model table: %s (%s)\n", path,
                sg_status_name(st), sg_strerror(st));
        return -1;
    }
    g_arena_used += (size_t)size;
    memcpy(g_stem[g_n_models], file, len - 5u);
    g_stem[g_n_models][len - 5u] = '\0';
    dash = strrchr(g_stem[g_n_models], '-');
    {
        const char *src = m->name[0] ? m->name : dash ? dash + 1 : g_stem[g_n_models];
        size_t n = strlen(src);
        if (n >= SG_MSG_NAME_BYTES)
            n = SG_MSG_NAME_BYTES - 1u; /* a longer header name cannot name a request's model */
        memcpy(g_short[g_n_models], src, n);
        g_short[g_n_models][n] = '\0';
    }
    ++g_n_models;
    return 0;
}

/* Loads the .sgmt files of dir (only those named W-... with a world), in name order. */
static int load_models(const char *dir, const char *world)
{
    static char names[SGC_MAX_MODELS][256];
    size_t n = 0, i, j;
    DIR *d = opendir(dir);
    struct dirent *e;
    if (!d) {
        fprintf(stderr, "sg_controller: --models %s: %s\n", dir, strerror(errno));
        return -1;
    }
    while ((e = readdir(d)) != NULL) {
        size_t len = strlen(e->d_name);
        if (len <= 5u || strcmp(e->d_name + len - 5u, ".sgmt") != 0 || len >= sizeof names[0])
            continue;
        if (world && (strncmp(e->d_name, world, strlen(world)) != 0 ||
                      e->d_name[strlen(world)] != '-'))
            continue;
        if (n >= SGC_MAX_MODELS) {
            fprintf(stderr, "sg_controller: more than %u model tables in %s\n",
                    (unsigned)SGC_MAX_MODELS, dir);
            closedir(d);
            return -1;
        }
        memcpy(names[n++], e->d_name, len + 1u);
    }
    closedir(d);
    qsort(names, n, sizeof names[0], cmp_names);
    for (i = 0; i < n; ++i)
        if (load_one(dir, names[i]) != 0)
            return -1;
    /* the registry of names: stems always, type names when unambiguous */
    for (i = 0; i < g_n_models; ++i) {
        g_entries[g_n_entries].name = g_stem[i];
        g_entries[g_n_entries++].model = &g_models[i];
    }
    for (i = 0; i < g_n_models; ++i) {
        int clash = 0;
        for (j = 0; j < g_n_models; ++j)
            if (j != i && strcmp(g_short[i], g_short[j]) == 0)
                clash = 1;
        for (j = 0; j < g_n_models; ++j)
            if (strcmp(g_short[i], g_stem[j]) == 0)
                clash = 1;
        if (clash) {
            fprintf(stderr, "sg_controller: model %s: type name %s is ambiguous; requests must name "
                            "the model (or use --world)\n", g_stem[i], g_short[i]);
            continue;
        }
        g_entries[g_n_entries].name = g_short[i];
        g_entries[g_n_entries++].model = &g_models[i];
    }
    for (i = 0; i < g_n_models; ++i)
        fprintf(stderr, "sg_controller: model %s (%s): %u features, %u leaves\n", g_stem[i],
                g_short[i], (unsigned)g_models[i].n_features, (unsigned)g_models[i].n_leaves);
    return 0;
}

/* --- chain results ---------------------------------------------------------------------------- */

/* Replaces a result that cannot be encoded by one that can: the same id, status RUNNING (for
 * progress) or FAILED (for a final result), no steps, the reason in error_text. */
static void fallback_result(subgoal_chain_result_t *res, sg_status why, const sg_msg_error *err,
                            const char *what)
{
    char text[SGC_TEXT];
    int64_t id = res->request_id;
    int8_t strategy = res->strategy, status = res->status;
    if (err && err->field && err->field[0] && err->index >= 0)
        snprintf(text, sizeof text, "%s: %s %s[%d]", what, sg_status_name(why), err->field,
                 (int)err->index);
    else if (err && err->field && err->field[0])
        snprintf(text, sizeof text, "%s: %s %s", what, sg_status_name(why), err->field);
    else
        snprintf(text, sizeof text, "%s: %s", what, sg_status_name(why));
    sg_msg_init_chain_result(res);
    res->utime = epoch_utime();
    res->request_id = id;
    res->strategy = strategy >= SUBGOAL_CHAIN_REQUEST_T_STRATEGY_DEFAULT &&
                            strategy <= SUBGOAL_CHAIN_REQUEST_T_STRATEGY_REFINED
                        ? strategy : SUBGOAL_CHAIN_REQUEST_T_STRATEGY_DEFAULT;
    res->status = status == SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING
                      ? SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING
                      : SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED;
    res->error_code = (int32_t)why;
    sg_msg_set_text(res->error_text, SG_MSG_TEXT_BYTES, text);
    ++g.unencodable;
    fprintf(stderr, "sg_controller: chain %lld: %s; published as %s\n", (long long)id, text,
            result_word(res->status));
}

/* Stamps, encodes and publishes a result (a result that cannot be encoded is replaced by one
 * that can, so there is always an answer). */
static void publish_result(subgoal_chain_result_t *res)
{
    size_t len = 0;
    sg_msg_error err;
    sg_status st;
    res->utime = epoch_utime();
    st = sg_msg_check_chain_result(res, &err);
    if (st == SG_OK)
        st = sg_msg_encode_chain_result(res, g_buf, sizeof g_buf, &len);
    if (st != SG_OK) {
        fallback_result(res, st, &err, "result not encodable");
        if ((st = sg_msg_encode_chain_result(res, g_buf, sizeof g_buf, &len)) != SG_OK) {
            fprintf(stderr, "sg_controller: chain %lld: no result can be encoded: %s\n",
                    (long long)res->request_id, sg_status_name(st));
            return;
        }
    }
    if (lcm_publish(g.lc, SG_CHANNEL_CHAIN_RESULT, g_buf, (unsigned)len) != 0) {
        ++g.publish_failed;
        note(LK_PUBLISH, "chain %lld: publishing the result failed", (long long)res->request_id);
    }
}

static subgoal_chain_result_t *ring_find(int64_t id)
{
    size_t i;
    for (i = 0; i < g_ring_n; ++i)
        if (g_ring[i].request_id == id)
            return &g_ring[i];
    return NULL;
}

/* Remembers a final answer (id 0 is no request's: never). */
static void ring_add(const subgoal_chain_result_t *res)
{
    subgoal_chain_result_t *slot;
    if (res->request_id == 0)
        return;
    slot = ring_find(res->request_id);
    if (!slot) {
        slot = &g_ring[g_ring_next];
        g_ring_next = (g_ring_next + 1u) % SGC_RING;
        if (g_ring_n < SGC_RING)
            ++g_ring_n;
    }
    *slot = *res;
}

static void reject(int64_t id, sg_status st, const sg_msg_error *err, const char *text,
                   const char *why)
{
    sg_msg_result_reject(id, epoch_utime(), st, err, &g_out);
    if (text)
        sg_msg_set_text(g_out.error_text, SG_MSG_TEXT_BYTES, text);
    ++g.rejected;
    note(LK_REJECTED, "chain request %lld rejected: %s (%s)%s%s", (long long)id,
         (const char *)g_out.error_text, sg_strerror(st), why ? ": " : "", why ? why : "");
    publish_result(&g_out);
    ring_add(&g_out);
}

/* The running chain's result so far (STATUS_RUNNING). */
static void publish_running(void)
{
    sg_status st = sg_msg_exec_result(g_ex, g.id, g.strategy, epoch_utime(), NULL, &g_out);
    if (st != SG_OK) {
        g_out.request_id = g.id;
        g_out.strategy = g.strategy;
        g_out.status = SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING;
        fallback_result(&g_out, st, NULL, "progress not available");
    }
    publish_result(&g_out);
}

static double median(double *v, size_t n)
{
    size_t i, j;
    for (i = 1; i < n; ++i) { /* insertion sort: n <= 16 per chain */
        double t = v[i];
        for (j = i; j > 0 && v[j - 1] > t; --j)
            v[j] = v[j - 1];
        v[j] = t;
    }
    return n == 0 ? 0.0 : (n % 2u) ? v[n / 2u] : 0.5 * (v[n / 2u - 1u] + v[n / 2u]);
}

/* The executive's chain has ended: publish, remember and log its final result. text: the
 * result's error_text (NULL: sg_msg_exec_result composes it from the code). */
static void end_chain(const char *text)
{
    sg_status st = sg_msg_exec_result(g_ex, g.id, g.strategy, epoch_utime(), text, &g_out);
    if (st != SG_OK) {
        g_out.request_id = g.id;
        g_out.strategy = g.strategy;
        g_out.status = SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED;
        fallback_result(&g_out, st, NULL, "result not available");
    }
    if (g_out.status == SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING) { /* cannot happen: DONE */
        g_out.status = SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED;
        fallback_result(&g_out, SG_E_EXEC_PHASE, NULL, "chain not ended");
    }
    publish_result(&g_out);
    ring_add(&g_out);
    g.active = 0;
    g_ls.finished = 1; /* late messages of its last step are duplicates, never taken */
    ++g.chains;
    if (g_out.status == SUBGOAL_CHAIN_RESULT_T_STATUS_SUCCEEDED)
        ++g.succeeded;
    else if (g_out.status == SUBGOAL_CHAIN_RESULT_T_STATUS_TIMEOUT)
        ++g.timed_out;
    else
        ++g.failed;
    fprintf(stderr, "sg_controller: chain %lld %s: %d steps, predicted %.3f s, executed %.3f s, "
                    "loop overhead median %.0f us over %u transitions%s%s\n",
            (long long)g.id, result_word(g_out.status), (int)g_out.n_steps,
            g_out.predicted_total, g_out.executed_total,
            median(g_chain_overhead, g_n_chain_overhead), (unsigned)g_n_chain_overhead,
            g_out.error_text[0] ? ": " : "", (const char *)g_out.error_text);
}

/* Ends the running chain from outside (TIMEOUT, or ABORTED: published as FAILED). */
static void abort_chain(sg_exec_end end, sg_status code, const char *text)
{
    sg_status st = sg_exec_abort(g_ex, end, code);
    if (st != SG_OK)
        fprintf(stderr, "sg_controller: chain %lld: sg_exec_abort: %s\n", (long long)g.id,
                sg_status_name(st));
    end_chain(text);
}

/* --- action requests ------------------------------------------------------------------------ */

/* Sends the current step's request as attempt g_ls.attempts. 0, or -1 if the chain ended. */
static int transmit(int64_t now_us)
{
    size_t len = 0;
    int32_t attempt = g_ls.attempts;
    sg_status st = sg_msg_exec_action_request(g_ex, g.id, attempt, epoch_utime(), &g_ar);
    if (st == SG_OK)
        st = sg_msg_encode_action_request(&g_ar, g_buf, sizeof g_buf, &len);
    if (st != SG_OK) {
        char text[SGC_TEXT];
        snprintf(text, sizeof text, "action request of step %d: %s", (int)g_ls.step + 1,
                 sg_status_name(st));
        abort_chain(SG_EXEC_ABORTED, st, text);
        return -1;
    }
    if (lcm_publish(g.lc, SG_CHANNEL_ACTION_REQUEST, g_buf, (unsigned)len) != 0) {
        ++g.publish_failed; /* the link's retransmission covers it */
        note(LK_PUBLISH, "chain %lld step %d: publishing attempt %d failed", (long long)g.id,
             (int)g_ls.step + 1, (int)attempt);
    }
    g_t_out = mono_now();
    sg_link_step_sent(&g_ls, &g.cfg, now_us);
    ++g.sent;
    if (attempt > 0 && g_ls.acked) {
        ++g.queries;
        note(LK_QUERY, "chain %lld step %d: attempt %d sent as a query (acknowledged, then "
                       "silent for %.0f ms)", (long long)g.id, (int)g_ls.step + 1, (int)attempt,
             (double)(now_us - g_ls.life_us) / 1000.0);
    } else if (attempt > 0) {
        ++g.retransmissions;
        note(LK_RETRANSMIT, "chain %lld step %d: attempt %d sent (not acknowledged %.0f ms after "
                            "the first)", (long long)g.id, (int)g_ls.step + 1, (int)attempt,
             (double)(now_us - g_step_t0) / 1000.0);
    }
    return 0;
}

/* Starts the link of the executive's current step and sends its first request. */
static int begin_step(void)
{
    uint32_t k = 0;
    int64_t now = mono_us();
    sg_exec_current(g_ex, NULL, &k);
    sg_link_step_begin(&g_ls, &g.cfg, g.id, (int32_t)k, now);
    g_step_t0 = now;
    return transmit(now);
}

static void log_step_sent(void)
{
    sg_exec_step s;
    uint32_t k = 0;
    if (sg_exec_current(g_ex, &s, &k) != SG_OK)
        return;
    fprintf(stderr, "sg_controller: chain %lld step %u/%u sent: %s, predicted %.3f s, "
                    "%u evaluations\n", (long long)g.id, (unsigned)k + 1u, (unsigned)g.n_steps,
            s.type->name, s.predicted, (unsigned)s.evaluations);
}

/* --- chain requests --------------------------------------------------------------------------- */

static void start_chain(void)
{
    sg_refine_options o;
    sg_msg_error err;
    int64_t id = g_in.request_id;
    sg_status st = sg_msg_build_chain(&g_in, &g_reg, g_entries, g_n_entries, g_chain, &err);
    if (st != SG_OK) {
        reject(id, st, &err, NULL, st == SG_E_NO_MODEL ? "no model table of that name" : NULL);
        return;
    }
    sg_msg_refine_options(&g_in, &o);
    /* from here on, messages of this chain's first step are classified against it */
    sg_link_step_begin(&g_ls, &g.cfg, id, 0, mono_us());
    st = sg_exec_start(g_ex, g_chain, &o);
    if (st != SG_OK) {
        reject(id, st, NULL, NULL, "the executive cannot start the chain");
        return;
    }
    g.active = 1;
    g.ever = 1;
    g.id = id;
    g.strategy = g_in.strategy;
    g.n_steps = (uint32_t)g_in.n_actions;
    g.t_start = mono_now();
    g_n_chain_overhead = 0;
    ++g.cr_accepted;
    fprintf(stderr, "sg_controller: chain %lld accepted: %d actions, %u free, strategy %s, "
                    "horizon %d, budget %d, seed %lld\n", (long long)id, (int)g_in.n_actions,
            (unsigned)sg_chain_n_free(g_chain), strategy_word(g_in.strategy), (int)g_in.horizon,
            (int)g_in.eval_budget, (long long)g_in.seed);
    if (sg_exec_phase_of(g_ex) != SG_EXEC_READY) { /* the first refinement failed */
        end_chain(NULL);
        return;
    }
    if (begin_step() != 0)
        return;
    publish_running();
    log_step_sent();
}

static void on_chain_request(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    sg_msg_error err;
    sg_status st;
    int64_t id = 0, now_utime = epoch_utime();
    const subgoal_chain_result_t *old;
    (void)channel;
    (void)user;
    ++g.cr_received;
    if (sg_msg_peek_request_id(rbuf->data, rbuf->data_size, &id) != SG_OK)
        id = 0;
    if (g.active && id == g.id) { /* a copy of the running chain's request */
        ++g.cr_copies;
        publish_running();
        note(LK_COPY, "chain request %lld: a copy of the running chain (step %d); RUNNING result "
                      "published", (long long)id, (int)g_ls.step + 1);
        return;
    }
    if (id != 0 && (old = ring_find(id)) != NULL) { /* answered before */
        ++g.cr_repeats;
        g_out = *old;
        publish_result(&g_out); /* re-stamped */
        note(LK_REPEAT, "chain request %lld: answered before; its final result (%s) published "
                        "again", (long long)id, result_word(old->status));
        return;
    }
    st = sg_msg_decode_chain_request(rbuf->data, rbuf->data_size, &g_reg, &g_in, &err);
    if (st != SG_OK) {
        ++g.cr_malformed;
        if (id == 0 && !sg_rate_limit_allow(&g_rl_anon, mono_us(), NULL)) {
            ++g.cr_unanswered;
            return;
        }
        reject(id, st, &err, NULL, NULL);
        return;
    }
    if (!sg_link_fresh(&g.cfg, g_in.utime, now_utime)) {
        char why[SGC_TEXT];
        sg_msg_error e;
        e.status = SG_E_MSG_STALE;
        e.field = "utime";
        e.index = -1;
        e.sub = -1;
        ++g.cr_stale;
        snprintf(why, sizeof why, "utime %.3f s from the local clock (--max-age %.1f s)",
                 ((double)g_in.utime - (double)now_utime) * 1e-6,
                 (double)g.cfg.max_age_us * 1e-6);
        reject(id, SG_E_MSG_STALE, &e, NULL, why);
        return;
    }
    if (id == 0) { /* 0 means "no chain" in states and in the executor's bookkeeping */
        sg_msg_error e;
        e.status = SG_E_MSG_INVALID;
        e.field = "request_id";
        e.index = -1;
        e.sub = -1;
        reject(id, SG_E_MSG_INVALID, &e, NULL, "request id 0 is reserved");
        return;
    }
    if (g.active) {
        char text[SGC_TEXT];
        ++g.cr_busy;
        snprintf(text, sizeof text, "SG_E_CAPACITY busy with chain %lld", (long long)g.id);
        reject(id, SG_E_CAPACITY, NULL, text, "one chain at a time; the running chain goes on");
        return;
    }
    if (g_in.eval_budget > g.max_budget) {
        char why[SGC_TEXT];
        sg_msg_error e;
        e.status = SG_E_MSG_INVALID;
        e.field = "eval_budget";
        e.index = -1;
        e.sub = -1;
        snprintf(why, sizeof why, "%d evaluations per refinement, above --max-budget %d",
                 (int)g_in.eval_budget, (int)g.max_budget);
        reject(id, SG_E_MSG_INVALID, &e, NULL, why);
        return;
    }
    start_chain();
}

/* --- statuses and states ---------------------------------------------------------------------- */

/* Before any chain there is no step: everything fresh is another's. */
static sg_link_verdict no_step_verdict(int64_t utime, int64_t now_utime)
{
    return sg_link_fresh(&g.cfg, utime, now_utime) ? SG_LINK_OTHER : SG_LINK_STALE;
}

static void log_status_verdict(sg_link_verdict v, const subgoal_action_status_t *m,
                               int64_t now_utime)
{
    char detail[SGC_TEXT];
    if (v == SG_LINK_OTHER && !g.verbose)
        return; /* the normal traffic of other steps and chains */
    detail[0] = '\0';
    if (v == SG_LINK_STALE)
        snprintf(detail, sizeof detail, ", utime %.3f s from the local clock",
                 ((double)m->utime - (double)now_utime) * 1e-6);
    else if (v == SG_LINK_UNSENT)
        snprintf(detail, sizeof detail, ", %d attempts sent", (int)g_ls.attempts);
    else if (v == SG_LINK_MISMATCH)
        snprintf(detail, sizeof detail, ", its state is of request %lld step %d",
                 (long long)m->state.request_id, (int)m->state.step + 1);
    else if (v == SG_LINK_OUT_OF_ORDER)
        snprintf(detail, sizeof detail, ", state seq %lld older than %lld",
                 (long long)m->state.seq, (long long)g_ls.last_seq);
    note(LK_STATUS_V + (int)v - 1, "action status ignored (%s): request %lld step %d attempt %d "
                                   "%s%s", sg_link_verdict_name(v), (long long)m->request_id,
         (int)m->step + 1, (int)m->attempt, status_word(m->status), detail);
}

static void log_state_verdict(sg_link_verdict v, const subgoal_robot_state_t *m,
                              int64_t now_utime)
{
    char detail[SGC_TEXT];
    if (v == SG_LINK_OTHER && !g.verbose)
        return; /* states between actions (request 0) and of other steps */
    detail[0] = '\0';
    if (v == SG_LINK_STALE)
        snprintf(detail, sizeof detail, ", utime %.3f s from the local clock",
                 ((double)m->utime - (double)now_utime) * 1e-6);
    else if (v == SG_LINK_OUT_OF_ORDER)
        snprintf(detail, sizeof detail, ", not above %lld", (long long)g_ls.last_seq);
    note(LK_STATE_V + (int)v - 1, "state ignored (%s): request %lld step %d seq %lld%s",
         sg_link_verdict_name(v), (long long)m->request_id, (int)m->step + 1, (long long)m->seq,
         detail);
}

/* The taken final status of the running step: report it, then send the next step at once. */
static void take_final(const subgoal_action_status_t *m, double t0)
{
    sg_state state;
    sg_step_report rep;
    sg_exec_step info;
    sg_exec_summary sum;
    char reason[SG_MSG_TEXT_BYTES], text[SGC_TEXT];
    uint32_t k = (uint32_t)g_ls.step;
    int32_t attempts = g_ls.attempts;
    int failed = m->status == SUBGOAL_ACTION_STATUS_T_STATUS_FAILED;
    sg_status st;
    if (sg_msg_get_name(m->reason_text, SG_MSG_TEXT_BYTES, reason, sizeof reason) != SG_OK)
        reason[0] = '\0';
    sg_msg_state_of(&m->state, &state);
    rep.step = k;
    rep.succeeded = !failed;
    rep.duration = m->duration;
    rep.state = &state;
    st = sg_exec_report(g_ex, &rep);
    if (st != SG_OK) {
        snprintf(text, sizeof text, "report of step %u: %s", (unsigned)k + 1u,
                 sg_status_name(st));
        abort_chain(SG_EXEC_ABORTED, st, text);
        return;
    }
    if (sg_exec_phase_of(g_ex) == SG_EXEC_READY) {
        if (begin_step() != 0) /* the next request goes out first: the overhead ends here */
            return;
        {
            double us = (g_t_out - t0) * 1e6;
            if (g_n_overhead < SGC_MAX_SAMPLES)
                g_overhead_us[g_n_overhead++] = us;
            if (g_n_chain_overhead < SG_MSG_MAX_ACTIONS)
                g_chain_overhead[g_n_chain_overhead++] = us;
        }
        publish_running();
    }
    if (sg_exec_step_info(g_ex, k, &info) == SG_OK)
        fprintf(stderr, "sg_controller: chain %lld step %u/%u %s: executed %.3f s, predicted "
                        "%.3f s, %u ids bound (%u clamped), attempts %d%s%s\n",
                (long long)g.id, (unsigned)k + 1u, (unsigned)g.n_steps,
                failed ? "failed" : "succeeded", m->duration, info.predicted,
                (unsigned)info.n_bound, (unsigned)info.n_clamped, (int)attempts,
                failed ? ": " : "", failed ? reason : "");
    if (sg_exec_phase_of(g_ex) == SG_EXEC_READY) {
        log_step_sent();
        return;
    }
    if (sg_exec_get_summary(g_ex, &sum) == SG_OK && sum.end == SG_EXEC_FAILED &&
        sum.code == SG_OK) { /* the executor said so */
        snprintf(text, sizeof text, "step %d failed (reason %d): %s", (int)sum.failed_step + 1,
                 (int)m->reason, reason);
        end_chain(text);
        return;
    }
    end_chain(NULL);
}

static void on_status(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    double t0 = mono_now();
    subgoal_action_status_t m;
    sg_msg_error err;
    sg_link_verdict v;
    int64_t now_utime;
    (void)channel;
    (void)user;
    if (sg_msg_decode_action_status(rbuf->data, rbuf->data_size, &m, &err) != SG_OK) {
        ++g.malformed[CH_STATUS];
        note(LK_MALFORMED_STATUS, "malformed action status ignored: %s%s%s",
             sg_status_name(err.status), err.field && err.field[0] ? " field " : "",
             err.field ? err.field : "");
        return;
    }
    now_utime = epoch_utime();
    v = g.ever ? sg_link_step_status(&g_ls, &g.cfg, &m, mono_us(), now_utime)
               : no_step_verdict(m.utime, now_utime);
    ++g.verdicts[CH_STATUS][v];
    if (v != SG_LINK_TAKE) {
        log_status_verdict(v, &m, now_utime);
        return;
    }
    if (m.status == SUBGOAL_ACTION_STATUS_T_STATUS_ACCEPTED ||
        m.status == SUBGOAL_ACTION_STATUS_T_STATUS_RUNNING) {
        if (g.verbose)
            fprintf(stderr, "sg_controller: chain %lld step %d: %s (attempt %d), %.3f s\n",
                    (long long)m.request_id, (int)m.step + 1, status_word(m.status),
                    (int)m.attempt, m.duration);
        return;
    }
    take_final(&m, t0);
}

static void on_state(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    subgoal_robot_state_t m;
    sg_msg_error err;
    sg_link_verdict v;
    int64_t now_utime;
    (void)channel;
    (void)user;
    if (sg_msg_decode_robot_state(rbuf->data, rbuf->data_size, &m, &err) != SG_OK) {
        ++g.malformed[CH_STATE];
        note(LK_MALFORMED_STATE, "malformed robot state ignored: %s%s%s",
             sg_status_name(err.status), err.field && err.field[0] ? " field " : "",
             err.field ? err.field : "");
        return;
    }
    now_utime = epoch_utime();
    v = g.ever ? sg_link_step_state(&g_ls, &g.cfg, &m, mono_us(), now_utime)
               : no_step_verdict(m.utime, now_utime);
    ++g.verdicts[CH_STATE][v];
    if (v != SG_LINK_TAKE)
        log_state_verdict(v, &m, now_utime);
}

/* --- main --------------------------------------------------------------------------------------- */

/* Statuses and states not acted on: malformed ones and every verdict but take, except states
 * of other steps (the stream between actions and of other chains is normal traffic). */
static unsigned long ignored_count(void)
{
    unsigned long n = g.malformed[CH_STATUS] + g.malformed[CH_STATE];
    int v;
    for (v = 1; v < SG_LINK_VERDICT_END_; ++v) {
        n += g.verdicts[CH_STATUS][v];
        if (v != SG_LINK_OTHER)
            n += g.verdicts[CH_STATE][v];
    }
    return n;
}

static unsigned long suppressed_count(void)
{
    unsigned long n = 0;
    int k;
    for (k = 0; k < LK_END; ++k)
        n += (unsigned long)g_rl[k].total_suppressed;
    return n;
}

static void write_verdicts(FILE *f, int ch)
{
    int v;
    fputc('{', f);
    for (v = 0; v < SG_LINK_VERDICT_END_; ++v)
        fprintf(f, "\"%s\": %lu, ", k_verdict_keys[v], g.verdicts[ch][v]);
    fprintf(f, "\"malformed\": %lu}", g.malformed[ch]);
}

static void write_stats(const char *path)
{
    FILE *f = fopen(path, "w");
    size_t i;
    int v, k, first = 1;
    if (!f) {
        fprintf(stderr, "sg_controller: --stats %s: %s\n", path, strerror(errno));
        return;
    }
    fprintf(f, "{\"chains\": %lu, \"rejected\": %lu, \"ignored\": %lu,\n", g.chains, g.rejected,
            ignored_count());
    fprintf(f, " \"succeeded\": %lu, \"failed\": %lu, \"timed_out\": %lu,\n", g.succeeded,
            g.failed, g.timed_out);
    fprintf(f, " \"chain_requests\": {\"received\": %lu, \"accepted\": %lu, \"malformed\": %lu, "
               "\"stale\": %lu, \"busy\": %lu, \"copies\": %lu, \"repeats\": %lu, "
               "\"unanswered\": %lu},\n",
            g.cr_received, g.cr_accepted, g.cr_malformed, g.cr_stale, g.cr_busy, g.cr_copies,
            g.cr_repeats, g.cr_unanswered);
    fputc(' ', f);
    for (v = 1; v < SG_LINK_VERDICT_END_; ++v)
        fprintf(f, "\"%s\": %lu, ", k_verdict_keys[v],
                g.verdicts[CH_STATUS][v] + g.verdicts[CH_STATE][v]);
    fprintf(f, "\"malformed\": %lu,\n \"status\": ", g.malformed[CH_STATUS] + g.malformed[CH_STATE]);
    write_verdicts(f, CH_STATUS);
    fputs(",\n \"state\": ", f);
    write_verdicts(f, CH_STATE);
    fprintf(f, ",\n \"requests_sent\": %lu, \"retransmissions\": %lu, \"queries\": %lu, "
               "\"publish_failed\": %lu, \"unencodable\": %lu,\n",
            g.sent, g.retransmissions, g.queries, g.publish_failed, g.unencodable);
    fprintf(f, " \"suppressed\": %lu, \"suppressed_by_kind\": {", suppressed_count());
    for (k = 0; k < LK_END; ++k) {
        if (g_rl[k].total_suppressed == 0)
            continue;
        fprintf(f, "%s\"%s\": %lu", first ? "" : ", ", k_kind_names[k],
                (unsigned long)g_rl[k].total_suppressed);
        first = 0;
    }
    fprintf(f, "},\n \"config\": {\"retry_ms\": %.3f, \"retry_max_ms\": %.3f, \"query_ms\": %.3f, "
               "\"timeout_s\": %.3f, \"max_age_s\": %.3f, \"max_budget\": %d},\n",
            (double)g.cfg.retry_us * 1e-3, (double)g.cfg.retry_max_us * 1e-3,
            (double)g.cfg.query_us * 1e-3, (double)g.cfg.timeout_us * 1e-6,
            (double)g.cfg.max_age_us * 1e-6, (int)g.max_budget);
    fputs(" \"overhead_us\": [", f);
    for (i = 0; i < g_n_overhead; ++i)
        fprintf(f, "%s%.3f", i ? ", " : "", g_overhead_us[i]);
    fprintf(f, "]}\n");
    fclose(f);
}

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

int main(int argc, char **argv)
{
    const char *url = NULL, *dir = NULL, *world = NULL, *stats = NULL;
    double timeout = 30.0, max_age = 10.0, retry_ms = 100.0, retry_max_ms = -1.0, query_ms = 300.0;
    double budget = SGC_DEFAULT_MAX_BUDGET;
    sg_refine_options o;
    size_t need;
    sg_status st;
    struct sigaction sa;
    int i, k, rc = 0;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i];
        int bad = 0;
        if (strcmp(a, "--lcm-url") == 0 && i + 1 < argc)
            url = argv[++i];
        else if (strcmp(a, "--models") == 0 && i + 1 < argc)
            dir = argv[++i];
        else if (strcmp(a, "--world") == 0 && i + 1 < argc)
            world = argv[++i];
        else if (strcmp(a, "--timeout") == 0 && i + 1 < argc)
            bad = parse_num(argv[++i], 1e-3, 1e6, &timeout);
        else if (strcmp(a, "--max-age") == 0 && i + 1 < argc)
            bad = parse_num(argv[++i], 1e-3, 1e9, &max_age);
        else if (strcmp(a, "--retry-ms") == 0 && i + 1 < argc)
            bad = parse_num(argv[++i], 1.0, 1e6, &retry_ms);
        else if (strcmp(a, "--retry-max-ms") == 0 && i + 1 < argc)
            bad = parse_num(argv[++i], 1.0, 1e6, &retry_max_ms);
        else if (strcmp(a, "--query-ms") == 0 && i + 1 < argc)
            bad = parse_num(argv[++i], 1.0, 1e6, &query_ms);
        else if (strcmp(a, "--max-budget") == 0 && i + 1 < argc)
            bad = parse_num(argv[++i], 1.0, 2147483647.0, &budget);
        else if (strcmp(a, "--stats") == 0 && i + 1 < argc)
            stats = argv[++i];
        else if (strcmp(a, "--verbose") == 0)
            g.verbose = 1;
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
    if (!dir) {
        fprintf(stderr, "sg_controller: --models DIR is required\n");
        usage(stderr);
        return 2;
    }
    if (retry_max_ms < 0.0)
        retry_max_ms = retry_ms > 1000.0 ? retry_ms : 1000.0;
    if (retry_max_ms < retry_ms) {
        fprintf(stderr, "sg_controller: --retry-max-ms must be at least --retry-ms\n");
        return 2;
    }
    sg_link_defaults(&g.cfg);
    g.cfg.retry_us = (int64_t)(retry_ms * 1e3);
    g.cfg.retry_max_us = (int64_t)(retry_max_ms * 1e3);
    g.cfg.query_us = (int64_t)(query_ms * 1e3);
    g.cfg.timeout_us = (int64_t)(timeout * 1e6);
    g.cfg.max_age_us = (int64_t)(max_age * 1e6);
    g.max_budget = (int32_t)budget;
    for (k = 0; k < LK_END; ++k)
        sg_rate_limit_init(&g_rl[k], SGC_LOG_WINDOW_US, SGC_LOG_BURST);
    sg_rate_limit_init(&g_rl_anon, SGC_LOG_WINDOW_US, SGC_LOG_BURST);

    /* static storage must hold the largest chain a message can carry, and its executive */
    need = sg_chain_size(SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS);
    st = sg_chain_init(g_chain_mem, sizeof g_chain_mem, SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS,
                       &g_chain);
    if (st != SG_OK) {
        fprintf(stderr, "sg_controller: chain of %u bytes: %s\n", (unsigned)need, sg_strerror(st));
        return 1;
    }
    sg_msg_refine_options(NULL, &o); /* what a request may change does not size the workspace */
    g_exec_bytes = sg_exec_size(SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS, &o);
    if (g_exec_bytes == 0 || g_exec_bytes > sizeof g_exec_mem ||
        (st = sg_exec_init(g_exec_mem, sizeof g_exec_mem, SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS, &o,
                           &g_ex)) != SG_OK) {
        fprintf(stderr, "sg_controller: the executive needs %u bytes; %u are reserved\n",
                (unsigned)g_exec_bytes, (unsigned)sizeof g_exec_mem);
        return 1;
    }
    if (sg_registry_init(&g_reg, g_slots, SGC_REG_SLOTS) != SG_OK ||
        sg_registry_add_builtins(&g_reg) != SG_OK) {
        fprintf(stderr, "sg_controller: action registry\n");
        return 1;
    }
    if (load_models(dir, world) != 0)
        return 1;
    if (g_n_models == 0)
        fprintf(stderr, "sg_controller: warning: no model tables in %s; every chain request will "
                        "be rejected (SG_E_NO_MODEL)\n", dir);
    g.lc = lcm_create(url);
    if (!g.lc) {
        fprintf(stderr, "sg_controller: cannot open LCM at %s\n", url ? url : "(default URL)");
        return 1;
    }
    lcm_subscribe(g.lc, SG_CHANNEL_CHAIN_REQUEST, on_chain_request, NULL);
    lcm_subscription_set_queue_capacity(
        lcm_subscribe(g.lc, SG_CHANNEL_ACTION_STATUS, on_status, NULL), 256);
    lcm_subscribe(g.lc, SG_CHANNEL_STATE, on_state, NULL);
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    fprintf(stderr, "sg_controller: %u models, chain %u bytes, executive %u bytes, timeout %.1f s, "
                    "retry %.0f-%.0f ms, query %.0f ms, max age %.1f s, on %s\n",
            (unsigned)g_n_models, (unsigned)need, (unsigned)g_exec_bytes, timeout, retry_ms,
            retry_max_ms, query_ms, max_age, url ? url : "default");
    while (!g_stop) {
        int fd = lcm_get_fileno(g.lc), r;
        fd_set fds;
        struct timeval tv;
        int64_t now = mono_us(), wait = SGC_MAX_WAIT_US;
        if (g.active) {
            if (sg_link_step_expired(&g_ls, &g.cfg, now)) {
                char text[SGC_TEXT];
                if (g_ls.acked)
                    snprintf(text, sizeof text, "no sign of life of step %d for %.1f s",
                             (int)g_ls.step + 1, timeout);
                else
                    snprintf(text, sizeof text, "no answer for step %d within %.1f s",
                             (int)g_ls.step + 1, timeout);
                abort_chain(SG_EXEC_TIMEOUT, SG_OK, text);
                continue;
            }
            if (sg_link_step_due(&g_ls, now) && transmit(now) != 0)
                continue;
            if (g.active) {
                int64_t due = g_ls.next_us - now;
                int64_t expiry = g_ls.life_us + g.cfg.timeout_us - now;
                if (due < wait)
                    wait = due;
                if (expiry < wait)
                    wait = expiry;
                if (wait < 0)
                    wait = 0;
            }
        }
        FD_ZERO(&fds);
        FD_SET(fd, &fds);
        tv.tv_sec = (time_t)(wait / 1000000);
        tv.tv_usec = (suseconds_t)(wait % 1000000);
        r = select(fd + 1, &fds, NULL, NULL, &tv);
        if (r > 0 && FD_ISSET(fd, &fds) && lcm_handle(g.lc) != 0) { /* one message */
            fprintf(stderr, "sg_controller: LCM receive failed\n");
            rc = 1;
            break;
        }
        if (r < 0 && errno != EINTR) {
            fprintf(stderr, "sg_controller: select: %s\n", strerror(errno));
            rc = 1;
            break;
        }
    }
    if (g.active)
        abort_chain(SG_EXEC_ABORTED, SG_OK, "controller stopped");
    for (k = 0; k < LK_END; ++k)
        if (g_rl[k].suppressed)
            fprintf(stderr, "sg_controller: %u similar %s lines suppressed\n",
                    (unsigned)g_rl[k].suppressed, k_kind_names[k]);
    if (stats)
        write_stats(stats);
    lcm_destroy(g.lc);
    fprintf(stderr, "sg_controller: stopped after %lu chains (%lu rejected, %lu messages "
                    "ignored, %lu log lines suppressed)\n", g.chains, g.rejected, ignored_count(),
            suppressed_count());
    return rc;
}
