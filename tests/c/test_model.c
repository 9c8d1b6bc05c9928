/* Model tables: validation faults (one per code), prediction, clamping, batch; format versions 1
 * and 2 (the resolution). */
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
    CHECK(strcmp(m.name, "goto_pose") == 0);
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

static void test_crc(void)
{
    /* the standard check value of CRC-32 */
    CHECK_EQ_INT(sg_crc32("123456789", 9), 0xCBF43926u);
}

static void test_strerror(void)
{
    int code;
    for (code = 0; code < SG_STATUS_END_; ++code)
        CHECK(sg_strerror((sg_status)code) != NULL);
    CHECK(strcmp(sg_status_name(SG_E_MODEL_CRC), "SG_E_MODEL_CRC") == 0);
    CHECK(strcmp(sg_strerror((sg_status)12345), "unknown status code") == 0);
}

int main(void)
{
    g_size = tb_small_table(g_table);
    test_faults();
    test_predict();
    test_versions();
    test_crc();
    test_strerror();
    return check_summary("test_model");
}
