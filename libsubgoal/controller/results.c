/* sg_controller: chain results: encoding and publishing (with a fallback for results that cannot
 * be encoded), the ring of the last answered requests' final results, rejections and the end of
 * the running chain (controller.h). */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>

#include "controller.h"

/* Replaces a result that cannot be encoded by one that can: the same id, status RUNNING (for
 * progress) or FAILED (for a final result), no steps, the reason in error_text. */
static void fallback_result(sgc *c, subgoal_chain_result_t *res, sg_status why,
                            const sg_msg_error *err, const char *what)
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
    res->utime = sgc_epoch_utime();
    res->request_id = id;
    res->strategy = strategy >= SUBGOAL_CHAIN_REQUEST_T_STRATEGY_DEFAULT &&
                            strategy <= SUBGOAL_CHAIN_REQUEST_T_STRATEGY_REFINED
                        ? strategy : SUBGOAL_CHAIN_REQUEST_T_STRATEGY_DEFAULT;
    res->status = status == SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING
                      ? SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING
                      : SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED;
    res->error_code = (int32_t)why;
    sg_msg_set_text(res->error_text, SG_MSG_TEXT_BYTES, text);
    ++c->unencodable;
    fprintf(stderr, "sg_controller: chain %lld: %s; published as %s\n", (long long)id, text,
            sgc_result_word(res->status));
}

void sgc_publish_result(sgc *c, subgoal_chain_result_t *res)
{
    size_t len = 0;
    sg_msg_error err;
    sg_status st;
    res->utime = sgc_epoch_utime();
    st = sg_msg_check_chain_result(res, &err);
    if (st == SG_OK)
        st = sg_msg_encode_chain_result(res, c->buf, sizeof c->buf, &len);
    if (st != SG_OK) {
        fallback_result(c, res, st, &err, "result not encodable");
        if ((st = sg_msg_encode_chain_result(res, c->buf, sizeof c->buf, &len)) != SG_OK) {
            fprintf(stderr, "sg_controller: chain %lld: no result can be encoded: %s\n",
                    (long long)res->request_id, sg_status_name(st));
            return;
        }
    }
    if (lcm_publish(c->lc, SG_CHANNEL_CHAIN_RESULT, c->buf, (unsigned)len) != 0) {
        ++c->publish_failed;
        sgc_note(c, SGC_LK_PUBLISH, "chain %lld: publishing the result failed",
                 (long long)res->request_id);
    }
}

/* --- the ring of final results ---------------------------------------------------------------- */

/* The ring's slot of request id, or ring_n when it has none. */
static size_t ring_index(const sgc *c, int64_t id)
{
    size_t i;
    for (i = 0; i < c->ring_n; ++i)
        if (c->ring[i].request_id == id)
            return i;
    return c->ring_n;
}

const subgoal_chain_result_t *sgc_ring_find(const sgc *c, int64_t id)
{
    size_t i = ring_index(c, id);
    return i < c->ring_n ? &c->ring[i] : NULL;
}

/* Remembers a final answer (id 0 is no request's: never). */
static void ring_add(sgc *c, const subgoal_chain_result_t *res)
{
    size_t i;
    if (res->request_id == 0)
        return;
    i = ring_index(c, res->request_id);
    if (i == c->ring_n) {
        i = c->ring_next;
        c->ring_next = (c->ring_next + 1u) % SGC_RING;
        if (c->ring_n < SGC_RING)
            ++c->ring_n;
    }
    c->ring[i] = *res;
}

/* --- answers ------------------------------------------------------------------------------------ */

void sgc_reject(sgc *c, int64_t id, sg_status st, const sg_msg_error *err, const char *text,
                const char *why)
{
    sg_msg_result_reject(id, sgc_epoch_utime(), st, err, &c->out);
    if (text)
        sg_msg_set_text(c->out.error_text, SG_MSG_TEXT_BYTES, text);
    ++c->rejected;
    sgc_note(c, SGC_LK_REJECTED, "chain request %lld rejected: %s (%s)%s%s", (long long)id,
             (const char *)c->out.error_text, sg_strerror(st), why ? ": " : "", why ? why : "");
    sgc_publish_result(c, &c->out);
    ring_add(c, &c->out);
}

void sgc_publish_running(sgc *c)
{
    sg_status st = sg_msg_exec_result(c->ex, c->id, c->strategy, sgc_epoch_utime(), NULL,
                                      &c->out);
    if (st != SG_OK) {
        c->out.request_id = c->id;
        c->out.strategy = c->strategy;
        c->out.status = SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING;
        fallback_result(c, &c->out, st, NULL, "progress not available");
    }
    sgc_publish_result(c, &c->out);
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

void sgc_end_chain(sgc *c, const char *text)
{
    subgoal_chain_result_t *out = &c->out;
    sg_status st = sg_msg_exec_result(c->ex, c->id, c->strategy, sgc_epoch_utime(), text, out);
    if (st != SG_OK) {
        out->request_id = c->id;
        out->strategy = c->strategy;
        out->status = SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED;
        fallback_result(c, out, st, NULL, "result not available");
    }
    if (out->status == SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING) { /* cannot happen: DONE */
        out->status = SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED;
        fallback_result(c, out, SG_E_EXEC_PHASE, NULL, "chain not ended");
    }
    sgc_publish_result(c, out);
    ring_add(c, out);
    c->active = 0;
    c->ls.finished = 1; /* late messages of its last step are duplicates, never taken */
    ++c->chains;
    if (out->status == SUBGOAL_CHAIN_RESULT_T_STATUS_SUCCEEDED)
        ++c->succeeded;
    else if (out->status == SUBGOAL_CHAIN_RESULT_T_STATUS_TIMEOUT)
        ++c->timed_out;
    else
        ++c->failed;
    fprintf(stderr, "sg_controller: chain %lld %s: %d steps, predicted %.3f s, executed %.3f s, "
                    "loop overhead median %.0f us over %u transitions%s%s\n",
            (long long)c->id, sgc_result_word(out->status), (int)out->n_steps,
            out->predicted_total, out->executed_total,
            median(c->chain_overhead, c->n_chain_overhead), (unsigned)c->n_chain_overhead,
            out->error_text[0] ? ": " : "", (const char *)out->error_text);
}

void sgc_abort_chain(sgc *c, sg_exec_end end, sg_status code, const char *text)
{
    sg_status st = sg_exec_abort(c->ex, end, code);
    if (st != SG_OK)
        fprintf(stderr, "sg_controller: chain %lld: sg_exec_abort: %s\n", (long long)c->id,
                sg_status_name(st));
    sgc_end_chain(c, text);
}
