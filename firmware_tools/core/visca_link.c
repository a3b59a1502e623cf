/* VISCA reply matching (barrier for streams, sequence numbers over IP); see zcfw/visca_link.h. */
#include "zcfw/visca_link.h"

int zcfw_visca_link_init(zcfw_visca_link *l, unsigned address, int framing, uint32_t first_seq)
{
    zcfw_visca_link z = {0};
    if (l == 0 || address < 1 || address > 7 ||
        (framing != ZCFW_LINK_STREAM && framing != ZCFW_LINK_IP))
        return ZCFW_ERR_INVAL;
    z.address = (uint8_t)address;
    z.framing = (uint8_t)framing;
    z.synced = framing == ZCFW_LINK_STREAM;
    z.barrier_inq = ZCFW_VISCA_INQ_VERSION;
    z.seq = first_seq - 1u; /* request() increments before use */
    z.first_seq = first_seq;
    *l = z;
    return ZCFW_OK;
}

void zcfw_visca_link_reconnected(zcfw_visca_link *l)
{
    if (l == 0)
        return;
    l->state = ZCFW_LINK_IDLE;
    l->synced = l->framing == ZCFW_LINK_STREAM;
    l->barriers_seen = l->barriers_sent; /* a fresh line: nothing of ours is on the way */
    l->no_version = 0;
    l->barrier_inq = ZCFW_VISCA_INQ_VERSION; /* perhaps another camera */
}

int zcfw_visca_link_request(zcfw_visca_link *l, zcfw_visca_inq which, uint8_t *out,
                            size_t cap, size_t *len, int *sent)
{
    uint8_t pkt[ZCFW_VISCA_MAX_PACKET];
    size_t n;
    int rc, what;
    if (l == 0 || out == 0 || len == 0 || sent == 0 || (unsigned)which > ZCFW_VISCA_INQ_LENS_BLOCK)
        return ZCFW_ERR_INVAL;
    if (l->state == ZCFW_LINK_WAIT_INQUIRY && l->framing == ZCFW_LINK_STREAM) {
        l->synced = 0; /* abandoned without an answer: it may still come */
        l->mark = l->barriers_sent;
    }
    if (l->framing == ZCFW_LINK_STREAM && !l->synced && l->no_version) {
        l->state = ZCFW_LINK_WAIT_QUIET;
        *len = 0;
        *sent = ZCFW_LINK_SENT_NOTHING;
        return ZCFW_OK;
    }
    if (l->synced) {
        rc = zcfw_visca_inquiry(l->address, which, pkt, sizeof pkt, &n);
        what = ZCFW_LINK_SENT_INQUIRY;
    } else if (l->framing == ZCFW_LINK_STREAM) {
        rc = zcfw_visca_inquiry(l->address, (zcfw_visca_inq)l->barrier_inq, pkt, sizeof pkt, &n);
        what = ZCFW_LINK_SENT_BARRIER;
    } else {
        pkt[0] = 0x01; /* RESET */
        n = 1;
        rc = ZCFW_OK;
        what = ZCFW_LINK_SENT_RESET;
    }
    if (rc != ZCFW_OK)
        return rc;
    if (l->framing == ZCFW_LINK_STREAM) {
        if (cap < n)
            return ZCFW_ERR_NOSPACE;
        for (size_t i = 0; i < n; i++)
            out[i] = pkt[i];
        *len = n;
    } else {
        rc = zcfw_viscaip_encode(what == ZCFW_LINK_SENT_RESET ? ZCFW_VISCAIP_CONTROL
                                                              : ZCFW_VISCAIP_INQUIRY,
                                 l->seq + 1u, pkt, n, out, cap, len);
        if (rc != ZCFW_OK)
            return rc;
        l->seq++;
        l->sent_any = 1;
    }
    if (what == ZCFW_LINK_SENT_INQUIRY) {
        l->state = ZCFW_LINK_WAIT_INQUIRY;
        l->which = (uint8_t)which;
    } else if (what == ZCFW_LINK_SENT_BARRIER) {
        l->state = ZCFW_LINK_WAIT_BARRIER;
        l->barriers++;
        l->barriers_sent++;
    } else {
        l->state = ZCFW_LINK_WAIT_RESET;
        l->resets++;
    }
    *sent = what;
    return ZCFW_OK;
}

/* The outstanding inquiry's answer, reply already matched to it. */
static int answer(zcfw_visca_link *l, const zcfw_visca_reply *r, zcfw_visca_lens *out)
{
    zcfw_visca_lens lens;
    int rc = zcfw_visca_position(r, (zcfw_visca_inq)l->which, &lens);
    if (rc == ZCFW_ERR_VISCA) {
        l->error = r->error;
        l->state = ZCFW_LINK_IDLE;
        return ZCFW_LINK_CAMERA_ERROR;
    }
    if (rc != ZCFW_OK)
        return ZCFW_LINK_NONE; /* not an answer to this inquiry: keep waiting */
    l->state = ZCFW_LINK_IDLE;
    *out = lens;
    return ZCFW_LINK_POSITION;
}

int zcfw_visca_link_reply(zcfw_visca_link *l, const zcfw_visca_reply *r, zcfw_visca_lens *out)
{
    if (l == 0 || r == 0 || out == 0 || l->framing != ZCFW_LINK_STREAM)
        return ZCFW_ERR_INVAL;
    if (r->sender != l->address) {
        l->foreign++;
        return ZCFW_LINK_NONE;
    }
    if (r->kind == ZCFW_VISCA_ACK || r->kind == ZCFW_VISCA_NET_CHANGE)
        return ZCFW_LINK_NONE;
    if (r->kind == ZCFW_VISCA_COMPLETION && !zcfw_visca_position_shaped(r)) {
        if (r->len == 0)
            return ZCFW_LINK_NONE; /* a command's completion: not ours */
        /* a barrier's answer: the barriers_seen-th (or a later) barrier was answered */
        l->barriers_seen++;
        if (!l->synced && l->barriers_seen > l->mark) {
            l->synced = 1;
            if (l->state == ZCFW_LINK_WAIT_BARRIER || l->state == ZCFW_LINK_WAIT_QUIET) {
                l->state = ZCFW_LINK_IDLE;
                return ZCFW_LINK_READY;
            }
        }
        return ZCFW_LINK_NONE;
    }
    /* a position-shaped completion or an error reply */
    switch (l->state) {
    case ZCFW_LINK_WAIT_INQUIRY:
        if (r->kind == ZCFW_VISCA_ERROR && l->barriers_sent != l->barriers_seen &&
            !l->no_version) {
            /* perhaps an earlier barrier's error: the inquiry's answer may still come */
            l->synced = 0;
            l->mark = l->barriers_sent;
            l->error = r->error;
            l->state = ZCFW_LINK_IDLE;
            return ZCFW_LINK_CAMERA_ERROR;
        }
        /* synchronised: the first position-shaped reply, or error, is this inquiry's */
        return answer(l, r, out);
    case ZCFW_LINK_WAIT_BARRIER:
        if (r->kind != ZCFW_VISCA_ERROR) {
            l->late++;
            return ZCFW_LINK_LATE;
        }
        /* a barrier refused, the oldest one unanswered (in order): one more answered */
        l->barriers_seen++;
        if (l->barrier_inq == ZCFW_VISCA_INQ_VERSION) {
            /* CAM_VersionInq refused: CAM_PowerInq from the next barrier on */
            l->barrier_inq = ZCFW_VISCA_INQ_POWER;
            l->power_from = l->barriers_sent;
            l->state = ZCFW_LINK_IDLE;
            return ZCFW_LINK_REQUEST_AGAIN;
        }
        if (l->barriers_seen <= l->power_from)
            return ZCFW_LINK_NONE; /* an earlier CAM_VersionInq's refusal: keep waiting */
        /* CAM_PowerInq refused too: the quiet line from now on */
        l->no_version = 1;
        l->barriers_seen = l->barriers_sent;
        l->state = ZCFW_LINK_WAIT_QUIET;
        return ZCFW_LINK_NONE;
    case ZCFW_LINK_WAIT_QUIET:
        if (r->kind != ZCFW_VISCA_ERROR)
            l->late++;
        if (l->barriers_sent == l->barriers_seen) {
            /* nothing but the timed-out inquiry was outstanding: this was its answer */
            l->synced = 1;
            l->state = ZCFW_LINK_IDLE;
            return r->kind != ZCFW_VISCA_ERROR ? ZCFW_LINK_LATE_READY : ZCFW_LINK_READY;
        }
        return r->kind != ZCFW_VISCA_ERROR ? ZCFW_LINK_LATE : ZCFW_LINK_NONE;
    default:
        if (!l->synced && r->kind != ZCFW_VISCA_ERROR) {
            l->late++;
            return ZCFW_LINK_LATE;
        }
        /* synchronised and idle, only barriers can be on the way: an error is a refusal */
        if (l->synced && r->kind == ZCFW_VISCA_ERROR && l->barriers_sent != l->barriers_seen)
            l->barriers_seen++;
        return ZCFW_LINK_NONE;
    }
}

void zcfw_visca_link_barriers_lost(zcfw_visca_link *l, uint32_t n)
{
    if (l == 0 || l->framing != ZCFW_LINK_STREAM)
        return;
    if (n > l->barriers_sent - l->barriers_seen)
        n = l->barriers_sent - l->barriers_seen;
    l->barriers_seen += n;
    if (!l->synced && l->barriers_seen > l->mark && l->state == ZCFW_LINK_IDLE)
        l->synced = 1;
}

/* IP: classify a reply whose number is not the outstanding message's. */
static int not_ours(zcfw_visca_link *l, uint32_t seq)
{
    if (l->answered_valid && seq == l->answered_seq) {
        l->duplicates++;
        return ZCFW_LINK_DUPLICATE;
    }
    /* one of ours, sent earlier: 0 < seq distance back <= numbers sent before this one */
    if (l->sent_any && (uint32_t)(l->seq - seq) - 1u < (uint32_t)(l->seq - l->first_seq)) {
        l->late++;
        return ZCFW_LINK_LATE;
    }
    l->stale++;
    return ZCFW_LINK_STALE;
}

int zcfw_visca_link_datagram(zcfw_visca_link *l, const uint8_t *d, size_t n,
                             zcfw_visca_lens *out)
{
    zcfw_viscaip_msg m;
    zcfw_visca_reply r;
    int ev;
    if (l == 0 || (d == 0 && n > 0) || out == 0 || l->framing != ZCFW_LINK_IP)
        return ZCFW_ERR_INVAL;
    if (zcfw_viscaip_decode(d, n, &m) != ZCFW_OK) {
        l->stale++;
        return ZCFW_LINK_STALE;
    }
    if (m.type == ZCFW_VISCAIP_CONTROL_REPLY) {
        /* RESET's acknowledge (some cameras number it 0, not as the RESET: any will do,
         * it carries no position) */
        if (m.len == 1 && m.payload[0] == 0x01 && l->state == ZCFW_LINK_WAIT_RESET) {
            l->synced = 1;
            l->state = ZCFW_LINK_IDLE;
            return ZCFW_LINK_READY;
        }
        return ZCFW_LINK_NONE;
    }
    if (m.type == ZCFW_VISCAIP_CONTROL) {
        if (m.len != 2 || m.payload[0] != 0x0F || (m.payload[1] != 0x01 && m.payload[1] != 0x02))
            return ZCFW_LINK_NONE;
        if (m.seq != l->seq || l->state == ZCFW_LINK_IDLE)
            return not_ours(l, m.seq);
        l->seq_errors++;
        /* 0F 01 for an inquiry: it was performed, its reply lost: ask again under a new
         * number. Otherwise (message error, or an error for RESET): RESET again. */
        if (!(m.payload[1] == 0x01 && l->state == ZCFW_LINK_WAIT_INQUIRY))
            l->synced = 0;
        l->state = ZCFW_LINK_IDLE;
        return ZCFW_LINK_REQUEST_AGAIN;
    }
    if (m.type != ZCFW_VISCAIP_REPLY || zcfw_visca_parse(m.payload, m.len, &r) != ZCFW_OK) {
        l->stale++;
        return ZCFW_LINK_STALE;
    }
    if (r.sender != l->address) {
        l->foreign++;
        return ZCFW_LINK_NONE;
    }
    if (l->state != ZCFW_LINK_WAIT_INQUIRY || m.seq != l->seq)
        return r.kind == ZCFW_VISCA_ACK ? ZCFW_LINK_NONE : not_ours(l, m.seq);
    if (r.kind == ZCFW_VISCA_ACK || r.kind == ZCFW_VISCA_NET_CHANGE)
        return ZCFW_LINK_NONE;
    ev = answer(l, &r, out);
    if (ev == ZCFW_LINK_POSITION || ev == ZCFW_LINK_CAMERA_ERROR) {
        l->answered_seq = m.seq;
        l->answered_valid = 1;
    }
    return ev;
}

int zcfw_visca_link_timeout(zcfw_visca_link *l)
{
    if (l == 0)
        return 0;
    if (l->state == ZCFW_LINK_WAIT_QUIET) {
        /* a whole timeout without a reply after the refused barrier: nothing is on the way */
        l->synced = 1;
        l->state = ZCFW_LINK_IDLE;
        return 1;
    }
    if (l->state == ZCFW_LINK_WAIT_INQUIRY)
        l->mark = l->barriers_sent; /* stream: only a barrier sent from now on proves it answered */
    if (l->state != ZCFW_LINK_IDLE)
        l->synced = 0; /* stream: the answer may still come; IP: RESET before going on */
    l->state = ZCFW_LINK_IDLE;
    return 0;
}
