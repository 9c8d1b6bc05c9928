/* Iterated local search of subgoal refinement (SG_REFINE_DEFAULT on objectives that are not all
 * structured): cyclic coordinate descent with exact line searches (variables only structured
 * actions read) or sampled ones, kicks of the best point and restarts, a final polish. */
#include "refine_search.h"

#include <math.h>
#include <string.h>

#include "bytes.h"

/* Relative improvement below which a move does not count (rounding noise). */
#define RF_EPS 1e-13

/* Tuning of the iterated local search, chosen by measurement on the benchmark (docs/refine.md):
 * pattern steps stop at RF_MIN_STEP of the range while searching (the final polish goes to
 * 1e-7); each round restarts from a random point with probability RF_RESTART, else redraws the
 * variables of one random action with probability RF_ACTION_KICK (its tree couples them), else
 * redraws 1..RF_KICK random variables of the best point. */
#define RF_MIN_STEP 1e-3
#define RF_RESTART 0.2
#define RF_ACTION_KICK 0.8
#define RF_KICK 3u

typedef struct {
    rf_problem *p;
    size_t i;
    sg_real best_v, best_f;
    sg_real best_act[SG_REFINE_MAX_ACTIONS];
} line_state;

static void try_value(line_state *ls, sg_real v)
{
    rf_problem *p = ls->p;
    size_t i = ls->i;
    sg_real ft;
    if (!(v >= p->lo[i] && v <= p->hi[i]) || v == p->x[p->var[i]] || v == ls->best_v)
        return;
    if (!rf_can_eval(p))
        return;
    ft = rf_eval_var(p, i, v);
    if (ft < ls->best_f) {
        ls->best_f = ft;
        ls->best_v = v;
        memcpy(ls->best_act, p->act_t, p->count * sizeof(sg_real));
    }
}

/* The feature value of parameter j of window action a at the current point. */
static sg_real feature_at(const rf_problem *p, size_t a, size_t j)
{
    const sg_affine *m = &p->pmap[a * SG_MAX_PARAMS + j];
    return m->var >= 0 ? sg_affine_at(m, p->x[p->var[m->var]]) : m->offset;
}

/* Candidates where a feature (affine in x_i) crosses value t within x_i's range: the last
 * double on one side and the first on the other, exactly (rf_crossing). */
static void try_crossing(line_state *ls, const sg_affine *m, sg_real t)
{
    sg_real c, n;
    if (!rf_crossing(m, ls->p->lo[ls->i], ls->p->hi[ls->i], t, &c, &n))
        return;
    try_value(ls, c);
    try_value(ls, n);
}

/* Exact line search along active variable i when every window action reading it is
 * structured (features affine in single variables; the others are constant along x_i): along
 * x_i each tree is piecewise linear with pieces ending at the thresholds of the splits met on
 * the way (splits on features that x_i moves explore both children; the others follow the
 * current point), and at clamp bounds; the sum is linear between these points, so its minimum
 * over the range is at one of them (or at a range end). */
static int line_direct(rf_problem *p, size_t i)
{
    line_state ls;
    size_t a;
    ls.p = p;
    ls.i = i;
    ls.best_v = p->x[p->var[i]];
    ls.best_f = p->f;
    try_value(&ls, p->lo[i]);
    try_value(&ls, p->hi[i]);
    for (a = 0; a < p->count; ++a) {
        const sg_model *m;
        sg_real feat[SG_MAX_PARAMS];
        uint32_t stack[2u * SG_MODEL_MAX_DEPTH + 2u];
        size_t top = 0, j, nf;
        if (!((p->mask[i] >> a) & 1u))
            continue;
        m = sg_chain_action_model(p->chain, p->first + a);
        nf = m->n_features;
        for (j = 0; j < nf; ++j) {
            const sg_affine *pm = &p->pmap[a * SG_MAX_PARAMS + j];
            sg_real v = feature_at(p, a, j);
            if (m->clamp) {
                sg_real lo = sg_rd_f64(m->clamp + 16u * j), hi = sg_rd_f64(m->clamp + 16u * j + 8u);
                if (pm->var == (int32_t)i) {
                    try_crossing(&ls, pm, lo);
                    try_crossing(&ls, pm, hi);
                }
                v = v < lo ? lo : (v > hi ? hi : v);
            }
            feat[j] = v;
        }
        stack[top++] = 0u;
        while (top > 0u) {
            const unsigned char *node = m->nodes + (size_t)stack[--top] * SG_MODEL_NODE_BYTES;
            int32_t f = sg_rd_i32(node + RF_NODE_FEATURE);
            sg_real t;
            if (f == RF_NODE_IS_LEAF)
                continue;
            t = sg_rd_f64(node + RF_NODE_VALUE);
            if (p->pmap[a * SG_MAX_PARAMS + (size_t)f].var == (int32_t)i) {
                try_crossing(&ls, &p->pmap[a * SG_MAX_PARAMS + (size_t)f], t);
                if (top + 2u <= sizeof stack / sizeof stack[0]) {
                    stack[top++] = sg_rd_u32(node + RF_NODE_RIGHT);
                    stack[top++] = sg_rd_u32(node + RF_NODE_LEFT);
                }
            } else {
                stack[top++] = feat[f] <= t ? sg_rd_u32(node + RF_NODE_LEFT)
                                            : sg_rd_u32(node + RF_NODE_RIGHT);
            }
        }
    }
    if (ls.best_f < p->f - RF_EPS * fabs(p->f)) {
        rf_accept_var(p, i, ls.best_v, ls.best_f, ls.best_act);
        return 1;
    }
    return 0;
}

/* Line search for other types: after a (re)start of the variable, its range ends (linear
 * pieces have their minimum there) and a few stratified samples; always a pattern step around
 * the current value that grows on success and halves on failure. */
static int line_sampled(rf_problem *p, size_t i)
{
    line_state ls;
    size_t s;
    const size_t n_samples = 3u;
    sg_real x0 = p->x[p->var[i]], w = p->hi[i] - p->lo[i];
    int fresh = p->step[i] >= 0.1 * w;
    ls.p = p;
    ls.i = i;
    ls.best_v = x0;
    ls.best_f = p->f;
    if (fresh) {
        try_value(&ls, p->lo[i]);
        try_value(&ls, p->hi[i]);
        for (s = 0; s < n_samples; ++s)
            try_value(&ls, p->lo[i] + w * ((sg_real)s + rf_unit(&p->rng)) / (sg_real)n_samples);
    }
    if (ls.best_v == x0) {
        try_value(&ls, rf_fix(p, i, x0 + p->step[i]));
        try_value(&ls, rf_fix(p, i, x0 - p->step[i]));
        if (ls.best_v != x0)
            p->step[i] = p->step[i] * 1.5 < 0.5 * w ? p->step[i] * 1.5 : 0.5 * w;
        else
            p->step[i] *= 0.5;
    } else {
        p->step[i] = 0.099 * w; /* moved far: search locally from there */
    }
    if (ls.best_f < p->f - RF_EPS * fabs(p->f)) {
        rf_accept_var(p, i, ls.best_v, ls.best_f, ls.best_act);
        return 1;
    }
    return 0;
}

/* Whether variable i must be searched again: an action it feeds changed since its last search
 * (its 1-D minimum may have moved), or (sampled search) its step has not converged. */
static int needs_search(const rf_problem *p, size_t i)
{
    size_t a;
    if (!p->vdirect[i] && p->step[i] > p->min_step * (p->hi[i] - p->lo[i]))
        return 1;
    for (a = 0; a < p->count; ++a)
        if (((p->mask[i] >> a) & 1u) && p->astamp[a] > p->seen[i])
            return 1;
    return 0;
}

/* Cyclic coordinate descent in a random order per sweep, until no variable needs a search. */
static void local_descent(rf_problem *p)
{
    size_t i, n = p->n_var;
    for (i = 0; i < n; ++i)
        p->perm[i] = (uint32_t)i;
    while (rf_can_eval(p)) {
        int searched = 0;
        for (i = n; i > 1u; --i) { /* Fisher-Yates */
            uint32_t j = rf_below(&p->rng, (uint32_t)i), t = p->perm[i - 1u];
            p->perm[i - 1u] = p->perm[j];
            p->perm[j] = t;
        }
        for (i = 0; i < n && rf_can_eval(p); ++i) {
            size_t v = p->perm[i];
            if (!needs_search(p, v))
                continue;
            searched = 1;
            if (p->vdirect[v])
                (void)line_direct(p, v);
            else
                (void)line_sampled(p, v);
            p->seen[v] = p->clock;
        }
        if (!searched)
            break;
    }
}

/* A kick of the best point into p->xt: a full restart (probability RF_RESTART), or a redraw of
 * the variables of one action (RF_ACTION_KICK of the rest: its tree couples them), or of 1 to
 * RF_KICK random variables. Returns the window actions whose inputs changed. */
static uint64_t kick(rf_problem *p)
{
    size_t i, n = p->n_var;
    uint64_t kicked = 0;
    for (i = 0; i < n; ++i)
        p->xt[p->var[i]] = p->xb[p->var[i]];
    if (rf_unit(&p->rng) < RF_RESTART || n == 1u) {
        for (i = 0; i < n; ++i) {
            p->xt[p->var[i]] = p->lo[i] + (p->hi[i] - p->lo[i]) * rf_unit(&p->rng);
            kicked |= p->mask[i];
        }
    } else if (p->count > 1u && rf_unit(&p->rng) < RF_ACTION_KICK) {
        size_t a = rf_below(&p->rng, (uint32_t)p->count);
        for (i = 0; i < n; ++i)
            if ((p->mask[i] >> a) & 1u) {
                p->xt[p->var[i]] = p->lo[i] + (p->hi[i] - p->lo[i]) * rf_unit(&p->rng);
                kicked |= p->mask[i];
            }
    } else {
        uint32_t nk = 1u + rf_below(&p->rng, n < RF_KICK ? (uint32_t)n : RF_KICK), q;
        for (q = 0; q < nk; ++q) {
            size_t v = rf_below(&p->rng, (uint32_t)n);
            p->xt[p->var[v]] = p->lo[v] + (p->hi[v] - p->lo[v]) * rf_unit(&p->rng);
            kicked |= p->mask[v];
        }
    }
    return kicked;
}

/* Polishes the best point with fine pattern steps (sampled variables only). */
static void polish(rf_problem *p)
{
    size_t i;
    int any = 0;
    sg_real ft;
    for (i = 0; i < p->n_var; ++i) {
        p->xt[p->var[i]] = p->xb[p->var[i]];
        if (!p->vdirect[i]) {
            p->step[i] = 2e-3 * (p->hi[i] - p->lo[i]);
            any = 1;
        }
    }
    if (!any)
        return;
    ft = rf_eval_trial(p);
    if (p->err != SG_OK)
        return;
    rf_accept_trial(p, ft);
    p->min_step = 1e-7;
    local_descent(p);
    p->min_step = RF_MIN_STEP;
    rf_update_best(p);
}

/* Iterated local search: descend from the start, then repeatedly kick the best point (redraw
 * one action's variables, or one to three variables, or all of them now and then) and descend
 * again; at the end, polish the best point with fine pattern steps. */
void rf_search_ils(rf_problem *p)
{
    uint32_t stall = 0;
    size_t i, n = p->n_var;
    sg_real ft;
    p->min_step = RF_MIN_STEP;
    local_descent(p);
    rf_update_best(p);
    while (rf_can_eval(p)) {
        sg_real before = p->fb;
        uint64_t kicked = kick(p);
        for (i = 0; i < n; ++i) /* restart the pattern steps where the kick changed things */
            if (p->mask[i] & kicked)
                p->step[i] = 0.1 * (p->hi[i] - p->lo[i]);
        ft = rf_eval_trial(p);
        if (p->err != SG_OK)
            return;
        rf_accept_trial(p, ft);
        local_descent(p);
        rf_update_best(p);
        if (p->fb < before - RF_EPS * fabs(before))
            stall = 0;
        else if (p->opt->stall > 0u && ++stall >= p->opt->stall)
            break;
    }
    if (p->err == SG_OK && rf_can_eval(p))
        polish(p);
}
