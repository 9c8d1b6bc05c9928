/* The search methods of subgoal refinement, called by the driver (refine.c). Each works on one
 * objective set up by rf_setup and started by rf_start (refine_problem.h): p->x holds the start,
 * p->xb receives the best point found. */
#ifndef SG_REFINE_SEARCH_H
#define SG_REFINE_SEARCH_H

#include "refine_problem.h"

/* One branch-and-bound frame (refine_exact.c); the driver sizes the workspace with it. */
typedef struct rf_frame {
    uint32_t var;
    uint32_t stage;       /* 0: in the first child, 1: in the second */
    sg_real old_lo, old_hi;
    sg_real alt_lo, alt_hi; /* the second child's range of `var` */
    sg_real alt_lb;         /* its lower bound */
    sg_real alt_t;          /* its next split: threshold, window action, feature */
    uint32_t alt_a, alt_j;
    int alt_found;
} rf_frame;

/* Iterated local search (refine_local.c): SG_REFINE_DEFAULT on objectives that are not all
 * structured. */
void rf_search_ils(rf_problem *p);

/* The paper's real-coded elitist GA (refine_ga.c): SG_REFINE_GA. */
void rf_search_ga(rf_problem *p);

/* Branch and bound from the start point as first incumbent (refine_exact.c), for objectives
 * whose actions are all structured (p->direct). */
sg_status rf_search_exact(rf_problem *p);

#endif
