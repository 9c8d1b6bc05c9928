/* make bench: model prediction and chain cost timings (median over repeated batches).
 * Usage: bench_core MODEL6.sgmt MODEL5.sgmt OUT.json */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "subgoal/subgoal.h"

#define ROWS 1024
#define BATCHES 41

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return v[n / 2];
}

static size_t read_file(const char *path, unsigned char *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    size_t n;
    if (!f) {
        fprintf(stderr, "bench_core: cannot open %s\n", path);
        exit(1);
    }
    n = fread(buf, 1, cap, f);
    fclose(f);
    return n;
}

/* xorshift: deterministic rows without rand() */
static double uniform(unsigned long long *s, double lo, double hi)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return lo + (hi - lo) * (double)(*s >> 11) / 9007199254740992.0;
}

static unsigned char g_t6[65536], g_t5[65536];
static double g_rows[ROWS * 6];
static double g_chain_mem[8192];
static volatile double g_sink;

int main(int argc, char **argv)
{
    sg_model m6, m5;
    sg_chain *chain;
    double times[BATCHES], xs[ROWS][3];
    unsigned long long seed = 0x9E3779B97F4A7C15ull;
    int b, i;
    size_t n6, n5;
    FILE *out;
    const int32_t a1[8] = {1, 2, 3, 4, 11, 12, 13, 14}, a2[8] = {11, 12, 13, 14, 21, 22, 23, 24},
                  a3[8] = {21, 22, 23, 24, 31, 32, 33, 34};
    double predict_ns, chain_ns;

    if (argc != 4) {
        fprintf(stderr, "usage: bench_core MODEL6.sgmt MODEL5.sgmt OUT.json\n");
        return 2;
    }
    n6 = read_file(argv[1], g_t6, sizeof g_t6);
    n5 = read_file(argv[2], g_t5, sizeof g_t5);
    if (sg_model_view(g_t6, n6, &m6) != SG_OK || sg_model_view(g_t5, n5, &m5) != SG_OK ||
        m6.n_features != 6 || m5.n_features != 5) {
        fprintf(stderr, "bench_core: bad model tables\n");
        return 1;
    }
    for (i = 0; i < ROWS * 6; ++i)
        g_rows[i] = uniform(&seed, 0.0, 1.0);

    /* model_predict_ns: one row at a time through the public call, cache-warm */
    for (b = 0; b < BATCHES; ++b) {
        double t0 = now_ns(), acc = 0.0, y;
        int rep;
        for (rep = 0; rep < 20; ++rep)
            for (i = 0; i < ROWS; ++i) {
                sg_model_predict(&m6, g_rows + 6 * i, 6, &y);
                acc += y;
            }
        g_sink = acc;
        times[b] = (now_ns() - t0) / (20.0 * ROWS);
    }
    predict_ns = median(times, BATCHES);

    /* chain_cost_ns: approachBall, dribbleBall, goto_pose with free angle/speed at two states */
    if (sg_chain_init(g_chain_mem, sizeof g_chain_mem, 3, 24, &chain) != SG_OK)
        return 1;
    sg_chain_bind(chain, 1, 0.0); sg_chain_bind(chain, 2, 1.0);
    sg_chain_bind(chain, 3, 0.0); sg_chain_bind(chain, 4, 0.0);
    sg_chain_bind(chain, 11, 3.0); sg_chain_bind(chain, 12, 1.0);
    sg_chain_set_free(chain, 13, -SG_PI, SG_PI, 1);
    sg_chain_set_free(chain, 14, 0.0, 0.3, 0);
    sg_chain_bind(chain, 21, 1.0); sg_chain_bind(chain, 22, 3.0);
    sg_chain_set_free(chain, 23, -SG_PI, SG_PI, 1);
    sg_chain_bind(chain, 24, 0.0);
    sg_chain_bind(chain, 31, 4.0); sg_chain_bind(chain, 32, 2.0);
    sg_chain_bind(chain, 33, 0.0); sg_chain_bind(chain, 34, 0.0);
    if (sg_chain_add_action(chain, &sg_type_goto_pose, &m5, a1, 8) != SG_OK ||
        sg_chain_add_action(chain, &sg_type_dribble_ball, &m5, a2, 8) != SG_OK ||
        sg_chain_add_action(chain, &sg_type_goto_pose, &m5, a3, 8) != SG_OK)
        return 1;
    for (i = 0; i < ROWS; ++i) {
        xs[i][0] = uniform(&seed, -3.14, 3.14);
        xs[i][1] = uniform(&seed, 0.0, 0.3);
        xs[i][2] = uniform(&seed, -3.14, 3.14);
    }
    for (b = 0; b < BATCHES; ++b) {
        double t0 = now_ns(), acc = 0.0, total;
        int rep;
        for (rep = 0; rep < 5; ++rep)
            for (i = 0; i < ROWS; ++i) {
                sg_chain_cost(chain, xs[i], 3, &total, NULL, 0);
                acc += total;
            }
        g_sink = acc;
        times[b] = (now_ns() - t0) / (5.0 * ROWS);
    }
    chain_ns = median(times, BATCHES);

    out = fopen(argv[3], "w");
    if (!out)
        return 1;
    fprintf(out,
            "{\"model_predict_ns\": %.2f, \"chain_cost_ns\": %.1f, \"model_table_bytes_32x6\": %zu,\n"
            " \"chain_bytes_3x24\": %zu,\n"
            " \"_notes\": {\"model_predict_ns\": \"median ns/prediction, 32 leaves x 6 features (goal <= 30)\",\n"
            "  \"chain_cost_ns\": \"median ns per sg_chain_cost, 3-action soccer-like chain\",\n"
            "  \"model_table_bytes_32x6\": \"size of that table\",\n"
            "  \"chain_bytes_3x24\": \"sg_chain_size(3, 24)\"}}\n",
            predict_ns, chain_ns, n6, sg_chain_size(3, 24));
    fclose(out);
    return 0;
}
