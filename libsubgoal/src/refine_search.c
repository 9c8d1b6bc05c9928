/* Search methods of subgoal refinement: coordinate descent with exact (direct types) or sampled
 * line searches, iterated local search around it (SG_REFINE_DEFAULT), and the paper's
 * real-coded elitist GA (SG_REFINE_GA). */
#include "refine_internal.h"

#include <math.h>
#include <string.h>

#include "bytes.h"

/* Node record layout of model.h / docs/model-format.md. */
#define NODE_FEATURE 0
#define NODE_LEFT 4
#define NODE_RIGHT 8
#define NODE_VALUE 16
#define NODE_IS_LEAF (-1)

/* Relative improvement below which a move does not count (rounding noise). */
#define RF_EPS 1e-13

#ifndef RF_KICK
#define RF_KICK 3u
#endif
#ifndef RF_RESTART
#define RF_RESTART 0.2
#endif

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
    const rf_pmap *m = &p->pmap[a * SG_MAX_PARAMS + j];
    return m->var >= 0 ? m->s * p->x[p->var[m->var]] + m->o : m->o;
}

/* Candidates where feature j (= s * x_i + o) crosses value t: the last point on the
 * "<= t" side and the first one past it. */
static void try_crossing(line_state *ls, const rf_pmap *m, sg_real t)
{
    sg_real v = (t - m->o) / m->s;
    if (!isfinite(v))
        return;
    try_value(ls, v);
    try_value(ls, nextafter(v, m->s > 0.0 ? INFINITY : -INFINITY));
}

/* Exact line search along active variable i when every window action reading it is a direct
 * type (the others are constant along x_i): along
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
            const rf_pmap *pm = &p->pmap[a * SG_MAX_PARAMS + j];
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
            int32_t f = sg_rd_i32(node + NODE_FEATURE);
            sg_real t;
            if (f == NODE_IS_LEAF)
                continue;
            t = sg_rd_f64(node + NODE_VALUE);
            if (p->pmap[a * SG_MAX_PARAMS + (size_t)f].var == (int32_t)i) {
                try_crossing(&ls, &p->pmap[a * SG_MAX_PARAMS + (size_t)f], t);
                if (top + 2u <= sizeof stack / sizeof stack[0]) {
                    stack[top++] = sg_rd_u32(node + NODE_RIGHT);
                    stack[top++] = sg_rd_u32(node + NODE_LEFT);
                }
            } else {
                stack[top++] = feat[f] <= t ? sg_rd_u32(node + NODE_LEFT)
                                            : sg_rd_u32(node + NODE_RIGHT);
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
    if (!p->vdirect[i] && p->step[i] > 1e-3 * (p->hi[i] - p->lo[i]))
        return 1;
    for (a = 0; a < p->count; ++a)
        if (((p->mask[i] >> a) & 1u) && p->astamp[a] > p->seen[i])
            return 1;
    return 0;
}

/* Cyclic coordinate descent in a random order per sweep, until no variable needs a search. */
void rf_local(rf_problem *p)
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

/* Iterated local search: descend from the start, then repeatedly kick the best point (redraw
 * one to three variables, or all of them now and then) and descend again. */
void rf_search_ils(rf_problem *p)
{
    uint32_t stall = 0;
    size_t i, n = p->n_var;
    rf_local(p);
    rf_update_best(p);
    while (rf_can_eval(p)) {
        sg_real ft, before = p->fb;
        uint64_t kicked = 0;
        for (i = 0; i < n; ++i)
            p->xt[p->var[i]] = p->xb[p->var[i]];
        if (rf_unit(&p->rng) < RF_RESTART || n == 1u) {
            for (i = 0; i < n; ++i) {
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
        for (i = 0; i < n; ++i) /* restart the pattern steps where the kick changed things */
            if (p->mask[i] & kicked)
                p->step[i] = 0.1 * (p->hi[i] - p->lo[i]);
        ft = rf_eval_trial(p);
        if (p->err != SG_OK)
            return;
        rf_accept_trial(p, ft);
        rf_local(p);
        rf_update_best(p);
        if (p->fb < before - RF_EPS * fabs(before))
            stall = 0;
        else if (p->opt->stall > 0u && ++stall >= p->opt->stall)
            break;
    }
}

/* --- the paper's GA ---------------------------------------------------------------------------- */

static sg_real eval_genes(rf_problem *p, const sg_real *g)
{
    size_t i;
    sg_real ft;
    for (i = 0; i < p->n_var; ++i)
        p->xt[p->var[i]] = g[i];
    ft = rf_eval_trial(p);
    if (p->err == SG_OK && ft < p->fb) {
        for (i = 0; i < p->n_var; ++i)
            p->xb[p->var[i]] = g[i];
        memcpy(p->act_b, p->act_t, p->count * sizeof(sg_real));
        p->fb = ft;
    }
    for (i = 0; i < p->n_var; ++i)
        p->xt[p->var[i]] = p->x[p->var[i]];
    return p->err == SG_OK ? ft : INFINITY;
}

static size_t tournament(rf_problem *p, const sg_real *fit, size_t n)
{
    size_t a = rf_below(&p->rng, (uint32_t)n), b = rf_below(&p->rng, (uint32_t)n);
    return fit[b] < fit[a] ? b : a;
}

/* Real-coded elitist GA: the two best survive; the others are children of tournament-selected
 * parents by BLX-0.5 crossover (probability 0.9) and Gaussian mutation (each gene with
 * probability 1/n, sigma a tenth of its range). Genes outside a range are clamped to it, or
 * wrapped around a full circle. The first individual is the start point (elitism then makes the
 * GA never worse than the default). */
void rf_search_ga(rf_problem *p)
{
    size_t P = p->pop_n, n = p->n_var, i, g, c;
    const size_t elite = 2u;
    sg_real *pop = p->pop, *fit = p->fit, *kid = p->kid, *kfit = p->kfit;
    for (c = 0; c < P; ++c) {
        for (g = 0; g < n; ++g)
            pop[c * n + g] = c == 0u ? p->x[p->var[g]]
                                     : p->lo[g] + (p->hi[g] - p->lo[g]) * rf_unit(&p->rng);
        fit[c] = c == 0u ? p->f : (rf_can_eval(p) ? eval_genes(p, pop + c * n) : INFINITY);
    }
    while (rf_can_eval(p)) {
        sg_real *t;
        /* elites: the best two survive unchanged */
        {
            size_t b1 = 0, b2 = P > 1u ? 1u : 0u;
            if (fit[b2] < fit[b1]) {
                b1 = 1u;
                b2 = 0u;
            }
            for (i = 2; i < P; ++i) {
                if (fit[i] < fit[b1]) {
                    b2 = b1;
                    b1 = i;
                } else if (fit[i] < fit[b2]) {
                    b2 = i;
                }
            }
            memcpy(kid, pop + b1 * n, n * sizeof(sg_real));
            memcpy(kid + n, pop + b2 * n, n * sizeof(sg_real));
            kfit[0] = fit[b1];
            kfit[1] = fit[b2];
        }
        for (c = elite; c < P && rf_can_eval(p); ++c) {
            const sg_real *a = pop + tournament(p, fit, P) * n;
            const sg_real *b = pop + tournament(p, fit, P) * n;
            int cross = rf_unit(&p->rng) < 0.9;
            for (g = 0; g < n; ++g) {
                sg_real v = a[g];
                if (cross) {
                    sg_real u = a[g], w = b[g], lo, hi, d;
                    if (p->periodic[g]) { /* crossover along the shorter arc */
                        d = fmod(w - u, RF_TWO_PI);
                        if (d >= 0.5 * RF_TWO_PI)
                            d -= RF_TWO_PI;
                        else if (d < -0.5 * RF_TWO_PI)
                            d += RF_TWO_PI;
                        w = u + d;
                    }
                    lo = u < w ? u : w;
                    hi = u < w ? w : u;
                    d = hi - lo; /* BLX-0.5: uniform over the parents' interval, widened by half */
                    v = lo - 0.5 * d + 2.0 * d * rf_unit(&p->rng);
                }
                if (rf_unit(&p->rng) * (sg_real)n < 1.0)
                    v += 0.1 * (p->hi[g] - p->lo[g]) * rf_normal(&p->rng);
                kid[c * n + g] = rf_fix(p, g, v);
            }
            kfit[c] = eval_genes(p, kid + c * n);
        }
        if (p->err != SG_OK)
            return;
        for (; c < P; ++c) { /* budget ran out mid-generation: keep the parents there */
            memcpy(kid + c * n, pop + c * n, n * sizeof(sg_real));
            kfit[c] = fit[c];
        }
        t = pop;
        pop = kid;
        kid = t;
        t = fit;
        fit = kfit;
        kfit = t;
    }
}
