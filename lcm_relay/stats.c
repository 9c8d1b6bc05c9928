/* sg_lcm_relay: the counts, per channel and in total, and the --stats JSON (relay.h). */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "relay.h"

uint64_t relay_total_dropped(const counters *n)
{
    uint64_t t = 0;
    int r;
    for (r = 0; r < N_REASONS; ++r)
        t += n->dropped[r];
    return t;
}

/* URLs may hold any character; channel names are printable ASCII without " or \\ */
static void json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; ++s) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\')
            fprintf(f, "\\%c", ch);
        else if (ch < 0x20)
            fprintf(f, "\\u%04x", ch);
        else
            fputc(ch, f);
    }
    fputc('"', f);
}

static void write_counts(FILE *f, const counters *n)
{
    int r;
    fprintf(f, "\"received\": %" PRIu64 ", \"forwarded\": %" PRIu64 ", \"dropped\": %" PRIu64
               ", \"duplicated\": %" PRIu64 ", \"delayed\": %" PRIu64 ", \"reordered\": %" PRIu64
               ", \"drop_reasons\": {",
            n->received, n->forwarded, relay_total_dropped(n), n->duplicated, n->delayed, n->reordered);
    for (r = 0; r < N_REASONS; ++r)
        fprintf(f, "%s\"%s\": %" PRIu64, r ? ", " : "", relay_reason_name[r], n->dropped[r]);
    fputc('}', f);
}

static void sum(counters *t, const counters *n)
{
    int r;
    t->received += n->received;
    t->forwarded += n->forwarded;
    t->duplicated += n->duplicated;
    t->delayed += n->delayed;
    t->reordered += n->reordered;
    for (r = 0; r < N_REASONS; ++r)
        t->dropped[r] += n->dropped[r];
}

void relay_totals(counters *tot)
{
    unsigned c;
    memset(tot, 0, sizeof *tot);
    for (c = 0; c < relay_n_ch; ++c)
        sum(tot, &relay_ch[c].n);
}

unsigned relay_count_routes(void)
{
    unsigned c, u, n = 0;
    for (c = 0; c < relay_n_ch; ++c)
        for (u = 0; u < relay_n_ep; ++u)
            n += (relay_ch[c].src_mask >> u & 1u) * relay_ch[c].n_dst;
    return n;
}

int relay_write_stats(const char *path, const counters *tot)
{
    FILE *f = fopen(path, "w");
    unsigned c, d;
    int bad;
    if (!f) {
        fprintf(stderr, PROG ": cannot write stats to %s: %s\n", path, strerror(errno));
        return 1;
    }
    fprintf(f, "{\n  \"seed\": %" PRIu64 ",\n  \"routes\": %u,\n  \"queue_capacity\": %u,\n"
               "  \"queue_peak\": %u,\n  \"channels\": {",
            relay_seed, relay_count_routes(), QCAP, relay_queue_peak());
    for (c = 0; c < relay_n_ch; ++c) {
        const channel *ch = &relay_ch[c];
        const faults *e = &ch->eff;
        fprintf(f, "%s\n    ", c ? "," : "");
        json_string(f, ch->name);
        fputs(": {", f);
        write_counts(f, &ch->n);
        fprintf(f, ", \"destinations\": [");
        for (d = 0; d < ch->n_dst; ++d) {
            fputs(d ? ", " : "", f);
            json_string(f, relay_ep[ch->dst[d]].url);
        }
        fprintf(f, "], \"faults\": {\"drop\": %.17g, \"dup\": %.17g, \"dup_max_ms\": %.17g, "
                   "\"delay_min_ms\": %.17g, \"delay_max_ms\": %.17g, \"reorder\": %.17g, "
                   "\"reorder_max_ms\": %.17g}}",
                e->drop, e->dup, e->dup_max_ms, e->delay_min_ms, e->delay_max_ms, e->reorder,
                e->reorder_max_ms);
    }
    fprintf(f, "\n  },\n  \"totals\": {");
    write_counts(f, tot);
    fprintf(f, "}\n}\n");
    bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        fprintf(stderr, PROG ": cannot write stats to %s\n", path);
        return 1;
    }
    return 0;
}
