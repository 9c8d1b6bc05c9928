/* Exact refinement (SG_REFINE_EXACT): branch and bound over the cells of the model trees, for
 * objectives whose actions are all structured (every feature is s * x_i + o or a constant:
 * the action types' structure hooks, refine_problem.c).
 *
 * Over a box of the decision variables each feature lies in an interval, so in each tree only
 * some leaves are reachable; a leaf's linear model, minimised over the box narrowed by its path,
 * bounds that tree from below, and the sum over trees bounds the objective. A box is split at
 * the threshold of the shallowest split that it straddles (or at a clamp bound). When every tree
 * has a single reachable leaf and no clamp bound is straddled, the objective is linear over the
 * box and its minimum is the corner picked by the signs of the summed slopes. Depth-first, the
 * child with the lower bound first, pruning boxes whose bound is within the tolerance of the
 * incumbent (the start point at first). Boxes are closed sets of doubles split
 * at the exact double where the rounded feature crosses the threshold, so the bound holds for
 * the cost exactly as sg_chain_cost computes it. */
#include "refine_search.h"

#include <math.h>
#include <string.h>

#include "bytes.h"

#define CLAMP_DEPTH 100000u /* clamp bounds are split after every tree split */

typedef struct {
    int found;
    uint32_t depth;
    size_t a, j; /* window action and feature */
    sg_real t;   /* threshold on the feature */
} split_t;

typedef struct {
    uint32_t node, depth;
    int32_t f;
    sg_real lo, hi;
} walk_entry;

static void feature_interval(const sg_affine *m, const sg_real *blo, const sg_real *bhi,
                             sg_real *lo, sg_real *hi)
{
    if (m->var < 0) {
        *lo = *hi = m->offset;
    } else {
        sg_real a = sg_affine_at(m, blo[m->var]), b = sg_affine_at(m, bhi[m->var]);
        *lo = a < b ? a : b;
        *hi = a < b ? b : a;
    }
}

static sg_real leaf_min(const sg_model *m, uint32_t leaf, const sg_real *lo, const sg_real *hi)
{
    const unsigned char *c = m->leaves + (size_t)leaf * 8u * (1u + m->n_features);
    sg_real y = sg_rd_f64(c);
    uint32_t f;
    for (f = 0; f < m->n_features; ++f) {
        sg_real k = sg_rd_f64(c + 8u * (1u + f));
        y += k * (k > 0.0 ? lo[f] : hi[f]);
    }
    return y;
}

/* The interval of every feature of window action a over the box, clamped as the model clamps
 * it. A clamp bound inside the interval of a feature that moves is a split candidate (split
 * after every tree split): then the objective is not linear over the box and this returns 0. */
static int feature_box(const rf_problem *p, size_t a, const sg_model *m, const sg_real *blo,
                       const sg_real *bhi, sg_real *lo, sg_real *hi, split_t *sp)
{
    size_t j;
    int linear = 1;
    for (j = 0; j < m->n_features; ++j) {
        const sg_affine *pm = &p->pmap[a * SG_MAX_PARAMS + j];
        feature_interval(pm, blo, bhi, &lo[j], &hi[j]);
        if (m->clamp) {
            sg_real cl = sg_rd_f64(m->clamp + 16u * j), ch = sg_rd_f64(m->clamp + 16u * j + 8u);
            int s_lo = lo[j] < cl && cl < hi[j], s_hi = lo[j] < ch && ch < hi[j];
            if ((s_lo || s_hi) && pm->var >= 0) {
                linear = 0;
                if (CLAMP_DEPTH < sp->depth || !sp->found) {
                    sp->found = 1;
                    sp->depth = CLAMP_DEPTH;
                    sp->a = a;
                    sp->j = j;
                    sp->t = s_lo ? cl : ch;
                }
            }
            lo[j] = lo[j] < cl ? cl : (lo[j] > ch ? ch : lo[j]);
            hi[j] = hi[j] < cl ? cl : (hi[j] > ch ? ch : hi[j]);
        }
    }
    return linear;
}

/* Pushes the children of a split on feature f at t that the box [lo, hi] reaches. */
static void push_children(walk_entry *stack, size_t *top, size_t cap, const unsigned char *node,
                          uint32_t depth, int32_t f, sg_real t, const sg_real *lo,
                          const sg_real *hi)
{
    if (hi[f] > t && *top < cap) {
        walk_entry *e = &stack[(*top)++];
        e->node = sg_rd_u32(node + RF_NODE_RIGHT);
        e->depth = depth;
        e->f = f;
        e->lo = lo[f] > t ? lo[f] : t; /* (t, hi]: its infimum bounds it */
        e->hi = hi[f];
    }
    if (lo[f] <= t && *top < cap) {
        walk_entry *e = &stack[(*top)++];
        e->node = sg_rd_u32(node + RF_NODE_LEFT);
        e->depth = depth;
        e->f = f;
        e->lo = lo[f];
        e->hi = hi[f] < t ? hi[f] : t;
    }
}

/* A lower bound of window action a's tree over the feature box lo/hi: the least bound of the
 * reachable leaves, each over the box narrowed along its path (lo/hi are narrowed and restored
 * in place). The shallowest split the box straddles is a split candidate (then *linear = 0).
 * *leaf receives a reachable leaf, *n_reach their number. */
static sg_real tree_bound(const sg_model *m, size_t a, sg_real *lo, sg_real *hi, split_t *sp,
                          uint32_t *leaf, uint32_t *n_reach, int *linear)
{
    walk_entry stack[2u * SG_MODEL_MAX_DEPTH + 2u];
    walk_entry undo[SG_MODEL_MAX_DEPTH + 2u];
    size_t top = 0, depth = 0;
    sg_real best = INFINITY;
    stack[top].node = 0;
    stack[top].depth = 0;
    stack[top].f = -1;
    stack[top].lo = stack[top].hi = 0.0;
    ++top;
    while (top > 0u) {
        walk_entry e = stack[--top];
        const unsigned char *node;
        int32_t f;
        while (depth > e.depth) { /* leave the subtrees walked since */
            --depth;
            if (undo[depth].f >= 0) {
                lo[undo[depth].f] = undo[depth].lo;
                hi[undo[depth].f] = undo[depth].hi;
            }
        }
        undo[depth].f = e.f;
        if (e.f >= 0) {
            undo[depth].lo = lo[e.f];
            undo[depth].hi = hi[e.f];
            lo[e.f] = e.lo;
            hi[e.f] = e.hi;
        }
        ++depth;
        node = m->nodes + (size_t)e.node * SG_MODEL_NODE_BYTES;
        f = sg_rd_i32(node + RF_NODE_FEATURE);
        if (f == RF_NODE_IS_LEAF) {
            sg_real v;
            *leaf = sg_rd_u32(node + RF_NODE_LEFT);
            v = leaf_min(m, *leaf, lo, hi);
            if (v < best)
                best = v;
            ++*n_reach;
        } else {
            sg_real t = sg_rd_f64(node + RF_NODE_VALUE);
            if (lo[f] <= t && hi[f] > t) {
                *linear = 0;
                if (!sp->found || e.depth < sp->depth) {
                    sp->found = 1;
                    sp->depth = e.depth;
                    sp->a = a;
                    sp->j = (size_t)f;
                    sp->t = t;
                }
            }
            push_children(stack, &top, sizeof stack / sizeof stack[0], node, (uint32_t)depth, f,
                          t, lo, hi);
        }
    }
    return best;
}

/* The summed slope per active variable of an objective that is linear over the box, with the
 * leaf leaf_of[a] for each window action (a feature clamped over the whole box is constant). */
static void box_slopes(const rf_problem *p, const sg_real *blo, const sg_real *bhi,
                       const uint32_t *leaf_of, sg_real *g)
{
    size_t a, i;
    for (i = 0; i < p->n_var; ++i)
        g[i] = 0.0;
    for (a = 0; a < p->count; ++a) {
        const sg_model *m = sg_chain_action_model(p->chain, p->first + a);
        const unsigned char *c = m->leaves + (size_t)leaf_of[a] * 8u * (1u + m->n_features);
        size_t j;
        for (j = 0; j < m->n_features; ++j) {
            const sg_affine *pm = &p->pmap[a * SG_MAX_PARAMS + j];
            sg_real lo, hi;
            if (pm->var < 0)
                continue;
            if (m->clamp) {
                sg_real cl = sg_rd_f64(m->clamp + 16u * j), ch = sg_rd_f64(m->clamp + 16u * j + 8u);
                feature_interval(pm, blo, bhi, &lo, &hi);
                if (hi <= cl || lo >= ch)
                    continue;
            }
            g[pm->var] += sg_rd_f64(c + 8u * (1u + j)) * (pm->negate ? -pm->scale : pm->scale);
        }
    }
}

/* Lower bound of the objective over the box; the split to make next (sp->found = 0 if the
 * objective is linear over the box); for the linear case, g receives the summed slope per
 * variable. Counts one evaluation. */
static sg_real box_bound(rf_problem *p, const sg_real *blo, const sg_real *bhi, split_t *sp,
                         sg_real *g)
{
    size_t a;
    sg_real total = 0.0;
    uint32_t leaf_of[SG_REFINE_MAX_ACTIONS];
    int linear = 1;
    rf_count_eval(p);
    sp->found = 0;
    sp->depth = 0xFFFFFFFFu;
    for (a = 0; a < p->count; ++a) {
        const sg_model *m = sg_chain_action_model(p->chain, p->first + a);
        sg_real lo[SG_MAX_PARAMS], hi[SG_MAX_PARAMS];
        uint32_t n_reach = 0;
        if (!feature_box(p, a, m, blo, bhi, lo, hi, sp))
            linear = 0;
        total += tree_bound(m, a, lo, hi, sp, &leaf_of[a], &n_reach, &linear);
        if (n_reach != 1u)
            linear = 0;
    }
    if (isnan(total)) /* overflowing leaf models: no bound (the evaluations report the error) */
        total = -INFINITY;
    if (linear && g)
        box_slopes(p, blo, bhi, leaf_of, g);
    return total;
}

/* Evaluates the box corner picked by the slopes g; updates the incumbent. */
static void eval_corner(rf_problem *p, const sg_real *g)
{
    size_t i;
    sg_real ft;
    if (!rf_can_eval(p))
        return;
    for (i = 0; i < p->n_var; ++i)
        p->xt[p->var[i]] = g[i] > 0.0 ? p->blo[i] : p->bhi[i];
    ft = rf_eval_trial(p);
    if (p->err == SG_OK && ft < p->fb) {
        for (i = 0; i < p->n_var; ++i)
            p->xb[p->var[i]] = p->xt[p->var[i]];
        memcpy(p->act_b, p->act_t, p->count * sizeof(sg_real));
        p->fb = ft;
    }
    for (i = 0; i < p->n_var; ++i)
        p->xt[p->var[i]] = p->x[p->var[i]];
}

static void store_split(rf_frame *fr, const split_t *s)
{
    fr->alt_found = s->found;
    fr->alt_a = (uint32_t)s->a;
    fr->alt_j = (uint32_t)s->j;
    fr->alt_t = s->t;
}

static void load_split(const rf_frame *fr, split_t *s)
{
    s->found = fr->alt_found;
    s->a = fr->alt_a;
    s->j = fr->alt_j;
    s->t = fr->alt_t;
}

/* The state of the depth-first search: the open frames, the current box's bound and split. */
typedef struct {
    size_t top;          /* frames in use */
    sg_real cur_lb;      /* lower bound of the current box */
    sg_real pruned_min;  /* least bound of the boxes closed without a search */
    split_t sp;          /* the current box's next split */
    int complete;        /* no box was left open */
} bnb_state;

enum { BNB_NEXT, BNB_DESCEND, BNB_STOP, BNB_ERROR };

static void keep_bound(bnb_state *s, sg_real lb)
{
    if (lb < s->pruned_min)
        s->pruned_min = lb;
}

/* Splits the current box (p->blo, p->bhi) at s->sp into two children, bounds both, and
 * descends into the one with the lower bound; the other waits in a new frame. Returns 0 if the
 * box cannot be split (too deep, or no double between): then it stays open. */
static int split_box(rf_problem *p, bnb_state *s)
{
    const sg_affine *m = &p->pmap[s->sp.a * SG_MAX_PARAMS + s->sp.j];
    size_t v = (size_t)m->var;
    sg_real c = 0.0, lb1, lb2, rlo = 0.0, olo = p->blo[v], ohi = p->bhi[v];
    split_t s1, s2;
    rf_frame *fr;
    /* the children [lo, c] and [rlo, hi], each entirely on one side of the threshold */
    if (s->top >= p->max_frames || !rf_crossing(m, olo, ohi, s->sp.t, &c, &rlo)) {
        s->complete = 0;
        keep_bound(s, s->cur_lb);
        return 0;
    }
    fr = &p->frames[s->top++];
    p->bhi[v] = c;
    lb1 = box_bound(p, p->blo, p->bhi, &s1, NULL);
    p->bhi[v] = ohi;
    p->blo[v] = rlo;
    lb2 = box_bound(p, p->blo, p->bhi, &s2, NULL);
    fr->var = (uint32_t)v;
    fr->stage = 0;
    fr->old_lo = olo;
    fr->old_hi = ohi;
    if (lb1 <= lb2) { /* the lower bound first; the other child waits */
        fr->alt_lo = rlo;
        fr->alt_hi = ohi;
        fr->alt_lb = lb2;
        store_split(fr, &s2);
        p->blo[v] = olo;
        p->bhi[v] = c;
        s->cur_lb = lb1;
        s->sp = s1;
    } else {
        fr->alt_lo = olo;
        fr->alt_hi = c;
        fr->alt_lb = lb1;
        store_split(fr, &s1);
        s->cur_lb = lb2;
        s->sp = s2;
    }
    return 1;
}

/* Visits the current box: prunes it, or evaluates its best corner when the objective is
 * linear over it, or splits it. */
static int visit(rf_problem *p, bnb_state *s)
{
    ++p->nodes;
    if (s->cur_lb >= p->fb - p->opt->tolerance * fabs(p->fb)) { /* pruned */
        keep_bound(s, s->cur_lb);
        return BNB_NEXT;
    }
    if (p->evals + 2u > p->budget || p->late) {
        s->complete = 0;
        keep_bound(s, s->cur_lb);
        return BNB_STOP;
    }
    if (!s->sp.found) { /* linear over the box: its minimum is a corner */
        sg_real *slope = p->step; /* n_var reals; the exact line searches do not use steps */
        (void)box_bound(p, p->blo, p->bhi, &s->sp, slope);
        if (p->late) { /* the deadline came: the corner is not evaluated, the box stays open */
            s->complete = 0;
            keep_bound(s, s->cur_lb);
            return BNB_STOP;
        }
        eval_corner(p, slope);
        return p->err != SG_OK ? BNB_ERROR : BNB_NEXT;
    }
    return split_box(p, s) ? BNB_DESCEND : BNB_NEXT;
}

/* Backtracks to the next open second child that the incumbent does not prune and makes it the
 * current box. Returns 0 when none is left. */
static int backtrack(rf_problem *p, bnb_state *s)
{
    while (s->top > 0u) {
        rf_frame *fr = &p->frames[s->top - 1u];
        if (fr->stage == 0u) {
            fr->stage = 1u;
            if (fr->alt_lb < p->fb - p->opt->tolerance * fabs(p->fb)) { /* not pruned */
                p->blo[fr->var] = fr->alt_lo;
                p->bhi[fr->var] = fr->alt_hi;
                s->cur_lb = fr->alt_lb;
                load_split(fr, &s->sp);
                return 1;
            }
            keep_bound(s, fr->alt_lb);
            continue;
        }
        p->blo[fr->var] = fr->old_lo;
        p->bhi[fr->var] = fr->old_hi;
        --s->top;
    }
    return 0;
}

sg_status rf_search_exact(rf_problem *p)
{
    bnb_state s;
    size_t i;

    /* the incumbent starts as the start point (default values or warm start): measured on the
     * benchmark, a local descent first costs more evaluations than the bound-first depth-first
     * search needs to find good corners by itself */
    p->nodes = 0;
    p->certified = 0;
    p->lower_bound = -INFINITY;
    if (p->err != SG_OK)
        return p->err;
    if (!rf_can_eval(p))
        return SG_E_NOT_CONVERGED;
    for (i = 0; i < p->n_var; ++i) {
        p->blo[i] = p->lo[i];
        p->bhi[i] = p->hi[i];
    }
    s.top = 0;
    s.pruned_min = INFINITY;
    s.complete = 1;
    s.cur_lb = box_bound(p, p->blo, p->bhi, &s.sp, NULL);
    for (;;) {
        int r = visit(p, &s);
        if (r == BNB_ERROR)
            return p->err;
        if (r == BNB_STOP)
            break;
        if (r == BNB_NEXT && !backtrack(p, &s))
            break;
    }
    while (s.top > 0u) { /* the budget ran out: second children still open bound the rest */
        rf_frame *fr = &p->frames[--s.top];
        if (fr->stage == 0u)
            keep_bound(&s, fr->alt_lb);
    }
    p->lower_bound = s.pruned_min < p->fb ? s.pruned_min : p->fb;
    p->certified = s.complete && p->fb - p->lower_bound <= p->opt->tolerance * fabs(p->fb);
    return p->certified ? SG_OK : SG_E_NOT_CONVERGED;
}
