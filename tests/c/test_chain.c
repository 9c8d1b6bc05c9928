/* Catalogue, registry and chains: layouts, user types, every chain error, costs. */
#include <string.h>

#include "check.h"
#include "subgoal/subgoal.h"
#include "table_builder.h"

/* A user type: "lift" with 2 params (height, speed) and 2 features (the parameters themselves). */
static const sg_param_info k_lift_params[] = {
    {"h", "m", SG_ROLE_SETTING, SG_VAR_NONE, 0, SG_DEFAULT_VALUE, 0.5, -SG_UNLIMITED, SG_UNLIMITED},
    {"s", "m/s", SG_ROLE_SETTING, SG_VAR_NONE, 0, SG_DEFAULT_VALUE, 0.1, 0.0, SG_UNLIMITED}};
static const char *const k_lift_features[] = {"h", "s"};
static sg_status lift_features(const sg_action_type *t, const sg_real *p, sg_real *f)
{
    const sg_real *gain = (const sg_real *)t->user;
    f[0] = p[0] * *gain;
    f[1] = p[1];
    return SG_OK;
}
static const sg_real k_gain = 2.0;
static const sg_action_type k_lift = {"lift", 2, k_lift_params, 2, k_lift_features,
                                      lift_features, &k_gain, NULL};

static double g_mem[2048];

static void test_catalogue(void)
{
    size_t n = 0, i;
    const sg_action_type *const *b = sg_builtin_types(&n);
    const sg_action_type *slots[8], *found = NULL;
    sg_registry reg;
    sg_real p[8] = {0, 0, 0, 0.2, 3, 4, 0, 0.1}, f[5];
    CHECK_EQ_INT(n, 6);
    for (i = 0; i < n; ++i)
        CHECK_EQ_INT(sg_action_type_check(b[i]), SG_OK);
    CHECK_EQ_INT(sg_action_type_param_index(&sg_type_goto_pose, "phig"), 6);
    CHECK_EQ_INT(sg_action_type_param_index(&sg_type_goto_pose, "nope"), -1);
    CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, p, 8, f, 5), SG_OK);
    CHECK_NEAR(f[0], 5.0, 1e-12);
    CHECK_NEAR(f[1], atan2(4.0, 3.0), 1e-12);
    CHECK_NEAR(f[2], -atan2(4.0, 3.0), 1e-12);
    CHECK_NEAR(f[3], 0.2, 0.0);
    CHECK_NEAR(f[4], 0.1, 0.0);
    CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, p, 7, f, 5), SG_E_PARAM_COUNT);
    p[0] = NAN;
    CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, p, 8, f, 5), SG_E_NONFINITE_INPUT);

    CHECK_EQ_INT(sg_registry_init(&reg, slots, 8), SG_OK);
    CHECK_EQ_INT(sg_registry_add_builtins(&reg), SG_OK);
    CHECK_EQ_INT(sg_registry_add(&reg, &k_lift), SG_OK);
    CHECK_EQ_INT(sg_registry_add(&reg, &k_lift), SG_E_DUPLICATE);
    CHECK_EQ_INT(sg_registry_find(&reg, "lift", &found), SG_OK);
    CHECK(found == &k_lift);
    CHECK_EQ_INT(sg_registry_find(&reg, "fly", &found), SG_E_UNKNOWN_ACTION);
    CHECK_EQ_INT(sg_registry_add_builtins(&reg), SG_E_CAPACITY);
    {
        sg_action_type bad = k_lift;
        bad.name = "bad";
        bad.n_features = 0;
        CHECK_EQ_INT(sg_registry_add(&reg, &bad), SG_E_BAD_TYPE);
    }
    CHECK_NEAR(sg_wrap_angle(3.5), 3.5 - SG_TWO_PI, 1e-12);
    CHECK_NEAR(sg_wrap_angle(-7.0), -7.0 + SG_TWO_PI, 1e-12);
    {
        sg_real q1, q2;
        CHECK_EQ_INT(sg_kitchen_arm_ik(0.2 + 0.5 + 0.45 - 0.01, 0.0, &q1, &q2), 1);
        CHECK_EQ_INT(sg_kitchen_arm_ik(3.0, 0.0, &q1, &q2), 0);
        CHECK_NEAR(q1, 0.0, 1e-4);
        CHECK_NEAR(q2, 0.0, 1e-4);
    }
}

static void test_chain_errors(void)
{
    sg_chain *c = NULL;
    unsigned char table[512];
    size_t tsize = tb_small_table(table);
    sg_model m2;
    const int32_t ids[2] = {1, 2}, bad_ids[2] = {1, 99};
    sg_real x[1] = {0.3}, total = 0, per[2];

    CHECK_EQ_INT(sg_model_view(table, tsize, &m2), SG_OK);
    CHECK(sg_chain_size(2, 4) <= sizeof g_mem);
    CHECK_EQ_INT(sg_chain_init(g_mem, 8, 2, 4, &c), SG_E_WORKSPACE);
    CHECK_EQ_INT(sg_chain_init((unsigned char *)g_mem + 1, sizeof g_mem - 8, 2, 4, &c),
                 SG_E_ALIGNMENT);
    CHECK_EQ_INT(sg_chain_init(g_mem, sizeof g_mem, 2, 3, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, 1.0, 0.0, 0), SG_E_RANGE_INVERTED);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, 1.0, 1.0, 0), SG_E_RANGE_EMPTY);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, NAN, 1.0, 0), SG_E_NONFINITE_INPUT);
    CHECK_EQ_INT(sg_chain_bind(c, 1, 0.25), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 0.5, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 3, 1.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 4, 1.0), SG_E_CAPACITY); /* more ids than capacity */
    CHECK_EQ_INT(sg_chain_add_action(c, &k_lift, NULL, bad_ids, 2), SG_E_UNDEFINED_ID);
    CHECK_EQ_INT(sg_chain_add_action(c, &k_lift, NULL, ids, 1), SG_E_PARAM_COUNT);
    CHECK_EQ_INT(sg_chain_add_action(c, &sg_type_goto_pose, &m2, ids, 2), SG_E_PARAM_COUNT);
    {
        static const int32_t eight[8] = {1, 2, 3, 1, 2, 3, 1, 2};
        /* goto_pose has 5 features, the small table 2 */
        CHECK_EQ_INT(sg_chain_add_action(c, &sg_type_goto_pose, &m2, eight, 8), SG_E_FEATURE_COUNT);
    }
    CHECK_EQ_INT(sg_chain_add_action(c, &k_lift, NULL, ids, 2), SG_OK);
    CHECK_EQ_INT(sg_chain_n_free(c), 1);
    CHECK_EQ_INT(sg_chain_validate(c), SG_E_NO_MODEL);
    CHECK_EQ_INT(sg_chain_cost(c, x, 1, &total, per, 2), SG_E_NO_MODEL);
    CHECK_EQ_INT(sg_chain_set_model(c, 0, &m2), SG_OK);
    CHECK_EQ_INT(sg_chain_validate(c), SG_OK);
    CHECK_EQ_INT(sg_chain_cost(c, x, 2, &total, per, 2), SG_E_FREE_COUNT);
    /* features (0.5, 0.3): leaf 0: 1 + 2 * 0.5 = 2 */
    CHECK_EQ_INT(sg_chain_cost(c, x, 1, &total, per, 2), SG_OK);
    CHECK_NEAR(total, 2.0, 1e-12);
    {
        const sg_param_ref refs[2] = {{3, 6.0, 0.0}, {2, 1.0, 0.0}}; /* h = 6 * 1.0: x0 = 12 -> clamp 10 */
        const sg_param_ref zero[2] = {{3, 0.0, 0.0}, {2, 1.0, 0.0}};
        sg_real p[2];
        CHECK_EQ_INT(sg_chain_add_action_refs(c, &k_lift, &m2, zero, 2), SG_E_ARGUMENT);
        CHECK_EQ_INT(sg_chain_add_action_refs(c, &k_lift, &m2, refs, 2), SG_OK);
        CHECK_EQ_INT(sg_chain_add_action_refs(c, &k_lift, &m2, refs, 2), SG_E_CAPACITY);
        CHECK_EQ_INT(sg_chain_action_params(c, 1, x, 1, p, 2), SG_OK);
        CHECK_NEAR(p[0], 6.0, 0.0);
        /* features (12 -> 10, 0.3): x0 > 5 -> node2, x1 = 0.3 <= 3 -> leaf 1: 10 - 10 + 0.3 */
        CHECK_EQ_INT(sg_chain_cost(c, x, 1, &total, per, 2), SG_OK);
        CHECK_NEAR(per[1], 0.3, 1e-12);
        CHECK_NEAR(total, 2.3, 1e-12);
        CHECK_EQ_INT(sg_chain_cost(c, x, 1, &total, per, 1), SG_E_CAPACITY);
        CHECK_EQ_INT(sg_chain_cost_range(c, 1, 1, x, 1, &total, NULL), SG_OK);
        CHECK_NEAR(total, 0.3, 1e-12);
        CHECK_EQ_INT(sg_chain_cost_range(c, 1, 2, x, 1, &total, NULL), SG_E_ARGUMENT);
    }
    CHECK_EQ_INT(sg_chain_action_uses_free(c, 0, 0), 1);
    CHECK_EQ_INT(sg_chain_action_uses_free(c, 1, 0), 1);
    {
        sg_real d[1];
        CHECK_EQ_INT(sg_chain_default_x(c, d, 1), SG_OK);
        CHECK_NEAR(d[0], 0.1, 0.0); /* lift's default speed */
    }
    /* receding horizon: binding the free id removes it from the decision vector */
    CHECK_EQ_INT(sg_chain_bind(c, 2, 0.4), SG_OK);
    CHECK_EQ_INT(sg_chain_n_free(c), 0);
    CHECK_EQ_INT(sg_chain_cost(c, NULL, 0, &total, NULL, 0), SG_OK);
    x[0] = NAN;
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 0.5, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_cost(c, x, 1, &total, NULL, 0), SG_E_NONFINITE_INPUT);
    {
        const sg_action_type *slots[8];
        sg_registry reg;
        sg_registry_init(&reg, slots, 8);
        sg_registry_add_builtins(&reg);
        CHECK_EQ_INT(sg_chain_add_action_named(c, &reg, "teleport", NULL, ids, 2),
                     SG_E_UNKNOWN_ACTION);
    }
}

static void test_free_order_and_angles(void)
{
    sg_chain *c = NULL;
    int32_t id = 0;
    sg_real lo, hi, d[2];
    int ang = 0;
    const int32_t a1[8] = {1, 2, 3, 4, 11, 12, 13, 14};
    CHECK_EQ_INT(sg_chain_init(g_mem, sizeof g_mem, 2, 16, &c), SG_OK);
    /* defined out of order: the decision vector is in ascending id order */
    CHECK_EQ_INT(sg_chain_set_free(c, 14, 0.0, 0.3, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 13, 2.0, 4.0, 1), SG_OK); /* crosses +pi */
    sg_chain_bind(c, 1, 0.0); sg_chain_bind(c, 2, 1.0); sg_chain_bind(c, 3, 0.0);
    sg_chain_bind(c, 4, 0.0); sg_chain_bind(c, 11, 3.0); sg_chain_bind(c, 12, 1.0);
    CHECK_EQ_INT(sg_chain_free_info(c, 0, &id, &lo, &hi, &ang), SG_OK);
    CHECK_EQ_INT(id, 13);
    CHECK_EQ_INT(ang, 1);
    CHECK_EQ_INT(sg_chain_free_index(c, 14), 1);
    CHECK_EQ_INT(sg_chain_free_index(c, 1), -1);
    CHECK_EQ_INT(sg_chain_free_info(c, 2, &id, &lo, &hi, &ang), SG_E_ARGUMENT);
    CHECK_EQ_INT(sg_chain_add_action(c, &sg_type_goto_pose, NULL, a1, 8), SG_OK);
    CHECK_EQ_INT(sg_chain_default_x(c, d, 2), SG_OK);
    /* default phig 0 is outside [2, 4]; shifted by a whole turn it is not inside either -> clamp */
    CHECK_NEAR(d[0], 2.0, 0.0);
    CHECK_NEAR(d[1], 0.0, 0.0);
    CHECK_EQ_INT(sg_chain_set_free(c, 13, 5.0, 7.0, 1), SG_OK);
    CHECK_EQ_INT(sg_chain_default_x(c, d, 2), SG_OK);
    CHECK_NEAR(d[0], SG_TWO_PI, 1e-12); /* 0 + 2 pi lies in [5, 7] */
    /* huge angular bounds: whole turns in one step (a loop adding 2 pi never got there) */
    CHECK_EQ_INT(sg_chain_set_free(c, 13, 1e300, 2e300, 1), SG_OK);
    CHECK_EQ_INT(sg_chain_default_x(c, d, 2), SG_OK);
    CHECK(d[0] >= 1e300 && d[0] <= 2e300);
    CHECK_EQ_INT(sg_chain_set_free(c, 13, -2e300, -1e300, 1), SG_OK);
    CHECK_EQ_INT(sg_chain_default_x(c, d, 2), SG_OK);
    CHECK(d[0] >= -2e300 && d[0] <= -1e300);
}

/* Random binds and frees in random order: the decision vector always lists the free ids in
 * ascending id order (checked against a brute-force ranking), whatever the history. */
static double g_big[16384];
static void test_free_order_random(void)
{
    enum { N_IDS = 120, N_OPS = 1500 };
    sg_chain *c = NULL;
    unsigned char state[N_IDS]; /* 0 undefined, 1 bound, 2 free */
    uint32_t rng = 12345u;
    int op, i, j, bad = 0;
    memset(state, 0, sizeof state);
    CHECK(sg_chain_size(1, N_IDS) <= sizeof g_big);
    CHECK_EQ_INT(sg_chain_init(g_big, sizeof g_big, 1, N_IDS, &c), SG_OK);
    for (op = 0; op < N_OPS; ++op) {
        int32_t id;
        size_t n_free = 0;
        rng = rng * 1664525u + 1013904223u;
        id = (int32_t)((rng >> 8) % N_IDS);
        if ((rng >> 4) & 1u) {
            if (sg_chain_set_free(c, 3 * id - 50, -1.0, 1.0, 0) != SG_OK)
                ++bad;
            state[id] = 2;
        } else {
            if (sg_chain_bind(c, 3 * id - 50, 0.5) != SG_OK)
                ++bad;
            state[id] = 1;
        }
        if (op % 10 != 9 && op != N_OPS - 1)
            continue;
        for (i = 0; i < N_IDS; ++i) {
            int rank = 0;
            n_free += state[i] == 2;
            for (j = 0; j < i; ++j)
                rank += state[j] == 2;
            if (sg_chain_free_index(c, 3 * i - 50) != (state[i] == 2 ? rank : -1))
                ++bad;
        }
        if (sg_chain_n_free(c) != n_free)
            ++bad;
    }
    CHECK_EQ_INT(bad, 0);
    {
        int32_t prev = -1000, id = 0;
        sg_real lo, hi;
        int ang;
        size_t k;
        bad = 0;
        for (k = 0; k < sg_chain_n_free(c); ++k) {
            if (sg_chain_free_info(c, k, &id, &lo, &hi, &ang) != SG_OK || id <= prev)
                ++bad;
            prev = id;
        }
        CHECK_EQ_INT(bad, 0);
        CHECK(sg_chain_n_free(c) > 10); /* the sequence leaves many free ids */
    }
}

/* Boundaries of the chain: a workspace of exactly sg_chain_size, the empty cost range at the
 * end, features that overflow for finite parameters. */
static void test_chain_boundaries(void)
{
    sg_chain *c = NULL;
    unsigned char table[512];
    size_t tsize = tb_small_table(table), need = sg_chain_size(2, 3);
    sg_model m2;
    const int32_t ids[2] = {1, 2};
    sg_real x[1] = {0.3}, total = -1.0, per[2] = {-1.0, -1.0};
    CHECK_EQ_INT(sg_model_view(table, tsize, &m2), SG_OK);
    CHECK(need <= sizeof g_mem && need % SG_ALIGN == 0u);
    /* exactly the size asked for is enough; a byte less is not */
    CHECK_EQ_INT(sg_chain_init(g_mem, need - 1u, 2, 3, &c), SG_E_WORKSPACE);
    CHECK(c == NULL);
    CHECK_EQ_INT(sg_chain_init(g_mem, need, 2, 3, &c), SG_OK);
    CHECK(c != NULL);
    CHECK_EQ_INT(sg_chain_init(g_mem, sg_chain_size(0, 0), 0, 0, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_mem, need, 2, 3, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 1, 0.5), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, &k_lift, &m2, ids, 2), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, &k_lift, &m2, ids, 2), SG_OK);
    /* features (1.0, 0.3): leaf 0, 1 + 2 * 1.0 = 3 per action */
    CHECK_EQ_INT(sg_chain_cost(c, x, 1, &total, per, 2), SG_OK);
    CHECK_NEAR(total, 6.0, 1e-12);
    /* [first, first + count) within [0, n_actions): empty ranges anywhere, the end included,
     * cost 0 and write no per-action value */
    CHECK_EQ_INT(sg_chain_cost_range(c, 2, 0, x, 1, &total, per), SG_OK);
    CHECK(total == 0.0);
    CHECK(per[0] == 3.0 && per[1] == 3.0);
    CHECK_EQ_INT(sg_chain_cost_range(c, 0, 0, x, 1, &total, NULL), SG_OK);
    CHECK(total == 0.0);
    CHECK_EQ_INT(sg_chain_cost_range(c, 1, 1, x, 1, &total, per), SG_OK);
    CHECK(total == 3.0 && per[0] == 3.0);
    CHECK_EQ_INT(sg_chain_cost_range(c, 0, 2, x, 1, &total, NULL), SG_OK);
    CHECK(total == 6.0);
    CHECK_EQ_INT(sg_chain_cost_range(c, 3, 0, x, 1, &total, NULL), SG_E_ARGUMENT);
    CHECK_EQ_INT(sg_chain_cost_range(c, 2, 1, x, 1, &total, NULL), SG_E_ARGUMENT);
    CHECK_EQ_INT(sg_chain_cost_range(c, 0, 3, x, 1, &total, NULL), SG_E_ARGUMENT);
    /* h = 1e308 is finite, its feature 2 h is not: the feature map failed (SG_E_FEATURES), not
     * an input of the caller's (SG_E_NONFINITE_INPUT) */
    CHECK_EQ_INT(sg_chain_bind(c, 1, 1e308), SG_OK);
    CHECK_EQ_INT(sg_chain_cost(c, x, 1, &total, NULL, 0), SG_E_FEATURES);
    CHECK_EQ_INT(sg_chain_cost_range(c, 1, 1, x, 1, &total, NULL), SG_E_FEATURES);
    CHECK_EQ_INT(sg_chain_cost_range(c, 2, 0, x, 1, &total, NULL), SG_OK); /* no action run */
    CHECK_EQ_INT(sg_chain_bind(c, 1, 5e307), SG_OK); /* 1e308: finite, clamped to 10 */
    CHECK_EQ_INT(sg_chain_cost(c, x, 1, &total, NULL, 0), SG_OK);
    /* features (10, 0.3): x0 > 5, x1 <= 3 -> leaf 1: 10 - 10 + 0.3 */
    CHECK_NEAR(total, 0.6, 1e-12);
    x[0] = INFINITY; /* a non-finite decision vector is the caller's input */
    CHECK_EQ_INT(sg_chain_cost(c, x, 1, &total, NULL, 0), SG_E_NONFINITE_INPUT);
}

/* --- models checked against their action types ------------------------------------------- */

/* Attaching follows sg_model_check_type everywhere: add, add by reference, add by name and
 * set_model refuse a table named for another type and leave the chain as it was. */
static void test_model_attach(void)
{
    static unsigned char named[512], other[512];
    sg_chain *c = NULL;
    sg_model m_d2, m_other, m_anon;
    const int32_t ids[2] = {1, 2};
    const sg_param_ref refs[2] = {{1, 1.0, 0.0}, {2, 1.0, 0.0}};
    const sg_action_type *slots[8];
    sg_registry reg;
    size_t size = tb_small_table(named), a = 0, j = 0;
    tb_small_table(other);
    CHECK_EQ_INT(sg_model_view(named, size, &m_anon), SG_OK); /* before the rename: "" */
    tb_set_name(named, size, "direct2");
    tb_set_name(other, size, "lift");
    CHECK_EQ_INT(sg_model_view(named, size, &m_d2), SG_OK);
    CHECK_EQ_INT(sg_model_view(other, size, &m_other), SG_OK);
    CHECK_EQ_INT(sg_registry_init(&reg, slots, 8), SG_OK);
    CHECK_EQ_INT(sg_registry_add(&reg, sg_direct_type(2)), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_mem, sizeof g_mem, 4, 4, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 2, 0.5), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(2), &m_other, ids, 2), SG_E_MODEL_TYPE);
    CHECK_EQ_INT(sg_chain_add_action_refs(c, sg_direct_type(2), &m_other, refs, 2),
                 SG_E_MODEL_TYPE);
    CHECK_EQ_INT(sg_chain_add_action_named(c, &reg, "direct2", &m_other, ids, 2), SG_E_MODEL_TYPE);
    CHECK_EQ_INT(sg_chain_n_actions(c), 0);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(2), &m_d2, ids, 2), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, &k_lift, &m_other, ids, 2), SG_OK);   /* its own type */
    CHECK_EQ_INT(sg_chain_add_action(c, &k_lift, &m_anon, ids, 2), SG_OK);    /* no name */
    CHECK_EQ_INT(sg_chain_add_action(c, &k_lift, &m_d2, ids, 2), SG_E_MODEL_TYPE);
    CHECK_EQ_INT(sg_chain_n_actions(c), 3);
    CHECK_EQ_INT(sg_chain_validate(c), SG_OK);
    /* set_model: refused, the old model stays; NULL detaches (validate names the action) */
    CHECK_EQ_INT(sg_chain_set_model(c, 0, &m_other), SG_E_MODEL_TYPE);
    CHECK(sg_chain_action_model(c, 0) == &m_d2);
    CHECK_EQ_INT(sg_chain_set_model(c, 1, &m_anon), SG_OK);
    CHECK(sg_chain_action_model(c, 1) == &m_anon);
    CHECK_EQ_INT(sg_chain_set_model(c, 2, NULL), SG_OK);
    CHECK_EQ_INT(sg_chain_validate_detail(c, &a, &j), SG_E_NO_MODEL);
    CHECK(a == 2 && j == SIZE_MAX);
    CHECK_EQ_INT(sg_chain_validate_detail(NULL, &a, &j), SG_E_NULL);
    CHECK(a == SIZE_MAX && j == SIZE_MAX);
}

/* --- free ranges within the parameters' domains ------------------------------------------ */

/* "dom": p in [0, 2], q in [-1, 1], features the parameters themselves. */
static const sg_param_info k_dom_params[] = {
    {"p", "m", SG_ROLE_SETTING, SG_VAR_NONE, 0, SG_DEFAULT_VALUE, 0.0, 0.0, 2.0},
    {"q", "m", SG_ROLE_SETTING, SG_VAR_NONE, 0, SG_DEFAULT_VALUE, 0.0, -1.0, 1.0}};
static const char *const k_dom_features[] = {"p", "q"};
static const sg_action_type k_dom = {"dom", 2, k_dom_params, 2, k_dom_features,
                                     sg_direct_features, NULL, NULL};

/* A one-action chain dom(refs) over ids 1 (free [lo1, hi1]) and 2 (free [lo2, hi2]); returns
 * validate's code and its action and parameter. */
static sg_status dom_chain(const sg_model *m, const sg_param_ref *refs, sg_real lo1, sg_real hi1,
                           sg_real lo2, sg_real hi2, size_t *a, size_t *j)
{
    sg_chain *c = NULL;
    CHECK_EQ_INT(sg_chain_init(g_mem, sizeof g_mem, 2, 4, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, lo1, hi1, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, lo2, hi2, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action_refs(c, &k_dom, m, refs, 2), SG_OK);
    return sg_chain_validate_detail(c, a, j);
}

/* The reference: the chain's own parameter values at the corners of the box (what the
 * optimiser can reach: the reference is monotone), each inside its domain. */
static sg_status dom_expected(const sg_model *m, const sg_param_ref *refs, sg_real lo1,
                              sg_real hi1, sg_real lo2, sg_real hi2)
{
    sg_chain *c = NULL;
    const sg_real corners[4][2] = {{lo1, lo2}, {lo1, hi2}, {hi1, lo2}, {hi1, hi2}};
    int k, j;
    CHECK_EQ_INT(sg_chain_init(g_mem, sizeof g_mem, 2, 4, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, lo1, hi1, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 2, lo2, hi2, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action_refs(c, &k_dom, m, refs, 2), SG_OK);
    for (k = 0; k < 4; ++k) {
        sg_real p[2];
        if (sg_chain_action_params(c, 0, corners[k], 2, p, 2) != SG_OK)
            return SG_E_ARGUMENT;
        for (j = 0; j < 2; ++j)
            if (!(p[j] >= k_dom_params[j].min && p[j] <= k_dom_params[j].max))
                return SG_E_RANGE_DOMAIN;
    }
    return SG_OK;
}

static void test_domains(void)
{
    unsigned char table[512];
    size_t tsize = tb_small_table(table), a = 0, j = 0, i;
    sg_model m;
    const sg_param_ref plain[2] = {{1, 1.0, 0.0}, {2, 1.0, 0.0}};
    const sg_param_ref affine[2] = {{1, 2.0, 0.0}, {2, -1.0, 1.0}}; /* p = 2 x1, q = 1 - x2 */
    /* p = x1 + 0.5, q = x2 / 2 - 0.5 */
    const sg_param_ref shifted[2] = {{1, 1.0, 0.5}, {2, 0.5, -0.5}};
    const double up2 = nextafter(2.0, 3.0), dn0 = nextafter(0.0, -1.0);
    const struct {
        const sg_param_ref *refs;
        double lo1, hi1, lo2, hi2;
        sg_status want;
        size_t param;
    } cases[] = {
        /* exactly at the limits: inside; one ulp beyond either end: outside */
        {plain, 0.0, 2.0, -1.0, 1.0, SG_OK, SIZE_MAX},
        {plain, 0.0, up2, -1.0, 1.0, SG_E_RANGE_DOMAIN, 0},
        {plain, dn0, 2.0, -1.0, 1.0, SG_E_RANGE_DOMAIN, 0},
        {plain, 0.0, 2.0, nextafter(-1.0, -2.0), 1.0, SG_E_RANGE_DOMAIN, 1},
        {plain, 0.0, 2.0, -1.0, nextafter(1.0, 2.0), SG_E_RANGE_DOMAIN, 1},
        {plain, 0.5, 1.5, -0.25, 0.25, SG_OK, SIZE_MAX}, /* well inside */
        {plain, -5.0, 5.0, -9.0, 9.0, SG_E_RANGE_DOMAIN, 0}, /* around it: the first parameter */
        {plain, 3.0, 4.0, -1.0, 1.0, SG_E_RANGE_DOMAIN, 0}, /* wholly outside */
        /* through references: the range is mapped first */
        {affine, 0.0, 1.0, 0.0, 2.0, SG_OK, SIZE_MAX},          /* p [0, 2], q [-1, 1] */
        {affine, 0.0, nextafter(1.0, 2.0), 0.0, 2.0, SG_E_RANGE_DOMAIN, 0}, /* p up to 2 + ulp */
        {affine, 0.0, 1.0, 0.0, up2, SG_E_RANGE_DOMAIN, 1},   /* q down to -1 - ulp */
        {affine, 0.0, 1.0, -0.5, 2.0, SG_E_RANGE_DOMAIN, 1},  /* q up to 1.5 */
        {affine, 0.0, 2.0, 0.0, 2.0, SG_E_RANGE_DOMAIN, 0},   /* inside unmapped, not mapped */
        {affine, 0.0, 1.0, dn0, 2.0, SG_OK, SIZE_MAX},        /* 1 - (-tiny) rounds to 1 */
        {shifted, -0.5, 1.5, -1.0, 3.0, SG_OK, SIZE_MAX},     /* p [0, 2], q [-1, 1] */
        {shifted, -0.5, 1.5, -1.0, nextafter(3.0, 4.0), SG_E_RANGE_DOMAIN, 1},
        {shifted, nextafter(-0.5, -1.0), 1.5, -1.0, 3.0, SG_E_RANGE_DOMAIN, 0},
        {shifted, -0.5, nextafter(1.5, 2.0), -1.0, 3.0, SG_OK, SIZE_MAX}, /* rounds to 2 */
    };
    CHECK_EQ_INT(sg_model_view(table, tsize, &m), SG_OK);
    for (i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        sg_status st = dom_chain(&m, cases[i].refs, cases[i].lo1, cases[i].hi1, cases[i].lo2,
                                 cases[i].hi2, &a, &j);
        if (st != cases[i].want || j != cases[i].param)
            fprintf(stderr, "domain case %u: %s at parameter %ld\n", (unsigned)i,
                    sg_status_name(st), j == SIZE_MAX ? -1L : (long)j);
        CHECK_EQ_INT(st, cases[i].want);
        CHECK(j == cases[i].param);
        CHECK(a == (st == SG_OK ? SIZE_MAX : 0u));
        /* the rule is what the chain's own evaluation reaches at the box's corners */
        CHECK_EQ_INT(dom_expected(&m, cases[i].refs, cases[i].lo1, cases[i].hi1, cases[i].lo2,
                                  cases[i].hi2), cases[i].want);
    }
    {
        /* bound values are not checked; a later set_free is, at validation; the second action
         * is the one named */
        sg_chain *c = NULL;
        CHECK_EQ_INT(sg_chain_init(g_mem, sizeof g_mem, 2, 4, &c), SG_OK);
        CHECK_EQ_INT(sg_chain_bind(c, 1, 5.0), SG_OK);
        CHECK_EQ_INT(sg_chain_bind(c, 2, -7.0), SG_OK);
        CHECK_EQ_INT(sg_chain_bind(c, 3, 0.0), SG_OK);
        CHECK_EQ_INT(sg_chain_add_action_refs(c, &k_dom, &m, plain, 2), SG_OK);
        {
            const sg_param_ref r2[2] = {{3, 1.0, 0.0}, {3, 1.0, 0.0}};
            CHECK_EQ_INT(sg_chain_add_action_refs(c, &k_dom, &m, r2, 2), SG_OK);
        }
        CHECK_EQ_INT(sg_chain_validate(c), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c, 3, -1.0, 1.0, 0), SG_OK); /* q fits, p does not */
        CHECK_EQ_INT(sg_chain_validate_detail(c, &a, &j), SG_E_RANGE_DOMAIN);
        CHECK(a == 1 && j == 0);
        CHECK_EQ_INT(sg_chain_set_free(c, 3, 0.0, 1.0, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_validate(c), SG_OK);
    }
    {
        /* unlimited parameters (direct types): any finite range, unless its image overflows */
        sg_chain *c = NULL;
        const sg_param_ref big[2] = {{1, 10.0, 0.0}, {2, 1.0, 0.0}};
        CHECK_EQ_INT(sg_chain_init(g_mem, sizeof g_mem, 2, 4, &c), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c, 1, -SG_UNLIMITED, SG_UNLIMITED, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c, 2, -1e308, 1e308, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_add_action_refs(c, sg_direct_type(2), &m, plain, 2), SG_OK);
        CHECK_EQ_INT(sg_chain_validate_detail(c, &a, &j), SG_E_RANGE_DOMAIN); /* 1e308 > 1e300 */
        CHECK(a == 0 && j == 1);
        CHECK_EQ_INT(sg_chain_set_free(c, 2, -1.0, 1.0, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_validate(c), SG_OK); /* +-SG_UNLIMITED: at the limit */
        CHECK_EQ_INT(sg_chain_set_free(c, 1, 0.0, 1e300, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_add_action_refs(c, sg_direct_type(2), &m, big, 2), SG_OK);
        CHECK_EQ_INT(sg_chain_validate_detail(c, &a, &j), SG_E_RANGE_DOMAIN); /* 10 x 1e300 */
        CHECK(a == 1 && j == 0);
    }
}

/* The chain: a free goal speed of [0, 1e300] m/s made refinement pick 3.2e299 m/s; now
 * goto_pose's speed domain [0, 2] m/s refuses it in sg_chain_validate, sg_refine and
 * sg_exec_start. Headings have no domain: any angular range is accepted. */
static void test_builtin_domain_chain(void)
{
    static double ws[1 << 14], ex_mem[1 << 15];
    static unsigned char t5[4096];
    const int32_t a0[8] = {1, 2, 3, 4, 11, 12, 13, 14};
    sg_chain *c = NULL;
    sg_model m5;
    sg_refine_options o;
    sg_refine_result r;
    sg_executive *ex = NULL;
    sg_real x[2], per[1];
    size_t a = 0, j = 0, size = tb_header(t5, 5, 1, 1, 0, "goto_pose");
    int i;
    /* one leaf: duration 1 + dist */
    tb_u32(t5 + 64, 0xFFFFFFFFu);
    tb_f64(t5 + 64 + 24, 1.0);
    tb_f64(t5 + 64 + 24 + 8, 1.0);
    tb_fix_crc(t5, size);
    CHECK_EQ_INT(sg_model_view(t5, size, &m5), SG_OK);
    CHECK_EQ_INT(sg_chain_init(g_mem, sizeof g_mem, 1, 8, &c), SG_OK);
    for (i = 1; i <= 4; ++i)
        CHECK_EQ_INT(sg_chain_bind(c, i, 0.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 11, 3.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(c, 12, 1.0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 13, -10.0, 10.0, 1), SG_OK); /* more than a turn: fine */
    CHECK_EQ_INT(sg_chain_set_free(c, 14, 0.0, 1e300, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, &sg_type_goto_pose, &m5, a0, 8), SG_OK);
    CHECK_EQ_INT(sg_chain_validate_detail(c, &a, &j), SG_E_RANGE_DOMAIN);
    CHECK(a == 0 && j == 7); /* vg */
    sg_refine_defaults(&o);
    o.budget = 50;
    CHECK(sg_refine_workspace_size(2, &o) <= sizeof ws);
    memset(&r, 0, sizeof r);
    r.x = x;
    r.n_x = 2;
    r.per_action = per;
    r.n_per_action = 1;
    CHECK_EQ_INT(sg_refine(c, &o, ws, sizeof ws, &r), SG_E_RANGE_DOMAIN);
    CHECK(sg_exec_size(1, 8, &o) <= sizeof ex_mem);
    CHECK_EQ_INT(sg_exec_init(ex_mem, sizeof ex_mem, 1, 8, &o, &ex), SG_OK);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_E_RANGE_DOMAIN);
    /* at the robot's top speed: refined within it */
    CHECK_EQ_INT(sg_chain_set_free(c, 14, 0.0, 2.0, 0), SG_OK);
    CHECK_EQ_INT(sg_refine(c, &o, ws, sizeof ws, &r), SG_OK);
    CHECK(x[1] >= 0.0 && x[1] <= 2.0);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
}

int main(void)
{
    test_catalogue();
    test_chain_errors();
    test_chain_boundaries();
    test_free_order_and_angles();
    test_free_order_random();
    test_model_attach();
    test_domains();
    test_builtin_domain_chain();
    return check_summary("test_chain");
}
