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
    CHECK_EQ_INT(sg_refine(c, &o, g_ws, need, &r), SG_OK); /* exactly the size asked for */
    CHECK_EQ_INT(sg_refine(c, &o, g_ws, need - 1u, &r), SG_E_WORKSPACE);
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

/* --- start points and windows ------------------------------------------------------------- */

static unsigned char g_t1f[256];

/* One direct1 action over id 1, free in [lo, hi] (angular or not), cost 1 + slope * x. */
static sg_chain *one_var_chain(sg_model *m, sg_real lo, sg_real hi, int angular, double slope)
{
    static const int f[1] = {-1};
    static const uint32_t l[1] = {0}, rr[1] = {0};
    static const double t[1] = {0};
    double coef[2];
    sg_chain *c = NULL;
    const int32_t a[1] = {1};
    coef[0] = 1.0;
    coef[1] = slope;
    CHECK_EQ_INT(sg_model_view(g_t1f, make_table(g_t1f, 1, 1, f, l, rr, t, 1, coef, NULL), m),
                 SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 2, 4, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, lo, hi, angular), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), m, a, 1), SG_OK);
    return c;
}

/* The start point from an angular warm start x0 (moved by whole turns into the range when it
 * has an image there, else clamped), as strategy DEFAULT returns it (x is the start point, no
 * evaluation), and as an error returns a warm start given in place: the same value both ways. */
static sg_real warm_start_of(sg_real lo, sg_real hi, int angular, sg_real x0)
{
    sg_model m;
    sg_chain *c = one_var_chain(&m, lo, hi, angular, 0.0);
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[1], xin[1];
    sg_refine_defaults(&o);
    o.strategy = SG_STRATEGY_DEFAULT;
    xin[0] = x0;
    o.x0 = xin;
    CHECK_EQ_INT(run(c, &o, x, 1, &r), SG_OK);
    CHECK_EQ_INT(r.evaluations, 0);
    xin[0] = x[0];
    x[0] = x0; /* in place, and the workspace too small */
    o.x0 = x;
    memset(&r, 0, sizeof r);
    r.x = x;
    r.n_x = 1;
    CHECK_EQ_INT(sg_refine(c, &o, g_ws, 8, &r), SG_E_WORKSPACE);
    CHECK(x[0] == xin[0]);
    return xin[0];
}

static void test_warm_start_angles(void)
{
    /* the range [4 - 2 pi, 5 - 2 pi] (4 - 2 pi is exact: Sterbenz): 4 lies exactly one turn
     * above lo, so its image is lo itself */
    const sg_real lo = 4.0 - SG_TWO_PI, hi = lo + 1.0;
    CHECK(4.0 - lo == SG_TWO_PI);
    CHECK(warm_start_of(lo, hi, 1, 4.0) == lo);
    /* a turn and 0.25 below lo, and three turns and 0.25 above: lo + 0.25 */
    CHECK_NEAR(warm_start_of(lo, hi, 1, lo + 0.25 - SG_TWO_PI), lo + 0.25, 1e-12);
    CHECK_NEAR(warm_start_of(lo, hi, 1, lo + 0.25 + 3.0 * SG_TWO_PI), lo + 0.25, 1e-12);
    CHECK_NEAR(warm_start_of(lo, hi, 1, lo + 0.25 - 5.0 * SG_TWO_PI), lo + 0.25, 1e-11);
    /* inside: itself, bit for bit; the ends too */
    CHECK(warm_start_of(lo, hi, 1, lo + 0.5) == lo + 0.5);
    CHECK(warm_start_of(lo, hi, 1, hi) == hi);
    /* no image in the range (3 is 2 above hi, 3.28 below lo + 2 pi): clamped */
    CHECK(warm_start_of(0.0, 1.0, 1, 3.0) == 1.0);
    /* not angular: plain clamping, no turns */
    CHECK(warm_start_of(lo, hi, 0, 4.0) == hi);
    CHECK(warm_start_of(lo, hi, 0, lo + 0.25 - SG_TWO_PI) == lo);
    /* the full circle [-pi, pi]: 3 pi / 2 is -pi / 2 */
    CHECK_NEAR(warm_start_of(-SG_PI, SG_PI, 1, 1.5 * SG_PI), -0.5 * SG_PI, 1e-12);
    CHECK_NEAR(warm_start_of(-SG_PI, SG_PI, 1, -2.5 * SG_PI), -0.5 * SG_PI, 1e-12);
}

/* A horizon that reaches the end of the chain is one objective over the whole rest, exactly as
 * SG_REFINE_HORIZON_ALL; a shorter one slides (docs/refine.md, "Strategies"). */
static void test_horizon_reaching_the_end(void)
{
    sg_model m;
    sg_chain *c = direct_chain(&m);
    sg_refine_options o;
    sg_refine_result r, rall;
    sg_real x[3], xall[3];
    uint32_t h;
    sg_refine_defaults(&o);
    o.mode = SG_REFINE_EXACT;
    CHECK_EQ_INT(run(c, &o, xall, 3, &rall), SG_OK);
    CHECK_EQ_INT(rall.objectives, 1);
    CHECK(rall.certified == 1 && rall.lower_bound > -INFINITY);
    for (h = 2; h <= 3; ++h) { /* the current action and the next 2 (3): past the end */
        o.horizon = h;
        CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_OK);
        CHECK_EQ_INT(r.objectives, 1);
        CHECK(memcmp(x, xall, sizeof x) == 0 && r.total == rall.total);
        CHECK(r.evaluations == rall.evaluations && r.lower_bound == rall.lower_bound);
    }
    /* from action 1 the rest is one action: horizon 1 reaches the end, one objective with
     * its lower bound */
    o.first_action = 1;
    o.horizon = 1;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_OK);
    CHECK_EQ_INT(r.objectives, 1);
    CHECK(r.lower_bound > -INFINITY && r.lower_bound <= r.total);
    o.horizon = SG_REFINE_HORIZON_ALL;
    CHECK_EQ_INT(run(c, &o, xall, 3, &rall), SG_OK);
    CHECK(memcmp(x, xall, sizeof x) == 0 && r.evaluations == rall.evaluations);
    /* horizon 0 over two actions slides: two objectives, no single bound */
    o.first_action = 0;
    o.horizon = 0;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_OK);
    CHECK_EQ_INT(r.objectives, 2);
    CHECK(r.lower_bound == -INFINITY);
}

/* The iterated local search's first line search of a variable tries its range ends first
 * (docs/refine.md): with a budget of three evaluations (the start, lo, hi) a black-box search
 * from the middle of [0, 10] on the cost 1 - x reaches hi. */
static void test_ils_tries_range_ends_first(void)
{
    sg_model m;
    sg_chain *c = one_var_chain(&m, 0.0, 10.0, 0, -1.0);
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[1];
    const sg_real x0[1] = {5.0};
    sg_refine_defaults(&o);
    o.flags = SG_REFINE_FLAG_BLACK_BOX;
    o.x0 = x0;
    o.budget = 3;
    CHECK_EQ_INT(run(c, &o, x, 1, &r), SG_OK);
    CHECK(x[0] == 10.0 && r.total == -9.0);
    CHECK_EQ_INT(r.evaluations, 3);
    c = one_var_chain(&m, 0.0, 10.0, 0, 1.0); /* 1 + x: lo */
    CHECK_EQ_INT(run(c, &o, x, 1, &r), SG_OK);
    CHECK(x[0] == 0.0 && r.total == 1.0);
}

/* Constant parameters enter the structure as the chain computes them, scale * value + offset:
 * a bound id referenced as 2 v + 0.5 (v = 3: parameter 6.5) and, greedy, an id chosen by the
 * first objective referenced the same way, keep the direct types structured (EXACT solves and
 * certifies them). Small table with x0 = 6.5 > 5: x1 <= 3 ? 3.5 + x1 : 0.5 x1, so the optimum is
 * the first double past 3. */
static void test_scaled_constants_structured(void)
{
    sg_model m;
    sg_chain *c = NULL;
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[2];
    const sg_param_ref refs[2] = {{1, 2.0, 0.5}, {2, 1.0, 0.0}};
    const int32_t a1[1] = {1};
    size_t size = tb_small_table(g_t1);
    CHECK_EQ_INT(sg_model_view(g_t1, size, &m), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 4, 8, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 1, 3.0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 10.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action_refs(c, sg_direct_type(2), &m, refs, 2), SG_OK);
    sg_refine_defaults(&o);
    o.mode = SG_REFINE_EXACT;
    CHECK_EQ_INT(run(c, &o, x, 1, &r), SG_OK);
    CHECK(r.certified == 1);
    CHECK(x[0] == nextafter(3.0, INFINITY));
    CHECK(r.total == 0.5 * nextafter(3.0, INFINITY));
    /* greedy: a direct1 action first chooses id 1 in [2.5, 3] (cost 1 + 0 x: any value, its
     * default 0 clamped to 2.5 stays), then the direct2 action sees 2 * 2.5 + 0.5 = 5.5 */
    {
        static const int f[1] = {-1};
        static const uint32_t l[1] = {0}, rr[1] = {0};
        static const double t[1] = {0}, coef[2] = {1.0, 0.0};
        sg_model m1;
        CHECK_EQ_INT(sg_model_view(g_t1f, make_table(g_t1f, 1, 1, f, l, rr, t, 1, coef, NULL),
                                   &m1), SG_OK);
        sg_chain_clear(c);
        CHECK_EQ_INT(sg_chain_set_free(c, 1, 2.5, 3.0, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 10.0, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), &m1, a1, 1), SG_OK);
        CHECK_EQ_INT(sg_chain_add_action_refs(c, sg_direct_type(2), &m, refs, 2), SG_OK);
        o.strategy = SG_STRATEGY_GREEDY;
        CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
        CHECK_EQ_INT(r.objectives, 2);
        CHECK(r.certified == 1);
        CHECK(x[0] == 2.5 && x[1] == nextafter(3.0, INFINITY));
    }
}

/* --- branch and bound: hand traces and honest bounds ------------------------------------------ */

static unsigned char g_tbb[4][1024];

/* A one-feature table from node rows {feature, left, right} and thresholds, leaves (c0, c1). */
static void bb_table(sg_model *m, int k, uint32_t nn, const int *feat, const uint32_t *a,
                     const uint32_t *b, const double *thr, uint32_t nl, const double *coef)
{
    CHECK_EQ_INT(sg_model_view(g_tbb[k], make_table(g_tbb[k], 1, nn, feat, a, b, thr, nl, coef, NULL),
                               m), SG_OK);
}

/* Actions direct1 over id 1 free in [lo, hi], one per model. */
static sg_chain *bb_chain(const sg_model *m, size_t n_models, sg_real lo, sg_real hi)
{
    sg_chain *c = NULL;
    const int32_t a[1] = {1};
    size_t i;
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 4, 4, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, lo, hi, 0), SG_OK);
    for (i = 0; i < n_models; ++i)
        CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), &m[i], a, 1), SG_OK);
    return c;
}

static sg_status bb_run(const sg_chain *c, sg_real x0, sg_real tolerance, uint32_t budget,
                        uint32_t depth, sg_real *x, sg_refine_result *r)
{
    sg_refine_options o;
    sg_real start[1];
    start[0] = x0;
    sg_refine_defaults(&o);
    o.mode = SG_REFINE_EXACT;
    o.x0 = start;
    o.tolerance = tolerance;
    o.budget = budget;
    o.max_depth = depth;
    return run(c, &o, x, 1, r);
}

static void test_bnb_traces(void)
{
    sg_model m[2];
    sg_chain *c;
    sg_refine_result r;
    sg_real x[1];
    uint32_t budget;
    /* a box that starts exactly at a threshold reaches the left child (x <= t includes t):
     * x in [5, 10], x <= 5 ? 0 : 10, from x0 = 10: the optimum is x = 5 */
    {
        static const int f[3] = {0, -1, -1};
        static const uint32_t a[3] = {1, 0, 1}, b[3] = {2, 0, 0};
        static const double t[3] = {5.0, 0, 0}, coef[4] = {0.0, 0.0, 10.0, 0.0};
        bb_table(&m[0], 0, 3, f, a, b, t, 2, coef);
        c = bb_chain(m, 1, 5.0, 10.0);
        CHECK_EQ_INT(bb_run(c, 10.0, 1e-9, 4000, 128, x, &r), SG_OK);
        CHECK(r.certified == 1 && x[0] == 5.0 && r.total == 0.0 && r.lower_bound == 0.0);
    }
    /* the shallowest straddled split first: x in [0, 10], x <= 5 ? (x <= 2 ? 1 : 3) : 4, from
     * x0 = 10 (cost 4). The root [0, 10] (bound 1) splits at 5: [0, 5] (bound 1) first, (5, 10]
     * (bound 4) waits; [0, 5] splits at 2: [0, 2] (bound 1, one leaf: its corner costs 1) first,
     * (2, 5] (bound 3) waits; both waiting boxes are then pruned. 3 nodes visited */
    {
        static const int f[5] = {0, 0, -1, -1, -1};
        static const uint32_t a[5] = {1, 2, 0, 1, 2}, b[5] = {4, 3, 0, 0, 0}; /* pre-order */
        static const double t[5] = {5.0, 2.0, 0, 0, 0}, coef[6] = {1, 0, 3, 0, 4, 0};
        bb_table(&m[0], 0, 5, f, a, b, t, 3, coef);
        c = bb_chain(m, 1, 0.0, 10.0);
        CHECK_EQ_INT(bb_run(c, 10.0, 1e-9, 4000, 128, x, &r), SG_OK);
        CHECK(r.certified == 1 && r.total == 1.0 && x[0] >= 0.0 && x[0] <= 2.0);
        CHECK_EQ_INT(r.nodes, 3);
        CHECK(r.lower_bound == 1.0);
    }
    /* two actions on x in [0, 10]: A = x <= 5 ? x : k, B = 10 - x, from x0 = 6 (cost k + 4).
     * The root splits at 5: [0, 5] has the (loose) bound 0 + 5 = 5, (5, 10] the bound k + 0 = k;
     * [0, 5] goes first and its corner costs 10 (A + B = 10 all over it) */
    {
        static const int fa[3] = {0, -1, -1}, fb[1] = {-1};
        static const uint32_t aa[3] = {1, 0, 1}, ba[3] = {2, 0, 0}, ab[1] = {0}, bb[1] = {0};
        static const double ta[3] = {5.0, 0, 0}, tb[1] = {0}, cb[2] = {10.0, -1.0};
        double ca[4] = {0.0, 1.0, 20.0, 0.0};
        /* k = 20: (5, 10] with its bound 20 above the incumbent 10 is pruned unvisited: the
         * root and [0, 5], 2 nodes; the optimum is 10 */
        bb_table(&m[0], 0, 3, fa, aa, ba, ta, 2, ca);
        bb_table(&m[1], 1, 1, fb, ab, bb, tb, 1, cb);
        c = bb_chain(m, 2, 0.0, 10.0);
        CHECK_EQ_INT(bb_run(c, 6.0, 1e-9, 4000, 128, x, &r), SG_OK);
        CHECK(r.certified == 1 && r.total == 10.0 && r.lower_bound == 10.0);
        CHECK_EQ_INT(r.nodes, 2);
        /* k = 8: the optimum is 8 at x = 10, in the waiting box */
        ca[2] = 8.0;
        bb_table(&m[0], 0, 3, fa, aa, ba, ta, 2, ca);
        CHECK_EQ_INT(bb_run(c, 6.0, 1e-9, 4000, 128, x, &r), SG_OK);
        CHECK(r.certified == 1 && r.total == 8.0 && x[0] == 10.0 && r.lower_bound == 8.0);
        CHECK_EQ_INT(r.nodes, 3);
        /* with a tolerance of 0.5 the waiting box (bound 8 >= 10 - 0.5 * 10) is pruned: the
         * result is 10 (within the tolerance: certified), and the bound is the pruned box's 8,
         * not the incumbent's 10 (the optimum is 8) */
        CHECK_EQ_INT(bb_run(c, 6.0, 0.5, 4000, 128, x, &r), SG_OK);
        CHECK(r.certified == 1 && r.total == 10.0 && x[0] <= 5.0);
        CHECK(r.lower_bound == 8.0);
        CHECK_EQ_INT(r.nodes, 2);
        /* every budget: the bound stays at or below the optimum 8, the result at or above */
        for (budget = 1; budget <= 12; ++budget) {
            sg_status st = bb_run(c, 6.0, 1e-9, budget, 128, x, &r);
            CHECK(st == SG_OK || st == SG_E_NOT_CONVERGED);
            CHECK(r.lower_bound <= 8.0 && r.total >= 8.0 && r.evaluations <= budget);
            CHECK((st == SG_OK) == (r.certified == 1));
            CHECK(r.certified == 0 || r.total == 8.0);
        }
    }
    /* a tolerance of 1 (a gap of the whole incumbent accepted) with costs >= 0: the root's
     * bound is within it of the start point, which is returned after one node. x <= 5 ? 1 : 2,
     * from x0 = 10 (cost 2): the bound 1 is the root's, not the incumbent's 2 */
    {
        static const int f[3] = {0, -1, -1};
        static const uint32_t a[3] = {1, 0, 1}, b[3] = {2, 0, 0};
        static const double t[3] = {5.0, 0, 0}, coef[4] = {1.0, 0.0, 2.0, 0.0};
        bb_table(&m[0], 0, 3, f, a, b, t, 2, coef);
        c = bb_chain(m, 1, 0.0, 10.0);
        CHECK_EQ_INT(bb_run(c, 10.0, 1.0, 4000, 128, x, &r), SG_OK);
        CHECK(r.certified == 1 && x[0] == 10.0 && r.total == 2.0 && r.lower_bound == 1.0);
        CHECK_EQ_INT(r.nodes, 1);
        CHECK_EQ_INT(bb_run(c, 10.0, 1e-9, 4000, 128, x, &r), SG_OK);
        CHECK(r.certified == 1 && x[0] <= 5.0 && r.total == 1.0 && r.lower_bound == 1.0);
    }
    /* max_depth 1: one frame, so the box [0, 5] of x <= 5 ? (x <= 2 ? 3 : 4) : 8 - 0.5 x cannot
     * be split; from x0 = 7 (cost 4.5) the search still finds 3 at x = 10 in (5, 10], whose
     * bound equals it, but the search did not finish: SG_E_NOT_CONVERGED, never certified
     * (docs/refine.md: depth used up first), with the valid bound 3 */
    {
        static const int f[5] = {0, 0, -1, -1, -1};
        static const uint32_t a[5] = {1, 2, 0, 1, 2}, b[5] = {4, 3, 0, 0, 0}; /* pre-order */
        static const double t[5] = {5.0, 2.0, 0, 0, 0}, coef[6] = {3, 0, 4, 0, 8, -0.5};
        bb_table(&m[0], 0, 5, f, a, b, t, 3, coef);
        c = bb_chain(m, 1, 0.0, 10.0);
        CHECK_EQ_INT(bb_run(c, 7.0, 1e-9, 4000, 1, x, &r), SG_E_NOT_CONVERGED);
        CHECK(r.certified == 0 && r.total == 3.0 && r.lower_bound == 3.0);
        CHECK_EQ_INT(bb_run(c, 7.0, 1e-9, 4000, 2, x, &r), SG_OK);
        CHECK(r.certified == 1 && r.total == 3.0 && r.lower_bound == 3.0);
    }
}

/* Random direct chains over up to 3 variables (refs the identity, so every feature is a
 * variable), random trees with thresholds on a grid, optional clamps, range ends on thresholds
 * sometimes: the cost is linear inside each cell of the grid of range ends, thresholds, the
 * first doubles past them and the clamp bounds, so a brute force over that grid finds the
 * optimum. Branch and bound: certified results are optimal within the tolerance, and for every
 * budget and depth the bound is at or below the optimum and the result at or above it. */
static uint64_t g_bb_rng = 0x9E3779B97F4A7C15ull;
static double bb_uni(void)
{
    g_bb_rng ^= g_bb_rng << 13;
    g_bb_rng ^= g_bb_rng >> 7;
    g_bb_rng ^= g_bb_rng << 17;
    return (double)(g_bb_rng >> 11) / 9007199254740992.0;
}
static uint32_t bb_below(uint32_t n) { return (uint32_t)(bb_uni() * n) % n; }

static const double k_bb_thr[6] = {1.0, 2.5, 4.0, 5.0, 6.0, 7.5};

typedef struct {
    uint32_t nn, nl, nf;
    int feat[15];
    uint32_t a[15], b[15];
    double thr[15], coef[8 * 3];
} bb_tree;

static uint32_t bb_gen(bb_tree *t, uint32_t depth)
{
    uint32_t idx = t->nn++;
    if (depth >= 3u || t->nn + 2u > 15u || t->nl >= 7u || (depth > 0u && bb_uni() < 0.3)) {
        uint32_t j, row = t->nl++;
        static const double slopes[5] = {-1.0, -0.5, 0.0, 0.5, 1.0};
        t->feat[idx] = -1;
        t->a[idx] = row;
        t->b[idx] = 0;
        t->thr[idx] = 0.0;
        t->coef[row * (t->nf + 1u)] = (double)bb_below(41) * 0.25;
        for (j = 0; j < t->nf; ++j)
            t->coef[row * (t->nf + 1u) + 1u + j] = slopes[bb_below(5)];
        return idx;
    }
    t->feat[idx] = (int)bb_below(t->nf);
    t->thr[idx] = k_bb_thr[bb_below(6)];
    t->a[idx] = bb_gen(t, depth + 1u);
    t->b[idx] = bb_gen(t, depth + 1u);
    return idx;
}

/* A random problem of bb_gen's trees over 1..3 variables and 1..3 actions; *n_var its free
 * variables, *best its optimum by brute force over the grid of range ends, thresholds, the
 * first doubles past them and the clamp bounds (the cost is linear inside each cell). */
static sg_chain *bb_random_chain(sg_model *m, uint32_t *n_var_out, double *best_out)
{
    static const double clamp2[4] = {2.5, 7.5, 1.0, 6.0};
    sg_chain *c = NULL;
    uint32_t n_var = 1u + bb_below(3), n_act = 1u + bb_below(3), k, i, i0, i1, i2;
    double lo[3], hi[3], grid[3][32], best = INFINITY;
    uint32_t ng[3];
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 4, 8, &c), SG_OK);
    for (i = 0; i < n_var; ++i) {
        lo[i] = bb_uni() < 0.5 ? 0.0 : k_bb_thr[bb_below(3)];
        hi[i] = bb_uni() < 0.5 ? 10.0 : k_bb_thr[3u + bb_below(3)];
        CHECK_EQ_INT(sg_chain_set_free(c, (int32_t)i + 1, lo[i], hi[i], 0), SG_OK);
    }
    for (k = 0; k < n_act; ++k) {
        bb_tree t;
        int32_t ids[2];
        uint32_t nf = n_var > 1u && bb_uni() < 0.6 ? 2u : 1u;
        int clamped = bb_uni() < 0.3;
        memset(&t, 0, sizeof t);
        t.nf = nf;
        (void)bb_gen(&t, 0);
        ids[0] = (int32_t)bb_below(n_var) + 1;
        ids[1] = (int32_t)((uint32_t)(ids[0] - 1 + 1u + bb_below(n_var - 1u > 0u ? n_var - 1u : 1u)) % n_var) + 1;
        CHECK_EQ_INT(sg_model_view(g_tbb[k], make_table(g_tbb[k], nf, t.nn, t.feat, t.a, t.b,
                                                        t.thr, t.nl, t.coef,
                                                        clamped ? clamp2 : NULL), &m[k]),
                     SG_OK);
        CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(nf), &m[k], ids, nf), SG_OK);
    }
    /* the grid: range ends, thresholds and clamp bounds inside, and the doubles after them */
    for (i = 0; i < n_var; ++i) {
        const double pts[10] = {1.0, 2.5, 4.0, 5.0, 6.0, 7.5, 2.5, 7.5, 1.0, 6.0};
        uint32_t q;
        ng[i] = 0;
        grid[i][ng[i]++] = lo[i];
        grid[i][ng[i]++] = hi[i];
        for (q = 0; q < 10u; ++q)
            if (pts[q] >= lo[i] && pts[q] <= hi[i]) {
                grid[i][ng[i]++] = pts[q];
                if (nextafter(pts[q], INFINITY) <= hi[i])
                    grid[i][ng[i]++] = nextafter(pts[q], INFINITY);
            }
    }
    for (i0 = 0; i0 < ng[0]; ++i0)
        for (i1 = 0; i1 < (n_var > 1u ? ng[1] : 1u); ++i1)
            for (i2 = 0; i2 < (n_var > 2u ? ng[2] : 1u); ++i2) {
                sg_real y[3], v;
                y[0] = grid[0][i0];
                y[1] = n_var > 1u ? grid[1][i1] : 0.0;
                y[2] = n_var > 2u ? grid[2][i2] : 0.0;
                if (sg_chain_cost(c, y, n_var, &v, NULL, 0) == SG_OK && v < best)
                    best = v;
            }
    *n_var_out = n_var;
    *best_out = best;
    return c;
}

static void test_bnb_random_against_brute_force(void)
{
    int trial, bad_opt = 0, bad_bound = 0, bad_other = 0, n_cert = 0, n_open = 0;
    for (trial = 0; trial < 60; ++trial) {
        sg_model m[3];
        uint32_t n_var = 0;
        double best = INFINITY;
        sg_chain *c = bb_random_chain(m, &n_var, &best);
        {
            static const uint32_t budgets[6] = {1, 3, 6, 10, 25, 4000};
            static const uint32_t depths[3] = {1, 3, 128};
            uint32_t bi, di;
            for (bi = 0; bi < 6u; ++bi)
                for (di = 0; di < 3u; ++di) {
                    sg_refine_options o;
                    sg_refine_result r;
                    sg_real x[3];
                    sg_status st;
                    sg_refine_defaults(&o);
                    o.mode = SG_REFINE_EXACT;
                    o.budget = budgets[bi];
                    o.max_depth = depths[di];
                    o.tolerance = trial % 3 == 0 ? 0.05 : 1e-9;
                    st = run(c, &o, x, n_var, &r);
                    if (st != SG_OK && st != SG_E_NOT_CONVERGED) {
                        ++bad_other;
                        continue;
                    }
                    if (!(r.lower_bound <= best) || !(r.total >= best))
                        ++bad_bound;
                    if ((st == SG_OK) != (r.certified == 1) || r.evaluations > budgets[bi] ||
                        !in_bounds(c, x))
                        ++bad_other;
                    if (r.certified) {
                        ++n_cert;
                        if (!(r.total - best <= o.tolerance * fabs(r.total) + 1e-12))
                            ++bad_opt;
                    } else {
                        ++n_open;
                    }
                }
        }
    }
    CHECK_EQ_INT(bad_opt, 0);
    CHECK_EQ_INT(bad_bound, 0);
    CHECK_EQ_INT(bad_other, 0);
    CHECK(n_cert > 100 && n_open > 100);
}

/* --- the deadline (issue 12) --------------------------------------------------------------- */

/* A clock that ticks once per reading: the deadline then counts the refiner's clock readings
 * (one at the call's start, one per objective, one per evaluation), deterministically. */
static uint64_t tick_clock(void *user)
{
    uint64_t *t = (uint64_t *)user;
    return (*t)++;
}

/* Anytime under a deadline, on bb_random_chain's problems in every mode: deadline 0 or 1 (no
 * evaluation starts) returns the start point with deadline_hit; a tiny deadline returns a point
 * within the bounds, no worse than the start, after at most deadline + 1 evaluations, with a
 * lower bound at or below the brute-force optimum; exact mode's result only improves as the
 * deadline grows (its search is one sequence of boxes, cut at the deadline), so its status is
 * SG_E_NOT_CONVERGED while cut and SG_OK once certified; a deadline that never comes gives the
 * result of the same call without a clock, bit for bit. */
/* Counts a failed property of test_deadline_anytime and says where. */
#define BAD(cond)                                                                           \
    do {                                                                                    \
        if (cond) {                                                                         \
            ++bad;                                                                          \
            fprintf(stderr, "deadline: trial %d mode %u deadline %lu: %s\n", trial,          \
                    (unsigned)mi, (unsigned long)deadlines[di], #cond);                     \
        }                                                                                   \
    } while (0)

static void test_deadline_anytime(void)
{
    static const uint64_t deadlines[9] = {0, 1, 2, 3, 5, 8, 13, 40, 1000000000000ull};
    static const int modes[4] = {SG_REFINE_EXACT, SG_REFINE_DEFAULT, SG_REFINE_DEFAULT,
                                 SG_REFINE_GA};
    int trial, bad = 0, n_cut = 0, n_cert_cut = 0;
    for (trial = 0; trial < 30; ++trial) {
        sg_model m[3];
        uint32_t n_var = 0, mi, di, i;
        double best = INFINITY;
        sg_chain *c = bb_random_chain(m, &n_var, &best);
        sg_real x0[3], start_cost = 0.0;
        CHECK_EQ_INT(sg_chain_default_x(c, x0, n_var), SG_OK);
        CHECK_EQ_INT(sg_chain_cost(c, x0, n_var, &start_cost, NULL, 0), SG_OK);
        for (mi = 0; mi < 4u; ++mi) {
            sg_refine_options o;
            sg_refine_result free_run, r;
            sg_real xf[3], x[3], prev = INFINITY;
            uint64_t ticks = 0;
            sg_refine_defaults(&o);
            o.mode = (sg_refine_mode)modes[mi];
            o.flags = mi == 2u ? SG_REFINE_FLAG_BLACK_BOX : 0u; /* the local search */
            o.budget = 300;
            (void)run(c, &o, xf, n_var, &free_run);
            o.clock = tick_clock;
            o.clock_user = &ticks;
            for (di = 0; di < 9u; ++di) {
                sg_status st;
                o.deadline = deadlines[di];
                st = run(c, &o, x, n_var, &r);
                BAD(!in_bounds(c, x) || !(r.total <= start_cost) ||
                    (st != SG_OK && st != SG_E_NOT_CONVERGED));
                if (deadlines[di] <= 1u) { /* the start point itself */
                    for (i = 0; i < n_var; ++i)
                        BAD(x[i] != x0[i]);
                    BAD(r.evaluations != 0u || !r.deadline_hit || r.total != start_cost);
                    BAD(o.mode == SG_REFINE_EXACT && st != SG_E_NOT_CONVERGED);
                } else if (di < 8u) {
                    BAD(r.evaluations > deadlines[di] + 1u);
                }
                if (r.deadline_hit) {
                    ++n_cut;
                    BAD(r.certified && !(r.lower_bound <= r.total));
                    n_cert_cut += r.certified;
                }
                BAD(!(r.lower_bound <= best + 1e-12) || !(r.total >= best - 1e-12));
                if (o.mode == SG_REFINE_EXACT) {
                    BAD(r.total > prev);
                    BAD((st == SG_OK) != (r.certified == 1));
                    prev = r.total;
                }
                if (di == 8u) { /* never reached: the call without a clock */
                    BAD(r.deadline_hit || r.evaluations != free_run.evaluations ||
                           r.nodes != free_run.nodes || r.total != free_run.total ||
                           r.certified != free_run.certified);
                    for (i = 0; i < n_var; ++i)
                        BAD(x[i] != xf[i]);
                }
            }
        }
    }
    CHECK_EQ_INT(bad, 0);
    CHECK(n_cut > 300);
    (void)n_cert_cut;
}
#undef BAD

/* The deadline over several objectives (greedy, one per action): once it has passed, the
 * remaining objectives keep their start values; deadline 0 returns the start point. */
static void test_deadline_greedy(void)
{
    sg_model m;
    sg_chain *c = direct_chain(&m);
    sg_refine_options o;
    sg_refine_result r, full;
    sg_real x[3], xd[3], xf[3];
    uint64_t ticks = 0;
    size_t i;
    CHECK_EQ_INT(sg_chain_default_x(c, xd, 3), SG_OK);
    for (i = 0; i < 3u; ++i) /* into the free ranges ([1, 9] for id 3) */
        xd[i] = xd[i] < (i == 2u ? 1.0 : 0.0) ? (i == 2u ? 1.0 : 0.0) : xd[i];
    sg_refine_defaults(&o);
    o.strategy = SG_STRATEGY_GREEDY;
    CHECK_EQ_INT(run(c, &o, xf, 3, &full), SG_OK);
    CHECK(full.objectives == 2u && full.deadline_hit == 0);
    o.clock = tick_clock;
    o.clock_user = &ticks;
    o.deadline = 0;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_OK);
    CHECK(r.objectives == 0u && r.evaluations == 0u && r.deadline_hit == 1 && r.certified == 0);
    for (i = 0; i < 3u; ++i)
        CHECK(x[i] == xd[i]);
    o.deadline = 1000000u;
    CHECK_EQ_INT(run(c, &o, x, 3, &r), SG_OK);
    CHECK(r.deadline_hit == 0 && r.total == full.total && r.evaluations == full.evaluations);
}

/* --- crossings through affine references (issue 12) -------------------------------------- */

/* One direct1 action over the reference (id 1, scale, offset), id 1 free in [lo, hi]; with
 * `opaque`, a second action of the opaque type (below) over bound id 2 makes the objective
 * unstructured (the local search and its exact line search then run; its cost is 0). The
 * tree: feature <= t ? 10 : feature, so the optimum is the least feature value above t, at
 * the double of the "> t" side nearest the crossing. */
static const sg_action_type k_opaque;
static sg_chain *crossing_chain(sg_model *m, sg_model *m0, sg_real lo, sg_real hi, int angular,
                                sg_real scale, sg_real offset, sg_real t, int opaque)
{
    static const int f[3] = {0, -1, -1}, f0[1] = {-1};
    static const uint32_t a[3] = {1, 0, 1}, b[3] = {2, 0, 0}, z0[1] = {0};
    static const double c0[2] = {0.0, 0.0}, t0[1] = {0};
    const double coef[4] = {10.0, 0.0, 0.0, 1.0};
    double thr[3];
    sg_param_ref ref;
    const int32_t i2[1] = {2};
    sg_chain *c = NULL;
    thr[0] = t;
    thr[1] = thr[2] = 0.0;
    ref.id = 1;
    ref.scale = scale;
    ref.offset = offset;
    CHECK_EQ_INT(sg_model_view(g_tbb[0], make_table(g_tbb[0], 1, 3, f, a, b, thr, 2, coef, NULL),
                               m), SG_OK);
    CHECK_EQ_INT(sg_model_view(g_tbb[1], make_table(g_tbb[1], 1, 1, f0, z0, z0, t0, 1, c0, NULL),
                               m0), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 4, 4, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, lo, hi, angular), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action_refs(c, sg_direct_type(1), m, &ref, 1), SG_OK);
    if (opaque) {
        CHECK_EQ_INT(sg_chain_bind(c, 2, 0.0), SG_OK);
        CHECK_EQ_INT(sg_chain_add_action(c, &k_opaque, m0, i2, 1), SG_OK);
    }
    return c;
}

/* The crossing is exact for ranges across 0 (where the old walk of 64 nextafter steps from the
 * inverse fell short: 0.5 + x rounds to 0.5 over some 2^-54 around 0, thousands of doubles),
 * angular or not, decreasing maps, denormal crossings and far from 0: the result is on the
 * "> t" side and its neighbour towards the crossing is not, checked by the definition (the
 * feature at both doubles) rather than by a second search. Exact mode certifies it, and so
 * does the default mode's branch and bound; with an unstructured action beside it, the local
 * search's exact line search reaches the same cost (on a plateau of equal features it may
 * stop at another double of it). */
static void test_affine_crossings(void)
{
    static const struct {
        double lo, hi;
        int angular;
        double scale, offset, t;
    } k[] = {
        {-0.5, 0.5, 0, 1.0, 0.5, 0.5},                  /* crossing inside (-2^-54, 2^-54) */
        {-0.5, 0.5, 0, 1.0, 0.5, 0.5000000000000001},   /* one ulp of 0.5 up */
        {-0.5, 0.5, 0, 1.0, 0.5, 0.50003},              /* x = 3e-5: 2000 doubles per ulp */
        {-0.5, 0.5, 0, 1.0, 0.5, 0.49999999999999994},  /* one ulp below 0.5 */
        {-0.5, 0.5, 0, -1.0, 0.5, 0.5},                 /* decreasing */
        {-0.5, 0.5, 0, -1.0, 0.5, 0.7},
        {-3.14159265358979323846, 3.14159265358979323846, 1, 1.0 / (2.0 * 3.14159265358979323846),
         0.5, 0.5},                                     /* an angle, theta / 2pi + 0.5 */
        {-3.14159265358979323846, 3.14159265358979323846, 1, 1.0 / (2.0 * 3.14159265358979323846),
         0.5, 0.5004},
        {-1.0, 1.0, 0, 1.0, 0.0, 1e-310},               /* a denormal crossing */
        {-1.0, 1.0, 0, 1e-300, 0.0, 1e-301},            /* a tiny scale */
        {1e6, 1e6 + 1.0, 0, 1.0, -1e6, 0.25},           /* far from 0 */
        {-1e300, 1e300, 0, 1.0, 0.0, -7.0},             /* a huge range */
    };
    size_t i;
    int mode;
    sg_real best = 0.0;
    for (i = 0; i < sizeof k / sizeof k[0]; ++i)
        for (mode = 0; mode < 3; ++mode) {
            sg_model m, m0;
            sg_refine_options o;
            sg_refine_result r;
            sg_real x[1], xs, fx, fn;
            sg_chain *c = crossing_chain(&m, &m0, k[i].lo, k[i].hi, k[i].angular, k[i].scale,
                                         k[i].offset, k[i].t, mode == 2);
            sg_refine_defaults(&o);
            o.mode = mode == 0 ? SG_REFINE_EXACT : SG_REFINE_DEFAULT;
            o.x0 = NULL;
            CHECK_EQ_INT(run(c, &o, x, 1, &r), SG_OK);
            xs = x[0];
            fx = k[i].scale * xs + k[i].offset;
            /* the neighbour towards the "<= t" side */
            fn = k[i].scale * nextafter(xs, k[i].scale > 0.0 ? -INFINITY : INFINITY) +
                 k[i].offset;
            CHECK(xs >= k[i].lo && xs <= k[i].hi && fx > k[i].t && r.total == fx);
            if (mode == 0)
                best = fx;
            if (mode < 2) {
                if (!(fn <= k[i].t))
                    fprintf(stderr, "case %zu mode %d: x = %.17g\n", i, mode, xs);
                CHECK(fn <= k[i].t);
                CHECK(r.certified == 1 && r.lower_bound <= r.total);
            } else {
                CHECK(r.total == best);
            }
        }
}

/* The default mode's branch and bound stopped short of its budget (max_depth 1: one split,
 * then a box it cannot split stays open) hands over to the local search with the rest of the
 * budget, from its best point, instead of returning the start point: x in [0, 6],
 * x <= 2 ? 10 : (x <= 4 ? (x <= 3 ? 1 + 0.1 x : 9) : 8), from x0 = 6 (cost 8). The optimum
 * is the first double past 2, and it meets the branch and bound's lower bound (leaf 1 over the
 * open box [next(2), 6]), which certifies it. Exact mode keeps its documented answer: the
 * start point, not converged. */
static void test_bnb_falls_back_to_local_search(void)
{
    static const int f[7] = {0, -1, 0, 0, -1, -1, -1};
    static const uint32_t a[7] = {1, 0, 3, 4, 1, 2, 3}, b[7] = {2, 0, 6, 5, 0, 0, 0};
    static const double t[7] = {2.0, 0, 4.0, 3.0, 0, 0, 0};
    static const double coef[8] = {10, 0, 1, 0.1, 9, 0, 8, 0};
    sg_model m;
    sg_chain *c;
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[1], start[1] = {6.0};
    CHECK_EQ_INT(sg_model_view(g_tbb[0], make_table(g_tbb[0], 1, 7, f, a, b, t, 4, coef, NULL),
                               &m), SG_OK);
    c = bb_chain(&m, 1, 0.0, 6.0);
    sg_refine_defaults(&o);
    o.x0 = start;
    o.max_depth = 1;
    CHECK_EQ_INT(run(c, &o, x, 1, &r), SG_OK);
    CHECK(x[0] == nextafter(2.0, INFINITY));
    CHECK(r.total == 1.0 + 0.1 * nextafter(2.0, INFINITY));
    CHECK(r.certified == 1 && r.lower_bound == 1.0 + 0.1 * nextafter(2.0, INFINITY));
    CHECK(r.evaluations > 4u && r.evaluations <= o.budget);
    o.mode = SG_REFINE_EXACT;
    CHECK_EQ_INT(run(c, &o, x, 1, &r), SG_E_NOT_CONVERGED);
    CHECK(x[0] == 6.0 && r.total == 8.0 && r.certified == 0);
}

/* --- exact line searches in mixed objectives ------------------------------------------------ */

/* A type without structure (its feature map is not sg_direct_features and it has no hook): an
 * objective containing it gets the iterated local search. */
static const sg_param_info k_opaque_params[1] = {
    {"p", "", SG_ROLE_SETTING, SG_VAR_NONE, 0, SG_DEFAULT_VALUE, 0.0, -SG_UNLIMITED, SG_UNLIMITED}};
static const char *const k_opaque_features[1] = {"p"};
static sg_status opaque_features(const sg_action_type *t, const sg_real *p, sg_real *f)
{
    (void)t;
    f[0] = p[0];
    return SG_OK;
}
static const sg_action_type k_opaque = {"opaque", 1, k_opaque_params, 1, k_opaque_features,
                                        opaque_features, NULL, NULL};

/* The opaque action (its id bound) makes the objective unstructured; the direct actions' free
 * variables get exact line searches, whose candidates are the range ends and both sides of the
 * thresholds met on the way (docs/refine.md, "Mixed objectives"), so they reach their 1-D optima
 * exactly:
 *   action 1, direct2 over (x = id 31 in [0, 10], y = id 30 bound at 3):
 *       y <= 3 ? (x <= 4 ? 5 - x : x) : 10 - x. y = 3 lies on the threshold, so the left subtree
 *       counts: the optimum is x = 4 (cost 1), the last point on the <= side;
 *   action 2, direct1 over z = id 32 in [0, 10]: z <= 4 ? 10 : z - 3: the optimum is the first
 *       double past 4 (cost 1.0000000000000009). */
static void test_mixed_line_search(void)
{
    static const int f1[5] = {1, 0, -1, -1, -1};
    static const uint32_t a1[5] = {1, 2, 0, 1, 2}, b1[5] = {4, 3, 0, 0, 0};
    static const double t1[5] = {3.0, 4.0, 0, 0, 0};
    static const double c1[9] = {5, -1, 0, 0, 1, 0, 10, -1, 0};
    static const int f2[3] = {0, -1, -1};
    static const uint32_t a2[3] = {1, 0, 1}, b2[3] = {2, 0, 0};
    static const double t2[3] = {4.0, 0, 0}, c2[4] = {10, 0, -3, 1};
    static const int f0[1] = {-1};
    static const uint32_t z0[1] = {0};
    static const double t0[1] = {0}, c0[2] = {1.0, 0.0};
    sg_model m0, m1, m2;
    sg_chain *c = NULL;
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[2], per[3];
    const int32_t i0[1] = {1}, i1[2] = {31, 30}, i2[1] = {32};
    uint32_t seed;
    CHECK_EQ_INT(sg_model_view(g_tbb[0], make_table(g_tbb[0], 1, 1, f0, z0, z0, t0, 1, c0, NULL),
                               &m0), SG_OK);
    CHECK_EQ_INT(sg_model_view(g_tbb[1], make_table(g_tbb[1], 2, 5, f1, a1, b1, t1, 3, c1, NULL),
                               &m1), SG_OK);
    CHECK_EQ_INT(sg_model_view(g_tbb[2], make_table(g_tbb[2], 1, 3, f2, a2, b2, t2, 2, c2, NULL),
                               &m2), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 4, 8, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 1, 0.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 30, 3.0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 31, 0.0, 10.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 32, 0.0, 10.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, &k_opaque, &m0, i0, 1), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(2), &m1, i1, 2), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), &m2, i2, 1), SG_OK);
    for (seed = 1; seed <= 4; ++seed) {
        sg_refine_defaults(&o);
        o.seed = seed;
        o.budget = 300;
        memset(&r, 0, sizeof r);
        r.x = x;
        r.n_x = 2;
        r.per_action = per;
        r.n_per_action = 3;
        CHECK_EQ_INT(sg_refine(c, &o, g_ws, sizeof g_ws, &r), SG_OK);
        CHECK(r.certified == 0); /* the local search, not the branch and bound */
        CHECK(x[0] == 4.0 && per[1] == 1.0);
        CHECK(x[1] == nextafter(4.0, INFINITY) && per[2] == nextafter(4.0, INFINITY) - 3.0);
        CHECK(per[0] == 1.0);
    }
}

/* --- the iterated local search's schedule and the GA's bounds -------------------------------- */

/* A flat cost over one free variable in [0, 1] (a direct1 action, constant model), warm start
 * 0.5. With the black-box flag the variable gets the sampled line search; nothing ever improves,
 * so every evaluation follows from the schedule of docs/refine.md and refine_local.c:
 *   start                                                                   1
 *   first descent: range ends and 3 samples (5), then the pattern step of 0.1 of the range
 *     both ways (2), halved on each failure and tried while above 1e-3 of the range:
 *     0.05, 0.025, 0.0125, 0.00625, 0.003125, 0.0015625 (6 x 2)             19
 *   stall = 1: one round without improvement: a full restart (one variable) evaluated (1),
 *     then the same descent from there (19)                                 20
 *   the final polish: the best point (1), then pattern steps from 2e-3 of the range, halved
 *     while above 1e-7 of it: 2e-3 / 2^j for j = 0 .. 14 (15 x 2)           31
 * in all 71. With a variable that only structured actions read (the objective made mixed by an
 * opaque action over a bound id) the exact line search tries the range ends (2) and no
 * thresholds (there are none); each round is a full restart (1) and that search (2), there is
 * nothing to polish: 1 + 2 + 3 x stall. */
static void test_ils_schedule(void)
{
    static const int f0[1] = {-1};
    static const uint32_t z0[1] = {0};
    static const double t0[1] = {0}, c0[2] = {2.0, 0.0};
    const int32_t i0[1] = {1}, i1[1] = {2};
    const sg_real x0[1] = {0.5};
    sg_model m, mo;
    sg_chain *c = NULL;
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[1];
    uint32_t seed, stall;
    CHECK_EQ_INT(sg_model_view(g_tbb[0], make_table(g_tbb[0], 1, 1, f0, z0, z0, t0, 1, c0, NULL),
                               &m), SG_OK);
    CHECK_EQ_INT(sg_model_view(g_tbb[1], make_table(g_tbb[1], 1, 1, f0, z0, z0, t0, 1, c0, NULL),
                               &mo), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 4, 4, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), &m, i1, 1), SG_OK);
    for (seed = 1; seed <= 3; ++seed) {
        sg_refine_defaults(&o);
        o.flags = SG_REFINE_FLAG_BLACK_BOX;
        o.seed = seed;
        o.stall = 1;
        o.x0 = x0;
        CHECK_EQ_INT(run(c, &o, x, 1, &r), SG_OK);
        CHECK_EQ_INT(r.evaluations, 71);
        CHECK(x[0] == 0.5 && r.total == 2.0); /* nothing was better than the start */
    }
    /* mixed: the opaque action first, over the bound id 1 */
    sg_chain_clear(c);
    CHECK_EQ_INT(sg_chain_bind(c, 1, 0.0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, &k_opaque, &mo, i0, 1), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), &m, i1, 1), SG_OK);
    for (seed = 1; seed <= 3; ++seed)
        for (stall = 1; stall <= 20; stall += 19) {
            sg_refine_defaults(&o);
            o.seed = seed;
            o.stall = stall;
            o.x0 = x0;
            CHECK_EQ_INT(run(c, &o, x, 1, &r), SG_OK);
            CHECK_EQ_INT(r.evaluations, 1 + 2 + 3 * stall);
            CHECK(x[0] == 0.5 && r.total == 4.0);
        }
}

/* Coordinate descent searches a variable again when an action it feeds changed. Mixed objective
 * (the opaque action over a bound id), a direct2 action over x, y in [0, 10] from (0, 0):
 *   y <= 5 ? 10 : (x <= 5 ? 5 : 0)
 * x searched first (y = 0: flat in x) does not move; y moves to 10 (cost 5); that change makes x
 * searched again, and it moves to 10 (cost 0). The exact line searches: x: hi (1); y: hi, 5 and
 * the double after 5 (3); x: hi, 5, after 5 (3); y: lo, 5, after 5 (3): with the start 11
 * evaluations (y first: 10). So a budget of 11 reaches the optimum 0 in either order. */
static void test_ils_searches_again(void)
{
    static const int f[5] = {1, -1, 0, -1, -1};
    static const uint32_t a[5] = {1, 0, 3, 1, 2}, b[5] = {2, 0, 4, 0, 0};
    static const double t[5] = {5.0, 0, 5.0, 0, 0}, coef[9] = {10, 0, 0, 5, 0, 0, 0, 0, 0};
    static const int f0[1] = {-1};
    static const uint32_t z0[1] = {0};
    static const double t0[1] = {0}, c0[2] = {1.0, 0.0};
    const int32_t i0[1] = {1}, i1[2] = {2, 3};
    sg_model m, mo;
    sg_chain *c = NULL;
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[2];
    uint32_t seed;
    CHECK_EQ_INT(sg_model_view(g_tbb[0], make_table(g_tbb[0], 2, 5, f, a, b, t, 3, coef, NULL),
                               &m), SG_OK);
    CHECK_EQ_INT(sg_model_view(g_tbb[1], make_table(g_tbb[1], 1, 1, f0, z0, z0, t0, 1, c0, NULL),
                               &mo), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 4, 4, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 1, 0.0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 10.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 3, 0.0, 10.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, &k_opaque, &mo, i0, 1), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(2), &m, i1, 2), SG_OK);
    for (seed = 1; seed <= 8; ++seed) {
        sg_refine_defaults(&o);
        o.seed = seed;
        o.budget = 11;
        CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
        CHECK(x[0] > 5.0 && x[1] > 5.0 && r.total == 1.0);
        CHECK(r.evaluations <= 11u);
    }
}

/* The coordinates are visited in a random order per sweep: with a budget of two evaluations
 * (the start, then the lower end of the first variable searched) on 1 + x0 + x1 from (0.5, 0.5),
 * black box, exactly one variable moves to 0; over seeds, sometimes x0, sometimes x1. */
static void test_ils_random_order(void)
{
    static const int f[1] = {-1};
    static const uint32_t z[1] = {0};
    static const double t[1] = {0}, coef[3] = {1.0, 1.0, 1.0};
    const int32_t ids[2] = {1, 2};
    const sg_real x0[2] = {0.5, 0.5};
    sg_model m;
    sg_chain *c = NULL;
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[2];
    uint32_t seed, first0 = 0, first1 = 0;
    CHECK_EQ_INT(sg_model_view(g_tbb[0], make_table(g_tbb[0], 2, 1, f, z, z, t, 1, coef, NULL),
                               &m), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 4, 4, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(2), &m, ids, 2), SG_OK);
    for (seed = 1; seed <= 32; ++seed) {
        sg_refine_defaults(&o);
        o.flags = SG_REFINE_FLAG_BLACK_BOX;
        o.seed = seed;
        o.budget = 2;
        o.x0 = x0;
        CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
        CHECK((x[0] == 0.0 && x[1] == 0.5) || (x[0] == 0.5 && x[1] == 0.0));
        CHECK(r.total == 1.5);
        first0 += x[0] == 0.0;
        first1 += x[1] == 0.0;
    }
    CHECK(first0 > 0u && first1 > 0u);
}

/* GA genes outside a range are clamped onto it, or wrapped on a full circle (docs/refine.md):
 * on [0.5, 1.5] with the cost 1 + x, children beyond 0.5 land on it, so the GA ends exactly at
 * 0.5, for a plain and for an angular range narrower than a turn. On the full circle [-pi, pi]
 * with the cost lowest at the seam (x <= 0 ? 1 + x : 1 - x) children past an end re-enter at
 * the other: none is put on an end, so the result is near the seam but never exactly +-pi. */
static void test_ga_genes_in_range(void)
{
    static const int f[3] = {0, -1, -1};
    static const uint32_t a[3] = {1, 0, 1}, b[3] = {2, 0, 0};
    static const double t[3] = {0.0, 0, 0}, coef[4] = {1.0, 1.0, 1.0, -1.0};
    sg_model m;
    sg_chain *c;
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[1];
    const sg_real mid[1] = {1.0};
    uint32_t seed;
    int angular;
    for (angular = 0; angular < 2; ++angular)
        for (seed = 1; seed <= 4; ++seed) {
            c = one_var_chain(&m, 0.5, 1.5, angular, 1.0);
            sg_refine_defaults(&o);
            o.mode = SG_REFINE_GA;
            o.seed = seed;
            o.budget = 400;
            o.x0 = mid; /* not the default 0, which is moved onto 0.5 itself */
            CHECK_EQ_INT(run(c, &o, x, 1, &r), SG_OK);
            CHECK(x[0] == 0.5 && r.total == 1.5);
        }
    bb_table(&m, 0, 3, f, a, b, t, 2, coef);
    c = bb_chain(&m, 1, -SG_PI, SG_PI);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, -SG_PI, SG_PI, 1), SG_OK);
    for (seed = 1; seed <= 8; ++seed) {
        sg_refine_defaults(&o);
        o.mode = SG_REFINE_GA;
        o.seed = seed;
        o.budget = 400;
        CHECK_EQ_INT(run(c, &o, x, 1, &r), SG_OK);
        CHECK(x[0] > -SG_PI && x[0] < SG_PI);
        CHECK(r.total < 1.0 - SG_PI + 0.1); /* near the seam */
    }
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

/* Only one variable still differs after the one-at-a-time pass, yet the start point as a whole
 * was not tried: it must be. Cells x0 <= 0.5 ? (x1 <= 0.5 ? 10 : 11) : (x1 <= 0.5 ? 10 : 9.625),
 * threshold 0.5: x0 back alone costs 11 (1.375 more: stays), then x1 back costs 10 (0.375:
 * goes back), then the start (0, 0) costs 10 (0.375): taken. */
static void test_rule_whole_start_after_one(void)
{
    static const int f[7] = {0, 1, -1, -1, 1, -1, -1};
    static const uint32_t a[7] = {1, 2, 0, 1, 5, 2, 3}, b[7] = {4, 3, 0, 0, 6, 0, 0};
    static const double t[7] = {0.5, 0.5, 0, 0, 0.5, 0, 0};
    static const double coef[12] = {10, 0, 0, 11, 0, 0, 10, 0, 0, 9.625, 0, 0};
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
    }
}

/* The rule over a window of two actions that read one variable each: 10 - 0.25 x1 and
 * 10 - x2, resolution 1 each, accept_fraction 0.25: threshold 0.5. x1 goes back (0.25), x2
 * stays at 1 (1.0): total 19. The workspace's previous contents must not matter (the same
 * inputs give the same result): the same, bit for bit, whatever the bytes it held. */
static void test_rule_two_actions_any_workspace(void)
{
    static const int f[1] = {-1};
    static const uint32_t l[1] = {0}, rr[1] = {0};
    static const double t[1] = {0}, ca[2] = {10.0, -0.25}, cb[2] = {10.0, -1.0};
    static const unsigned char fills[4] = {0x00, 0x7f, 0xff, 0xc3};
    sg_model m1, m2;
    sg_chain *c = NULL;
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[2];
    const int32_t a1[1] = {1}, a2[1] = {2};
    size_t k, fi;
    CHECK_EQ_INT(sg_model_view(g_ta, tb_to_v2(g_ta, make_table(g_ta, 1, 1, f, l, rr, t, 1, ca, NULL), 1.0), &m1), SG_OK);
    CHECK_EQ_INT(sg_model_view(g_tb, tb_to_v2(g_tb, make_table(g_tb, 1, 1, f, l, rr, t, 1, cb, NULL), 1.0), &m2), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, 2, 4, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), &m1, a1, 1), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), &m2, a2, 1), SG_OK);
    for (k = 0; k < 4; ++k)
        for (fi = 0; fi < 4; ++fi) {
            const rule_config *q = &k_rule_configs[k];
            rule_options(&o, q, 0.25);
            memset(g_ws, fills[fi], sizeof g_ws);
            CHECK_EQ_INT(run(c, &o, x, 2, &r), SG_OK);
            CHECK(x[0] == 0.0);
            CHECK(q->exact ? (x[1] == 1.0 && r.total == 19.0 && r.reverted == 1u) : x[1] > 0.5);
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
    test_warm_start_angles();
    test_horizon_reaching_the_end();
    test_ils_tries_range_ends_first();
    test_scaled_constants_structured();
    test_bnb_traces();
    test_bnb_random_against_brute_force();
    test_affine_crossings();
    test_bnb_falls_back_to_local_search();
    test_deadline_anytime();
    test_deadline_greedy();
    test_mixed_line_search();
    test_ils_schedule();
    test_ils_searches_again();
    test_ils_random_order();
    test_ga_genes_in_range();
    test_structure_hooks();
    test_rule_below_and_above();
    test_rule_ties_and_sums();
    test_rule_whole_start();
    test_rule_whole_start_after_one();
    test_rule_two_actions_any_workspace();
    test_rule_per_window();
    test_rule_off_at_zero();
    test_rule_budget();
    return check_summary("test_refine");
}
