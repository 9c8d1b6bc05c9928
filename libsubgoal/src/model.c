/* Validation and evaluation of flat model-tree tables (docs/model-format.md). */
#include "subgoal/model.h"

#include "subgoal/catalogue.h"

#include <math.h>
#include <string.h>

#include "bytes.h"

/* Header field offsets (docs/model-format.md); version 1 ends at 64, version 2 at 72. */
enum {
    OFF_MAGIC = 0,
    OFF_VERSION = 4,
    OFF_FLAGS = 6,
    OFF_TOTAL = 8,
    OFF_CRC = 12,
    OFF_NFEAT = 16,
    OFF_NNODES = 20,
    OFF_NLEAVES = 24,
    OFF_NCOEF = 28,
    OFF_NAME = 32,
    OFF_RESOLUTION = 64, /* version 2 only */
    CRC_START = 16
};

/* Node record offsets. */
enum { NODE_FEATURE = 0, NODE_A = 4, NODE_B = 8, NODE_RESERVED = 12, NODE_VALUE = 16 };

#define NODE_LEAF (-1)

uint32_t sg_crc32(const void *bytes, size_t size)
{
    /* Bitwise CRC-32: small code, no table; validation runs once per load. */
    const unsigned char *p = (const unsigned char *)bytes;
    uint32_t crc = 0xFFFFFFFFu;
    size_t i;
    int k;
    for (i = 0; i < size; ++i) {
        crc ^= p[i];
        for (k = 0; k < 8; ++k)
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return crc ^ 0xFFFFFFFFu;
}

static int all_finite(const unsigned char *p, uint64_t n_doubles)
{
    uint64_t i;
    for (i = 0; i < n_doubles; ++i)
        if (!isfinite(sg_rd_f64(p + 8u * i)))
            return 0;
    return 1;
}

/* Checks that nodes are a tree laid out in preorder: a depth-first walk from the root, left
 * child first, must visit node k as its k-th step. That proves every node is reached exactly
 * once, children come after parents, and there are no cycles, using a bounded stack only. */
static sg_status check_tree(const sg_model *m, uint32_t *depth_out)
{
    uint32_t stack[SG_MODEL_MAX_DEPTH];
    uint32_t depth_of[SG_MODEL_MAX_DEPTH];
    uint32_t top = 0, visited = 0, max_depth = 0;
    stack[top] = 0;
    depth_of[top] = 1;
    ++top;
    while (top > 0) {
        uint32_t i, d;
        const unsigned char *node;
        int32_t feature;
        --top;
        i = stack[top];
        d = depth_of[top];
        if (i != visited || i >= m->n_nodes)
            return SG_E_MODEL_CHILD;
        ++visited;
        if (d > max_depth)
            max_depth = d;
        node = m->nodes + (size_t)i * SG_MODEL_NODE_BYTES;
        feature = sg_rd_i32(node + NODE_FEATURE);
        if (sg_rd_u32(node + NODE_RESERVED) != 0u)
            return SG_E_MODEL_FLAGS;
        if (feature == NODE_LEAF) {
            if (sg_rd_u32(node + NODE_A) >= m->n_leaves)
                return SG_E_MODEL_LEAF;
            if (sg_rd_u32(node + NODE_B) != 0u || sg_rd_f64(node + NODE_VALUE) != 0.0)
                return SG_E_MODEL_FLAGS;
        } else {
            uint32_t left = sg_rd_u32(node + NODE_A), right = sg_rd_u32(node + NODE_B);
            if (feature < 0 || (uint32_t)feature >= m->n_features)
                return SG_E_MODEL_FEATURE;
            if (!isfinite(sg_rd_f64(node + NODE_VALUE)))
                return SG_E_MODEL_NONFINITE;
            if (left <= i || right <= i || left >= m->n_nodes || right >= m->n_nodes ||
                left == right)
                return SG_E_MODEL_CHILD;
            if (top + 2u > SG_MODEL_MAX_DEPTH)
                return SG_E_MODEL_DEPTH;
            /* push right first so the left subtree is walked first */
            stack[top] = right;
            depth_of[top] = d + 1u;
            ++top;
            stack[top] = left;
            depth_of[top] = d + 1u;
            ++top;
        }
    }
    if (visited != m->n_nodes)
        return SG_E_MODEL_CHILD;
    if (max_depth > SG_MODEL_MAX_DEPTH)
        return SG_E_MODEL_DEPTH;
    *depth_out = max_depth;
    return SG_OK;
}

/* The header: magic, version, flags, sizes, CRC, counts, and version 2's resolution. Fills the
 * counts, flags and resolution of *m; *header and *clamp_bytes receive the payload's layout. */
static sg_status read_header(const unsigned char *b, size_t size, sg_model *m, size_t *header,
                             uint64_t *clamp_bytes)
{
    uint32_t version, flags, total, n_coef;
    uint64_t expect;

    if (size < SG_MODEL_HEADER_BYTES_V1)
        return SG_E_MODEL_TRUNCATED;
    if (memcmp(b + OFF_MAGIC, SG_MODEL_MAGIC, 4) != 0)
        return SG_E_MODEL_MAGIC;
    version = sg_rd_u16(b + OFF_VERSION);
    if (version < SG_MODEL_FORMAT_VERSION_MIN || version > SG_MODEL_FORMAT_VERSION)
        return SG_E_MODEL_VERSION;
    *header = version == 1u ? SG_MODEL_HEADER_BYTES_V1 : SG_MODEL_HEADER_BYTES;
    if (size < *header)
        return SG_E_MODEL_TRUNCATED;
    flags = sg_rd_u16(b + OFF_FLAGS);
    if ((flags & ~(uint32_t)SG_MODEL_FLAG_CLAMP) != 0u)
        return SG_E_MODEL_FLAGS;
    total = sg_rd_u32(b + OFF_TOTAL);
    if ((uint64_t)size < (uint64_t)total)
        return SG_E_MODEL_TRUNCATED;
    if ((uint64_t)size != (uint64_t)total)
        return SG_E_MODEL_SIZE;

    m->flags = flags;
    m->n_features = sg_rd_u32(b + OFF_NFEAT);
    m->n_nodes = sg_rd_u32(b + OFF_NNODES);
    m->n_leaves = sg_rd_u32(b + OFF_NLEAVES);
    n_coef = sg_rd_u32(b + OFF_NCOEF);
    *clamp_bytes = (flags & SG_MODEL_FLAG_CLAMP) ? 16u * (uint64_t)m->n_features : 0u;
    expect = (uint64_t)*header + *clamp_bytes + (uint64_t)SG_MODEL_NODE_BYTES * m->n_nodes +
             8u * (uint64_t)n_coef;
    if (expect != (uint64_t)total ||
        (uint64_t)n_coef != (uint64_t)m->n_leaves * (1u + (uint64_t)m->n_features))
        return SG_E_MODEL_SIZE;
    if (sg_crc32(b + CRC_START, size - CRC_START) != sg_rd_u32(b + OFF_CRC))
        return SG_E_MODEL_CRC;
    if (m->n_features == 0u || m->n_nodes == 0u || m->n_leaves == 0u)
        return SG_E_MODEL_EMPTY;
    if (m->n_features > SG_MODEL_MAX_FEATURES)
        return SG_E_MODEL_FEATURE;
    m->resolution = version == 1u ? 0.0 : sg_rd_f64(b + OFF_RESOLUTION);
    if (!isfinite(m->resolution) || m->resolution < 0.0)
        return SG_E_MODEL_RESOLUTION;
    return SG_OK;
}

static sg_status view_table(const unsigned char *b, size_t size, sg_model *m)
{
    uint64_t clamp_bytes = 0;
    size_t k, header = 0;
    sg_status st = read_header(b, size, m, &header, &clamp_bytes);
    if (st != SG_OK)
        return st;

    m->bytes = b;
    m->size = size;
    m->clamp = clamp_bytes ? b + header : NULL;
    m->nodes = b + header + clamp_bytes;
    m->leaves = m->nodes + (size_t)SG_MODEL_NODE_BYTES * m->n_nodes;

    /* The name is NUL-padded; a name that fills all 32 bytes is allowed. */
    memcpy(m->name, b + OFF_NAME, SG_MODEL_NAME_BYTES);
    m->name[SG_MODEL_NAME_BYTES] = '\0';
    for (k = strlen(m->name); k < SG_MODEL_NAME_BYTES; ++k)
        if (b[OFF_NAME + k] != 0u)
            return SG_E_MODEL_FLAGS;

    if (m->clamp) {
        uint32_t f;
        if (!all_finite(m->clamp, 2u * (uint64_t)m->n_features))
            return SG_E_MODEL_NONFINITE;
        for (f = 0; f < m->n_features; ++f)
            if (sg_rd_f64(m->clamp + 16u * f) > sg_rd_f64(m->clamp + 16u * f + 8u))
                return SG_E_MODEL_CLAMP;
    }
    if (!all_finite(m->leaves, (uint64_t)m->n_leaves * (1u + (uint64_t)m->n_features)))
        return SG_E_MODEL_NONFINITE;
    return check_tree(m, &m->depth);
}

sg_status sg_model_view(const void *bytes, size_t size, sg_model *model)
{
    sg_status st;
    if (!model)
        return SG_E_NULL;
    memset(model, 0, sizeof *model);
    if (!bytes)
        return SG_E_NULL;
    st = view_table((const unsigned char *)bytes, size, model);
    if (st != SG_OK)
        memset(model, 0, sizeof *model);
    return st;
}

/* Copies (and clamps) a row into x; NULL-free, validated model assumed. */
static sg_status prepare_row(const sg_model *m, const sg_real *in, sg_real *x)
{
    uint32_t f;
    for (f = 0; f < m->n_features; ++f) {
        sg_real v = in[f];
        if (!isfinite(v))
            return SG_E_NONFINITE_INPUT;
        if (m->clamp) {
            sg_real lo = sg_rd_f64(m->clamp + 16u * f), hi = sg_rd_f64(m->clamp + 16u * f + 8u);
            v = v < lo ? lo : (v > hi ? hi : v);
        }
        x[f] = v;
    }
    return SG_OK;
}

/* Walks from the root to a leaf; returns the leaf's index. Bounded by the validated depth. */
static uint32_t find_leaf(const sg_model *m, const sg_real *x)
{
    const unsigned char *node = m->nodes;
    int32_t feature = sg_rd_i32(node + NODE_FEATURE);
    while (feature != NODE_LEAF) {
        uint32_t next = x[feature] <= sg_rd_f64(node + NODE_VALUE) ? sg_rd_u32(node + NODE_A)
                                                                     : sg_rd_u32(node + NODE_B);
        node = m->nodes + (size_t)next * SG_MODEL_NODE_BYTES;
        feature = sg_rd_i32(node + NODE_FEATURE);
    }
    return sg_rd_u32(node + NODE_A);
}

static sg_real eval_leaf(const sg_model *m, uint32_t leaf, const sg_real *x)
{
    const unsigned char *c = m->leaves + (size_t)leaf * 8u * (1u + m->n_features);
    sg_real y = sg_rd_f64(c);
    uint32_t f;
    for (f = 0; f < m->n_features; ++f)
        y += sg_rd_f64(c + 8u * (1u + f)) * x[f];
    return y;
}

static sg_status check_call(const sg_model *m, const void *p, const void *out, size_t n_features)
{
    if (!m || !p || !out)
        return SG_E_NULL;
    if (!m->nodes)
        return SG_E_ARGUMENT; /* not a validated view */
    if (n_features != m->n_features)
        return SG_E_FEATURE_COUNT;
    return SG_OK;
}

sg_status sg_model_predict(const sg_model *model, const sg_real *features, size_t n_features,
                           sg_real *out)
{
    sg_real x[SG_MODEL_MAX_FEATURES];
    sg_status st = check_call(model, features, out, n_features);
    if (st != SG_OK)
        return st;
    st = prepare_row(model, features, x);
    if (st != SG_OK)
        return st;
    *out = eval_leaf(model, find_leaf(model, x), x);
    return SG_OK;
}

sg_status sg_model_predict_batch(const sg_model *model, const sg_real *rows, size_t n_rows,
                                 size_t stride, sg_real *out, size_t *n_done)
{
    sg_real x[SG_MODEL_MAX_FEATURES];
    size_t r;
    sg_status st;
    if (n_done)
        *n_done = 0;
    st = check_call(model, rows, out, model ? model->n_features : 0u);
    if (st != SG_OK)
        return st;
    if (stride < model->n_features)
        return SG_E_ARGUMENT;
    for (r = 0; r < n_rows; ++r) {
        st = prepare_row(model, rows + r * stride, x);
        if (st != SG_OK)
            return st;
        out[r] = eval_leaf(model, find_leaf(model, x), x);
        if (n_done)
            *n_done = r + 1u;
    }
    return SG_OK;
}

sg_status sg_model_leaf_of(const sg_model *model, const sg_real *features, size_t n_features,
                           uint32_t *leaf)
{
    sg_real x[SG_MODEL_MAX_FEATURES];
    sg_status st = check_call(model, features, leaf, n_features);
    if (st != SG_OK)
        return st;
    st = prepare_row(model, features, x);
    if (st != SG_OK)
        return st;
    *leaf = find_leaf(model, x);
    return SG_OK;
}

sg_status sg_model_check_type(const sg_model *model, const sg_action_type *type)
{
    if (!model || !type)
        return SG_E_NULL;
    if (!model->nodes || !type->name)
        return SG_E_ARGUMENT; /* not a validated view, or not a type */
    /* the view's name is NUL-terminated within SG_MODEL_NAME_BYTES + 1 bytes */
    if (model->name[0] != '\0' && strcmp(model->name, type->name) != 0)
        return SG_E_MODEL_TYPE;
    return model->n_features == type->n_features ? SG_OK : SG_E_FEATURE_COUNT;
}
