/* The protocol's state machines (subgoal/link.h) without a network: the sender's schedule
 * (due at once, backoff doubling to its cap, queries after a silence once acknowledged,
 * expiry), every verdict on statuses and states, the executor's classification of requests,
 * freshness at the extremes of int64, and the rate limit of logs. */
#include <stdint.h>
#include <string.h>

#include "check.h"
#include "subgoal/link.h"

#define NOW_UTIME 1700000000000000LL /* epoch microseconds */
#define T0 5000000LL                 /* monotonic microseconds */

static subgoal_action_status_t status_of(int64_t chain, int32_t step, int32_t attempt,
                                         int8_t status, int64_t utime, int64_t seq)
{
    subgoal_action_status_t m;
    sg_msg_init_action_status(&m);
    m.utime = utime;
    m.request_id = chain;
    m.step = step;
    m.attempt = attempt;
    m.status = status;
    if (status == SUBGOAL_ACTION_STATUS_T_STATUS_FAILED)
        m.reason = SUBGOAL_ACTION_STATUS_T_REASON_OTHER;
    m.state.utime = utime;
    m.state.request_id = chain;
    m.state.step = step;
    m.state.seq = seq;
    return m;
}

static subgoal_robot_state_t state_of(int64_t chain, int32_t step, int64_t seq, int64_t utime)
{
    subgoal_robot_state_t m;
    sg_msg_init_robot_state(&m);
    m.utime = utime;
    m.request_id = chain;
    m.step = step;
    m.seq = seq;
    return m;
}

static subgoal_action_request_t request_of(int64_t chain, int32_t step, int32_t attempt,
                                           int64_t utime)
{
    subgoal_action_request_t m;
    sg_msg_init_action_request(&m);
    m.utime = utime;
    m.request_id = chain;
    m.step = step;
    m.attempt = attempt;
    m.n_steps = 16;
    m.n_params = 1;
    (void)sg_msg_set_name(m.action_type, SG_MSG_NAME_BYTES, "direct1");
    return m;
}

#define ACC SUBGOAL_ACTION_STATUS_T_STATUS_ACCEPTED
#define RUN SUBGOAL_ACTION_STATUS_T_STATUS_RUNNING
#define OK_ SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED
#define BAD SUBGOAL_ACTION_STATUS_T_STATUS_FAILED

static void test_defaults_and_fresh(void)
{
    sg_link_config c;
    sg_link_defaults(&c);
    CHECK(c.retry_us == 100000 && c.retry_max_us == 1000000 && c.query_us == 300000);
    CHECK(c.timeout_us == 30000000 && c.max_age_us == 10000000);
    sg_link_defaults(NULL); /* no crash */
    /* the window is inclusive, both directions */
    CHECK_EQ_INT(sg_link_fresh(&c, NOW_UTIME, NOW_UTIME), 1);
    CHECK_EQ_INT(sg_link_fresh(&c, NOW_UTIME - 10000000, NOW_UTIME), 1);
    CHECK_EQ_INT(sg_link_fresh(&c, NOW_UTIME - 10000001, NOW_UTIME), 0);
    CHECK_EQ_INT(sg_link_fresh(&c, NOW_UTIME + 10000000, NOW_UTIME), 1);
    CHECK_EQ_INT(sg_link_fresh(&c, NOW_UTIME + 10000001, NOW_UTIME), 0);
    /* issue 11: utime = 1 (forged), 0, and the extremes of int64 never overflow into fresh */
    CHECK_EQ_INT(sg_link_fresh(&c, 1, NOW_UTIME), 0);
    CHECK_EQ_INT(sg_link_fresh(&c, 0, NOW_UTIME), 0);
    CHECK_EQ_INT(sg_link_fresh(&c, -1, NOW_UTIME), 0);
    CHECK_EQ_INT(sg_link_fresh(&c, INT64_MIN, NOW_UTIME), 0);
    CHECK_EQ_INT(sg_link_fresh(&c, INT64_MAX, NOW_UTIME), 0);
    CHECK_EQ_INT(sg_link_fresh(&c, INT64_MIN, INT64_MAX), 0);
    CHECK_EQ_INT(sg_link_fresh(&c, INT64_MAX, INT64_MIN), 0);
    CHECK_EQ_INT(sg_link_fresh(&c, INT64_MAX, INT64_MAX), 1);
    CHECK_EQ_INT(sg_link_fresh(&c, INT64_MIN, INT64_MIN), 1);
    CHECK_EQ_INT(sg_link_fresh(&c, INT64_MAX - 5, INT64_MAX), 1);
    CHECK_EQ_INT(sg_link_fresh(&c, INT64_MIN + 10000000, INT64_MIN), 1);
    CHECK_EQ_INT(sg_link_fresh(&c, INT64_MIN + 10000001, INT64_MIN), 0);
    CHECK_EQ_INT(sg_link_fresh(&c, 1, 1 + 10000000), 1);
    c.max_age_us = 0;
    CHECK_EQ_INT(sg_link_fresh(&c, NOW_UTIME, NOW_UTIME), 1);
    CHECK_EQ_INT(sg_link_fresh(&c, NOW_UTIME + 1, NOW_UTIME), 0);
    CHECK(strcmp(sg_link_verdict_name(SG_LINK_TAKE), "take") == 0);
    CHECK(strcmp(sg_link_verdict_name(SG_LINK_OUT_OF_ORDER), "out of order") == 0);
    CHECK(strcmp(sg_link_verdict_name(SG_LINK_MISMATCH), "mismatch") == 0);
    CHECK(strcmp(sg_link_verdict_name(SG_LINK_VERDICT_END_), "?") == 0);
    CHECK(strcmp(sg_link_verdict_name((sg_link_verdict)-1), "?") == 0);
    CHECK(strcmp(sg_link_request_name(SG_LINK_REQ_DONE), "done") == 0);
    CHECK(strcmp(sg_link_request_name(SG_LINK_REQ_STALE), "stale") == 0);
    CHECK(strcmp(sg_link_request_name(SG_LINK_REQ_END_), "?") == 0);
}

/* The sender's schedule: attempt 0 now, retransmissions after 0.1, 0.2, 0.4, 0.8, 1, 1, ... s
 * until acknowledged; then a query after each silence of 0.3 s (and backoff again from 0.1 s
 * while the query goes unanswered). */
static void test_schedule(void)
{
    sg_link_config c;
    sg_link_step s;
    subgoal_action_status_t m;
    subgoal_robot_state_t st;
    static const int64_t gaps[8] = {100000, 200000, 400000, 800000, 1000000, 1000000, 1000000,
                                    1000000};
    int64_t t = T0;
    int i;
    sg_link_defaults(&c);
    sg_link_step_begin(&s, &c, 42, 3, T0);
    CHECK(s.chain_id == 42 && s.step == 3 && s.attempts == 0 && !s.acked && !s.finished);
    CHECK(s.last_seq == 0);
    CHECK_EQ_INT(sg_link_step_due(&s, T0), 1);
    CHECK_EQ_INT(sg_link_step_due(&s, T0 - 1), 0);
    for (i = 0; i < 8; ++i) {
        CHECK_EQ_INT(sg_link_step_due(&s, t), 1);
        sg_link_step_sent(&s, &c, t);
        CHECK_EQ_INT(s.attempts, i + 1);
        CHECK_EQ_INT(sg_link_step_due(&s, t), 0);
        CHECK_EQ_INT(sg_link_step_due(&s, t + gaps[i] - 1), 0);
        CHECK_EQ_INT(sg_link_step_due(&s, t + gaps[i]), 1);
        t += gaps[i];
    }
    /* a late send is scheduled from when it was sent */
    sg_link_step_sent(&s, &c, t + 5000);
    CHECK_EQ_INT(sg_link_step_due(&s, t + 5000 + 999999), 0);
    CHECK_EQ_INT(sg_link_step_due(&s, t + 5000 + 1000000), 1);
    t += 5000 + 1000000;
    /* acknowledged (ACCEPTED for attempt 3): the next transmission is a query after 0.3 s */
    m = status_of(42, 3, 3, ACC, NOW_UTIME, 0);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, t, NOW_UTIME), SG_LINK_TAKE);
    CHECK_EQ_INT(s.acked, 1);
    CHECK_EQ_INT(s.finished, 0);
    CHECK_EQ_INT(sg_link_step_due(&s, t + 299999), 0);
    CHECK_EQ_INT(sg_link_step_due(&s, t + 300000), 1);
    /* a streamed state of the step is a sign of life: the query waits again */
    st = state_of(42, 3, 1, NOW_UTIME);
    CHECK_EQ_INT(sg_link_step_state(&s, &c, &st, t + 200000, NOW_UTIME), SG_LINK_TAKE);
    CHECK_EQ_INT(sg_link_step_due(&s, t + 300000), 0);
    CHECK_EQ_INT(sg_link_step_due(&s, t + 499999), 0);
    CHECK_EQ_INT(sg_link_step_due(&s, t + 500000), 1);
    t += 500000;
    /* the query goes unanswered: backoff from retry_us again */
    sg_link_step_sent(&s, &c, t);
    CHECK_EQ_INT(sg_link_step_due(&s, t + 99999), 0);
    CHECK_EQ_INT(sg_link_step_due(&s, t + 100000), 1);
    t += 100000;
    sg_link_step_sent(&s, &c, t);
    CHECK_EQ_INT(sg_link_step_due(&s, t + 199999), 0);
    CHECK_EQ_INT(sg_link_step_due(&s, t + 200000), 1);
    /* RUNNING answers the query */
    m = status_of(42, 3, 10, RUN, NOW_UTIME, 2);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, t + 50000, NOW_UTIME), SG_LINK_TAKE);
    CHECK_EQ_INT(sg_link_step_due(&s, t + 50000 + 299999), 0);
    CHECK_EQ_INT(sg_link_step_due(&s, t + 50000 + 300000), 1);
    /* the final status: nothing is due any more, ever */
    m = status_of(42, 3, 10, OK_, NOW_UTIME, 3);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, t + 60000, NOW_UTIME), SG_LINK_TAKE);
    CHECK_EQ_INT(s.finished, 1);
    CHECK_EQ_INT(sg_link_step_due(&s, t + 60000 + 300000), 0);
    CHECK_EQ_INT(sg_link_step_due(&s, INT64_MAX), 0);
    CHECK_EQ_INT(sg_link_step_expired(&s, &c, INT64_MAX), 0);

    /* before the acknowledgement a state does not turn retransmissions into queries */
    sg_link_step_begin(&s, &c, 7, 0, T0);
    sg_link_step_sent(&s, &c, T0);
    st = state_of(7, 0, 1, NOW_UTIME);
    CHECK_EQ_INT(sg_link_step_state(&s, &c, &st, T0 + 50000, NOW_UTIME), SG_LINK_TAKE);
    CHECK_EQ_INT(s.acked, 0);
    CHECK_EQ_INT(sg_link_step_due(&s, T0 + 100000), 1);
}

static void test_expiry(void)
{
    sg_link_config c;
    sg_link_step s;
    subgoal_action_status_t m;
    subgoal_robot_state_t st;
    sg_link_defaults(&c);
    sg_link_step_begin(&s, &c, 42, 0, T0);
    CHECK_EQ_INT(sg_link_step_expired(&s, &c, T0), 0);
    CHECK_EQ_INT(sg_link_step_expired(&s, &c, T0 + 30000000 - 1), 0);
    CHECK_EQ_INT(sg_link_step_expired(&s, &c, T0 + 30000000), 1);
    /* retransmissions are no sign of life */
    sg_link_step_sent(&s, &c, T0 + 29000000);
    CHECK_EQ_INT(sg_link_step_expired(&s, &c, T0 + 30000000), 1);
    /* a status is, and so is a state */
    m = status_of(42, 0, 0, RUN, NOW_UTIME, 0);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 29500000, NOW_UTIME), SG_LINK_TAKE);
    CHECK_EQ_INT(sg_link_step_expired(&s, &c, T0 + 30000000), 0);
    CHECK_EQ_INT(sg_link_step_expired(&s, &c, T0 + 59500000 - 1), 0);
    CHECK_EQ_INT(sg_link_step_expired(&s, &c, T0 + 59500000), 1);
    st = state_of(42, 0, 4, NOW_UTIME);
    CHECK_EQ_INT(sg_link_step_state(&s, &c, &st, T0 + 59000000, NOW_UTIME), SG_LINK_TAKE);
    CHECK_EQ_INT(sg_link_step_expired(&s, &c, T0 + 59500000), 0);
    CHECK_EQ_INT(sg_link_step_expired(&s, &c, T0 + 89000000), 1);
    /* what is not taken is no sign of life: another step's, a stale, a duplicate state */
    st = state_of(42, 1, 9, NOW_UTIME);
    CHECK_EQ_INT(sg_link_step_state(&s, &c, &st, T0 + 88000000, NOW_UTIME), SG_LINK_OTHER);
    st = state_of(42, 0, 9, 1);
    CHECK_EQ_INT(sg_link_step_state(&s, &c, &st, T0 + 88000000, NOW_UTIME), SG_LINK_STALE);
    st = state_of(42, 0, 4, NOW_UTIME);
    CHECK_EQ_INT(sg_link_step_state(&s, &c, &st, T0 + 88000000, NOW_UTIME), SG_LINK_OUT_OF_ORDER);
    CHECK_EQ_INT(sg_link_step_expired(&s, &c, T0 + 89000000), 1);
    /* finished: never expires */
    m = status_of(42, 0, 0, BAD, NOW_UTIME, 5);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 88500000, NOW_UTIME), SG_LINK_TAKE);
    CHECK_EQ_INT(sg_link_step_expired(&s, &c, T0 + 999000000), 0);
}

static void test_status_verdicts(void)
{
    sg_link_config c;
    sg_link_step s;
    subgoal_action_status_t m;
    subgoal_robot_state_t st;
    sg_link_defaults(&c);
    sg_link_step_begin(&s, &c, 42, 2, T0);
    /* nothing sent yet: any attempt is unsent */
    m = status_of(42, 2, 0, ACC, NOW_UTIME, 0);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0, NOW_UTIME), SG_LINK_UNSENT);
    CHECK_EQ_INT(s.acked, 0);
    sg_link_step_sent(&s, &c, T0);
    sg_link_step_sent(&s, &c, T0 + 100000); /* attempts 0 and 1 */
    m = status_of(42, 2, 2, ACC, NOW_UTIME, 0);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0, NOW_UTIME), SG_LINK_UNSENT);
    m = status_of(42, 2, INT32_MAX, OK_, NOW_UTIME, 0);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0, NOW_UTIME), SG_LINK_UNSENT);
    CHECK_EQ_INT(s.finished, 0);
    /* stale, both directions; stale is decided before anything else */
    m = status_of(42, 2, 1, OK_, NOW_UTIME - 10000001, 1);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0, NOW_UTIME), SG_LINK_STALE);
    m = status_of(42, 2, 1, OK_, NOW_UTIME + 10000001, 1);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0, NOW_UTIME), SG_LINK_STALE);
    m = status_of(42, 2, 1, OK_, 1, 1); /* issue 11: a forged SUCCEEDED with utime 1 */
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0, NOW_UTIME), SG_LINK_STALE);
    m = status_of(42, 2, 1, OK_, INT64_MIN, 1);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0, NOW_UTIME), SG_LINK_STALE);
    m = status_of(42, 2, 1, OK_, INT64_MAX, 1);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0, NOW_UTIME), SG_LINK_STALE);
    m = status_of(43, 9, 7, OK_, 1, 1);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0, NOW_UTIME), SG_LINK_STALE);
    CHECK_EQ_INT(s.finished, 0);
    CHECK_EQ_INT(s.acked, 0);
    /* other chain, other step */
    m = status_of(41, 2, 0, OK_, NOW_UTIME, 1);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0, NOW_UTIME), SG_LINK_OTHER);
    m = status_of(42, 1, 0, OK_, NOW_UTIME, 1);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0, NOW_UTIME), SG_LINK_OTHER);
    m = status_of(42, 3, 0, ACC, NOW_UTIME, 1);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0, NOW_UTIME), SG_LINK_OTHER);
    CHECK_EQ_INT(s.acked, 0);
    /* states: out of order by seq, within the step */
    st = state_of(42, 2, 5, NOW_UTIME);
    CHECK_EQ_INT(sg_link_step_state(&s, &c, &st, T0 + 1, NOW_UTIME), SG_LINK_TAKE);
    CHECK_EQ_INT(s.last_seq, 5);
    CHECK_EQ_INT(sg_link_step_state(&s, &c, &st, T0 + 2, NOW_UTIME), SG_LINK_OUT_OF_ORDER);
    st.seq = 4;
    CHECK_EQ_INT(sg_link_step_state(&s, &c, &st, T0 + 3, NOW_UTIME), SG_LINK_OUT_OF_ORDER);
    st.seq = 0;
    CHECK_EQ_INT(sg_link_step_state(&s, &c, &st, T0 + 3, NOW_UTIME), SG_LINK_OUT_OF_ORDER);
    CHECK_EQ_INT(s.last_seq, 5);
    st.seq = 6;
    st.utime = NOW_UTIME - 20000000; /* stale: not taken, seq not advanced */
    CHECK_EQ_INT(sg_link_step_state(&s, &c, &st, T0 + 4, NOW_UTIME), SG_LINK_STALE);
    CHECK_EQ_INT(s.last_seq, 5);
    st.utime = NOW_UTIME;
    st.step = 1;
    CHECK_EQ_INT(sg_link_step_state(&s, &c, &st, T0 + 4, NOW_UTIME), SG_LINK_OTHER);
    st.step = 2;
    st.request_id = 1;
    CHECK_EQ_INT(sg_link_step_state(&s, &c, &st, T0 + 4, NOW_UTIME), SG_LINK_OTHER);
    st.request_id = 42;
    st.seq = 7;
    CHECK_EQ_INT(sg_link_step_state(&s, &c, &st, T0 + 5, NOW_UTIME), SG_LINK_TAKE);
    CHECK_EQ_INT(s.last_seq, 7);
    /* RUNNING (any embedded state: not checked) */
    m = status_of(42, 2, 1, RUN, NOW_UTIME, 1);
    m.state.request_id = 999;
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 6, NOW_UTIME), SG_LINK_TAKE);
    CHECK_EQ_INT(s.acked, 1);
    CHECK_EQ_INT(s.finished, 0);
    /* a final status whose state belongs elsewhere */
    m = status_of(42, 2, 1, OK_, NOW_UTIME, 8);
    m.state.request_id = 41;
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 7, NOW_UTIME), SG_LINK_MISMATCH);
    m.state.request_id = 42;
    m.state.step = 1;
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 7, NOW_UTIME), SG_LINK_MISMATCH);
    m.state.step = -1;
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 7, NOW_UTIME), SG_LINK_MISMATCH);
    CHECK_EQ_INT(s.finished, 0);
    /* a final status whose state is older than one already taken */
    m = status_of(42, 2, 1, OK_, NOW_UTIME, 6);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 8, NOW_UTIME), SG_LINK_OUT_OF_ORDER);
    CHECK_EQ_INT(s.finished, 0);
    /* the final state may be the last streamed one (the same seq) */
    m = status_of(42, 2, 0, BAD, NOW_UTIME, 7);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 9, NOW_UTIME), SG_LINK_TAKE);
    CHECK_EQ_INT(s.finished, 1);
    CHECK_EQ_INT(s.last_seq, 7);
    /* after it: duplicates of every kind; stale and other still come first */
    m = status_of(42, 2, 1, OK_, NOW_UTIME, 9);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 10, NOW_UTIME), SG_LINK_DUPLICATE);
    m = status_of(42, 2, 0, BAD, NOW_UTIME, 7);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 10, NOW_UTIME), SG_LINK_DUPLICATE);
    m = status_of(42, 2, 1, RUN, NOW_UTIME, 9);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 10, NOW_UTIME), SG_LINK_DUPLICATE);
    st = state_of(42, 2, 10, NOW_UTIME);
    CHECK_EQ_INT(sg_link_step_state(&s, &c, &st, T0 + 10, NOW_UTIME), SG_LINK_DUPLICATE);
    m = status_of(42, 2, 1, OK_, 1, 9);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 10, NOW_UTIME), SG_LINK_STALE);
    m = status_of(42, 3, 1, OK_, NOW_UTIME, 9);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 10, NOW_UTIME), SG_LINK_OTHER);
    m = status_of(42, 2, 2, OK_, NOW_UTIME, 9);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 10, NOW_UTIME), SG_LINK_UNSENT);
    CHECK_EQ_INT(s.last_seq, 7);

    /* a final status first of all (no ACCEPTED, no state before): taken */
    sg_link_step_begin(&s, &c, 42, 0, T0);
    sg_link_step_sent(&s, &c, T0);
    m = status_of(42, 0, 0, OK_, NOW_UTIME, 1);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 1, NOW_UTIME), SG_LINK_TAKE);
    CHECK_EQ_INT(s.finished, 1);
    /* seq 0 in a final status with nothing taken before */
    sg_link_step_begin(&s, &c, 42, 0, T0);
    sg_link_step_sent(&s, &c, T0);
    m = status_of(42, 0, 0, OK_, NOW_UTIME, 0);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 1, NOW_UTIME), SG_LINK_TAKE);
    /* a negative chain id is just an id */
    sg_link_step_begin(&s, &c, -5, 1, T0);
    sg_link_step_sent(&s, &c, T0);
    m = status_of(-5, 1, 0, RUN, NOW_UTIME, 0);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 1, NOW_UTIME), SG_LINK_TAKE);
    m = status_of(5, 1, 0, RUN, NOW_UTIME, 0);
    CHECK_EQ_INT(sg_link_step_status(&s, &c, &m, T0 + 1, NOW_UTIME), SG_LINK_OTHER);
}

static void test_executor(void)
{
    sg_link_config c;
    sg_link_executor x;
    subgoal_action_request_t r;
    subgoal_action_status_t fin;
    int64_t id;
    int i;
    sg_link_defaults(&c);
    sg_link_executor_init(&x);
    CHECK(x.chain_id == 0 && !x.running && !x.have_final && x.n_recent == 0);
    /* new */
    r = request_of(100, 0, 0, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_NEW);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_NEW); /* no state */
    sg_link_executor_started(&x, &r);
    CHECK(x.chain_id == 100 && x.step == 0 && x.running && x.attempt == 0);
    /* copies of the running request: RUNNING, the latest attempt remembered */
    r.attempt = 3;
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_RUNNING);
    CHECK_EQ_INT(x.attempt, 3);
    r.attempt = 1; /* an older copy, delayed */
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_RUNNING);
    CHECK_EQ_INT(x.attempt, 3);
    /* busy: the next step of the same chain, or another chain, while one runs */
    r = request_of(100, 1, 0, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_BUSY);
    r = request_of(200, 0, 0, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_BUSY);
    CHECK(x.chain_id == 100 && x.step == 0 && x.running);
    /* stale: even a copy of the running request */
    r = request_of(100, 0, 4, NOW_UTIME - 10000001);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_STALE);
    CHECK_EQ_INT(x.attempt, 3);
    r = request_of(300, 0, 0, 1);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_STALE);
    r = request_of(300, 0, 0, INT64_MAX);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_STALE);
    /* finished: copies get the final status again */
    fin = status_of(100, 0, 3, OK_, NOW_UTIME, 12);
    fin.duration = 1.25;
    sg_link_executor_finished(&x, &fin);
    CHECK(!x.running && x.have_final);
    CHECK(memcmp(&x.final, &fin, sizeof fin) == 0);
    r = request_of(100, 0, 5, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_DONE);
    CHECK_EQ_INT(x.attempt, 5);
    CHECK(x.final.duration == 1.25 && x.final.state.seq == 12);
    /* the next step */
    r = request_of(100, 1, 0, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_NEW);
    sg_link_executor_started(&x, &r);
    CHECK(x.step == 1 && x.running && !x.have_final && x.attempt == 0);
    CHECK_EQ_INT(x.n_recent, 0); /* the same chain: no earlier chain yet */
    /* a copy of step 0 now: old (never run twice, not answered) */
    r = request_of(100, 0, 6, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_OLD);
    fin = status_of(100, 1, 0, BAD, NOW_UTIME, 13);
    sg_link_executor_finished(&x, &fin);
    r = request_of(100, 0, 7, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_OLD);
    /* a step that could not start (finished without started) is done too */
    r = request_of(100, 2, 0, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_NEW);
    /* the next chain: chain 100 becomes old */
    r = request_of(101, 0, 0, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_NEW);
    sg_link_executor_started(&x, &r);
    CHECK_EQ_INT(x.n_recent, 1);
    r = request_of(100, 1, 0, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_OLD);
    r = request_of(100, 5, 0, NOW_UTIME); /* a later step of an old chain: old too */
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_OLD);
    fin = status_of(101, 0, 0, OK_, NOW_UTIME, 1);
    sg_link_executor_finished(&x, &fin);
    /* 20 more chains: the 16 before the current one are old, earlier ones forgotten (the
     * ring holds SG_LINK_RECENT chains) */
    for (id = 102; id < 122; ++id) {
        r = request_of(id, 0, 0, NOW_UTIME);
        CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_NEW);
        sg_link_executor_started(&x, &r);
        fin = status_of(id, 0, 0, OK_, NOW_UTIME, 1);
        sg_link_executor_finished(&x, &fin);
    }
    CHECK_EQ_INT(x.chain_id, 121);
    CHECK_EQ_INT(x.n_recent, SG_LINK_RECENT);
    for (i = 1; i <= (int)SG_LINK_RECENT; ++i) {
        r = request_of(121 - i, 0, 0, NOW_UTIME);
        CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_OLD);
    }
    r = request_of(121 - (int)SG_LINK_RECENT - 1, 0, 0, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_NEW);
    r = request_of(121, 0, 9, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_DONE);
    /* a request that could not start (finished without started) is the last request: its
     * copies get its final status again, never a run; the request before it is old */
    r = request_of(600, 0, 0, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_NEW);
    sg_link_executor_started(&x, &r);
    fin = status_of(600, 0, 0, OK_, NOW_UTIME, 1);
    sg_link_executor_finished(&x, &fin);
    r = request_of(600, 1, 0, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_NEW);
    fin = status_of(600, 1, 0, BAD, NOW_UTIME, 2); /* refused: invalid parameters */
    sg_link_executor_finished(&x, &fin);
    r = request_of(600, 1, 1, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_DONE);
    CHECK(x.final.request_id == 600 && x.final.step == 1);
    CHECK_EQ_INT(x.final.status, BAD);
    r = request_of(600, 0, 3, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_OLD);
    /* ... also as the first request of a new chain: the chain before is old */
    r = request_of(601, 0, 0, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_NEW);
    fin = status_of(601, 0, 0, BAD, NOW_UTIME, 3);
    sg_link_executor_finished(&x, &fin);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_DONE);
    r = request_of(600, 1, 2, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_OLD);
    /* chain id 0 is an id like any other: its copies are copies */
    sg_link_executor_init(&x);
    r = request_of(0, 0, 0, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_NEW);
    sg_link_executor_started(&x, &r);
    r.attempt = 1;
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_RUNNING);
    fin = status_of(0, 0, 1, OK_, NOW_UTIME, 1);
    sg_link_executor_finished(&x, &fin);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_DONE);
    r = request_of(9, 0, 0, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_NEW);
    sg_link_executor_started(&x, &r);
    r = request_of(0, 0, 2, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_OLD);
    /* an old chain whose request was refused while busy is still new later */
    r = request_of(500, 0, 0, NOW_UTIME);
    sg_link_executor_started(&x, &r);
    r = request_of(501, 0, 0, NOW_UTIME);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_BUSY);
    fin = status_of(500, 0, 0, OK_, NOW_UTIME, 1);
    sg_link_executor_finished(&x, &fin);
    CHECK_EQ_INT(sg_link_executor_classify(&x, &c, &r, NOW_UTIME), SG_LINK_REQ_NEW);
}

static void test_rate_limit(void)
{
    sg_rate_limit rl;
    uint32_t sup = 99;
    int i, allowed = 0;
    sg_rate_limit_init(&rl, 1000000, 3);
    CHECK(rl.window_us == 1000000 && rl.burst == 3 && rl.suppressed == 0 &&
          rl.total_suppressed == 0);
    /* burst: 3 lines, then held back and counted */
    CHECK_EQ_INT(sg_rate_limit_allow(&rl, T0, &sup), 1);
    CHECK_EQ_INT(sup, 0);
    CHECK_EQ_INT(sg_rate_limit_allow(&rl, T0 + 1, NULL), 1);
    CHECK_EQ_INT(sg_rate_limit_allow(&rl, T0 + 2, &sup), 1);
    sup = 99;
    CHECK_EQ_INT(sg_rate_limit_allow(&rl, T0 + 3, &sup), 0);
    CHECK_EQ_INT(sup, 99); /* untouched when held back */
    for (i = 0; i < 10; ++i)
        CHECK_EQ_INT(sg_rate_limit_allow(&rl, T0 + 999999, &sup), 0);
    CHECK_EQ_INT(rl.suppressed, 11);
    CHECK_EQ_INT(rl.total_suppressed, 11);
    /* the window ends: the next line says how many were held back */
    CHECK_EQ_INT(sg_rate_limit_allow(&rl, T0 + 1000000, &sup), 1);
    CHECK_EQ_INT(sup, 11);
    CHECK_EQ_INT(rl.suppressed, 0);
    CHECK_EQ_INT(rl.total_suppressed, 11);
    CHECK_EQ_INT(sg_rate_limit_allow(&rl, T0 + 1000001, &sup), 1);
    CHECK_EQ_INT(sup, 0);
    CHECK_EQ_INT(sg_rate_limit_allow(&rl, T0 + 1000002, &sup), 1);
    CHECK_EQ_INT(sg_rate_limit_allow(&rl, T0 + 1000003, &sup), 0);
    CHECK_EQ_INT(rl.total_suppressed, 12);
    /* a flood of 20 s at 10 kHz: at most 3 lines per second get through */
    sg_rate_limit_init(&rl, 1000000, 3);
    for (i = 0; i < 200000; ++i)
        allowed += sg_rate_limit_allow(&rl, T0 + (int64_t)i * 100, NULL);
    CHECK_EQ_INT(allowed, 60);
    CHECK_EQ_INT(rl.total_suppressed, 200000 - 60);
    /* a clock that goes back starts a new window */
    sg_rate_limit_init(&rl, 1000000, 1);
    CHECK_EQ_INT(sg_rate_limit_allow(&rl, T0, NULL), 1);
    CHECK_EQ_INT(sg_rate_limit_allow(&rl, T0 + 10, NULL), 0);
    CHECK_EQ_INT(sg_rate_limit_allow(&rl, T0 - 10, &sup), 1);
    CHECK_EQ_INT(sup, 1);
    /* a burst of 0 never lets a line through, and counts every one */
    sg_rate_limit_init(&rl, 1000000, 0);
    for (i = 0; i < 5; ++i)
        CHECK_EQ_INT(sg_rate_limit_allow(&rl, T0 + (int64_t)i * 2000000, NULL), 0);
    CHECK_EQ_INT(rl.total_suppressed, 5);
    /* the first call at a small clock value */
    sg_rate_limit_init(&rl, 1000000, 2);
    CHECK_EQ_INT(sg_rate_limit_allow(&rl, 0, NULL), 1);
    CHECK_EQ_INT(sg_rate_limit_allow(&rl, 5, NULL), 1);
    CHECK_EQ_INT(sg_rate_limit_allow(&rl, 6, NULL), 0);
}

int main(void)
{
    test_defaults_and_fresh();
    test_schedule();
    test_expiry();
    test_status_verdicts();
    test_executor();
    test_rate_limit();
    return check_summary("test_link");
}
