"""sg_lcm_relay, the seeded LCM fault-injection relay (lcm_relay/README.md), over udpm:// in the
private network namespace: raw 8-byte counters (and random payloads) are published on one LCM
network and received on another. Checked against expectations computed here, not read from the
relay: exact delivery without faults, a binomial drop fraction that agrees with the stats, copies,
overtaking without loss, a constant delay, the dropped indices of the documented decision function
for a seed (the same whatever other channels interleave), per-channel settings over '*', the
queue's capacity, and the usage errors.

Publishing is paced (publish_counters pauses every few messages) so that the kernel never drops a
datagram itself; the counting tests assert that the relay received every message sent, so a loss
outside the relay shows up as such and not as a wrong fault count."""

from __future__ import annotations

import itertools
import math
import random
import signal
import time
from typing import Iterator

import lcm
import pytest
from conftest import netns_only
from relay_fixture import (DRAW_DELAY, Collector, Relay, counter, predicted_draw, predicted_drops,
                           publish_counters, relay_binary, run_relay, udpm_url, uncounter)

pytestmark = [pytest.mark.timeout(60),
              pytest.mark.skipif(not relay_binary().exists(),
                                 reason="sg_lcm_relay is not built (make build/bin/sg_lcm_relay)")]

_ports = itertools.count(7900)


def new_url() -> str:
    return udpm_url(next(_ports))


@pytest.fixture(autouse=True)
def _cleanup() -> Iterator[None]:
    yield
    Relay.kill_all()


def binomial_ok(k: int, n: int, p: float, sigmas: float = 4.5) -> bool:
    return abs(k - n * p) <= sigmas * math.sqrt(n * p * (1 - p)) + 1


def check_totals(stats: dict, dests: int = 1) -> None:
    """received * destinations + copies = forwarded + dropped, per channel and in total."""
    for c in list(stats["channels"].values()) + [stats["totals"]]:
        assert c["dropped"] == sum(c["drop_reasons"].values())
    for c in stats["channels"].values():
        assert c["received"] * dests + c["duplicated"] == c["forwarded"] + c["dropped"]
    for key in ("received", "forwarded", "dropped", "duplicated", "delayed", "reordered"):
        assert stats["totals"][key] == sum(c[key] for c in stats["channels"].values())


@netns_only()
def test_no_faults_every_message_once_in_order_byte_identical(tmp_path) -> None:
    a, b = new_url(), new_url()
    rnd = random.Random(4)
    blobs = [bytes(rnd.getrandbits(8) for _ in range(rnd.choice([0, 1, 100, 5000, 16384])))
             for _ in range(60)]
    relay = Relay.start([(a, b, "CNT,BLOB,BIG")], workdir=tmp_path)
    with Collector(b, ["CNT", "BLOB", "BIG", "OTHER"]) as got, Collector(a, ["CNT"]) as back:
        publish_counters(a, "CNT", 500)
        pub = lcm.LCM(a)
        for blob in blobs:
            pub.publish("BLOB", blob)
            pub.publish("OTHER", b"not routed")  # an unrouted channel stays on its network
            time.sleep(0.002)
        pub.publish("BIG", b"x" * 16385)  # one byte more than a queue slot holds
        pub.publish("BIG", b"y" * 16384)
        got.wait(count=561)
        stats = relay.stop()
        assert stats["channels"]["BLOB"]["received"] == 60, "lost before the relay"
        assert [uncounter(d) for d in got.data("CNT")] == list(range(500))
        assert got.data("BLOB") == blobs
        assert got.data("BIG") == [b"y" * 16384]
        assert got.count("OTHER") == 0
        assert back.count() == 500  # only the publisher's own: nothing came back from the relay
    cnt = stats["channels"]["CNT"]
    assert (cnt["received"], cnt["forwarded"], cnt["dropped"], cnt["duplicated"]) == \
        (500, 500, 0, 0)
    assert stats["channels"]["BLOB"]["forwarded"] == 60
    assert stats["channels"]["BIG"]["drop_reasons"]["too large"] == 1
    assert "OTHER" not in stats["channels"]
    assert stats["routes"] == 3
    check_totals(stats)


@netns_only()
def test_drop_fraction_is_binomial_and_agrees_with_stats(tmp_path) -> None:
    a, b = new_url(), new_url()
    n, p = 2000, 0.3
    relay = Relay.start([(a, b, "CNT")], drop={"*": p}, seed=11, workdir=tmp_path)
    with Collector(b, ["CNT"]) as got:
        publish_counters(a, "CNT", n)
        got.wait()
        stats = relay.stop()
        arrived = [uncounter(d) for d in got.data("CNT")]
    c = stats["channels"]["CNT"]
    assert c["received"] == n, "the relay did not see every message (kernel buffer loss?)"
    assert binomial_ok(n - len(arrived), n, p), f"{n - len(arrived)} of {n} dropped"
    assert c["forwarded"] == len(arrived) and c["dropped"] == n - len(arrived)
    assert c["drop_reasons"]["fault"] == c["dropped"]
    assert arrived == sorted(set(arrived)), "drop alone must neither reorder nor duplicate"
    check_totals(stats)


@netns_only()
def test_dup_sends_copies_and_counts_them(tmp_path) -> None:
    a, b = new_url(), new_url()
    n, p = 1000, 0.3
    relay = Relay.start([(a, b, "CNT")], dup={"CNT": (p, 3.0)}, seed=2, workdir=tmp_path)
    with Collector(b, ["CNT"]) as got:
        publish_counters(a, "CNT", n)
        got.wait()
        stats = relay.stop()
        arrived = [uncounter(d) for d in got.data("CNT")]
    c = stats["channels"]["CNT"]
    copies = len(arrived) - n
    assert sorted(set(arrived)) == list(range(n)), "a message was lost"
    assert max(arrived.count(i) for i in set(arrived)) == 2
    assert c["received"] == n and c["duplicated"] == copies and c["forwarded"] == len(arrived)
    assert copies > 0 and binomial_ok(copies, n, p), f"{copies} copies of {n}"
    check_totals(stats)


@netns_only()
def test_reorder_overtakes_without_loss(tmp_path) -> None:
    a, b = new_url(), new_url()
    n, p = 1000, 0.1
    relay = Relay.start([(a, b, "CNT")], reorder={"*": (p, 20.0)}, seed=5, workdir=tmp_path)
    with Collector(b, ["CNT"]) as got:
        publish_counters(a, "CNT", n, batch=5)
        got.wait()
        stats = relay.stop()
        arrived = [uncounter(d) for d in got.data("CNT")]
    assert sorted(arrived) == list(range(n)), "lost or duplicated messages"
    # a message held back is overtaken: it arrives after a larger counter
    late, highest = set(), -1
    for x in arrived:
        if x < highest:
            late.add(x)
        highest = max(highest, x)
    c = stats["channels"]["CNT"]
    assert c["received"] == n and c["forwarded"] == n and c["dropped"] == 0
    assert binomial_ok(c["reordered"], n, p), f"{c['reordered']} of {n} held back"
    assert 0 < len(late) <= c["reordered"], (len(late), c["reordered"])
    check_totals(stats)


@netns_only()
def test_constant_delay_holds_every_message_and_keeps_order(tmp_path) -> None:
    a, b = new_url(), new_url()
    n, hold_ms = 60, 40.0
    relay = Relay.start([(a, b, "CNT")], delay={"CNT": hold_ms}, workdir=tmp_path)
    with Collector(b, ["CNT"]) as got:
        pub = lcm.LCM(a)
        sent = []
        for i in range(n):
            sent.append(time.monotonic())
            pub.publish("CNT", counter(i))
            time.sleep(0.002)
        got.wait(count=n)
        stats = relay.stop()
        msgs = got.snapshot()
    assert [uncounter(m[1]) for m in msgs] == list(range(n))
    latency = [m[2] - sent[uncounter(m[1])] for m in msgs]
    assert min(latency) >= hold_ms / 1000 - 0.002, min(latency)
    assert stats["channels"]["CNT"]["delayed"] == n


@netns_only()
def test_same_seed_same_drops_whatever_interleaves(tmp_path) -> None:
    """The dropped indices are those of the documented decision function, twice the same for a
    seed even when another channel's traffic interleaves the second time; another seed differs."""
    a, b = new_url(), new_url()
    n, p = 600, 0.3

    def dropped(seed: int, interleave: bool) -> set[int]:
        relay = Relay.start([(a, b, "CNT,NOISE")], drop={"*": p}, dup={"NOISE": 0.5},
                            seed=seed, workdir=tmp_path, name=f"r{seed}{interleave}")
        with Collector(b, ["CNT"]) as got:
            publish_counters(a, ["CNT", "NOISE"] if interleave else "CNT", n)
            got.wait()
            stats = relay.stop()
            arrived = [uncounter(d) for d in got.data("CNT")]
        assert stats["channels"]["CNT"]["received"] == n
        assert stats["channels"]["NOISE"]["received"] == (n if interleave else 0)
        assert len(arrived) == len(set(arrived)) == stats["channels"]["CNT"]["forwarded"]
        return set(range(n)) - set(arrived)

    first, again, other = dropped(21, False), dropped(21, True), dropped(22, False)
    assert first == again
    assert first == predicted_drops(21, "CNT", n, p)
    assert other == predicted_drops(22, "CNT", n, p)
    assert first != other and binomial_ok(len(first), n, p)


@netns_only()
def test_channel_setting_overrides_star_in_any_order(tmp_path) -> None:
    a, b = new_url(), new_url()
    for order in ("star first", "star last"):
        drops = {"*": 1.0, "KEEP": 0.0} if order == "star first" else {"KEEP": 0.0, "*": 1.0}
        relay = Relay.start([(a, b, "KEEP,LOSE")], drop=drops, workdir=tmp_path,
                            name=order.replace(" ", "_"))
        with Collector(b, ["KEEP", "LOSE"]) as got:
            publish_counters(a, ["KEEP", "LOSE"], 100)
            got.wait()
            stats = relay.stop()
            assert [uncounter(d) for d in got.data("KEEP")] == list(range(100)), order
            assert got.count("LOSE") == 0, order
        assert stats["channels"]["LOSE"]["dropped"] == 100
        assert stats["channels"]["KEEP"]["faults"]["drop"] == 0.0
        check_totals(stats)


@netns_only()
def test_three_networks_fan_out_and_sigterm(tmp_path) -> None:
    """The controller/executor topology of the README, plus one channel fanned out to two
    networks with different decisions per destination; SIGTERM stops cleanly too."""
    h, c, e = new_url(), new_url(), new_url()
    relay = Relay.start([(h, c, "SUBGOAL_CHAIN_REQUEST"), (c, h, "SUBGOAL_CHAIN_RESULT"),
                         (c, e, "SUBGOAL_ACTION_REQUEST"),
                         (e, c, "SUBGOAL_ACTION_STATUS,SUBGOAL_STATE"),
                         (h, e, "SUBGOAL_SIM_STATE"), (h, c, "SUBGOAL_SIM_STATE")],
                        drop={"SUBGOAL_SIM_STATE": 0.5}, seed=9, workdir=tmp_path)
    assert "ready, 7 routes" in relay.log_text()
    with Collector(c, ["SUBGOAL_SIM_STATE", "SUBGOAL_ACTION_STATUS"]) as at_c, \
            Collector(e, ["SUBGOAL_SIM_STATE"]) as at_e, \
            Collector(h, ["SUBGOAL_CHAIN_RESULT"]) as at_h:
        publish_counters(h, "SUBGOAL_SIM_STATE", 300)
        publish_counters(e, "SUBGOAL_ACTION_STATUS", 50)
        publish_counters(c, "SUBGOAL_CHAIN_RESULT", 50)
        for got in (at_c, at_e, at_h):
            got.wait()
        stats = relay.stop(signal.SIGTERM)
        to_e = {uncounter(d) for d in at_e.data("SUBGOAL_SIM_STATE")}
        to_c = {uncounter(d) for d in at_c.data("SUBGOAL_SIM_STATE")}
        assert to_e == set(range(300)) - predicted_drops(9, "SUBGOAL_SIM_STATE", 300, 0.5, dest=0)
        assert to_c == set(range(300)) - predicted_drops(9, "SUBGOAL_SIM_STATE", 300, 0.5, dest=1)
        assert to_c != to_e
        assert at_c.count("SUBGOAL_ACTION_STATUS") == 50 and at_h.count() == 50
    sim = stats["channels"]["SUBGOAL_SIM_STATE"]
    assert sim["destinations"] == [e, c]
    assert sim["forwarded"] == len(to_e) + len(to_c)
    assert sim["received"] * 2 == sim["forwarded"] + sim["dropped"]


@netns_only()
def test_queue_full_drops_are_counted_and_undelayed_traffic_passes(tmp_path) -> None:
    """4096 datagrams held for seconds fill the queue; later ones are dropped ("queue full"),
    while a channel without delay still goes through (it is not held)."""
    a, b = new_url(), new_url()
    n = 4200
    relay = Relay.start([(a, b, "CNT,SYNC")], delay={"*": 5000.0, "SYNC": 0.0}, workdir=tmp_path)
    with Collector(b, ["SYNC"]) as got:
        publish_counters(a, "CNT", n, batch=20)
        publish_counters(a, "SYNC", 1)
        got.wait(count=1, quiet=0.0)  # the relay handles a network's messages in order:
        assert got.count() == 1       # it has seen every CNT
        stats = relay.stop()  # what is held is published at once
    c = stats["channels"]["CNT"]
    assert c["received"] == n
    assert c["drop_reasons"]["queue full"] == n - stats["queue_capacity"] == n - 4096
    assert c["forwarded"] == 4096 and stats["queue_peak"] == 4096
    assert stats["channels"]["SYNC"]["forwarded"] == 1
    assert 'reason "queue full"' in relay.log_text()
    check_totals(stats)


@netns_only()
def test_stop_publishes_what_is_held_in_release_order(tmp_path) -> None:
    """Held datagrams go out at once at SIGINT, ordered by their release times: by the delays of
    the documented draw, up to the time the publishing took."""
    a, b = new_url(), new_url()
    relay = Relay.start([(a, b, "CNT")], delay={"*": (4000.0, 5000.0)}, seed=3, workdir=tmp_path)
    with Collector(b, ["CNT"]) as got:
        t0 = time.monotonic()
        publish_counters(a, "CNT", 100)
        span_ms = (time.monotonic() - t0) * 1000 + 5
        time.sleep(0.1)
        assert got.count() == 0
        stats = relay.stop()
        got.wait(count=100)
        arrived = [uncounter(d) for d in got.data("CNT")]
    assert sorted(arrived) == list(range(100)) and arrived != list(range(100))
    delay = [4000 + 1000 * predicted_draw(3, "CNT", i, 0, DRAW_DELAY) for i in range(100)]
    for k, x in enumerate(arrived):
        for y in arrived[k + 1:]:
            assert delay[x] <= delay[y] + span_ms, (x, y, delay[x], delay[y], span_ms)
    assert stats["channels"]["CNT"]["forwarded"] == 100 == stats["channels"]["CNT"]["delayed"]


# --- the command line: these fail before any LCM URL is opened -----------------------------------

def test_help_exits_0() -> None:
    r = run_relay(["--help"])
    assert r.returncode == 0
    for word in ("--route", "--seed", "--drop", "--dup", "--delay", "--reorder", "--stats", "'*'"):
        assert word in r.stdout


@pytest.mark.parametrize("routes", [
    [("A", "B", "X"), ("B", "A", "X")],            # straight back
    [("A", "B", "X"), ("B", "C", "X")],            # on through B: B would re-receive it
    [("A", "B", "X,Y"), ("C", "A", "Y")],          # into a source
])
def test_channel_routed_both_ways_is_refused(routes) -> None:
    args = [w for r in routes for w in ("--route", *r)]
    r = run_relay(args)
    assert r.returncode == 2
    assert "one direction" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_other_directions_of_other_channels_are_fine_and_a_twin_route_is_not() -> None:
    # X A->B with Y B->A is the normal two-way link; but it never starts here: the URLs are bad
    r = run_relay(["--route", "bad://a", "bad://b", "X", "--route", "bad://b", "bad://a", "Y",
                   "--route", "bad://a", "bad://c", "X"])
    assert r.returncode == 1 and "cannot open LCM URL" in r.stderr
    r = run_relay(["--route", "A", "B", "X", "--route", "A", "B", "X"])
    assert r.returncode == 2 and "twice" in r.stderr


@pytest.mark.parametrize("opt,value", [
    ("--drop", "*=1.5"), ("--drop", "X=-0.1"), ("--dup", "X=nan"), ("--reorder", "*=abc"),
    ("--dup", "X=0.5:-3"), ("--delay", "X=5:2"), ("--delay", "X=1e9"), ("--drop", "0.2"),
    ("--drop", "NOT_ROUTED=0.2"),
])
def test_bad_fault_setting_is_refused(opt, value) -> None:
    r = run_relay(["--route", "A", "B", "X", opt, value])
    assert r.returncode == 2, r.stderr
    assert r.stdout == "" and len(r.stderr.strip().splitlines()) == 1
    assert opt in r.stderr


@pytest.mark.parametrize("args", [
    [], ["--bogus"], ["--route", "A", "B"], ["--route", "A", "A", "X"],
    ["--route", "A", "B", "X", "--seed", "-1"], ["--route", "A", "B", "X", "--seed", "08x"],
    ["--route", "A", "B", "*"], ["--route", "A", "B", "X,,Y"],
    ["--route", "A", "B", "X", "--stats"],
])
def test_usage_errors_exit_2(args) -> None:
    r = run_relay(args)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr


@netns_only()
def test_bad_url_is_a_runtime_error() -> None:
    r = run_relay(["--route", "udpm://999.1.1.1:7667", new_url(), "X"])
    assert r.returncode == 1 and "cannot open LCM URL udpm://999.1.1.1:7667" in r.stderr
