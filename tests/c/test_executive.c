/* The receding-horizon executive (subgoal/executive.h) on small chains of built-in types with
 * models from table_builder.h: binding of measured state by role (values checked against the
 * hand-computed binding), re-refinement against an independent sg_refine sequence, the default
 * strategy's HOLD, every failure, phases, determinism, sizes and alignment. */
#include <math.h>
#include <string.h>
#include <time.h>

#include "check.h"
#include "subgoal/subgoal.h"
#include "table_builder.h"


/* A table with nf features: nodes (feature or -1, left or leaf row, right, threshold), nl
 * leaves of 1 + nf coefficients, no clamp. Returns its size. */
static size_t make_table(unsigned char *t, uint32_t nf, uint32_t nn, const int *feat,
                         const uint32_t *a, const uint32_t *b, const double *thr, uint32_t nl,
                         const double *coef)
{
    size_t nc = (size_t)nl * (nf + 1u);
    size_t size = 64u + 24u * nn + 8u * nc, i;
    unsigned char *p;
    memset(t, 0, size);
    memcpy(t, "SGMT", 4);
    tb_u16(t + 4, 1);
    tb_u16(t + 6, 0u);
    tb_u32(t + 8, (uint32_t)size);
    tb_u32(t + 16, nf);
    tb_u32(t + 20, nn);
    tb_u32(t + 24, nl);
    tb_u32(t + 28, (uint32_t)nc);
    p = t + 64;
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

static unsigned char g_t_pose[1024], g_t_arm[1024], g_t_d1[256], g_t_inf[256];
static sg_model g_m_pose, g_m_arm, g_m_d1, g_m_inf;

/* goto_pose (5 features): dist <= 2 ? 1 + 0.5 dist + 0.2 a + 0.1 b + 0.3 v + 0.4 vg
 *                                    : 0.5 + 0.8 dist + 0.3 a - 0.05 b + 0.1 v + 0.6 vg */
static double pose_model(const double *f)
{
    return f[0] <= 2.0 ? 1.0 + 0.5 * f[0] + 0.2 * f[1] + 0.1 * f[2] + 0.3 * f[3] + 0.4 * f[4]
                       : 0.5 + 0.8 * f[0] + 0.3 * f[1] - 0.05 * f[2] + 0.1 * f[3] + 0.6 * f[4];
}

static void make_models(void)
{
    static const int f1[3] = {0, -1, -1};
    static const uint32_t l1[3] = {1, 0, 1}, r1[3] = {2, 0, 0};
    static const double t1[3] = {2.0, 0, 0};
    static const double c1[12] = {1.0, 0.5, 0.2, 0.1, 0.3, 0.4, 0.5, 0.8, 0.3, -0.05, 0.1, 0.6};
    static const int f2[1] = {-1};
    static const uint32_t z[1] = {0};
    static const double t2[1] = {0};
    static const double c2[8] = {1.0, 0.4, 0.2, 0.1, 0.2, 0.3, 0.5, 0.5};
    static const double c3[2] = {0.5, 1.0};         /* direct1: 0.5 + p0 */
    static const double c4[2] = {1e308, 1e308};     /* direct1: 1e308 + 1e308 p0: inf for p0 >= 1 */
    CHECK_EQ_INT(sg_model_view(g_t_pose, make_table(g_t_pose, 5, 3, f1, l1, r1, t1, 2, c1),
                               &g_m_pose), SG_OK);
    CHECK_EQ_INT(sg_model_view(g_t_arm, make_table(g_t_arm, 7, 1, f2, z, z, t2, 1, c2), &g_m_arm),
                 SG_OK);
    CHECK_EQ_INT(sg_model_view(g_t_d1, make_table(g_t_d1, 1, 1, f2, z, z, t2, 1, c3), &g_m_d1),
                 SG_OK);
    CHECK_EQ_INT(sg_model_view(g_t_inf, make_table(g_t_inf, 1, 1, f2, z, z, t2, 1, c4), &g_m_inf),
                 SG_OK);
}

static double g_chain_mem[8192], g_chain_mem2[8192];
static double g_exec_mem[1 << 16];
#define EXEC_ACTIONS 8u
#define EXEC_IDS 64u

static sg_executive *new_exec(const sg_refine_options *o)
{
    sg_executive *ex = NULL;
    size_t need = sg_exec_size(EXEC_ACTIONS, EXEC_IDS, o);
    CHECK(need > 0u && need <= sizeof g_exec_mem);
    CHECK_EQ_INT(sg_exec_init(g_exec_mem, sizeof g_exec_mem, EXEC_ACTIONS, EXEC_IDS, o, &ex),
                 SG_OK);
    return ex;
}

static sg_state pose_state(double x, double y, double phi, double v)
{
    sg_state s;
    memset(&s, 0, sizeof s);
    s.valid = SG_STATE_BIT(SG_VAR_X) | SG_STATE_BIT(SG_VAR_Y) | SG_STATE_BIT(SG_VAR_PHI) |
              SG_STATE_BIT(SG_VAR_V);
    s.value[SG_VAR_X] = x;
    s.value[SG_VAR_Y] = y;
    s.value[SG_VAR_PHI] = phi;
    s.value[SG_VAR_V] = v;
    return s;
}

static sg_status report(sg_executive *ex, uint32_t step, int ok, double dur, const sg_state *s)
{
    sg_step_report r;
    r.step = step;
    r.succeeded = ok;
    r.duration = dur;
    r.state = s;
    return sg_exec_report(ex, &r);
}

static double id_value(const sg_executive *ex, int32_t id, int *is_free)
{
    double v = NAN;
    int f = -1;
    CHECK_EQ_INT(sg_chain_id_info(sg_exec_chain(ex), id, &f, &v), SG_OK);
    if (is_free)
        *is_free = f;
    return v;
}

static void add_pose(sg_chain *c, const sg_action_type *t, const sg_model *m, const int32_t *ids)
{
    CHECK_EQ_INT(sg_chain_add_action(c, t, m, ids, t->n_params), SG_OK);
}

static void add_pose_refs(sg_chain *c, const sg_model *m, const sg_param_ref *refs)
{
    CHECK_EQ_INT(sg_chain_add_action_refs(c, &sg_type_goto_pose, m, refs, 8), SG_OK);
}

static void plain_refs(sg_param_ref *refs, const int32_t *ids, int n)
{
    int j;
    for (j = 0; j < n; ++j) {
        refs[j].id = ids[j];
        refs[j].scale = 1.0;
        refs[j].offset = 0.0;
    }
}

/* The features and prediction of a step's parameters, computed here. */
static double predicted_here(const sg_exec_step *s)
{
    double f[5];
    if (sg_action_features(&sg_type_goto_pose, s->params, 8, f, 5) != SG_OK)
        return NAN;
    return pose_model(f);
}

/* --- binding by role ------------------------------------------------------------------------ */

/* Three goto_pose steps. Step 1 starts at x = id 11 (step 0's goal x), y = id 40 and v = id 41
 * (ids of its own), phi = id 13 (step 0's goal heading). */
static sg_chain *chain_a(void)
{
    sg_chain *c = NULL;
    const int32_t a0[8] = {1, 2, 3, 4, 11, 12, 13, 14};
    const int32_t a1[8] = {11, 40, 13, 41, 21, 22, 23, 24};
    const int32_t a2[8] = {21, 22, 23, 24, 31, 32, 33, 34};
    int32_t i;
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, EXEC_ACTIONS, EXEC_IDS, &c), SG_OK);
    for (i = 1; i <= 4; ++i)
        sg_chain_bind(c, i, 0.0);
    sg_chain_bind(c, 11, 3.0);
    CHECK_EQ_INT(sg_chain_set_free(c, 12, 0.0, 2.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 13, -SG_PI, SG_PI, 1), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 14, 0.0, 0.3, 0), SG_OK);
    sg_chain_bind(c, 40, 9.0);
    CHECK_EQ_INT(sg_chain_set_free(c, 41, 0.0, 1.0, 0), SG_OK);
    sg_chain_bind(c, 21, 5.0);
    sg_chain_bind(c, 22, 1.0);
    sg_chain_bind(c, 23, 0.0);
    sg_chain_bind(c, 24, 0.0);
    sg_chain_bind(c, 31, 8.0);
    sg_chain_bind(c, 32, 0.0);
    sg_chain_bind(c, 33, 0.0);
    sg_chain_bind(c, 34, 0.0);
    add_pose(c, &sg_type_goto_pose, &g_m_pose, a0);
    add_pose(c, &sg_type_goto_pose, &g_m_pose, a1);
    add_pose(c, &sg_type_goto_pose, &g_m_pose, a2);
    return c;
}

static void test_binding_by_role(void)
{
    sg_refine_options o;
    sg_executive *ex;
    sg_chain *c = chain_a();
    sg_exec_step s0, s1, s2, rec;
    sg_exec_summary sum;
    sg_state m;
    uint32_t k = 9;
    int is_free = -1, j;
    const double want1[8] = {3.1, 0.5, 0.2, 0.25, 5.0, 1.0, 0.0, 0.0};

    sg_refine_defaults(&o);
    o.budget = 200;
    ex = new_exec(&o);
    CHECK(sg_exec_chain(ex) == NULL);
    CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_IDLE);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    CHECK(sg_exec_chain(ex) == c);
    CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_READY);
    CHECK_EQ_INT(sg_exec_current(ex, &s0, &k), SG_OK);
    CHECK_EQ_INT(k, 0);
    CHECK(s0.type == &sg_type_goto_pose && s0.status == SG_STEP_SENT && s0.n_params == 8);
    CHECK(s0.params[0] == 0.0 && s0.params[4] == 3.0);
    CHECK(s0.params[5] >= 0.0 && s0.params[5] <= 2.0);
    CHECK(s0.params[6] >= -SG_PI && s0.params[6] <= SG_PI);
    CHECK(s0.params[7] >= 0.0 && s0.params[7] <= 0.3);
    CHECK_NEAR(s0.predicted, predicted_here(&s0), 1e-12);
    CHECK(s0.predicted_rest >= s0.predicted);
    CHECK(s0.evaluations > 0u && s0.evaluations <= 200u + 1u);
    CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
    CHECK(sum.end == SG_EXEC_NOT_ENDED && sum.failed_step == -1 && sum.n_steps == 3);
    CHECK(sum.steps_done == 0 && sum.predicted_total == s0.predicted_rest);

    /* step 0 ends at (3.1, 0.5) heading 0.2 at 0.25 m/s */
    m = pose_state(3.1, 0.5, 0.2, 0.25);
    CHECK_EQ_INT(report(ex, 0, 1, 1.5, &m), SG_OK);
    CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_READY);
    /* GOAL parameters of step 0: ids 11 (bound: as measured), 12, 13, 14 (free: in range) */
    CHECK(id_value(ex, 11, &is_free) == 3.1 && is_free == 0);
    CHECK(id_value(ex, 12, &is_free) == 0.5 && is_free == 0);
    CHECK(id_value(ex, 13, &is_free) == 0.2 && is_free == 0);
    CHECK(id_value(ex, 14, &is_free) == 0.25 && is_free == 0);
    /* START parameters of step 1 that step 0's goal did not bind: ids 40 and 41 */
    CHECK(id_value(ex, 40, &is_free) == 0.5 && is_free == 0);
    CHECK(id_value(ex, 41, &is_free) == 0.25 && is_free == 0);
    CHECK_EQ_INT(sg_chain_n_free(c), 0);
    CHECK_EQ_INT(sg_exec_current(ex, &s1, &k), SG_OK);
    CHECK_EQ_INT(k, 1);
    for (j = 0; j < 8; ++j)
        CHECK(s1.params[j] == want1[j]);
    CHECK_NEAR(s1.predicted, predicted_here(&s1), 1e-12);
    CHECK_EQ_INT(sg_exec_step_info(ex, 0, &rec), SG_OK);
    CHECK_EQ_INT(rec.status, SG_STEP_SUCCEEDED);
    CHECK(rec.executed == 1.5);
    CHECK_EQ_INT(rec.n_bound, 6);
    CHECK_EQ_INT(rec.n_clamped, 0);
    for (j = 0; j < 8; ++j)
        CHECK(rec.params[j] == s0.params[j]); /* what ran stays on record */

    /* step 1 ends backing up: a negative speed binds as 0 (the domain of vg), also into a
     * bound id, and counts as clamped; the heading 4.0 goes into a bound id as it is (not
     * wrapped: only free ranges move angles) */
    m = pose_state(5.2, 1.1, 4.0, -0.3);
    CHECK_EQ_INT(report(ex, 1, 1, 2.0, &m), SG_OK);
    CHECK(id_value(ex, 21, NULL) == 5.2 && id_value(ex, 22, NULL) == 1.1);
    CHECK(id_value(ex, 23, NULL) == 4.0 && id_value(ex, 24, NULL) == 0.0);
    CHECK_EQ_INT(sg_exec_current(ex, &s2, &k), SG_OK);
    CHECK_EQ_INT(k, 2);
    CHECK(s2.params[0] == 5.2 && s2.params[1] == 1.1 && s2.params[2] == 4.0 && s2.params[3] == 0.0);
    CHECK(s2.params[4] == 8.0);
    CHECK_EQ_INT(sg_exec_step_info(ex, 1, &rec), SG_OK);
    CHECK_EQ_INT(rec.n_bound, 4);
    CHECK_EQ_INT(rec.n_clamped, 1);
    /* the last step: no binding */
    CHECK_EQ_INT(report(ex, 2, 1, 3.25, &m), SG_OK);
    CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_DONE);
    CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
    CHECK_EQ_INT(sum.end, SG_EXEC_SUCCEEDED);
    CHECK_EQ_INT(sum.code, SG_OK);
    CHECK_EQ_INT(sum.failed_step, -1);
    CHECK_EQ_INT(sum.steps_done, 3);
    CHECK(sum.executed_total == 1.5 + 2.0 + 3.25);
    CHECK_EQ_INT(sum.n_bound, 10);
    CHECK_EQ_INT(sum.n_clamped, 1);
    CHECK_EQ_INT(sg_exec_step_info(ex, 2, &rec), SG_OK);
    CHECK(rec.status == SG_STEP_SUCCEEDED && rec.n_bound == 0 && rec.executed == 3.25);
    CHECK_EQ_INT(sg_exec_step_info(ex, 3, &rec), SG_E_ARGUMENT);
    CHECK_EQ_INT(sg_exec_current(ex, &rec, &k), SG_E_EXEC_PHASE);
    CHECK_EQ_INT(report(ex, 2, 1, 1.0, &m), SG_E_EXEC_PHASE);
}

/* Step 0's goal x = 4 - d (d = id 50, free [0.5, 0.75], the distance from a table edge at 4);
 * step 1's start x = 5 - 2 d on purpose, so that the binding that came first shows. */
static sg_chain *chain_b(double yg_lo, double yg_hi, double phig_lo, double phig_hi)
{
    sg_chain *c = NULL;
    const int32_t a0[8] = {1, 2, 3, 4, 50, 12, 13, 14};
    const int32_t a1[8] = {50, 12, 13, 14, 21, 22, 23, 24};
    sg_param_ref r0[8], r1[8];
    int32_t i;
    plain_refs(r0, a0, 8);
    plain_refs(r1, a1, 8);
    r0[4].scale = -1.0;
    r0[4].offset = 4.0;
    r1[0].scale = -2.0;
    r1[0].offset = 5.0;
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, EXEC_ACTIONS, EXEC_IDS, &c), SG_OK);
    for (i = 1; i <= 4; ++i)
        sg_chain_bind(c, i, 0.0);
    CHECK_EQ_INT(sg_chain_set_free(c, 50, 0.5, 0.75, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 12, yg_lo, yg_hi, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 13, phig_lo, phig_hi, 1), SG_OK);
    sg_chain_bind(c, 14, 0.0);
    sg_chain_bind(c, 21, 6.0);
    sg_chain_bind(c, 22, 0.0);
    sg_chain_bind(c, 23, 0.0);
    sg_chain_bind(c, 24, 0.0);
    add_pose_refs(c, &g_m_pose, r0);
    add_pose_refs(c, &g_m_pose, r1);
    return c;
}

/* Runs step 0 of chain_b with the measured state; returns the record of step 0 and step 1. */
static void run_b(sg_chain *c, const sg_state *m, sg_exec_step *rec0, sg_exec_step *s1)
{
    sg_refine_options o;
    sg_executive *ex;
    uint32_t k = 0;
    sg_refine_defaults(&o);
    o.budget = 100;
    ex = new_exec(&o);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    CHECK_EQ_INT(report(ex, 0, 1, 1.0, m), SG_OK);
    CHECK_EQ_INT(sg_exec_step_info(ex, 0, rec0), SG_OK);
    CHECK_EQ_INT(sg_exec_current(ex, s1, &k), SG_OK);
    CHECK_EQ_INT(k, 1);
}

static void test_affine_and_clamps(void)
{
    sg_exec_step rec, s1;
    sg_state m;
    int is_free;
    double v;
    /* x = 3.45 -> d = (3.45 - 4) / -1 = 0.55, inside [0.5, 0.75]; the first binding of id 50 (the
     * goal's) wins over step 1's start (which would give (3.45 - 5) / -2) */
    m = pose_state(3.45, 1.0, 0.3, 0.0);
    {
        sg_chain *c = chain_b(0.0, 2.0, -SG_PI, SG_PI);
        run_b(c, &m, &rec, &s1);
        CHECK_EQ_INT(sg_chain_id_info(c, 50, &is_free, &v), SG_OK);
        CHECK_NEAR(v, 0.55, 1e-15);
        CHECK_EQ_INT(is_free, 0);
        CHECK_NEAR(s1.params[0], 5.0 - 2.0 * 0.55, 1e-15);
        CHECK_EQ_INT(rec.n_bound, 4); /* 50, 12, 13, 14 once each */
        CHECK_EQ_INT(rec.n_clamped, 0);
        CHECK(s1.params[1] == 1.0 && s1.params[2] == 0.3 && s1.params[3] == 0.0);
    }
    /* x = 3.0 -> d = 1.0, clamped into d's range [0.5, 0.75]; y = 2.5 clamped into [0, 2] */
    {
        sg_chain *c = chain_b(0.0, 2.0, -SG_PI, SG_PI);
        m = pose_state(3.0, 2.5, 0.3, 0.0);
        run_b(c, &m, &rec, &s1);
        CHECK_EQ_INT(sg_chain_id_info(c, 50, &is_free, &v), SG_OK);
        CHECK_NEAR(v, 0.75, 0.0);
        CHECK_NEAR(s1.params[0], 5.0 - 1.5, 0.0);
        CHECK_NEAR(s1.params[1], 2.0, 0.0);
        CHECK_EQ_INT(rec.n_bound, 4);
        CHECK_EQ_INT(rec.n_clamped, 2);
        /* the range ends themselves are no clamp; just beyond is one */
        m = pose_state(3.5, 0.0, 0.3, 0.0);
        c = chain_b(0.0, 2.0, -SG_PI, SG_PI);
        run_b(c, &m, &rec, &s1);
        CHECK_EQ_INT(sg_chain_id_info(c, 50, &is_free, &v), SG_OK);
        CHECK(v == 0.5 && s1.params[1] == 0.0);
        CHECK_EQ_INT(rec.n_clamped, 0);
        m = pose_state(3.25, 2.0, 0.3, 0.0);
        c = chain_b(0.0, 2.0, -SG_PI, SG_PI);
        run_b(c, &m, &rec, &s1);
        CHECK_EQ_INT(sg_chain_id_info(c, 50, &is_free, &v), SG_OK);
        CHECK(v == 0.75 && s1.params[1] == 2.0);
        CHECK_EQ_INT(rec.n_clamped, 0);
        m = pose_state(nextafter(3.25, 0.0), -1e-300, 0.3, 0.0);
        c = chain_b(0.0, 2.0, -SG_PI, SG_PI);
        run_b(c, &m, &rec, &s1);
        CHECK_EQ_INT(sg_chain_id_info(c, 50, &is_free, &v), SG_OK);
        CHECK(v == 0.75 && s1.params[1] == 0.0);
        CHECK_EQ_INT(rec.n_clamped, 2);
    }
    /* a heading free in [2.5, 3.8] (across +pi): -3.0 is 3.283 a turn later (no clamp); -2.0
     * (4.283) lies beyond, nearer 3.8 than 2.5 going round (a clamp); 3.0 stays */
    {
        sg_chain *c = chain_b(0.0, 2.0, 2.5, 3.8);
        m = pose_state(3.45, 1.0, -3.0, 0.0);
        run_b(c, &m, &rec, &s1);
        CHECK_NEAR(s1.params[2], -3.0 + SG_TWO_PI, 1e-12);
        CHECK_EQ_INT(rec.n_clamped, 0);
        c = chain_b(0.0, 2.0, 2.5, 3.8);
        m = pose_state(3.45, 1.0, -2.0, 0.0);
        run_b(c, &m, &rec, &s1);
        CHECK_NEAR(s1.params[2], 3.8, 0.0);
        CHECK_EQ_INT(rec.n_clamped, 1);
        c = chain_b(0.0, 2.0, 2.5, 3.8);
        m = pose_state(3.45, 1.0, 3.0, 0.0);
        run_b(c, &m, &rec, &s1);
        CHECK(s1.params[2] == 3.0);
        c = chain_b(0.0, 2.0, 2.5, 3.8);
        m = pose_state(3.45, 1.0, 3.0 + 6.0 * SG_PI, 0.0); /* three turns later */
        run_b(c, &m, &rec, &s1);
        CHECK_NEAR(s1.params[2], 3.0, 1e-12);
        CHECK_EQ_INT(rec.n_clamped, 0);
        c = chain_b(0.0, 2.0, -3.8, -2.5); /* across -pi */
        m = pose_state(3.45, 1.0, 3.0, 0.0);
        run_b(c, &m, &rec, &s1);
        CHECK_NEAR(s1.params[2], 3.0 - SG_TWO_PI, 1e-12);
    }
    /* issue 11: a free heading in [1e13, 1e13 + 1] binds in bounded time */
    {
        clock_t t0 = clock();
        sg_chain *c = chain_b(0.0, 2.0, 1e13, 1e13 + 1.0);
        m = pose_state(3.45, 1.0, 0.3, 0.0);
        run_b(c, &m, &rec, &s1);
        CHECK(s1.params[2] >= 1e13 && s1.params[2] <= 1e13 + 1.0);
        CHECK((double)(clock() - t0) / CLOCKS_PER_SEC < 2.0);
        CHECK_EQ_INT(rec.n_bound, 4);
        c = chain_b(0.0, 2.0, -1e300, -0.5e300);
        m = pose_state(3.45, 1.0, 1e300, 0.0);
        run_b(c, &m, &rec, &s1);
        CHECK(s1.params[2] >= -1e300 && s1.params[2] <= -0.5e300);
    }
}

/* A state without some variables leaves their ids as planned; bits beyond the state variables
 * and values under a clear bit are ignored (even non-finite ones). */
static void test_partial_state(void)
{
    sg_refine_options o;
    sg_executive *ex;
    sg_chain *c = chain_a();
    sg_exec_step s0, s1, rec;
    sg_state m;
    uint32_t k;
    sg_refine_defaults(&o);
    ex = new_exec(&o);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    CHECK_EQ_INT(sg_exec_current(ex, &s0, &k), SG_OK);
    m = pose_state(3.2, 0.7, NAN, INFINITY);
    m.valid &= ~(SG_STATE_BIT(SG_VAR_PHI) | SG_STATE_BIT(SG_VAR_V));
    m.valid |= SG_STATE_BIT(0) | (1u << 20);
    m.value[SG_VAR_Q1] = NAN; /* not valid either */
    CHECK_EQ_INT(report(ex, 0, 1, 1.0, &m), SG_OK);
    CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_READY);
    CHECK(id_value(ex, 11, NULL) == 3.2 && id_value(ex, 12, NULL) == 0.7);
    CHECK(id_value(ex, 13, NULL) == s0.params[6]); /* as planned (committed) */
    CHECK(id_value(ex, 14, NULL) == s0.params[7]);
    CHECK(id_value(ex, 40, NULL) == 0.7);
    CHECK_EQ_INT(sg_exec_current(ex, &s1, &k), SG_OK);
    CHECK(s1.params[2] == s0.params[6]);
    /* id 41 (step 1's start v) was free and the state has no v: it stays free and refined */
    CHECK(sg_chain_free_index(c, 41) == 0);
    CHECK(s1.params[3] >= 0.0 && s1.params[3] <= 1.0);
    CHECK_EQ_INT(sg_exec_step_info(ex, 0, &rec), SG_OK);
    CHECK_EQ_INT(rec.n_bound, 3);
    /* no state at all: everything as planned */
    c = chain_a();
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    CHECK_EQ_INT(sg_exec_current(ex, &s0, &k), SG_OK);
    CHECK_EQ_INT(report(ex, 0, 1, 1.0, NULL), SG_OK);
    CHECK_EQ_INT(sg_exec_current(ex, &s1, &k), SG_OK);
    CHECK(s1.params[0] == 3.0 && s1.params[1] == 9.0 && s1.params[2] == s0.params[6]);
    CHECK_EQ_INT(sg_exec_step_info(ex, 0, &rec), SG_OK);
    CHECK_EQ_INT(rec.n_bound, 0);
    /* an empty state (no valid bit) is the same */
    c = chain_a();
    m.valid = 0;
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    CHECK_EQ_INT(report(ex, 0, 1, 1.0, &m), SG_OK);
    CHECK_EQ_INT(sg_exec_current(ex, &rec, &k), SG_OK);
    CHECK(rec.params[0] == 3.0 && rec.params[1] == 9.0);
}

/* --- re-refinement against an independent sg_refine sequence ------------------------------- */

/* Three goto_pose steps with free headings and speeds at both way-points. */
static sg_chain *chain_c(void *mem, size_t bytes)
{
    sg_chain *c = NULL;
    const int32_t a0[8] = {1, 2, 3, 4, 11, 12, 13, 14};
    const int32_t a1[8] = {11, 12, 13, 14, 21, 22, 23, 24};
    const int32_t a2[8] = {21, 22, 23, 24, 31, 32, 33, 34};
    int32_t i;
    CHECK_EQ_INT(sg_chain_init(mem, bytes, EXEC_ACTIONS, EXEC_IDS, &c), SG_OK);
    for (i = 1; i <= 4; ++i)
        sg_chain_bind(c, i, 0.0);
    sg_chain_bind(c, 11, 2.0);
    sg_chain_bind(c, 12, 1.0);
    CHECK_EQ_INT(sg_chain_set_free(c, 13, -SG_PI, SG_PI, 1), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 14, 0.0, 0.3, 0), SG_OK);
    sg_chain_bind(c, 21, 4.0);
    sg_chain_bind(c, 22, -1.0);
    CHECK_EQ_INT(sg_chain_set_free(c, 23, -SG_PI, SG_PI, 1), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 24, 0.0, 0.5, 0), SG_OK);
    sg_chain_bind(c, 31, 6.0);
    sg_chain_bind(c, 32, 0.0);
    sg_chain_bind(c, 33, 0.0);
    sg_chain_bind(c, 34, 0.0);
    add_pose(c, &sg_type_goto_pose, &g_m_pose, a0);
    add_pose(c, &sg_type_goto_pose, &g_m_pose, a1);
    add_pose(c, &sg_type_goto_pose, &g_m_pose, a2);
    return c;
}

static double g_ws[1 << 15];

static int same_params(const sg_exec_step *s, const double *p, size_t n)
{
    return s->n_params == n && memcmp(s->params, p, n * sizeof p[0]) == 0;
}

/* Each step's refinement is sg_refine on the chain as bound so far, from that step, with the
 * seed + step, warm-started with the rest of the previous solution; mode 2: COLD_START, from
 * the default values (x0 NULL) after step 0. */
static void test_rerefine_reference(void)
{
    int mode;
    for (mode = 0; mode < 3; ++mode) {
        sg_refine_options o, ro;
        sg_refine_result r;
        sg_executive *ex;
        sg_chain *c = chain_c(g_chain_mem, sizeof g_chain_mem);
        sg_chain *d = chain_c(g_chain_mem2, sizeof g_chain_mem2);
        sg_exec_step s;
        sg_state m;
        double x[8], per[3], p[8], phi, rest;
        size_t n = 4, n2 = 0;
        uint32_t k;
        sg_refine_defaults(&o);
        o.mode = mode == 1 ? SG_REFINE_GA : SG_REFINE_DEFAULT;
        o.flags = mode == 2 ? SG_REFINE_FLAG_COLD_START : 0u;
        o.budget = 60;
        o.seed = 11;
        o.first_action = 2; /* ignored by sg_exec_start */
        ex = new_exec(&o);
        CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
        CHECK_EQ_INT(sg_exec_current(ex, &s, &k), SG_OK);
        CHECK_EQ_INT(k, 0);
        /* the reference: refine from 0 with the seed */
        ro = o;
        ro.first_action = 0;
        ro.max_actions = EXEC_ACTIONS;
        memset(&r, 0, sizeof r);
        r.x = x;
        r.n_x = 8;
        r.per_action = per;
        r.n_per_action = 3;
        CHECK_EQ_INT(sg_refine(d, &ro, g_ws, sizeof g_ws, &r), SG_OK);
        CHECK_EQ_INT(sg_chain_action_params(d, 0, x, 4, p, 8), SG_OK);
        CHECK(same_params(&s, p, 8));
        CHECK(s.predicted == per[0]);
        CHECK(s.predicted_rest == per[0] + per[1] + per[2]);
        CHECK_EQ_INT(s.evaluations, r.evaluations);
        /* step 0 ends a little off: bind the same by hand into the reference chain */
        phi = p[6] + 0.02;
        m = pose_state(2.05, 0.97, phi, p[7] - 0.01);
        CHECK_EQ_INT(report(ex, 0, 1, 1.7, &m), SG_OK);
        CHECK_EQ_INT(sg_refine_commit(d, 0, x, n, &n2), SG_OK);
        CHECK_EQ_INT(n2, 2); /* ids 23, 24 stay free */
        sg_chain_bind(d, 11, 2.05);
        sg_chain_bind(d, 12, 0.97);
        sg_chain_bind(d, 13, phi > SG_PI ? phi - SG_TWO_PI : phi);
        sg_chain_bind(d, 14, p[7] - 0.01 < 0.0 ? 0.0 : p[7] - 0.01);
        /* refine from step 1 with seed + 1, warm-started with the rest of the plan */
        ro.first_action = 1;
        ro.seed = o.seed + 1u;
        ro.x0 = mode == 2 ? NULL : x;
        memset(&r, 0, sizeof r);
        r.x = x;
        r.n_x = 8;
        r.per_action = per;
        r.n_per_action = 3;
        CHECK_EQ_INT(sg_refine(d, &ro, g_ws, sizeof g_ws, &r), SG_OK);
        CHECK_EQ_INT(sg_chain_action_params(d, 1, x, 2, p, 8), SG_OK);
        CHECK_EQ_INT(sg_exec_current(ex, &s, &k), SG_OK);
        CHECK_EQ_INT(k, 1);
        CHECK(same_params(&s, p, 8));
        CHECK(s.predicted == per[1]);
        rest = per[1] + per[2];
        CHECK(s.predicted_rest == rest);
        CHECK_EQ_INT(s.evaluations, r.evaluations);
        /* and once more */
        m = pose_state(3.9, -1.05, p[6] - 0.03, p[7] + 0.02);
        CHECK_EQ_INT(report(ex, 1, 1, 2.2, &m), SG_OK);
        CHECK_EQ_INT(sg_refine_commit(d, 1, x, 2, &n2), SG_OK);
        CHECK_EQ_INT(n2, 0);
        sg_chain_bind(d, 21, 3.9);
        sg_chain_bind(d, 22, -1.05);
        sg_chain_bind(d, 23, sg_angle_into_range(p[6] - 0.03, -SG_PI, SG_PI));
        sg_chain_bind(d, 24, p[7] + 0.02 > 0.5 ? 0.5 : p[7] + 0.02);
        ro.first_action = 2;
        ro.seed = o.seed + 2u;
        ro.x0 = NULL;
        memset(&r, 0, sizeof r);
        r.x = x;
        r.n_x = 8;
        r.per_action = per;
        r.n_per_action = 3;
        CHECK_EQ_INT(sg_refine(d, &ro, g_ws, sizeof g_ws, &r), SG_OK);
        CHECK_EQ_INT(sg_chain_action_params(d, 2, x, 0, p, 8), SG_OK);
        CHECK_EQ_INT(sg_exec_current(ex, &s, &k), SG_OK);
        CHECK(same_params(&s, p, 8) && s.predicted == per[2]);
    }
}

/* --- the default strategy: HOLD follows the measured start ------------------------------------ */

static void test_default_hold(void)
{
    sg_refine_options o;
    sg_executive *ex;
    sg_chain *c = NULL;
    sg_exec_step s0, s1;
    sg_state m;
    uint32_t k;
    const int32_t a0[12] = {1, 2, 3, 4, 11, 12, 13, 14, 5, 6, 15, 16};
    const int32_t a1[12] = {11, 12, 13, 14, 21, 22, 23, 24, 15, 16, 25, 26};
    int32_t i;
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, EXEC_ACTIONS, EXEC_IDS, &c), SG_OK);
    for (i = 1; i <= 4; ++i)
        sg_chain_bind(c, i, 0.0);
    sg_chain_bind(c, 5, 0.7);
    sg_chain_bind(c, 6, -1.2);
    sg_chain_bind(c, 11, 2.0);
    sg_chain_bind(c, 12, 0.0);
    sg_chain_bind(c, 13, 0.0);
    sg_chain_bind(c, 14, 0.0);
    CHECK_EQ_INT(sg_chain_set_free(c, 15, -1.5, 1.5, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 16, -2.6, 0.0, 0), SG_OK);
    sg_chain_bind(c, 21, 4.0);
    sg_chain_bind(c, 22, 0.0);
    sg_chain_bind(c, 23, 0.0);
    sg_chain_bind(c, 24, 0.0);
    CHECK_EQ_INT(sg_chain_set_free(c, 25, -1.5, 1.5, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 26, -1.0, 0.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, &sg_type_goto_pose_arm, &g_m_arm, a0, 12), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, &sg_type_goto_pose_arm, &g_m_arm, a1, 12), SG_OK);
    sg_refine_defaults(&o);
    o.strategy = SG_STRATEGY_DEFAULT;
    ex = new_exec(&o);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    CHECK_EQ_INT(sg_exec_current(ex, &s0, &k), SG_OK);
    CHECK(s0.params[10] == 0.7 && s0.params[11] == -1.2); /* the arm holds its posture */
    CHECK_EQ_INT(s0.evaluations, 0);
    m = pose_state(2.0, 0.0, 0.0, 0.0);
    m.valid |= SG_STATE_BIT(SG_VAR_Q1) | SG_STATE_BIT(SG_VAR_Q2);
    m.value[SG_VAR_Q1] = 0.9;  /* the arm drifted */
    m.value[SG_VAR_Q2] = -1.4; /* outside step 1's q2g range [-1, 0] */
    CHECK_EQ_INT(report(ex, 0, 1, 1.0, &m), SG_OK);
    CHECK_EQ_INT(sg_exec_current(ex, &s1, &k), SG_OK);
    CHECK(s1.params[8] == 0.9 && s1.params[9] == -1.4);
    CHECK(s1.params[10] == 0.9);  /* HOLD of the measured start */
    CHECK(s1.params[11] == -1.0); /* ... clamped into the free range */
    CHECK_EQ_INT(s1.evaluations, 0);
}

/* The default strategy with the caller's values (o.x0): those values are used at every step in
 * place of the default rules, each one following its id when the measured state binds ids
 * before it. Free ids 5 (step 1's start speed, in [0, 1]), 11 (step 0's goal x, in [0, 5]) and
 * 23 (step 1's goal heading, angular): x0 = (0.5, 2, 1.25). After step 0, committing binds id 11
 * and the measured state binds id 5 (speed 0); id 23 is then the first free id and keeps its
 * value 1.25 (not 0.5, id 5's; not 0, the default rule's). */
static void test_default_fixed_values(void)
{
    sg_refine_options o;
    sg_executive *ex;
    sg_chain *c = NULL;
    sg_exec_step s0, s1;
    sg_state m;
    uint32_t k;
    const int32_t a0[8] = {1, 2, 3, 4, 11, 12, 13, 14}, a1[8] = {11, 12, 13, 5, 21, 22, 23, 24};
    const sg_real x0[3] = {0.5, 2.0, 1.25};
    int is_free = -1;
    int32_t i;
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, EXEC_ACTIONS, EXEC_IDS, &c), SG_OK);
    for (i = 1; i <= 4; ++i)
        sg_chain_bind(c, i, 0.0);
    CHECK_EQ_INT(sg_chain_set_free(c, 5, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 11, 0.0, 5.0, 0), SG_OK);
    sg_chain_bind(c, 12, 0.0);
    sg_chain_bind(c, 13, 0.0);
    sg_chain_bind(c, 14, 0.0);
    sg_chain_bind(c, 21, 6.0);
    sg_chain_bind(c, 22, 1.0);
    CHECK_EQ_INT(sg_chain_set_free(c, 23, -SG_PI, SG_PI, 1), SG_OK);
    sg_chain_bind(c, 24, 0.0);
    add_pose(c, &sg_type_goto_pose, &g_m_pose, a0);
    add_pose(c, &sg_type_goto_pose, &g_m_pose, a1);
    sg_refine_defaults(&o);
    o.strategy = SG_STRATEGY_DEFAULT;
    o.x0 = x0;
    ex = new_exec(&o);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    CHECK_EQ_INT(sg_exec_current(ex, &s0, &k), SG_OK);
    CHECK(k == 0u && s0.params[4] == 2.0);
    m = pose_state(2.25, 0.125, 0.0625, 0.0);
    CHECK_EQ_INT(report(ex, 0, 1, 1.0, &m), SG_OK);
    CHECK_EQ_INT(sg_exec_current(ex, &s1, &k), SG_OK);
    CHECK_EQ_INT(k, 1);
    CHECK(s1.params[0] == 2.25 && s1.params[1] == 0.125 && s1.params[2] == 0.0625);
    CHECK(s1.params[3] == 0.0 && id_value(ex, 5, &is_free) == 0.0 && is_free == 0);
    CHECK(s1.params[6] == 1.25);
    CHECK_EQ_INT(s1.evaluations, 0);
    CHECK_EQ_INT(sg_chain_n_free(sg_exec_chain(ex)), 1);
}

/* --- failures, phases, abort ------------------------------------------------------------------- */

static void test_failures(void)
{
    sg_refine_options o;
    sg_executive *ex;
    sg_exec_summary sum;
    sg_exec_step rec;
    sg_state m;
    const double bad[4] = {-1.0, NAN, INFINITY, -INFINITY};
    int i;
    sg_refine_defaults(&o);
    o.budget = 50;
    ex = new_exec(&o);

    /* the executor says the step failed */
    CHECK_EQ_INT(sg_exec_start(ex, chain_a(), &o), SG_OK);
    m = pose_state(3.0, 0.5, 0.0, 0.0);
    CHECK_EQ_INT(report(ex, 0, 1, 1.0, &m), SG_OK);
    CHECK_EQ_INT(report(ex, 1, 0, 0.75, &m), SG_OK);
    CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_DONE);
    CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
    CHECK(sum.end == SG_EXEC_FAILED && sum.code == SG_OK && sum.failed_step == 1);
    CHECK(sum.steps_done == 2 && sum.executed_total == 1.75);
    CHECK_EQ_INT(sg_exec_step_info(ex, 1, &rec), SG_OK);
    CHECK(rec.status == SG_STEP_FAILED && rec.executed == 0.75);
    CHECK_EQ_INT(sg_exec_step_info(ex, 2, &rec), SG_OK);
    CHECK(rec.status == SG_STEP_NOT_RUN && rec.executed == 0.0);

    /* durations that are negative or not finite */
    for (i = 0; i < 4; ++i) {
        CHECK_EQ_INT(sg_exec_start(ex, chain_a(), &o), SG_OK);
        CHECK_EQ_INT(report(ex, 0, 1, 0.5, &m), SG_OK);
        CHECK_EQ_INT(report(ex, 1, 1, bad[i], &m), SG_OK);
        CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
        CHECK(sum.end == SG_EXEC_FAILED && sum.code == SG_E_EXEC_DURATION && sum.failed_step == 1);
        CHECK(sum.executed_total == 0.5);
        CHECK_EQ_INT(sg_exec_step_info(ex, 1, &rec), SG_OK);
        CHECK(rec.status == SG_STEP_FAILED && rec.executed == 0.0);
        CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_DONE);
    }
    /* a failed step with a bad duration: still a duration error */
    CHECK_EQ_INT(sg_exec_start(ex, chain_a(), &o), SG_OK);
    CHECK_EQ_INT(report(ex, 0, 0, NAN, &m), SG_OK);
    CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
    CHECK(sum.code == SG_E_EXEC_DURATION && sum.failed_step == 0 && sum.executed_total == 0.0);
    /* zero and -0 are durations */
    CHECK_EQ_INT(sg_exec_start(ex, chain_a(), &o), SG_OK);
    CHECK_EQ_INT(report(ex, 0, 1, -0.0, &m), SG_OK);
    CHECK_EQ_INT(report(ex, 1, 1, 0.0, &m), SG_OK);
    CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_READY);
    /* issue 11: durations that each pass, adding up to inf */
    CHECK_EQ_INT(sg_exec_start(ex, chain_a(), &o), SG_OK);
    CHECK_EQ_INT(report(ex, 0, 1, 1.7e308, &m), SG_OK);
    CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_READY);
    CHECK_EQ_INT(report(ex, 1, 1, 1.7e308, &m), SG_OK);
    CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
    CHECK(sum.end == SG_EXEC_FAILED && sum.code == SG_E_EXEC_NONFINITE_SUM);
    CHECK(sum.failed_step == 1 && sum.executed_total == 1.7e308 && isfinite(sum.executed_total));
    CHECK_EQ_INT(sg_exec_step_info(ex, 1, &rec), SG_OK);
    CHECK(rec.status == SG_STEP_FAILED && isfinite(rec.executed));
    /* DBL_MAX once is fine */
    CHECK_EQ_INT(sg_exec_start(ex, chain_a(), &o), SG_OK);
    CHECK_EQ_INT(report(ex, 0, 1, 1.7976931348623157e308, &m), SG_OK);
    CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_READY);
    /* a non-finite measured value */
    for (i = 1; i < 4; ++i) {
        sg_state b = pose_state(3.0, 0.5, 0.0, 0.0);
        b.value[i == 1 ? SG_VAR_X : i == 2 ? SG_VAR_PHI : SG_VAR_V] = i == 2 ? NAN : -INFINITY;
        CHECK_EQ_INT(sg_exec_start(ex, chain_a(), &o), SG_OK);
        CHECK_EQ_INT(report(ex, 0, 1, 1.0, &b), SG_OK);
        CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
        CHECK(sum.end == SG_EXEC_FAILED && sum.code == SG_E_EXEC_STATE);
        CHECK(sum.failed_step == 1 && sum.steps_done == 1 && sum.executed_total == 1.0);
        CHECK_EQ_INT(sg_exec_step_info(ex, 0, &rec), SG_OK);
        CHECK_EQ_INT(rec.status, SG_STEP_SUCCEEDED);
        CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_DONE);
    }
    /* a non-finite joint value the chain does not even use */
    {
        sg_state b = pose_state(3.0, 0.5, 0.0, 0.0);
        b.valid |= SG_STATE_BIT(SG_VAR_DQ2);
        b.value[SG_VAR_DQ2] = NAN;
        CHECK_EQ_INT(sg_exec_start(ex, chain_a(), &o), SG_OK);
        CHECK_EQ_INT(report(ex, 0, 1, 1.0, &b), SG_OK);
        CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
        CHECK_EQ_INT(sum.code, SG_E_EXEC_STATE);
    }
}

static int same_summary(const sg_exec_summary *a, const sg_exec_summary *b)
{
    return a->end == b->end && a->code == b->code && a->failed_step == b->failed_step &&
           a->n_steps == b->n_steps && a->steps_done == b->steps_done &&
           memcmp(&a->predicted_total, &b->predicted_total, sizeof(double)) == 0 &&
           memcmp(&a->executed_total, &b->executed_total, sizeof(double)) == 0 &&
           a->n_bound == b->n_bound && a->n_clamped == b->n_clamped;
}

static int same_step(const sg_exec_step *a, const sg_exec_step *b)
{
    return a->type == b->type && a->status == b->status && a->n_params == b->n_params &&
           memcmp(a->params, b->params, sizeof a->params) == 0 &&
           memcmp(&a->predicted, &b->predicted, sizeof(double)) == 0 &&
           memcmp(&a->predicted_rest, &b->predicted_rest, sizeof(double)) == 0 &&
           memcmp(&a->executed, &b->executed, sizeof(double)) == 0 &&
           a->evaluations == b->evaluations && a->certified == b->certified &&
           a->refine_status == b->refine_status && a->n_bound == b->n_bound &&
           a->n_clamped == b->n_clamped;
}

static void test_wrong_step_phase_abort(void)
{
    sg_refine_options o;
    sg_executive *ex;
    sg_exec_summary sum, sum2;
    sg_exec_step before[3], after[3];
    sg_state m = pose_state(3.0, 0.5, 0.0, 0.0);
    sg_step_report r;
    size_t i;
    sg_refine_defaults(&o);
    o.budget = 50;
    ex = new_exec(&o);
    /* idle */
    CHECK_EQ_INT(report(ex, 0, 1, 1.0, &m), SG_E_EXEC_PHASE);
    CHECK_EQ_INT(sg_exec_current(ex, before, NULL), SG_E_EXEC_PHASE);
    CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_E_EXEC_PHASE);
    CHECK_EQ_INT(sg_exec_step_info(ex, 0, before), SG_E_EXEC_PHASE);
    CHECK_EQ_INT(sg_exec_abort(ex, SG_EXEC_TIMEOUT, SG_OK), SG_E_EXEC_PHASE);
    /* a report about another step changes nothing */
    CHECK_EQ_INT(sg_exec_start(ex, chain_a(), &o), SG_OK);
    CHECK_EQ_INT(report(ex, 0, 1, 1.0, &m), SG_OK);
    CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
    for (i = 0; i < 3; ++i)
        CHECK_EQ_INT(sg_exec_step_info(ex, i, &before[i]), SG_OK);
    CHECK_EQ_INT(report(ex, 0, 1, 1.0, &m), SG_E_EXEC_STEP); /* a copy of the last report */
    CHECK_EQ_INT(report(ex, 2, 1, 1.0, &m), SG_E_EXEC_STEP);
    CHECK_EQ_INT(report(ex, 0xFFFFFFFFu, 0, NAN, &m), SG_E_EXEC_STEP);
    CHECK_EQ_INT(sg_exec_report(ex, NULL), SG_E_NULL);
    CHECK_EQ_INT(sg_exec_get_summary(ex, &sum2), SG_OK);
    CHECK(same_summary(&sum, &sum2));
    for (i = 0; i < 3; ++i) {
        CHECK_EQ_INT(sg_exec_step_info(ex, i, &after[i]), SG_OK);
        CHECK(same_step(&before[i], &after[i]));
    }
    CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_READY);
    /* abort: only TIMEOUT or ABORTED, only while READY */
    CHECK_EQ_INT(sg_exec_abort(ex, SG_EXEC_SUCCEEDED, SG_OK), SG_E_ARGUMENT);
    CHECK_EQ_INT(sg_exec_abort(ex, SG_EXEC_FAILED, SG_OK), SG_E_ARGUMENT);
    CHECK_EQ_INT(sg_exec_abort(ex, SG_EXEC_NOT_ENDED, SG_OK), SG_E_ARGUMENT);
    CHECK_EQ_INT(sg_exec_abort(NULL, SG_EXEC_TIMEOUT, SG_OK), SG_E_NULL);
    CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_READY);
    CHECK_EQ_INT(sg_exec_abort(ex, SG_EXEC_TIMEOUT, SG_E_MSG_STALE), SG_OK);
    CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
    CHECK(sum.end == SG_EXEC_TIMEOUT && sum.code == SG_E_MSG_STALE && sum.failed_step == 1);
    CHECK(sum.steps_done == 1 && sum.executed_total == 1.0);
    CHECK_EQ_INT(sg_exec_abort(ex, SG_EXEC_ABORTED, SG_OK), SG_E_EXEC_PHASE);
    CHECK_EQ_INT(report(ex, 1, 1, 1.0, &m), SG_E_EXEC_PHASE);
    CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_DONE);
    CHECK(sg_exec_chain(ex) != NULL);
    /* aborted at step 0 */
    CHECK_EQ_INT(sg_exec_start(ex, chain_a(), &o), SG_OK);
    CHECK_EQ_INT(sg_exec_abort(ex, SG_EXEC_ABORTED, SG_OK), SG_OK);
    CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
    CHECK(sum.end == SG_EXEC_ABORTED && sum.failed_step == 0 && sum.steps_done == 0);
    /* NULLs */
    r.step = 0;
    r.succeeded = 1;
    r.duration = 1.0;
    r.state = NULL;
    CHECK_EQ_INT(sg_exec_report(NULL, &r), SG_E_NULL);
    CHECK_EQ_INT(sg_exec_current(NULL, NULL, NULL), SG_E_NULL);
    CHECK_EQ_INT(sg_exec_get_summary(ex, NULL), SG_E_NULL);
    CHECK_EQ_INT(sg_exec_step_info(ex, 0, NULL), SG_E_NULL);
    CHECK_EQ_INT(sg_exec_phase_of(NULL), SG_EXEC_IDLE);
    CHECK(sg_exec_chain(NULL) == NULL);
    /* a started chain forgets the previous one, and a DONE chain can be restarted */
    CHECK_EQ_INT(sg_exec_start(ex, chain_a(), &o), SG_OK);
    CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
    CHECK(sum.end == SG_EXEC_NOT_ENDED && sum.steps_done == 0 && sum.n_bound == 0);
    CHECK(sum.executed_total == 0.0 && sum.failed_step == -1);
}

/* Two runs of the same chain with the same reports give the same records, bit for bit, also
 * when the executive's memory held different garbage before. */
static void run_c(unsigned char fill, sg_exec_step *steps, sg_exec_summary *sum)
{
    sg_refine_options o;
    sg_executive *ex = NULL;
    sg_chain *c;
    sg_state m;
    sg_exec_step s;
    uint32_t k;
    size_t i;
    memset(g_exec_mem, fill, sizeof g_exec_mem);
    memset(g_chain_mem, fill, sizeof g_chain_mem);
    c = chain_c(g_chain_mem, sizeof g_chain_mem);
    sg_refine_defaults(&o);
    o.budget = 300;
    o.seed = 5;
    CHECK_EQ_INT(sg_exec_init(g_exec_mem, sizeof g_exec_mem, EXEC_ACTIONS, EXEC_IDS, &o, &ex),
                 SG_OK);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    for (k = 0; sg_exec_phase_of(ex) == SG_EXEC_READY; ++k) {
        uint32_t cur;
        CHECK_EQ_INT(sg_exec_current(ex, &s, &cur), SG_OK);
        m = pose_state(s.params[4] + 0.01 * k, s.params[5] - 0.02, s.params[6] + 0.03,
                       s.params[7] * 0.9);
        CHECK_EQ_INT(report(ex, cur, 1, 1.0 + 0.1 * k, &m), SG_OK);
    }
    CHECK_EQ_INT(k, 3);
    for (i = 0; i < 3; ++i)
        CHECK_EQ_INT(sg_exec_step_info(ex, i, &steps[i]), SG_OK);
    CHECK_EQ_INT(sg_exec_get_summary(ex, sum), SG_OK);
}

/* A clock that ticks once per reading (deterministic deadlines in readings). */
static uint64_t tick_clock(void *user)
{
    uint64_t *t = (uint64_t *)user;
    return (*t)++;
}

/* A deadline holds for every step's refinement, counted from its own start: deadline 0 runs
 * each step at its start point (no evaluation, not certified, deadline_hit where something
 * was free) and the chain
 * still ends SUCCEEDED; a deadline never reached gives the steps of the run without one. */
static void test_deadline_per_step(void)
{
    int pass;
    sg_exec_step first[3];
    for (pass = 0; pass < 3; ++pass) {
        sg_refine_options o;
        sg_executive *ex;
        sg_chain *c = chain_c(g_chain_mem, sizeof g_chain_mem);
        sg_exec_summary sum;
        uint64_t ticks = 0;
        uint32_t k;
        sg_refine_defaults(&o);
        o.budget = 200;
        if (pass > 0) {
            o.clock = tick_clock;
            o.clock_user = &ticks;
            o.deadline = pass == 1 ? 0u : 1000000000u;
        }
        ex = new_exec(&o);
        CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
        for (k = 0; sg_exec_phase_of(ex) == SG_EXEC_READY; ++k) {
            sg_exec_step s;
            sg_state m;
            uint32_t at;
            CHECK_EQ_INT(sg_exec_current(ex, &s, &at), SG_OK);
            if (pass == 0 && k < 3u)
                first[k] = s;
            if (pass == 1) { /* a step whose rest has nothing free left refines nothing */
                CHECK(s.evaluations == 0u && s.certified == 0);
                CHECK(s.deadline_hit == (k < 3u && first[k].evaluations > 0u));
            } else if (k < 3u) {
                CHECK(s.deadline_hit == 0 && same_step(&s, &first[k]));
            }
            m = pose_state(2.0 + k, 1.0, 0.1, 0.2);
            CHECK_EQ_INT(report(ex, at, 1, 1.0, &m), SG_OK);
        }
        CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
        CHECK_EQ_INT(sum.end, SG_EXEC_SUCCEEDED);
        CHECK_EQ_INT(k, 3);
    }
}

static void test_determinism(void)
{
    sg_exec_step a[3], b[3];
    sg_exec_summary sa, sb;
    size_t i;
    run_c(0x00, a, &sa);
    run_c(0xA5, b, &sb);
    CHECK_EQ_INT(sa.end, SG_EXEC_SUCCEEDED);
    CHECK(same_summary(&sa, &sb));
    for (i = 0; i < 3; ++i)
        CHECK(same_step(&a[i], &b[i]));
    CHECK(sa.n_bound == 8u); /* 4 goal parameters after each of the first two steps */
}

/* --- refinement outcomes recorded ---------------------------------------------------------- */

static void test_refine_outcomes(void)
{
    sg_refine_options o;
    sg_executive *ex;
    sg_chain *c = NULL;
    sg_exec_step s;
    sg_exec_summary sum;
    uint32_t k;
    const int32_t one[1] = {1}, two[1] = {2};
    /* EXACT with a budget too small: a valid but uncertified step, its code on record */
    CHECK_EQ_INT(sg_chain_init(g_chain_mem, sizeof g_chain_mem, EXEC_ACTIONS, EXEC_IDS, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), &g_m_d1, one, 1), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), &g_m_d1, two, 1), SG_OK);
    sg_refine_defaults(&o);
    o.mode = SG_REFINE_EXACT;
    o.budget = 4000;
    ex = new_exec(&o);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    CHECK_EQ_INT(sg_exec_current(ex, &s, &k), SG_OK);
    CHECK_EQ_INT(s.refine_status, SG_OK);
    CHECK_EQ_INT(s.certified, 1);
    CHECK(s.params[0] == 0.0 && s.predicted == 0.5);
    CHECK(s.predicted_rest == 1.0);
    o.budget = 1;
    CHECK_EQ_INT(sg_chain_set_free(c, 1, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_READY);
    CHECK_EQ_INT(sg_exec_current(ex, &s, &k), SG_OK);
    CHECK_EQ_INT(s.refine_status, SG_E_NOT_CONVERGED);
    CHECK_EQ_INT(s.certified, 0);
    CHECK(s.evaluations <= 2u);
    CHECK(s.params[0] >= 0.0 && s.params[0] <= 1.0);
    /* a refinement that fails ends the chain FAILED with its code: start (step 0) ... */
    CHECK_EQ_INT(sg_chain_set_free(c, 1, 1.0, 2.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_model(c, 0, &g_m_inf), SG_OK);
    sg_refine_defaults(&o);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_DONE);
    CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
    CHECK(sum.end == SG_EXEC_FAILED && sum.code == SG_E_MODEL_NONFINITE_OUT);
    CHECK(sum.failed_step == 0 && sum.steps_done == 0);
    CHECK_EQ_INT(sg_exec_current(ex, &s, &k), SG_E_EXEC_PHASE);
    /* ... or a later step: the measured state drives the next step's model to inf */
    {
        static unsigned char tb[256];
        static const int f[1] = {-1};
        static const uint32_t z[1] = {0};
        static const double t[1] = {0}, coef[6] = {0.0, 1e307, 0.0, 0.0, 0.0, 0.0};
        sg_model big;
        const int32_t a0[8] = {1, 2, 3, 4, 11, 12, 13, 14};
        const int32_t a1[8] = {11, 12, 13, 14, 21, 22, 23, 24};
        sg_state m = pose_state(1e3, 0.0, 0.0, 0.0);
        int32_t i;
        CHECK_EQ_INT(sg_model_view(tb, make_table(tb, 5, 1, f, z, z, t, 1, coef), &big), SG_OK);
        sg_chain_clear(c);
        for (i = 1; i <= 4; ++i)
            sg_chain_bind(c, i, 0.0);
        sg_chain_bind(c, 11, 3.0);
        sg_chain_bind(c, 12, 0.0);
        CHECK_EQ_INT(sg_chain_set_free(c, 13, -SG_PI, SG_PI, 1), SG_OK);
        sg_chain_bind(c, 14, 0.0);
        sg_chain_bind(c, 21, 6.0);
        sg_chain_bind(c, 22, 0.0);
        sg_chain_bind(c, 23, 0.0);
        sg_chain_bind(c, 24, 0.0);
        add_pose(c, &sg_type_goto_pose, &big, a0);
        add_pose(c, &sg_type_goto_pose, &big, a1);
        CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
        CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_READY);
        /* x 1e3 is clamped into goto_pose's domain, 50 m: dist 44, 4.4e308 = inf (the plan's
         * 3 + 3 m cost 6e307, finite) */
        CHECK_EQ_INT(report(ex, 0, 1, 1.0, &m), SG_OK);
        CHECK_EQ_INT(sg_exec_phase_of(ex), SG_EXEC_DONE);
        CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
        CHECK(sum.end == SG_EXEC_FAILED && sum.code == SG_E_MODEL_NONFINITE_OUT);
        CHECK(sum.failed_step == 1 && sum.steps_done == 1 && sum.executed_total == 1.0);
        CHECK_EQ_INT(sg_exec_step_info(ex, 1, &s), SG_OK);
        CHECK_EQ_INT(s.status, SG_STEP_NOT_RUN);
    }
    /* a chain's sums that are not finite: predictions of 1e308 + 1e308 * 0.9 each, twice */
    sg_chain_clear(c);
    CHECK_EQ_INT(sg_chain_bind(c, 1, 0.9), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), &g_m_inf, one, 1), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), &g_m_inf, one, 1), SG_OK);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
    CHECK_EQ_INT(sum.end, SG_EXEC_FAILED);
    CHECK(sum.code == SG_E_MODEL_NONFINITE_OUT || sum.code == SG_E_EXEC_NONFINITE_SUM);
    CHECK_EQ_INT(sum.failed_step, 0);
}

/* --- sizes, workspace, alignment, capacity --------------------------------------------------- */

static void test_sizes(void)
{
    sg_refine_options o, ga;
    sg_executive *ex = NULL;
    sg_chain *c;
    size_t need;
    sg_refine_defaults(&o);
    need = sg_exec_size(EXEC_ACTIONS, EXEC_IDS, &o);
    CHECK(need > 0u && need % SG_ALIGN == 0u);
    CHECK(sg_exec_size(EXEC_ACTIONS + 1u, EXEC_IDS, &o) > need);
    CHECK(sg_exec_size(EXEC_ACTIONS, EXEC_IDS + 1u, &o) > need);
    CHECK_EQ_INT(sg_exec_size(0, EXEC_IDS, &o), 0);
    CHECK_EQ_INT(sg_exec_size(EXEC_ACTIONS, 0, &o), 0);
    CHECK_EQ_INT(sg_exec_size(SG_REFINE_MAX_ACTIONS + 1u, EXEC_IDS, &o), 0);
    CHECK_EQ_INT(sg_exec_size(EXEC_ACTIONS, SG_REFINE_MAX_FREE + 1u, &o), 0);
    CHECK_EQ_INT(sg_exec_size(EXEC_ACTIONS, EXEC_IDS, NULL), 0);
    CHECK(sg_exec_size(SG_REFINE_MAX_ACTIONS, EXEC_IDS, &o) > 0u);
    ga = o;
    ga.mode = SG_REFINE_GA;
    ga.population = 2; /* out of range */
    CHECK_EQ_INT(sg_exec_size(EXEC_ACTIONS, EXEC_IDS, &ga), 0);
    CHECK_EQ_INT(sg_exec_init(g_exec_mem, sizeof g_exec_mem, EXEC_ACTIONS, EXEC_IDS, &ga, &ex),
                 SG_E_ARGUMENT);
    CHECK(ex == NULL);
    CHECK_EQ_INT(sg_exec_init(NULL, need, EXEC_ACTIONS, EXEC_IDS, &o, &ex), SG_E_NULL);
    CHECK_EQ_INT(sg_exec_init(g_exec_mem, need, EXEC_ACTIONS, EXEC_IDS, NULL, &ex), SG_E_NULL);
    CHECK_EQ_INT(sg_exec_init(g_exec_mem, need, EXEC_ACTIONS, EXEC_IDS, &o, NULL), SG_E_NULL);
    CHECK_EQ_INT(sg_exec_init((unsigned char *)g_exec_mem + 4, need, EXEC_ACTIONS, EXEC_IDS, &o,
                              &ex), SG_E_ALIGNMENT);
    CHECK_EQ_INT(sg_exec_init(g_exec_mem, need - 1u, EXEC_ACTIONS, EXEC_IDS, &o, &ex),
                 SG_E_WORKSPACE);
    CHECK(ex == NULL);
    CHECK_EQ_INT(sg_exec_init(g_exec_mem, need, 0, EXEC_IDS, &o, &ex), SG_E_ARGUMENT);
    CHECK_EQ_INT(sg_exec_init(g_exec_mem, need, EXEC_ACTIONS, EXEC_IDS, &o, &ex), SG_OK);
    CHECK(ex != NULL && (void *)ex == (void *)g_exec_mem);
    /* the exact size works and stays inside it: the rest of the buffer is untouched */
    memset(g_exec_mem, 0x5A, sizeof g_exec_mem);
    CHECK_EQ_INT(sg_exec_init(g_exec_mem, need, EXEC_ACTIONS, EXEC_IDS, &o, &ex), SG_OK);
    c = chain_c(g_chain_mem, sizeof g_chain_mem);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    {
        sg_state m = pose_state(2.0, 1.0, 0.0, 0.0);
        CHECK_EQ_INT(report(ex, 0, 1, 1.0, &m), SG_OK);
        CHECK_EQ_INT(report(ex, 1, 1, 1.0, &m), SG_OK);
    }
    {
        const unsigned char *tail = (const unsigned char *)g_exec_mem + need;
        size_t i, changed = 0;
        for (i = 0; i < 4096; ++i)
            changed += tail[i] != 0x5A;
        CHECK_EQ_INT(changed, 0);
    }
    /* start: capacity, workspace, validation, options */
    {
        sg_executive *small = NULL;
        static double mem[1 << 14];
        size_t n2 = sg_exec_size(2, 16, &o);
        CHECK(n2 > 0u && n2 <= sizeof mem);
        CHECK_EQ_INT(sg_exec_init(mem, sizeof mem, 2, 16, &o, &small), SG_OK);
        CHECK_EQ_INT(sg_exec_start(small, chain_c(g_chain_mem, sizeof g_chain_mem), &o),
                     SG_E_CAPACITY); /* 3 actions */
        CHECK_EQ_INT(sg_exec_phase_of(small), SG_EXEC_IDLE);
        CHECK_EQ_INT(sg_exec_init(mem, sizeof mem, 4, 8, &o, &small), SG_OK);
        CHECK_EQ_INT(sg_exec_start(small, chain_c(g_chain_mem, sizeof g_chain_mem), &o),
                     SG_E_CAPACITY); /* 16 ids */
        CHECK_EQ_INT(sg_exec_init(mem, sizeof mem, 4, 16, &o, &small), SG_OK);
        ga = o;
        ga.mode = SG_REFINE_GA;
        ga.population = 256; /* needs more workspace than sized for */
        CHECK_EQ_INT(sg_exec_start(small, chain_c(g_chain_mem, sizeof g_chain_mem), &ga),
                     SG_E_WORKSPACE);
        ga.population = 2;
        CHECK_EQ_INT(sg_exec_start(small, chain_c(g_chain_mem, sizeof g_chain_mem), &ga),
                     SG_E_ARGUMENT);
        CHECK_EQ_INT(sg_exec_start(small, chain_c(g_chain_mem, sizeof g_chain_mem), &o), SG_OK);
        ga = o;
        ga.budget = 0;
        CHECK_EQ_INT(sg_exec_start(small, chain_c(g_chain_mem, sizeof g_chain_mem), &ga),
                     SG_OK); /* a refinement error: the chain ends FAILED */
        {
            sg_exec_summary sum;
            CHECK_EQ_INT(sg_exec_get_summary(small, &sum), SG_OK);
            CHECK(sum.end == SG_EXEC_FAILED && sum.code == SG_E_BUDGET && sum.failed_step == 0);
        }
    }
    c = chain_c(g_chain_mem, sizeof g_chain_mem);
    CHECK_EQ_INT(sg_chain_set_model(c, 1, NULL), SG_OK);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_E_NO_MODEL);
    sg_chain_clear(c);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_E_ARGUMENT); /* no actions */
    CHECK_EQ_INT(sg_exec_start(ex, NULL, &o), SG_E_NULL);
    CHECK_EQ_INT(sg_exec_start(ex, c, NULL), SG_E_NULL);
    CHECK_EQ_INT(sg_exec_start(NULL, c, &o), SG_E_NULL);
}

int main(void)
{
    (void)tb_small_table; /* the shared builder; this suite builds its own tables */
    make_models();
    test_binding_by_role();
    test_affine_and_clamps();
    test_partial_state();
    test_rerefine_reference();
    test_deadline_per_step();
    test_default_hold();
    test_default_fixed_values();
    test_failures();
    test_wrong_step_phase_abort();
    test_determinism();
    test_refine_outcomes();
    test_sizes();
    return check_summary("test_executive");
}
