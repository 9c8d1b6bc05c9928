/* sg_lcm_relay: the command line. --route sets up the URLs and channels; the fault options are
 * collected and applied in command-line order once every route is known, '*' first as the
 * default of every channel, a channel's own setting of an option over it (relay.h). */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "relay.h"

#define MAX_FAULT_ARGS 256u
#define MAX_MS 60000.0     /* no delay setting beyond a minute (a typo, not a test) */
#define DEFAULT_DUP_MS 5.0
#define DEFAULT_REORDER_MS 20.0

typedef struct {
    int kind; /* F_* */
    const char *opt, *arg;
} fault_arg;

endpoint relay_ep[MAX_URLS];
unsigned relay_n_ep;
channel relay_ch[MAX_CHANNELS];
unsigned relay_n_ch;
uint64_t relay_seed;
static faults g_star = {0.0, 0.0, DEFAULT_DUP_MS, 0.0, 0.0, 0.0, DEFAULT_REORDER_MS};

/* FNV-1a: the channel's name as a number for the draws */
static uint64_t hash_name(const char *s)
{
    uint64_t h = UINT64_C(0xcbf29ce484222325);
    for (; *s; ++s)
        h = (h ^ (unsigned char)*s) * UINT64_C(0x100000001b3);
    return h;
}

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
    for (i = 0; i < relay_n_ch; ++i)
        if (strlen(relay_ch[i].name) == len && memcmp(relay_ch[i].name, s, len) == 0)
            return (int)i;
    return -1;
}

static int url_index(const char *url)
{
    unsigned i;
    for (i = 0; i < relay_n_ep; ++i)
        if (strcmp(relay_ep[i].url, url) == 0)
            return (int)i;
    if (relay_n_ep == MAX_URLS)
        return -1;
    relay_ep[relay_n_ep].url = url;
    return (int)relay_n_ep++;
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
            if (relay_n_ch == MAX_CHANNELS)
                return usage_error("--route: more than 64 channels", NULL);
            c = (int)relay_n_ch++;
            memcpy(relay_ch[c].name, s, len);
            relay_ch[c].name[len] = '\0';
            relay_ch[c].hash = hash_name(relay_ch[c].name);
        }
        ch = &relay_ch[c];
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
            set_fault(&relay_ch[c].own, &relay_ch[c].own_set, a->kind, &val);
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

/* --seed N: decimal, or hex after 0x; never octal (a seed 010 is ten, not eight). 0, or the exit
 * status of a usage error. */
static int parse_seed(const char *v)
{
    char *end;
    errno = 0;
    relay_seed = (uint64_t)strtoull(v, &end,
                                    (v[0] == '0' && (v[1] == 'x' || v[1] == 'X')) ? 16 : 10);
    if (!*v || *end || errno || v[0] == '-')
        return usage_error("--seed: not an unsigned 64-bit integer: ", v);
    return 0;
}

/* The options, in order: routes, the seed and --stats at once, the fault options into fargs.
 * 0 to go on, -1 after --help, else the exit status of a usage error. */
static int read_options(int argc, char **argv, const char **stats, fault_arg *fargs,
                        unsigned *n_fargs)
{
    static const struct {
        const char *opt;
        int kind;
    } kinds[] = {{"--drop", F_DROP}, {"--dup", F_DUP}, {"--delay", F_DELAY},
                 {"--reorder", F_REORDER}};
    unsigned k;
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
            if ((rc = parse_seed(v)) != 0)
                return rc;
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
            if (*n_fargs == MAX_FAULT_ARGS)
                return usage_error("more than 256 fault options", NULL);
            fargs[*n_fargs].kind = kinds[k].kind;
            fargs[*n_fargs].opt = kinds[k].opt;
            fargs[*n_fargs].arg = v;
            ++*n_fargs;
            matched = 1;
        }
        if (matched)
            continue;
        if (missing)
            return usage_error("option needs a value: ", a);
        return usage_error("unknown option or argument: ", a);
    }
    return 0;
}

int relay_parse(int argc, char **argv, const char **stats)
{
    static fault_arg fargs[MAX_FAULT_ARGS];
    unsigned n_fargs = 0, k, c;
    int rc = read_options(argc, argv, stats, fargs, &n_fargs);
    if (rc)
        return rc;
    if (relay_n_ch == 0)
        return usage_error("nothing to relay: give at least one --route FROM_URL TO_URL CHANNELS",
                           NULL);
    /* in command-line order, so a later setting overrides an earlier one */
    for (k = 0; k < n_fargs; ++k)
        if ((rc = apply_fault(&fargs[k])) != 0)
            return rc;
    for (c = 0; c < relay_n_ch; ++c) {
        channel *ch = &relay_ch[c];
        unsigned kind;
        ch->eff = g_star;
        for (kind = F_DROP; kind <= F_REORDER; kind <<= 1)
            if (ch->own_set & kind)
                set_fault(&ch->eff, NULL, (int)kind, &ch->own);
    }
    return 0;
}
