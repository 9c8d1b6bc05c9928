/* sg_controller: the step side. The executive's current step goes out as an action request,
 * retransmitted and queried by the link's timers; every action status and state is classified
 * against the running step and counted; a taken final status goes to the executive, and the
 * next step's request goes out at once (controller.h). */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>

#include "controller.h"

/* --- action requests ------------------------------------------------------------------------ */

/* Sends the current step's request as attempt c->ls.attempts. 0, or -1 if the chain ended. */
static int transmit(sgc *c, int64_t now_us)
{
    size_t len = 0;
    int32_t attempt = c->ls.attempts;
    sg_status st = sg_msg_exec_action_request(c->ex, c->id, attempt, sgc_epoch_utime(), &c->ar);
    if (st == SG_OK)
        st = sg_msg_encode_action_request(&c->ar, c->buf, sizeof c->buf, &len);
    if (st != SG_OK) {
        char text[SGC_TEXT];
        snprintf(text, sizeof text, "action request of step %d: %s", (int)c->ls.step + 1,
                 sg_status_name(st));
        sgc_abort_chain(c, SG_EXEC_ABORTED, st, text);
        return -1;
    }
    if (lcm_publish(c->lc, SG_CHANNEL_ACTION_REQUEST, c->buf, (unsigned)len) != 0) {
        ++c->publish_failed; /* the link's retransmission covers it */
        sgc_note(c, SGC_LK_PUBLISH, "chain %lld step %d: publishing attempt %d failed",
                 (long long)c->id, (int)c->ls.step + 1, (int)attempt);
    }
    c->t_out = sgc_mono_now();
    sg_link_step_sent(&c->ls, &c->cfg, now_us);
    ++c->sent;
    if (attempt > 0 && c->ls.acked) {
        ++c->queries;
        sgc_note(c, SGC_LK_QUERY, "chain %lld step %d: attempt %d sent as a query (acknowledged, "
                                  "then silent for %.0f ms)", (long long)c->id,
                 (int)c->ls.step + 1, (int)attempt, (double)(now_us - c->ls.life_us) / 1000.0);
    } else if (attempt > 0) {
        ++c->retransmissions;
        sgc_note(c, SGC_LK_RETRANSMIT, "chain %lld step %d: attempt %d sent (not acknowledged "
                                       "%.0f ms after the first)", (long long)c->id,
                 (int)c->ls.step + 1, (int)attempt, (double)(now_us - c->step_t0) / 1000.0);
    }
    return 0;
}

int sgc_begin_step(sgc *c)
{
    uint32_t k = 0;
    int64_t now = sgc_mono_us();
    sg_exec_current(c->ex, NULL, &k);
    sg_link_step_begin(&c->ls, &c->cfg, c->id, (int32_t)k, now);
    c->step_t0 = now;
    return transmit(c, now);
}

void sgc_log_step_sent(const sgc *c)
{
    sg_exec_step s;
    uint32_t k = 0;
    if (sg_exec_current(c->ex, &s, &k) != SG_OK)
        return;
    fprintf(stderr, "sg_controller: chain %lld step %u/%u sent: %s, predicted %.3f s, "
                    "%u evaluations\n", (long long)c->id, (unsigned)k + 1u, (unsigned)c->n_steps,
            s.type->name, s.predicted, (unsigned)s.evaluations);
}

int64_t sgc_step_timers(sgc *c, int64_t now)
{
    int64_t wait = SGC_MAX_WAIT_US, due, expiry;
    if (!c->active)
        return wait;
    if (sg_link_step_expired(&c->ls, &c->cfg, now)) {
        char text[SGC_TEXT];
        if (c->ls.acked)
            snprintf(text, sizeof text, "no sign of life of step %d for %.1f s",
                     (int)c->ls.step + 1, c->timeout_s);
        else
            snprintf(text, sizeof text, "no answer for step %d within %.1f s",
                     (int)c->ls.step + 1, c->timeout_s);
        sgc_abort_chain(c, SG_EXEC_TIMEOUT, SG_OK, text);
        return -1;
    }
    if (sg_link_step_due(&c->ls, now) && transmit(c, now) != 0)
        return -1;
    if (!c->active)
        return wait;
    due = c->ls.next_us - now;
    expiry = c->ls.life_us + c->cfg.timeout_us - now;
    if (due < wait)
        wait = due;
    if (expiry < wait)
        wait = expiry;
    return wait < 0 ? 0 : wait;
}

/* --- statuses and states ---------------------------------------------------------------------- */

/* Before any chain there is no step: everything fresh is another's. */
static sg_link_verdict no_step_verdict(const sgc *c, int64_t utime, int64_t now_utime)
{
    return sg_link_fresh(&c->cfg, utime, now_utime) ? SG_LINK_OTHER : SG_LINK_STALE;
}

static void log_status_verdict(sgc *c, sg_link_verdict v, const subgoal_action_status_t *m,
                               int64_t now_utime)
{
    char detail[SGC_TEXT];
    if (v == SG_LINK_OTHER && !c->verbose)
        return; /* the normal traffic of other steps and chains */
    detail[0] = '\0';
    if (v == SG_LINK_STALE)
        snprintf(detail, sizeof detail, ", utime %.3f s from the local clock",
                 ((double)m->utime - (double)now_utime) * 1e-6);
    else if (v == SG_LINK_UNSENT)
        snprintf(detail, sizeof detail, ", %d attempts sent", (int)c->ls.attempts);
    else if (v == SG_LINK_MISMATCH)
        snprintf(detail, sizeof detail, ", its state is of request %lld step %d",
                 (long long)m->state.request_id, (int)m->state.step + 1);
    else if (v == SG_LINK_OUT_OF_ORDER)
        snprintf(detail, sizeof detail, ", state seq %lld older than %lld",
                 (long long)m->state.seq, (long long)c->ls.last_seq);
    sgc_note(c, SGC_LK_STATUS_V + (int)v - 1, "action status ignored (%s): request %lld step %d "
                                              "attempt %d %s%s", sg_link_verdict_name(v),
             (long long)m->request_id, (int)m->step + 1, (int)m->attempt,
             sgc_status_word(m->status), detail);
}

static void log_state_verdict(sgc *c, sg_link_verdict v, const subgoal_robot_state_t *m,
                              int64_t now_utime)
{
    char detail[SGC_TEXT];
    if (v == SG_LINK_OTHER && !c->verbose)
        return; /* states between actions (request 0) and of other steps */
    detail[0] = '\0';
    if (v == SG_LINK_STALE)
        snprintf(detail, sizeof detail, ", utime %.3f s from the local clock",
                 ((double)m->utime - (double)now_utime) * 1e-6);
    else if (v == SG_LINK_OUT_OF_ORDER)
        snprintf(detail, sizeof detail, ", not above %lld", (long long)c->ls.last_seq);
    sgc_note(c, SGC_LK_STATE_V + (int)v - 1, "state ignored (%s): request %lld step %d seq %lld%s",
             sg_link_verdict_name(v), (long long)m->request_id, (int)m->step + 1,
             (long long)m->seq, detail);
}

/* The next step's request has gone out: the loop overhead since the status came in at t0. */
static void record_overhead(sgc *c, double t0)
{
    double us = (c->t_out - t0) * 1e6;
    if (c->n_overhead < SGC_MAX_SAMPLES)
        c->overhead_us[c->n_overhead++] = us;
    if (c->n_chain_overhead < SG_MSG_MAX_ACTIONS)
        c->chain_overhead[c->n_chain_overhead++] = us;
}

/* The chain has ended with the taken final status m: its final result. */
static void end_after(sgc *c, const subgoal_action_status_t *m, const char *reason)
{
    sg_exec_summary sum;
    char text[SGC_TEXT];
    if (sg_exec_get_summary(c->ex, &sum) == SG_OK && sum.end == SG_EXEC_FAILED &&
        sum.code == SG_OK) { /* the executor said so */
        snprintf(text, sizeof text, "step %d failed (reason %d): %s", (int)sum.failed_step + 1,
                 (int)m->reason, reason);
        sgc_end_chain(c, text);
        return;
    }
    sgc_end_chain(c, NULL);
}

/* The taken final status of the running step: report it, then send the next step at once. */
static void take_final(sgc *c, const subgoal_action_status_t *m, double t0)
{
    sg_state state;
    sg_step_report rep;
    sg_exec_step info;
    char reason[SG_MSG_TEXT_BYTES], text[SGC_TEXT];
    uint32_t k = (uint32_t)c->ls.step;
    int32_t attempts = c->ls.attempts;
    int failed = m->status == SUBGOAL_ACTION_STATUS_T_STATUS_FAILED;
    sg_status st;
    if (sg_msg_get_name(m->reason_text, SG_MSG_TEXT_BYTES, reason, sizeof reason) != SG_OK)
        reason[0] = '\0';
    sg_msg_state_of(&m->state, &state);
    rep.step = k;
    rep.succeeded = !failed;
    rep.duration = m->duration;
    rep.state = &state;
    st = sg_exec_report(c->ex, &rep);
    if (st != SG_OK) {
        snprintf(text, sizeof text, "report of step %u: %s", (unsigned)k + 1u,
                 sg_status_name(st));
        sgc_abort_chain(c, SG_EXEC_ABORTED, st, text);
        return;
    }
    if (sg_exec_phase_of(c->ex) == SG_EXEC_READY) {
        if (sgc_begin_step(c) != 0) /* the next request goes out first: the overhead ends here */
            return;
        record_overhead(c, t0);
        sgc_publish_running(c);
    }
    if (sg_exec_step_info(c->ex, k, &info) == SG_OK)
        fprintf(stderr, "sg_controller: chain %lld step %u/%u %s: executed %.3f s, predicted "
                        "%.3f s, %u ids bound (%u clamped), attempts %d%s%s\n",
                (long long)c->id, (unsigned)k + 1u, (unsigned)c->n_steps,
                failed ? "failed" : "succeeded", m->duration, info.predicted,
                (unsigned)info.n_bound, (unsigned)info.n_clamped, (int)attempts,
                failed ? ": " : "", failed ? reason : "");
    if (sg_exec_phase_of(c->ex) == SG_EXEC_READY)
        sgc_log_step_sent(c);
    else
        end_after(c, m, reason);
}

void sgc_on_status(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    double t0 = sgc_mono_now();
    sgc *c = user;
    subgoal_action_status_t m;
    sg_msg_error err;
    sg_link_verdict v;
    int64_t now_utime;
    (void)channel;
    if (sg_msg_decode_action_status(rbuf->data, rbuf->data_size, &m, &err) != SG_OK) {
        ++c->malformed[SGC_CH_STATUS];
        sgc_note(c, SGC_LK_MALFORMED_STATUS, "malformed action status ignored: %s%s%s",
                 sg_status_name(err.status), err.field && err.field[0] ? " field " : "",
                 err.field ? err.field : "");
        return;
    }
    now_utime = sgc_epoch_utime();
    v = c->ever ? sg_link_step_status(&c->ls, &c->cfg, &m, sgc_mono_us(), now_utime)
                : no_step_verdict(c, m.utime, now_utime);
    ++c->verdicts[SGC_CH_STATUS][v];
    if (v != SG_LINK_TAKE) {
        log_status_verdict(c, v, &m, now_utime);
        return;
    }
    if (m.status == SUBGOAL_ACTION_STATUS_T_STATUS_ACCEPTED ||
        m.status == SUBGOAL_ACTION_STATUS_T_STATUS_RUNNING) {
        if (c->verbose)
            fprintf(stderr, "sg_controller: chain %lld step %d: %s (attempt %d), %.3f s\n",
                    (long long)m.request_id, (int)m.step + 1, sgc_status_word(m.status),
                    (int)m.attempt, m.duration);
        return;
    }
    take_final(c, &m, t0);
}

void sgc_on_state(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    sgc *c = user;
    subgoal_robot_state_t m;
    sg_msg_error err;
    sg_link_verdict v;
    int64_t now_utime;
    (void)channel;
    if (sg_msg_decode_robot_state(rbuf->data, rbuf->data_size, &m, &err) != SG_OK) {
        ++c->malformed[SGC_CH_STATE];
        sgc_note(c, SGC_LK_MALFORMED_STATE, "malformed robot state ignored: %s%s%s",
                 sg_status_name(err.status), err.field && err.field[0] ? " field " : "",
                 err.field ? err.field : "");
        return;
    }
    now_utime = sgc_epoch_utime();
    v = c->ever ? sg_link_step_state(&c->ls, &c->cfg, &m, sgc_mono_us(), now_utime)
                : no_step_verdict(c, m.utime, now_utime);
    ++c->verdicts[SGC_CH_STATE][v];
    if (v != SG_LINK_TAKE)
        log_state_verdict(c, v, &m, now_utime);
}
