/* sg_controller internal: what the controller's files share (the program is described in
 * sg_controller.c).
 *   sg_controller.c  the command line, setting up, the select loop
 *   requests.c       chain requests: copies and repeats, the checks, starting a chain
 *   step.c           the running step: action requests, statuses and states, reports to the
 *                    executive, the step's timers
 *   results.c        chain results: encoding and publishing, the ring of final results, the end
 *                    of a chain
 *   log.c            clocks, rate-limited lines on stderr, words, the counters and --stats
 *   models.c         the model tables: the arena and the table of names
 * Each file calls only the files below it in this list (models.c only libsubgoal). Nothing is
 * shared through globals: the controller's whole state is one sgc (static storage in
 * sg_controller.c), passed to every function and as the user pointer of the LCM handlers. */
#ifndef SG_CONTROLLER_H
#define SG_CONTROLLER_H

#include <stddef.h>
#include <stdint.h>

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

/* Logs that are rate-limited, one limiter per kind (names in log.c). */
enum {
    SGC_LK_REJECTED,
    SGC_LK_COPY,
    SGC_LK_REPEAT,
    SGC_LK_RETRANSMIT,
    SGC_LK_QUERY,
    SGC_LK_PUBLISH,
    SGC_LK_MALFORMED_STATUS,
    SGC_LK_MALFORMED_STATE,
    SGC_LK_STATUS_V, /* + verdict - 1, verdicts other .. mismatch */
    SGC_LK_STATE_V = SGC_LK_STATUS_V + (SG_LINK_VERDICT_END_ - 1),
    SGC_LK_END = SGC_LK_STATE_V + (SG_LINK_VERDICT_END_ - 1)
};

enum { SGC_CH_STATUS = 0, SGC_CH_STATE = 1 };

/* The model tables loaded at start (models.c) and the names requests may use for them. */
typedef struct sgc_models {
    sgc_align arena[SGC_MODEL_ARENA / sizeof(sgc_align)];
    size_t arena_used;
    sg_model models[SGC_MAX_MODELS];
    char stem[SGC_MAX_MODELS][SG_MSG_NAME_BYTES];
    char short_name[SGC_MAX_MODELS][SG_MSG_NAME_BYTES];
    size_t n_models;
    sg_model_entry entries[2u * SGC_MAX_MODELS];
    size_t n_entries;
} sgc_models;

/* The controller. */
typedef struct sgc {
    lcm_t *lc;
    sg_link_config cfg;
    int verbose;
    int32_t max_budget;
    double timeout_s; /* --timeout as given */
    const sgc_models *models;
    /* the library's objects, in static storage checked at start */
    const sg_action_type *slots[SGC_REG_SLOTS];
    sg_registry reg;
    sgc_align chain_mem[SGC_CHAIN_BYTES / sizeof(sgc_align)];
    sgc_align exec_mem[SGC_EXEC_BYTES / sizeof(sgc_align)];
    size_t exec_bytes;
    sg_chain *chain;
    sg_executive *ex;
    /* messages */
    subgoal_chain_request_t in;  /* the request being handled */
    subgoal_chain_result_t out;  /* the result being published */
    subgoal_action_request_t ar; /* the action request being sent */
    unsigned char buf[SG_MSG_MAX_BYTES];
    subgoal_chain_result_t ring[SGC_RING]; /* the last answered requests' final results */
    size_t ring_n, ring_next;
    /* the running chain */
    int active;
    int ever;         /* a chain was accepted: ls is (or was) its step */
    int64_t id;
    int8_t strategy;
    uint32_t n_steps;
    double t_start;   /* monotonic s */
    sg_link_step ls;  /* the running step (after the chain: its last step, finished) */
    int64_t step_t0;  /* monotonic us: its first transmission */
    /* loop overhead: status in -> next request out */
    double overhead_us[SGC_MAX_SAMPLES];
    size_t n_overhead;
    double chain_overhead[SG_MSG_MAX_ACTIONS];
    size_t n_chain_overhead;
    double t_out; /* monotonic s: when the last action request went out */
    /* rate limits */
    sg_rate_limit rl[SGC_LK_END];
    /* Answers to bytes that name no request (id 0: not a subgoal message, or too short): a
     * flood of garbage must not become a flood of results. */
    sg_rate_limit rl_anon;
    /* counters */
    unsigned long chains, succeeded, failed, timed_out, rejected;
    unsigned long cr_received, cr_accepted, cr_malformed, cr_stale, cr_busy, cr_copies, cr_repeats;
    unsigned long cr_unanswered;
    unsigned long verdicts[2][SG_LINK_VERDICT_END_];
    unsigned long malformed[2];
    unsigned long sent, retransmissions, queries, publish_failed, unencodable;
} sgc;

/* --- requests.c ------------------------------------------------------------------------------ */

/* LCM handler of SUBGOAL_CHAIN_REQUEST (user: the sgc). */
void sgc_on_chain_request(const lcm_recv_buf_t *rbuf, const char *channel, void *user);

/* --- step.c ---------------------------------------------------------------------------------- */

/* Starts the link of the executive's current step and sends its first request. 0, or -1 if the
 * chain ended. */
int sgc_begin_step(sgc *c);
void sgc_log_step_sent(const sgc *c);
/* The running step's timers at monotonic now: ends the chain when the step timed out, sends
 * the request again when it is due. The longest wait (us) until the next timer, or -1 when
 * something was done (look again at once). */
int64_t sgc_step_timers(sgc *c, int64_t now);
/* LCM handlers of SUBGOAL_ACTION_STATUS and SUBGOAL_STATE (user: the sgc). */
void sgc_on_status(const lcm_recv_buf_t *rbuf, const char *channel, void *user);
void sgc_on_state(const lcm_recv_buf_t *rbuf, const char *channel, void *user);

/* --- results.c ------------------------------------------------------------------------------- */

/* Stamps, encodes and publishes a result (a result that cannot be encoded is replaced by one
 * that can, so there is always an answer). */
void sgc_publish_result(sgc *c, subgoal_chain_result_t *res);
/* A final result answered before for this request id, or NULL. */
const subgoal_chain_result_t *sgc_ring_find(const sgc *c, int64_t id);
/* Publishes and remembers a REJECTED result; text replaces its error_text, why ends the log. */
void sgc_reject(sgc *c, int64_t id, sg_status st, const sg_msg_error *err, const char *text,
                const char *why);
/* The running chain's result so far (STATUS_RUNNING). */
void sgc_publish_running(sgc *c);
/* The executive's chain has ended: publish, remember and log its final result. text: the
 * result's error_text (NULL: sg_msg_exec_result composes it from the code). */
void sgc_end_chain(sgc *c, const char *text);
/* Ends the running chain from outside (TIMEOUT, or ABORTED: published as FAILED). */
void sgc_abort_chain(sgc *c, sg_exec_end end, sg_status code, const char *text);

/* --- log.c ----------------------------------------------------------------------------------- */

double sgc_mono_now(void);  /* monotonic s */
int64_t sgc_mono_us(void);  /* monotonic us */
int64_t sgc_epoch_utime(void);
const char *sgc_result_word(int8_t status);
const char *sgc_status_word(int8_t status);
const char *sgc_strategy_word(int8_t s);
void sgc_log_init(sgc *c);
/* A rate-limited line "sg_controller: ...[ (N similar suppressed)]". */
void sgc_note(sgc *c, int kind, const char *fmt, ...) SGC_PRINTF(3, 4);
/* Statuses and states not acted on, and log lines suppressed so far. */
unsigned long sgc_ignored_count(const sgc *c);
unsigned long sgc_suppressed_count(const sgc *c);
/* At exit: one line per kind with lines suppressed in the current window. */
void sgc_log_suppressed(const sgc *c);
/* --stats FILE: counters and the loop overhead samples as JSON. */
void sgc_write_stats(const sgc *c, const char *path);

/* --- models.c -------------------------------------------------------------------------------- */

/* Loads the .sgmt files of dir (only those named W-... with a world), in name order, and the
 * table of their names (stems always, type names when unambiguous). 0, or -1 after a line on
 * stderr. */
int sgc_load_models(sgc_models *m, const char *dir, const char *world);

#endif
