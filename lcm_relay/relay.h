/* sg_lcm_relay internal: what the relay's files share (the program is described in relay.c).
 *   relay.c    setting up (signals, LCM URLs, subscriptions), the pselect loop, the summary
 *   stats.c    the counts: totals, routes, the --stats JSON
 *   forward.c  forwarding: the seeded fault decisions, holding and releasing datagrams
 *   queue.c    the queue of held datagrams: a min-heap by release time over static slots
 *   options.c  the command line: routes, channels and their fault settings
 * Each file uses only the files below it in this list. */
#ifndef SG_LCM_RELAY_H
#define SG_LCM_RELAY_H

#include <stdint.h>

#include <lcm/lcm.h>

#define PROG "sg_lcm_relay"
#define MAX_URLS 16u       /* distinct LCM URLs (bit masks below hold them) */
#define MAX_CHANNELS 64u
#define QCAP 4096u         /* datagrams held at once */
#define SLOT_BYTES 16384u  /* largest datagram held: the project's messages are at most 16 KiB */
#define NAME_BYTES (LCM_MAX_CHANNEL_NAME_LENGTH + 1)

enum { R_FAULT, R_QUEUE_FULL, R_TOO_LARGE, R_PUBLISH, N_REASONS };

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

/* --- stats.c --------------------------------------------------------------------------------- */

uint64_t relay_total_dropped(const counters *n);
/* The counts of all channels together. */
void relay_totals(counters *tot);
/* (channel, source, destination) triples. */
unsigned relay_count_routes(void);
/* --stats FILE: 0, or 1 after a line on stderr. */
int relay_write_stats(const char *path, const counters *tot);

/* --- forward.c ------------------------------------------------------------------------------- */

/* the names of the drop reasons (R_*) */
extern const char *const relay_reason_name[N_REASONS];
uint64_t relay_now_ns(void); /* CLOCK_MONOTONIC */
/* LCM handler of a routed channel (user: its channel): decides the faults per destination and
 * sends or holds the message. */
void relay_on_message(const lcm_recv_buf_t *rbuf, const char *name, void *user);
/* Publishes every held datagram due by now (all of them when all is set), in release order. */
void relay_release(uint64_t now, int all);

/* --- queue.c --------------------------------------------------------------------------------- */

void relay_queue_init(void);
/* Holds a copy of data (len <= SLOT_BYTES) for channel chan towards URL url until release_ns:
 * 0, or -1 when the queue is full. */
int relay_queue_push(uint64_t release_ns, unsigned chan, unsigned url, const void *data,
                     unsigned len);
/* The held datagram to release first (its bytes in *data when data is not NULL), or NULL when
 * nothing is held. */
const pending *relay_queue_first(const unsigned char **data);
/* Removes the first held datagram (after it went out). */
void relay_queue_pop(void);
unsigned relay_queue_peak(void); /* the most datagrams held at once */

/* --- options.c ------------------------------------------------------------------------------- */

/* The routes the command line set up: LCM URLs (endpoints), channels, the seed. */
extern endpoint relay_ep[MAX_URLS];
extern unsigned relay_n_ep;
extern channel relay_ch[MAX_CHANNELS];
extern unsigned relay_n_ch;
extern uint64_t relay_seed;
/* 0 to run, -1 after --help, else the exit status of a usage error */
int relay_parse(int argc, char **argv, const char **stats);

#endif
