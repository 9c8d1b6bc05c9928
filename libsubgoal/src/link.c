/* The wire protocol's state machines (subgoal/link.h). No heap, no stdio, no clock. */
#include "subgoal/link.h"

#include <string.h>

void sg_link_defaults(sg_link_config *c)
{
    if (!c)
        return;
    c->retry_us = 100000;
    c->retry_max_us = 1000000;
    c->query_us = 300000;
    c->timeout_us = 30000000;
    c->max_age_us = 10000000;
}

int sg_link_fresh(const sg_link_config *c, int64_t utime, int64_t now_utime)
{
    /* compare without overflow: utime comes from the network and may be anything */
    if (utime > now_utime)
        return (uint64_t)utime - (uint64_t)now_utime <= (uint64_t)c->max_age_us;
    return (uint64_t)now_utime - (uint64_t)utime <= (uint64_t)c->max_age_us;
}

const char *sg_link_verdict_name(sg_link_verdict v)
{
    static const char *const names[SG_LINK_VERDICT_END_] = {
        "take", "other", "duplicate", "stale", "unsent", "out of order", "mismatch"};
    return (unsigned)v < (unsigned)SG_LINK_VERDICT_END_ ? names[v] : "?";
}

void sg_link_step_begin(sg_link_step *s, const sg_link_config *c, int64_t chain_id,
                        int32_t index, int64_t now_us)
{
    memset(s, 0, sizeof *s);
    s->chain_id = chain_id;
    s->step = index;
    s->next_us = now_us;
    s->backoff_us = c->retry_us;
    s->life_us = now_us;
}

int sg_link_step_due(const sg_link_step *s, int64_t now_us)
{
    return !s->finished && now_us >= s->next_us;
}

void sg_link_step_sent(sg_link_step *s, const sg_link_config *c, int64_t now_us)
{
    ++s->attempts;
    s->next_us = now_us + s->backoff_us;
    s->backoff_us = s->backoff_us * 2 > c->retry_max_us ? c->retry_max_us : s->backoff_us * 2;
}

int sg_link_step_expired(const sg_link_step *s, const sg_link_config *c, int64_t now_us)
{
    return !s->finished && now_us - s->life_us >= c->timeout_us;
}

/* A sign of life of the step: the next query waits for a silence of query_us. */
static void alive(sg_link_step *s, const sg_link_config *c, int64_t now_us)
{
    s->life_us = now_us;
    if (s->acked) {
        s->next_us = now_us + c->query_us;
        s->backoff_us = c->retry_us;
    }
}

sg_link_verdict sg_link_step_status(sg_link_step *s, const sg_link_config *c,
                                    const subgoal_action_status_t *m, int64_t now_us,
                                    int64_t now_utime)
{
    int final = m->status == SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED ||
                m->status == SUBGOAL_ACTION_STATUS_T_STATUS_FAILED;
    if (!sg_link_fresh(c, m->utime, now_utime))
        return SG_LINK_STALE;
    if (m->request_id != s->chain_id || m->step != s->step)
        return SG_LINK_OTHER;
    if (m->attempt >= s->attempts)
        return SG_LINK_UNSENT;
    if (s->finished)
        return SG_LINK_DUPLICATE;
    if (final) {
        if (m->state.request_id != s->chain_id || m->state.step != s->step)
            return SG_LINK_MISMATCH;
        if (m->state.seq < s->last_seq)
            return SG_LINK_OUT_OF_ORDER;
        s->finished = 1;
        s->last_seq = m->state.seq;
        s->life_us = now_us;
        return SG_LINK_TAKE;
    }
    s->acked = 1;
    alive(s, c, now_us);
    return SG_LINK_TAKE;
}

sg_link_verdict sg_link_step_state(sg_link_step *s, const sg_link_config *c,
                                   const subgoal_robot_state_t *m, int64_t now_us,
                                   int64_t now_utime)
{
    if (!sg_link_fresh(c, m->utime, now_utime))
        return SG_LINK_STALE;
    if (m->request_id != s->chain_id || m->step != s->step)
        return SG_LINK_OTHER;
    if (s->finished)
        return SG_LINK_DUPLICATE;
    if (m->seq <= s->last_seq)
        return SG_LINK_OUT_OF_ORDER;
    s->last_seq = m->seq;
    alive(s, c, now_us);
    return SG_LINK_TAKE;
}

const char *sg_link_request_name(sg_link_request k)
{
    static const char *const names[SG_LINK_REQ_END_] = {"new", "running", "done",
                                                        "busy", "old", "stale"};
    return (unsigned)k < (unsigned)SG_LINK_REQ_END_ ? names[k] : "?";
}

void sg_link_executor_init(sg_link_executor *x)
{
    memset(x, 0, sizeof *x);
}

static int is_recent(const sg_link_executor *x, int64_t id)
{
    uint32_t i;
    for (i = 0; i < x->n_recent; ++i)
        if (x->recent[i] == id)
            return 1;
    return 0;
}

/* 1 once a request was started or ended (chain_id is then that request's, 0 included) */
static int has_request(const sg_link_executor *x)
{
    return x->running || x->have_final;
}

sg_link_request sg_link_executor_classify(sg_link_executor *x, const sg_link_config *c,
                                          const subgoal_action_request_t *m, int64_t now_utime)
{
    if (!sg_link_fresh(c, m->utime, now_utime))
        return SG_LINK_REQ_STALE;
    if (has_request(x) && m->request_id == x->chain_id) {
        if (m->step < x->step)
            return SG_LINK_REQ_OLD;
        if (m->step == x->step && (x->running || x->have_final)) {
            if (m->attempt > x->attempt)
                x->attempt = m->attempt;
            return x->running ? SG_LINK_REQ_RUNNING : SG_LINK_REQ_DONE;
        }
        return x->running ? SG_LINK_REQ_BUSY : SG_LINK_REQ_NEW;
    }
    if (is_recent(x, m->request_id))
        return SG_LINK_REQ_OLD;
    return x->running ? SG_LINK_REQ_BUSY : SG_LINK_REQ_NEW;
}

/* The request (id, step) becomes the current one; its chain's predecessor becomes old. */
static void become(sg_link_executor *x, int64_t id, int32_t step, int32_t attempt)
{
    if (has_request(x) && id != x->chain_id && !is_recent(x, x->chain_id)) {
        x->recent[x->next_recent] = x->chain_id;
        x->next_recent = (x->next_recent + 1u) % SG_LINK_RECENT;
        if (x->n_recent < SG_LINK_RECENT)
            ++x->n_recent;
    }
    x->chain_id = id;
    x->step = step;
    x->attempt = attempt;
}

void sg_link_executor_started(sg_link_executor *x, const subgoal_action_request_t *m)
{
    become(x, m->request_id, m->step, m->attempt);
    x->running = 1;
    x->have_final = 0;
}

void sg_link_executor_finished(sg_link_executor *x, const subgoal_action_status_t *final)
{
    /* a request that could not start ends here too: it is the last request now, so copies of
     * it get this status again (DONE) and copies of the one before are no longer answered
     * with a status that is not theirs */
    if (!has_request(x) || final->request_id != x->chain_id || final->step != x->step)
        become(x, final->request_id, final->step, final->attempt);
    x->running = 0;
    x->have_final = 1;
    x->final = *final;
}

void sg_rate_limit_init(sg_rate_limit *rl, int64_t window_us, uint32_t burst)
{
    memset(rl, 0, sizeof *rl);
    rl->window_us = window_us;
    rl->burst = burst;
}

int sg_rate_limit_allow(sg_rate_limit *rl, int64_t now_us, uint32_t *suppressed)
{
    if (now_us - rl->start_us >= rl->window_us || now_us < rl->start_us) {
        rl->start_us = now_us;
        rl->used = 0;
    }
    if (rl->used >= rl->burst) {
        ++rl->suppressed;
        ++rl->total_suppressed;
        return 0;
    }
    ++rl->used;
    if (suppressed)
        *suppressed = rl->suppressed;
    rl->suppressed = 0;
    return 1;
}
