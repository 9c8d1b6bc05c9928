/* The file helper (subgoal/model_file.h, libsubgoal_file.a): every code of sg_model_read_file
 * and sg_model_load_file at its boundary, and the loaded table against the one in memory. */
#define _POSIX_C_SOURCE 200809L /* mkstemp, for a private scratch file */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "subgoal/model_file.h"
#include "subgoal/subgoal.h"
#include "table_builder.h"

static unsigned char g_table[512], g_buf[512];
static char g_path[] = "/tmp/sg_test_model_file_XXXXXX";

/* Writes n bytes of `bytes` as the scratch file. */
static void write_scratch(const unsigned char *bytes, size_t n)
{
    FILE *f = fopen(g_path, "wb");
    CHECK(f != NULL);
    if (!f)
        return;
    CHECK_EQ_INT(fwrite(bytes, 1, n, f), n);
    CHECK_EQ_INT(fclose(f), 0);
}

static void test_read(size_t n)
{
    size_t size = 99;
    write_scratch(g_table, n);
    /* exactly the capacity fits; one byte less does not */
    memset(g_buf, 0xAB, sizeof g_buf);
    CHECK_EQ_INT(sg_model_read_file(g_path, g_buf, n, &size), SG_OK);
    CHECK_EQ_INT(size, n);
    CHECK(memcmp(g_buf, g_table, n) == 0);
    CHECK_EQ_INT(g_buf[n], 0xAB); /* nothing written past the file */
    CHECK_EQ_INT(sg_model_read_file(g_path, g_buf, sizeof g_buf, &size), SG_OK);
    CHECK_EQ_INT(size, n);
    size = 99;
    CHECK_EQ_INT(sg_model_read_file(g_path, g_buf, n - 1, &size), SG_E_FILE_TOO_LARGE);
    CHECK_EQ_INT(size, 0);
    CHECK_EQ_INT(sg_model_read_file(g_path, g_buf, 0, &size), SG_E_FILE_TOO_LARGE);
    /* missing, a directory */
    size = 99;
    CHECK_EQ_INT(sg_model_read_file("/nonexistent/dir/table.sgmt", g_buf, n, &size),
                 SG_E_FILE_OPEN);
    CHECK_EQ_INT(size, 0);
    CHECK_EQ_INT(sg_model_read_file("", g_buf, n, &size), SG_E_FILE_OPEN);
    CHECK_EQ_INT(sg_model_read_file("/", g_buf, n, &size), SG_E_FILE_READ);
    /* arguments */
    CHECK_EQ_INT(sg_model_read_file(NULL, g_buf, n, &size), SG_E_NULL);
    CHECK_EQ_INT(sg_model_read_file(g_path, NULL, n, &size), SG_E_NULL);
    CHECK_EQ_INT(sg_model_read_file(g_path, g_buf, n, NULL), SG_E_NULL);
    /* an empty file fits any buffer, even one of 0 bytes */
    write_scratch(g_table, 0);
    size = 99;
    CHECK_EQ_INT(sg_model_read_file(g_path, g_buf, 0, &size), SG_OK);
    CHECK_EQ_INT(size, 0);
}

static void test_load(size_t n)
{
    sg_model from_file, in_memory;
    const sg_real row[2] = {7.0, 2.0};
    sg_real a = 0, b = 1;
    write_scratch(g_table, n);
    CHECK_EQ_INT(sg_model_view(g_table, n, &in_memory), SG_OK);
    CHECK_EQ_INT(sg_model_load_file(g_path, g_buf, sizeof g_buf, &from_file), SG_OK);
    CHECK(from_file.bytes == g_buf && from_file.size == n); /* a view into the caller's buffer */
    CHECK_EQ_INT(from_file.n_nodes, in_memory.n_nodes);
    CHECK(strcmp(from_file.name, "goto_pose") == 0);
    CHECK_EQ_INT(sg_model_check_type(&from_file, sg_direct_type(2)), SG_E_MODEL_TYPE);
    CHECK_EQ_INT(sg_model_predict(&from_file, row, 2, &a), SG_OK);
    CHECK_EQ_INT(sg_model_predict(&in_memory, row, 2, &b), SG_OK);
    CHECK(a == b && a == 10.0 - 7.0 + 2.0); /* leaf 1 of the small table */
    /* the file's codes first, then the table's; the model is zeroed on every error */
    CHECK_EQ_INT(sg_model_load_file(g_path, g_buf, n - 1, &from_file), SG_E_FILE_TOO_LARGE);
    CHECK(from_file.nodes == NULL && from_file.n_features == 0);
    CHECK_EQ_INT(sg_model_load_file("/nonexistent", g_buf, n, &from_file), SG_E_FILE_OPEN);
    CHECK_EQ_INT(sg_model_load_file(g_path, g_buf, n, NULL), SG_E_NULL);
    write_scratch(g_table, n - 1); /* cut short: the table says how long it is */
    CHECK_EQ_INT(sg_model_load_file(g_path, g_buf, sizeof g_buf, &from_file),
                 SG_E_MODEL_TRUNCATED);
    g_table[n - 1] ^= 0x40u; /* a flipped bit in the last coefficient */
    write_scratch(g_table, n);
    CHECK_EQ_INT(sg_model_load_file(g_path, g_buf, sizeof g_buf, &from_file), SG_E_MODEL_CRC);
    CHECK(from_file.nodes == NULL);
    g_table[n - 1] ^= 0x40u;
}

int main(void)
{
    size_t n = tb_small_table(g_table);
    int fd = mkstemp(g_path);
    CHECK(fd >= 0);
    if (fd < 0)
        return check_summary("test_model_file");
    close(fd);
    tb_set_name(g_table, n, "goto_pose"); /* a name, to see it come back from the file */
    test_read(n);
    test_load(n);
    CHECK_EQ_INT(remove(g_path), 0);
    return check_summary("test_model_file");
}
