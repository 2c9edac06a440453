/*
 * tests/link/test_baud.c - the baud switch's pieces, deterministic (firmware/link/baud.c,
 * hal/uart_rates.c): the 16550 divisor and its error against the real-number formula; the
 * CONFIG / CONFIG_ACK payloads and HELLO_ACK's TLV 11; the device's rules - it switches only
 * once its CONFIG_ACK has been handed out, refuses unlisted rates and a second CONFIG while one
 * is pending, and returns to its start rate when the session ends (RESET) or after
 * BAUD_FALLBACK_US without a valid frame, and not before; the host's sequence with a lost
 * CONFIG_ACK. The real endpoints talk through a lossless queue; the simulated line with rates
 * and faults is tests/link/sim.c (cells B0-B5).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "firmware/app/app.h"
#include "firmware/link/baud.h"
#include "hal/uart_rates.h"
#include "tests/target/check.h"
#include "tests/target/rng.h"

static struct link host;
static struct app dev;
static uint32_t now;              /* us */
static uint32_t dev_rate, host_rate;
static struct baud_host hb;
static int drop_to_host;          /* frames from the device to lose */

static const uint32_t rates[] = {115200, 921600, 3000000};

/* One turn: each side sends what it has, bytes cross (lost when the rates differ), the
 * device applies a due rate, the host's switch runs. */
static void
turn(void)
{
    uint8_t w[LINK_MAX_WIRE + 4];
    struct link_msg m;
    uint32_t r;
    int n;

    while ((n = link_tx(&host, now, w, sizeof(w))) > 0) {
        if (host_rate == dev_rate) {
            app_rx(&dev, w, (size_t)n, now);
        }
    }
    while ((n = app_tx(&dev, now, w, sizeof(w))) > 0) {
        if (host_rate == dev_rate && drop_to_host == 0) {
            link_rx(&host, w, (size_t)n, now);
        } else if (drop_to_host > 0) {
            drop_to_host--;
        }
    }
    r = baud_dev_due(&dev.baud, &dev.link, now);
    if (r != 0) {
        dev_rate = r;
        baud_dev_switched(&dev.baud, &dev.link, r, now);
    }
    r = baud_host_step(&hb, &host, link_events(&host), NULL, now);
    while (r == 0 && link_recv(&host, &m) > 0) {
        if (m.type == LINK_T_CONFIG_ACK) {
            r = baud_host_step(&hb, &host, 0, &m, now);
        }
        link_recv_done(&host);
    }
    if (r != 0) {
        host_rate = r;
        baud_host_switched(&hb, &host, r, now);
    }
    now += 1000;
}

static void
boot(uint32_t target, int with_rates)
{
    struct app_config ac;
    struct link_config lc;

    memset(&ac, 0, sizeof(ac));
    ac.boot_id = 7;
    ac.rx_slots = 8;
    ac.baud = 115200;
    ac.rates = rates;
    ac.n_rates = with_rates ? 3 : 0;
    app_init(&dev, &ac, now);
    memset(&lc, 0, sizeof(lc));
    lc.role = LINK_ROLE_HOST;
    lc.rx_slots = 8;
    lc.nonce_seed = 99;
    link_init(&host, &lc, now);
    baud_host_init(&hb, 115200, target);
    dev_rate = host_rate = 115200;
    drop_to_host = 0;
    link_connect(&host, now);
}

static void
divisor_vs_reals(void)
{
    struct rng r;
    unsigned bad = 0, n = 20000;

    rng_init(&r, "test_baud divisors", 1);
    for (unsigned i = 0; i < n; i++) {
        uint32_t clk = (uint32_t)rng_range(&r, 1000000, 400000000);
        uint32_t baud = (uint32_t)rng_range(&r, 1200, 12000000);
        int32_t err = 0;
        uint32_t div = uart_rate_divisor(clk, baud, &err);
        double d = floor(clk / (16.0 * baud) + 0.5);
        double e = (clk / (16.0 * d) - baud) / baud * 1e6;

        if (d < 1 || d > 65535) {
            bad += div != 0;
        } else {
            bad += div != (uint32_t)d || fabs(err - e) > 1.0;
        }
    }
    CHECK(bad == 0, "uart_rate_divisor = round(clk / 16 baud), error within 1 ppm of the real "
          "formula, 0 out of the latch's range (%u of %u differ)", bad, n);
}

static void
payloads(void)
{
    struct msg_hello_ack a, b;
    struct baud_config_ack x = {3000000, LINK_E_BAD_RATE, 2000}, y;
    uint8_t p[LINK_MAX_PAYLOAD];
    uint32_t v = 0;
    int n;

    memset(&a, 0, sizeof(a));
    a.n_rates = MSG_RATES_MAX;
    for (unsigned i = 0; i < MSG_RATES_MAX; i++) {
        a.rates[i] = 115200u * (i + 1u);
    }
    n = msg_hello_ack_put(p, sizeof(p), &a);
    CHECK(n > 0 && msg_hello_ack_get(p, (size_t)n, &b) == 0 && b.n_rates == MSG_RATES_MAX &&
              memcmp(a.rates, b.rates, sizeof(a.rates)) == 0,
          "HELLO_ACK carries %u rates in TLV 11 and gets them back (%d bytes)", MSG_RATES_MAX, n);
    /* a TLV 11 of 6 bytes: one whole value, the rest ignored */
    memset(&a, 0, sizeof(a));
    n = msg_hello_ack_put(p, sizeof(p), &a);
    p[n] = MSG_TLV_RATES;
    p[n + 1] = 6;
    wire_put32(p + n + 2, 4000000);
    p[n + 6] = p[n + 7] = 0xEE;
    n = msg_hello_ack_get(p, (size_t)n + 8u, &b);
    CHECK(n == 0 && b.n_rates == 1 && b.rates[0] == 4000000,
          "a TLV 11 with a partial value: the whole ones only (%u, %lu)", b.n_rates,
          (unsigned long)b.rates[0]);
    CHECK(baud_config_put(p, sizeof(p), 921600) == (int)MSG_CONFIG_SIZE &&
              baud_config_get(p, MSG_CONFIG_SIZE, &v) == 0 && v == 921600 &&
              baud_config_get(p, MSG_CONFIG_SIZE - 1u, &v) < 0,
          "CONFIG round trip; a short one is refused");
    CHECK(baud_config_ack_put(p, sizeof(p), &x) == (int)MSG_CONFIG_ACK_SIZE &&
              baud_config_ack_get(p, MSG_CONFIG_ACK_SIZE, &y) == 0 && y.baud == x.baud &&
              y.status == x.status && y.fallback_ms == x.fallback_ms &&
              baud_config_ack_get(p, 3, &y) < 0,
          "CONFIG_ACK round trip; a short one is refused");
}

/* Runs turns until cond or max turns; returns the turns taken (max + 1: never). */
#define RUN_UNTIL(cond, max)                                                                \
    ({                                                                                      \
        unsigned t_ = 0;                                                                    \
        while (!(cond) && t_ <= (max)) {                                                    \
            turn();                                                                         \
            t_++;                                                                           \
        }                                                                                   \
        t_;                                                                                 \
    })

static void
device_rules(void)
{
    uint8_t p[8];
    unsigned t;

    boot(921600, 1);
    t = RUN_UNTIL(hb.outcome != BAUD_PENDING, 2000);
    CHECK(hb.outcome == BAUD_OK && dev_rate == 921600 && host_rate == 921600 &&
              dev.baud.switches == 1 && link_get_state(&host) == LINK_S_UP,
          "switch 115200 -> 921600: both there, a session up, in %u ms", t);
    /* silence: the device keeps the rate for BAUD_FALLBACK_US after the last valid frame */
    {
        uint32_t heard = dev.link.heard_at, r;

        now = heard + BAUD_FALLBACK_US;
        r = baud_dev_due(&dev.baud, &dev.link, now);
        CHECK(r == 0, "no fallback %u ms after the last valid frame", BAUD_FALLBACK_US / 1000u);
        now = heard + BAUD_FALLBACK_US + 1u;
        r = baud_dev_due(&dev.baud, &dev.link, now);
        CHECK(r == 115200 && link_get_state(&dev.link) != LINK_S_UP,
              "fallback to 115200 just after %u ms without a valid frame, the session dropped (%lu)",
              BAUD_FALLBACK_US / 1000u, (unsigned long)r);
    }
    /* the session ends with RESET: back at once */
    boot(3000000, 1);
    (void)RUN_UNTIL(hb.outcome != BAUD_PENDING, 2000);
    link_reset(&host, LINK_RESET_HOST_CLOSE);
    t = RUN_UNTIL(dev_rate == 115200, 50);
    CHECK(hb.outcome == BAUD_OK && dev_rate == 115200 && t <= 2,
          "RESET at 3000000: the device is back at 115200 at once (%u ms)", t);
    /* unlisted rate, and the keepalive: the host pings, the device stays */
    boot(921600, 1);
    (void)RUN_UNTIL(hb.outcome != BAUD_PENDING, 2000);
    t = RUN_UNTIL(dev_rate != 921600, 3u * BAUD_FALLBACK_US / 1000u);
    CHECK(dev_rate == 921600 && host.stats.c[LINK_C_FRAMES_TX] > 4,
          "an idle host at 921600 keeps the device there with PINGs (%u ms, %u frames)", t,
          host.stats.c[LINK_C_FRAMES_TX]);
    /* refusals, by the device itself */
    boot(115200, 1);
    (void)RUN_UNTIL(link_get_state(&host) == LINK_S_UP, 2000);
    turn();
    hb.outcome = BAUD_PENDING; /* (at its target already: the CONFIGs below are by hand) */
    baud_config_put(p, sizeof(p), 1500000);
    link_send(&host, LINK_T_CONFIG, p, MSG_CONFIG_SIZE);
    hb.st = BH_CONFIG; /* listen for the answer */
    hb.target = 1500000;
    hb.deadline = now + BAUD_CONFIG_WAIT_US;
    (void)RUN_UNTIL(hb.outcome != BAUD_PENDING, 200);
    CHECK(hb.outcome == BAUD_REFUSED && hb.refused_code == LINK_E_BAD_RATE && dev_rate == 115200,
          "CONFIG(1500000, not listed): CONFIG_ACK status %u (BAD_RATE), no switch",
          hb.refused_code);
    link_send(&host, LINK_T_CONFIG, p, 2);
    hb.st = BH_CONFIG;
    hb.outcome = BAUD_PENDING;
    hb.refused_code = 0;
    (void)RUN_UNTIL(hb.outcome != BAUD_PENDING, 200);
    CHECK(hb.outcome == BAUD_REFUSED && hb.refused_code == LINK_E_BAD_PAYLOAD,
          "CONFIG of 2 bytes: status %u (BAD_PAYLOAD)", hb.refused_code);
    /* two CONFIGs back to back: the second is refused as busy, the first switches */
    baud_config_put(p, sizeof(p), 921600);
    link_send(&host, LINK_T_CONFIG, p, MSG_CONFIG_SIZE);
    link_send(&host, LINK_T_CONFIG, p, MSG_CONFIG_SIZE);
    {
        uint8_t w[LINK_MAX_WIRE + 4];
        int n, k = 0;

        while ((n = link_tx(&host, now, w, sizeof(w))) > 0) {
            app_rx(&dev, w, (size_t)n, now);
        }
        while (app_tx(&dev, now, w, sizeof(w)) > 0) {
            k++;
        }
        CHECK(dev.baud.due == 921600 && baud_dev_due(&dev.baud, &dev.link, now) == 921600 && k >= 1,
              "two CONFIGs: the first is due once its CONFIG_ACK is out (%d frames out)", k);
    }
    /* a v1.0 device: no CONFIG goes out */
    boot(921600, 0);
    (void)RUN_UNTIL(hb.outcome != BAUD_PENDING, 2000);
    CHECK(hb.outcome == BAUD_NO_FEATURE && dev.link.stats.c[LINK_C_UNSUPPORTED] == 0 &&
              host_rate == 115200,
          "device without the feature: outcome no-feature, nothing unsupported sent");
    /* the CONFIG_ACK is lost: the host tries the new rate anyway and gets there */
    boot(3000000, 1);
    (void)RUN_UNTIL(link_get_state(&host) == LINK_S_UP, 2000);
    drop_to_host = 1;
    t = RUN_UNTIL(hb.outcome != BAUD_PENDING, 5000);
    CHECK(hb.outcome == BAUD_OK && host_rate == 3000000 && dev_rate == 3000000 &&
              t >= BAUD_CONFIG_WAIT_US / 1000u,
          "CONFIG_ACK lost: the host waits %u ms (>= %u) and finds the device at 3000000", t,
          BAUD_CONFIG_WAIT_US / 1000u);
}

int
main(void)
{
    divisor_vs_reals();
    payloads();
    device_rules();
    return check_done();
}
