/* libFuzzer target: any byte string given to sg_model_view must be rejected with a code or
 * yield a view that predicts without reading outside the buffer (ASan watches).
 *
 * Built twice (tests/build.mk): as is (fuzz_model), and with -DFUZZ_FIX_CRC (fuzz_model_crc),
 * which first writes the CRC-32 of bytes [16, size) into the header, so that nearly every input
 * gets past the checksum into the structural validation (children, features, leaves, depth,
 * clamps) and prediction (issue 11: the plain target stops at the CRC check). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "subgoal/subgoal.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void predict_some(const sg_model *m, size_t size)
{
    sg_real x[SG_MODEL_MAX_FEATURES], rows[2 * SG_MODEL_MAX_FEATURES], y, out[2];
    uint32_t f, leaf = 0;
    size_t done = 0;
    for (f = 0; f < m->n_features; ++f) {
        x[f] = (sg_real)(f % 7) - 3.0 + (size % 5) * 0.25;
        rows[f] = -x[f];
        rows[m->n_features + f] = 1e300 * x[f];
    }
    if (sg_model_predict(m, x, m->n_features, &y) != SG_OK)
        __builtin_trap();
    (void)y; /* huge coefficients may overflow; the chain reports that as a status */
    if (sg_model_leaf_of(m, x, m->n_features, &leaf) != SG_OK || leaf >= m->n_leaves)
        __builtin_trap();
    if (sg_model_predict_batch(m, rows, 2, m->n_features, out, &done) != SG_OK || done != 2)
        __builtin_trap();
    x[0] = NAN;
    if (sg_model_predict(m, x, m->n_features, &y) != SG_E_NONFINITE_INPUT)
        __builtin_trap();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sg_model m;
#ifdef FUZZ_FIX_CRC
    /* a copy of exactly `size` bytes (ASan still catches any overread) with the CRC fixed */
    uint8_t *copy = (uint8_t *)malloc(size ? size : 1u);
    sg_status st;
    if (!copy)
        return 0;
    if (size)
        memcpy(copy, data, size);
    if (size >= 16u) {
        uint32_t crc = sg_crc32(copy + 16, size - 16u);
        copy[12] = (uint8_t)crc;
        copy[13] = (uint8_t)(crc >> 8);
        copy[14] = (uint8_t)(crc >> 16);
        copy[15] = (uint8_t)(crc >> 24);
    }
    st = sg_model_view(copy, size, &m);
    if (st == SG_E_MODEL_CRC)
        __builtin_trap(); /* the CRC is right by construction */
    if (st == SG_OK)
        predict_some(&m, size);
    free(copy);
#else
    /* the fuzzer's buffer is exactly `size` bytes, so ASan catches any overread on it */
    if (sg_model_view(data, size, &m) != SG_OK)
        return 0;
    predict_some(&m, size);
#endif
    return 0;
}
