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
 * allocates (liblcm does, for its own buffers). Depends on liblcm and libc/libm only.
 *
 * This file: setting up, the loop, the summary at exit; relay.h lists the others. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <inttypes.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>

#include <lcm/lcm.h>

#include "relay.h"

static volatile sig_atomic_t g_stop;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

/* Block the stop signals before liblcm starts its receive threads (they inherit the mask), so a
 * signal can arrive only inside pselect below and never slips in between a check of g_stop and
 * the wait. *wait_mask: the mask to wait with. */
static void block_signals(sigset_t *wait_mask)
{
    sigset_t block;
    struct sigaction sa;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    sigprocmask(SIG_BLOCK, &block, wait_mask);
    sigdelset(wait_mask, SIGINT);
    sigdelset(wait_mask, SIGTERM);
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

/* Subscribes channel c on URL u by an anchored regular expression that matches only its name. */
static int subscribe(unsigned c, unsigned u)
{
    char re[2 * NAME_BYTES];
    size_t k = 0;
    const char *s;
    lcm_subscription_t *sub;
    for (s = relay_ch[c].name; *s; ++s) {
        if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') ||
              *s == '_'))
            re[k++] = '\\';
        re[k++] = *s;
    }
    re[k] = '\0';
    sub = lcm_subscribe(relay_ep[u].lc, re, relay_on_message, &relay_ch[c]);
    if (!sub) {
        fprintf(stderr, PROG ": cannot subscribe to %s on %s\n", relay_ch[c].name, relay_ep[u].url);
        return 1;
    }
    /* liblcm's default of 30 queued messages would drop bursts before we see them */
    lcm_subscription_set_queue_capacity(sub, (int)QCAP);
    return 0;
}

/* Opens every URL, subscribes the channels on their sources and finds the file descriptors to
 * wait on: 0 (*maxfd the largest), or 1 after a line on stderr. */
static int open_endpoints(int *maxfd)
{
    unsigned c, u, src_any = 0;
    for (u = 0; u < relay_n_ep; ++u) {
        relay_ep[u].lc = lcm_create(relay_ep[u].url);
        relay_ep[u].fd = -1;
        if (!relay_ep[u].lc) {
            fprintf(stderr, PROG ": cannot open LCM URL %s\n", relay_ep[u].url);
            return 1;
        }
    }
    for (c = 0; c < relay_n_ch; ++c) {
        src_any |= relay_ch[c].src_mask;
        for (u = 0; u < relay_n_ep; ++u)
            if ((relay_ch[c].src_mask >> u & 1u) && subscribe(c, u) != 0)
                return 1;
    }
    for (u = 0; u < relay_n_ep; ++u)
        if (src_any >> u & 1u) {
            relay_ep[u].fd = lcm_get_fileno(relay_ep[u].lc);
            if (relay_ep[u].fd < 0 || relay_ep[u].fd >= FD_SETSIZE) {
                fprintf(stderr, PROG ": no usable file descriptor for %s\n", relay_ep[u].url);
                return 1;
            }
            if (relay_ep[u].fd > *maxfd)
                *maxfd = relay_ep[u].fd;
        }
    return 0;
}

/* Handles what is queued on the URLs whose descriptors are ready, but bounded so one busy
 * network cannot starve releases: 0, or 1 when a receive failed. */
static int receive(const fd_set *fds, int r)
{
    unsigned u;
    int failed = 0;
    for (u = 0; u < relay_n_ep && r > 0; ++u) {
        int k;
        if (relay_ep[u].fd < 0 || !FD_ISSET(relay_ep[u].fd, fds))
            continue;
        for (k = 0; k < 256; ++k) {
            int h = lcm_handle_timeout(relay_ep[u].lc, 0);
            if (h < 0) {
                fprintf(stderr, PROG ": LCM receive failed on %s\n", relay_ep[u].url);
                failed = 1;
            }
            if (h <= 0)
                break;
        }
    }
    return failed;
}

/* Until a signal or a receive error: releases what is due, then waits in pselect() for
 * datagrams or the next release. 0, or 1 after a line on stderr. */
static int run(int maxfd, const sigset_t *wait_mask)
{
    int rc = 0, lcm_error = 0;
    while (!g_stop && !lcm_error) {
        uint64_t now = relay_now_ns();
        struct timespec ts = {1, 0}; /* idle wake-up: nothing depends on it */
        const pending *first;
        fd_set fds;
        unsigned u;
        int r;
        relay_release(now, 0);
        if ((first = relay_queue_first(NULL)) != NULL) {
            uint64_t wait = first->release_ns - now; /* > 0 after relay_release() */
            ts.tv_sec = (time_t)(wait / UINT64_C(1000000000));
            ts.tv_nsec = (long)(wait % UINT64_C(1000000000));
        }
        FD_ZERO(&fds);
        for (u = 0; u < relay_n_ep; ++u)
            if (relay_ep[u].fd >= 0)
                FD_SET(relay_ep[u].fd, &fds);
        r = pselect(maxfd + 1, &fds, NULL, NULL, &ts, wait_mask);
        if (r < 0) {
            if (errno == EINTR)
                continue;
            fprintf(stderr, PROG ": pselect: %s\n", strerror(errno));
            rc = 1;
            break;
        }
        if (receive(&fds, r) != 0) {
            lcm_error = 1;
            rc = 1;
        }
    }
    return rc;
}

static void close_endpoints(void)
{
    unsigned u;
    for (u = 0; u < relay_n_ep; ++u)
        if (relay_ep[u].lc)
            lcm_destroy(relay_ep[u].lc);
}

int main(int argc, char **argv)
{
    const char *stats = NULL;
    sigset_t wait_mask;
    counters tot;
    int rc = relay_parse(argc, argv, &stats), maxfd = -1;
    if (rc == -1)
        return 0;
    if (rc != 0)
        return rc;
    relay_queue_init();
    block_signals(&wait_mask);
    if (open_endpoints(&maxfd) != 0) {
        close_endpoints(); /* setup failed: one line said why; there is nothing to count */
        return 1;
    }
    fprintf(stderr, PROG ": ready, %u routes (%u channels, %u URLs), seed %" PRIu64 "\n",
            relay_count_routes(), relay_n_ch, relay_n_ep, relay_seed);
    rc = run(maxfd, &wait_mask);
    relay_release(0, 1); /* what is still held goes out now rather than being lost */
    relay_totals(&tot);
    if (stats && relay_write_stats(stats, &tot) != 0 && rc == 0)
        rc = 1;
    close_endpoints();
    fprintf(stderr, PROG ": stopped: received %" PRIu64 ", forwarded %" PRIu64 ", dropped %" PRIu64
                    " (queue full %" PRIu64 "), duplicated %" PRIu64 ", delayed %" PRIu64
                    ", reordered %" PRIu64 "\n",
            tot.received, tot.forwarded, relay_total_dropped(&tot), tot.dropped[R_QUEUE_FULL],
            tot.duplicated, tot.delayed, tot.reordered);
    return rc;
}
