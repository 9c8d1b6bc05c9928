/* subgoal/link.h: the wire protocol of subgoal over a network that loses, duplicates, delays and
 * reorders datagrams (docs/lcm-loop.md, "The protocol"). Pure state machines in caller memory:
 * time comes in as arguments (monotonic microseconds for intervals, epoch microseconds for the
 * messages' utime); nothing is sent or received here, so every rule can be tested without a
 * network. sg_controller uses the sender side, the sim_ode node the executor side.
 *
 * Sender (controller), per step: transmit the action request (attempt 0) now; until the executor
 * acknowledges it (ACCEPTED or RUNNING), retransmit it (attempt 1, 2, ...) with a backoff that
 * doubles from retry_us up to retry_max_us; once acknowledged, a silence of query_us (no status,
 * no state of the step) sends it again as a query, because the final status may have been lost;
 * no sign of life for timeout_us ends the step. Every status and state is classified once.
 *
 * Executor: a copy of the running request is answered RUNNING, a copy of the last finished one
 * with its final status again; it never runs a step twice, and requests of earlier steps or
 * chains are ignored. Statuses echo the attempt they answer.
 *
 * Freshness: a message whose utime differs from the local clock by more than max_age_us (a log
 * replayed on the live network, a forged or badly delayed datagram) is stale. */
#ifndef SUBGOAL_LINK_H
#define SUBGOAL_LINK_H

#include "subgoal/messages.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sg_link_config {
    int64_t retry_us;     /* first retransmission of an unanswered request */
    int64_t retry_max_us; /* the backoff doubles up to this */
    int64_t query_us;     /* acknowledged, then silent this long: send the request again */
    int64_t timeout_us;   /* no sign of life this long: the step has timed out */
    int64_t max_age_us;   /* accepted |local clock - utime| of a message */
} sg_link_config;

/* retry 0.1 s, backoff cap 1 s, query 0.3 s, timeout 30 s, max age 10 s. */
void sg_link_defaults(sg_link_config *config);

/* 1 if utime lies within max_age_us of now_utime. */
int sg_link_fresh(const sg_link_config *config, int64_t utime, int64_t now_utime);

typedef enum sg_link_verdict {
    SG_LINK_TAKE = 0,         /* a status or state of the running step: act on it */
    SG_LINK_OTHER = 1,        /* of another chain or step */
    SG_LINK_DUPLICATE = 2,    /* of the running step, after its final status was taken */
    SG_LINK_STALE = 3,        /* utime outside the window */
    SG_LINK_UNSENT = 4,       /* echoes an attempt that was never sent */
    SG_LINK_OUT_OF_ORDER = 5, /* a state older than one already taken from this step */
    SG_LINK_MISMATCH = 6,     /* a final status whose state belongs to another chain or step */
    SG_LINK_VERDICT_END_
} sg_link_verdict;

/* "take", "other", "duplicate", "stale", "unsent", "out of order", "mismatch". */
const char *sg_link_verdict_name(sg_link_verdict verdict);

/* The controller's side of one step. */
typedef struct sg_link_step {
    int64_t chain_id;
    int32_t step;
    int32_t attempts;    /* requests sent so far: the next one is attempt `attempts` */
    int acked;           /* an ACCEPTED or RUNNING status came */
    int finished;        /* the final status was taken */
    int64_t next_us;     /* when the next transmission is due */
    int64_t backoff_us;  /* the wait after the next transmission */
    int64_t life_us;     /* the last sign of life (or the start) */
    int64_t last_seq;    /* the newest state seq taken in this step; 0: none */
} sg_link_step;

/* Starts a step: its first transmission is due now. */
void sg_link_step_begin(sg_link_step *step, const sg_link_config *config, int64_t chain_id,
                        int32_t index, int64_t now_us);
/* 1 if a transmission is due (not after the final status). */
int sg_link_step_due(const sg_link_step *step, int64_t now_us);
/* Call after sending attempt step->attempts: schedules the next one. */
void sg_link_step_sent(sg_link_step *step, const sg_link_config *config, int64_t now_us);
/* 1 if there was no sign of life for timeout_us (and no final status). */
int sg_link_step_expired(const sg_link_step *step, const sg_link_config *config, int64_t now_us);
/* Classifies a status; TAKE for ACCEPTED/RUNNING (a sign of life) and for the first final one,
 * whose embedded state must be of this chain and step (else MISMATCH) and not older than a
 * state already taken (else OUT_OF_ORDER). */
sg_link_verdict sg_link_step_status(sg_link_step *step, const sg_link_config *config,
                                    const subgoal_action_status_t *msg, int64_t now_us,
                                    int64_t now_utime);
/* Classifies a streamed state: TAKE (a sign of life) when it is of this step, fresh and newer
 * than every state taken from it. */
sg_link_verdict sg_link_step_state(sg_link_step *step, const sg_link_config *config,
                                   const subgoal_robot_state_t *msg, int64_t now_us,
                                   int64_t now_utime);

/* The executor's side: which requests to run, answer or ignore. */
#define SG_LINK_RECENT 16u
typedef struct sg_link_executor {
    int64_t chain_id;       /* the chain of the running or last request; 0: none yet */
    int32_t step;
    int32_t attempt;        /* the latest attempt heard of that request */
    int running;
    int have_final;         /* it has ended: `final` is its final status */
    subgoal_action_status_t final;
    int64_t recent[SG_LINK_RECENT]; /* chains before it: their requests are old */
    uint32_t n_recent, next_recent;
} sg_link_executor;

typedef enum sg_link_request {
    SG_LINK_REQ_NEW = 0,     /* run it (then sg_link_executor_started) */
    SG_LINK_REQ_RUNNING = 1, /* a copy of the running request: answer RUNNING */
    SG_LINK_REQ_DONE = 2,    /* a copy of the last ended request: send `final` again */
    SG_LINK_REQ_BUSY = 3,    /* another request while one runs: refuse it */
    SG_LINK_REQ_OLD = 4,     /* an earlier step, or an earlier chain: ignore it */
    SG_LINK_REQ_STALE = 5,   /* utime outside the window: ignore it */
    SG_LINK_REQ_END_
} sg_link_request;

/* "new", "running", "done", "busy", "old", "stale". */
const char *sg_link_request_name(sg_link_request kind);

void sg_link_executor_init(sg_link_executor *ex);
/* Classifies a (decoded, checked) request; a copy updates `attempt`. */
sg_link_request sg_link_executor_classify(sg_link_executor *ex, const sg_link_config *config,
                                          const subgoal_action_request_t *msg,
                                          int64_t now_utime);
/* The request is now the running one (after NEW). */
void sg_link_executor_started(sg_link_executor *ex, const subgoal_action_request_t *msg);
/* The request ended, or could not start, with this final status (SUCCEEDED or FAILED). */
void sg_link_executor_finished(sg_link_executor *ex, const subgoal_action_status_t *final);

/* Rate-limited logging: at most `burst` lines per window; the rest are counted. */
typedef struct sg_rate_limit {
    int64_t window_us;
    uint32_t burst;
    int64_t start_us;
    uint32_t used;
    uint32_t suppressed;       /* since the last line allowed */
    uint64_t total_suppressed;
} sg_rate_limit;

void sg_rate_limit_init(sg_rate_limit *rl, int64_t window_us, uint32_t burst);
/* 1 if a line may be written now; *suppressed (may be NULL) receives how many were held back
 * since the last line allowed, so that the line can say so. */
int sg_rate_limit_allow(sg_rate_limit *rl, int64_t now_us, uint32_t *suppressed);

#ifdef __cplusplus
}
#endif
#endif
