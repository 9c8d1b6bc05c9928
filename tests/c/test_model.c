/* Model tables: validation faults (one per code), prediction, clamping, batch; format versions 1
 * and 2 (the resolution); the walk exactly at split thresholds and clamp bounds; the limits
 * (depth, feature count, point clamps); every status code's name and text. */
#include <string.h>

#include "check.h"
#include "subgoal/subgoal.h"
#include "table_builder.h"

static unsigned char g_table[512];
static size_t g_size;

/* Applies an edit to a fresh copy of the small table and returns sg_model_view's status. */
typedef void (*edit_fn)(unsigned char *t, size_t *size);

static sg_status view_edited(edit_fn edit, int fix_crc)
{
    unsigned char t[512];
    size_t size = tb_small_table(t);
    sg_model m;
    edit(t, &size);
    if (fix_crc)
        tb_fix_crc(t, size);
    return sg_model_view(t, size, &m);
}

static void e_magic(unsigned char *t, size_t *s) { (void)s; t[0] = 'X'; }
static void e_version(unsigned char *t, size_t *s) { (void)s; tb_u16(t + 4, 3); }
static void e_version0(unsigned char *t, size_t *s) { (void)s; tb_u16(t + 4, 0); }
/* version 2: a version-1 table relabelled as 2 lacks the resolution, so its counts do not add
 * up; the proper version-2 form with a bad resolution; a version-2 header cut short */
static void e_v2_relabelled(unsigned char *t, size_t *s) { (void)s; tb_u16(t + 4, 2); }
static void e_v2_negative(unsigned char *t, size_t *s) { *s = tb_to_v2(t, *s, -0.25); }
static void e_v2_nan(unsigned char *t, size_t *s) { *s = tb_to_v2(t, *s, NAN); }
static void e_v2_inf(unsigned char *t, size_t *s) { *s = tb_to_v2(t, *s, INFINITY); }
static void e_v2_short(unsigned char *t, size_t *s)
{
    *s = tb_to_v2(t, *s, 0.5);
    *s = 68; /* more than version 1's header, less than version 2's */
}
static void e_v2_crc(unsigned char *t, size_t *s)
{ /* the resolution is covered by the CRC */
    *s = tb_to_v2(t, *s, 0.5);
    tb_f64(t + 64, 0.75);
}
static void e_flags(unsigned char *t, size_t *s) { (void)s; tb_u16(t + 6, 0x0003); }
static void e_trunc_header(unsigned char *t, size_t *s) { (void)t; *s = 40; }
static void e_trunc_body(unsigned char *t, size_t *s) { (void)t; *s -= 8; }
static void e_size_extra(unsigned char *t, size_t *s) { (void)t; *s += 8; }
static void e_size_counts(unsigned char *t, size_t *s) { (void)s; tb_u32(t + 24, 4); }
static void e_crc(unsigned char *t, size_t *s) { (void)s; t[TB_COEF(0)] ^= 0x01; }
static void e_child_back(unsigned char *t, size_t *s) { (void)s; tb_u32(t + TB_NODE(2) + 4, 1); }
static void e_child_range(unsigned char *t, size_t *s) { (void)s; tb_u32(t + TB_NODE(2) + 8, 9); }
static void e_child_order(unsigned char *t, size_t *s)
{ /* swap node 0's children: still in range and after the parent, but not preorder */
    (void)s;
    tb_u32(t + TB_NODE(0) + 4, 2);
    tb_u32(t + TB_NODE(0) + 8, 1);
}
static void e_feature(unsigned char *t, size_t *s) { (void)s; tb_u32(t + TB_NODE(0), 2); }
static void e_nonfinite_thr(unsigned char *t, size_t *s) { (void)s; tb_f64(t + TB_NODE(2) + 16, NAN); }
static void e_nonfinite_coef(unsigned char *t, size_t *s) { (void)s; tb_f64(t + TB_COEF(4), INFINITY); }
static void e_nonfinite_clamp(unsigned char *t, size_t *s) { (void)s; tb_f64(t + TB_CLAMP + 8, -INFINITY); }
static void e_leaf(unsigned char *t, size_t *s) { (void)s; tb_u32(t + TB_NODE(4) + 4, 3); }
static void e_clamp(unsigned char *t, size_t *s) { (void)s; tb_f64(t + TB_CLAMP, 11.0); }
static void e_reserved(unsigned char *t, size_t *s) { (void)s; tb_u32(t + TB_NODE(1) + 12, 7); }
static void e_name(unsigned char *t, size_t *s) { (void)s; t[32 + 20] = 'z'; }
static void e_empty(unsigned char *t, size_t *s)
{ /* a table with zero features and zero leaves, consistent sizes */
    tb_u16(t + 6, 0);
    tb_u32(t + 16, 0);
    tb_u32(t + 20, 0);
    tb_u32(t + 24, 0);
    tb_u32(t + 28, 0);
    tb_u32(t + 8, 64);
    *s = 64;
}

static void test_faults(void)
{
    CHECK_EQ_INT(view_edited(e_magic, 1), SG_E_MODEL_MAGIC);
    CHECK_EQ_INT(view_edited(e_version, 1), SG_E_MODEL_VERSION);
    CHECK_EQ_INT(view_edited(e_version0, 1), SG_E_MODEL_VERSION);
    CHECK_EQ_INT(view_edited(e_v2_relabelled, 1), SG_E_MODEL_SIZE);
    CHECK_EQ_INT(view_edited(e_v2_negative, 0), SG_E_MODEL_RESOLUTION);
    CHECK_EQ_INT(view_edited(e_v2_nan, 0), SG_E_MODEL_RESOLUTION);
    CHECK_EQ_INT(view_edited(e_v2_inf, 0), SG_E_MODEL_RESOLUTION);
    CHECK_EQ_INT(view_edited(e_v2_short, 0), SG_E_MODEL_TRUNCATED);
    CHECK_EQ_INT(view_edited(e_v2_crc, 0), SG_E_MODEL_CRC);
    CHECK_EQ_INT(view_edited(e_flags, 1), SG_E_MODEL_FLAGS);
    CHECK_EQ_INT(view_edited(e_trunc_header, 0), SG_E_MODEL_TRUNCATED);
    CHECK_EQ_INT(view_edited(e_trunc_body, 0), SG_E_MODEL_TRUNCATED);
    CHECK_EQ_INT(view_edited(e_size_extra, 0), SG_E_MODEL_SIZE);
    CHECK_EQ_INT(view_edited(e_size_counts, 1), SG_E_MODEL_SIZE);
    CHECK_EQ_INT(view_edited(e_crc, 0), SG_E_MODEL_CRC);
    CHECK_EQ_INT(view_edited(e_child_back, 1), SG_E_MODEL_CHILD);
    CHECK_EQ_INT(view_edited(e_child_range, 1), SG_E_MODEL_CHILD);
    CHECK_EQ_INT(view_edited(e_child_order, 1), SG_E_MODEL_CHILD);
    CHECK_EQ_INT(view_edited(e_feature, 1), SG_E_MODEL_FEATURE);
    CHECK_EQ_INT(view_edited(e_nonfinite_thr, 1), SG_E_MODEL_NONFINITE);
    CHECK_EQ_INT(view_edited(e_nonfinite_coef, 1), SG_E_MODEL_NONFINITE);
    CHECK_EQ_INT(view_edited(e_nonfinite_clamp, 1), SG_E_MODEL_NONFINITE);
    CHECK_EQ_INT(view_edited(e_leaf, 1), SG_E_MODEL_LEAF);
    CHECK_EQ_INT(view_edited(e_clamp, 1), SG_E_MODEL_CLAMP);
    CHECK_EQ_INT(view_edited(e_reserved, 1), SG_E_MODEL_FLAGS);
    CHECK_EQ_INT(view_edited(e_name, 1), SG_E_MODEL_FLAGS);
    CHECK_EQ_INT(view_edited(e_empty, 1), SG_E_MODEL_EMPTY);
    {
        sg_model m;
        CHECK_EQ_INT(sg_model_view(NULL, 10, &m), SG_E_NULL);
        CHECK_EQ_INT(sg_model_view(g_table, g_size, NULL), SG_E_NULL);
    }
}

static void test_predict(void)
{
    sg_model m;
    sg_real y = 0, out[4];
    uint32_t leaf = 99;
    size_t done = 0;
    const sg_real rows[8] = {2, 1, 7, 2, 7, 5, -3, 20}; /* the last row is clamped to (0, 10) */
    CHECK_EQ_INT(sg_model_view(g_table, g_size, &m), SG_OK);
    CHECK_EQ_INT(m.n_features, 2);
    CHECK_EQ_INT(m.n_leaves, 3);
    CHECK_EQ_INT(m.depth, 3);
    CHECK(strcmp(m.name, "") == 0);
    CHECK_EQ_INT(sg_model_predict(&m, rows, 2, &y), SG_OK);
    CHECK_NEAR(y, 5.0, 0.0);
    CHECK_EQ_INT(sg_model_predict(&m, rows + 2, 2, &y), SG_OK);
    CHECK_NEAR(y, 5.0, 0.0);
    CHECK_EQ_INT(sg_model_leaf_of(&m, rows + 4, 2, &leaf), SG_OK);
    CHECK_EQ_INT(leaf, 2);
    CHECK_EQ_INT(sg_model_predict_batch(&m, rows, 4, 2, out, &done), SG_OK);
    CHECK_EQ_INT(done, 4);
    CHECK_NEAR(out[2], 2.5, 0.0);
    CHECK_NEAR(out[3], 1.0, 0.0); /* x0 clamped to 0: leaf 0, 1 + 0 */
    {
        const sg_real bad[2] = {1.0, NAN};
        CHECK_EQ_INT(sg_model_predict(&m, bad, 2, &y), SG_E_NONFINITE_INPUT);
        CHECK_EQ_INT(sg_model_predict(&m, rows, 3, &y), SG_E_FEATURE_COUNT);
        CHECK_EQ_INT(sg_model_predict_batch(&m, rows, 4, 1, out, &done), SG_E_ARGUMENT);
    }
}

/* Version 2: the same tree with a resolution in the header; version 1 reads as resolution 0;
 * predictions agree bit for bit. */
static void test_versions(void)
{
    unsigned char t2[512];
    sg_model m1, m2;
    sg_real y1 = 0, y2 = 0;
    const sg_real row[2] = {7.0, 2.0};
    size_t size = tb_small_table(t2);
    CHECK_EQ_INT(sg_model_view(g_table, g_size, &m1), SG_OK);
    CHECK(m1.resolution == 0.0);
    size = tb_to_v2(t2, size, 0.125);
    CHECK_EQ_INT(size, g_size + 8u);
    CHECK_EQ_INT(sg_model_view(t2, size, &m2), SG_OK);
    CHECK(m2.resolution == 0.125);
    CHECK_EQ_INT(m2.n_leaves, 3);
    CHECK_EQ_INT(m2.depth, m1.depth);
    CHECK(m2.clamp == t2 + 72 && m2.nodes == t2 + 72 + 32);
    CHECK_EQ_INT(sg_model_predict(&m1, row, 2, &y1), SG_OK);
    CHECK_EQ_INT(sg_model_predict(&m2, row, 2, &y2), SG_OK);
    CHECK(y1 == y2 && y1 == 5.0);
    /* a resolution of 0 is valid in version 2 too */
    size = tb_small_table(t2);
    size = tb_to_v2(t2, size, 0.0);
    CHECK_EQ_INT(sg_model_view(t2, size, &m2), SG_OK);
    CHECK(m2.resolution == 0.0);
    CHECK(strcmp(sg_status_name(SG_E_MODEL_RESOLUTION), "SG_E_MODEL_RESOLUTION") == 0);
    CHECK(strcmp(sg_strerror(SG_E_MODEL_RESOLUTION), "unknown status code") != 0);
}

/* The walk exactly at a split threshold: "x <= t" goes left (docs/model-format.md), the next
 * double above t goes right, on both levels of the small table; and the clamp bounds
 * themselves. leaf_of, predict and predict_batch agree. */
static void test_threshold_ties(void)
{
    sg_model m;
    struct {
        double x0, x1;
        uint32_t leaf;
        double y;
    } cases[8];
    const double up5 = nextafter(5.0, INFINITY), up3 = nextafter(3.0, INFINITY);
    sg_real rows[16], out[8], y;
    size_t i, done = 0;
    uint32_t leaf;
    /* node0: x0 <= 5 ? leaf 0 (1 + 2 x0) : node2; node2: x1 <= 3 ? leaf 1 (10 - x0 + x1)
     * : leaf 2 (0.5 x1); both features clamped to [0, 10] */
    cases[0].x0 = 5.0, cases[0].x1 = 7.0, cases[0].leaf = 0, cases[0].y = 11.0;
    cases[1].x0 = up5, cases[1].x1 = 3.0, cases[1].leaf = 1, cases[1].y = 10.0 - up5 + 3.0;
    cases[2].x0 = up5, cases[2].x1 = up3, cases[2].leaf = 2, cases[2].y = 0.5 * up3;
    cases[3].x0 = nextafter(5.0, 0.0), cases[3].x1 = 9.0, cases[3].leaf = 0;
    cases[3].y = 1.0 + 2.0 * nextafter(5.0, 0.0);
    cases[4].x0 = 10.0, cases[4].x1 = 3.0, cases[4].leaf = 1, cases[4].y = 3.0; /* clamp hi */
    cases[5].x0 = 10.5, cases[5].x1 = 10.0, cases[5].leaf = 2, cases[5].y = 5.0; /* clamped */
    cases[6].x0 = 0.0, cases[6].x1 = 0.0, cases[6].leaf = 0, cases[6].y = 1.0;   /* clamp lo */
    cases[7].x0 = -1e300, cases[7].x1 = 12.0, cases[7].leaf = 0, cases[7].y = 1.0;
    CHECK_EQ_INT(sg_model_view(g_table, g_size, &m), SG_OK);
    for (i = 0; i < 8; ++i) {
        const sg_real row[2] = {cases[i].x0, cases[i].x1};
        rows[2 * i] = row[0];
        rows[2 * i + 1] = row[1];
        CHECK_EQ_INT(sg_model_leaf_of(&m, row, 2, &leaf), SG_OK);
        CHECK_EQ_INT(leaf, cases[i].leaf);
        CHECK_EQ_INT(sg_model_predict(&m, row, 2, &y), SG_OK);
        CHECK_NEAR(y, cases[i].y, 0.0);
    }
    CHECK_EQ_INT(sg_model_predict_batch(&m, rows, 8, 2, out, &done), SG_OK);
    CHECK_EQ_INT(done, 8);
    for (i = 0; i < 8; ++i)
        CHECK_NEAR(out[i], cases[i].y, 0.0);
}

/* --- tables of any shape: a chain of splits, many features, point clamps ----------------- */

static unsigned char g_big[8192];

/* A version-1 table without clamping (or, with clamp_lo/clamp_hi, every feature clamped to that
 * range) whose tree is a chain of n_splits splits on feature 0 at thresholds 0, 1, 2, ...: split
 * k's left child is leaf k, its right child split k + 1, the last right child leaf n_splits.
 * Leaf k predicts k + sum of the features. Returns the size, 0 if it does not fit. */
static size_t chain_table(uint32_t n_features, uint32_t n_splits, int clamp, double clamp_lo,
                          double clamp_hi)
{
    const uint32_t nn = 2u * n_splits + 1u, nl = n_splits + 1u, nc = nl * (n_features + 1u);
    const size_t size = 64 + (clamp ? 16u * n_features : 0u) + 24u * nn + 8u * nc;
    unsigned char *p, *t = g_big;
    uint32_t i, k;
    if (size > sizeof g_big)
        return 0;
    tb_header(t, n_features, nn, nl, clamp, "chain");
    p = t + 64;
    for (i = 0; clamp && i < n_features; ++i, p += 16) {
        tb_f64(p, clamp_lo);
        tb_f64(p + 8, clamp_hi);
    }
    /* preorder: split 0, leaf 0, split 1, leaf 1, ..., split n-1, leaf n-1, leaf n */
    for (k = 0; k < n_splits; ++k) {
        unsigned char *split = p + 24u * (2u * k), *leaf = p + 24u * (2u * k + 1u);
        tb_u32(split, 0);
        tb_u32(split + 4, 2u * k + 1u);
        tb_u32(split + 8, 2u * k + 2u);
        tb_f64(split + 16, (double)k);
        tb_u32(leaf, (uint32_t)-1);
        tb_u32(leaf + 4, k);
    }
    tb_u32(p + 24u * (2u * n_splits), (uint32_t)-1);
    tb_u32(p + 24u * (2u * n_splits) + 4, n_splits);
    p += 24u * nn;
    for (k = 0; k < nl; ++k) {
        tb_f64(p, (double)k);
        p += 8;
        for (i = 0; i < n_features; ++i, p += 8)
            tb_f64(p, 1.0);
    }
    tb_fix_crc(t, size);
    return size;
}

static void test_limits(void)
{
    sg_model m;
    sg_real x[SG_MODEL_MAX_FEATURES + 1], y = 0;
    size_t size, i;
    uint32_t leaf = 99;
    for (i = 0; i <= SG_MODEL_MAX_FEATURES; ++i)
        x[i] = 0.0;
    /* a chain of SG_MODEL_MAX_DEPTH - 1 splits is exactly SG_MODEL_MAX_DEPTH deep: valid; one
     * split more is too deep */
    size = chain_table(1, SG_MODEL_MAX_DEPTH - 1u, 0, 0.0, 0.0);
    CHECK(size > 0);
    CHECK_EQ_INT(sg_model_view(g_big, size, &m), SG_OK);
    CHECK_EQ_INT(m.depth, SG_MODEL_MAX_DEPTH);
    x[0] = 1e9; /* right at every split: the deepest leaf */
    CHECK_EQ_INT(sg_model_leaf_of(&m, x, 1, &leaf), SG_OK);
    CHECK_EQ_INT(leaf, SG_MODEL_MAX_DEPTH - 1u);
    x[0] = 7.0; /* exactly at split 7's threshold: its left leaf */
    CHECK_EQ_INT(sg_model_leaf_of(&m, x, 1, &leaf), SG_OK);
    CHECK_EQ_INT(leaf, 7);
    CHECK_EQ_INT(sg_model_predict(&m, x, 1, &y), SG_OK);
    CHECK_NEAR(y, 14.0, 0.0);
    size = chain_table(1, SG_MODEL_MAX_DEPTH, 0, 0.0, 0.0);
    CHECK_EQ_INT(sg_model_view(g_big, size, &m), SG_E_MODEL_DEPTH);
    /* SG_MODEL_MAX_FEATURES features are allowed, one more is not */
    size = chain_table(SG_MODEL_MAX_FEATURES, 1, 0, 0.0, 0.0);
    CHECK_EQ_INT(sg_model_view(g_big, size, &m), SG_OK);
    CHECK_EQ_INT(m.n_features, SG_MODEL_MAX_FEATURES);
    x[0] = 0.0;
    x[SG_MODEL_MAX_FEATURES - 1] = 2.5;
    CHECK_EQ_INT(sg_model_predict(&m, x, SG_MODEL_MAX_FEATURES, &y), SG_OK);
    CHECK_NEAR(y, 2.5, 0.0); /* leaf 0: 0 + sum */
    size = chain_table(SG_MODEL_MAX_FEATURES + 1u, 1, 0, 0.0, 0.0);
    CHECK_EQ_INT(sg_model_view(g_big, size, &m), SG_E_MODEL_FEATURE);
    /* a clamp range of one point (lo == hi) is valid and pins the feature */
    size = chain_table(2, 3, 1, 1.5, 1.5);
    CHECK_EQ_INT(sg_model_view(g_big, size, &m), SG_OK);
    x[0] = -4.0;
    x[1] = 9.0;
    CHECK_EQ_INT(sg_model_leaf_of(&m, x, 2, &leaf), SG_OK);
    CHECK_EQ_INT(leaf, 2); /* 1.5 > 0, > 1, <= 2 */
    CHECK_EQ_INT(sg_model_predict(&m, x, 2, &y), SG_OK);
    CHECK_NEAR(y, 2.0 + 3.0, 0.0);
    size = chain_table(2, 3, 1, 1.5, nextafter(1.5, 0.0));
    CHECK_EQ_INT(sg_model_view(g_big, size, &m), SG_E_MODEL_CLAMP);
}

static void test_crc(void)
{
    /* the standard check value of CRC-32, and the empty input */
    CHECK_EQ_INT(sg_crc32("123456789", 9), 0xCBF43926u);
    CHECK_EQ_INT(sg_crc32("", 0), 0u);
    CHECK_EQ_INT(sg_crc32("a", 1), 0xE8B7BE43u);
}

/* g_table renamed to `name` (at most 32 bytes, NUL-padded) with a fresh CRC, viewed into *m. */
static void renamed(const char *name, unsigned char *t, sg_model *m)
{
    memcpy(t, g_table, g_size);
    tb_set_name(t, g_size, name);
    CHECK_EQ_INT(sg_model_view(t, g_size, m), SG_OK);
}

/* sg_model_check_type: a name that differs is SG_E_MODEL_TYPE (checked before the count), an
 * equal name with another count SG_E_FEATURE_COUNT, an empty name is checked on the count. */
static void test_check_type(void)
{
    static unsigned char t[512];
    static const sg_param_info rows[2] = {
        {"a", "", SG_ROLE_SETTING, SG_VAR_NONE, 0, SG_DEFAULT_VALUE, 0, -1, 1},
        {"b", "", SG_ROLE_SETTING, SG_VAR_NONE, 0, SG_DEFAULT_VALUE, 0, -1, 1}};
    static const char *const fnames[2] = {"a", "b"};
    /* a two-feature type whose name takes all SG_TYPE_NAME_MAX = 31 characters */
    static const sg_action_type long_type = {"abcdefghijklmnopqrstuvwxyz01234", 2, rows, 2,
                                             fnames, sg_direct_features, NULL, NULL};
    sg_model m, zero;
    const sg_action_type *d2 = sg_direct_type(2), *d3 = sg_direct_type(3);
    /* empty name: the count alone */
    CHECK_EQ_INT(sg_model_view(g_table, g_size, &m), SG_OK);
    CHECK_EQ_INT(sg_model_check_type(&m, d2), SG_OK);
    CHECK_EQ_INT(sg_model_check_type(&m, &long_type), SG_OK);
    CHECK_EQ_INT(sg_model_check_type(&m, d3), SG_E_FEATURE_COUNT);
    CHECK_EQ_INT(sg_model_check_type(&m, &sg_type_goto_pose), SG_E_FEATURE_COUNT);
    /* the type's own name */
    renamed("direct2", t, &m);
    CHECK(strcmp(m.name, "direct2") == 0);
    CHECK_EQ_INT(sg_model_check_type(&m, d2), SG_OK);
    /* another name: the name is checked first, whatever the counts */
    CHECK_EQ_INT(sg_model_check_type(&m, d3), SG_E_MODEL_TYPE);
    CHECK_EQ_INT(sg_model_check_type(&m, &long_type), SG_E_MODEL_TYPE);
    renamed("goto_pose", t, &m);
    CHECK_EQ_INT(sg_model_check_type(&m, &sg_type_dribble_ball), SG_E_MODEL_TYPE);
    CHECK_EQ_INT(sg_model_check_type(&m, &sg_type_goto_pose), SG_E_FEATURE_COUNT);
    /* near misses: a prefix, an extension, another case */
    renamed("direct", t, &m);
    CHECK_EQ_INT(sg_model_check_type(&m, d2), SG_E_MODEL_TYPE);
    renamed("direct22", t, &m);
    CHECK_EQ_INT(sg_model_check_type(&m, d2), SG_E_MODEL_TYPE);
    renamed("Direct2", t, &m);
    CHECK_EQ_INT(sg_model_check_type(&m, d2), SG_E_MODEL_TYPE);
    /* 31 characters: equal; 32 (the whole field, no NUL in the table) can name no type */
    renamed("abcdefghijklmnopqrstuvwxyz01234", t, &m);
    CHECK_EQ_INT(sg_model_check_type(&m, &long_type), SG_OK);
    renamed("abcdefghijklmnopqrstuvwxyz012345", t, &m);
    CHECK_EQ_INT((int)strlen(m.name), 32);
    CHECK_EQ_INT(sg_model_check_type(&m, &long_type), SG_E_MODEL_TYPE);
    /* arguments */
    CHECK_EQ_INT(sg_model_check_type(NULL, d2), SG_E_NULL);
    CHECK_EQ_INT(sg_model_check_type(&m, NULL), SG_E_NULL);
    memset(&zero, 0, sizeof zero); /* what a failed sg_model_view leaves */
    CHECK_EQ_INT(sg_model_check_type(&zero, d2), SG_E_ARGUMENT);
}

/* Every status code of subgoal/base.h, as spelled there. */
#define CODE(c) {c, #c}
static const struct {
    sg_status code;
    const char *name;
} k_codes[] = {
    CODE(SG_OK), CODE(SG_E_NULL), CODE(SG_E_ARGUMENT), CODE(SG_E_WORKSPACE),
    CODE(SG_E_ALIGNMENT), CODE(SG_E_CAPACITY), CODE(SG_E_NONFINITE_INPUT),
    CODE(SG_E_MODEL_MAGIC), CODE(SG_E_MODEL_VERSION), CODE(SG_E_MODEL_TRUNCATED),
    CODE(SG_E_MODEL_SIZE), CODE(SG_E_MODEL_CRC), CODE(SG_E_MODEL_CHILD), CODE(SG_E_MODEL_FEATURE),
    CODE(SG_E_MODEL_NONFINITE), CODE(SG_E_MODEL_LEAF), CODE(SG_E_MODEL_CLAMP),
    CODE(SG_E_MODEL_EMPTY), CODE(SG_E_MODEL_FLAGS), CODE(SG_E_MODEL_DEPTH),
    CODE(SG_E_MODEL_RESOLUTION), CODE(SG_E_UNKNOWN_ACTION), CODE(SG_E_DUPLICATE),
    CODE(SG_E_NO_MODEL), CODE(SG_E_FEATURE_COUNT), CODE(SG_E_RANGE_INVERTED),
    CODE(SG_E_RANGE_EMPTY), CODE(SG_E_UNDEFINED_ID), CODE(SG_E_PARAM_COUNT), CODE(SG_E_BAD_TYPE),
    CODE(SG_E_FEATURES), CODE(SG_E_MODEL_NONFINITE_OUT), CODE(SG_E_FREE_COUNT),
    CODE(SG_E_MODEL_TYPE), CODE(SG_E_RANGE_DOMAIN), CODE(SG_E_BUDGET),
    CODE(SG_E_INFEASIBLE), CODE(SG_E_NOT_CONVERGED), CODE(SG_E_STRUCTURE), CODE(SG_E_MSG_DECODE),
    CODE(SG_E_MSG_VERSION), CODE(SG_E_MSG_INVALID), CODE(SG_E_MSG_CAPACITY), CODE(SG_E_MSG_NAME),
    CODE(SG_E_MSG_ENUM), CODE(SG_E_MSG_BUFFER), CODE(SG_E_MSG_TYPE), CODE(SG_E_MSG_STALE),
    CODE(SG_E_EXEC_PHASE), CODE(SG_E_EXEC_STEP), CODE(SG_E_EXEC_DURATION),
    CODE(SG_E_EXEC_NONFINITE_SUM), CODE(SG_E_EXEC_STATE), CODE(SG_E_FILE_OPEN),
    CODE(SG_E_FILE_TOO_LARGE), CODE(SG_E_FILE_READ)};
#undef CODE
#define N_CODES (sizeof k_codes / sizeof k_codes[0])

/* Every code has its own name (the enumerator's spelling) and its own text; codes that do not
 * exist say so (sg_strerror's "unknown status code", sg_status_name's "SG_E_UNKNOWN"). */
static void test_strerror(void)
{
    const char *const unknown = "unknown status code";
    size_t i, j;
    int code, listed = 0;
    for (i = 0; i < N_CODES; ++i) {
        const char *name = sg_status_name(k_codes[i].code), *text = sg_strerror(k_codes[i].code);
        if (strcmp(name, k_codes[i].name) != 0)
            fprintf(stderr, "status %d: name %s, not %s\n", (int)k_codes[i].code, name,
                    k_codes[i].name);
        CHECK(strcmp(name, k_codes[i].name) == 0);
        CHECK(strcmp(text, unknown) != 0 && strlen(text) > 5 && strcmp(text, name) != 0);
        for (j = 0; j < i; ++j) {
            CHECK(k_codes[j].code != k_codes[i].code);
            CHECK(strcmp(sg_strerror(k_codes[j].code), text) != 0);
        }
    }
    CHECK_EQ_INT(k_codes[N_CODES - 1].code + 1, SG_STATUS_END_); /* the list is complete */
    for (code = -3; code < SG_STATUS_END_ + 3; ++code) {
        int known = 0;
        for (i = 0; i < N_CODES; ++i)
            known |= (int)k_codes[i].code == code;
        listed += known;
        if (!known) {
            CHECK(strcmp(sg_strerror((sg_status)code), unknown) == 0);
            CHECK(strcmp(sg_status_name((sg_status)code), "SG_E_UNKNOWN") == 0);
        }
    }
    CHECK_EQ_INT(listed, (int)N_CODES);
    CHECK(strcmp(sg_strerror((sg_status)12345), unknown) == 0);
    CHECK(strcmp(sg_status_name((sg_status)12345), "SG_E_UNKNOWN") == 0);
}

int main(void)
{
    g_size = tb_small_table(g_table);
    test_faults();
    test_predict();
    test_versions();
    test_threshold_ties();
    test_limits();
    test_crc();
    test_check_type();
    test_strerror();
    return check_summary("test_model");
}
