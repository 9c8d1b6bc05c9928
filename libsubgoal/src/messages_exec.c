/* The LCM messages of the executive for a controller (subgoal/messages.h, "for a controller"):
 * the refinement options a chain request asks for, the measured state of a robot_state_t, the
 * executive's action requests and chain results, and the result of a rejected request. */
#include "subgoal/messages.h"

#include <string.h>

/* --- texts ---------------------------------------------------------------------------------- */

/* Appends to a NUL-padded text field; stops at the end (the last byte stays NUL). */
static void text_append(uint8_t *t, size_t n, size_t *pos, const char *s)
{
    while (*s && *pos + 1u < n)
        t[(*pos)++] = (uint8_t)*s++;
}

/* Appends u in decimal. */
static void text_append_uint(uint8_t *t, size_t n, size_t *pos, uint32_t u)
{
    char digits[11]; /* a uint32_t has at most 10 */
    int k = 0;
    do {
        digits[k++] = (char)('0' + (int)(u % 10u));
        u /= 10u;
    } while (u && k < 10);
    while (k > 0) {
        char c[2];
        c[0] = digits[--k];
        c[1] = '\0';
        text_append(t, n, pos, c);
    }
}

/* Appends "[v]" (a negative v as 0). */
static void text_append_index(uint8_t *t, size_t n, size_t *pos, int32_t v)
{
    text_append(t, n, pos, "[");
    text_append_uint(t, n, pos, v < 0 ? 0u : (uint32_t)v);
    text_append(t, n, pos, "]");
}

/* --- the executive's messages --------------------------------------------------------------- */

void sg_msg_refine_options(const subgoal_chain_request_t *req, sg_refine_options *o)
{
    if (!o)
        return;
    sg_refine_defaults(o);
    o->max_actions = SG_MSG_MAX_ACTIONS;
    if (!req)
        return;
    o->strategy = req->strategy == SUBGOAL_CHAIN_REQUEST_T_STRATEGY_GREEDY ? SG_STRATEGY_GREEDY
                  : req->strategy == SUBGOAL_CHAIN_REQUEST_T_STRATEGY_DEFAULT
                      ? SG_STRATEGY_DEFAULT
                      : SG_STRATEGY_REFINED;
    o->budget = req->eval_budget > 0 ? (uint32_t)req->eval_budget : 1u;
    o->seed = (uint32_t)((uint64_t)req->seed ^ ((uint64_t)req->seed >> 32));
    o->horizon = req->horizon <= 0 ? SG_REFINE_HORIZON_ALL : (uint32_t)(req->horizon - 1);
}

void sg_msg_state_of(const subgoal_robot_state_t *m, sg_state *s)
{
    if (!s)
        return;
    memset(s, 0, sizeof *s);
    if (!m)
        return;
    s->value[SG_VAR_X] = m->x;
    s->value[SG_VAR_Y] = m->y;
    s->value[SG_VAR_PHI] = m->phi;
    s->value[SG_VAR_V] = m->v;
    s->valid = SG_STATE_BIT(SG_VAR_X) | SG_STATE_BIT(SG_VAR_Y) | SG_STATE_BIT(SG_VAR_PHI) |
               SG_STATE_BIT(SG_VAR_V);
    if (m->n_joints >= 2) {
        s->value[SG_VAR_Q1] = m->q[0];
        s->value[SG_VAR_Q2] = m->q[1];
        s->value[SG_VAR_DQ1] = m->dq[0];
        s->value[SG_VAR_DQ2] = m->dq[1];
        s->valid |= SG_STATE_BIT(SG_VAR_Q1) | SG_STATE_BIT(SG_VAR_Q2) |
                    SG_STATE_BIT(SG_VAR_DQ1) | SG_STATE_BIT(SG_VAR_DQ2);
    }
}

sg_status sg_msg_exec_action_request(const sg_executive *ex, int64_t request_id, int32_t attempt,
                                     int64_t utime, subgoal_action_request_t *msg)
{
    sg_exec_summary sum;
    sg_exec_step step;
    uint32_t k;
    sg_status st;
    if (!ex || !msg)
        return SG_E_NULL;
    if (attempt < 0)
        return SG_E_ARGUMENT;
    if ((st = sg_exec_current(ex, &step, &k)) != SG_OK ||
        (st = sg_exec_get_summary(ex, &sum)) != SG_OK)
        return st;
    if (sum.n_steps > SG_MSG_MAX_ACTIONS)
        return SG_E_MSG_CAPACITY;
    sg_msg_init_action_request(msg);
    msg->utime = utime;
    msg->request_id = request_id;
    msg->step = (int32_t)k;
    msg->attempt = attempt;
    msg->n_steps = (int32_t)sum.n_steps;
    msg->n_params = (int32_t)step.n_params;
    if ((st = sg_msg_set_name(msg->action_type, SG_MSG_NAME_BYTES, step.type->name)) != SG_OK)
        return st;
    memcpy(msg->params, step.params, step.n_params * sizeof msg->params[0]);
    msg->predicted_duration = step.predicted < 0.0 ? 0.0 : step.predicted; /* never negative */
    return SG_OK;
}

static int8_t result_status(sg_exec_end end)
{
    switch (end) {
    case SG_EXEC_SUCCEEDED: return SUBGOAL_CHAIN_RESULT_T_STATUS_SUCCEEDED;
    case SG_EXEC_TIMEOUT: return SUBGOAL_CHAIN_RESULT_T_STATUS_TIMEOUT;
    case SG_EXEC_NOT_ENDED: return SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING;
    default: return SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED;
    }
}

static int8_t result_step_status(sg_step_status s)
{
    return s == SG_STEP_SUCCEEDED ? SUBGOAL_CHAIN_RESULT_T_STEP_SUCCEEDED
           : s == SG_STEP_FAILED  ? SUBGOAL_CHAIN_RESULT_T_STEP_FAILED
                                  : SUBGOAL_CHAIN_RESULT_T_STEP_NOT_RUN;
}

sg_status sg_msg_exec_result(const sg_executive *ex, int64_t request_id, int8_t strategy,
                             int64_t utime, const char *text, subgoal_chain_result_t *res)
{
    sg_exec_summary sum;
    uint32_t k;
    sg_status st;
    if (!ex || !res)
        return SG_E_NULL;
    if ((st = sg_exec_get_summary(ex, &sum)) != SG_OK)
        return st;
    if (sum.n_steps > SG_MSG_MAX_ACTIONS)
        return SG_E_MSG_CAPACITY;
    sg_msg_init_chain_result(res);
    res->utime = utime;
    res->request_id = request_id;
    res->strategy = strategy;
    res->status = result_status(sum.end);
    res->error_code = (int32_t)sum.code;
    res->failed_step = sum.end == SG_EXEC_SUCCEEDED || sum.end == SG_EXEC_NOT_ENDED
                           ? -1 : sum.failed_step;
    res->n_steps = (int32_t)sum.n_steps;
    for (k = 0; k < sum.n_steps; ++k) {
        sg_exec_step s;
        if ((st = sg_exec_step_info(ex, k, &s)) != SG_OK)
            return st;
        if ((st = sg_msg_set_name(res->action_type[k], SG_MSG_NAME_BYTES, s.type->name)) != SG_OK)
            return st;
        res->step_status[k] = result_step_status(s.status);
        if (s.status == SG_STEP_NOT_RUN)
            continue;
        res->predicted_duration[k] = s.predicted < 0.0 ? 0.0 : s.predicted;
        res->executed_duration[k] = s.executed;
        res->n_params[k] = (int32_t)s.n_params;
        memcpy(res->params[k], s.params, s.n_params * sizeof res->params[k][0]);
        res->evaluations[k] = (int32_t)s.evaluations;
    }
    res->predicted_total = sum.predicted_total < 0.0 ? 0.0 : sum.predicted_total;
    res->executed_total = sum.executed_total;
    if (text && text[0]) {
        sg_msg_set_text(res->error_text, SG_MSG_TEXT_BYTES, text);
    } else if (sum.code != SG_OK) {
        size_t pos = 0;
        text_append(res->error_text, SG_MSG_TEXT_BYTES, &pos, sg_status_name(sum.code));
        if (sum.failed_step >= 0) { /* 1-based, as the other texts of a result */
            text_append(res->error_text, SG_MSG_TEXT_BYTES, &pos, " at step ");
            text_append_uint(res->error_text, SG_MSG_TEXT_BYTES, &pos,
                             (uint32_t)sum.failed_step + 1u);
        }
    }
    return SG_OK;
}

void sg_msg_result_reject(int64_t request_id, int64_t utime, sg_status error,
                          const sg_msg_error *err, subgoal_chain_result_t *res)
{
    size_t pos = 0;
    if (!res)
        return;
    sg_msg_init_chain_result(res);
    res->utime = utime;
    res->request_id = request_id;
    res->status = SUBGOAL_CHAIN_RESULT_T_STATUS_REJECTED;
    res->error_code = (int32_t)error;
    text_append(res->error_text, SG_MSG_TEXT_BYTES, &pos, sg_status_name(error));
    if (err && err->field && err->field[0]) {
        text_append(res->error_text, SG_MSG_TEXT_BYTES, &pos, " ");
        text_append(res->error_text, SG_MSG_TEXT_BYTES, &pos, err->field);
        if (err->index >= 0)
            text_append_index(res->error_text, SG_MSG_TEXT_BYTES, &pos, err->index);
        if (err->sub >= 0)
            text_append_index(res->error_text, SG_MSG_TEXT_BYTES, &pos, err->sub);
    }
}
