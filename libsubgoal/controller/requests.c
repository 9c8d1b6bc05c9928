/* sg_controller: the chain side. A chain request is deduplicated by request id (a copy of the
 * running chain's request gets its RUNNING result, a copy of one of the last answered requests
 * its final result again), decoded and checked (stale, id 0, busy, budget), built into a chain
 * with the model tables and started in the executive, which refines it (controller.h). */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>

#include "controller.h"

static void start_chain(sgc *c)
{
    const subgoal_chain_request_t *in = &c->in;
    sg_refine_options o;
    sg_msg_error err;
    int64_t id = in->request_id;
    sg_status st = sg_msg_build_chain(in, &c->reg, c->models->entries, c->models->n_entries,
                                      c->chain, &err);
    if (st != SG_OK) {
        sgc_reject(c, id, st, &err, NULL,
                   st == SG_E_NO_MODEL ? "no model table of that name" : NULL);
        return;
    }
    sg_msg_refine_options(in, &o);
    /* from here on, messages of this chain's first step are classified against it */
    sg_link_step_begin(&c->ls, &c->cfg, id, 0, sgc_mono_us());
    st = sg_exec_start(c->ex, c->chain, &o);
    if (st != SG_OK) {
        sgc_reject(c, id, st, NULL, NULL, "the executive cannot start the chain");
        return;
    }
    c->active = 1;
    c->ever = 1;
    c->id = id;
    c->strategy = in->strategy;
    c->n_steps = (uint32_t)in->n_actions;
    c->t_start = sgc_mono_now();
    c->n_chain_overhead = 0;
    ++c->cr_accepted;
    fprintf(stderr, "sg_controller: chain %lld accepted: %d actions, %u free, strategy %s, "
                    "horizon %d, budget %d, seed %lld\n", (long long)id, (int)in->n_actions,
            (unsigned)sg_chain_n_free(c->chain), sgc_strategy_word(in->strategy),
            (int)in->horizon, (int)in->eval_budget, (long long)in->seed);
    if (sg_exec_phase_of(c->ex) != SG_EXEC_READY) { /* the first refinement failed */
        sgc_end_chain(c, NULL);
        return;
    }
    if (sgc_begin_step(c) != 0)
        return;
    sgc_publish_running(c);
    sgc_log_step_sent(c);
}

/* A copy of the running chain's request or of one answered before: answered again. 1 if it was
 * one (id as read from the bytes, 0 if none). */
static int answer_copy(sgc *c, int64_t id)
{
    const subgoal_chain_result_t *old;
    if (c->active && id == c->id) { /* a copy of the running chain's request */
        ++c->cr_copies;
        sgc_publish_running(c);
        sgc_note(c, SGC_LK_COPY, "chain request %lld: a copy of the running chain (step %d); "
                                 "RUNNING result published", (long long)id, (int)c->ls.step + 1);
        return 1;
    }
    if (id != 0 && (old = sgc_ring_find(c, id)) != NULL) { /* answered before */
        ++c->cr_repeats;
        c->out = *old;
        sgc_publish_result(c, &c->out); /* re-stamped */
        sgc_note(c, SGC_LK_REPEAT, "chain request %lld: answered before; its final result (%s) "
                                   "published again", (long long)id,
                 sgc_result_word(old->status));
        return 1;
    }
    return 0;
}

/* Rejects the decoded request c->in with code st for field (a check of the request itself). */
static void reject_field(sgc *c, int64_t id, sg_status st, const char *field, const char *why)
{
    sg_msg_error e;
    e.status = st;
    e.field = field;
    e.index = -1;
    e.sub = -1;
    sgc_reject(c, id, st, &e, NULL, why);
}

/* The checks of a decoded request (c->in) before it may start: 0 if it passed, else 1 after
 * its rejection. */
static int check_request(sgc *c, int64_t id, int64_t now_utime)
{
    char why[SGC_TEXT];
    if (!sg_link_fresh(&c->cfg, c->in.utime, now_utime)) {
        ++c->cr_stale;
        snprintf(why, sizeof why, "utime %.3f s from the local clock (--max-age %.1f s)",
                 ((double)c->in.utime - (double)now_utime) * 1e-6,
                 (double)c->cfg.max_age_us * 1e-6);
        reject_field(c, id, SG_E_MSG_STALE, "utime", why);
        return 1;
    }
    if (id == 0) { /* 0 means "no chain" in states and in the executor's bookkeeping */
        reject_field(c, id, SG_E_MSG_INVALID, "request_id", "request id 0 is reserved");
        return 1;
    }
    if (c->active) {
        ++c->cr_busy;
        snprintf(why, sizeof why, "SG_E_CAPACITY busy with chain %lld", (long long)c->id);
        sgc_reject(c, id, SG_E_CAPACITY, NULL, why,
                   "one chain at a time; the running chain goes on");
        return 1;
    }
    if (c->in.eval_budget > c->max_budget) {
        snprintf(why, sizeof why, "%d evaluations per refinement, above --max-budget %d",
                 (int)c->in.eval_budget, (int)c->max_budget);
        reject_field(c, id, SG_E_MSG_INVALID, "eval_budget", why);
        return 1;
    }
    return 0;
}

void sgc_on_chain_request(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    sgc *c = user;
    sg_msg_error err;
    sg_status st;
    int64_t id = 0, now_utime = sgc_epoch_utime();
    (void)channel;
    ++c->cr_received;
    if (sg_msg_peek_request_id(rbuf->data, rbuf->data_size, &id) != SG_OK)
        id = 0;
    if (answer_copy(c, id))
        return;
    st = sg_msg_decode_chain_request(rbuf->data, rbuf->data_size, &c->reg, &c->in, &err);
    if (st != SG_OK) {
        ++c->cr_malformed;
        if (id == 0 && !sg_rate_limit_allow(&c->rl_anon, sgc_mono_us(), NULL)) {
            ++c->cr_unanswered;
            return;
        }
        sgc_reject(c, id, st, &err, NULL, NULL);
        return;
    }
    if (check_request(c, id, now_utime))
        return;
    start_chain(c);
}
