/* The receding-horizon executive (subgoal/executive.h). No heap, no stdio, no clock. */
#include "subgoal/executive.h"

#include <math.h>
#include <string.h>

/* A free id as the chain had it when started: measured values are clamped into this range. */
typedef struct free_spec {
    int32_t id;
    int angular;
    sg_real lo, hi;
} free_spec;

struct sg_executive {
    size_t max_actions, max_ids;
    sg_refine_options opt; /* as given to sg_exec_start (first_action, x0 set per step) */
    void *ws;
    size_t ws_bytes;
    sg_chain *chain;
    sg_exec_phase phase;
    uint32_t step;        /* the current step while READY */
    sg_real *x;           /* the decision vector: max_ids */
    size_t n_x;
    int have_x;           /* x is a refined vector (a warm start for the next refinement) */
    int fixed;            /* DEFAULT strategy with the caller's values: keep them, no defaults */
    int32_t *saved_id;    /* scratch for re-mapping x after binding: max_ids each */
    sg_real *saved_x;
    int32_t *bound_now;   /* ids bound in this round: max_ids */
    sg_real *per_action;  /* max_actions */
    free_spec *spec;      /* max_ids */
    size_t n_spec;
    sg_exec_step *steps;  /* max_actions */
    sg_exec_summary sum;
};

static size_t layout(size_t max_actions, size_t max_ids, size_t ws_bytes, size_t *off)
{
    size_t o = SG_ALIGN_UP(sizeof(sg_executive));
    off[0] = o; /* refinement workspace */
    o += SG_ALIGN_UP(ws_bytes);
    off[1] = o; /* x */
    o += SG_ALIGN_UP(max_ids * sizeof(sg_real));
    off[2] = o; /* saved_id */
    o += SG_ALIGN_UP(max_ids * sizeof(int32_t));
    off[3] = o; /* saved_x */
    o += SG_ALIGN_UP(max_ids * sizeof(sg_real));
    off[4] = o; /* bound_now */
    o += SG_ALIGN_UP(max_ids * sizeof(int32_t));
    off[5] = o; /* per_action */
    o += SG_ALIGN_UP(max_actions * sizeof(sg_real));
    off[6] = o; /* spec */
    o += SG_ALIGN_UP(max_ids * sizeof(free_spec));
    off[7] = o; /* steps */
    o += SG_ALIGN_UP(max_actions * sizeof(sg_exec_step));
    return o;
}

static size_t workspace_bytes(size_t max_actions, size_t max_ids, const sg_refine_options *o)
{
    sg_refine_options w = *o;
    if (max_actions < 1u || max_actions > SG_REFINE_MAX_ACTIONS || max_ids < 1u ||
        max_ids > SG_REFINE_MAX_FREE)
        return 0;
    if (w.max_actions < max_actions)
        w.max_actions = (uint32_t)max_actions;
    return sg_refine_workspace_size(max_ids, &w);
}

size_t sg_exec_size(size_t max_actions, size_t max_ids, const sg_refine_options *o)
{
    size_t off[8], ws;
    if (!o)
        return 0;
    ws = workspace_bytes(max_actions, max_ids, o);
    return ws == 0u ? 0u : layout(max_actions, max_ids, ws, off);
}

sg_status sg_exec_init(void *mem, size_t mem_bytes, size_t max_actions, size_t max_ids,
                       const sg_refine_options *o, sg_executive **out)
{
    unsigned char *p = (unsigned char *)mem;
    sg_executive *ex;
    size_t off[8], ws, need;
    if (!mem || !o || !out)
        return SG_E_NULL;
    *out = NULL;
    if (((uintptr_t)mem % SG_ALIGN) != 0u)
        return SG_E_ALIGNMENT;
    ws = workspace_bytes(max_actions, max_ids, o);
    if (ws == 0u)
        return SG_E_ARGUMENT;
    need = layout(max_actions, max_ids, ws, off);
    if (mem_bytes < need)
        return SG_E_WORKSPACE;
    ex = (sg_executive *)(void *)p;
    memset(ex, 0, sizeof *ex);
    ex->max_actions = max_actions;
    ex->max_ids = max_ids;
    ex->ws = p + off[0];
    ex->ws_bytes = ws;
    ex->x = (sg_real *)(void *)(p + off[1]);
    ex->saved_id = (int32_t *)(void *)(p + off[2]);
    ex->saved_x = (sg_real *)(void *)(p + off[3]);
    ex->bound_now = (int32_t *)(void *)(p + off[4]);
    ex->per_action = (sg_real *)(void *)(p + off[5]);
    ex->spec = (free_spec *)(void *)(p + off[6]);
    ex->steps = (sg_exec_step *)(void *)(p + off[7]);
    ex->phase = SG_EXEC_IDLE;
    *out = ex;
    return SG_OK;
}

sg_exec_phase sg_exec_phase_of(const sg_executive *ex)
{
    return ex ? ex->phase : SG_EXEC_IDLE;
}

const sg_chain *sg_exec_chain(const sg_executive *ex)
{
    return ex && ex->phase != SG_EXEC_IDLE ? ex->chain : NULL;
}

static void end_chain(sg_executive *ex, sg_exec_end end, sg_status code, int32_t failed_step)
{
    ex->sum.end = end;
    ex->sum.code = code;
    ex->sum.failed_step = failed_step;
    ex->phase = SG_EXEC_DONE;
}

/* Refines from step k and makes it ready, or ends the chain FAILED with the reason. */
static void prepare_step(sg_executive *ex, uint32_t k)
{
    sg_refine_options o = ex->opt;
    sg_refine_result r;
    sg_exec_step *s = &ex->steps[k];
    size_t n_free = sg_chain_n_free(ex->chain), n_act = sg_chain_n_actions(ex->chain), i;
    sg_real rest = 0.0;
    sg_status st, refined;
    int warm;
    o.first_action = k;
    o.seed = ex->opt.seed + k;
    /* warm start: the previous solution's values of the remaining ids are the start point, so
     * the first incumbent of the branch and bound (COLD_START: the default values after step 0,
     * for comparisons). The default strategy recomputes its values (a HOLD follows the measured
     * start), unless the caller fixed them */
    warm = k == 0u || !(o.flags & SG_REFINE_FLAG_COLD_START);
    o.x0 = ex->have_x && n_free == ex->n_x &&
                   ((o.strategy != SG_STRATEGY_DEFAULT && warm) || ex->fixed)
               ? ex->x : NULL;
    memset(&r, 0, sizeof r);
    r.x = ex->x;
    r.n_x = ex->max_ids;
    r.per_action = ex->per_action;
    r.n_per_action = ex->max_actions;
    refined = sg_refine(ex->chain, &o, ex->ws, ex->ws_bytes, &r);
    if (refined != SG_OK && refined != SG_E_NOT_CONVERGED) {
        end_chain(ex, SG_EXEC_FAILED, refined, (int32_t)k);
        return;
    }
    ex->n_x = n_free;
    ex->have_x = 1;
    for (i = k; i < n_act; ++i)
        rest += ex->per_action[i];
    if (!isfinite(rest) || !isfinite(r.total)) {
        end_chain(ex, SG_EXEC_FAILED, SG_E_EXEC_NONFINITE_SUM, (int32_t)k);
        return;
    }
    s->n_params = s->type->n_params;
    st = sg_chain_action_params(ex->chain, k, ex->x, ex->n_x, s->params, s->n_params);
    if (st != SG_OK) {
        end_chain(ex, SG_EXEC_FAILED, st, (int32_t)k);
        return;
    }
    s->status = SG_STEP_SENT;
    s->predicted = ex->per_action[k];
    s->predicted_rest = rest;
    s->evaluations = r.evaluations;
    s->certified = r.certified;
    s->deadline_hit = r.deadline_hit;
    s->refine_status = refined; /* not st: that is sg_chain_action_params' */
    if (k == 0u)
        ex->sum.predicted_total = r.total;
    ex->step = k;
    ex->phase = SG_EXEC_READY;
}

sg_status sg_exec_start(sg_executive *ex, sg_chain *chain, const sg_refine_options *o)
{
    size_t n_act, n_free, k;
    sg_refine_options w;
    sg_status st;
    if (!ex || !chain || !o)
        return SG_E_NULL;
    n_act = sg_chain_n_actions(chain);
    n_free = sg_chain_n_free(chain);
    if (n_act == 0u)
        return SG_E_ARGUMENT;
    if (n_act > ex->max_actions || sg_chain_n_ids(chain) > ex->max_ids)
        return SG_E_CAPACITY;
    w = *o;
    if (w.max_actions < ex->max_actions)
        w.max_actions = (uint32_t)ex->max_actions;
    {
        size_t need = sg_refine_workspace_size(n_free, &w);
        if (need == 0u)
            return SG_E_ARGUMENT;
        if (need > ex->ws_bytes)
            return SG_E_WORKSPACE;
    }
    if ((st = sg_chain_validate(chain)) != SG_OK)
        return st;
    ex->chain = chain;
    ex->opt = w;
    ex->opt.x0 = NULL;
    ex->opt.first_action = 0;
    ex->n_x = 0;
    ex->have_x = 0;
    ex->fixed = 0;
    if (o->x0) { /* the caller's start point: step 0's warm start; with DEFAULT, the values */
        for (k = 0; k < n_free; ++k)
            if (!isfinite(o->x0[k]))
                return SG_E_NONFINITE_INPUT;
        memcpy(ex->x, o->x0, n_free * sizeof ex->x[0]);
        ex->n_x = n_free;
        ex->have_x = 1;
        ex->fixed = o->strategy == SG_STRATEGY_DEFAULT;
    }
    ex->n_spec = 0;
    for (k = 0; k < n_free; ++k) {
        free_spec *f = &ex->spec[ex->n_spec++];
        if ((st = sg_chain_free_info(chain, k, &f->id, &f->lo, &f->hi, &f->angular)) != SG_OK)
            return st;
    }
    memset(&ex->sum, 0, sizeof ex->sum);
    ex->sum.failed_step = -1;
    ex->sum.n_steps = (uint32_t)n_act;
    memset(ex->steps, 0, n_act * sizeof ex->steps[0]);
    for (k = 0; k < n_act; ++k)
        ex->steps[k].type = sg_chain_action_type(chain, k);
    prepare_step(ex, 0);
    return SG_OK;
}

sg_status sg_exec_current(const sg_executive *ex, sg_exec_step *step, uint32_t *index)
{
    if (!ex)
        return SG_E_NULL;
    if (ex->phase != SG_EXEC_READY)
        return SG_E_EXEC_PHASE;
    if (step)
        *step = ex->steps[ex->step];
    if (index)
        *index = ex->step;
    return SG_OK;
}

static const free_spec *find_spec(const sg_executive *ex, int32_t id)
{
    size_t i;
    for (i = 0; i < ex->n_spec; ++i)
        if (ex->spec[i].id == id)
            return &ex->spec[i];
    return NULL;
}

/* Binds parameter j of action a to a measured value (executive.h, step 2). */
static sg_status bind_param(sg_executive *ex, size_t a, uint32_t j, sg_real measured,
                            size_t *n_now, sg_exec_step *rec)
{
    const sg_action_type *t = sg_chain_action_type(ex->chain, a);
    const sg_param_info *info = &t->params[j];
    const free_spec *f;
    sg_param_ref ref;
    sg_real v, raw, val;
    int fi, clamped;
    size_t i;
    sg_status st = sg_chain_action_ref(ex->chain, a, j, &ref, &fi);
    if (st != SG_OK)
        return st;
    for (i = 0; i < *n_now; ++i)
        if (ex->bound_now[i] == ref.id)
            return SG_OK; /* the first binding of an id in a round wins */
    v = measured < info->min ? info->min : (measured > info->max ? info->max : measured);
    clamped = v != measured;
    raw = (v - ref.offset) / ref.scale;
    val = raw;
    f = find_spec(ex, ref.id);
    if (f) {
        if (f->angular) {
            val = sg_angle_into_range(raw, f->lo, f->hi);
            /* a whole-turn shift is the same angle, not a clamp */
            clamped |= fabs(sg_wrap_angle(val - raw)) > 1e-9;
        } else {
            val = raw < f->lo ? f->lo : (raw > f->hi ? f->hi : raw);
            clamped |= val != raw;
        }
    }
    if ((st = sg_chain_bind(ex->chain, ref.id, val)) != SG_OK)
        return st;
    ex->bound_now[(*n_now)++] = ref.id;
    rec->n_bound++;
    rec->n_clamped += clamped ? 1u : 0u;
    return SG_OK;
}

/* Binds every parameter of action a with the given role whose variable the state holds. */
static sg_status bind_role(sg_executive *ex, size_t a, sg_param_role role, const sg_state *m,
                           size_t *n_now, sg_exec_step *rec)
{
    const sg_action_type *t = sg_chain_action_type(ex->chain, a);
    uint32_t j;
    for (j = 0; j < t->n_params; ++j) {
        const sg_param_info *info = &t->params[j];
        sg_status st;
        if (info->role != role || (int)info->var < 1 || (int)info->var >= SG_STATE_VAR_END ||
            !(m->valid & SG_STATE_BIT(info->var)))
            continue;
        if ((st = bind_param(ex, a, j, m->value[info->var], n_now, rec)) != SG_OK)
            return st;
    }
    return SG_OK;
}

/* Commit step k's values, bind the measured state, and keep x the remaining decision vector. */
static sg_status boundary(sg_executive *ex, uint32_t k, const sg_state *m)
{
    size_t n_now = 0, n_saved, i, q, n_x = ex->n_x;
    sg_exec_step *rec = &ex->steps[k];
    sg_status st = sg_refine_commit(ex->chain, k, ex->x, ex->n_x, &n_x);
    if (st != SG_OK)
        return st;
    ex->n_x = n_x;
    if (!m)
        return SG_OK;
    for (i = 1; i < (size_t)SG_STATE_VAR_END; ++i)
        if ((m->valid & SG_STATE_BIT(i)) && !isfinite(m->value[i]))
            return SG_E_EXEC_STATE;
    n_saved = ex->n_x;
    for (i = 0; i < n_saved; ++i) {
        int ang;
        sg_real lo, hi;
        if ((st = sg_chain_free_info(ex->chain, i, &ex->saved_id[i], &lo, &hi, &ang)) != SG_OK)
            return st;
        ex->saved_x[i] = ex->x[i];
    }
    if ((st = bind_role(ex, k, SG_ROLE_GOAL, m, &n_now, rec)) != SG_OK)
        return st;
    if (k + 1u < sg_chain_n_actions(ex->chain) &&
        (st = bind_role(ex, k + 1u, SG_ROLE_START, m, &n_now, rec)) != SG_OK)
        return st;
    ex->n_x = sg_chain_n_free(ex->chain);
    for (i = 0; i < ex->n_x; ++i) {
        int32_t id;
        int ang;
        sg_real lo, hi;
        if ((st = sg_chain_free_info(ex->chain, i, &id, &lo, &hi, &ang)) != SG_OK)
            return st;
        for (q = 0; q < n_saved && ex->saved_id[q] != id; ++q) {
        }
        ex->x[i] = q < n_saved ? ex->saved_x[q] : 0.5 * (lo + hi);
    }
    ex->sum.n_bound += rec->n_bound;
    ex->sum.n_clamped += rec->n_clamped;
    return SG_OK;
}

sg_status sg_exec_report(sg_executive *ex, const sg_step_report *r)
{
    sg_exec_step *rec;
    uint32_t k;
    sg_real total;
    sg_status st;
    if (!ex || !r)
        return SG_E_NULL;
    if (ex->phase != SG_EXEC_READY)
        return SG_E_EXEC_PHASE;
    if (r->step != ex->step)
        return SG_E_EXEC_STEP;
    k = ex->step;
    rec = &ex->steps[k];
    ex->sum.steps_done = k + 1u;
    if (!isfinite(r->duration) || r->duration < 0.0) {
        rec->status = SG_STEP_FAILED;
        end_chain(ex, SG_EXEC_FAILED, SG_E_EXEC_DURATION, (int32_t)k);
        return SG_OK;
    }
    total = ex->sum.executed_total + r->duration;
    if (!isfinite(total)) {
        rec->status = SG_STEP_FAILED;
        end_chain(ex, SG_EXEC_FAILED, SG_E_EXEC_NONFINITE_SUM, (int32_t)k);
        return SG_OK;
    }
    rec->executed = r->duration;
    ex->sum.executed_total = total;
    if (!r->succeeded) {
        rec->status = SG_STEP_FAILED;
        end_chain(ex, SG_EXEC_FAILED, SG_OK, (int32_t)k);
        return SG_OK;
    }
    rec->status = SG_STEP_SUCCEEDED;
    if (k + 1u >= ex->sum.n_steps) {
        end_chain(ex, SG_EXEC_SUCCEEDED, SG_OK, -1);
        return SG_OK;
    }
    st = boundary(ex, k, r->state);
    if (st != SG_OK) {
        end_chain(ex, SG_EXEC_FAILED, st, (int32_t)k + 1);
        return SG_OK;
    }
    prepare_step(ex, k + 1u);
    return SG_OK;
}

sg_status sg_exec_abort(sg_executive *ex, sg_exec_end end, sg_status code)
{
    if (!ex)
        return SG_E_NULL;
    if (end != SG_EXEC_TIMEOUT && end != SG_EXEC_ABORTED)
        return SG_E_ARGUMENT;
    if (ex->phase != SG_EXEC_READY)
        return SG_E_EXEC_PHASE;
    end_chain(ex, end, code, (int32_t)ex->step);
    return SG_OK;
}

sg_status sg_exec_get_summary(const sg_executive *ex, sg_exec_summary *s)
{
    if (!ex || !s)
        return SG_E_NULL;
    if (ex->phase == SG_EXEC_IDLE)
        return SG_E_EXEC_PHASE;
    *s = ex->sum;
    return SG_OK;
}

sg_status sg_exec_step_info(const sg_executive *ex, size_t step, sg_exec_step *out)
{
    if (!ex || !out)
        return SG_E_NULL;
    if (ex->phase == SG_EXEC_IDLE)
        return SG_E_EXEC_PHASE;
    if (step >= ex->sum.n_steps)
        return SG_E_ARGUMENT;
    *out = ex->steps[step];
    return SG_OK;
}
