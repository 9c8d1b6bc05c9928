/* libFuzzer target: any byte string given to sg_model_view must be rejected with a code or
 * yield a view that predicts without reading outside the buffer (ASan watches). */
#include <stdint.h>
#include <string.h>

#include "subgoal/subgoal.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sg_model m;
    sg_real x[SG_MODEL_MAX_FEATURES], y;
    uint32_t f;
    /* the fuzzer's buffer is exactly `size` bytes, so ASan catches any overread on it */
    if (sg_model_view(data, size, &m) != SG_OK)
        return 0;
    for (f = 0; f < m.n_features; ++f)
        x[f] = (sg_real)(f % 7) - 3.0 + (size % 5) * 0.25;
    if (sg_model_predict(&m, x, m.n_features, &y) != SG_OK)
        __builtin_trap();
    (void)y; /* huge coefficients may overflow; the chain reports that as a status */
    return 0;
}
