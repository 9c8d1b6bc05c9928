/* Internal state shared by the refinement sources (refine.c, refine_search.c, refine_exact.c). */
#ifndef SG_REFINE_INTERNAL_H
#define SG_REFINE_INTERNAL_H

#include "subgoal/refine.h"

#define RF_TWO_PI 6.28318530717958647692

/* Parameter j of a window action as a function of the active variables: p = s * x[var] + o,
 * or the constant o when var < 0 (a bound id, or a free id outside the objective). */
typedef struct {
    int32_t var;
    sg_real s, o;
} rf_pmap;

/* One branch-and-bound frame (refine_exact.c). */
typedef struct {
    uint32_t var;
    uint32_t stage;       /* 0: in the first child, 1: in the second */
    sg_real old_lo, old_hi;
    sg_real alt_lo, alt_hi; /* the second child's range of `var` */
    sg_real alt_lb;         /* its lower bound */
    sg_real alt_t;          /* its next split: threshold, window action, feature */
    uint32_t alt_a, alt_j;
    int alt_found;
} rf_frame;

typedef struct {
    const sg_chain *chain;
    const sg_refine_options *opt;
    size_t n_free;
    /* the objective: actions [first, first + count) */
    size_t first, count;
    size_t n_var;            /* active variables */
    uint32_t *var;           /* active variable -> index in the decision vector */
    sg_real *lo, *hi;        /* their bounds */
    unsigned char *periodic; /* full-circle angular ranges (wrap instead of clamp) */
    unsigned char *vdirect;  /* only direct-type actions read the variable: exact line search */
    uint64_t *mask;          /* window actions that read each active variable */
    sg_real *x, *xt, *xb;    /* current, trial and best decision vectors (n_free each) */
    sg_real *act, *act_t, *act_b; /* per window action: cost at x, trial, best */
    uint32_t *astamp;        /* per window action: time of the last change of its inputs */
    uint32_t *perm, *seen;   /* per active variable: visiting order, time of its last search */
    sg_real *step;           /* per active variable: pattern step (non-direct line search) */
    rf_pmap *pmap;           /* count x SG_MAX_PARAMS */
    int direct;              /* every window action is a direct type: branch and bound */
    sg_real f, fb;           /* objective at x and at xb */
    uint32_t clock;
    uint32_t evals, budget;  /* for this objective */
    uint64_t rng;
    sg_status err;           /* first error of an evaluation */
    /* GA */
    sg_real *pop, *fit, *kid, *kfit;
    size_t pop_n;
    /* branch and bound */
    rf_frame *frames;
    size_t max_frames;
    sg_real *blo, *bhi;
    sg_real lower_bound;
    uint32_t nodes;
    int certified;
} rf_problem;

/* PRNG (splitmix64): deterministic, no rand(). */
uint64_t rf_next(uint64_t *s);
sg_real rf_unit(uint64_t *s);           /* [0, 1) */
sg_real rf_normal(uint64_t *s);         /* standard normal */
uint32_t rf_below(uint64_t *s, uint32_t n); /* [0, n) */

/* Keeps a value of active variable i in its bounds: wraps periodic ranges, clamps others. */
sg_real rf_fix(const rf_problem *p, size_t i, sg_real v);

/* 1 while evaluations are left and no error happened. */
int rf_can_eval(const rf_problem *p);

/* Evaluates the whole objective at p->xt into p->act_t; returns the total or +inf on error
 * (p->err set). Counts one evaluation. */
sg_real rf_eval_trial(rf_problem *p);

/* Evaluates x with active variable i set to v (only the actions that read it are recomputed,
 * into act_t). Counts one evaluation. p->xt must equal p->x on entry; it does on exit too. */
sg_real rf_eval_var(rf_problem *p, size_t i, sg_real v);

/* Accepts x[var i] = v with total ft and per-action costs act_new (count values). */
void rf_accept_var(rf_problem *p, size_t i, sg_real v, sg_real ft, const sg_real *act_new);

/* Accepts p->xt / act_t (after rf_eval_trial) as the current point. */
void rf_accept_trial(rf_problem *p, sg_real ft);

/* Copies the current point to the best one if it is better. */
void rf_update_best(rf_problem *p);

/* The methods (each works on one objective; p->x holds the start, p->xb receives the best). */
void rf_search_ils(rf_problem *p);
void rf_search_ga(rf_problem *p);
void rf_local(rf_problem *p);
/* Branch and bound from the start point as first incumbent (direct types only). */
sg_status rf_search_exact(rf_problem *p);

#endif
