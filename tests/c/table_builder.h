/* Builds small model tables in memory for C tests (the Python exporter is the real writer):
 * version-1 tables (64-byte header), and their version-2 form (tb_to_v2: a 72-byte header
 * ending in the resolution). */
#ifndef SG_TEST_TABLE_BUILDER_H
#define SG_TEST_TABLE_BUILDER_H

#include <string.h>

#include "subgoal/model.h"

static void tb_u16(unsigned char *p, unsigned v) { p[0] = (unsigned char)v; p[1] = (unsigned char)(v >> 8); }
static void tb_u32(unsigned char *p, uint32_t v)
{
    int i;
    for (i = 0; i < 4; ++i)
        p[i] = (unsigned char)(v >> (8 * i));
}
static void tb_f64(unsigned char *p, double d)
{
    uint64_t u;
    int i;
    memcpy(&u, &d, 8);
    for (i = 0; i < 8; ++i)
        p[i] = (unsigned char)(u >> (8 * i));
}

/* Recomputes the CRC after a test has edited the bytes. */
static void tb_fix_crc(unsigned char *t, size_t size) { tb_u32(t + 12, sg_crc32(t + 16, size - 16)); }

/* Writes `name` (at most 32 bytes) into a table's NUL-padded name field and fixes the CRC. */
static inline void tb_set_name(unsigned char *t, size_t size, const char *name)
{
    size_t n = strlen(name);
    memset(t + 32, 0, 32);
    memcpy(t + 32, name, n < 32 ? n : 32);
    tb_fix_crc(t, size);
}

/* Writes the 64-byte version-1 header of a table of nf features, nn nodes and nl leaves
 * (clamped or not, type name `type`) after zeroing the whole table; returns its size. The
 * payload (clamp ranges, nodes, coefficients) starts at t + 64. */
static size_t tb_header(unsigned char *t, uint32_t nf, uint32_t nn, uint32_t nl, int clamp,
                        const char *type)
{
    const uint32_t nc = nl * (nf + 1u);
    const size_t size = 64u + (clamp ? 16u * nf : 0u) + 24u * nn + 8u * (size_t)nc;
    memset(t, 0, size);
    memcpy(t, "SGMT", 4);
    tb_u16(t + 4, 1);
    tb_u16(t + 6, clamp ? SG_MODEL_FLAG_CLAMP : 0u);
    tb_u32(t + 8, (uint32_t)size);
    tb_u32(t + 16, nf);
    tb_u32(t + 20, nn);
    tb_u32(t + 24, nl);
    tb_u32(t + 28, nc);
    memcpy(t + 32, type, strlen(type) < 32 ? strlen(type) : 31);
    return size;
}

/* The table used across the C tests: 2 features, clamp [0, 10] each, no type name (the tests
 * attach it to several two-feature types; sg_model_check_type checks it on its count alone),
 *   node0: x0 <= 5 ? node1 : node2
 *   node1: leaf 0: 1 + 2 x0 + 0 x1
 *   node2: x1 <= 3 ? node3 : node4
 *   node3: leaf 1: 10 - x0 + x1
 *   node4: leaf 2: 0.5 x1
 * Returns its size (the buffer needs 64 + 32 + 5*24 + 9*8 = 288 bytes). */
static size_t tb_small_table(unsigned char *t)
{
    const size_t nf = 2, nn = 5, nl = 3, nc = nl * (nf + 1);
    const size_t size = tb_header(t, nf, nn, nl, 1, "");
    unsigned char *p;
    static const double coef[9] = {1, 2, 0, 10, -1, 1, 0, 0, 0.5};
    static const int feat[5] = {0, -1, 1, -1, -1};
    static const uint32_t a[5] = {1, 0, 3, 1, 2}, b[5] = {2, 0, 4, 0, 0};
    static const double thr[5] = {5, 0, 3, 0, 0};
    size_t i;
    p = t + 64;
    for (i = 0; i < nf; ++i) {
        tb_f64(p, 0.0);
        tb_f64(p + 8, 10.0);
        p += 16;
    }
    for (i = 0; i < nn; ++i) {
        tb_u32(p, (uint32_t)feat[i]);
        tb_u32(p + 4, a[i]);
        tb_u32(p + 8, b[i]);
        tb_f64(p + 16, thr[i]);
        p += 24;
    }
    for (i = 0; i < nc; ++i) {
        tb_f64(p, coef[i]);
        p += 8;
    }
    tb_fix_crc(t, size);
    return size;
}

/* Turns a version-1 table of `size` bytes at t into version 2 with the given resolution, in
 * place: the payload moves 8 bytes up (the buffer needs size + 8 bytes). Returns the new size. */
static inline size_t tb_to_v2(unsigned char *t, size_t size, double resolution)
{
    memmove(t + 72, t + 64, size - 64);
    tb_f64(t + 64, resolution);
    tb_u16(t + 4, 2);
    tb_u32(t + 8, (uint32_t)(size + 8));
    tb_fix_crc(t, size + 8);
    return size + 8;
}

/* Offsets into the small table (version 1; add 8 for its version-2 form). */
#define TB_CLAMP 64
#define TB_NODE(i) (64 + 32 + 24 * (i))
#define TB_COEF(k) (64 + 32 + 24 * 5 + 8 * (k))

#endif
