/* sg_controller: the model tables, read at start into one static arena (no allocation), and
 * the table of names chain requests may use for them (controller.h). */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "controller.h"

static int cmp_names(const void *a, const void *b)
{
    return strcmp((const char *)a, (const char *)b);
}

/* Reads path into the arena at *dst: 0, or -1 after a line on stderr. */
static int read_table(sgc_models *m, const char *path, unsigned char **dst, size_t *size_out)
{
    FILE *f = fopen(path, "rb");
    long size;
    size_t got;
    if (!f || fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fprintf(stderr, "sg_controller: %s: %s\n", path, strerror(errno));
        if (f)
            fclose(f);
        return -1;
    }
    m->arena_used = (m->arena_used + 15u) & ~(size_t)15u;
    if ((size_t)size > sizeof m->arena - m->arena_used) {
        fprintf(stderr, "sg_controller: %s: the model tables exceed the %u-byte arena\n", path,
                (unsigned)sizeof m->arena);
        fclose(f);
        return -1;
    }
    *dst = (unsigned char *)m->arena + m->arena_used;
    got = fread(*dst, 1, (size_t)size, f);
    fclose(f);
    if (got != (size_t)size) {
        fprintf(stderr, "sg_controller: %s: short read\n", path);
        return -1;
    }
    *size_out = (size_t)size;
    return 0;
}

static int load_one(sgc_models *m, const char *dir, const char *file)
{
    char path[SGC_PATH];
    size_t len = strlen(file), size = 0;
    unsigned char *dst = NULL;
    sg_model *model = &m->models[m->n_models];
    char *stem = m->stem[m->n_models];
    sg_status st;
    const char *dash;
    if (m->n_models >= SGC_MAX_MODELS) {
        fprintf(stderr, "sg_controller: more than %u model tables in %s\n",
                (unsigned)SGC_MAX_MODELS, dir);
        return -1;
    }
    if (len - 5u >= SG_MSG_NAME_BYTES) {
        fprintf(stderr, "sg_controller: %s/%s: name longer than %u characters\n", dir, file,
                (unsigned)SG_MSG_NAME_BYTES - 1u);
        return -1;
    }
    if ((size_t)snprintf(path, sizeof path, "%s/%s", dir, file) >= sizeof path) {
        fprintf(stderr, "sg_controller: path too long: %s/%s\n", dir, file);
        return -1;
    }
    if (read_table(m, path, &dst, &size) != 0)
        return -1;
    st = sg_model_view(dst, size, model);
    if (st != SG_OK) {
        fprintf(stderr, "sg_controller: %s: not a valid model table: %s (%s)\n", path,
                sg_status_name(st), sg_strerror(st));
        return -1;
    }
    m->arena_used += size;
    memcpy(stem, file, len - 5u);
    stem[len - 5u] = '\0';
    dash = strrchr(stem, '-');
    {
        const char *src = model->name[0] ? model->name : dash ? dash + 1 : stem;
        size_t n = strlen(src);
        if (n >= SG_MSG_NAME_BYTES)
            n = SG_MSG_NAME_BYTES - 1u; /* a longer header name cannot name a request's model */
        memcpy(m->short_name[m->n_models], src, n);
        m->short_name[m->n_models][n] = '\0';
    }
    ++m->n_models;
    return 0;
}

/* The .sgmt file names of dir (with a world only W-...), sorted. The count, or -1. */
static long list_tables(const char *dir, const char *world, char (*names)[256])
{
    size_t n = 0;
    DIR *d = opendir(dir);
    struct dirent *e;
    if (!d) {
        fprintf(stderr, "sg_controller: --models %s: %s\n", dir, strerror(errno));
        return -1;
    }
    while ((e = readdir(d)) != NULL) {
        size_t len = strlen(e->d_name);
        if (len <= 5u || strcmp(e->d_name + len - 5u, ".sgmt") != 0 || len >= sizeof names[0])
            continue;
        if (world && (strncmp(e->d_name, world, strlen(world)) != 0 ||
                      e->d_name[strlen(world)] != '-'))
            continue;
        if (n >= SGC_MAX_MODELS) {
            fprintf(stderr, "sg_controller: more than %u model tables in %s\n",
                    (unsigned)SGC_MAX_MODELS, dir);
            closedir(d);
            return -1;
        }
        memcpy(names[n++], e->d_name, len + 1u);
    }
    closedir(d);
    qsort(names, n, sizeof names[0], cmp_names);
    return (long)n;
}

/* The table of names: stems always, type names when unambiguous. */
static void name_table(sgc_models *m)
{
    size_t i, j;
    for (i = 0; i < m->n_models; ++i) {
        m->entries[m->n_entries].name = m->stem[i];
        m->entries[m->n_entries++].model = &m->models[i];
    }
    for (i = 0; i < m->n_models; ++i) {
        int clash = 0;
        for (j = 0; j < m->n_models; ++j)
            if (j != i && strcmp(m->short_name[i], m->short_name[j]) == 0)
                clash = 1;
        for (j = 0; j < m->n_models; ++j)
            if (strcmp(m->short_name[i], m->stem[j]) == 0)
                clash = 1;
        if (clash) {
            fprintf(stderr, "sg_controller: model %s: type name %s is ambiguous; requests must name "
                            "the model (or use --world)\n", m->stem[i], m->short_name[i]);
            continue;
        }
        m->entries[m->n_entries].name = m->short_name[i];
        m->entries[m->n_entries++].model = &m->models[i];
    }
}

int sgc_load_models(sgc_models *m, const char *dir, const char *world)
{
    static char names[SGC_MAX_MODELS][256];
    long n = list_tables(dir, world, names), i;
    size_t k;
    if (n < 0)
        return -1;
    for (i = 0; i < n; ++i)
        if (load_one(m, dir, names[i]) != 0)
            return -1;
    name_table(m);
    for (k = 0; k < m->n_models; ++k)
        fprintf(stderr, "sg_controller: model %s (%s): %u features, %u leaves\n", m->stem[k],
                m->short_name[k], (unsigned)m->models[k].n_features,
                (unsigned)m->models[k].n_leaves);
    return 0;
}
