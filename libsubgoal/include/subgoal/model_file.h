/* subgoal/model_file.h: loading a model table from a file, for firmware with a file system.
 *
 * Not part of the core: these functions use the C library's stdio (fopen, fread), which the
 * core never references (`make check-heap` checks both). They live in their own archive,
 * libsubgoal_file.a, which `pkg-config --libs subgoal` lists before libsubgoal.a; a firmware
 * that never calls them links nothing of it. Without a file system, compile the table in as a
 * const array (`subgoal export-c`, docs/firmware.md) and call sg_model_view on it.
 *
 * The caller owns the buffer, and the view of sg_model_load_file points into it: the buffer
 * must outlive the model. No heap; one fread per call (plus one byte to detect a larger file). */
#ifndef SUBGOAL_MODEL_FILE_H
#define SUBGOAL_MODEL_FILE_H

#include "subgoal/base.h"
#include "subgoal/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Reads the whole file at `path` into buf[0 .. capacity) and sets *size to its length.
 * SG_E_FILE_OPEN if it cannot be opened (missing, not readable), SG_E_FILE_TOO_LARGE if it has
 * more than `capacity` bytes, SG_E_FILE_READ on a read error (also for a directory),
 * SG_E_NULL for a NULL argument. On an error *size is 0 and buf may hold part of the file. */
sg_status sg_model_read_file(const char *path, void *buf, size_t capacity, size_t *size);

/* sg_model_read_file, then sg_model_view on the bytes read: the file's codes, or the table's
 * own (SG_E_MODEL_*). On an error *model is zeroed. Check the table against its action type
 * with sg_model_check_type (subgoal/model.h) before use. */
sg_status sg_model_load_file(const char *path, void *buf, size_t capacity, sg_model *model);

#ifdef __cplusplus
}
#endif
#endif
