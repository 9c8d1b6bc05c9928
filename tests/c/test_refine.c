/* Subgoal refinement: bounds, determinism, exact mode against brute force, GA against the
 * default, strategies, receding horizon, every error path, and the acceptance rule (tables with
 * a resolution: gains below the threshold go back to the start, ties too, resolution 0 changes
 * nothing, the budget holds). */
#include <math.h>
#include <string.h>

#include "check.h"
#include "subgoal/subgoal.h"
#include "table_builder.h"


/* A table with nf features: nodes given as (feature or -1, left or leaf row, right, threshold),
 * nl leaves of 1 + nf coefficients, optional clamp (2 * nf values). Returns its size. */
static size_t make_table(unsigned char *t, uint32_t nf, uint32_t nn, const int *feat,
                         const uint32_t *a, const uint32_t *b, const double *thr, uint32_t nl,
                         const double *coef, const double *clamp)
{
    size_t nc = (size_t)nl * (nf + 1u);
    size_t size = tb_header(t, nf, nn, nl, clamp != NULL, ""), i;
    unsigned char *p = t + 64;
    if (clamp)
        for (i = 0; i < 2u * nf; ++i, p += 8)
            tb_f64(p, clamp[i]);
    for (i = 0; i < nn; ++i, p += 24) {
        tb_u32(p, (uint32_t)feat[i]);
        tb_u32(p + 4, a[i]);
        tb_u32(p + 8, b[i]);
        tb_f64(p + 16, thr[i]);
    }
    for (i = 0; i < nc; ++i, p += 8)
        tb_f64(p, coef[i]);
    tb_fix_crc(t, size);
    return size;
}

static double g_chain_mem[4096];
static double g_ws[8192];
static unsigned char g_t1[512], g_t2[512], g_t5[1024], g_tinf[512];

/* Two direct2 actions sharing id 2: cost = T(x1, x2) + T(x2, x3) with the small table of
 * table_builder.h (splits x0 <= 5 and x1 <= 3, clamp [0, 10]). */
static sg_chain *direct_chain(sg_model *m)
{
    sg_chain *c = NULL;
    const int32_t a1[2] = {1, 2}, a2[2] = {2, 3};
    size_t size = tb_small_table(g_t1);
    CHECK_EQ_INT(sg_model_view(g_t1, size, m), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 4, 8, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, 0.0, 10.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 10.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 3, 1.0, 9.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(2), m, a1, 2), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(2), m, a2, 2), SG_OK);
    return c;
}

static sg_status run(const sg_chain *c, sg_refine_options *o, sg_real *x, size_t n,
                     sg_refine_result *r)
{
    memset(r, 0, sizeof *r);
    r->x = x;
    r->n_x = n;
    return sg_refine(c, o, g_ws, sizeof g_ws, r);
}

static int in_bounds(const sg_chain *c, const sg_real *x)
{
    size_t k;
    for (k = 0; k < sg_chain_n_free(c); ++k) {
        sg_real lo, hi;
        (void)sg_chain_free_info(c, k, NULL, &lo, &hi, NULL);
        if (!(x[k] >= lo && x[k] <= hi))
            return 0;
    }
    return 1;
}

/* Brute force over the grid of every range end and both sides of every threshold: the cost is
 * linear inside each grid box, so its minimum is at a grid point. */
static double brute_force(const sg_chain *c)
{
    static const double cand[3][6] = {{0.0, 10.0, 5.0, 0.0, 3.0, 0.0},
                                      {0.0, 10.0, 5.0, 0.0, 3.0, 0.0},
                                      {1.0, 9.0, 5.0, 0.0, 3.0, 0.0}};
    double v[3][6], best = INFINITY;
    int i, j, k, d;
    for (d = 0; d < 3; ++d)
        for (i = 0; i < 6; ++i)
            v[d][i] = (i == 3 || i == 5) ? nextafter(cand[d][i - 1], INFINITY) : cand[d][i];
    for (i = 0; i < 6; ++i)
        for (j = 0; j < 6; ++j)
            for (k = 0; k < 6; ++k) {
                sg_real x[3] = {v[0][i], v[1][j], v[2][k]}, total;
                if (x[2] < 1.0 || x[2] > 9.0)
                    continue;
                if (sg_chain_cost(c, x, 3, &total, NULL, 0) == SG_OK && total < best)
                    best = total;
            }
    return best;
}

static void test_modes_on_direct_chain(void)
{
    sg_model m;
    sg_chain *c = direct_chain(&m);
    sg_refine_options o;
    sg_refine_result r, r2;
    sg_real x[3], x2[3], def[3], def_total, per[2];
    double brute = brute_force(c);
    int mode;

    CHECK_EQ_INT(sg_chain_default_x(c, def, 3), SG_OK);
    CHECK_EQ_INT(sg_chain_cost(c, def, 3, &def_total, NULL, 0), SG_OK);
    sg_refine_defaults(&o);
    CHECK(sg_refine_workspace_size(3, &o) <= sizeof g_ws);

    /* exact: matches brute force, certified, lower bound consistent */
    o.mode = SG_REFINE_EXACT;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_OK);
    CHECK(r.certified == 1);
    CHECK_NEAR(r.total, brute, 1e-12);
    CHECK(r.lower_bound <= r.total + 1e-12);
    CHECK(r.evaluations <= o.budget);
    CHECK(in_bounds(c, x));

    /* every mode: within bounds, deterministic, never worse than the default values */
    for (mode = 0; mode < 3; ++mode) {
        sg_refine_defaults(&o);
        o.mode = (sg_refine_mode)mode;
        o.budget = 600;
        o.seed = 7;
        CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_OK);
        CHECK(in_bounds(c, x));
        CHECK(r.evaluations <= 600u);
        CHECK(r.total <= def_total);
        CHECK_EQ_INT(run(c, &o, x2, 3, &r2), SG_OK);
        CHECK(memcmp(x, x2, sizeof x) == 0);
        CHECK_EQ_INT(r.evaluations, r2.evaluations);
        /* black box: the same guarantees without the structure */
        o.flags = SG_REFINE_FLAG_BLACK_BOX;
        if (mode == SG_REFINE_EXACT) {
            CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_E_STRUCTURE);
            CHECK(in_bounds(c, x));
        } else {
            CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_OK);
            CHECK(in_bounds(c, x));
            CHECK(r.total <= def_total);
        }
    }

    /* the GA improves on the default values on this chain (default 0,0,1 is not optimal) */
    sg_refine_defaults(&o);
    o.mode = SG_REFINE_GA;
    o.budget = 2000;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_OK);
    CHECK(r.total < def_total - 0.5);
    CHECK(r.total >= brute - 1e-12);

    /* per-action costs add up */
    sg_refine_defaults(&o);
    memset(&r, 0, sizeof r);
    r.x = x;
    r.n_x = 3;
    r.per_action = per;
    r.n_per_action = 2;
    CHECK_EQ_INT(sg_refine(c, &o, g_ws, sizeof g_ws, &r), SG_OK);
    CHECK_NEAR(per[0] + per[1], r.total, 1e-12);

    /* strategies: default does nothing; greedy and refined as defined; refined <= greedy */
    o.strategy = SG_STRATEGY_DEFAULT;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_OK);
    CHECK(memcmp(x, def, sizeof def) == 0);
    CHECK_EQ_INT(r.evaluations, 0);
    CHECK_NEAR(r.total, def_total, 0.0);
    o.strategy = SG_STRATEGY_GREEDY;
    o.mode = SG_REFINE_EXACT;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_OK);
    CHECK_EQ_INT(r.objectives, 2);
    CHECK(r.certified == 1);
    {
        /* greedy: x1, x2 minimise action 1 alone; then x3 minimises action 2 */
        sg_real greedy_total = r.total, a1, best1 = INFINITY;
        int i, j;
        CHECK_EQ_INT(sg_chain_cost_range(c, 0, 1, x, 3, &a1, NULL), SG_OK);
        for (i = 0; i <= 100; ++i)
            for (j = 0; j <= 100; ++j) {
                sg_real y[3] = {0.1 * i, 0.1 * j, 1.0}, v;
                (void)sg_chain_cost_range(c, 0, 1, y, 3, &v, NULL);
                best1 = v < best1 ? v : best1;
            }
        CHECK(a1 <= best1 + 1e-12);
        o.strategy = SG_STRATEGY_REFINED;
        CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_OK);
        CHECK(r.total <= greedy_total + 1e-12);
    }
    /* horizon 0 (current action only, window slides) on 2 actions: 2 objectives */
    o.horizon = 0;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_OK);
    CHECK_EQ_INT(r.objectives, 2);
    /* first_action 1: only action 2 and its parameters (x2, x3) count */
    o.horizon = SG_REFINE_HORIZON_ALL;
    o.first_action = 1;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_OK);
    CHECK_NEAR(x[0], def[0], 0.0);
    {
        sg_real a2;
        CHECK_EQ_INT(sg_chain_cost_range(c, 1, 1, x, 3, &a2, NULL), SG_OK);
        CHECK_NEAR(r.total, a2, 1e-12);
    }
    /* the warm start may be the result buffer itself (receding horizon): with a budget of one
     * evaluation nothing can move, so the result is the warm start */
    {
        sg_real xs[3];
        sg_refine_defaults(&o);
        o.mode = SG_REFINE_EXACT;
        CHECK_EQ_INT(run(c, &o, xs, 3, &r), SG_OK);
        memcpy(x, xs, sizeof xs);
        o.x0 = x;
        o.budget = 1;
        CHECK(run(c, &o, x, 3, &r) == SG_E_NOT_CONVERGED);
        CHECK(memcmp(x, xs, sizeof xs) == 0);
        x[0] = 50.0; /* out of range, in place: errors clamp it, never return it */
        CHECK_EQ_INT(sg_refine(c, &o, g_ws, 8, &r), SG_E_WORKSPACE);
        CHECK_NEAR(x[0], 10.0, 0.0);
        CHECK(in_bounds(c, x));
    }
    /* limits narrow the ranges; a warm start is clamped into them */
    {
        const sg_real lower[3] = {6.0, -1.0, 2.0}, upper[3] = {7.0, 2.0, 2.5}, x0[3] = {100, 1, 2};
        sg_refine_defaults(&o);
        o.lower = lower;
        o.upper = upper;
        o.x0 = x0;
        for (mode = 0; mode < 3; ++mode) {
            o.mode = (sg_refine_mode)mode;
            CHECK(run(c, &o, x, 3, &r) == SG_OK);
            CHECK(x[0] >= 6.0 && x[0] <= 7.0 && x[1] >= 0.0 && x[1] <= 2.0 && x[2] >= 2.0 &&
                  x[2] <= 2.5);
        }
    }
}

/* Soccer: goto_pose then dribble_ball sharing the intermediate state; phig free over the full
 * circle (periodic), vg free in [0, 0.3]. The models make duration depend on the features so
 * that the best approach angle is near +pi: the line to the dribble goal points backwards. */
static sg_chain *soccer_chain(sg_model *m1, sg_model *m2, double resolution)
{
    sg_chain *c = NULL;
    const int32_t a1[8] = {1, 2, 3, 4, 11, 12, 13, 14}, a2[8] = {11, 12, 13, 14, 21, 22, 23, 24};
    /* goto_pose: split on |goal heading rel| via goal_heading_rel <= 0 */
    static const int f1[3] = {2, -1, -1};
    static const uint32_t l1[3] = {1, 0, 1}, r1[3] = {2, 0, 0};
    static const double t1[3] = {0.0, 0, 0};
    static const double c1[12] = {2.0, 0.5, 0, -0.4, 0, -0.5, 2.0, 0.5, 0, 0.4, 0, -0.5};
    /* dribble: slow when the start heading is off the line and when it starts fast */
    static const int f2[1] = {-1};
    static const uint32_t l2[1] = {0}, r2[1] = {0};
    static const double t2[1] = {0};
    static const double c2[6] = {1.0, 0.3, 0.8, 0.0, 1.0, 0.0};
    size_t s1 = make_table(g_t5, 5, 3, f1, l1, r1, t1, 2, c1, NULL);
    size_t s2 = make_table(g_t2, 5, 1, f2, l2, r2, t2, 1, c2, NULL);
    if (resolution >= 0.0) { /* version 2 with that resolution; else version 1 */
        s1 = tb_to_v2(g_t5, s1, resolution);
        s2 = tb_to_v2(g_t2, s2, resolution);
    }
    CHECK_EQ_INT(sg_model_view(g_t5, s1, m1), SG_OK);
    CHECK_EQ_INT(sg_model_view(g_t2, s2, m2), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 4, 16, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 1, 0.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 2, 1.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 3, 0.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 4, 0.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 11, 3.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 12, 1.0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 13, -SG_PI, SG_PI, 1), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 14, 0.0, 0.3, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 21, 0.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 22, 1.2), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 23, 2.6), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 24, 0.0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, &sg_type_goto_pose, m1, a1, 8), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, &sg_type_dribble_ball, m2, a2, 8), SG_OK);
    return c;
}

static void test_soccer_and_receding_horizon(void)
{
    sg_model m1, m2;
    sg_chain *c = soccer_chain(&m1, &m2, -1.0);
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[2], def[2], def_total, best = INFINITY;
    size_t n_out = 0;
    int mode, i, j;
    CHECK_EQ_INT(sg_chain_n_free(c), 2);
    CHECK_EQ_INT(sg_chain_default_x(c, def, 2), SG_OK);
    CHECK_EQ_INT(sg_chain_cost(c, def, 2, &def_total, NULL, 0), SG_OK);
    for (i = 0; i <= 720; ++i)
        for (j = 0; j <= 30; ++j) {
            sg_real y[2] = {-SG_PI + SG_TWO_PI * i / 720.0, 0.01 * j}, v;
            (void)sg_chain_cost(c, y, 2, &v, NULL, 0);
            best = v < best ? v : best;
        }
    for (mode = 0; mode < 2; ++mode) {
        sg_refine_defaults(&o);
        o.mode = (sg_refine_mode)mode;
        o.budget = 3000;
        CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
        CHECK(x[0] >= -SG_PI && x[0] <= SG_PI && x[1] >= 0.0 && x[1] <= 0.3);
        CHECK(r.total < def_total);
        CHECK(r.total <= best + 1e-3 * fabs(best)); /* black box: near the grid optimum */
    }
    sg_refine_defaults(&o);
    o.mode = SG_REFINE_EXACT;
    CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_E_STRUCTURE);
    CHECK(x[0] == def[0] && x[1] == def[1]);

    /* receding horizon: commit action 1, then the chain has nothing free */
    sg_refine_defaults(&o);
    CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
    CHECK_EQ_INT(sg_refine_commit(c, 0, x, 2, &n_out), SG_OK);
    CHECK_EQ_INT(n_out, 0);
    CHECK_EQ_INT(sg_chain_n_free(c), 0);
    CHECK_EQ_INT(sg_chain_bind(c, 14, 0.25), SG_OK); /* the measured speed */
    o.first_action = 1;
    CHECK_EQ_INT(run(c, &o, x, 0, &r), SG_OK);
    CHECK_EQ_INT(r.objectives, 0);
    CHECK_EQ_INT(sg_refine_commit(c, 0, x, 1, &n_out), SG_E_FREE_COUNT);
    CHECK_EQ_INT(sg_refine_commit(c, 5, x, 0, &n_out), SG_E_ARGUMENT);
    CHECK_EQ_INT(sg_refine_commit(NULL, 0, x, 0, &n_out), SG_E_NULL);
}

/* A mixed objective: goto_pose and dribble_ball (black box) plus a direct2 action on its own
 * free ids 30, 31: those get the exact line search and reach the direct action's optimum 0 at
 * (10, 0) exactly; the objective as a whole is not eligible for branch and bound. */
static void test_mixed_chain(void)
{
    sg_model m1, m2, m3;
    sg_chain *c = soccer_chain(&m1, &m2, -1.0);
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[4], per[3];
    const int32_t a3[2] = {30, 31};
    size_t size = tb_small_table(g_t1);
    CHECK_EQ_INT(sg_model_view(g_t1, size, &m3), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 30, 0.0, 10.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 31, 0.0, 10.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(2), &m3, a3, 2), SG_OK);
    sg_refine_defaults(&o);
    o.budget = 2000;
    memset(&r, 0, sizeof r);
    r.x = x;
    r.n_x = 4;
    r.per_action = per;
    r.n_per_action = 3;
    CHECK_EQ_INT(sg_refine(c, &o, g_ws, sizeof g_ws, &r), SG_OK);
    CHECK_NEAR(per[2], 0.0, 1e-12);
    CHECK_NEAR(x[2], 10.0, 0.0);
    CHECK(x[3] <= 3.0);
    CHECK(r.certified == 0);
    o.mode = SG_REFINE_EXACT;
    CHECK_EQ_INT(sg_refine(c, &o, g_ws, sizeof g_ws, &r), SG_E_STRUCTURE);
}

static void test_commit_compacts(void)
{
    sg_model m;
    sg_chain *c = direct_chain(&m);
    sg_real x[3] = {1.0, 2.0, 3.0};
    size_t n = 0;
    int is_free = 1;
    sg_real v = 0;
    CHECK_EQ_INT(sg_refine_commit(c, 0, x, 3, &n), SG_OK); /* binds ids 1 and 2 */
    CHECK_EQ_INT(n, 1);
    CHECK_NEAR(x[0], 3.0, 0.0);
    CHECK_EQ_INT(sg_chain_n_free(c), 1);
    CHECK_EQ_INT(sg_chain_id_info(c, 2, &is_free, &v), SG_OK);
    CHECK(!is_free && v == 2.0);
    x[1] = NAN;
    CHECK_EQ_INT(sg_refine_commit(c, 1, x, 1, &n), SG_OK);
    CHECK_EQ_INT(n, 0);
}

/* The firmware loop of docs/refine.md on the direct chain: refine, execute (here: nothing),
 * commit, refine the rest with the compacted plan as warm start in the same buffer. With the
 * plan's own values as the "measurements", the optimum of the rest is the rest of the plan. */
static void test_firmware_loop(void)
{
    sg_model m;
    sg_chain *c = direct_chain(&m);
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[3], per[2], plan_per[2];
    size_t n_free = 3, step;
    sg_refine_defaults(&o);
    o.mode = SG_REFINE_EXACT;
    for (step = 0; step < 2; ++step) {
        o.first_action = (uint32_t)step;
        o.x0 = step > 0 ? x : NULL;
        memset(&r, 0, sizeof r);
        r.x = x;
        r.n_x = n_free;
        r.per_action = per;
        r.n_per_action = 2;
        CHECK_EQ_INT(sg_refine(c, &o, g_ws, sizeof g_ws, &r), SG_OK);
        CHECK(r.certified == 1);
        if (step == 0)
            memcpy(plan_per, per, sizeof per);
        else
            CHECK_NEAR(r.total, plan_per[1], 1e-12);
        CHECK_EQ_INT(sg_refine_commit(c, step, x, n_free, &n_free), SG_OK);
    }
    CHECK_EQ_INT(n_free, 0);
    CHECK_EQ_INT(sg_chain_n_free(c), 0);
}

static void test_errors(void)
{
    sg_model m, minf;
    sg_chain *c = direct_chain(&m);
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[3], def[3];
    size_t need;
    CHECK_EQ_INT(sg_chain_default_x(c, def, 3), SG_OK);
    sg_refine_defaults(&o);
    need = sg_refine_workspace_size(3, &o);
    CHECK(need > 0u);

    memset(&r, 0, sizeof r);
    r.x = x;
    r.n_x = 3;
    CHECK_EQ_INT(sg_refine(NULL, &o, g_ws, sizeof g_ws, &r), SG_E_NULL);
    CHECK_EQ_INT(sg_refine(c, NULL, g_ws, sizeof g_ws, &r), SG_E_NULL);
    CHECK_EQ_INT(sg_refine(c, &o, g_ws, sizeof g_ws, NULL), SG_E_NULL);
    CHECK_EQ_INT(sg_refine(c, &o, NULL, sizeof g_ws, &r), SG_E_NULL);
    CHECK_EQ_INT(sg_refine(c, &o, g_ws, need - 1u, &r), SG_E_WORKSPACE);
    CHECK_EQ_INT(r.status, SG_E_WORKSPACE);
    CHECK(memcmp(x, def, sizeof def) == 0); /* errors leave the default values */
    CHECK_EQ_INT(sg_refine(c, &o, (unsigned char *)g_ws + 4, sizeof g_ws - 8, &r), SG_E_ALIGNMENT);
    r.n_x = 2;
    CHECK_EQ_INT(sg_refine(c, &o, g_ws, sizeof g_ws, &r), SG_E_CAPACITY);
    r.n_x = 3;
    o.budget = 0;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_E_BUDGET);
    sg_refine_defaults(&o);
    o.max_actions = 0;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_E_ARGUMENT);
    CHECK_EQ_INT(sg_refine_workspace_size(3, &o), 0);
    sg_refine_defaults(&o);
    o.max_actions = 1; /* an objective of 2 actions does not fit */
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_E_CAPACITY);
    sg_refine_defaults(&o);
    o.first_action = 3;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_E_ARGUMENT);
    sg_refine_defaults(&o);
    o.mode = SG_REFINE_GA;
    o.population = 2;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_E_ARGUMENT);
    sg_refine_defaults(&o);
    o.tolerance = -1.0;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_E_ARGUMENT);
    {
        const sg_real lower[3] = {6.0, 0.0, 0.0}, upper[3] = {5.0, 10.0, 10.0};
        const sg_real bad[3] = {0.0, NAN, 0.0};
        sg_refine_defaults(&o);
        o.lower = lower;
        o.upper = upper;
        CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_E_INFEASIBLE);
        CHECK(in_bounds(c, x));
        o.upper = NULL;
        o.lower = bad;
        CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_E_NONFINITE_INPUT);
        o.lower = NULL;
        o.x0 = bad;
        CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_E_NONFINITE_INPUT);
    }
    /* exact with too small a budget: a valid point, an honest bound, no certificate */
    sg_refine_defaults(&o);
    o.mode = SG_REFINE_EXACT;
    o.budget = 2;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_E_NOT_CONVERGED);
    CHECK(r.certified == 0);
    CHECK(in_bounds(c, x));
    CHECK(r.lower_bound <= r.total);
    CHECK(r.evaluations <= 2u);
    /* too shallow a branch-and-bound stack: no certificate either */
    o.budget = 4000;
    o.max_depth = 1;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_E_NOT_CONVERGED);
    CHECK(in_bounds(c, x));

    /* a model that returns a non-finite value everywhere: 1e308 + 1e308 * x3, x3 >= 1 */
    {
        static const int f[1] = {-1};
        static const uint32_t l[1] = {0}, rr[1] = {0};
        static const double t[1] = {0}, coef[3] = {1e308, 0.0, 1e308}; /* >= 2e308 = inf */
        size_t s = make_table(g_tinf, 2, 1, f, l, rr, t, 1, coef, NULL);
        int mode;
        CHECK_EQ_INT(sg_model_view(g_tinf, s, &minf), SG_OK);
        CHECK_EQ_INT(sg_chain_set_model(c, 1, &minf), SG_OK);
        for (mode = 0; mode < 3; ++mode) {
            sg_refine_defaults(&o);
            o.mode = (sg_refine_mode)mode;
            CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_E_MODEL_NONFINITE_OUT);
            CHECK(in_bounds(c, x));
        }
    }
    /* no model */
    {
        sg_chain *c2 = NULL;
        static double mem[1024];
        const int32_t a[2] = {1, 2};
        CHECK_EQ_INT(sg_chain_init(mem, sizeof mem, 2, 4, &c2), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c2, 1, 0.0, 1.0, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c2, 2, 0.0, 1.0, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_add_action(c2, sg_direct_type(2), NULL, a, 2), SG_OK);
        sg_refine_defaults(&o);
        CHECK_EQ_INT(run(c2, &o, x, 2, &r), SG_E_NO_MODEL);
    }
    CHECK(sg_direct_type(0) == NULL && sg_direct_type(17) == NULL);
    CHECK(sg_is_direct_type(sg_direct_type(5)) && !sg_is_direct_type(&sg_type_goto_pose));
    CHECK(strcmp(sg_status_name(SG_E_STRUCTURE), "SG_E_STRUCTURE") == 0);
    CHECK(strcmp(sg_strerror(SG_E_STRUCTURE), "unknown status code") != 0);
}

/* --- structure hooks (subgoal/catalogue.h, sg_structure_fn) ------------------------------ */

/* The belt of docs/actions.md: features (distance, |speed|), with its structure hook. */
static const sg_param_info k_belt_params[2] = {
    {"d", "m", SG_ROLE_SETTING, SG_VAR_NONE, 0, SG_DEFAULT_MIDPOINT, 0.0, -SG_UNLIMITED,
     SG_UNLIMITED},
    {"s", "m/s", SG_ROLE_SETTING, SG_VAR_NONE, 0, SG_DEFAULT_MIDPOINT, 0.0, -SG_UNLIMITED,
     SG_UNLIMITED}};
static const char *const k_belt_features[2] = {"d", "abs_s"};

static sg_status belt_features(const sg_action_type *t, const sg_real *p, sg_real *f)
{
    (void)t;
    f[0] = p[0];
    f[1] = fabs(p[1]);
    return SG_OK;
}

static int belt_structure(const sg_action_type *t, const sg_affine *p, const sg_real *lo,
                          const sg_real *hi, size_t n_var, sg_affine *f)
{
    sg_real a, b;
    (void)t;
    (void)n_var;
    f[0] = p[0];
    f[1] = p[1];
    if (p[1].var < 0) {
        f[1].offset = fabs(p[1].offset);
        return 1;
    }
    a = sg_affine_at(&p[1], lo[p[1].var]);
    b = sg_affine_at(&p[1], hi[p[1].var]);
    if (a <= 0.0 && b <= 0.0)
        f[1].negate = !p[1].negate;
    return (a >= 0.0 && b >= 0.0) || (a <= 0.0 && b <= 0.0);
}

/* A wrong hook: claims |speed| = speed. */
static int belt_wrong_structure(const sg_action_type *t, const sg_affine *p, const sg_real *lo,
                                const sg_real *hi, size_t n_var, sg_affine *f)
{
    (void)t;
    (void)lo;
    (void)hi;
    (void)n_var;
    f[0] = p[0];
    f[1] = p[1];
    return 1;
}

static const sg_action_type k_belt = {"belt", 2, k_belt_params, 2, k_belt_features,
                                      belt_features, NULL, belt_structure};
static const sg_action_type k_belt_wrong = {"belt_wrong", 2, k_belt_params, 2, k_belt_features,
                                            belt_features, NULL, belt_wrong_structure};
/* the direct feature map without a hook: structured as a direct type */
static const sg_action_type k_plain_direct = {"plain_direct", 2, k_belt_params, 2,
                                              k_belt_features, sg_direct_features, NULL, NULL};

/* Two actions sharing id 2 over the small table: T(d1, s) + T(d2, s) with the speed s (id 2)
 * in [slo, shi]; the distances in [0, 10]. refs_scale is the speed's reference scale. */
static sg_chain *belt_chain(const sg_action_type *t, sg_model *m, sg_real slo, sg_real shi,
                            sg_real speed_scale)
{
    sg_chain *c = NULL;
    sg_param_ref a1[2] = {{1, 1.0, 0.0}, {2, 1.0, 0.0}}, a2[2] = {{3, 1.0, 0.0}, {2, 1.0, 0.0}};
    size_t size = tb_small_table(g_t1);
    a1[1].scale = a2[1].scale = speed_scale;
    CHECK_EQ_INT(sg_model_view(g_t1, size, m), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 4, 8, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, 0.0, 10.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, slo, shi, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 3, 0.0, 10.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action_refs(c, t, m, a1, 2), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action_refs(c, t, m, a2, 2), SG_OK);
    return c;
}

static void test_structure_hooks(void)
{
    sg_model m;
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[3], xd[3], total;
    sg_affine pm[SG_MAX_PARAMS], f[SG_MAX_FEATURES];
    const sg_real lo[2] = {-1.0, 0.5}, hi[2] = {1.0, 2.0}, lo2[2] = {-1.0, -1.0};
    int j;

    /* the built-in hooks */
    CHECK(sg_direct_type(3)->structure == sg_direct_structure);
    CHECK(sg_type_reach.structure != NULL);
    CHECK(sg_type_goto_pose.structure == NULL && sg_type_grip.structure == NULL);
    for (j = 0; j < (int)SG_MAX_PARAMS; ++j) {
        pm[j].var = -1;
        pm[j].negate = 0;
        pm[j].scale = 1.0;
        pm[j].offset = 0.1 * j;
    }
    pm[1].var = 1;
    CHECK_EQ_INT(sg_direct_structure(sg_direct_type(3), pm, lo, hi, 2, f), 1);
    CHECK(f[1].var == 1 && f[2].var == -1 && f[2].offset == pm[2].offset);
    CHECK_EQ_INT(sg_direct_structure(&sg_type_goto_pose, pm, lo, hi, 2, f), 0);
    /* reach: q 0.0 -> 0.6 (joint 1) and 0.1 -> 0.7 (joint 2) bound, dq1 free (var 0), vc1 free
     * (var 1, [0.5, 2]): dist constant, v0_along = dq1, vc = |vc1| = vc1 */
    pm[1].var = -1;
    pm[2].var = 0;
    pm[4].var = 1;
    CHECK_EQ_INT(sg_type_reach.structure(&sg_type_reach, pm, lo, hi, 2, f), 1);
    CHECK(f[0].var == -1 && f[0].offset == fabs(pm[6].offset - pm[0].offset));
    CHECK(f[1].var == 0 && f[1].negate == 0 && f[3].var == 1 && f[3].negate == 0);
    pm[0].offset = 1.0; /* joint 1 now moves backwards: the signed velocities flip */
    CHECK_EQ_INT(sg_type_reach.structure(&sg_type_reach, pm, lo, hi, 2, f), 1);
    CHECK(f[1].var == 0 && f[1].negate == 1 && f[2].var == -1 && f[2].offset == -pm[8].offset);
    CHECK_EQ_INT(sg_type_reach.structure(&sg_type_reach, pm, lo2, hi, 2, f), 0); /* vc1 +- */
    pm[6].var = 0; /* a moving goal position */
    CHECK_EQ_INT(sg_type_reach.structure(&sg_type_reach, pm, lo, hi, 2, f), 0);

    /* a user type with a hook: the same results, bit for bit, as the direct type with the speed
     * referenced with scale -1 (the same cost function, the same feature maps up to the sign
     * convention), and certified */
    sg_refine_defaults(&o);
    o.mode = SG_REFINE_EXACT;
    CHECK_EQ_INT(run(belt_chain(&k_belt, &m, -10.0, -0.5, 1.0), &o, x, 3, &r), SG_OK);
    CHECK(r.certified == 1);
    total = r.total;
    CHECK_EQ_INT(run(belt_chain(sg_direct_type(2), &m, -10.0, -0.5, -1.0), &o, xd, 3, &r), SG_OK);
    CHECK(r.certified == 1);
    CHECK(memcmp(x, xd, sizeof x) == 0 && total == r.total);
    o.mode = SG_REFINE_DEFAULT;
    CHECK_EQ_INT(run(belt_chain(&k_belt, &m, -10.0, -0.5, 1.0), &o, x, 3, &r), SG_OK);
    CHECK(r.certified == 1 && r.total == total);
    /* a speed range with both signs: not structured */
    o.mode = SG_REFINE_EXACT;
    CHECK_EQ_INT(run(belt_chain(&k_belt, &m, -1.0, 2.0, 1.0), &o, x, 3, &r), SG_E_STRUCTURE);
    o.mode = SG_REFINE_DEFAULT;
    CHECK_EQ_INT(run(belt_chain(&k_belt, &m, -1.0, 2.0, 1.0), &o, x, 3, &r), SG_OK);
    CHECK(r.certified == 0);
    /* a wrong hook is caught by the check against the feature map */
    o.mode = SG_REFINE_EXACT;
    CHECK_EQ_INT(run(belt_chain(&k_belt_wrong, &m, -10.0, -0.5, 1.0), &o, x, 3, &r),
                 SG_E_STRUCTURE);
    CHECK_EQ_INT(run(belt_chain(&k_belt_wrong, &m, 0.5, 10.0, 1.0), &o, x, 3, &r), SG_OK);
    /* black box: no hook is used */
    o.flags = SG_REFINE_FLAG_BLACK_BOX;
    CHECK_EQ_INT(run(belt_chain(&k_belt, &m, -10.0, -0.5, 1.0), &o, x, 3, &r), SG_E_STRUCTURE);
    /* the direct feature map without a hook is structured like the direct types */
    o.flags = 0;
    CHECK_EQ_INT(run(belt_chain(&k_plain_direct, &m, 0.5, 10.0, 1.0), &o, x, 3, &r), SG_OK);
    CHECK(r.certified == 1);
    CHECK_EQ_INT(run(belt_chain(sg_direct_type(2), &m, 0.5, 10.0, 1.0), &o, xd, 3, &r), SG_OK);
    CHECK(memcmp(x, xd, sizeof x) == 0);
}

/* --- the acceptance rule (subgoal/refine.h) ------------------------------------------------ */

static unsigned char g_ta[512], g_tb[512];

/* The configurations every rule test runs: DEFAULT (branch and bound on direct types), EXACT,
 * GA, and DEFAULT black box (iterated local search). exact: the search finds the optimum itself
 * (the GA gets close). */
typedef struct {
    sg_refine_mode mode;
    uint32_t flags;
    int exact;
} rule_config;

static const rule_config k_rule_configs[4] = {{SG_REFINE_DEFAULT, 0u, 1},
                                              {SG_REFINE_EXACT, 0u, 1},
                                              {SG_REFINE_GA, 0u, 0},
                                              {SG_REFINE_DEFAULT, SG_REFINE_FLAG_BLACK_BOX, 1}};

/* A table of one leaf c0 + c1 x0 + c2 x1 over two features, version 2 with `resolution`. */
static size_t linear_table(unsigned char *t, double c0, double c1, double c2, double resolution)
{
    static const int f[1] = {-1};
    static const uint32_t l[1] = {0}, rr[1] = {0};
    static const double thr[1] = {0};
    double coef[3];
    coef[0] = c0;
    coef[1] = c1;
    coef[2] = c2;
    return tb_to_v2(t, make_table(t, 2, 1, f, l, rr, thr, 1, coef, NULL), resolution);
}

/* One direct2 action over free ids 1, 2 in [0, 1] (default values 0) with the given table. */
static sg_chain *rule_chain(sg_model *m, const unsigned char *t, size_t size)
{
    sg_chain *c = NULL;
    const int32_t a[2] = {1, 2};
    CHECK_EQ_INT(sg_model_view(t, size, m), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 2, 4, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(2), m, a, 2), SG_OK);
    return c;
}

static void rule_options(sg_refine_options *o, const rule_config *k, sg_real fraction)
{
    sg_refine_defaults(o);
    o->mode = k->mode;
    o->flags = k->flags;
    o->accept_fraction = fraction;
}

/* 10 - 0.25 x0 - 1.0 x1, resolution 1, accept_fraction 0.5: threshold 0.5. x0 gains 0.25
 * (below): back to its start 0; x1 gains 1.0 (above): moves to 1. Without the rule both move. */
static void test_rule_below_and_above(void)
{
    sg_model m;
    sg_chain *c = rule_chain(&m, g_ta, linear_table(g_ta, 10.0, -0.25, -1.0, 1.0));
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[2];
    size_t k;
    CHECK(m.resolution == 1.0);
    CHECK(sg_refine_workspace_size(2, &o) <= sizeof g_ws);
    for (k = 0; k < 4; ++k) {
        const rule_config *q = &k_rule_configs[k];
        rule_options(&o, q, 0.5);
        CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
        CHECK(x[0] == 0.0);
        CHECK(q->exact ? x[1] == 1.0 : x[1] > 0.5);
        CHECK(q->exact ? r.reverted == 1u : r.reverted <= 1u);
        CHECK(q->exact ? r.total == 9.0 : r.total < 9.5);
        CHECK(r.total <= 8.75 + 0.5);
        CHECK(r.evaluations <= o.budget);
        if (q->mode == SG_REFINE_EXACT)
            CHECK(r.certified == 1 && r.lower_bound <= 8.75);
        o.accept_fraction = 0.0; /* the rule off: the search's optimum */
        CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
        CHECK(q->exact ? (x[0] == 1.0 && x[1] == 1.0) : x[0] > 0.5);
        CHECK_EQ_INT(r.reverted, 0);
        /* a warm start is the start point: x0 goes back to its warm-start value */
        {
            const sg_real x0[2] = {0.5, 0.5};
            rule_options(&o, q, 0.5);
            o.x0 = x0;
            CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
            CHECK(x[0] == 0.5);
            CHECK(q->exact ? x[1] == 1.0 : x[1] > 0.5);
        }
    }
}

/* A gain of exactly the threshold goes to the start; one a little above it stays. Then two gains
 * of 0.375 each: setting both back would cost 0.75 > 0.5, so only the first goes back (the
 * result stays within the threshold of the optimum). */
static void test_rule_ties_and_sums(void)
{
    sg_model m;
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[2];
    size_t k;
    for (k = 0; k < 4; ++k) {
        const rule_config *q = &k_rule_configs[k];
        sg_chain *c = rule_chain(&m, g_ta, linear_table(g_ta, 10.0, -0.5, -1.0, 1.0));
        rule_options(&o, q, 0.5);
        CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
        CHECK(x[0] == 0.0);
        if (q->exact) {
            CHECK(x[1] == 1.0 && r.reverted == 1u && r.total == 9.0);
            c = rule_chain(&m, g_ta, linear_table(g_ta, 10.0, -0.5009765625, -1.0, 1.0));
            CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
            CHECK(x[0] == 1.0 && x[1] == 1.0 && r.reverted == 0u);
        }
        c = rule_chain(&m, g_ta, linear_table(g_ta, 10.0, -0.375, -0.375, 1.0));
        CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
        CHECK(x[0] == 0.0 && x[1] > 0.5);
        CHECK(!q->exact || (x[1] == 1.0 && r.total == 9.625));
    }
}

/* Neither variable alone is worth keeping back (each alone costs 1.375 more than the optimum),
 * but the start point as a whole is within the threshold (0.375 worse): the start is taken.
 * Cells: x0 <= 0.5 ? (x1 <= 0.5 ? 10 : 11) : (x1 <= 0.5 ? 11 : 9.625). */
static void test_rule_whole_start(void)
{
    static const int f[7] = {0, 1, -1, -1, 1, -1, -1};
    static const uint32_t a[7] = {1, 2, 0, 1, 5, 2, 3}, b[7] = {4, 3, 0, 0, 6, 0, 0};
    static const double t[7] = {0.5, 0.5, 0, 0, 0.5, 0, 0};
    static const double coef[12] = {10, 0, 0, 11, 0, 0, 11, 0, 0, 9.625, 0, 0};
    sg_model m;
    sg_chain *c = rule_chain(&m, g_ta,
                             tb_to_v2(g_ta, make_table(g_ta, 2, 7, f, a, b, t, 4, coef, NULL), 1.0));
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[2];
    size_t k;
    for (k = 0; k < 4; ++k) {
        rule_options(&o, &k_rule_configs[k], 0.5);
        CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
        CHECK(x[0] == 0.0 && x[1] == 0.0);
        CHECK_EQ_INT(r.reverted, 2);
        CHECK(r.total == 10.0);
        o.accept_fraction = 0.0;
        CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
        CHECK(x[0] > 0.5 && x[1] > 0.5 && r.total == 9.625);
    }
}

/* Each objective's threshold sums the resolutions of its own window's models: two direct1
 * actions 10 - 0.25 x (ids 1 and 2), the first table of resolution 0, the second of 1;
 * accept_fraction 0.5. Greedy: the first objective has threshold 0 (x1 moves to 1), the second
 * 0.5 (x2 stays at 0). Refined over both: threshold 0.5; x1 goes back (0.25), then x2 too
 * (0.5 in all: a tie). */
static void test_rule_per_window(void)
{
    static const int f[1] = {-1};
    static const uint32_t l[1] = {0}, rr[1] = {0};
    static const double t[1] = {0}, coef[2] = {10.0, -0.25};
    sg_model m1, m2;
    sg_chain *c = NULL;
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[2];
    const int32_t a1[1] = {1}, a2[1] = {2};
    size_t k;
    size_t s1 = tb_to_v2(g_ta, make_table(g_ta, 1, 1, f, l, rr, t, 1, coef, NULL), 0.0);
    size_t s2 = tb_to_v2(g_tb, make_table(g_tb, 1, 1, f, l, rr, t, 1, coef, NULL), 1.0);
    CHECK_EQ_INT(sg_model_view(g_ta, s1, &m1), SG_OK);
    CHECK_EQ_INT(sg_model_view(g_tb, s2, &m2), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 2, 4, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), &m1, a1, 1), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), &m2, a2, 1), SG_OK);
    for (k = 0; k < 4; ++k) {
        const rule_config *q = &k_rule_configs[k];
        rule_options(&o, q, 0.5);
        o.strategy = SG_STRATEGY_GREEDY;
        CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
        CHECK(x[1] == 0.0 && (q->exact ? x[0] == 1.0 : x[0] > 0.5));
        CHECK_EQ_INT(r.objectives, 2);
        o.strategy = SG_STRATEGY_REFINED;
        CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
        CHECK(x[0] == 0.0 && x[1] == 0.0 && r.total == 20.0);
        CHECK(!q->exact || r.reverted == 2u);
    }
}

/* Results are bit for bit those of the search alone when the threshold is 0: a version-1 table,
 * a version-2 table of resolution 0, and one of resolution 1 with accept_fraction 0 give the
 * same x, totals, evaluations and nodes, in every mode and strategy; no evaluation is
 * reserved. */
static void test_rule_off_at_zero(void)
{
    sg_model m;
    sg_refine_options o;
    sg_refine_result r[3];
    sg_real x[3][3], xs[3][2];
    size_t k, strat, v;
    for (k = 0; k < 4; ++k)
        for (strat = 0; strat < 2; ++strat) {
            for (v = 0; v < 3; ++v) { /* the direct chain: branch and bound, lines, GA */
                sg_chain *c = NULL;
                const int32_t a1[2] = {1, 2}, a2[2] = {2, 3};
                size_t size = tb_small_table(g_t1);
                if (v > 0u)
                    size = tb_to_v2(g_t1, size, v == 1u ? 0.0 : 1.0);
                CHECK_EQ_INT(sg_model_view(g_t1, size, &m), SG_OK);
                CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 4, 8, &c), SG_OK);
                CHECK_EQ_INT(sg_chain_set_free(c, 1, 0.0, 10.0, 0), SG_OK);
                CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 10.0, 0), SG_OK);
                CHECK_EQ_INT(sg_chain_set_free(c, 3, 1.0, 9.0, 0), SG_OK);
                CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(2), &m, a1, 2), SG_OK);
                CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(2), &m, a2, 2), SG_OK);
                rule_options(&o, &k_rule_configs[k], v == 2u ? 0.0 : 0.1);
                o.strategy = strat ? SG_STRATEGY_GREEDY : SG_STRATEGY_REFINED;
                o.budget = 700;
                (void)run(c, &o, x[v], 3, &r[v]);
                CHECK_EQ_INT(r[v].reverted, 0);
                if (k_rule_configs[k].mode == SG_REFINE_GA) /* nothing reserved: all of it */
                    CHECK_EQ_INT(r[v].evaluations, o.budget);
            }
            for (v = 1; v < 3; ++v) {
                CHECK(memcmp(x[0], x[v], sizeof x[0]) == 0 && r[0].total == r[v].total);
                CHECK(r[0].evaluations == r[v].evaluations && r[0].nodes == r[v].nodes);
                CHECK(r[0].status == r[v].status && r[0].certified == r[v].certified);
            }
            for (v = 0; v < 3 && k_rule_configs[k].mode != SG_REFINE_EXACT; ++v) {
                sg_model m1, m2; /* the soccer chain: the iterated local search and the GA */
                sg_chain *c = soccer_chain(&m1, &m2, v == 0u ? -1.0 : (v == 1u ? 0.0 : 1.0));
                rule_options(&o, &k_rule_configs[k], v == 2u ? 0.0 : 0.1);
                o.strategy = strat ? SG_STRATEGY_GREEDY : SG_STRATEGY_REFINED;
                o.budget = 700;
                CHECK_EQ_INT(run(c, &o, xs[v], 2, &r[v]), SG_OK);
                CHECK(memcmp(xs[0], xs[v], sizeof xs[0]) == 0 && r[0].total == r[v].total);
                CHECK(r[0].evaluations == r[v].evaluations && r[v].reverted == 0u);
            }
        }
}

/* The rule's evaluations come out of the budget: every budget from 1 to 120, every mode,
 * greedy and refined, thresholds from none to everything: evaluations <= budget, x in the
 * bounds, refined over the whole chain never worse than the start point. */
static void test_rule_budget(void)
{
    static const double fractions[3] = {0.0, 0.5, 1e6};
    sg_model m;
    sg_chain *c;
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[3], def[3], def_total;
    size_t size = tb_to_v2(g_t1, tb_small_table(g_t1), 1.0), k, fi, strat;
    uint32_t budget;
    const int32_t a1[2] = {1, 2}, a2[2] = {2, 3};
    c = NULL;
    CHECK_EQ_INT(sg_model_view(g_t1, size, &m), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 4, 8, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, 0.0, 10.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 10.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 3, 1.0, 9.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(2), &m, a1, 2), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(2), &m, a2, 2), SG_OK);
    CHECK_EQ_INT(sg_chain_default_x(c, def, 3), SG_OK);
    CHECK_EQ_INT(sg_chain_cost(c, def, 3, &def_total, NULL, 0), SG_OK);
    for (k = 0; k < 4; ++k)
        for (fi = 0; fi < 3; ++fi)
            for (strat = 0; strat < 2; ++strat)
                for (budget = 1; budget <= 120; ++budget) {
                    sg_status st;
                    rule_options(&o, &k_rule_configs[k], fractions[fi]);
                    o.strategy = strat ? SG_STRATEGY_GREEDY : SG_STRATEGY_REFINED;
                    o.budget = budget;
                    st = run(c, &o, x, 3, &r);
                    CHECK(st == SG_OK || st == SG_E_NOT_CONVERGED);
                    CHECK(r.evaluations <= budget);
                    CHECK(in_bounds(c, x));
                    if (!strat)
                        CHECK(r.total <= def_total);
                    if (fi == 2u && !strat) /* everything is a tie: the start point */
                        CHECK(memcmp(x, def, sizeof def) == 0 && r.total == def_total);
                }
    /* accept_fraction must be a number >= 0 */
    sg_refine_defaults(&o);
    CHECK(o.accept_fraction == 0.1);
    o.accept_fraction = -0.1;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_E_ARGUMENT);
    CHECK_EQ_INT(sg_refine_workspace_size(3, &o), 0);
    o.accept_fraction = NAN;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_E_ARGUMENT);
}

int main(void)
{
    test_modes_on_direct_chain();
    test_soccer_and_receding_horizon();
    test_mixed_chain();
    test_commit_compacts();
    test_firmware_loop();
    test_errors();
    test_structure_hooks();
    test_rule_below_and_above();
    test_rule_ties_and_sums();
    test_rule_whole_start();
    test_rule_per_window();
    test_rule_off_at_zero();
    test_rule_budget();
    return check_summary("test_refine");
}
