/* sg_lcm_relay: a seeded fault-injection relay between LCM networks (lcm_relay/README.md).
 *
 *   build/bin/sg_lcm_relay --route FROM_URL TO_URL CHANNELS [--route ...] [--seed N]
 *       [--drop CH=P] [--dup CH=P[:MAX_MS]] [--delay CH=MS|MIN:MAX] [--reorder CH=P[:MAX_MS]]
 *       [--stats FILE]
 *
 * Every message received on FROM_URL on one of CHANNELS is published again on TO_URL, byte for
 * byte, after the channel's fault model has decided whether to drop it, how long to hold it and
 * whether to send it twice. The decisions for the message with index i on channel C (the i-th
 * message the relay received on C) towards its d-th destination are pure functions of
 * (seed, C, i, d), so the same input on a channel always gets the same faults however the
 * channels interleave and whatever the other channels' settings are.
 *
 * Held datagrams wait in a fixed-capacity queue (a min-heap by release time over static slots);
 * the loop sleeps in pselect() on the LCM file descriptors until the next release. Nothing here
 * allocates (liblcm does, for its own buffers). Depends on liblcm and libc/libm only. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <inttypes.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>

#include <lcm/lcm.h>

#define PROG "sg_lcm_relay"
#define MAX_URLS 16u       /* distinct LCM URLs (bit masks below hold them) */
#define MAX_CHANNELS 64u
#define MAX_FAULT_ARGS 256u
#define QCAP 4096u         /* datagrams held at once */
#define SLOT_BYTES 16384u  /* largest datagram held: the project's messages are at most 16 KiB */
#define MAX_MS 60000.0     /* no delay setting beyond a minute (a typo, not a test) */
#define NAME_BYTES (LCM_MAX_CHANNEL_NAME_LENGTH + 1)
#define DEFAULT_DUP_MS 5.0
#define DEFAULT_REORDER_MS 20.0

enum { R_FAULT, R_QUEUE_FULL, R_TOO_LARGE, R_PUBLISH, N_REASONS };
static const char *const reason_name[N_REASONS] = {"fault", "queue full", "too large",
                                                   "publish failed"};

/* The independent uniform draws per (message, destination): one stream each, so changing one
 * probability never shifts the decisions of another fault kind. */
enum { U_DROP, U_DELAY, U_REORDER, U_REORDER_MS, U_DUP, U_DUP_MS };

typedef struct {
    uint64_t received, forwarded, duplicated, delayed, reordered;
    uint64_t dropped[N_REASONS];
} counters;

typedef struct {
    double drop, dup, dup_max_ms, delay_min_ms, delay_max_ms, reorder, reorder_max_ms;
} faults;

/* which settings a channel has of its own (they win over '*'), one bit per option */
enum { F_DROP = 1, F_DUP = 2, F_DELAY = 4, F_REORDER = 8 };

typedef struct {
    char name[NAME_BYTES];
    uint64_t hash;
    unsigned src_mask, dst_mask; /* URLs it is received from and published to */
    unsigned dst[MAX_URLS];      /* destinations in command-line order: d in the draws */
    unsigned n_dst;
    faults own, eff;
    unsigned own_set;
    uint64_t next_index;
    counters n;
} channel;

typedef struct {
    const char *url;
    lcm_t *lc;
    int fd;
} endpoint;

typedef struct {
    uint64_t release_ns, seq; /* seq keeps equal release times in arrival order */
    unsigned chan, url, len;
} pending;

typedef struct {
    int kind; /* F_* */
    const char *opt, *arg;
} fault_arg;

static endpoint g_ep[MAX_URLS];
static unsigned g_n_ep;
static channel g_ch[MAX_CHANNELS];
static unsigned g_n_ch;
static uint64_t g_seed;
static faults g_star = {0.0, 0.0, DEFAULT_DUP_MS, 0.0, 0.0, 0.0, DEFAULT_REORDER_MS};

static unsigned char g_data[QCAP][SLOT_BYTES];
static pending g_pend[QCAP];
static unsigned g_heap[QCAP]; /* indices into g_pend, a min-heap by (release_ns, seq) */
static unsigned g_n_heap;
static unsigned g_free[QCAP];
static unsigned g_n_free;
static unsigned g_peak;
static uint64_t g_seq;
static int g_warned[N_REASONS];
static int g_lcm_error;

static volatile sig_atomic_t g_stop;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static uint64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * UINT64_C(1000000000) + (uint64_t)ts.tv_nsec;
}

/* splitmix64's output function: a bijective mixer, chained below as a counter-based PRNG */
static uint64_t mix64(uint64_t z)
{
    z += UINT64_C(0x9e3779b97f4a7c15);
    z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
    return z ^ (z >> 31);
}

/* FNV-1a: the channel's name as a number for the draws */
static uint64_t hash_name(const char *s)
{
    uint64_t h = UINT64_C(0xcbf29ce484222325);
    for (; *s; ++s)
        h = (h ^ (unsigned char)*s) * UINT64_C(0x100000001b3);
    return h;
}

/* A uniform number in [0, 1) that depends only on (seed, channel, index, destination, kind). */
static double draw(const channel *c, uint64_t index, unsigned dest, unsigned kind)
{
    uint64_t h = mix64(g_seed);
    h = mix64(h ^ c->hash);
    h = mix64(h ^ index);
    h = mix64(h ^ (((uint64_t)dest << 8) | kind));
    return (double)(h >> 11) * (1.0 / 9007199254740992.0); /* 53 bits */
}

static uint64_t ms_to_ns(double ms)
{
    return (uint64_t)(ms * 1e6 + 0.5);
}

/* --- the queue of held datagrams -------------------------------------------------------------- */

static int before(unsigned a, unsigned b)
{
    const pending *x = &g_pend[a], *y = &g_pend[b];
    return x->release_ns < y->release_ns || (x->release_ns == y->release_ns && x->seq < y->seq);
}

static void heap_push(unsigned slot)
{
    unsigned i = g_n_heap++;
    while (i > 0) {
        unsigned parent = (i - 1) / 2;
        if (!before(slot, g_heap[parent]))
            break;
        g_heap[i] = g_heap[parent];
        i = parent;
    }
    g_heap[i] = slot;
}

static unsigned heap_pop(void)
{
    unsigned top = g_heap[0], last = g_heap[--g_n_heap], i = 0;
    for (;;) {
        unsigned child = 2 * i + 1;
        if (child >= g_n_heap)
            break;
        if (child + 1 < g_n_heap && before(g_heap[child + 1], g_heap[child]))
            ++child;
        if (!before(g_heap[child], last))
            break;
        g_heap[i] = g_heap[child];
        i = child;
    }
    if (g_n_heap > 0)
        g_heap[i] = last;
    return top;
}

static void drop(channel *c, int reason)
{
    ++c->n.dropped[reason];
    if (reason != R_FAULT && !g_warned[reason]) {
        g_warned[reason] = 1; /* once: a flood of these lines would slow the relay further */
        fprintf(stderr, PROG ": warning: dropping a datagram on %s (reason \"%s\"; the queue holds "
                        "%u datagrams of up to %u bytes); this and later ones are counted in the "
                        "stats\n", c->name, reason_name[reason], QCAP, SLOT_BYTES);
    }
}

static void publish(channel *c, unsigned url, const void *data, unsigned len)
{
    if (lcm_publish(g_ep[url].lc, c->name, data, len) == 0)
        ++c->n.forwarded;
    else
        drop(c, R_PUBLISH);
}

/* Publishes every held datagram due by now (all of them when all is set), in release order. */
static void release(uint64_t now, int all)
{
    while (g_n_heap > 0 && (all || g_pend[g_heap[0]].release_ns <= now)) {
        unsigned slot = heap_pop();
        const pending *p = &g_pend[slot];
        publish(&g_ch[p->chan], p->url, g_data[slot], p->len);
        g_free[g_n_free++] = slot;
    }
}

/* Sends one datagram for channel c towards URL url at release_ns: at once when it is due and
 * nothing held is due before it (the order is the same, and traffic without delay never meets a
 * full queue), else held. */
static void hold(unsigned c, unsigned url, uint64_t now, uint64_t release_ns, const void *data,
                 unsigned len)
{
    unsigned slot;
    if (len > SLOT_BYTES) { /* refused even when it could go out at once: one rule for all */
        drop(&g_ch[c], R_TOO_LARGE);
        return;
    }
    if (release_ns <= now && (g_n_heap == 0 || g_pend[g_heap[0]].release_ns > release_ns)) {
        publish(&g_ch[c], url, data, len);
        return;
    }
    if (g_n_free == 0) {
        drop(&g_ch[c], R_QUEUE_FULL);
        return;
    }
    slot = g_free[--g_n_free];
    g_pend[slot].release_ns = release_ns;
    g_pend[slot].seq = g_seq++;
    g_pend[slot].chan = c;
    g_pend[slot].url = url;
    g_pend[slot].len = len;
    if (len > 0)
        memcpy(g_data[slot], data, len);
    heap_push(slot);
    if (g_n_heap > g_peak)
        g_peak = g_n_heap;
}

/* One message received on a routed channel: decide its faults per destination and hold it. */
static void on_message(const lcm_recv_buf_t *rbuf, const char *name, void *user)
{
    channel *c = user;
    unsigned ci = (unsigned)(c - g_ch), d;
    uint64_t now, index;
    if (strcmp(name, c->name) != 0)
        return; /* the subscription is a regular expression; only the exact name is routed */
    now = now_ns();
    index = c->next_index++;
    ++c->n.received;
    for (d = 0; d < c->n_dst; ++d) {
        const faults *f = &c->eff;
        uint64_t at = now;
        if (draw(c, index, d, U_DROP) < f->drop) {
            drop(c, R_FAULT);
            continue;
        }
        if (f->delay_max_ms > 0.0) {
            uint64_t wait = ms_to_ns(f->delay_min_ms + draw(c, index, d, U_DELAY) *
                                                           (f->delay_max_ms - f->delay_min_ms));
            if (wait > 0)
                ++c->n.delayed;
            at += wait;
        }
        if (draw(c, index, d, U_REORDER) < f->reorder) {
            ++c->n.reordered;
            at += ms_to_ns(draw(c, index, d, U_REORDER_MS) * f->reorder_max_ms);
        }
        hold(ci, c->dst[d], now, at, rbuf->data, rbuf->data_size);
        if (draw(c, index, d, U_DUP) < f->dup) {
            ++c->n.duplicated;
            hold(ci, c->dst[d], now, at + ms_to_ns(draw(c, index, d, U_DUP_MS) * f->dup_max_ms),
                 rbuf->data, rbuf->data_size);
        }
    }
}

/* --- command line ----------------------------------------------------------------------------- */

static void usage(FILE *out)
{
    fputs(
"usage: sg_lcm_relay --route FROM_URL TO_URL CHANNELS [--route ...] [options]\n"
"\n"
"Forwards LCM messages between LCM networks (URLs) byte for byte, injecting seeded faults.\n"
"\n"
"  --route FROM TO CHANNELS  forward the channels (exact names, comma-separated) received on\n"
"                            URL FROM by publishing them on URL TO; repeatable. A channel may\n"
"                            go out to several URLs and come in from several, but no URL may\n"
"                            be both a source and a destination of one channel (exit 2), so\n"
"                            the relay never re-receives its own publications.\n"
"  --seed N                  seed of all fault decisions (unsigned 64-bit, decimal or 0x hex;\n"
"                            default 0)\n"
"  --drop CH=P               drop a message with probability P\n"
"  --dup CH=P[:MAX_MS]       send a message twice with probability P; the copy follows the\n"
"                            original after a uniform extra delay in [0, MAX_MS] (default 5)\n"
"  --delay CH=MS|MIN:MAX     hold every message for a uniform delay in [MIN, MAX] ms\n"
"                            (default 0; a non-constant delay reorders messages too)\n"
"  --reorder CH=P[:MAX_MS]   with probability P hold a message back for a uniform extra\n"
"                            delay in [0, MAX_MS] (default 20) so later ones overtake it\n"
"  --stats FILE              write per-channel counts and totals as JSON at exit\n"
"  --help                    this text\n"
"\n"
"CH is a channel name, a comma-separated list of names, or '*' for every channel; a channel's\n"
"own setting of an option overrides '*' (for that option only), and a later setting overrides\n"
"an earlier one. P is in [0, 1]; delays are milliseconds in [0, 60000]. The options with one\n"
"value also take the form --opt=VALUE.\n"
"\n"
"Reproducible: the decisions for the i-th message the relay receives on channel C towards its\n"
"d-th destination (the order of the --route options) depend only on (seed, C, i, d): the same\n"
"input on a channel gets the same faults however the channels interleave. Drop is decided\n"
"first; a dropped message is neither delayed nor duplicated. Up to 4096 datagrams of up to\n"
"16384 bytes are held at once; beyond that they are dropped with reason \"queue full\".\n"
"\n"
"Stats (--stats, and a summary line on stderr at exit): per channel received, forwarded\n"
"(datagrams published, copies included), dropped (with reasons fault, queue full, too large,\n"
"publish failed), duplicated (copies made), delayed (held for a non-zero --delay) and\n"
"reordered (held back by --reorder); received * destinations + duplicated = forwarded +\n"
"dropped. At SIGINT or SIGTERM the datagrams still held are published at once, in release\n"
"order, the stats are written and the relay exits 0.\n"
"\n"
"Prints \"sg_lcm_relay: ready, N routes ...\" on stderr once subscribed (N counts channel,\n"
"source, destination triples). Exit status: 0 after a signal or --help, 2 for a usage error\n"
"(unknown option, bad value, a channel routed both ways), 1 for a runtime error (an LCM URL\n"
"that liblcm cannot open, a stats file that cannot be written).\n"
"\n"
"example: sg_lcm_relay --seed 7 --route $H $C SUBGOAL_CHAIN_REQUEST \\\n"
"           --route $C $H SUBGOAL_CHAIN_RESULT --route $C $E SUBGOAL_ACTION_REQUEST \\\n"
"           --route $E $C SUBGOAL_ACTION_STATUS,SUBGOAL_STATE --route $H $E SUBGOAL_SIM_STATE \\\n"
"           --drop '*=0.05' --drop SUBGOAL_SIM_STATE=0 --delay '*=0:2' --reorder '*=0.05'\n",
          out);
}

static int usage_error(const char *what, const char *detail)
{
    fprintf(stderr, PROG ": %s%s (see --help)\n", what, detail ? detail : "");
    return 2;
}

static int valid_name(const char *s, size_t len)
{
    size_t i;
    if (len == 0 || len > LCM_MAX_CHANNEL_NAME_LENGTH || (len == 1 && s[0] == '*'))
        return 0;
    for (i = 0; i < len; ++i) /* printable ASCII: safe in a regex (escaped) and in JSON */
        if (s[i] <= ' ' || s[i] > '~' || s[i] == ',' || s[i] == '=' || s[i] == '"' || s[i] == '\\')
            return 0;
    return 1;
}

static int find_channel(const char *s, size_t len)
{
    unsigned i;
    for (i = 0; i < g_n_ch; ++i)
        if (strlen(g_ch[i].name) == len && memcmp(g_ch[i].name, s, len) == 0)
            return (int)i;
    return -1;
}

static int url_index(const char *url)
{
    unsigned i;
    for (i = 0; i < g_n_ep; ++i)
        if (strcmp(g_ep[i].url, url) == 0)
            return (int)i;
    if (g_n_ep == MAX_URLS)
        return -1;
    g_ep[g_n_ep].url = url;
    return (int)g_n_ep++;
}

static int add_route(const char *from, const char *to, const char *list)
{
    int f, t;
    const char *s = list;
    if (!*from || !*to)
        return usage_error("--route: an empty URL", NULL);
    if (strcmp(from, to) == 0)
        return usage_error("--route: FROM and TO are the same URL ", from);
    f = url_index(from);
    t = url_index(to);
    if (f < 0 || t < 0)
        return usage_error("--route: more than 16 distinct URLs", NULL);
    for (;;) {
        size_t len = strcspn(s, ",");
        int c = find_channel(s, len);
        channel *ch;
        if (!valid_name(s, len)) {
            fprintf(stderr, PROG ": --route: bad channel name '%.*s' in '%s' (1 to 63 printable "
                            "characters, not '*', no space , = \" \\) (see --help)\n",
                    (int)len, s, list);
            return 2;
        }
        if (c < 0) {
            if (g_n_ch == MAX_CHANNELS)
                return usage_error("--route: more than 64 channels", NULL);
            c = (int)g_n_ch++;
            memcpy(g_ch[c].name, s, len);
            g_ch[c].name[len] = '\0';
            g_ch[c].hash = hash_name(g_ch[c].name);
        }
        ch = &g_ch[c];
        if ((ch->dst_mask >> f & 1u) || (ch->src_mask >> t & 1u)) {
            fprintf(stderr, PROG ": channel %s is routed both into and out of %s: a channel may "
                            "be routed in one direction only\n",
                    ch->name, (ch->dst_mask >> f & 1u) ? from : to);
            return 2;
        }
        if ((ch->src_mask >> f & 1u) && (ch->dst_mask >> t & 1u)) {
            fprintf(stderr, PROG ": channel %s is routed from %s to %s twice\n", ch->name, from,
                    to);
            return 2;
        }
        ch->src_mask |= 1u << f;
        if (!(ch->dst_mask >> t & 1u)) {
            ch->dst_mask |= 1u << t;
            ch->dst[ch->n_dst++] = (unsigned)t;
        }
        if (s[len] == '\0')
            break;
        s += len + 1;
    }
    return 0;
}

/* Parses a number in [lo, hi] from s[0..len). */
static int parse_num(const char *s, size_t len, double lo, double hi, double *out)
{
    char buf[64];
    char *end;
    double v;
    if (len == 0 || len >= sizeof buf)
        return 0;
    memcpy(buf, s, len);
    buf[len] = '\0';
    errno = 0;
    v = strtod(buf, &end);
    if (*end != '\0' || errno != 0 || !(v >= lo && v <= hi)) /* also refuses NaN */
        return 0;
    *out = v;
    return 1;
}

/* P or P:MAX_MS */
static int parse_p_ms(const char *v, double *p, double *ms, double default_ms)
{
    const char *colon = strchr(v, ':');
    *ms = default_ms;
    if (!colon)
        return parse_num(v, strlen(v), 0.0, 1.0, p);
    return parse_num(v, (size_t)(colon - v), 0.0, 1.0, p) &&
           parse_num(colon + 1, strlen(colon + 1), 0.0, MAX_MS, ms);
}

static void set_fault(faults *to, unsigned *set, int kind, const faults *v)
{
    if (kind == F_DROP)
        to->drop = v->drop;
    if (kind == F_DUP) {
        to->dup = v->dup;
        to->dup_max_ms = v->dup_max_ms;
    }
    if (kind == F_DELAY) {
        to->delay_min_ms = v->delay_min_ms;
        to->delay_max_ms = v->delay_max_ms;
    }
    if (kind == F_REORDER) {
        to->reorder = v->reorder;
        to->reorder_max_ms = v->reorder_max_ms;
    }
    if (set)
        *set |= (unsigned)kind;
}

/* --drop/--dup/--delay/--reorder CHANNELS=VALUE, applied once every --route is known */
static int apply_fault(const fault_arg *a)
{
    const char *eq = strchr(a->arg, '='), *s = a->arg, *v;
    faults val = g_star;
    int ok = 0;
    char what[96];
    snprintf(what, sizeof what, "%s: ", a->opt);
    if (!eq || eq == a->arg)
        return usage_error(what, "expected CHANNELS=VALUE, e.g. '*=0.1'");
    v = eq + 1;
    if (a->kind == F_DROP)
        ok = parse_num(v, strlen(v), 0.0, 1.0, &val.drop);
    else if (a->kind == F_DUP)
        ok = parse_p_ms(v, &val.dup, &val.dup_max_ms, DEFAULT_DUP_MS);
    else if (a->kind == F_REORDER)
        ok = parse_p_ms(v, &val.reorder, &val.reorder_max_ms, DEFAULT_REORDER_MS);
    else {
        const char *colon = strchr(v, ':');
        if (!colon) {
            ok = parse_num(v, strlen(v), 0.0, MAX_MS, &val.delay_min_ms);
            val.delay_max_ms = val.delay_min_ms;
        } else {
            ok = parse_num(v, (size_t)(colon - v), 0.0, MAX_MS, &val.delay_min_ms) &&
                 parse_num(colon + 1, strlen(colon + 1), 0.0, MAX_MS, &val.delay_max_ms) &&
                 val.delay_min_ms <= val.delay_max_ms;
        }
    }
    if (!ok) {
        fprintf(stderr, PROG ": %s: bad value '%s' in '%s' (%s) (see --help)\n", a->opt, v,
                a->arg,
                a->kind == F_DELAY ? "MS or MIN:MAX, 0 <= MIN <= MAX <= 60000 ms" :
                a->kind == F_DROP ? "a probability in [0, 1]" :
                                    "P[:MAX_MS], P a probability in [0, 1], MAX_MS in [0, 60000]");
        return 2;
    }
    for (;;) {
        size_t len = strcspn(s, ",=");
        if (len == 1 && s[0] == '*')
            set_fault(&g_star, NULL, a->kind, &val);
        else {
            int c = find_channel(s, len);
            if (c < 0) {
                fprintf(stderr, PROG ": %s: channel '%.*s' is not routed by any --route "
                                "(see --help)\n", a->opt, (int)len, s);
                return 2;
            }
            set_fault(&g_ch[c].own, &g_ch[c].own_set, a->kind, &val);
        }
        if (s[len] == '=')
            break;
        s += len + 1;
    }
    return 0;
}

/* The value of option name at argv[*i] (NAME VALUE or NAME=VALUE), advancing *i; NULL when
 * argv[*i] is not this option. *missing is set when the option has no value. */
static const char *opt_value(int argc, char **argv, int *i, const char *name, int *missing)
{
    size_t n = strlen(name);
    const char *a = argv[*i];
    if (strncmp(a, name, n) != 0)
        return NULL;
    if (a[n] == '=')
        return a + n + 1;
    if (a[n] != '\0')
        return NULL;
    if (*i + 1 >= argc) {
        *missing = 1;
        return NULL;
    }
    return argv[++*i];
}

/* 0 to run, -1 after --help, else the exit status of a usage error */
static int parse(int argc, char **argv, const char **stats)
{
    static fault_arg fargs[MAX_FAULT_ARGS];
    static const struct {
        const char *opt;
        int kind;
    } kinds[] = {{"--drop", F_DROP}, {"--dup", F_DUP}, {"--delay", F_DELAY},
                 {"--reorder", F_REORDER}};
    unsigned n_fargs = 0, k, c;
    int i, rc;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i], *v;
        int missing = 0, matched = 0;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return -1;
        }
        if (strcmp(a, "--route") == 0) {
            if (i + 3 >= argc)
                return usage_error("--route needs FROM_URL TO_URL CHANNELS", NULL);
            rc = add_route(argv[i + 1], argv[i + 2], argv[i + 3]);
            if (rc)
                return rc;
            i += 3;
            continue;
        }
        if ((v = opt_value(argc, argv, &i, "--seed", &missing)) != NULL) {
            char *end;
            errno = 0;
            /* decimal, or hex after 0x; never octal (a seed 010 is ten, not eight) */
            g_seed = (uint64_t)strtoull(v, &end,
                                        (v[0] == '0' && (v[1] == 'x' || v[1] == 'X')) ? 16 : 10);
            if (!*v || *end || errno || v[0] == '-')
                return usage_error("--seed: not an unsigned 64-bit integer: ", v);
            continue;
        }
        if (!missing && (v = opt_value(argc, argv, &i, "--stats", &missing)) != NULL) {
            if (!*v)
                return usage_error("--stats: an empty file name", NULL);
            *stats = v;
            continue;
        }
        for (k = 0; k < sizeof kinds / sizeof kinds[0] && !missing && !matched; ++k) {
            if ((v = opt_value(argc, argv, &i, kinds[k].opt, &missing)) == NULL)
                continue;
            if (n_fargs == MAX_FAULT_ARGS)
                return usage_error("more than 256 fault options", NULL);
            fargs[n_fargs].kind = kinds[k].kind;
            fargs[n_fargs].opt = kinds[k].opt;
            fargs[n_fargs].arg = v;
            ++n_fargs;
            matched = 1;
        }
        if (matched)
            continue;
        if (missing)
            return usage_error("option needs a value: ", a);
        return usage_error("unknown option or argument: ", a);
    }
    if (g_n_ch == 0)
        return usage_error("nothing to relay: give at least one --route FROM_URL TO_URL CHANNELS",
                           NULL);
    /* in command-line order, so a later setting overrides an earlier one */
    for (k = 0; k < n_fargs; ++k)
        if ((rc = apply_fault(&fargs[k])) != 0)
            return rc;
    for (c = 0; c < g_n_ch; ++c) {
        channel *ch = &g_ch[c];
        unsigned kind;
        ch->eff = g_star;
        for (kind = F_DROP; kind <= F_REORDER; kind <<= 1)
            if (ch->own_set & kind)
                set_fault(&ch->eff, NULL, (int)kind, &ch->own);
    }
    return 0;
}

/* --- stats ------------------------------------------------------------------------------------ */

static uint64_t total_dropped(const counters *n)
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
            n->received, n->forwarded, total_dropped(n), n->duplicated, n->delayed, n->reordered);
    for (r = 0; r < N_REASONS; ++r)
        fprintf(f, "%s\"%s\": %" PRIu64, r ? ", " : "", reason_name[r], n->dropped[r]);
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

static unsigned count_routes(void)
{
    unsigned c, u, n = 0;
    for (c = 0; c < g_n_ch; ++c)
        for (u = 0; u < g_n_ep; ++u)
            n += (g_ch[c].src_mask >> u & 1u) * g_ch[c].n_dst;
    return n;
}

static int write_stats(const char *path, const counters *tot)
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
            g_seed, count_routes(), QCAP, g_peak);
    for (c = 0; c < g_n_ch; ++c) {
        const channel *ch = &g_ch[c];
        const faults *e = &ch->eff;
        fprintf(f, "%s\n    ", c ? "," : "");
        json_string(f, ch->name);
        fputs(": {", f);
        write_counts(f, &ch->n);
        fprintf(f, ", \"destinations\": [");
        for (d = 0; d < ch->n_dst; ++d) {
            fputs(d ? ", " : "", f);
            json_string(f, g_ep[ch->dst[d]].url);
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

/* --- main ------------------------------------------------------------------------------------- */

/* Subscribes channel c on URL u by an anchored regular expression that matches only its name. */
static int subscribe(unsigned c, unsigned u)
{
    char re[2 * NAME_BYTES];
    size_t k = 0;
    const char *s;
    lcm_subscription_t *sub;
    for (s = g_ch[c].name; *s; ++s) {
        if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') ||
              *s == '_'))
            re[k++] = '\\';
        re[k++] = *s;
    }
    re[k] = '\0';
    sub = lcm_subscribe(g_ep[u].lc, re, on_message, &g_ch[c]);
    if (!sub) {
        fprintf(stderr, PROG ": cannot subscribe to %s on %s\n", g_ch[c].name, g_ep[u].url);
        return 1;
    }
    /* liblcm's default of 30 queued messages would drop bursts before we see them */
    lcm_subscription_set_queue_capacity(sub, (int)QCAP);
    return 0;
}

int main(int argc, char **argv)
{
    const char *stats = NULL;
    sigset_t block, wait_mask;
    struct sigaction sa;
    counters tot;
    unsigned c, u, i;
    unsigned src_any = 0;
    int rc = parse(argc, argv, &stats), maxfd = -1;
    if (rc == -1)
        return 0;
    if (rc != 0)
        return rc;
    for (i = 0; i < QCAP; ++i)
        g_free[i] = QCAP - 1 - i;
    g_n_free = QCAP;

    /* Block the stop signals before liblcm starts its receive threads (they inherit the mask),
     * so a signal can arrive only inside pselect below and never slips in between a check of
     * g_stop and the wait. */
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    sigprocmask(SIG_BLOCK, &block, &wait_mask);
    sigdelset(&wait_mask, SIGINT);
    sigdelset(&wait_mask, SIGTERM);
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    for (u = 0; u < g_n_ep; ++u) {
        g_ep[u].lc = lcm_create(g_ep[u].url);
        g_ep[u].fd = -1;
        if (!g_ep[u].lc) {
            fprintf(stderr, PROG ": cannot open LCM URL %s\n", g_ep[u].url);
            rc = 1;
            goto out;
        }
    }
    for (c = 0; c < g_n_ch; ++c) {
        src_any |= g_ch[c].src_mask;
        for (u = 0; u < g_n_ep; ++u)
            if ((g_ch[c].src_mask >> u & 1u) && subscribe(c, u) != 0) {
                rc = 1;
                goto out;
            }
    }
    for (u = 0; u < g_n_ep; ++u)
        if (src_any >> u & 1u) {
            g_ep[u].fd = lcm_get_fileno(g_ep[u].lc);
            if (g_ep[u].fd < 0 || g_ep[u].fd >= FD_SETSIZE) {
                fprintf(stderr, PROG ": no usable file descriptor for %s\n", g_ep[u].url);
                rc = 1;
                goto out;
            }
            if (g_ep[u].fd > maxfd)
                maxfd = g_ep[u].fd;
        }
    fprintf(stderr, PROG ": ready, %u routes (%u channels, %u URLs), seed %" PRIu64 "\n",
            count_routes(), g_n_ch, g_n_ep, g_seed);

    while (!g_stop && !g_lcm_error) {
        uint64_t now = now_ns();
        struct timespec ts = {1, 0}; /* idle wake-up: nothing depends on it */
        fd_set fds;
        int r;
        release(now, 0);
        if (g_n_heap > 0) {
            uint64_t wait = g_pend[g_heap[0]].release_ns - now; /* > 0 after release() */
            ts.tv_sec = (time_t)(wait / UINT64_C(1000000000));
            ts.tv_nsec = (long)(wait % UINT64_C(1000000000));
        }
        FD_ZERO(&fds);
        for (u = 0; u < g_n_ep; ++u)
            if (g_ep[u].fd >= 0)
                FD_SET(g_ep[u].fd, &fds);
        r = pselect(maxfd + 1, &fds, NULL, NULL, &ts, &wait_mask);
        if (r < 0) {
            if (errno == EINTR)
                continue;
            fprintf(stderr, PROG ": pselect: %s\n", strerror(errno));
            rc = 1;
            break;
        }
        for (u = 0; u < g_n_ep && r > 0; ++u) {
            int k;
            if (g_ep[u].fd < 0 || !FD_ISSET(g_ep[u].fd, &fds))
                continue;
            /* drain what is queued, but bounded so one busy network cannot starve releases */
            for (k = 0; k < 256; ++k) {
                int h = lcm_handle_timeout(g_ep[u].lc, 0);
                if (h < 0) {
                    fprintf(stderr, PROG ": LCM receive failed on %s\n", g_ep[u].url);
                    g_lcm_error = 1;
                    rc = 1;
                }
                if (h <= 0)
                    break;
            }
        }
    }
    release(0, 1); /* what is still held goes out now rather than being lost */

    memset(&tot, 0, sizeof tot);
    for (c = 0; c < g_n_ch; ++c)
        sum(&tot, &g_ch[c].n);
    if (stats && write_stats(stats, &tot) != 0 && rc == 0)
        rc = 1;
    for (u = 0; u < g_n_ep; ++u)
        if (g_ep[u].lc)
            lcm_destroy(g_ep[u].lc);
    fprintf(stderr, PROG ": stopped: received %" PRIu64 ", forwarded %" PRIu64 ", dropped %" PRIu64
                    " (queue full %" PRIu64 "), duplicated %" PRIu64 ", delayed %" PRIu64
                    ", reordered %" PRIu64 "\n",
            tot.received, tot.forwarded, total_dropped(&tot), tot.dropped[R_QUEUE_FULL],
            tot.duplicated, tot.delayed, tot.reordered);
    return rc;

out: /* setup failed: one line said why; there is nothing to count */
    for (u = 0; u < g_n_ep; ++u)
        if (g_ep[u].lc)
            lcm_destroy(g_ep[u].lc);
    return rc;
}
