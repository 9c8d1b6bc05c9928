/* subgoal/model.h: flat model-tree tables (.sgmt), validated in place and evaluated without heap.
 *
 * A model tree predicts an action's duration from its features: internal nodes split on one
 * feature (x[f] <= threshold goes left), every leaf holds a linear model
 * intercept + sum_i coef[i] * x[i]. The byte format is documented in docs/model-format.md; the
 * same bytes are written by the Python exporter (harness/subgoal/core/model_format.py). */
#ifndef SUBGOAL_MODEL_H
#define SUBGOAL_MODEL_H

#include "subgoal/base.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SG_MODEL_MAGIC "SGMT"
#define SG_MODEL_FORMAT_VERSION 2u     /* the newest version this runtime reads (and documents) */
#define SG_MODEL_FORMAT_VERSION_MIN 1u /* the oldest version it still reads */
#define SG_MODEL_HEADER_BYTES 72u      /* header of version 2: version 1's 64 bytes + resolution */
#define SG_MODEL_HEADER_BYTES_V1 64u   /* header of version 1 */
#define SG_MODEL_NODE_BYTES 24u
#define SG_MODEL_NAME_BYTES 32u
#define SG_MODEL_FLAG_CLAMP 0x0001u /* payload starts with a [lo, hi] range per feature */
#define SG_MODEL_MAX_FEATURES 64u   /* bounds the stack scratch of prediction */
#define SG_MODEL_MAX_DEPTH 64u      /* bounds validation's stack and predict's time */

/* A validated view of a caller's buffer. It points into the buffer (no copy), so the buffer
 * must outlive the view; it may live in ROM. All fields are read-only for users. */
typedef struct sg_model {
    const unsigned char *bytes; /* the whole table */
    size_t size;                /* its length in bytes */
    uint32_t n_features;
    uint32_t n_nodes;
    uint32_t n_leaves;
    uint32_t flags;
    uint32_t depth;             /* longest root-to-leaf path, in nodes (bounds predict's time) */
    sg_real resolution;         /* seconds (>= 0, finite): the smallest difference of predicted
                                   durations the model can be trusted to resolve (the learner's
                                   validation MAE); 0 for version-1 tables. Refinement accepts a
                                   change only when it gains more than a fraction of it
                                   (subgoal/refine.h, accept_fraction) */
    const unsigned char *clamp; /* n_features x (lo, hi) doubles, or NULL */
    const unsigned char *nodes; /* n_nodes records of SG_MODEL_NODE_BYTES */
    const unsigned char *leaves;/* n_leaves x (1 + n_features) doubles */
    char name[SG_MODEL_NAME_BYTES + 1]; /* action type the table was learned for ("" if none) */
} sg_model;

/* Validates `bytes[0..size)` as a model table (format version 1 or 2) and fills `*model` with a
 * view of it. Returns a distinct code per fault (SG_E_MODEL_*); on error `*model` is zeroed. Runs in time
 * linear in the table's size; reads nothing outside the buffer. */
sg_status sg_model_view(const void *bytes, size_t size, sg_model *model);

/* Predicts one row: `features` holds `n_features` values (must equal model->n_features).
 * Features are clamped to the table's ranges when it has them. A non-finite feature gives
 * SG_E_NONFINITE_INPUT. */
sg_status sg_model_predict(const sg_model *model, const sg_real *features, size_t n_features,
                           sg_real *out);

/* Predicts `n_rows` rows; row r starts at rows + r * stride (stride >= n_features, in elements).
 * Stops at the first failing row and returns its status; `*n_done` (may be NULL) tells how many
 * predictions were written. */
sg_status sg_model_predict_batch(const sg_model *model, const sg_real *rows, size_t n_rows,
                                 size_t stride, sg_real *out, size_t *n_done);

/* The leaf a row falls into (0-based leaf index), after clamping. For tools and the optimiser. */
sg_status sg_model_leaf_of(const sg_model *model, const sg_real *features, size_t n_features,
                           uint32_t *leaf);

struct sg_action_type; /* subgoal/catalogue.h */

/* Checks that a validated table fits an action type, the rule every attachment of a model to an
 * action follows (sg_chain_add_action*, sg_chain_set_model, sg_chain_validate): SG_E_MODEL_TYPE
 * when the table names another type (model->name is not empty and differs from type->name),
 * else SG_E_FEATURE_COUNT when the feature counts differ, else SG_OK. A table with an empty name
 * (e.g. written by `subgoal fit-tree` without --name) is not bound to a type: it is checked on
 * its feature count alone. SG_E_NULL for a NULL argument, SG_E_ARGUMENT for a model that is not
 * a validated view (sg_model_view) or a type without a name. */
sg_status sg_model_check_type(const sg_model *model, const struct sg_action_type *type);

/* CRC-32 (IEEE 802.3, reflected, as zlib's crc32) of a byte range. */
uint32_t sg_crc32(const void *bytes, size_t size);

#ifdef __cplusplus
}
#endif
#endif
