/* Model tables from files (subgoal/model_file.h): the one part of libsubgoal that uses stdio,
 * built into its own archive so the core stays free of it. */
#include "subgoal/model_file.h"

#include <stdio.h>
#include <string.h>

sg_status sg_model_read_file(const char *path, void *buf, size_t capacity, size_t *size)
{
    FILE *f;
    size_t n;
    int failed, extra = EOF;
    if (size)
        *size = 0;
    if (!path || !buf || !size)
        return SG_E_NULL;
    f = fopen(path, "rb");
    if (!f)
        return SG_E_FILE_OPEN;
    n = capacity > 0u ? fread(buf, 1, capacity, f) : 0u;
    failed = ferror(f);
    if (!failed && n == capacity)
        extra = fgetc(f); /* one byte more: the file does not fit */
    failed = failed || ferror(f);
    if (fclose(f) != 0)
        failed = 1;
    if (failed)
        return SG_E_FILE_READ;
    if (extra != EOF)
        return SG_E_FILE_TOO_LARGE;
    *size = n;
    return SG_OK;
}

sg_status sg_model_load_file(const char *path, void *buf, size_t capacity, sg_model *model)
{
    size_t size = 0;
    sg_status st;
    if (!model)
        return SG_E_NULL;
    st = sg_model_read_file(path, buf, capacity, &size);
    if (st != SG_OK) {
        memset(model, 0, sizeof *model);
        return st;
    }
    return sg_model_view(buf, size, model);
}
